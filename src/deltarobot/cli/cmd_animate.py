"""``deltarobot animate``: render a simulation run directory as a video or a snapshot."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ..report.frame_timing import FPS_RANGE, SPEED_RANGE
from ..report.scene import DPI_RANGE
from ._args import add_command, finite_float, float_within


def register(subparsers: Any) -> None:
    """Add the ``animate`` sub-command."""
    parser = add_command(subparsers, "animate", run)
    parser.add_argument("run_dir", metavar="RUN_DIR", help="simulation run directory")
    parser.add_argument(
        "--format",
        dest="fmt",
        choices=("mp4", "gif"),
        default=None,
        help="video format (default: from --out's suffix, else mp4)",
    )
    parser.add_argument(
        "--views", type=int, choices=(1, 2, 4), default=4, help="number of views (default 4)"
    )
    parser.add_argument(
        "--fps",
        type=float_within(*FPS_RANGE),
        default=25.0,
        help=f"frames per second of video, {FPS_RANGE[0]:g} to {FPS_RANGE[1]:g} (default 25)",
    )
    parser.add_argument(
        "--speed",
        type=float_within(*SPEED_RANGE),
        default=1.0,
        help=f"simulated seconds per second of video, {SPEED_RANGE[0]:g} to {SPEED_RANGE[1]:g} "
        "(default 1)",
    )
    parser.add_argument(
        "--dpi",
        type=float_within(*DPI_RANGE),
        default=100.0,
        help=f"resolution, {DPI_RANGE[0]:g} to {DPI_RANGE[1]:g} (default 100: 1024x960 px)",
    )
    parser.add_argument(
        "--out",
        metavar="FILE",
        default=None,
        help="output file (default RUN_DIR/animation.<format>, or RUN_DIR/snapshot.png)",
    )
    parser.add_argument(
        "--snapshot",
        metavar="T",
        type=finite_float,
        default=None,
        help="write one image (PNG) of the robot at simulated time T [s] instead of a video",
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    """render a run directory as an mp4/gif (or a PNG snapshot)

    Render the robot of a simulation run directory (timeseries.csv and robot.json) in
    1, 2 or 4 views (3-D isometric, front XZ, side YZ, top XY) with the desired path and
    the actual path traced so far. mp4 needs the video extra: pip install
    'deltarobot[video]'. The file is written as FILE.part and renamed once whole.
    """
    from ..report import animation
    from ..report.outputs import sigterm_as_exit

    with sigterm_as_exit():  # SIGTERM, like Ctrl-C, removes the unfinished .part file
        if args.snapshot is not None:
            out = args.out if args.out is not None else Path(args.run_dir) / "snapshot.png"
            path = animation.snapshot(
                args.run_dir, args.snapshot, out, views=args.views, dpi=args.dpi
            )
        else:
            options = {k: getattr(args, k) for k in ("out", "fmt", "views", "fps", "speed", "dpi")}
            path = animation.animate_run(args.run_dir, **options, progress=not args.no_progress)
    print(path)
    return 0
