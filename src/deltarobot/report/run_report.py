"""Everything a run leaves on disk: data, figures and a short Markdown report."""

from __future__ import annotations

from pathlib import Path

from .. import run_folder
from ..scenarios import Scenario
from ..sim.result import SimulationResult
from . import drive_figures, figures
from .tables import (
    claims_not_applicable,
    claims_table,
    drive_section,
    markdown_table,
    metrics_rows,
    precision_claims,
)


def save_run(result: SimulationResult, scenario: Scenario, directory: str | Path) -> Path:
    """Write timeseries.csv, metrics.json, robot.json, scenario.toml, figures and report.md.

    A run with a drive (``result.current`` set) adds ``drive_currents.png``,
    ``drive_backlash.png`` and a drive section to the report.

    Returns the directory. Files are written whole or not at all (temporary + rename),
    so an interrupted run never leaves a half-written file behind.
    """
    out = result.save(directory)
    run_folder.write_text(out / run_folder.SCENARIO_FILE, scenario.to_toml())
    pngs = figures.run_figures(result, out)
    pngs += drive_figures.drive_figures(result, scenario.drive, out)
    header, rows = metrics_rows({result.info.get("controller", "run"): result.metrics})
    lines = [
        f"# Run of scenario `{scenario.name}`",
        "",
        scenario.description,
        "",
        f"Controller `{scenario.controller_name}` ({scenario.mode.value}, model "
        f"`{scenario.controller_model.value}`), plant `{scenario.plant.value}`, "
        f"{scenario.duration:g} s at dt = {scenario.dt:g} s; wall time "
        f"{result.info.get('wall_time_s', float('nan')):.2f} s.",
        "",
        *[f"**Note:** {note}.\n" for note in result.info.get("notes", [])],
        "## Metrics",
        "",
        markdown_table(header, rows),
        "",
        "Joint and XY RMS over t ≥ 2 s; convergence: every joint error below 5 mrad after it;"
        " chattering: mean total variation of τ per second over t ≥ 2 s.",
        "",
        "## The thesis's precision claims",
        "",
        (
            f"Not checked: {why}."
            if (why := claims_not_applicable(result.info))
            else claims_table(precision_claims(result.metrics))
        ),
        "",
        *drive_section(result.metrics, scenario.drive),
        "## Figures",
        "",
        *[f"![{p.stem}]({p.name})" for p in pngs],
        "",
    ]
    run_folder.write_text(out / "report.md", "\n".join(lines))
    return out
