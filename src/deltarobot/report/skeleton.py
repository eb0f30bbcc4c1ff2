"""The points drawn for a Delta robot: base, upper arms, forearm parallelograms, platform.

:func:`skeleton` places them from the joint angles (and, optionally, the platform
position as a plant reported it), vectorised over leading dimensions; the animation
(:mod:`deltarobot.report.scene`) draws them, and so can your own figures.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._kinematics_kernels import COS_PHI, SIN_PHI
from ..kinematics import as_vectors, forward_kinematics
from ..robot import DeltaRobot

FloatArray = NDArray[np.float64]

#: unit vectors per leg (rows): along the actuated joint and elbow hinge axes, and
#: outward from the centre in the leg's plane (leg 1: +x and -y)
HINGE_AXES = np.stack([COS_PHI, SIN_PHI, np.zeros(3)], axis=1)
RADIAL_AXES = np.stack([SIN_PHI, -COS_PHI, np.zeros(3)], axis=1)
_EZ = np.array([0.0, 0.0, 1.0])


@dataclass(frozen=True)
class Skeleton:
    """The points drawn for the robot, in the base frame [m].

    Attributes
    ----------
    base : ndarray, shape (4, 3)
        Base triangle, closed (first vertex repeated).
    joints : ndarray, shape (3, 3)
        Actuated joints, one row per leg (midpoints of the base triangle's sides).
    elbows : ndarray, shape (..., 3, 3)
        Elbows, ``rf`` from the joints.
    attachments : ndarray, shape (..., 3, 3)
        Forearm attachments on the platform (midpoints of its sides).
    rods : ndarray, shape (..., 3, 2, 2, 3)
        Forearm rods: leg, rod (``-`` then ``+`` along the hinge axis), end (elbow end,
        platform end), xyz. Each rod is ``re`` long; the two of a leg are
        ``rod_spacing`` apart.
    platform : ndarray, shape (..., 4, 3)
        Platform triangle, closed.
    """

    base: FloatArray
    joints: FloatArray
    elbows: FloatArray
    attachments: FloatArray
    rods: FloatArray
    platform: FloatArray

    def arm_polyline(self) -> FloatArray:
        """Upper arms as one polyline with NaN breaks, shape (..., 8, 3) [m]."""
        lead = self.elbows.shape[:-2]
        pts = np.full((*lead, 3, 3, 3), np.nan)
        pts[..., 0, :] = np.broadcast_to(self.joints, self.elbows.shape)
        pts[..., 1, :] = self.elbows
        return pts.reshape(*lead, 9, 3)[..., :-1, :]

    def forearm_polyline(self) -> FloatArray:
        """Forearm parallelograms as one polyline with NaN breaks, shape (..., 17, 3) [m]."""
        lead = self.rods.shape[:-4]
        r = self.rods
        pts = np.full((*lead, 3, 6, 3), np.nan)
        pts[..., 0, :] = r[..., 0, 0, :]
        pts[..., 1, :] = r[..., 1, 0, :]
        pts[..., 2, :] = r[..., 1, 1, :]
        pts[..., 3, :] = r[..., 0, 1, :]
        pts[..., 4, :] = r[..., 0, 0, :]
        return pts.reshape(*lead, 18, 3)[..., :-1, :]


def _triangle(centre: FloatArray, radius: float, side: float) -> FloatArray:
    """Closed equilateral triangle whose sides touch ``centre + radius * RADIAL_AXES``."""
    mid = centre[..., None, :] + radius * RADIAL_AXES
    verts = mid + 0.5 * side * HINGE_AXES
    return np.concatenate([verts, verts[..., :1, :]], axis=-2)


def skeleton(robot: DeltaRobot, q: ArrayLike, p: ArrayLike | None = None) -> Skeleton:
    """The segments that draw ``robot`` at joint angles ``q``.

    Parameters
    ----------
    robot : DeltaRobot
    q : array_like, shape (..., 3)
        Joint angles [rad].
    p : array_like, shape (..., 3), optional
        Platform centre [m]. Default: the forward kinematics of ``q``. When given, it is
        drawn as given, so a plant whose ``p`` disagrees with ``q`` shows it.

    Returns
    -------
    Skeleton

    Raises
    ------
    ValueError
        ``q`` or ``p`` has the wrong shape, or is not finite.
    UnreachableError, SingularityError
        ``p`` is omitted and the forward kinematics of ``q`` fails.
    """
    qa = as_vectors(q, "q", "rad")
    if p is None:
        pa = forward_kinematics(robot, qa)
    else:
        pa = as_vectors(p, "p", "m")
        if pa.shape != qa.shape:
            raise ValueError(f"p must have the shape of q {qa.shape} [m], got {pa.shape}")
    big_r, r = robot.base_radius, robot.platform_radius
    joints = big_r * RADIAL_AXES
    cos_q = np.cos(qa)[..., None]
    sin_q = np.sin(qa)[..., None]
    elbows = joints + robot.rf * (cos_q * RADIAL_AXES - sin_q * _EZ)
    attachments = pa[..., None, :] + r * RADIAL_AXES
    half = 0.5 * float(robot.rod_spacing or 0.0) * HINGE_AXES
    rods = np.empty((*qa.shape[:-1], 3, 2, 2, 3))
    rods[..., 0, 0, :] = elbows - half
    rods[..., 0, 1, :] = attachments - half
    rods[..., 1, 0, :] = elbows + half
    rods[..., 1, 1, :] = attachments + half
    return Skeleton(
        base=_triangle(np.zeros(3), big_r, robot.f),
        joints=joints,
        elbows=elbows,
        attachments=attachments,
        rods=rods,
        platform=_triangle(pa, r, robot.e),
    )
