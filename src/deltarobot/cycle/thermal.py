"""Can the drive sustain the cycle? The plan's RMS motor current against the rating.

The motor current of the plan is ``i = τ_motor / k_t`` (motor shaft torque, :mod:`.plan`).
Repeated back to back, the winding heats with the RMS current over the cycle; the drive's
``continuous_current`` is the RMS it can carry indefinitely (docs/drive.md). Resting at
the pick and the place point with the holding current ``i_h`` (gravity) for a dwell ``d``
each, ``I_rms² (T + 2d) = E + 2 d i_h²`` with ``E = ∫ i² dt`` over the two moves, so the
shortest dwell that brings the RMS down to the rating ``I_c`` is

    d = (E − I_c² T) / (2 (I_c² − i_h²))      (0 if the moves alone are within it)

per joint, the largest over the joints. Or the moves are planned with less of the peak
torque (:func:`sustainable_share`): the current then scales with the share and the cycle
time with about its inverse square root.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from .joint_path import motor_torque
from .plan import CyclePlan


def _moves_current(plan: CyclePlan, samples: int) -> tuple[np.ndarray, np.ndarray, float]:
    """``E = ∫ i² dt`` over both moves (3,) [A² s], the holding currents at the place and
    pick points (2, 3) [A] and the moves' time [s]."""
    energy = np.zeros(3)
    hold = np.zeros((2, 3))
    kt = plan.limits.torque_constant
    for k, move in enumerate(plan.moves):
        t = np.linspace(0.0, move.duration, samples)
        st = move.states(t)
        energy += np.trapezoid((st["tau_motor"] / kt) ** 2, t, axis=0)
        rest = np.zeros((1, 3))
        held = motor_torque(plan.robot, plan.limits, st["q"][-1:], rest, rest)[1]
        hold[k] = np.abs(held[0]) / kt  # at rest at the move's end
    return energy, hold, sum(m.duration for m in plan.moves)


def thermal(plan: CyclePlan, *, samples: int = 4001) -> dict[str, Any]:
    """The plan's RMS current per joint over the cycle (with its dwell) [A], the rating,
    whether it is within it, and the shortest dwell at each end (and the cycle time and
    picks per minute with it) that makes it so (module docs)."""
    energy, hold, moves = _moves_current(plan, samples)
    d = plan.dwell
    cycle = moves + 2.0 * d
    rms = np.sqrt((energy + d * (hold**2).sum(axis=0)) / cycle)
    rating = plan.limits.continuous_current
    hold_sq = (hold**2).mean(axis=0)
    if np.any(hold_sq >= rating**2):
        need: float | None = None  # the holding current alone exceeds the rating
    else:
        per_joint = (energy - rating**2 * moves) / (2.0 * (rating**2 - hold_sq))
        need = float(max(0.0, per_joint.max()))
    out: dict[str, Any] = {
        "rms_current_A": rms.tolist(),
        "continuous_current_A": rating,
        "sustainable": bool(rms.max() <= rating),
        "sustainable_dwell_s": need,
    }
    if need is not None:
        out["sustainable_cycle_time_s"] = moves + 2.0 * need
        out["sustainable_picks_per_minute"] = 60.0 / (moves + 2.0 * need)
    else:
        out["sustainable_cycle_time_s"] = math.inf
        out["sustainable_picks_per_minute"] = 0.0
    return out


def sustainable_share(
    make_plan: Callable[[float], CyclePlan], *, tol: float = 0.005
) -> tuple[float, CyclePlan]:
    """The largest torque share (:func:`~deltarobot.cycle.plan.plan_cycle`'s
    ``torque_share``) whose time-optimal cycle, back to back with the plan's dwell, stays
    within the continuous current, by bisection to ``tol``; and that plan.
    ``make_plan(share)`` plans the cycle."""
    best = make_plan(1.0)
    if thermal(best)["sustainable"]:
        return 1.0, best
    lo, hi = 0.0, 1.0
    found: CyclePlan | None = None
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        plan = make_plan(mid)
        if thermal(plan)["sustainable"]:
            lo, found = mid, plan
        else:
            hi = mid
    if found is None:
        found = make_plan(max(lo, tol))
    return lo, found
