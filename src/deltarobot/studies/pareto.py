"""Precision against chattering, per controller family: Pareto fronts over their gains.

A claim that one controller chatters less than another is fair only at equal
precision. :func:`run_pareto` sweeps, for each family, one or two of its key gains
(defaults in :data:`DEFAULT_GRIDS`, or ``--grid FAMILY.KEY=SPEC``) on the same Monte
Carlo samples, takes each gain point's mean joint RMS error and mean chattering index
over the samples (points where a sample diverged are left out), and keeps each
family's non-dominated points, its front. For every precision level ``r`` it then
compares the fronts: ``c_f(r)``, the least chattering family ``f`` reaches with RMS
``<= r``; the family with the least ``c_f(r)`` dominates at ``r``. ``pareto.md`` says
which family dominates over which range of RMS, and by how much.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .. import control
from ..scenarios import Scenario
from .backends import Backend
from .batch import DEFAULT_CHUNK
from .cost import CostWeights
from .errors import StudyError, check_list, study_seed
from .fronts import Dominance, dominance, front_curve, pareto_mask
from .lock import study_lock
from .sampling import parse_vary, spec_texts
from .series import refuse_kept_series
from .store import atomic_figure, atomic_write_text, check_fresh, write_definition
from .sweep import Axis, SweepResult, parse_axis, run_sweep

__all__ = [
    "DEFAULT_GRIDS",
    "Dominance",
    "ParetoResult",
    "dominance",
    "front_curve",
    "pareto_mask",
    "report_markdown",
    "run_pareto",
    "split_grids",
    "write_fronts",
]

#: the gains swept per family when no --grid names that family
DEFAULT_GRIDS: dict[str, tuple[str, ...]] = {
    "CSMC": ("lam=20:320:5:log", "k_s=0.25:8:4:log"),
    "ANFTSMC": ("k=80:1280:5:log", "epsilon=2.5e-4:8e-3:4:log"),
    "RNFTSMC": ("k=80:1280:5:log", "epsilon=2.5e-4:8e-3:4:log"),
    "PDGravity": ("kp=25:400:5:log", "kd=1.5:24:4:log"),
    "ComputedTorque": ("kp=225:3600:5:log", "kd=15:120:4:log"),
    # beyond the thesis: around the sets tuned on thesis-circle-drive
    "DOBCSMC": ("lam=12.5:200:5:log", "observer_bandwidth=15:120:4:log"),
    "DOBANFTSMC": ("k=75:1200:5:log", "observer_bandwidth=15:120:4:log"),
    "TDENFTSMC": ("k=125:2000:5:log", "filter_hz=20:160:4:log"),
    "SuperTwisting": ("lam=1.1:18:5:log", "k2=60:480:4:log"),
    "TVNFTSMC": ("k=32:512:5:log", "epsilon=2.5e-4:8e-3:4:log"),
}


@dataclass(frozen=True)
class ParetoResult:
    """Sweeps per family, their fronts and the dominance ranges."""

    #: the study folder
    out: Path
    #: the sweep of each family
    sweeps: dict[str, SweepResult]
    #: each family's front points (gains, RMS, chattering), by increasing RMS
    fronts: dict[str, list[dict[str, Any]]]
    #: the ranges of RMS where one family dominates (:func:`dominance`)
    dominance: list[Dominance]


def split_grids(families: Sequence[str], items: Sequence[str]) -> dict[str, tuple[Axis, ...]]:
    """``--grid FAMILY.KEY=SPEC`` options by family; defaults for families without one.

    Raises
    ------
    StudyError
        An option without ``FAMILY.``, a family not in ``families``, or more than two
        keys for one family.
    """
    given: dict[str, list[Axis]] = {}
    for item in items:
        head, sep, rest = item.partition(".")
        if not sep or "=" in head or head not in families:
            raise StudyError(
                f"--grid {item!r}: write FAMILY.KEY=SPEC with FAMILY one of {', '.join(families)}"
            )
        given.setdefault(head, []).append(parse_axis(rest))
    out: dict[str, tuple[Axis, ...]] = {}
    for fam in families:
        if fam in given:
            axes = tuple(given[fam])
        else:
            cls = type(control.get(fam)).__name__
            axes = tuple(parse_axis(t) for t in DEFAULT_GRIDS.get(cls, ()))
            if not axes:
                raise StudyError(f"no default grid for {fam!r}; give --grid {fam}.KEY=SPEC")
        if len(axes) > 2:
            raise StudyError(f"--grid: a front sweeps 1 or 2 gains of {fam!r}, got {len(axes)}")
        out[fam] = axes
    return out


def run_pareto(
    base: Scenario,
    controllers: Sequence[str] = ("anftsmc", "csmc"),
    grid: Sequence[str] = (),
    *,
    n_samples: int = 4,
    vary: Sequence[str] = (),
    seed: int = 0,
    out: Path | str = "pareto",
    resume: bool = False,
    backend: Backend | None = None,
    chunk: int = DEFAULT_CHUNK,
    progress: bool = True,
    figures: bool = True,
) -> ParetoResult:
    """Fronts of tracking RMS against chattering for each controller family.

    Parameters
    ----------
    base : Scenario
    controllers : sequence of str
        Built-in controller names (each a family with its named gain set as the base).
    grid : sequence of str
        ``FAMILY.KEY=SPEC`` options (see :mod:`deltarobot.studies.sweep`); families
        without one use :data:`DEFAULT_GRIDS`.
    n_samples, vary, seed, out, resume, backend, chunk, progress
        As :func:`deltarobot.studies.sweep.run_sweep`; every family sees the same samples.
    figures : bool
        Draw the fronts (and each sweep's heat maps).

    Raises
    ------
    StudyError
        Unknown controller, bad grid or vary option, or existing results without resume.
    """
    refuse_kept_series(backend, "pareto")
    check_list(controllers, "controllers", "['anftsmc', 'csmc']")
    check_list(grid, "grid", "['csmc.k_s=0.5:8:5:log']")
    check_list(vary, "vary", "['mass_scale=0.1']")
    seed = study_seed(seed)
    names = [c.strip() for c in controllers if c.strip()]
    unknown = [n for n in names if n not in control.NAMES]
    if unknown or not names:
        raise StudyError(
            f"--controllers: unknown {unknown or 'empty list'}; "
            f"choose from {', '.join(control.NAMES)}"
        )
    if len(set(names)) != len(names):
        raise StudyError("--controllers: a family is named twice")
    axes = split_grids(names, grid)
    folder = Path(out)
    with study_lock(folder):
        return _run(
            base,
            names,
            axes,
            n_samples,
            vary,
            seed,
            folder,
            resume,
            backend,
            chunk,
            progress,
            figures,
        )


def _run(
    base: Scenario,
    names: Sequence[str],
    axes: Mapping[str, Sequence[Axis]],
    n_samples: int,
    vary: Sequence[str],
    seed: int,
    folder: Path,
    resume: bool,
    backend: Backend | None,
    chunk: int,
    progress: bool,
    figures: bool,
) -> ParetoResult:
    """The fronts, with ``folder`` locked."""
    if not resume:
        for fam in names:
            check_fresh(folder / fam)
    write_definition(
        folder,
        "pareto",
        {
            "scenario": base.to_dict(),
            "controllers": list(names),
            "grid": {
                fam: [{"key": a.key, "values": list(a.values), "log": a.log} for a in axes[fam]]
                for fam in names
            },
            "samples": n_samples,
            "vary": spec_texts(parse_vary(vary)),
            "seed": seed,
        },
        resume=resume,
        ignore=(),
    )
    sweeps: dict[str, SweepResult] = {}
    for fam in names:
        sweeps[fam] = run_sweep(
            base,
            axes[fam],
            controller=fam,
            n_samples=n_samples,
            vary=vary,
            seed=seed,
            out=folder / fam,
            resume=resume,
            backend=backend,
            chunk=chunk,
            progress=progress,
            weights=CostWeights(),
            figures=figures,
        )
    fronts: dict[str, list[dict[str, Any]]] = {}
    curves: dict[str, tuple[ArrayLike, ArrayLike]] = {}
    plot: dict[str, tuple[ArrayLike, ArrayLike, ArrayLike]] = {}
    for fam, sw in sweeps.items():
        pts = [p for p in sw.points if p["diverged"] == 0.0]
        r = np.array([p["rms_joint_error_rad"] for p in pts], dtype=float)
        c = np.array([p["chattering_Nm_per_s"] for p in pts], dtype=float)
        mask = pareto_mask(r, c)
        fronts[fam] = sorted(
            (p for p, m in zip(pts, mask, strict=True) if m), key=lambda p: p["rms_joint_error_rad"]
        )
        curves[fam] = (r, c)
        plot[fam] = (r, c, mask)
    dom = dominance(curves)
    write_fronts(fronts, folder / "fronts.csv")
    fig = None
    if figures:
        from ..report.study_figures import pareto as draw

        fig = atomic_figure(
            lambda: draw(plot, title=f"Precision against chattering on {base.name}"),
            folder / "pareto.png",
        )
    result = ParetoResult(folder, sweeps, fronts, dom)
    atomic_write_text(
        folder / "pareto.md", report_markdown(base, result, axes, n_samples, vary, fig)
    )
    return result


def write_fronts(fronts: Mapping[str, Sequence[Mapping[str, Any]]], path: Path) -> Path:
    """``fronts.csv``: family, point, gains (as ``key=value;…``), RMS, chattering, cost."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(
        [
            "family",
            "point",
            "gains",
            "rms_joint_error_rad",
            "chattering_Nm_per_s",
            "peak_torque_Nm",
            "cost",
        ]
    )
    for fam, pts in fronts.items():
        for p in pts:
            gains = ";".join(f"{k}={p[k]!r}" for k in p if k not in _SUMMARY_KEYS)
            w.writerow(
                [
                    fam,
                    p["point"],
                    gains,
                    repr(p["rms_joint_error_rad"]),
                    repr(p["chattering_Nm_per_s"]),
                    repr(p["peak_torque_Nm"]),
                    repr(p["cost"]),
                ]
            )
    return atomic_write_text(path, buf.getvalue())


_SUMMARY_KEYS = {
    "point",
    "cost",
    "rms_joint_error_rad",
    "chattering_Nm_per_s",
    "peak_torque_Nm",
    "diverged",
    "samples",
}


def _gains_text(p: Mapping[str, Any]) -> str:
    return ", ".join(f"{k} = {p[k]:.4g}" for k in p if k not in _SUMMARY_KEYS)


def report_markdown(
    base: Scenario,
    result: ParetoResult,
    axes: Mapping[str, Sequence[Axis]],
    n_samples: int,
    vary: Sequence[str],
    figure: Path | None,
) -> str:
    """``pareto.md``: the fronts and which family dominates where."""
    out = [
        f"# Precision against chattering on `{base.name}`",
        "",
        f"Each family's gains were swept on the same {n_samples} Monte Carlo sample(s)"
        + (f" (varied: {', '.join(f'`{v}`' for v in vary)})" if vary else " (nominal)")
        + "; a gain point's RMS and chattering are means over the samples, and points "
        "where a sample diverged are left out. A family *dominates* at a precision r when "
        "the least chattering it reaches with RMS <= r is below every other family's.",
        "",
        "## Who dominates where",
        "",
    ]
    if not result.dominance:
        out.append("No gain point of any family finished on every sample.")
    for d in result.dominance:
        lo, hi = 1e3 * d.rms_low, 1e3 * d.rms_high
        if math.isinf(d.ratio_min):
            how = f"only `{d.winner}` reaches this precision"
        else:
            span = (
                f"{d.ratio_min:.3g}×"
                if math.isclose(d.ratio_min, d.ratio_max, rel_tol=0.005)
                else f"{d.ratio_min:.3g}× to "
                + ("∞" if math.isinf(d.ratio_max) else f"{d.ratio_max:.3g}×")
            )
            how = f"`{d.winner}` chatters less than `{d.runner_up}`, by {span}"
        out.append(f"- joint RMS {lo:.3g} – {hi:.3g} mrad: {how}")
    out += ["", "## Fronts", ""]
    for fam, pts in result.fronts.items():
        ax = ", ".join(f"`{a.key}` ({len(a.values)} values)" for a in axes[fam])
        sw = result.sweeps[fam]
        n_div = sum(1 for p in sw.points if p["diverged"] > 0)
        out += [
            f"### `{fam}` (swept {ax}; {len(sw.points)} points, {n_div} with a divergence)",
            "",
            "| gains | joint RMS [mrad] | chattering [N m/s] | peak τ [N m] |",
            "|---|---|---|---|",
        ]
        for p in pts:
            out.append(
                f"| {_gains_text(p)} | {1e3 * p['rms_joint_error_rad']:.4g} | "
                f"{p['chattering_Nm_per_s']:.4g} | {p['peak_torque_Nm']:.4g} |"
            )
        out.append("")
    if figure is not None:
        out += [f"![fronts]({figure.name})", ""]
    return "\n".join(out)
