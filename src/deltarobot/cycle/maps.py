"""Cycle time over the workspace and against the payload (``deltarobot cycle --maps``).

Each point is a full time-optimal plan (:func:`~deltarobot.cycle.plan.plan_cycle`) on a
coarser TOPP-RA grid; a gate that leaves the usable workspace gives NaN.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..drive import Drive
from ..errors import SingularityError, UnreachableError
from ..robot import DeltaRobot
from .plan import default_center, plan_cycle

FloatArray = NDArray[np.float64]


def workspace_map(
    robot: DeltaRobot,
    drive: Drive,
    *,
    payload: float = 0.1,
    x: Sequence[float] | None = None,
    z: Sequence[float] | None = None,
    heading: float = 0.0,
    grid: int = 600,
) -> dict[str, FloatArray]:
    """Cycle time [s] of the gate centred at ``(x, 0, z)`` over a grid, moving along
    ``heading`` [rad].

    Parameters
    ----------
    x, z : sequences of float, optional
        Gate centres [m]; default ±0.2 m in 0.05 m steps, and the default centre's
        height ±0.15 m in 0.05 m steps.

    Returns
    -------
    dict
        ``x`` (n,), ``z`` (m,) [m] and ``cycle_time`` (m, n) [s], NaN where the gate does
        not fit in the usable workspace.
    """
    zc = default_center(robot)[2]
    xs = np.asarray(np.arange(-0.2, 0.2001, 0.05) if x is None else x, dtype=float)
    zs = np.asarray(zc + np.arange(-0.15, 0.1501, 0.05) if z is None else z, dtype=float)
    out = np.full((zs.size, xs.size), np.nan)
    for i, zz in enumerate(zs):
        for j, xx in enumerate(xs):
            try:
                plan = plan_cycle(
                    robot, drive, payload=payload, center=(xx, 0.0, zz), heading=heading, grid=grid
                )
            except (UnreachableError, SingularityError):
                continue
            out[i, j] = plan.cycle_time
    return {"x": xs, "z": zs, "cycle_time": out}


def payload_curve(
    robot: DeltaRobot,
    drive: Drive,
    payloads: Sequence[float],
    *,
    center: Sequence[float] | None = None,
    grid: int = 1000,
) -> list[dict[str, Any]]:
    """Per payload [kg]: the cycle time [s], picks per minute and the binding kinds."""
    c = default_center(robot) if center is None else tuple(center)
    rows = []
    for m in payloads:
        plan = plan_cycle(robot, drive, payload=m, center=c, grid=grid)
        kinds = sorted({r["binding_constraint"] for r in plan.segments()})
        rows.append(
            {
                "payload_kg": float(m),
                "cycle_time_s": plan.cycle_time,
                "picks_per_minute": plan.picks_per_minute,
                "binding_constraint": kinds,
            }
        )
    return rows
