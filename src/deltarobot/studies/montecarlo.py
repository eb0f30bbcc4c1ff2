"""Monte Carlo robustness studies: sample, run in batches, summarise, keep the worst runs.

:func:`run_montecarlo` draws ``n`` runs of a scenario with the parameters ``--vary``
makes uncertain (see :mod:`deltarobot.studies.sampling`), runs them on the batch engine
(in chunks, locally or on Ray), and writes into its folder

* ``study.json``: the definition (scenario, ``vary``, seed, n), checked on resume;
* ``results.csv``: one row per run as it finishes (index, seed, status, reason,
  sampled parameters, metrics); a diverged run is a row with status ``diverged``;
* ``summary.csv`` and ``report.md``: per metric, the mean, percentiles and worst case;
* ``figures/``: histograms and box plots;
* ``worst/run-<index>.toml``: the worst runs as scenarios ``deltarobot run`` accepts.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..scenarios import Scenario
from . import store as _store
from .backends import Backend
from .batch import DEFAULT_CHUNK
from .errors import StudyError, check_list, study_seed
from .lock import study_lock
from .plans import METRIC_COLUMNS, MonteCarloPlan, Plan, metric_columns
from .runner import Progress, run_study
from .sampling import VarySpec, parse_vary, spec_texts

#: percentiles of the summary table
PERCENTILES = (5, 25, 50, 75, 95, 99)

#: metrics shown in the histograms
HISTOGRAM_COLUMNS = (
    "rms_joint_error_rad",
    "max_joint_error_rad",
    "rms_xyz_error_m_x",
    "rms_xyz_error_m_y",
    "rms_xyz_error_m_z",
    "convergence_time_s",
    "peak_steady_torque_Nm",
    "chattering_Nm_per_s",
    "control_energy_J",
)


@dataclass(frozen=True)
class MonteCarloResult:
    """What a Monte Carlo study wrote and found.

    Attributes
    ----------
    out : Path
        The study folder.
    rows : list of dict
        Every run's row of ``results.csv``, by index.
    summary : list of dict
        Per metric: ``metric, n, mean, std, min, p5 … p99, max, worst_index``.
    worst : list of Path
        Scenario files of the worst runs.
    progress : Progress
        Runs skipped (resume) and run now, wall time, throughput.
    """

    out: Path
    rows: list[dict[str, Any]]
    summary: list[dict[str, Any]]
    worst: list[Path]
    progress: Progress

    @property
    def counts(self) -> dict[str, int]:
        """Runs per status (ok, diverged, invalid)."""
        return status_counts(self.rows)


def status_counts(rows: Sequence[Mapping[str, Any]]) -> dict[str, int]:
    """Runs per status."""
    out = {"ok": 0, "diverged": 0, "invalid": 0}
    for r in rows:
        out[str(r["status"])] = out.get(str(r["status"]), 0) + 1
    return out


def definition(plan: MonteCarloPlan) -> dict[str, Any]:
    """The study's definition as written to ``study.json``."""
    return {
        "scenario": plan.base.to_dict(),
        "vary": spec_texts(plan.specs),
        "seed": plan.seed,
        "n": plan.n,
    }


def summarise(
    rows: Sequence[Mapping[str, Any]], columns: Sequence[str] = METRIC_COLUMNS
) -> list[dict[str, Any]]:
    """Distribution of each metric over the finished runs (larger is worse for all).

    Returns
    -------
    list of dict
        ``metric, n, mean, std, min, p5, p25, p50, p75, p95, p99, max, worst_index``
        (``nan`` where no run finished).
    """
    ok = [r for r in rows if r["status"] == "ok"]
    out = []
    for col in columns:
        pairs = [(float(r[col]), int(r["index"])) for r in ok if _is_num(r[col])]
        finite = np.asarray([v for v, _ in pairs if math.isfinite(v)])
        entry: dict[str, Any] = {"metric": col, "n": len(pairs)}
        if pairs:
            vals = np.asarray([v for v, _ in pairs])
            worst = max(pairs, key=lambda p: p[0] if not math.isnan(p[0]) else -math.inf)
            entry["mean"] = float(np.mean(vals))
            with np.errstate(invalid="ignore"):  # inf values (never converged): nan
                entry["std"] = float(np.std(vals))
            entry["min"] = float(np.min(vals))
            for q in PERCENTILES:
                entry[f"p{q}"] = float(np.percentile(vals, q)) if finite.size else math.nan
            entry["max"] = worst[0]
            entry["worst_index"] = worst[1]
        else:
            for key in ("mean", "std", "min", *(f"p{q}" for q in PERCENTILES), "max"):
                entry[key] = math.nan
            entry["worst_index"] = -1
        out.append(entry)
    return out


def _is_num(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and not math.isnan(float(v))


def rank_worst(
    rows: Sequence[Mapping[str, Any]],
    by: str = "rms_joint_error_rad",
    k: int = 5,
    metrics: Sequence[str] = METRIC_COLUMNS,
) -> list[int]:
    """Indices of the ``k`` worst runs: diverged ones first (earliest first), then by ``by``.

    Raises
    ------
    StudyError
        ``by`` is not one of the ``metrics`` columns.
    """
    _check_rank_by(by, metrics)
    failed = sorted(
        (r for r in rows if r["status"] == "diverged"),
        key=lambda r: (float(r["stopped_at_s"]), int(r["index"])),
    )
    ok = sorted(
        (r for r in rows if r["status"] == "ok" and _is_num(r[by])),
        key=lambda r: (-float(r[by]), int(r["index"])),
    )
    return [int(r["index"]) for r in [*failed, *ok][: max(0, k)]]


def _check_rank_by(by: str, metrics: Sequence[str]) -> None:
    if by not in metrics:
        raise StudyError(f"--rank-by {by!r} is not a metric; choose one of {list(metrics)}")


def save_scenarios(
    plan: Plan, rows: Mapping[int, Mapping[str, Any]], indices: Sequence[int], folder: Path
) -> list[Path]:
    """Write the runs ``indices`` of ``plan`` as scenario TOML files ``run-<index>.toml``.

    The file holds everything a scenario can; a comment at its top gives the run's
    study seed, status and metrics, and the inputs a scenario cannot hold yet (initial
    joint error, disturbance phase offsets), which ``deltarobot run`` then leaves out.
    """
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for index in indices:
        prep = plan.prepare(index)
        if prep.job is None:
            continue
        job = prep.job
        row = rows.get(index, {})
        lines = [
            f"# run {index} of a study, seed {prep.seed}: status {row.get('status', '?')}",
        ]
        if row.get("reason"):
            lines.append(f"# {row['reason']}")
        for col in ("rms_joint_error_rad", "peak_torque_Nm", "chattering_Nm_per_s"):
            if _is_num(row.get(col)):
                lines.append(f"# {col} = {float(row[col]):.6g}")
        for key, value in prep.params.items():
            lines.append(f"# {key} = {value!r}")
        path = folder / f"run-{index}.toml"
        _store.atomic_write_text(path, "\n".join(lines) + "\n\n" + job.scenario.to_toml())
        paths.append(path)
    return paths


def write_summary(summary: Sequence[Mapping[str, Any]], path: Path) -> Path:
    """``summary.csv``."""
    return _store.write_table(summary, path, empty_header="metric")


def _fmt(v: Any, scale: float = 1.0) -> str:
    if not _is_num(v):
        return "–"
    x = float(v) * scale
    return "∞" if math.isinf(x) else f"{x:.4g}"


def report_markdown(
    base: Scenario,
    specs: Sequence[VarySpec],
    seed: int,
    rows: Sequence[Mapping[str, Any]],
    summary: Sequence[Mapping[str, Any]],
    worst: Sequence[Path],
    progress: Progress | None,
    figures: Sequence[Path] = (),
) -> str:
    """The study's ``report.md``."""
    from ..report.study_figures import label, unit

    counts = status_counts(rows)
    out = [
        f"# Monte Carlo study of `{base.name}`",
        "",
        f"- controller `{base.controller_name}`, plant `{base.plant.value}`, "
        f"{base.mode.value} control, {base.duration:g} s at dt = {base.dt:g} s",
        f"- {len(rows)} runs, study seed {seed}: {counts['ok']} finished, "
        f"{counts['diverged']} diverged, {counts.get('invalid', 0)} invalid",
        "- varied: " + (", ".join(f"`{t}`" for t in spec_texts(specs)) or "nothing (nominal)"),
    ]
    if progress is not None and progress.ran:
        out.append(f"- this session {progress.summary()}")
    out += [
        "",
        "## Metrics over the finished runs",
        "",
        "| metric | unit | mean | p5 | p50 | p95 | p99 | worst | worst run |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for e in summary:
        scale, name = unit(e["metric"])
        shown = label(e["metric"])
        out.append(
            f"| {shown} | {name} | {_fmt(e['mean'], scale)} | {_fmt(e['p5'], scale)} | "
            f"{_fmt(e['p50'], scale)} | {_fmt(e['p95'], scale)} | {_fmt(e['p99'], scale)} | "
            f"{_fmt(e['max'], scale)} | {e['worst_index']} |"
        )
    failed = [r for r in rows if r["status"] != "ok"]
    if failed:
        out += ["", "## Runs that did not finish", ""]
        for r in failed[:20]:
            out.append(f"- run {r['index']} (seed {r['seed']}): {r['reason']}")
        if len(failed) > 20:
            out.append(f"- … and {len(failed) - 20} more (see results.csv)")
    if worst:
        out += ["", "## Worst runs (rerun one with `deltarobot run FILE`)", ""]
        out += [f"- [`{p.name}`](worst/{p.name})" for p in worst]
    if figures:
        out += ["", "## Figures", ""]
        out += [f"![{p.stem}](figures/{p.name})" for p in figures]
    return "\n".join(out) + "\n"


def run_montecarlo(
    base: Scenario,
    n: int,
    seed: int = 0,
    vary: Sequence[str] | Sequence[VarySpec] = (),
    out: Path | str = "montecarlo",
    *,
    resume: bool = False,
    backend: Backend | None = None,
    chunk: int = DEFAULT_CHUNK,
    progress: bool = True,
    worst: int = 5,
    rank_by: str = "rms_joint_error_rad",
    figures: bool = True,
) -> MonteCarloResult:
    """Run a Monte Carlo study of ``base`` and write its files into ``out``.

    Parameters
    ----------
    base : Scenario
        The nominal scenario (analytic plant, built-in controller, duration >= 2.5 s).
    n : int
        Number of runs.
    seed : int
        Study seed; run ``i``'s parameters depend only on ``(seed, i)``.
    vary : sequence of str or VarySpec
        ``KEY=SPREAD`` options (see :mod:`deltarobot.studies.sampling`).
    out : path
        Study folder.
    resume : bool
        Complete the study already in ``out`` (same definition; ``n`` may be larger).
    backend : Backend, optional
        Where chunks run (default: this process).
    chunk : int
        Runs per batch.
    progress : bool
        Show a progress bar.
    worst : int
        How many worst runs to save as scenarios.
    rank_by : str
        Metric column that ranks the worst runs (after the diverged ones).
    figures : bool
        Draw the histograms and box plots.

    Returns
    -------
    MonteCarloResult

    Raises
    ------
    StudyError
        Bad ``vary`` (a list is needed: a single string is refused), ``seed`` (a whole
        number >= 0; ``1.5`` is refused, not truncated), ``n``, ``chunk`` or
        ``rank_by``; existing results without ``resume``; ``resume`` of a different
        study or a damaged ``study.json``.
    StudyLockedError
        Another process is running a study in ``out``.
    """
    specs = _specs(vary)
    seed = study_seed(seed)
    plan = MonteCarloPlan(base, specs, seed, n)
    metrics = metric_columns(plan)  # with the drive's when the scenario has one
    _check_rank_by(rank_by, metrics)
    folder = Path(out)
    with study_lock(folder):
        rows, prog = run_study(
            plan,
            folder,
            "montecarlo",
            definition(plan),
            resume=resume,
            backend=backend,
            chunk=chunk,
            progress=progress,
        )
        summary = summarise(rows, metrics)
        write_summary(summary, folder / "summary.csv")
        by_index = {int(r["index"]): r for r in rows}
        ranked = rank_worst(rows, rank_by, worst, metrics)
        worst_paths = save_scenarios(plan, by_index, ranked, folder / "worst")
        figs: list[Path] = []
        if figures:
            figs = draw_figures(rows, folder / "figures")
        _store.atomic_write_text(
            folder / "report.md",
            report_markdown(base, specs, seed, rows, summary, worst_paths, prog, figs),
        )
        return MonteCarloResult(folder, rows, summary, worst_paths, prog)


def _specs(vary: Sequence[str] | Sequence[VarySpec]) -> tuple[VarySpec, ...]:
    check_list(vary, "vary", "['mass_scale=0.1']")
    if all(isinstance(v, VarySpec) for v in vary):
        return tuple(v for v in vary if isinstance(v, VarySpec))
    if all(isinstance(v, str) for v in vary):
        return parse_vary([v for v in vary if isinstance(v, str)])
    raise StudyError("vary must be KEY=SPREAD strings or VarySpec objects, not a mixture")


def draw_figures(rows: Sequence[Mapping[str, Any]], folder: Path) -> list[Path]:
    """Histograms of the main metrics and per-joint box plots."""
    from ..report import study_figures as F

    groups = {
        "joint RMS error": [f"rms_joint_error_rad_{j}" for j in "123"],
        "max joint error": [f"max_joint_error_rad_{j}" for j in "123"],
        "end-effector RMS error": [f"rms_xyz_error_m_{a}" for a in "xyz"],
        "peak torque, t ≥ 2 s": [f"peak_steady_torque_Nm_{j}" for j in "123"],
        "RMS torque": [f"rms_torque_Nm_{j}" for j in "123"],
    }
    return [
        _store.atomic_figure(
            lambda: F.histograms(rows, HISTOGRAM_COLUMNS), folder / "histograms.png"
        ),
        _store.atomic_figure(lambda: F.boxplots(rows, groups), folder / "boxplots.png"),
    ]
