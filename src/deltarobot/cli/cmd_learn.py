"""``deltarobot learn``: iterative learning of a reference correction (docs/controllers.md)."""

from __future__ import annotations

import argparse
import warnings
from pathlib import Path
from typing import Any

from .. import control
from ..errors import ResultWarning
from ..learning import SIGNALS, LearningSettings, Trial, learn
from ..learning.learn import LEAD_PER_DELAY_CYCLE
from ._args import add_command, float_within, int_at_least, nonnegative_float, positive_float
from ._scenario import add_scenario_options, default_out, scenario_from_args

#: the files ``learn`` writes beside the final run's
LEARNING_TABLE = "learning.csv"
CORRECTION_TABLE = "correction.csv"
LEARNING_FIGURE = "learning.png"


def _line(trial: Trial, iterations: int) -> str:
    """One trial as the progress shows it."""
    current = "" if trial.rms_current_A is None else f", RMS current {trial.rms_current_A:.2f} A"
    return (
        f"  trial {trial.index}/{iterations}: joint RMS {1e3 * trial.joint_rms_rad:.3f} mrad "
        f"(reading {1e3 * trial.measured_rms_rad:.3f}), X/Y RMS {1e3 * trial.x_rms_m:.3f} / "
        f"{1e3 * trial.y_rms_m:.3f} mm, chattering {trial.chattering_Nm_per_s:.0f} N m/s, "
        f"converged {trial.convergence_time_s:.3g} s{current}"
    )


def _learn(args: argparse.Namespace) -> int:
    """learn a feed-forward correction of the reference over repeated runs (ILC)

    Run the scenario --iterations + 1 times; after each run the joint reference is
    corrected by the low-passed, lead-shifted error (docs/controllers.md, "Iterative
    learning"). Writes learning.csv (one row per trial), correction.csv (the learnt
    correction at the control samples), learning.png and, of the run with the learnt
    correction, what `deltarobot run` writes, into --out. A folder that holds a run
    already is refused unless --overwrite. Learning on the link of a scenario with gear
    compensation goes further with the compensation widened: --set
    controller.gear_side_torque=3 --signal link --cutoff 18 --no-safeguard --iterations 16
    (docs/controllers.md, "Why the light robots stall").
    """
    from ..report import outputs
    from ..report.learning_figures import save_learning_figure
    from ..report.run_report import save_run
    from ..run_folder import write_table

    sc = scenario_from_args(args, controller=args.controller)
    settings = LearningSettings(
        iterations=args.iterations, gain=args.gain, cutoff_hz=args.cutoff, lead=args.lead,
        signal=args.signal, start_s=args.start, safeguard=args.safeguard,
    )  # fmt: skip
    out = Path(args.out) if args.out else default_out(sc.name, f"{sc.controller_name}-learn")
    created = outputs.prepare_folder(out, overwrite=args.overwrite)  # before simulating
    print(
        f"deltarobot learn: {sc.name}, controller {sc.controller_name}, plant {sc.plant.value}, "
        f"{settings.iterations} iterations on the {settings.signal} signal (L = {settings.gain:g},"
        f" Q at {settings.cutoff_hz:g} Hz, lead {settings.lead_for(sc)})"
    )
    with outputs.sigterm_as_exit():
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", ResultWarning)  # printed below as notes
                result = learn(
                    sc, settings, progress=lambda tr: print(_line(tr, settings.iterations))
                )
        except BaseException:
            outputs.remove_if_empty(created, out)
            raise
        for note in result.final.info["notes"]:
            print(f"  note: {note}")
        try:
            save_run(result.final, sc, out)
            columns = result.columns()
            write_table(out / LEARNING_TABLE, columns)
            write_table(
                out / CORRECTION_TABLE,
                {"t": result.t, **{f"delta{j + 1}": result.correction[:, j] for j in range(3)}},
            )
            save_learning_figure(columns, out / LEARNING_FIGURE, result.title())
        except OSError as exc:
            raise outputs.write_failed(exc, out) from None
    print(f"results in {out}/")
    return 0


def register(sub: Any) -> None:
    """Add ``learn``."""
    defaults = LearningSettings()
    p = add_command(sub, "learn", _learn)
    add_scenario_options(p)
    p.add_argument(
        "--controller", choices=control.NAMES, help="replace the controller (as for run)"
    )
    p.add_argument(
        "--iterations",
        type=int_at_least(1),
        default=defaults.iterations,
        metavar="N",
        help=f"learning updates, N + 1 runs (default {defaults.iterations})",
    )
    p.add_argument(
        "--gain",
        type=float_within(0.0, 2.0, low_open=True),
        default=defaults.gain,
        metavar="L",
        help=f"learning gain L in (0, 2] (default {defaults.gain:g})",
    )
    p.add_argument(
        "--cutoff",
        type=positive_float,
        default=defaults.cutoff_hz,
        metavar="HZ",
        help=f"cut-off of the zero-phase Q-filter [Hz], below half the control rate "
        f"(default {defaults.cutoff_hz:g})",
    )
    p.add_argument(
        "--lead",
        type=int_at_least(0),
        default=defaults.lead,
        metavar="K",
        help=f"lead of the error [control samples] (default {LEAD_PER_DELAY_CYCLE} per "
        "cycle of the scenario's measurement delay, at least one cycle)",
    )
    p.add_argument(
        "--no-safeguard",
        dest="safeguard",
        action="store_false",
        help="learn from every trial (default: a trial whose error grew is not learnt from: "
        "the correction goes back to the one before and the gain is halved)",
    )
    p.add_argument(
        "--signal",
        choices=SIGNALS,
        default=defaults.signal,
        help="the error learnt from: the controller's own reading (measured, default) or "
        "the true link angle (link: a link-side sensor during commissioning)",
    )
    p.add_argument(
        "--start",
        type=nonnegative_float,
        default=defaults.start_s,
        metavar="S",
        help=f"learn the error from this time on [s] (default {defaults.start_s:g}: the "
        "start from rest, held by the torque limit, is left alone)",
    )
    p.add_argument("--out", metavar="DIR", help="output folder")
    p.add_argument(
        "--overwrite",
        action="store_true",
        help="replace a run already in --out (the files a run wrote; docs/guarantees.md)",
    )
