"""Gain sweeps: a grid of gains, each point run on the same Monte Carlo samples.

``--grid KEY=SPEC`` gives one axis; ``SPEC`` is one of

* ``A:B:N`` — ``N`` points evenly spaced from ``A`` to ``B``;
* ``A:B:N:log`` — ``N`` points evenly spaced in ``log`` (``A, B > 0``);
* ``a,b,c`` — these values (``a`` alone: one value).

Keys are the controller's gain names or the shorthands ``epsilon`` and ``lambda``
(see :mod:`deltarobot.studies.gains`). The grid is the product of the axes, the first
axis varying slowest. The study folder gets ``results.csv`` (one row per point and
sample), ``points.csv`` (per point: gains, cost, mean RMS, chattering, peak torque,
diverged fraction), heat maps for two keys (lines for one), ``best.toml`` (the
scenario with the cheapest gains) and ``report.md``.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..budget import check_memory
from ..scenarios import Scenario
from . import store as _store
from .backends import Backend
from .batch import DEFAULT_CHUNK
from .box import edge_warning, grid_edges
from .cost import CostWeights, point_summary
from .errors import StudyError, check_list, study_seed
from .gains import base_controller, check_keys, scenario_with_gains
from .lock import study_lock
from .plans import GainPlan
from .runner import Progress, run_study
from .sampling import VarySpec, parse_number, parse_vary, spec_texts


@dataclass(frozen=True)
class Axis:
    """One grid axis: a gain key and its values (``log``: spaced in log)."""

    key: str
    values: tuple[float, ...]
    log: bool = False


#: about what one grid point takes while a sweep runs (its gains, its row of results)
POINT_BYTES = 2048


def parse_axis(text: str) -> Axis:
    """Parse one ``--grid KEY=SPEC`` (see the module docstring).

    Raises
    ------
    StudyError
        Bad syntax, fewer than one point, ``A > B``, or a log axis that is not > 0.
    """
    if "=" not in text:
        raise StudyError(f"--grid {text!r}: expected KEY=A:B:N, KEY=A:B:N:log or KEY=a,b,c")
    key, _, spec = (s.strip() for s in text.partition("="))
    if not key:
        raise StudyError(f"--grid {text!r}: the gain key is missing")
    if ":" in spec:
        parts = spec.split(":")
        log = len(parts) == 4 and parts[3].strip() == "log"
        if len(parts) not in (3, 4) or (len(parts) == 4 and not log):
            raise StudyError(
                f"--grid {key}={spec}: expected A:B:N or A:B:N:log (N points from A to B)"
            )
        a = parse_number(parts[0], f"--grid {key} start")
        b = parse_number(parts[1], f"--grid {key} end")
        try:
            n = int(parts[2])
        except ValueError:
            raise StudyError(
                f"--grid {key}={spec}: N = {parts[2]!r} is not a whole number"
            ) from None
        if n < 1:
            raise StudyError(f"--grid {key}={spec}: N must be >= 1, got {n}")
        check_memory(8 * n, f"--grid {key}={spec}", "give fewer points N")
        if a > b:
            raise StudyError(f"--grid {key}={spec}: the start A must be <= the end B")
        if log:
            if not a > 0:
                raise StudyError(f"--grid {key}={spec}: a log axis needs A > 0")
            values = np.geomspace(a, b, n) if n > 1 else np.array([a])
        else:
            values = np.linspace(a, b, n) if n > 1 else np.array([a])
        return Axis(key, tuple(float(v) for v in values), log)
    values_list = [parse_number(v, f"--grid {key} value") for v in spec.split(",") if v.strip()]
    if not values_list:
        raise StudyError(f"--grid {key}=: give at least one value")
    return Axis(key, tuple(values_list))


def parse_grid(items: Sequence[str]) -> tuple[Axis, ...]:
    """Parse every ``--grid`` option; a key may appear once.

    Raises
    ------
    StudyError
        As :func:`parse_axis`, no axis, or a repeated key.
    """
    axes = tuple(parse_axis(t) for t in items)
    if not axes:
        raise StudyError("give at least one --grid KEY=SPEC")
    n = math.prod(len(a.values) for a in axes)
    check_memory(POINT_BYTES * n, f"a --grid of {n:,} points", "give fewer points per axis")
    keys = [a.key for a in axes]
    dup = sorted({k for k in keys if keys.count(k) > 1})
    if dup:
        raise StudyError(f"--grid: key(s) {dup} given more than once")
    return axes


def grid_points(axes: Sequence[Axis]) -> list[dict[str, float]]:
    """The product of the axes, the first varying slowest."""
    return [
        dict(zip([a.key for a in axes], combo, strict=True))
        for combo in itertools.product(*(a.values for a in axes))
    ]


@dataclass(frozen=True)
class SweepResult:
    """What a sweep wrote and found.

    Attributes
    ----------
    out : Path
    rows : list of dict
        Every run (point × sample), by index.
    points : list of dict
        Per point: ``point``, its gains, ``cost``, mean ``rms_joint_error_rad``,
        ``chattering_Nm_per_s``, max ``peak_torque_Nm``, ``diverged`` fraction.
    best : int
        The point with the least cost (-1 if none finished).
    progress : Progress
    """

    out: Path
    rows: list[dict[str, Any]]
    points: list[dict[str, Any]]
    best: int
    progress: Progress


def summarise_points(
    plan: GainPlan, rows: Sequence[Mapping[str, Any]], weights: CostWeights
) -> list[dict[str, Any]]:
    """Per gain point: its gains and :func:`~deltarobot.studies.cost.point_summary`."""
    by_point: dict[int, list[Mapping[str, Any]]] = {}
    for r in rows:
        by_point.setdefault(int(r["point"]), []).append(r)
    out = []
    for p in range(len(plan.points)):
        runs = by_point.get(p, [])
        if not runs:
            continue
        summary = point_summary(runs, plan.base.duration, plan.base.effective_torque_limit, weights)
        out.append({"point": p, **plan.point(p), **summary, "samples": len(runs)})
    return out


def write_points(points: Sequence[Mapping[str, Any]], path: Path) -> Path:
    """``points.csv``."""
    return _store.write_table(points, path, empty_header="point")


def definition(plan: GainPlan, axes: Sequence[Axis], weights: CostWeights) -> dict[str, Any]:
    """The sweep's definition as written to ``study.json``."""
    return {
        "scenario": plan.base.to_dict(),
        "controller": plan.controller_name,
        "gains": repr(plan.controller.gains),
        "grid": [{"key": a.key, "values": list(a.values), "log": a.log} for a in axes],
        "vary": spec_texts(plan.specs),
        "seed": plan.seed,
        "samples": plan.n_samples,
        "weights": dataclasses.asdict(weights),
    }


def make_plan(
    base: Scenario,
    controller: str | None,
    points: Sequence[Mapping[str, float]],
    specs: Sequence[VarySpec],
    seed: int,
    n_samples: int,
) -> GainPlan:
    """A :class:`GainPlan` for ``controller`` (default the scenario's own) on ``base``.

    Raises
    ------
    StudyError
        Unknown controller or gain key, or a base that cannot run as a study.
    """
    name, ctrl = base_controller(base, controller)
    if points:
        check_keys(ctrl, name, points[0])
    return GainPlan.from_points(base, name, ctrl, points, specs, seed, n_samples)


def run_sweep(
    base: Scenario,
    grid: Sequence[str] | Sequence[Axis],
    *,
    controller: str | None = None,
    n_samples: int = 1,
    vary: Sequence[str] = (),
    seed: int = 0,
    out: Path | str = "sweep",
    resume: bool = False,
    backend: Backend | None = None,
    chunk: int = DEFAULT_CHUNK,
    progress: bool = True,
    weights: CostWeights | None = None,
    figures: bool = True,
) -> SweepResult:
    """Run a gain sweep of ``base`` and write its files into ``out``.

    Parameters
    ----------
    base : Scenario
    grid : sequence of str or Axis
        ``KEY=SPEC`` options (see the module docstring).
    controller : str, optional
        Built-in controller whose named gain set is the base of every point; default
        the scenario's own controller and gains.
    n_samples : int
        Monte Carlo samples per point (sample 0 is the nominal scenario if ``vary`` is
        empty; every point sees the same samples).
    vary : sequence of str
        ``--vary`` options of the samples.
    seed, out, resume, backend, chunk, progress
        As :func:`deltarobot.studies.montecarlo.run_montecarlo`.
    weights : CostWeights, optional
        Cost weights (see :mod:`deltarobot.studies.cost`).
    figures : bool
        Draw the heat maps (two keys) or lines (one key).

    Raises
    ------
    StudyError
        A bad grid, key, vary option or count; existing results without ``resume``.
    """
    check_list(grid, "grid", "['k_s=1:8:4']")
    if grid and all(isinstance(a, Axis) for a in grid):
        axes = tuple(a for a in grid if isinstance(a, Axis))
    else:
        axes = parse_grid([str(a) for a in grid])
    specs = parse_vary(vary)
    w = weights or CostWeights()
    plan = make_plan(base, controller, grid_points(axes), specs, study_seed(seed), n_samples)
    folder = Path(out)
    with study_lock(folder):
        rows, prog = run_study(
            plan,
            folder,
            "sweep",
            definition(plan, axes, w),
            resume=resume,
            backend=backend,
            chunk=chunk,
            progress=progress,
            ignore=(),
        )
        points = summarise_points(plan, rows, w)
        write_points(points, folder / "points.csv")
        finite = [p for p in points if math.isfinite(p["cost"]) and p["diverged"] < 1.0]
        best = min(finite, key=lambda p: p["cost"])["point"] if finite else -1
        if best >= 0:
            sc = scenario_with_gains(base, plan.controller_name, plan.controller, plan.point(best))
            _store.atomic_write_text(
                folder / "best.toml",
                f"# best point {best} of the sweep in {folder}: gains {plan.point(best)}\n\n"
                + sc.to_toml(),
            )
        figs = draw_figures(axes, points, folder / "figures") if figures else []
        report = report_markdown(plan, axes, points, best, prog, figs)
        edges = grid_edges(axes, plan.point(best)) if best >= 0 else []
        if edge := edge_warning("sweep", edges, "--grid"):
            report += f"\n**Warning:** {edge}.\n"
        _store.atomic_write_text(folder / "report.md", report)
        return SweepResult(folder, rows, points, int(best), prog)


def _matrix(axes: Sequence[Axis], points: Sequence[Mapping[str, Any]], col: str) -> np.ndarray:
    z = np.full((len(axes[1].values), len(axes[0].values)), np.nan)
    for p in points:
        ix = axes[0].values.index(p[axes[0].key])
        iy = axes[1].values.index(p[axes[1].key])
        if p["diverged"] < 1.0:
            z[iy, ix] = float(p[col])
    return z


def draw_figures(
    axes: Sequence[Axis], points: Sequence[Mapping[str, Any]], folder: Path
) -> list[Path]:
    """Heat maps over the first two axes (other axes at their first value) or lines."""
    from ..report import study_figures as F

    if not points:
        return []
    if len(axes) == 1:
        a = axes[0]
        ordered = sorted(points, key=lambda p: p[a.key])
        series = {
            "joint RMS [mrad]": [1e3 * p["rms_joint_error_rad"] for p in ordered],
            "chattering [N m/s]": [p["chattering_Nm_per_s"] for p in ordered],
            "peak τ [N m]": [p["peak_torque_Nm"] for p in ordered],
            "cost": [p["cost"] for p in ordered],
        }
        x = [p[a.key] for p in ordered]
        return [
            _store.atomic_figure(
                lambda: F.sweep_lines(x, series, xlabel=a.key, log_x=a.log),
                folder / "sweep.png",
            )
        ]
    first = {a.key: a.values[0] for a in axes[2:]}
    sub = [p for p in points if all(p[k] == v for k, v in first.items())]
    figs = []
    for col, label, scale in (
        ("rms_joint_error_rad", "joint RMS error [mrad]", 1e3),
        ("chattering_Nm_per_s", "chattering index [N m/s]", 1.0),
        ("cost", "cost", 1.0),
    ):
        z = _matrix(axes, sub, col) * scale

        def draw(z: np.ndarray = z, label: str = label) -> Any:
            return F.heatmap(
                axes[0].values,
                axes[1].values,
                z,
                xlabel=axes[0].key,
                ylabel=axes[1].key,
                title=f"{label} (mean over samples)",
                colorbar=label,
                log_color=True,
            )

        figs.append(_store.atomic_figure(draw, folder / f"heatmap-{col}.png"))
    return figs


def report_markdown(
    plan: GainPlan,
    axes: Sequence[Axis],
    points: Sequence[Mapping[str, Any]],
    best: int,
    progress: Progress | None,
    figures: Sequence[Path] = (),
) -> str:
    """The sweep's ``report.md``."""
    keys = [a.key for a in axes]
    out = [
        f"# Gain sweep of `{plan.controller_name}` on `{plan.base.name}`",
        "",
        "- grid: " + ", ".join(f"`{a.key}` ({len(a.values)} values)" for a in axes),
        f"- {plan.n_samples} Monte Carlo sample(s) per point, seed {plan.seed}; varied: "
        + (", ".join(f"`{t}`" for t in spec_texts(plan.specs)) or "nothing"),
        "- cost: see docs/studies.md (mean over samples of RMS/1 mrad + 0.05 chattering "
        "+ torque-limit and divergence penalties, by default)",
    ]
    if progress is not None and progress.ran:
        out.append(f"- this session {progress.summary()}")
    if best >= 0:
        out.append(
            f"- least cost: point {best}, "
            + ", ".join(f"{k} = {plan.point(best)[k]:.4g}" for k in keys)
            + " (`best.toml`)"
        )
    out += [
        "",
        "| point | " + " | ".join(keys) + " | cost | RMS [mrad] | chattering [N m/s] | "
        "peak τ [N m] | diverged |",
        "|---" * (len(keys) + 6) + "|",
    ]
    for p in points:
        out.append(
            f"| {p['point']} | "
            + " | ".join(f"{p[k]:.4g}" for k in keys)
            + f" | {p['cost']:.4g} | {1e3 * p['rms_joint_error_rad']:.4g} | "
            f"{p['chattering_Nm_per_s']:.4g} | {p['peak_torque_Nm']:.4g} | "
            f"{100 * p['diverged']:.0f} % |"
        )
    if figures:
        out += ["", *(f"![{f.stem}](figures/{f.name})" for f in figures)]
    return "\n".join(out) + "\n"
