"""``report.html`` of ``deltarobot run``, ``compare`` and ``montecarlo``.

Each builds a page payload (:mod:`.payload`) and writes it with :func:`.page.write_report_html`.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from ..errors import ResultWarning
from ..scenarios import Scenario
from ..sim import simulate
from ..sim.result import SimulationResult
from ..trajectories.registry import name_of
from .page import WebDependencyError, write_report_html
from .payload import MAX_FRAMES, page_payload, run_payload

REPORT_FILE = "report.html"


def simulate_quietly(scenario: Scenario) -> SimulationResult:
    """``simulate(scenario)`` without its :class:`~deltarobot.errors.ResultWarning`: the
    pages show ``info["notes"]``, which hold the same text."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ResultWarning)
        return simulate(scenario)


def trajectory_label(scenario: Scenario) -> str:
    """The trajectory's built-in name, else its class name."""
    try:
        return name_of(scenario.trajectory)
    except ValueError:
        return type(scenario.trajectory).__name__


def describe(scenario: Scenario, controller: bool = True) -> str:
    """One line: controller (unless not ``controller``), plant, trajectory, duration, step."""
    head = (
        f"controller {scenario.controller_name} ({scenario.mode.value}, model "
        f"{scenario.controller_model.value}), "
        if controller
        else f"{scenario.mode.value} control, model {scenario.controller_model.value}, "
    )
    return (
        f"{head}plant {scenario.plant.value}, trajectory {trajectory_label(scenario)}, "
        f"{scenario.duration:g} s at dt = {scenario.dt:g} s"
    )


def run_page(
    result: SimulationResult,
    scenario: Scenario,
    max_points: int | None = None,
    max_frames: int = MAX_FRAMES,
) -> dict[str, Any]:
    """The page of one run of ``scenario`` (``max_points``, ``max_frames``: as
    :func:`.payload.run_payload`)."""
    label = scenario.controller_name
    notes = [str(n) for n in result.info.get("notes", ())]
    return page_payload(
        [run_payload(result, label, max_points=max_points, max_frames=max_frames)],
        title=f"deltarobot run: {scenario.name}",
        subtitle=describe(scenario),
        notes=notes,
    )


def write_run_report(result: SimulationResult, scenario: Scenario, folder: str | Path) -> Path:
    """Write ``folder/report.html`` for one run; its path."""
    return write_report_html(run_page(result, scenario), Path(folder) / REPORT_FILE)


def html_or_note(write: Callable[..., Path], *args: Any) -> str:
    """Call one of the writers here; the line a command prints: where report.html is, or
    why it was not written (Plotly, the ``web`` extra, is not installed)."""
    try:
        return f"  interactive report: {write(*args)}"
    except WebDependencyError as exc:
        return f"  note: no report.html: {exc}"


def write_compare_report(
    results: Mapping[str, SimulationResult], folder: str | Path, title: str
) -> Path:
    """Write ``folder/report.html`` for a comparison of ``title`` (``scenario `x```, or
    the saved runs): one tab per run, the metrics of all in one table."""
    runs = [run_payload(r, name) for name, r in results.items()]
    page = page_payload(
        runs,
        title=f"deltarobot compare: {title.replace('`', '')}",
        subtitle=f"{len(results)} runs: {', '.join(results)}; pick one with the tabs",
    )
    return write_report_html(page, Path(folder) / REPORT_FILE)


def write_folders_report(folder: str | Path, title: str) -> Path:
    """Write ``folder/report.html`` for the run folders right under ``folder`` (those
    with a ``timeseries.csv``, e.g. ``deltarobot cycle``'s ``closed-loop/<controller>``),
    one tab each, read back with :func:`deltarobot.sim.result.load_run`.

    Raises
    ------
    ValueError
        ``folder`` holds no run folder.
    """
    from ..run_folder import TIMESERIES_FILE
    from ..sim.result import load_run

    found = sorted(p for p in Path(folder).iterdir() if (p / TIMESERIES_FILE).is_file())
    if not found:
        raise ValueError(f"{folder} holds no run folder (none has a {TIMESERIES_FILE})")
    return write_compare_report({p.name: load_run(p) for p in found}, folder, title)


#: worst runs of a Monte Carlo study simulated again for its report.html
MONTECARLO_TABS = 3


def write_montecarlo_report(
    summary: Sequence[Mapping[str, Any]],
    worst: Sequence[Path],
    scenario: Scenario,
    folder: str | Path,
    n_runs: int,
) -> Path:
    """Write ``folder/report.html`` for a Monte Carlo study: the summary of every metric
    and up to :data:`MONTECARLO_TABS` of the ``worst`` runs (their scenario files),
    simulated again, as tabs (the nominal ``scenario`` when there are none)."""
    from ..report.study_figures import label, unit
    from ..scenarios import load_scenario

    keys = ("mean", "p5", "p50", "p95", "max")
    rows = []
    for e in summary:
        scale, name = unit(str(e["metric"]))
        rows.append(
            [label(str(e["metric"])), name]
            + [f"{float(e[k]) * scale:.4g}" if e.get("n") else "–" for k in keys]
            + [str(e.get("worst_index", ""))]
        )
    picked = {f"worst: {p.stem}": load_scenario(p) for p in list(worst)[:MONTECARLO_TABS]}
    runs = picked or {"nominal": scenario}
    page = page_payload(
        [run_payload(simulate_quietly(sc), tab) for tab, sc in runs.items()],
        title=f"deltarobot montecarlo: {scenario.name}",
        subtitle=f"{n_runs} runs; {describe(scenario)}",
        tables=[
            {
                "caption": "Monte Carlo summary",
                "header": ["metric", "unit", *keys[:-1], "worst", "worst run"],
                "rows": rows,
            }
        ],
    )
    return write_report_html(page, Path(folder) / REPORT_FILE)
