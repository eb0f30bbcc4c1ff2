"""``deltarobot validate-plant``: the MuJoCo plant against the rigid model, open loop."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from .. import presets
from ..errors import DeltaRobotError
from ._args import add_command, add_preset_option, positive_float


def register(subparsers: Any) -> None:
    """Add the ``validate-plant`` sub-command."""
    from ..plants.mujoco import DEFAULT_INTEGRATOR, DEFAULT_TIMESTEP, Integrator

    parser = add_command(subparsers, "validate-plant", _run)
    add_preset_option(parser)
    parser.add_argument(
        "--duration", type=positive_float, default=1.0, help="simulated time [s] (default 1)"
    )
    parser.add_argument(
        "--timestep",
        type=positive_float,
        default=DEFAULT_TIMESTEP,
        help=f"MuJoCo physics step [s] (default {DEFAULT_TIMESTEP:g}; must divide 1 ms)",
    )
    parser.add_argument(
        "--integrator",
        default=DEFAULT_INTEGRATOR.value,
        choices=[m.value for m in Integrator],
        help=f"MuJoCo integrator (default {DEFAULT_INTEGRATOR.value})",
    )
    parser.add_argument("--json", action="store_true", help="print the result as JSON")


def _run(args: argparse.Namespace) -> int:
    """compare the MuJoCo plant with the rigid model on the same torques

    Run the MuJoCo multibody plant and the exact rigid model open loop from the same
    state with the same torques (the rigid model's inverse dynamics of the thesis
    circle, held for 1 ms each) and report the largest joint deviation [rad] and the
    largest gap of the forearm-platform constraints [m]. Needs the optional dependency:
    pip install 'deltarobot[mujoco]'.
    """
    from ..plants.validation import validate_against_rigid

    robot = presets.get(args.preset)
    try:
        result = validate_against_rigid(
            robot, args.duration, timestep=args.timestep, integrator=args.integrator
        )
    except DeltaRobotError:
        raise  # the main prints these
    except ValueError as exc:  # bad --timestep for the 1 ms torque hold
        print(f"deltarobot {args.command}: error: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    print(
        f"MuJoCo plant vs rigid model, {result['robot']}: {result['duration_s']:g} s open loop, "
        f"{result['integrator']} at {result['timestep_s'] * 1e3:g} ms, torques held "
        f"{result['control_period_s'] * 1e3:g} ms"
    )
    print(f"  max joint deviation     {result['max_joint_deviation_rad']:.3e} rad")
    print(f"  final joint deviation   {result['final_joint_deviation_rad']:.3e} rad")
    print(f"  max constraint error    {result['max_constraint_error_m']:.3e} m")
    print(
        f"  (rigid model's open-loop drift from the circle: "
        f"{result['max_reference_deviation_rad']:.3e} rad)"
    )
    return 0
