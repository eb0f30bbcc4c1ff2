"""Joint-space references from Cartesian trajectories, with analytic derivatives.

For the platform path ``p(t)`` with ``ṗ``, ``p̈`` from a
:class:`~deltarobot.trajectories.Trajectory`, the joint reference is

    ``q = IK(p)``,  ``q̇ = J⁻¹ ṗ``,  ``q̈ = J⁻¹ (p̈ - J̇ q̇)``,

with ``J`` and ``J̇`` from :func:`deltarobot.kinematics.kinematic_state`
(``ṗ = J q̇``). No finite differences are taken. :func:`check_workspace` makes sure
the whole path can be followed before anything is computed from it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _reference_kernels as K
from .errors import SingularityError, UnreachableError
from .kinematics import singularity_measures
from .robot import DeltaRobot
from .trajectories import Trajectory

FloatArray = NDArray[np.float64]

#: Default threshold on both dimensionless singularity measures of
#: :func:`deltarobot.kinematics.singularity_measures` (``inverse`` = min |sin θ2 sin θ3|
#: and ``direct`` = smallest singular value of the unit-row ``J_p``, each in [0, 1]).
#: Below 0.05 the joint rates needed for a given platform speed grow roughly as the
#: inverse of the measure, twenty times or more; the thesis robot stays above 0.3 on
#: every built-in trajectory.
SINGULARITY_TOL = 0.05


@dataclass(frozen=True, eq=False)
class JointReference:
    """A reference sampled on a time grid, time-major, read-only arrays.

    Parameters
    ----------
    t : ndarray, shape (N,)
        Times [s].
    q, dq, ddq : ndarray, shape (N, 3)
        Joint angles [rad], rates [rad/s] and accelerations [rad/s²].
    p, v, a : ndarray, shape (N, 3)
        Platform position [m], velocity [m/s] and acceleration [m/s²].

    Raises
    ------
    ValueError
        An array has the wrong shape or is not finite.
    """

    t: FloatArray
    q: FloatArray
    dq: FloatArray
    ddq: FloatArray
    p: FloatArray
    v: FloatArray
    a: FloatArray

    def __post_init__(self) -> None:
        t = _frozen(self.t)
        if t.ndim != 1:
            raise ValueError(f"JointReference.t must have shape (N,) [s], got shape {t.shape}")
        units = {"q": "rad", "dq": "rad/s", "ddq": "rad/s^2", "p": "m", "v": "m/s", "a": "m/s^2"}
        for name, arr in [("t", t), *((n, _frozen(getattr(self, n))) for n in units)]:
            if name != "t" and arr.shape != (t.size, 3):
                raise ValueError(
                    f"JointReference.{name} must have shape ({t.size}, 3) [{units[name]}], "
                    f"got shape {arr.shape}"
                )
            if not np.isfinite(arr).all():
                raise ValueError(f"JointReference.{name} must be finite")
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    def __len__(self) -> int:
        return int(self.t.size)


def _frozen(value: ArrayLike) -> FloatArray:
    """``value`` as a float64 array nobody can write: a read-only float64 array as it is,
    anything else copied."""
    if isinstance(value, np.ndarray) and value.dtype == np.float64 and not value.flags.writeable:
        return value
    return np.array(value, dtype=float)


def _evaluate(trajectory: Trajectory, t: ArrayLike) -> tuple[FloatArray, ...]:
    if not isinstance(trajectory, Trajectory):
        raise TypeError(
            "trajectory must provide evaluate(t) -> (p, v, a), period and duration "
            f"(see deltarobot.trajectories), got {type(trajectory).__name__}"
        )
    p, v, a = (np.asarray(x, dtype=float) for x in trajectory.evaluate(t))
    tt = np.atleast_1d(np.asarray(t, dtype=float))
    for name, arr in (("p", p), ("v", v), ("a", a)):
        if arr.shape != (tt.size, 3) or not np.isfinite(arr).all():
            raise ValueError(
                f"{type(trajectory).__name__}.evaluate must return finite {name} of shape "
                f"({tt.size}, 3), got shape {arr.shape}"
            )
    return tt, p, v, a


def _joint_path(
    robot: DeltaRobot,
    t: FloatArray,
    p: FloatArray,
    v: FloatArray,
    a: FloatArray,
    singularity_tol: float,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``(q, q̇, q̈)`` of every point (one compiled pass), or the error that names the
    first time that fails."""
    if not (np.isfinite(singularity_tol) and 0.0 <= singularity_tol < 1.0):
        raise ValueError(f"singularity_tol must be in [0, 1), got {singularity_tol!r}")
    pts = np.ascontiguousarray(p)
    q, dq, ddq = (np.empty_like(pts) for _ in range(3))  # every point written, or an error
    status = np.empty(pts.shape[0], dtype=np.int64)
    K.reference_batch(
        robot.geometry(), pts, np.ascontiguousarray(v), np.ascontiguousarray(a),
        float(singularity_tol), q, dq, ddq, status,
    )  # fmt: skip

    def where(i: int) -> str:
        return f"at t={t[i]:.6g} s (index {i}), p={np.round(pts[i], 6).tolist()} m"

    bad = np.flatnonzero(status > 0)
    if bad.size:
        i = int(bad[0])
        raise UnreachableError(
            f"trajectory leaves the workspace of {robot.name!r} {where(i)}: leg {status[i]} "
            f"cannot reach it ({bad.size} of {t.size} points outside)"
        )
    outside = (q < robot.theta_min) | (q > robot.theta_max)
    rows = np.flatnonzero(outside.any(axis=1))
    if rows.size:
        i = int(rows[0])
        leg = int(np.flatnonzero(outside[i])[0])
        raise UnreachableError(
            f"trajectory leaves the joint range of {robot.name!r} {where(i)}: joint {leg + 1} "
            f"needs {q[i, leg]:.6g} rad, allowed [{robot.theta_min:.6g}, "
            f"{robot.theta_max:.6g}] rad ({rows.size} of {t.size} points outside)"
        )
    for code, kind in ((K.CLOSE_TO_INVERSE, "inverse"), (K.CLOSE_TO_DIRECT, "direct")):
        close = np.flatnonzero(status == code)
        if close.size:
            i = int(close[0])
            measure = float(singularity_measures(robot, q[i])[kind])
            raise SingularityError(
                f"trajectory comes too close to {'an' if kind == 'inverse' else 'a'} {kind} "
                f"singularity of {robot.name!r} "
                f"{where(i)}: {kind} measure {measure:.3g} < {singularity_tol:g} "
                f"({close.size} of {t.size} points)"
            )
    singular = np.flatnonzero(status == K.NOT_INVERTIBLE)
    if singular.size:
        i = int(singular[0])
        raise SingularityError(
            f"trajectory passes through a singular pose of {robot.name!r} {where(i)}: the "
            "Jacobian cannot be inverted"
        )
    return q, dq, ddq


def check_workspace(
    robot: DeltaRobot,
    trajectory: Trajectory,
    t: ArrayLike,
    *,
    singularity_tol: float = SINGULARITY_TOL,
) -> None:
    """Check that the robot can follow ``trajectory`` at the times ``t``.

    Every point must be reachable (elbow-out inverse kinematics), inside the joint
    limits ``[theta_min, theta_max]`` and away from singularities: both measures
    ``inverse`` and ``direct`` of :func:`deltarobot.kinematics.singularity_measures`
    at least ``singularity_tol`` (default :data:`SINGULARITY_TOL`).

    Parameters
    ----------
    robot : DeltaRobot
    trajectory : Trajectory
    t : array_like, shape (N,)
        Times [s].
    singularity_tol : float, optional
        Threshold in [0, 1) on the dimensionless singularity measures.

    Raises
    ------
    UnreachableError
        A point is outside the workspace or needs a joint angle outside the limits; the
        message names the first such time, the point and the leg.
    SingularityError
        A point is closer to a singularity than ``singularity_tol``; the message names
        the first such time, the point, the kind and the measure.
    ValueError
        ``t`` is not a finite 1-D array (or outside a bounded trajectory's duration), or
        ``singularity_tol`` is outside [0, 1).
    TypeError
        ``trajectory`` does not provide ``evaluate``, ``period`` and ``duration``.
    """
    joint_reference(robot, trajectory, t, singularity_tol=singularity_tol)


def joint_reference(
    robot: DeltaRobot,
    trajectory: Trajectory,
    t: ArrayLike,
    *,
    singularity_tol: float = SINGULARITY_TOL,
) -> JointReference:
    """Joint angles, rates and accelerations that follow ``trajectory`` at the times ``t``
    (N,) [s], after the checks of :func:`check_workspace` (same parameters).

    Returns
    -------
    JointReference
        ``q`` [rad], ``dq`` [rad/s], ``ddq`` [rad/s²] and the Cartesian ``p``, ``v``, ``a``,
        each (N, 3), on the grid ``t`` (N,).

    Raises
    ------
    UnreachableError, SingularityError, ValueError, TypeError
        As :func:`check_workspace`.
    """
    tt, p, v, a = _evaluate(trajectory, t)
    q, dq, ddq = _joint_path(robot, tt, p, v, a, singularity_tol)
    arrays = {"t": tt, "q": q, "dq": dq, "ddq": ddq, "p": p, "v": v, "a": a}
    for arr in arrays.values():  # fresh and this function's own: taken without a copy
        arr.setflags(write=False)
    return JointReference(**arrays)
