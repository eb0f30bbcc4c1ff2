"""Gain tuning: minimise the study cost over log-gains with scipy.optimize.

The search variables are ``u = log(g)`` for the chosen gain keys, inside bounds
(default a factor 10 either side of the starting gains, ``--bounds KEY=A:B`` to set
them); one evaluation runs the gains on the same ``M`` Monte Carlo samples (common
random numbers, so evaluations differ by the gains only) as one batch and returns the
cost of :mod:`deltarobot.studies.cost`. The budget is the number of evaluations
(``M`` runs each).

* ``nelder-mead`` (default): :func:`scipy.optimize.minimize` from the starting gains
  with an initial simplex of a factor 2 per key; never returns worse than the start.
* ``differential-evolution``: :func:`scipy.optimize.differential_evolution`,
  vectorised, so a whole population runs as one batch; seeded by the study seed and
  started from a population that includes the starting gains.

Outputs in the folder: ``evaluations.csv`` (each evaluation as it finishes: gains and
cost terms), ``tuned.toml`` (the scenario with the best gains in
``[controller.gains]``, for ``deltarobot run``), ``gains.toml`` (the ``[controller]``
table alone), ``report.md`` and ``figures/tuning.png``.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import tomli_w

from .._validate import integer
from ..budget import check_memory
from ..scenarios import Scenario
from ..sim.spec import half_step_reference
from . import store as _store
from .backends import Backend, LocalBackend
from .batch import DEFAULT_CHUNK
from .box import edge_keys, edge_warning, parse_bounds
from .cost import CostWeights
from .errors import StudyError, check_list, study_seed
from .gains import DEFAULT_KEYS, base_controller, check_keys, gain_value, scenario_with_gains
from .lock import study_lock
from .objective import Objective
from .plans import ROW_BYTES, GainPlan
from .sampling import parse_vary, spec_texts
from .series import refuse_kept_series

METHODS = ("nelder-mead", "differential-evolution")

#: the fixed settings of each method's search (the budget sets the rest)
_SEARCH_SETTINGS: dict[str, dict[str, Any]] = {
    "nelder-mead": {"xatol": 1e-3, "fatol": 1e-6},
    "differential-evolution": {
        "polish": False,
        "vectorized": True,
        "updating": "deferred",
        "tol": 0.0,
    },
}

EVAL_COLUMNS = ["cost", "rms_joint_error_rad", "chattering_Nm_per_s", "peak_torque_Nm", "diverged"]


@dataclass(frozen=True)
class TuneResult:
    """What a tuning run found.

    Attributes
    ----------
    out : Path
    keys : tuple of str
    start_gains, best_gains : dict
        Gains at the start and the best found.
    start_cost, best_cost : float
    evaluations : list of dict
        Every evaluation: ``index``, the gains, ``cost`` and its terms.
    scenario : Scenario
        ``base`` with the best gains (what ``tuned.toml`` holds).
    wall_s : float
    """

    out: Path
    keys: tuple[str, ...]
    start_gains: dict[str, float]
    start_cost: float
    best_gains: dict[str, float]
    best_cost: float
    evaluations: list[dict[str, Any]]
    scenario: Scenario
    wall_s: float


def run_tune(
    base: Scenario,
    *,
    controller: str | None = None,
    keys: Sequence[str] | None = None,
    bounds: Sequence[str] | Mapping[str, tuple[float, float]] = (),
    n_samples: int = 4,
    vary: Sequence[str] = (),
    seed: int = 0,
    budget: int = 40,
    method: str = "nelder-mead",
    out: Path | str = "tune",
    backend: Backend | None = None,
    chunk: int = DEFAULT_CHUNK,
    progress: bool = True,
    weights: CostWeights | None = None,
    figures: bool = True,
) -> TuneResult:
    """Search gains of ``controller`` that minimise the cost over Monte Carlo samples.

    Parameters
    ----------
    base : Scenario
    controller : str, optional
        Built-in controller whose named gain set is the start; default the scenario's
        own controller and gains.
    keys : sequence of str, optional
        Gains to tune (default :data:`DEFAULT_KEYS` of the controller's class).
    bounds : sequence of str or mapping
        ``KEY=A:B`` per key (default ``start / 10 : start * 10``).
    n_samples : int
        Monte Carlo samples per evaluation.
    vary : sequence of str
        ``--vary`` options of the samples.
    seed : int
        Study seed (samples, and the differential-evolution population).
    budget : int
        Most cost evaluations (each ``n_samples`` runs), >= 2.
    method : str
        One of :data:`METHODS`.
    out, backend, chunk, progress
        As :func:`deltarobot.studies.montecarlo.run_montecarlo`.
    weights : CostWeights, optional
        Cost weights.
    figures : bool
        Draw the cost history.

    Returns
    -------
    TuneResult

    Raises
    ------
    StudyError
        Unknown method, key or bound, a budget < 2, starting gains outside the bounds
        or not > 0, or existing results in ``out``.
    """
    refuse_kept_series(backend, "tune")
    if method not in METHODS:
        raise StudyError(f"--method {method!r} is not known; choose one of {', '.join(METHODS)}")
    integer(budget, "--budget", low=2, error=StudyError)
    n = integer(n_samples, "--samples", low=1, error=StudyError)
    check_memory(ROW_BYTES * n, f"an evaluation of {n:,} samples", "give fewer --samples")
    seed = study_seed(seed)
    check_list(keys, "keys", "['k_s', 'lambda']")
    check_list(bounds, "bounds", "['k_s=0.5:8']")
    name, ctrl = base_controller(base, controller)
    tuned_keys, start, lo, hi = _search_space(ctrl, name, keys, bounds)
    specs = parse_vary(vary)
    w = weights or CostWeights()
    folder = Path(out)
    box = {k: [math.exp(a), math.exp(b)] for k, a, b in zip(tuned_keys, lo, hi, strict=True)}
    definition = {
        "scenario": base.to_dict(),
        "controller": name,
        "keys": list(tuned_keys),
        "bounds": box,
        "samples": n_samples,
        "vary": spec_texts(specs),
        "seed": seed,
        "budget": budget,
        "method": method,
        "weights": dataclasses.asdict(w),
    }
    # the base, its path and the samples checked before the folder is touched: a refused
    # study leaves no study.json behind (tune has no --resume to pick it up)
    half_step_reference(base)
    GainPlan.from_points(base, name, ctrl, [start], specs, int(seed), int(n_samples))
    with study_lock(folder):
        _store.write_definition(folder, "tune", definition, resume=False, ignore=())
        store = _store.ResultStore(
            folder / "evaluations.csv", ["index", *tuned_keys, *EVAL_COLUMNS], resume=False
        )
        backend = backend or LocalBackend()
        obj = Objective(
            base,
            name,
            ctrl,
            tuned_keys,
            specs,
            int(seed),
            int(n_samples),
            w,
            backend,
            chunk,
            store,
            budget,
            progress,
        )
        u0 = np.log([start[k] for k in tuned_keys])
        t0 = time.perf_counter()
        try:
            start_cost = obj(u0)
            _minimise(obj, method, u0, lo, hi, budget, int(seed))
        finally:
            obj.bar.close()
        wall = time.perf_counter() - t0
        return _write_outputs(
            folder,
            base,
            name,
            ctrl,
            obj.evaluations,
            start,
            start_cost,
            method,
            n_samples,
            figures,
            wall,
            box,
        )


def _write_outputs(
    folder: Path,
    base: Scenario,
    name: str,
    ctrl: Any,
    evals: list[dict[str, Any]],
    start: dict[str, float],
    start_cost: float,
    method: str,
    n_samples: int,
    figures: bool,
    wall: float,
    box: Mapping[str, Sequence[float]],
) -> TuneResult:
    """``tuned.toml``, ``gains.toml``, the figure and ``report.md`` (with a warning when the
    best gains lie on the edge of ``box``, the bounds); the result."""
    tuned_keys = tuple(start)
    best = min(evals, key=lambda e: (e["cost"], e["index"]))
    best_gains = {k: float(best[k]) for k in tuned_keys}
    tuned = scenario_with_gains(base, name, ctrl, best_gains)
    edge = edge_warning("tune", edge_keys(best_gains, box), "--bounds")
    header = (
        f"# tuned by `deltarobot tune` ({method}, {len(evals)} evaluations x {n_samples} "
        f"samples): cost {best['cost']:.6g}, start {start_cost:.6g}\n"
    )
    _store.atomic_write_text(folder / "tuned.toml", header + "\n" + tuned.to_toml())
    _store.atomic_write_text(
        folder / "gains.toml",
        header + "\n" + tomli_w.dumps({"controller": tuned.to_dict()["controller"]}),
    )
    figs: list[Path] = []
    if figures:
        from ..report.study_figures import tuning_history

        costs = [e["cost"] for e in evals]
        figs = [
            _store.atomic_figure(
                lambda: tuning_history(costs, start=start_cost),
                folder / "figures" / "tuning.png",
            )
        ]
    result = TuneResult(
        folder, tuned_keys, start, start_cost, best_gains, float(best["cost"]), evals, tuned, wall
    )
    report = report_markdown(result, name, method, n_samples, figs)
    report += f"\n**Warning:** {edge}.\n" if edge else ""
    _store.atomic_write_text(folder / "report.md", report)
    return result


def _search_space(
    ctrl: Any,
    name: str,
    keys: Sequence[str] | None,
    bounds: Sequence[str] | Mapping[str, tuple[float, float]],
) -> tuple[tuple[str, ...], dict[str, float], list[float], list[float]]:
    """The tuned keys, their starting gains and the log-bounds ``lo``, ``hi`` of each."""
    tuned_keys = tuple(keys) if keys else DEFAULT_KEYS.get(type(ctrl).__name__, ())
    if not tuned_keys:
        raise StudyError(f"give the gains to tune with --gains for controller {name!r}")
    check_keys(ctrl, name, tuned_keys)
    bnd = dict(bounds) if isinstance(bounds, Mapping) else parse_bounds(bounds)
    check_keys(ctrl, name, bnd)
    extra = sorted(set(bnd) - set(tuned_keys))
    if extra:
        raise StudyError(f"--bounds for {extra}, which are not tuned (--gains {tuned_keys})")
    start = {k: gain_value(ctrl, k) for k in tuned_keys}
    lo, hi = [], []
    for k in tuned_keys:
        if not start[k] > 0:
            raise StudyError(f"the starting gain {k} = {start[k]!r} must be > 0 (log search)")
        a, b = bnd.get(k, (start[k] / 10.0, start[k] * 10.0))
        if not a <= start[k] <= b:
            raise StudyError(f"the starting gain {k} = {start[k]:.4g} is outside --bounds {a}:{b}")
        lo.append(math.log(a))
        hi.append(math.log(b))
    return tuned_keys, start, lo, hi


def _minimise(
    obj: Objective,
    method: str,
    u0: np.ndarray,
    lo: list[float],
    hi: list[float],
    budget: int,
    seed: int,
) -> None:
    """Run the search of ``method`` on ``obj`` (which records every evaluation)."""
    from scipy import optimize

    d = len(u0)
    if method == "nelder-mead":
        simplex = np.tile(u0, (d + 1, 1))
        for i in range(d):
            step = math.log(2.0)
            simplex[i + 1, i] += step if u0[i] + step <= hi[i] else -step
        optimize.minimize(
            obj,
            u0,
            method="Nelder-Mead",
            bounds=list(zip(lo, hi, strict=True)),
            options={
                "maxfev": budget - 1,
                "initial_simplex": simplex,
                **_SEARCH_SETTINGS[method],
            },
        )
    else:
        popsize = max(4, min(15, (budget - 1) // (2 * d) or 1))
        maxiter = max(1, (budget - 1) // (popsize * d) - 1)
        optimize.differential_evolution(
            obj.vectorised,
            list(zip(lo, hi, strict=True)),
            popsize=popsize,
            maxiter=maxiter,
            seed=seed,
            x0=u0,
            **_SEARCH_SETTINGS[method],
        )


def report_markdown(
    result: TuneResult, name: str, method: str, n_samples: int, figures: Sequence[Path] = ()
) -> str:
    """The tuning run's ``report.md``."""
    start = next(e for e in result.evaluations if e["index"] == 0)
    best = min(result.evaluations, key=lambda e: (e["cost"], e["index"]))
    rows = []
    for label, e in (("start", start), ("best", best)):
        rows.append(
            f"| {label} | "
            + " | ".join(f"{float(e[k]):.5g}" for k in result.keys)
            + f" | {e['cost']:.5g} | {1e3 * e['rms_joint_error_rad']:.4g} | "
            f"{e['chattering_Nm_per_s']:.4g} | {e['peak_torque_Nm']:.4g} | "
            f"{100 * e['diverged']:.0f} % |"
        )
    out = [
        f"# Tuning `{name}` on `{result.scenario.name}`",
        "",
        f"- method {method}, {len(result.evaluations)} evaluations of {n_samples} sample(s) "
        f"in {result.wall_s:.1f} s",
        f"- cost {result.start_cost:.5g} at the start, {result.best_cost:.5g} tuned",
        "",
        "| | " + " | ".join(result.keys) + " | cost | RMS [mrad] | chattering [N m/s] | "
        "peak τ [N m] | diverged |",
        "|---" * (len(result.keys) + 6) + "|",
        *rows,
        "",
        "Rerun the tuned scenario with `deltarobot run tuned.toml`.",
    ]
    if figures:
        out += ["", *(f"![{f.stem}](figures/{f.name})" for f in figures)]
    return "\n".join(out) + "\n"
