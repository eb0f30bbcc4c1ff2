"""The time-optimal pick-and-place cycle: the gate there and back under the drive's limits.

:func:`plan_cycle` plans the move from the pick to the place point and the return over
the same gate (each rest to rest, by TOPP-RA, :mod:`.topp`), with an optional dwell at
each end, for a robot carrying a payload on a drive. :class:`CyclePlan` evaluates the
plan at any time of the cycle and says which limit binds where.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validate import nonnegative
from ..drive import Drive
from ..robot import DeltaRobot
from ..workspace import DEFAULT_CONDITION_MAX, largest_cylinder
from .gate import ADEPT_HEIGHT, ADEPT_WIDTH, Gate
from .joint_path import JointPath, motor_torque, with_payload
from .limits import DriveLimits, drive_limits
from .topp import MoveProfile, time_optimal

FloatArray = NDArray[np.float64]

#: a limit counts as active where a sample uses at least this share of it
ACTIVE = 0.99
SEGMENTS = ("up", "across", "down")


def default_center(robot: DeltaRobot) -> tuple[float, float, float]:
    """Where the gate goes by default: on the axis, at mid-height of the robot's largest
    usable cylinder (:func:`~deltarobot.workspace.largest_cylinder`) [m]."""
    cyl = largest_cylinder(robot)
    return (0.0, 0.0, 0.5 * (cyl.z_min + cyl.z_max))


@dataclass(frozen=True)
class MovePlan:
    """One rest-to-rest move: its name, the joint path and the speed profile."""

    name: str
    path: JointPath
    profile: MoveProfile

    @property
    def duration(self) -> float:
        """[s]"""
        return self.profile.duration

    def states(self, t: ArrayLike) -> dict[str, FloatArray]:
        """The plan at ``t`` (M,) [s] from the move's start: ``p, v, a`` (M, 3) [m, m/s,
        m/s²], ``q, dq, ddq`` [rad, rad/s, rad/s²], ``tau`` (link, rigid model with the
        payload) and ``tau_motor`` (motor shaft) [N m], and ``s`` (M,) [m]."""
        s, sd, sdd = self.profile.sample(np.asarray(t, dtype=float))
        c = self.path.coefficients(s)
        _, ps, pss = self.path.gate.evaluate(c.s)
        sd_, sdd_ = sd[:, None], sdd[:, None]
        dq = c.qs * sd_
        ddq = c.qs * sdd_ + c.qss * sd_**2
        tau, tau_m = motor_torque(self.path.robot, self.path.limits, c.q, dq, ddq)
        return {
            "s": c.s,
            "p": c.p,
            "v": ps * sd_,
            "a": ps * sdd_ + pss * sd_**2,
            "q": c.q,
            "dq": dq,
            "ddq": ddq,
            "tau": tau,
            "tau_motor": tau_m,
        }


def utilisation(states: dict[str, FloatArray], limits: DriveLimits) -> dict[str, FloatArray]:
    """Share of each limit a sample uses, (M, 3) each: ``torque`` (motor shaft torque over
    ``k_t i_peak``) and ``speed`` (link rate over the speed limit)."""
    return {
        "torque": np.abs(states["tau_motor"]) / limits.motor_shaft_limit,
        "speed": np.abs(states["dq"]) / limits.speed_limit,
    }


def binding(states: dict[str, FloatArray], limits: DriveLimits) -> list[str]:
    """Per sample, the limit that is active (used to within 1 %, :data:`ACTIVE`) and the
    most used: ``"torque joint i"``, ``"speed joint i"`` or ``"none"``."""
    u = utilisation(states, limits)
    both = np.concatenate([u["torque"], u["speed"]], axis=1)
    k = np.argmax(both, axis=1)
    names = [f"torque joint {i + 1}" for i in range(3)] + [f"speed joint {i + 1}" for i in range(3)]
    return [names[j] if both[n, j] >= ACTIVE else "none" for n, j in enumerate(k)]


@dataclass(frozen=True)
class CyclePlan:
    """The planned cycle: move there, dwell, move back, dwell (module docs).

    Attributes
    ----------
    robot : DeltaRobot
        The robot with the payload on its platform.
    payload : float
        [kg]
    limits : DriveLimits
    moves : (MovePlan, MovePlan)
        Pick to place, place to pick.
    dwell : float
        Rest at each end [s].
    """

    robot: DeltaRobot
    payload: float
    limits: DriveLimits
    moves: tuple[MovePlan, MovePlan]
    dwell: float = 0.0

    @property
    def gate(self) -> Gate:
        """The gate of the move from pick to place."""
        return self.moves[0].path.gate

    @property
    def cycle_time(self) -> float:
        """Both moves and both dwells [s]."""
        return sum(m.duration for m in self.moves) + 2.0 * self.dwell

    @property
    def picks_per_minute(self) -> float:
        """``60 / cycle_time``: one pick per cycle."""
        return 60.0 / self.cycle_time

    def with_dwell(self, dwell: float) -> CyclePlan:
        """The same moves with a rest of ``dwell`` [s] at each end."""
        return CyclePlan(
            self.robot, self.payload, self.limits, self.moves, nonnegative(dwell, "dwell", unit="s")
        )

    def states(self, t: ArrayLike) -> dict[str, FloatArray]:
        """The plan at times ``t`` (M,) [s], taken modulo the cycle time (as
        :meth:`MovePlan.states`, the dwells at rest)."""
        tt = np.mod(np.atleast_1d(np.asarray(t, dtype=float)), self.cycle_time)
        t1 = self.moves[0].duration
        t2 = t1 + self.dwell
        t3 = t2 + self.moves[1].duration
        first = tt < t2
        local = np.where(first, np.minimum(tt, t1), np.clip(tt - t2, 0.0, t3 - t2))
        out: dict[str, FloatArray] = {}
        for move, sel in ((self.moves[0], first), (self.moves[1], ~first)):
            if not np.any(sel):
                continue
            part = move.states(local[sel])
            at_rest = (tt[sel] >= t1) if move is self.moves[0] else (tt[sel] >= t3)
            for key, val in part.items():
                if key not in out:
                    out[key] = np.empty((tt.size, *val.shape[1:]))
                if key in ("v", "a", "dq", "ddq"):
                    val = np.where(at_rest[:, None], 0.0, val)
                out[key][sel] = val
        # at rest the torque is the holding torque (the rate terms vanish)
        rest = ((tt >= t1) & (tt < t2)) | (tt >= t3)
        if np.any(rest):
            zero = np.zeros((int(rest.sum()), 3))
            tau, tau_m = motor_torque(self.robot, self.limits, out["q"][rest], zero, zero)
            out["tau"][rest], out["tau_motor"][rest] = tau, tau_m
        out["t"] = np.atleast_1d(np.asarray(t, dtype=float))
        return out

    def segments(self) -> list[dict[str, Any]]:
        """Per move and segment (up, across, down): its time [s], the kinds of limit that
        bind it (``"torque"``, ``"speed"``, both as ``"torque + speed"``, each active in
        at least 10 % of its samples, or ``"none"``), the share of its samples on each and
        on any limit, and the joints whose limits they are."""
        rows = []
        for move in self.moves:
            bounds = move.path.gate.segment_bounds()
            times = np.interp(bounds, move.profile.s, move.profile.t)
            for k, name in enumerate(SEGMENTS):
                tt = np.linspace(times[k], times[k + 1], 101)
                labels = binding(move.states(tt), self.limits)
                share = {
                    kind: sum(lab.startswith(kind) for lab in labels) / len(labels)
                    for kind in ("torque", "speed")
                }
                kinds = [
                    k for k in sorted(share, key=share.__getitem__, reverse=True) if share[k] >= 0.1
                ]
                joints = {
                    k: sorted({int(lab[-1]) for lab in labels if lab.startswith(k)}) for k in kinds
                }
                rows.append(
                    {
                        "move": move.name,
                        "segment": name,
                        "time_s": float(times[k + 1] - times[k]),
                        "binding_constraint": " + ".join(kinds) or "none",
                        "binding_joints": joints,
                        "binding_share": {k: share[k] for k in kinds},
                        "active_share": 1.0 - labels.count("none") / len(labels),
                    }
                )
        return rows


def plan_cycle(
    robot: DeltaRobot,
    drive: Drive,
    *,
    payload: float = 0.1,
    center: ArrayLike | None = None,
    height: float = ADEPT_HEIGHT,
    width: float = ADEPT_WIDTH,
    heading: float = 0.0,
    blend: float | None = None,
    dwell: float = 0.0,
    speed_limit: float | None = None,
    torque_share: float = 1.0,
    condition_max: float = DEFAULT_CONDITION_MAX,
    grid: int = 4000,
) -> CyclePlan:
    """The time-optimal cycle of ``robot`` carrying ``payload`` [kg] on ``drive``.

    Parameters
    ----------
    robot : DeltaRobot
        Without the payload (it is added to the platform mass).
    drive : Drive
        A real drive (:func:`~deltarobot.cycle.limits.drive_limits`); the same on all joints.
    payload : float
        [kg], >= 0.
    center, height, width, heading, blend
        The gate (:class:`~deltarobot.cycle.gate.Gate`); ``center`` defaults to
        :func:`default_center`.
    dwell : float
        Rest at the pick and at the place point [s], >= 0.
    speed_limit : float, optional
        Link rate limit [rad/s] in place of the drive's bus-voltage one.
    torque_share : float
        Share of the drive's peak torque the plan may use, in (0, 1] (the rest is the
        tracking controller's headroom).
    condition_max : float
        The usable workspace: condition number of ``J`` at most this.
    grid : int
        TOPP-RA grid intervals per move.

    Raises
    ------
    ValueError, UnreachableError, SingularityError, RuntimeError
        A bad argument (the message names it and what is allowed), a gate outside the
        usable workspace, or a drive too weak to hold the robot on the path.
    """
    if not isinstance(robot, DeltaRobot):
        raise ValueError(f"robot must be a DeltaRobot, got {robot!r}")
    carried = with_payload(robot, payload)
    limits = drive_limits(drive, speed_limit=speed_limit, torque_share=torque_share)
    c = default_center(robot) if center is None else tuple(np.asarray(center, dtype=float))
    gate = Gate(c, height, width, heading, blend)
    moves = []
    for name, g in (("pick-to-place", gate), ("place-to-pick", gate.reversed())):
        path = JointPath(carried, g, limits, condition_max=condition_max)
        moves.append(MovePlan(name, path, time_optimal(path, grid=grid)))
    return CyclePlan(
        carried, float(payload), limits, (moves[0], moves[1]), nonnegative(dwell, "dwell", unit="s")
    )
