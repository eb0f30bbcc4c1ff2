"""``deltarobot cycle``: the time-optimal pick-and-place cycle of a robot on its drive.

Plans the 25/305/25 mm gate there and back with TOPP-RA under the drive's torque and
speed limits (docs/cycle.md), compares the classic motion laws under the same limits,
optionally tracks the plan in closed loop with controllers on the drive, and writes
``cycle.json``, ``plan.csv`` and ``report.md`` (and a run folder per controller).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

import numpy as np

from .. import presets
from ..budget import check_memory
from ..cycle.gate import ADEPT_HEIGHT, ADEPT_WIDTH
from ..drive import DRIVE_NAMES, drive_preset
from ..errors import InvalidInputError
from ..report.outputs import check_folder
from ._args import (
    add_command,
    finite_float,
    float_within,
    int_at_least,
    int_within,
    nonnegative_float,
    positive_float,
)

#: the drive each robot preset runs on by default
DEFAULT_DRIVES = {"thesis": "maxon-re40-precision", "autonox-rl5-1450": "am8063-planetary"}
#: the most TOPP-RA intervals per move (--grid): far finer than the plan needs
MAX_GRID = 200_000
#: about what one row of plan.csv takes while it is made (its 23 columns and the states)
PLAN_ROW_BYTES = 8 * 64


def register(subparsers: Any) -> None:
    """Add the ``cycle`` sub-command."""
    p = add_command(subparsers, "cycle", run_cycle)
    p.add_argument(
        "--preset", choices=presets.NAMES, default="thesis", help="robot (default thesis)"
    )
    p.add_argument(
        "--drive",
        choices=DRIVE_NAMES,
        help="drive preset (default: maxon-re40-precision for thesis, am8063-planetary for "
        "autonox-rl5-1450)",
    )
    p.add_argument("--out", metavar="DIR", required=True, help="output folder")
    p.add_argument("--payload", type=nonnegative_float, default=0.1, help="kg (default 0.1)")
    p.add_argument(
        "--center",
        type=finite_float,
        nargs=3,
        metavar=("X", "Y", "Z"),
        help="gate centre between pick and place [m] (default: mid-height of the largest "
        "usable cylinder, on the axis)",
    )
    for flag, convert, default, text in (
        ("--height", positive_float, ADEPT_HEIGHT, "rise above pick and place [m]"),
        ("--width", positive_float, ADEPT_WIDTH, "pick to place [m]"),
        ("--heading", finite_float, 0.0, "direction in the XY plane [deg]"),
        ("--blend", positive_float, None, "corner blend distance [m] (default: the height)"),
        ("--dwell", nonnegative_float, 0.0, "rest at pick and place [s]"),
        ("--speed-limit", positive_float, None, "link rate limit [rad/s] (default: the drive's)"),
    ):
        shown = "" if default is None else f" (default {default:g})"
        p.add_argument(flag, type=convert, default=default, help=text + shown)
    p.add_argument(
        "--grid",
        type=int_within(20, MAX_GRID),
        default=4000,
        help=f"TOPP-RA intervals per move, 20 to {MAX_GRID:,} (default 4000)",
    )
    p.add_argument(
        "--dt", type=positive_float, default=1e-4, help="plan.csv step [s] (default 1e-4)"
    )
    p.add_argument(
        "--torque-share",
        type=float_within(0.01, 1.0),
        default=1.0,
        help="share of the peak torque the plan may use, the rest left to feedback (default 1)",
    )
    p.add_argument(
        "--maps",
        action="store_true",
        help="also map the cycle time over gate centres (x, 0, z) and against the payload "
        "(cycle_map.png, cycle_payload.png; some 60 plans)",
    )
    p.add_argument(
        "--payloads",
        default="0,0.1,0.5,1,2,3",
        metavar="M1,M2",
        help="with --maps: the payloads of the curve [kg] (default 0,0.1,0.5,1,2,3)",
    )
    p.add_argument(
        "--closed-loop",
        metavar="C1,C2",
        nargs="?",
        const="default",
        default="",
        help="track the plan with these controllers on the drive (e.g. dob-csmc,csmc,"
        "computed-torque:kp=40000:kd=400; alone or 'default': dob-csmc, dob-anftsmc, "
        "tde-nftsmc, super-twisting, tv-nftsmc, csmc, anftsmc, computed-torque and "
        "computed-torque:kp=40000:kd=400); one run folder each under OUT/closed-loop",
    )
    p.add_argument(
        "--compensated",
        action="store_true",
        help="closed loop: also run each controller on the compensated drive (delay and gear "
        "compensation, the notch at the gear's mode, as thesis-circle-drive-compensated)",
    )
    p.add_argument(
        "--torque-mode",
        action="store_true",
        help="closed loop: also run each controller in torque mode (no gear, no encoder)",
    )
    p.add_argument(
        "--settle-dwell",
        type=positive_float,
        default=0.3,
        help="closed loop: rest at pick and place in which settling is measured [s] (default 0.3)",
    )
    p.add_argument(
        "--cycles", type=int_at_least(1), default=3, help="closed loop: cycles to run (default 3)"
    )


def _joints(row: dict[str, Any]) -> str:
    """``torque: joints 2, 3`` for a segment's binding limits."""
    parts = [f"{k} {', '.join(map(str, j))}" for k, j in row["binding_joints"].items()]
    return "; ".join(parts) or "no limit"


def _maps(args: argparse.Namespace, kwargs: dict[str, Any], data: dict[str, Any]) -> None:
    """--maps: the workspace map and the payload curve, figures and cycle.json's ``maps``."""
    from ..cycle.maps import payload_curve, workspace_map
    from ..report.cycle_figures import map_figure, payload_figure
    from ..run_folder import write_json

    try:
        payloads = [float(v) for v in args.payloads.split(",") if v.strip()]
    except ValueError:
        raise InvalidInputError(f"--payloads must be numbers [kg], got {args.payloads!r}") from None
    robot, drive, out = kwargs["robot"], kwargs["drive"], Path(args.out)
    name = f"{robot.name} on {drive.preset}"
    grid = min(args.grid, 600)
    cmap = workspace_map(robot, drive, payload=args.payload, heading=kwargs["heading"], grid=grid)
    try:
        curve = payload_curve(robot, drive, payloads, center=kwargs["center"], grid=grid)
    except (ValueError, RuntimeError) as exc:
        raise InvalidInputError(str(exc)) from exc
    map_figure(cmap, out / "cycle_map.png", f"{name}, {args.payload:g} kg")
    payload_figure(curve, out / "cycle_payload.png", name)
    data["maps"] = {
        "x_m": cmap["x"].tolist(),
        "z_m": cmap["z"].tolist(),
        "cycle_time_s": cmap["cycle_time"].tolist(),
        "payload_curve": curve,
    }
    write_json(out / "cycle.json", data)
    best = np.nanargmin(cmap["cycle_time"])
    i, j = np.unravel_index(best, cmap["cycle_time"].shape)
    print(
        f"fastest gate centre on the map: x = {cmap['x'][j]:.3f} m, z = {cmap['z'][i]:.3f} m, "
        f"{cmap['cycle_time'][i, j]:.4f} s"
    )
    for r in curve:
        print(
            f"  payload {r['payload_kg']:g} kg: {r['cycle_time_s']:.4f} s, "
            f"{r['picks_per_minute']:.1f} picks/min"
        )


def run_cycle(args: argparse.Namespace) -> int:
    """time-optimal pick-and-place cycle on the robot's drive (TOPP-RA)

    The 25/305/25 mm gate (heights, span, place and direction as options) from the pick to
    the place point and back, planned time-optimally under the drive's peak torque
    (through the gear, with the rotor's reflected inertia) and speed, the payload on the
    platform. Prints the cycle time, picks per minute and the binding limit per segment,
    the classic laws under the same limits, and writes cycle.json, plan.csv, report.md.
    """
    from .._atomic import write_text
    from ..cycle import baselines, default_center, plan_cycle, write_outputs
    from ..cycle.closed_loop import parse_controller
    from ..cycle.outputs import report
    from ..cycle.thermal import sustainable_share
    from ..run_folder import write_json

    robot = presets.get(args.preset)
    name = args.drive or DEFAULT_DRIVES.get(args.preset)
    if name is None:
        raise InvalidInputError(
            f"robot {args.preset!r} has no default drive; choose one with --drive "
            f"({', '.join(n for n in DRIVE_NAMES if n != 'ideal')})"
        )
    kwargs: dict[str, Any] = {
        "robot": robot,
        "drive": drive_preset(name),
        "payload": args.payload,
        "center": args.center if args.center else default_center(robot),
        "height": args.height,
        "width": args.width,
        "heading": math.radians(args.heading),
        "blend": args.blend,
        "dwell": args.dwell,
        "speed_limit": args.speed_limit,
        "grid": args.grid,
    }
    controllers = [c.strip() for c in (args.closed_loop or "").split(",") if c.strip()]
    if controllers == ["default"]:
        from ..cycle.closed_loop import DEFAULT_CONTROLLERS

        controllers = list(DEFAULT_CONTROLLERS)
    check_folder(args.out)  # before the work: an unusable folder is reported at once
    try:
        for spec in controllers:  # before any work
            parse_controller(spec)
        plan = plan_cycle(**kwargs, torque_share=args.torque_share)
    except (ValueError, RuntimeError) as exc:
        raise InvalidInputError(str(exc)) from exc
    base = baselines(tuple(m.path for m in plan.moves))  # type: ignore[arg-type]
    rows = math.ceil(plan.cycle_time / args.dt) + 1
    check_memory(PLAN_ROW_BYTES * rows, f"plan.csv at --dt {args.dt:g} s", "give a larger --dt")
    data = write_outputs(plan, args.out, robot.name, base, dt=args.dt)
    print(
        f"deltarobot cycle: {robot.name} on {name}, payload {args.payload:g} kg, gate "
        f"{1e3 * args.height:g}/{1e3 * args.width:g}/{1e3 * args.height:g} mm"
    )
    print(
        f"cycle time {data['cycle_time_s']:.4f} s  ({data['picks_per_minute']:.1f} picks per "
        f"minute); moves {data['move_times_s'][0]:.4f} s + {data['move_times_s'][1]:.4f} s, "
        f"dwell 2 x {data['dwell_s']:g} s"
    )
    print(
        f"limits: link torque {data['torque_limit_Nm'][0]:.4g} N m, link rate "
        f"{data['speed_limit_rad_s'][0]:.4g} rad/s"
    )
    for r in data["segments"]:
        print(
            f"  {r['move']:<14} {r['segment']:<7} {r['time_s']:.4f} s  {r['binding_constraint']}"
            f" (joints: {_joints(r)}; {100 * r['active_share']:.0f} % of it on a limit)"
        )
    for b in base:
        print(
            f"  baseline {b['law']:<22} {b['cycle_time_s']:.4f} s  {b['picks_per_minute']:.1f}/min"
        )
    th = data["thermal"]
    print(
        f"RMS current {max(th['rms_current_A']):.2f} A, rating "
        f"{th['continuous_current_A']:.2f} A: "
        + ("sustainable" if th["sustainable"] else "not sustainable back to back")
    )
    if not th["sustainable"]:

        def plan_at(share: float) -> Any:
            options: dict[str, Any] = dict(kwargs, torque_share=share, grid=min(args.grid, 1000))
            return plan_cycle(**options)

        share, cool = sustainable_share(plan_at, tol=0.01)
        th["sustainable_torque_share"] = share
        th["sustainable_share_cycle_time_s"] = cool.cycle_time
        th["sustainable_share_picks_per_minute"] = cool.picks_per_minute
        write_json(Path(args.out) / "cycle.json", data)
        write_text(Path(args.out) / "report.md", report(data))
        print(
            f"thermally sustainable back to back: {cool.cycle_time:.4f} s "
            f"({cool.picks_per_minute:.1f} picks per minute) with {100 * share:.1f} % of the "
            f"peak torque, or {th['sustainable_cycle_time_s']:.3f} s with rests at full torque"
        )
    from ..report.cycle_figures import plan_figure

    plan_figure(plan, Path(args.out) / "cycle_plan.png")
    if args.maps:
        _maps(args, kwargs, data)
    if controllers:
        from ..cycle.closed_loop import closed_loop_table, track_cycle, write_closed_loop

        folder = Path(args.out) / "closed-loop"
        loops = ["drive"] + ["compensated drive"] * args.compensated
        loops += ["torque mode"] * args.torque_mode
        try:
            rows = [
                row
                for loop in loops
                for row in track_cycle(
                    plan,
                    controllers,
                    folder,
                    dwell=args.settle_dwell,
                    cycles=args.cycles,
                    loop=loop,
                )
            ]
        except ValueError as exc:
            raise InvalidInputError(str(exc)) from exc
        write_closed_loop(folder, rows)
        print(closed_loop_table(rows))
        if rows:  # one tab per run folder the closed loop wrote
            from ..web.reports import html_or_note, write_folders_report

            print(html_or_note(write_folders_report, folder, "the cycle in closed loop"))
    print(f"wrote {Path(args.out) / 'cycle.json'}, plan.csv, report.md")
    return 0
