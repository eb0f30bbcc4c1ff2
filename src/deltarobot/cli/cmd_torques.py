"""``deltarobot torques``: inverse-dynamics torques along the thesis circle, both models.

The circle of §5.4 and appendix C: radius 10 in (0.254 m) about (0, 0, -30 in)
(z = -0.762 m), x = R cos πt, y = R sin πt (0.5 Hz), sampled over 2 s. Writes
``torques.csv`` and ``torques.png`` into ``--out`` and prints the peak torques.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

from .. import presets
from ..budget import check_memory
from ._args import add_command, add_preset_option, int_at_least


def register(subparsers: Any) -> None:
    """Add the ``torques`` sub-command."""
    p = add_command(subparsers, "torques", run_torques)
    add_preset_option(p, out=True)
    p.add_argument(
        "--samples",
        type=int_at_least(2),
        default=401,
        help="time samples over the 2 s (default 401)",
    )


def run_torques(args: argparse.Namespace) -> int:
    """inverse-dynamics torques of the thesis circle, lumped and rigid models

    Joint torques tau = M q'' + C q' + G that make the platform follow the thesis circle
    (radius 0.254 m about (0, 0, -0.762) m, 0.5 Hz, 2 s), for the lumped and the rigid
    model. Writes torques.csv and torques.png into --out.
    """
    from ..dynamics import LumpedModel, RigidModel
    from ..references import joint_reference
    from ..report.outputs import check_folder
    from ..report.torques_figure import torques_figure
    from ..trajectories import Circle

    check_folder(args.out)  # before the work: an unusable folder is reported at once
    # each sample: the reference, both models' torques and their temporaries
    check_memory(8 * 256 * args.samples, f"--samples {args.samples:,}", "give fewer samples")
    robot = presets.get(args.preset)
    t = np.linspace(0.0, 2.0, args.samples)
    ref = joint_reference(robot, Circle(), t)
    torques = {
        name: model(robot).inverse_dynamics(ref.q, ref.dq, ref.ddq)
        for name, model in (("lumped", LumpedModel), ("rigid", RigidModel))
    }
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    columns = ["t_s", *(f"q{j}_rad" for j in (1, 2, 3))]
    columns += [f"tau{j}_{name}_Nm" for name in torques for j in (1, 2, 3)]
    table = np.column_stack([t, ref.q, *torques.values()])
    np.savetxt(out / "torques.csv", table, delimiter=",", header=",".join(columns), comments="")
    torques_figure(
        t, torques, out / "torques.png", title=f"Thesis circle, inverse dynamics ({robot.name})"
    )
    diff = torques["lumped"] - torques["rigid"]
    print(f"robot {robot.name}, thesis circle, {args.samples} samples over 2 s")
    for name, tau in torques.items():
        peak = np.abs(tau).max(axis=0)
        print(f"  {name:<7} peak |tau| per joint [N m]: " + "  ".join(f"{v:.4f}" for v in peak))
    rms = np.sqrt(np.mean(diff**2, axis=0))
    print("  lumped - rigid, RMS per joint [N m]:  " + "  ".join(f"{v:.4f}" for v in rms))
    print(f"wrote {out / 'torques.csv'} and {out / 'torques.png'}")
    return 0
