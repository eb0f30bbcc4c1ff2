"""``deltarobot run``, ``compare`` and ``scenarios``: the thesis experiment and its variants."""

from __future__ import annotations

import argparse
import warnings
from pathlib import Path
from typing import Any

from .. import control
from ..errors import ResultWarning, ScenarioError
from ..report.tables import (
    claims_not_applicable,
    metrics_rows,
    metrics_text,
    precision_claims,
    text_table,
)
from ..scenarios import Scenario, builtin_names, load_scenario
from ..sim import SimulationResult, simulate
from ._args import add_command
from ._scenario import add_scenario_options, default_out, scenario_from_args

#: the controllers ``compare`` runs unless told otherwise
DEFAULT_CONTROLLERS = "anftsmc,csmc,csmc-thesis"


def _run(args: argparse.Namespace) -> int:
    """run a scenario (default: the thesis experiment) and save data, figures, report

    Simulate a scenario, print its metrics and write timeseries.csv, metrics.json,
    figures and report.md into --out (default: a new folder under runs/). A folder that
    holds a run already is refused unless --overwrite.
    """
    from ..report import outputs
    from ..report.run_report import save_run
    from ..web.reports import html_or_note, write_run_report

    sc = scenario_from_args(args, controller=args.controller)
    out = Path(args.out) if args.out else default_out(sc.name, sc.controller_name)
    created = outputs.prepare_folder(out, overwrite=args.overwrite)  # before simulating
    timing = sc.timing
    control_text = (
        f"sampled at {1e3 * timing.control_period:g} ms" if timing.sampled else "continuous control"
    )
    print(
        f"deltarobot run: {sc.name}, controller {sc.controller_name}, plant {sc.plant.value}, "
        f"{control_text}, {sc.duration:g} s at dt = {timing.step:g} s"
    )

    with outputs.sigterm_as_exit():
        try:
            result = _simulate(sc)
        except BaseException:
            outputs.remove_if_empty(created, out)
            raise
        for note in result.info["notes"]:
            print(f"  note: {note}")
        try:
            save_run(result, sc, out)
            html_line = html_or_note(write_run_report, result, sc, out)
        except OSError as exc:
            raise outputs.write_failed(exc, out) from None
    print(metrics_text({sc.controller_name: result.metrics}))
    why = claims_not_applicable(result.info)
    if why:
        print(f"  thesis claims: not checked ({why})")
    for claim in [] if why else precision_claims(result.metrics):
        mark = "holds" if claim.holds else "does not hold"
        print(f"  thesis claim: {claim.claim:38s} {mark:14s} {claim.measured}")
    for line in drive_lines(result.metrics, sc):
        print(line)
    print(html_line)
    info = result.info
    jit = (
        f", after {info['compile_time_s']:.1f} s compiling or loading the kernels"
        if info["compile_time_s"] > 0.05
        else ""
    )
    print(
        f"simulated {sc.duration:g} s in {info['wall_time_s']:.2f} s (loop "
        f"{1e3 * info['loop_time_s'] / sc.duration:.1f} ms per simulated second{jit}); "
        f"results in {out}/"
    )
    return 0


def _simulate(scenario: Scenario) -> SimulationResult:
    """``simulate(scenario)``, its :class:`ResultWarning` left to the caller, which prints
    ``info["notes"]`` (they hold the same text)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ResultWarning)
        return simulate(scenario)


def _compare(args: argparse.Namespace) -> int:
    """run several controllers on one scenario, or load saved runs (--runs), and overlay them

    One table and overlay figures (thesis Figs. 5.24-5.27). With --runs, the run folders
    (of deltarobot run or compare) are compared as saved, without simulating again.
    """
    from ..report import outputs

    if args.runs:
        return _compare_runs(args)
    base = scenario_from_args(args)
    names = [n.strip() for n in (args.controllers or DEFAULT_CONTROLLERS).split(",") if n.strip()]
    unknown = [n for n in names if n not in control.NAMES]
    if unknown or not names:
        raise ScenarioError(
            f"--controllers: unknown {unknown or 'empty list'}; "
            f"choose from {', '.join(control.NAMES)}"
        )
    out = Path(args.out) if args.out else default_out(base.name, "compare")
    # before simulating; --overwrite clears an earlier comparison's per-controller folders
    created = outputs.prepare_folder(out, overwrite=args.overwrite, subfolders=control.NAMES)
    with outputs.sigterm_as_exit():
        results = {}
        try:
            for name in names:
                results[name] = _simulate(base.with_controller(name))
                for text in results[name].info["notes"]:
                    print(f"  note ({name}): {text}")
        except BaseException:
            outputs.remove_if_empty(created, out)
            raise
        try:
            for name, res in results.items():
                res.save(out / name)
            _write_comparison(f"scenario `{base.name}`", results, out)
        except OSError as exc:
            raise outputs.write_failed(exc, out, names) from None
    print(f"figures and tables in {out}/")
    return 0


def _compare_runs(args: argparse.Namespace) -> int:
    """``compare --runs DIR ...``: the saved runs, loaded (``dr.load_run``), compared."""
    from ..report import outputs
    from ..sim.result import load_run

    given = [
        opt
        for opt, value in (
            ("SCENARIO", args.scenario != "thesis-circle"),
            ("--controllers", args.controllers is not None),
            ("--trajectory", args.trajectory),
            ("--plant", args.plant),
            ("--duration", args.duration),
            ("--set", args.overrides),
        )
        if value
    ]
    if given:
        raise ScenarioError(
            f"--runs compares saved runs as they are; it takes no {', '.join(given)} "
            "(drop them, or compare a scenario's controllers without --runs)"
        )
    folders = [Path(d) for d in args.runs]
    labels = [d.name for d in folders]
    if len(set(labels)) < len(labels):
        labels = [str(d) for d in folders]
    if len(set(labels)) < len(labels):
        raise ScenarioError(f"--runs: a run folder is given twice: {', '.join(args.runs)}")
    results = {label: load_run(d) for label, d in zip(labels, folders, strict=True)}
    for d, res in zip(folders, results.values(), strict=True):
        if "trajectory" not in res.info:  # a folder written before runs named it
            res.info["trajectory"] = _saved_trajectory(d)
    out = Path(args.out) if args.out else default_out("runs", "compare")
    outputs.prepare_folder(out, overwrite=args.overwrite)
    with outputs.sigterm_as_exit():
        try:
            _write_comparison("saved runs " + ", ".join(f"`{d}`" for d in folders), results, out)
        except OSError as exc:
            raise outputs.write_failed(exc, out) from None
    print(f"figures and tables in {out}/")
    return 0


def _saved_trajectory(folder: Path) -> str | None:
    """The ``[trajectory] name`` of ``folder``'s ``scenario.toml``, None without one."""
    import tomllib

    try:
        data = tomllib.loads((folder / "scenario.toml").read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        return None
    name = data.get("trajectory", {}).get("name")
    return name if isinstance(name, str) else None


def _write_comparison(title: str, results: dict[str, Any], out: Path) -> None:
    """Print the table and the verdicts; write ``compare.md`` and the overlay figures."""
    from ..report.figures import compare_figures
    from ..report.tables import markdown_table
    from ..run_folder import write_text
    from ..web.reports import html_or_note, write_compare_report

    compare_figures(list(results.values()), list(results), out)
    print(html_or_note(write_compare_report, results, out, title))
    header, rows = metrics_rows({k: r.metrics for k, r in results.items()})
    print(text_table(header, rows))
    verdicts = []
    for name, res in results.items():
        if why := claims_not_applicable(res.info):
            line = f"{name}: thesis claims not checked ({why})"
        else:
            claims = precision_claims(res.metrics)
            held = [c.claim for c in claims if c.holds]
            missed = [c.claim for c in claims if not c.holds]
            line = f"{name}: thesis claims hold: {', '.join(held) or 'none'}"
            if missed:
                line += f"; do not hold: {', '.join(missed)}"
        verdicts.append(line)
        print("  " + line)
    write_text(
        out / "compare.md",
        f"# Comparison of {title}\n\n"
        + markdown_table(header, rows)
        + "\n\n"
        + "\n".join(f"- {v}" for v in verdicts)
        + "\n\n"
        + "Chattering is the mean total variation of τ per second over t ≥ 2 s; compare "
        "controllers at equal precision (`deltarobot pareto`).\n",
    )


def _scenarios(args: argparse.Namespace) -> int:
    """list the built-in scenarios"""
    if args.show:
        print(load_scenario(args.show).to_toml())
        return 0
    for name in builtin_names():
        sc = load_scenario(name)
        print(
            f"{name:24s} {sc.controller_name:16s} {sc.plant.value:7s} {sc.mode.value:10s} "
            f"{sc.duration:g} s"
        )
    return 0


def register(sub: Any) -> None:
    """Add ``run``, ``compare`` and ``scenarios``."""
    p = add_command(sub, "run", _run)
    add_scenario_options(p)
    p.add_argument(
        "--controller",
        choices=control.NAMES,
        help="replace the controller (named gain set; the file's [controller.gains] are kept "
        "where they are gains of it, else replaced with a note)",
    )
    p.add_argument("--out", metavar="DIR", help="output folder")
    _overwrite_option(p)

    p = add_command(sub, "compare", _compare)
    add_scenario_options(p)
    p.add_argument(
        "--controllers",
        help=f"comma-separated controller names (default: {DEFAULT_CONTROLLERS})",
    )
    p.add_argument(
        "--runs",
        nargs="+",
        metavar="DIR",
        help="compare these saved run folders (of run or compare) instead of simulating",
    )
    p.add_argument("--out", metavar="DIR", help="output folder")
    _overwrite_option(p)

    p = add_command(sub, "scenarios", _scenarios)
    p.add_argument("--show", metavar="NAME", help="print one scenario as TOML")


def _overwrite_option(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--overwrite",
        action="store_true",
        help="replace a run already in --out: first remove the files that run wrote "
        "(its data, figures, report; docs/guarantees.md), nothing else",
    )


def drive_lines(m: Any, scenario: Scenario) -> list[str]:
    """What a run with the drive chain adds to its printout (nothing in torque mode)."""
    if m.peak_current_A is None:
        return []
    d = scenario.drive
    fmt = " ".join
    return [
        f"  drive {d.preset}: peak current {fmt(f'{v:.2f}' for v in m.peak_current_A)} A "
        f"(peak rating {d.peak_current:g} A), RMS {fmt(f'{v:.2f}' for v in m.rms_current_A)} A "
        f"(continuous rating {d.continuous_current:.3g} A)",
        f"  energy: electrical {m.electrical_energy_J:.2f} J = copper {m.copper_loss_J:.2f} J "
        f"+ shaft {m.shaft_work_J:.2f} J + magnetic {m.magnetic_energy_change_J:.2g} J",
    ]
