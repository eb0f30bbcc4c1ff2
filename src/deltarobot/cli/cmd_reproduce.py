"""``deltarobot reproduce``: the thesis's claims beside our measurements."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ..report.tables import metrics_text
from ._args import add_command, steady_duration
from ._scenario import add_set_option


def _reproduce(args: argparse.Namespace) -> int:
    """rerun the thesis's experiments and report how its claims fare

    Runs ANFTSMC and CSMC with the published and the tuned gains on the thesis circle,
    figure-8 and a 1 kHz digital controller, and writes reproduce.md with each claim
    (convergence < 2 s, joint RMS 0.002 rad, X/Y RMS 0.01 in, less chattering) beside
    the measured value.
    """
    from ..report.reproduce import reproduce

    out = Path(args.out)
    rep = reproduce(out, duration=args.duration, overrides=args.overrides)
    print(metrics_text(rep.metrics))
    print(f"report: {out / 'reproduce.md'}")
    return 0


def register(sub: Any) -> None:
    """Add ``reproduce``."""
    p = add_command(sub, "reproduce", _reproduce)
    p.add_argument("--out", default="runs/reproduce", metavar="DIR", help="output folder")
    p.add_argument(
        "--duration",
        type=steady_duration,
        metavar="S",
        help="shorter runs for a quick look [s] (at least 2)",
    )
    add_set_option(p, "every run (each sets its own controller and plant)")
