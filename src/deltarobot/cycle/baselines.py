"""Classic motion laws along the same gate, each as fast as the same limits allow.

A rest-to-rest law ``s = L f(t/T)`` (``f`` from 0 to 1 on ``[0, 1]``) gives
``ṡ = L f'/T`` and ``s̈ = L f''/T²``, so the motor torque referred to the link is
``(a L f'' + b L² f'²) / T² + c`` (:mod:`.joint_path`, the viscous part counted in the
limit as for TOPP-RA) and the link rate ``q_s L f'/T``. The shortest ``T`` that keeps
both within the limits at every sample is found in closed form, sample by sample.

Laws: the project's :class:`~deltarobot.trajectories.MotionLaw` (the classic trapezoid
with ramps of 1/3, the constant-acceleration law of the thesis, cycloidal, quintic) and a
jerk-limited S-curve from ``ruckig`` (time-optimal under ``v, a, j`` limits in ``s``;
its shape, normalised to a unit move, is ``v = 10`` (never reached), ``a = 6``,
``j = 60``: jerk phases of 0.1 of the acceleration's rise).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from ..errors import MissingExtraError
from ..trajectories import MotionLaw
from .joint_path import JointPath

FloatArray = NDArray[np.float64]
Law = Callable[[FloatArray], tuple[FloatArray, FloatArray, FloatArray]]

#: ruckig's normalised S-curve limits (module docs)
S_CURVE_LIMITS = (10.0, 6.0, 60.0)


def s_curve(tau: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """ruckig's jerk-limited rest-to-rest law normalised to ``τ ∈ [0, 1]``: ``f, f', f''``."""
    try:
        from ruckig import InputParameter, Ruckig, Trajectory
    except ImportError as exc:  # pragma: no cover - installed with the cycle extra
        raise MissingExtraError(
            "the S-curve baseline needs ruckig: pip install 'deltarobot[cycle]'"
        ) from exc
    v, a, j = S_CURVE_LIMITS
    inp = InputParameter(1)
    inp.current_position, inp.target_position = [0.0], [1.0]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [v], [a], [j]
    traj = Trajectory(1)
    Ruckig(1).calculate(inp, traj)
    t0 = traj.duration
    rows = np.array([[x[0] for x in traj.at_time(float(tt) * t0)] for tt in tau])
    return rows[:, 0], rows[:, 1] * t0, rows[:, 2] * t0**2


def _motion_law(law: MotionLaw, ramp: float = 0.5) -> Law:
    return lambda tau: law.profile(tau, ramp)


#: the baselines by name
LAWS: dict[str, Law] = {
    "trapezoid": _motion_law(MotionLaw.TRAPEZOIDAL, 1.0 / 3.0),
    "constant-acceleration": _motion_law(MotionLaw.TRAPEZOIDAL, 0.5),
    "cycloidal": _motion_law(MotionLaw.CYCLOIDAL),
    "quintic": _motion_law(MotionLaw.QUINTIC),
    "s-curve": s_curve,
}


def shortest_time(path: JointPath, law: Law, *, samples: int = 1001) -> tuple[float, str]:
    """The shortest duration [s] of ``law`` along ``path`` within its drive's limits, and
    the limit that sets it (``"torque joint i"`` or ``"speed joint i"``).

    Raises
    ------
    RuntimeError
        Gravity alone takes the torque limit somewhere on the path.
    """
    tau = np.linspace(0.0, 1.0, samples)
    f, f1, f2 = law(tau)
    length = path.length
    c = path.coefficients(length * f)
    lim = path.planning_limit()
    if np.any(np.abs(c.c) >= lim):
        raise RuntimeError(f"the drive {path.limits.preset!r} cannot hold the robot on the gate")
    big_a = c.a * (length * f2)[:, None] + c.b * ((length * f1) ** 2)[:, None]
    room = np.where(big_a > 0, lim - c.c, lim + c.c)
    t_torque = np.sqrt(np.abs(big_a) / room)
    t_speed = np.abs(c.qs) * (length * f1)[:, None] / path.limits.speed_limit
    tt, ts = t_torque.max(), t_speed.max()
    if tt >= ts:
        return float(tt), f"torque joint {int(np.argmax(t_torque.max(axis=0))) + 1}"
    return float(ts), f"speed joint {int(np.argmax(t_speed.max(axis=0))) + 1}"


def baselines(paths: tuple[JointPath, JointPath]) -> list[dict[str, object]]:
    """Each law of :data:`LAWS` on both moves: per law its cycle time [s], the two move
    times and the limits that set them (no dwell)."""
    rows: list[dict[str, object]] = []
    for name, law in LAWS.items():
        there, why_there = shortest_time(paths[0], law)
        back, why_back = shortest_time(paths[1], law)
        rows.append(
            {
                "law": name,
                "cycle_time_s": there + back,
                "picks_per_minute": 60.0 / (there + back),
                "move_times_s": [there, back],
                "binding_constraint": [why_there, why_back],
            }
        )
    return rows
