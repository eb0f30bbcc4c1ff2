"""``deltarobot ik``, ``fk`` and ``workspace``: kinematics and workspace at the command line.

Lengths are in metres and angles in radians; ``--deg`` switches the angles (the input
of ``fk``, the output of ``ik``) to degrees.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from .. import presets
from ._args import (
    add_command,
    add_preset_option,
    finite_float,
    float_above,
    int_at_least,
    nonnegative_float,
    positive_float,
)


def register(subparsers: Any) -> None:
    """Add the ``ik``, ``fk`` and ``workspace`` sub-commands."""
    poses = (  # command, its three numbers (name, METAVAR, help), what --deg does
        ("ik", run_ik, [(a.lower(), a, f"{a} [m]") for a in "XYZ"], "print the angles in degrees"),
        (
            "fk",
            run_fk,
            [(f"t{k}", f"T{k}", f"joint {k} angle") for k in (1, 2, 3)],
            "the angles are in degrees",
        ),
    )
    for name, func, numbers, deg in poses:
        p = add_command(subparsers, name, func)
        for dest, metavar, text in numbers:
            p.add_argument(dest, metavar=metavar, type=finite_float, help=text)
        add_preset_option(p)
        p.add_argument("--deg", action="store_true", help=deg)
        p.add_argument("--json", action="store_true", help="print JSON")

    ws = add_command(subparsers, "workspace", run_workspace)
    add_preset_option(ws, out=True)
    ws.add_argument(
        "--condition-max",
        type=float_above(1.0),
        default=None,
        help="bound on the condition number of J for the usable set (default 4)",
    )
    ws.add_argument(
        "--min-radius",
        type=nonnegative_float,
        default=0.0,
        help="smallest cylinder radius [m] (default 0)",
    )
    ws.add_argument(
        "--height",
        type=positive_float,
        default=None,
        help="cylinder height [m]: maximise the radius",
    )
    ws.add_argument(
        "--resolution",
        type=int_at_least(4),
        default=50,
        help="3-D grid points per axis (default 50)",
    )
    ws.add_argument("--json", action="store_true", help="print the summary as JSON")


def _pose_report(robot: Any, theta: np.ndarray) -> dict[str, Any]:
    from ..kinematics import Singularity, classify_singularity, singularity_measures

    measures = singularity_measures(robot, theta)
    cond = float(measures["condition"])
    within = bool(np.all((theta >= robot.theta_min) & (theta <= robot.theta_max)))
    return {
        "condition": cond if math.isfinite(cond) else None,
        "singularity": Singularity(int(classify_singularity(robot, theta))).name.lower(),
        "within_joint_limits": within,
    }


def _fmt(values: Any, digits: int = 6) -> str:
    return "[" + ", ".join(f"{v:.{digits}f}" for v in values) + "]"


def _print_pose(robot: Any, p: np.ndarray, theta: np.ndarray, deg: bool, as_json: bool) -> None:
    from ..kinematics import forward_kinematics

    info = _pose_report(robot, theta)
    back = forward_kinematics(robot, theta)
    info["other_assembly_mode"] = bool(np.abs(back - p).max() > 1e-9 * (robot.rf + robot.re))
    shown = np.degrees(theta) if deg else theta
    unit = "deg" if deg else "rad"
    if as_json:
        out = {"robot": robot.name, "p": p.tolist(), "theta": shown.tolist(), "theta_unit": unit}
        print(json.dumps(out | info, indent=2))
        return
    cond = "inf" if info["condition"] is None else f"{info['condition']:.4g}"
    print(f"robot       {robot.name}")
    print(f"p           {_fmt(p)} m")
    print(f"theta       {_fmt(shown)} {unit}")
    print(f"condition   {cond}   singularity: {info['singularity']}")
    if info["other_assembly_mode"]:
        print(
            f"note        these angles close the loops, but forward kinematics (the platform "
            f"below the elbows) gives p = {_fmt(back)} m: another assembly mode"
        )
    if not info["within_joint_limits"]:
        limits = np.array([robot.theta_min, robot.theta_max])
        lo, hi = np.degrees(limits) if deg else limits
        print(f"note        outside the joint limits [{lo:.6g}, {hi:.6g}] {unit}")


def run_ik(args: argparse.Namespace) -> int:
    """inverse kinematics: joint angles for a platform position

    Joint angles (elbow-out) that put the platform centre at X Y Z [m].
    """
    from ..kinematics import inverse_kinematics

    robot = presets.get(args.preset)
    p = np.array([args.x, args.y, args.z])
    theta = inverse_kinematics(robot, p)
    _print_pose(robot, p, theta, args.deg, args.json)
    return 0


def run_fk(args: argparse.Namespace) -> int:
    """forward kinematics: platform position for joint angles

    Platform centre [m] for the joint angles T1 T2 T3 [rad, or --deg].
    """
    from ..kinematics import forward_kinematics

    robot = presets.get(args.preset)
    theta = np.array([args.t1, args.t2, args.t3])
    if args.deg:
        theta = np.radians(theta)
    p = forward_kinematics(robot, theta)
    _print_pose(robot, p, theta, args.deg, args.json)
    return 0


def _workspace_text(summary: dict[str, Any]) -> str:
    cyl = summary["cylinder"]
    cond = summary["condition"]
    mm = 1e3

    def c(v: float | None) -> str:
        return "inf" if v is None else f"{v:.3g}"

    rows = [
        ("robot", summary["robot"]),
        ("reachable volume", f"{summary['reachable_volume']:.4g} m^3"),
        (
            f"usable volume (κ <= {summary['condition_max']:g})",
            f"{summary['usable_volume']:.4g} m^3",
        ),
        ("singularity-free fraction", f"{summary['singularity_free_fraction']:.3f}"),
        (
            "z range",
            f"[{summary['z_range'][0] * mm:.1f}, {summary['z_range'][1] * mm:.1f}] mm",
        ),
        (
            "condition number",
            f"min {c(cond['min'])}, median {c(cond['median'])}, p90 {c(cond['p90'])}, "
            f"max {c(cond['max'])}",
        ),
        (
            f"cylinder ({cyl['criterion']})",
            f"radius {cyl['radius'] * mm:.1f} mm, z [{cyl['z_min'] * mm:.1f}, "
            f"{cyl['z_max'] * mm:.1f}] mm, height {cyl['height'] * mm:.1f} mm, "
            f"volume {cyl['volume']:.4g} m^3",
        ),
    ]
    width = max(len(label) for label, _ in rows) + 2
    return "\n".join(f"{label:<{width}}{value}" for label, value in rows)


def run_workspace(args: argparse.Namespace) -> int:
    """workspace maps, dexterity and the largest usable cylinder

    Sample the reachable workspace, its well-conditioned part (condition number of J at
    most --condition-max) and the largest usable cylinder about the z axis (largest
    volume, or largest radius for --height). Writes workspace_slices.png,
    workspace_samples.png and workspace.json into --out and prints the summary.
    """
    from ..report.outputs import check_folder
    from ..report.workspace_figures import plot_workspace
    from ..workspace import DEFAULT_CONDITION_MAX, analyse_workspace

    check_folder(args.out)  # before the work: an unusable folder is reported at once
    robot = presets.get(args.preset)
    kmax = DEFAULT_CONDITION_MAX if args.condition_max is None else args.condition_max
    ws = analyse_workspace(
        robot,
        condition_max=kmax,
        min_radius=args.min_radius,
        height=args.height,
        resolution=args.resolution,
    )
    out = Path(args.out)
    paths = plot_workspace(ws, out)
    summary_path = out / "workspace.json"
    summary_path.write_text(json.dumps(ws.summary, indent=2, allow_nan=False) + "\n")
    if args.json:
        print(json.dumps(ws.summary, indent=2, allow_nan=False))
    else:
        print(_workspace_text(ws.summary))
        for path in [*paths, summary_path]:
            print(f"wrote {path}")
    return 0
