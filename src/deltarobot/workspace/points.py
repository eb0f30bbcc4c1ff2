"""The point-wise API: reachability and condition number at Cartesian points and over
a joint-space grid."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validate import integer
from ..kinematics import as_vectors
from ..robot import DeltaRobot
from ._kernels import REACHABLE, _measure_joints, _measure_points

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]


def condition_map(robot: DeltaRobot, points: ArrayLike) -> tuple[BoolArray, FloatArray]:
    """Reachability and condition number of ``J`` at the platform centres ``points``
    (..., 3) [m].

    Returns ``(reachable, condition)``, each of shape (...,): ``reachable`` (bool) is
    elbow-out, within the joint limits, in the usual assembly mode (module docs);
    ``condition`` is ``κ(J)`` [-], ``inf`` at a singularity, NaN where not reachable.

    Raises
    ------
    ValueError
        ``points`` has the wrong shape or is not finite.
    """
    pts = as_vectors(points, "points", "m")
    reach, cond, _, _ = _evaluate(robot, pts.reshape(-1, 3))
    lead = pts.shape[:-1]
    return reach.reshape(lead), cond.reshape(lead)


def _evaluate(
    robot: DeltaRobot, flat: FloatArray
) -> tuple[BoolArray, FloatArray, FloatArray, NDArray[np.int64]]:
    flat = np.ascontiguousarray(flat, dtype=float)
    n = flat.shape[0]
    theta = np.empty((n, 3))
    cond = np.empty(n)
    sigma = np.empty(n)
    status = np.empty(n, dtype=np.int64)
    _measure_points(
        robot.geometry(), robot.theta_min, robot.theta_max, flat, theta, cond, sigma, status
    )
    return status == REACHABLE, cond, theta, status


def sample_joint_space(robot: DeltaRobot, n: int = 25) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Elbow-out poses of an ``n³`` grid over the joint range, through forward kinematics.

    Parameters
    ----------
    robot : DeltaRobot
    n : int
        Grid points per joint over ``[theta_min, theta_max]``, >= 2.

    Returns
    -------
    theta : ndarray, shape (M, 3)
        The kept joint angles [rad] (elbow-out poses whose loops close).
    p : ndarray, shape (M, 3)
        Their platform positions [m].
    condition : ndarray, shape (M,)
        ``κ(J)`` at each [-], ``inf`` at a singularity.

    Raises
    ------
    ValueError
        ``n`` is not an integer >= 2.
    """
    integer(n, "n", low=2)
    axis = np.linspace(robot.theta_min, robot.theta_max, n)
    grid = np.stack(np.meshgrid(axis, axis, axis, indexing="ij"), axis=-1).reshape(-1, 3)
    grid = np.ascontiguousarray(grid)
    p = np.empty_like(grid)
    cond = np.empty(grid.shape[0])
    status = np.empty(grid.shape[0], dtype=np.int64)
    _measure_joints(robot.geometry(), grid, p, cond, status)
    keep = status == REACHABLE
    return grid[keep], p[keep], cond[keep]


class Usable:
    """``usable(points)`` (..., 3) -> (...,) for one robot and condition bound."""

    def __init__(self, robot: DeltaRobot, condition_max: float) -> None:
        self.robot = robot
        self.condition_max = condition_max

    def __call__(self, pts: FloatArray) -> BoolArray:
        reach, cond, _, _ = _evaluate(self.robot, pts.reshape(-1, 3))
        with np.errstate(invalid="ignore"):
            ok = reach & (cond <= self.condition_max)
        return ok.reshape(pts.shape[:-1])
