"""``deltarobot montecarlo``, ``sweep``, ``tune`` and ``pareto``: robustness studies."""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path
from typing import Any

from .. import control
from ..scenarios import Scenario
from ._args import add_command, add_list_option, int_at_least, positive_int
from ._scenario import add_scenario_options, default_out, scenario_from_args


def _common(
    p: argparse.ArgumentParser, *, vary: bool = True, resume: bool = True, series: bool = False
) -> None:
    add_scenario_options(p)
    p.add_argument("--seed", type=int, default=0, help="study seed (default 0)")
    if vary:
        from ..studies.sampling import vary_help

        add_list_option(
            p,
            "--vary",
            "KEY=SPREAD",
            help="an uncertain parameter, KEY=X (the key's default spread) or KEY=A:B "
            f"(uniform); keys: {vary_help()}; integer keys draw whole numbers; drive_*, "
            "encoder_counts and current_bandwidth need a scenario with a [drive]; repeat "
            "for several (see docs/studies.md)",
        )
    p.add_argument("--out", metavar="DIR", help="study folder (default: a new one under runs/)")
    if resume:
        p.add_argument(
            "--resume",
            action="store_true",
            help="complete the study already in --out (runs already there are not repeated; "
            "duplicate rows are dropped, damaged or conflicting ones set aside into "
            "results.rejected.csv and run again); one process at a time per folder",
        )
    p.add_argument(
        "--chunk", type=positive_int, default=32, help="runs per compiled batch (default 32)"
    )
    p.add_argument("--backend", choices=("local", "ray"), default="local", help="where batches run")
    p.add_argument(
        "--ray-address",
        metavar="ADDR",
        help="Ray cluster to join (default $RAY_ADDRESS, else a local Ray started for the study)",
    )
    if series:
        p.add_argument(
            "--keep-series",
            action="store_true",
            help="keep every finished run's time series in DIR/series/run_<index>.npz (about "
            "2 MB per 10 s run; deltarobot.studies.load_series reads one); by default a study "
            "keeps none, only each run's metrics",
        )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--no-figures", action="store_true", help="skip the figures")


def _base(args: argparse.Namespace) -> Scenario:
    name = getattr(args, "controller", None)
    replace = bool(name) and getattr(args, "replace_controller", False)
    return scenario_from_args(args, controller=name if replace else None)


def _out(args: argparse.Namespace, sc: Scenario, tag: str) -> Path:
    if args.out:
        return Path(args.out)
    if getattr(args, "resume", False):
        raise SystemExit(f"deltarobot {tag}: --resume needs --out DIR (the study to complete)")
    return default_out(sc.name, tag)


def _run_with_backend(args: argparse.Namespace, folder: Path, fn: Any, **kwargs: Any) -> Any:
    from ..studies.backends import get_backend
    from ..studies.series import FOLDER

    series = folder / FOLDER if getattr(args, "keep_series", False) else None
    backend = get_backend(args.backend, address=args.ray_address, series_dir=series)
    # what a --resume repaired in the results file: one line on stderr, as it happens
    log = logging.getLogger("deltarobot.studies")
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("%(message)s"))
    log.addHandler(handler)
    propagate, log.propagate = log.propagate, False
    try:
        res = fn(backend=backend, chunk=args.chunk, progress=not args.no_progress, **kwargs)
    except KeyboardInterrupt:
        done = _saved(folder)
        print(
            f"deltarobot: interrupted; {done} finished runs are saved in {folder}/ — rerun "
            "the same command with --resume to complete the study",
            file=sys.stderr,
        )
        raise
    finally:
        log.removeHandler(handler)
        log.propagate = propagate
        backend.close()
    placement = getattr(backend, "placement", None)  # Ray: the chunks each node ran
    if placement is not None and (line := placement()):
        print(line)
    return res


def _study(args: argparse.Namespace, sc: Scenario, out: Path, fn: Any, **kwargs: Any) -> Any:
    """``fn`` with the options every study shares, on the chosen backend."""
    common: dict[str, Any] = {
        "base": sc,
        "vary": args.vary,
        "seed": args.seed,
        "out": out,
        "figures": not args.no_figures,
    }
    if hasattr(args, "resume"):
        common["resume"] = args.resume
    return _run_with_backend(args, out, fn, **common, **kwargs)


def _gain_study(args: argparse.Namespace, tag: str, fn: Any, report: str, **kwargs: Any) -> Path:
    """Run the study ``fn`` on the command line's scenario, print its ``report``; its folder."""
    sc = _base(args)
    out = _out(args, sc, tag)
    res = _study(args, sc, out, fn, **kwargs)
    print(res.out.joinpath(report).read_text())
    return out


def _samples_option(p: argparse.ArgumentParser, default: int, per: str) -> None:
    """``--samples N``: Monte Carlo samples per point or evaluation of a gain study."""
    p.add_argument("--samples", type=positive_int, default=default, help=f"samples per {per}")


def _family_options(p: argparse.ArgumentParser, *, samples: int, per: str) -> None:
    """The options ``sweep`` and ``tune`` share (read by :func:`_family`)."""
    p.add_argument("--controller", choices=control.NAMES, help="controller family (named gains)")
    _samples_option(p, samples, per)
    p.add_argument("--weights", metavar="W", help="cost weights, e.g. rms=1,chattering=0.05")


def _family(args: argparse.Namespace) -> dict[str, Any]:
    """The options ``sweep`` and ``tune`` share: --controller, --samples, --weights."""
    from ..studies.cost import parse_weights

    weights = parse_weights(args.weights)
    return {"controller": args.controller, "n_samples": args.samples, "weights": weights}


def _saved(out: Path) -> int:
    from ..studies.store import read_results

    for name in ("results.csv", "evaluations.csv"):
        path = out / name
        if path.exists():
            try:
                return len(read_results(path))
            except (OSError, ValueError, StopIteration):
                return 0
    return sum(_saved(p) for p in out.iterdir() if p.is_dir()) if out.is_dir() else 0


def _print_metrics(summary: list[dict[str, Any]]) -> None:
    from ..report.study_figures import label, unit
    from ..report.tables import text_table
    from ..studies.montecarlo import HISTOGRAM_COLUMNS as shown

    rows = []
    by_metric = {e["metric"]: e for e in summary}
    # the drive's, where the runs have them
    drive = [
        m
        for m in ("rms_current_A", "peak_current_A", "copper_loss_J", "electrical_energy_J")
        if m in by_metric and by_metric[m]["n"]
    ]
    for e in (by_metric[m] for m in (*shown, *drive) if m in by_metric):
        scale, name = unit(e["metric"])
        rows.append(
            [label(e["metric"]), name]
            + [
                f"{e[k] * scale:.4g}" if e["n"] else "–"
                for k in ("mean", "p5", "p50", "p95", "max")
            ]
            + [str(e["worst_index"])]
        )
    print(text_table(["metric", "unit", "mean", "p5", "p50", "p95", "worst", "worst run"], rows))


def _montecarlo(args: argparse.Namespace) -> int:
    """Monte Carlo robustness study: sample uncertain parameters, run them all

    Sample the --vary parameters N times, run every robot on the compiled batch engine,
    and write results.csv (one row per run, as they finish), summary.csv, report.md,
    figures and the worst runs as scenario files. Resumable with --resume.
    """
    from ..studies.montecarlo import run_montecarlo
    from ..studies.sampling import check_specs, parse_vary
    from ..web.reports import html_or_note, write_montecarlo_report

    sc = _base(args)
    check_specs(sc, parse_vary(args.vary))  # report a bad --vary before anything runs
    out = _out(args, sc, "montecarlo")
    if not args.vary and not args.resume:
        print(
            "deltarobot montecarlo: warning: no --vary given, so every run is the nominal "
            "scenario (no spread); e.g. --vary mass_scale=0.2 --vary payload=0:0.5 "
            "--vary disturbance_phase=pi",
            file=sys.stderr,
        )
    print(
        f"deltarobot montecarlo: {args.n} runs of {sc.name} ({sc.controller_name}, "
        f"{sc.duration:g} s), seed {args.seed}, varying {', '.join(args.vary) or 'nothing'}"
    )
    res = _study(args, sc, out, run_montecarlo, n=args.n, worst=args.worst, rank_by=args.rank_by)
    _print_metrics(res.summary)
    print(html_or_note(write_montecarlo_report, res.summary, res.worst, sc, out, args.n))
    counts = res.counts
    prog = res.progress
    print(
        f"{counts['ok']} finished, {counts['diverged']} diverged"
        + (f", {counts['invalid']} invalid" if counts.get("invalid") else "")
        + (f"; {prog.skipped} were already done" if prog.skipped else "")
    )
    if prog.ran:
        print(prog.summary())
    print(f"results in {out}/ (results.csv, summary.csv, report.md, worst/*.toml)")
    return 0


def _sweep(args: argparse.Namespace) -> int:
    """sweep a grid of gains (heat maps for two keys)

    Run every point of a gain grid on the same Monte Carlo samples; writes results.csv,
    points.csv (cost, mean RMS, chattering per point), heat maps, best.toml.
    """
    from ..studies.sweep import run_sweep

    out = _gain_study(args, "sweep", run_sweep, "report.md", grid=args.grid, **_family(args))
    print(f"results in {out}/ (results.csv, points.csv, report.md, best.toml, figures/)")
    return 0


def _tune(args: argparse.Namespace) -> int:
    """tune gains with scipy.optimize over Monte Carlo samples

    Minimise the study cost (RMS, chattering, torque-limit and divergence penalties;
    docs/studies.md) over log-gains; writes tuned.toml for `deltarobot run`.
    """
    from ..studies.tune import run_tune

    keys = [k.strip() for k in args.gains.split(",") if k.strip()] if args.gains else None
    out = _gain_study(
        args,
        "tune",
        run_tune,
        "report.md",
        keys=keys,
        bounds=args.bounds,
        budget=args.budget,
        method=args.method,
        **_family(args),
    )
    print(f"tuned scenario: {out / 'tuned.toml'} (deltarobot run {out / 'tuned.toml'})")
    return 0


def _pareto(args: argparse.Namespace) -> int:
    """precision against chattering: Pareto fronts per controller family

    Sweep 1-2 key gains of each family on the same samples and compare the fronts of
    joint RMS against chattering; pareto.md says who dominates where.
    """
    from ..studies.pareto import run_pareto

    out = _gain_study(
        args,
        "pareto",
        run_pareto,
        "pareto.md",
        controllers=[c.strip() for c in args.controllers.split(",")],
        grid=args.grid,
        n_samples=args.samples,
    )
    print(f"fronts in {out}/ (pareto.md, fronts.csv, pareto.png, one sweep folder per family)")
    return 0


def register(sub: Any) -> None:
    """Add ``montecarlo``, ``sweep``, ``tune`` and ``pareto``."""
    p = add_command(sub, "montecarlo", _montecarlo, replace_controller=True)
    _common(p, series=True)
    p.add_argument("--n", type=positive_int, default=100, help="number of runs (default 100)")
    p.add_argument(
        "--controller",
        choices=control.NAMES,
        help="replace the scenario's controller (named gain set)",
    )
    p.add_argument(
        "--worst", type=int_at_least(0), default=5, help="worst runs saved as TOML (default 5)"
    )
    p.add_argument(
        "--rank-by",
        default="rms_joint_error_rad",
        help="metric column that ranks the worst runs (default rms_joint_error_rad)",
    )

    p = add_command(sub, "sweep", _sweep)
    _common(p, series=True)
    _family_options(p, samples=1, per="point")
    add_list_option(
        p,
        "--grid",
        "KEY=SPEC",
        required=True,
        help="a gain axis: KEY=A:B:N (linear), KEY=A:B:N:log or KEY=a,b,c; "
        "keys are gain names or epsilon (switching parameter) and lambda",
    )

    p = add_command(sub, "tune", _tune)
    _common(p, resume=False)
    _family_options(p, samples=4, per="evaluation")
    p.add_argument("--gains", metavar="K1,K2", help="gains to tune (default per family)")
    add_list_option(
        p,
        "--bounds",
        "KEY=A:B",
        help="search range of a gain (default a factor 10 around the start)",
    )
    p.add_argument("--budget", type=positive_int, default=40, help="cost evaluations (default 40)")
    p.add_argument(
        "--method",
        choices=("nelder-mead", "differential-evolution"),
        default="nelder-mead",
        help="optimiser (default nelder-mead)",
    )

    p = add_command(sub, "pareto", _pareto)
    _common(p)
    p.add_argument("--controllers", default="anftsmc,csmc", help="families (default anftsmc,csmc)")
    _samples_option(p, 4, "point")
    add_list_option(
        p,
        "--grid",
        "FAMILY.KEY=SPEC",
        help="a family's gain axis, e.g. csmc.k_s=0.5:8:5:log (default grids per family)",
    )
