"""What a workspace analysis returns: the usable :class:`Cylinder` and the sampled
:class:`Workspace`."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..kinematics import as_vectors
from ..robot import DeltaRobot
from .points import BoolArray, FloatArray


@dataclass(frozen=True)
class Cylinder:
    """A vertical cylinder on the z axis, ``x² + y² <= radius²``, ``z_min <= z <= z_max``.

    Attributes
    ----------
    radius, z_min, z_max : float
        [m]; ``z_max > z_min``, both below the base.
    criterion : str
        ``"max-volume"`` or ``"max-radius"`` (for a given height), see the module docs.
    """

    radius: float
    z_min: float
    z_max: float
    criterion: str

    @property
    def height(self) -> float:
        """``z_max - z_min`` [m]."""
        return self.z_max - self.z_min

    @property
    def diameter(self) -> float:
        """``2 radius`` [m]."""
        return 2.0 * self.radius

    @property
    def volume(self) -> float:
        """``π radius² height`` [m³]."""
        return math.pi * self.radius**2 * self.height

    @property
    def z_centre(self) -> float:
        """Mid height [m]."""
        return 0.5 * (self.z_min + self.z_max)

    def contains(self, points: ArrayLike) -> BoolArray:
        """Whether each point (..., 3) [m] lies inside (boundary included), shape (...,).

        Raises
        ------
        ValueError
            ``points`` has the wrong shape or is not finite.
        """
        pts = as_vectors(points, "points", "m")
        rho2 = pts[..., 0] ** 2 + pts[..., 1] ** 2
        return np.asarray(
            (rho2 <= self.radius**2) & (pts[..., 2] >= self.z_min) & (pts[..., 2] <= self.z_max)
        )

    def as_dict(self) -> dict[str, Any]:
        """Plain floats for JSON: radius, diameter, z_min, z_max, height, volume, criterion."""
        return {
            "radius": self.radius,
            "diameter": self.diameter,
            "z_min": self.z_min,
            "z_max": self.z_max,
            "height": self.height,
            "volume": self.volume,
            "criterion": self.criterion,
        }


@dataclass(frozen=True, eq=False)
class Workspace:
    """Sampled workspace of one robot; every array is read-only.

    Attributes
    ----------
    robot : DeltaRobot
    condition_max : float
        Bound on ``κ(J)`` of the usable set [-].
    x, y, z : ndarray, shapes (nx,), (ny,), (nz,)
        Cell centres of the 3-D grid over the workspace's bounding box [m].
    reachable : ndarray of bool, shape (nx, ny, nz)
    condition : ndarray, shape (nx, ny, nz)
        ``κ(J)``, NaN where not reachable.
    layer_z, layer_radius : ndarray, shape (L,)
        Heights of the cylinder-search layers and the usable disc radius in each [m].
    cylinder : Cylinder
        The largest usable cylinder.
    xy_x, xy_y : ndarray, shapes (S,), (S,); xy_condition : ndarray, shape (S, S)
        Horizontal slice through the cylinder's mid height ``xy_z``; ``[i, j]`` is at
        ``(xy_x[i], xy_y[j])``; NaN where not reachable.
    xz_x, xz_z : ndarray, shapes (S,), (S,); xz_condition : ndarray, shape (S, S)
        Vertical slice ``y = 0``; ``[i, j]`` is at ``(xz_x[i], 0, xz_z[j])``.
    samples_p : ndarray, shape (M, 3); samples_condition : ndarray, shape (M,)
        Joint-space samples (:func:`sample_joint_space`) and their ``κ``.
    summary : dict
        JSON-ready numbers, see :meth:`as_summary`.
    """

    robot: DeltaRobot
    condition_max: float
    x: FloatArray
    y: FloatArray
    z: FloatArray
    reachable: BoolArray
    condition: FloatArray
    layer_z: FloatArray
    layer_radius: FloatArray
    cylinder: Cylinder
    xy_z: float
    xy_x: FloatArray
    xy_y: FloatArray
    xy_condition: FloatArray
    xz_x: FloatArray
    xz_z: FloatArray
    xz_condition: FloatArray
    samples_p: FloatArray
    samples_condition: FloatArray
    sampling: dict[str, int] = field(default_factory=dict)
    summary: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for f in (
            "x",
            "y",
            "z",
            "reachable",
            "condition",
            "layer_z",
            "layer_radius",
            "xy_x",
            "xy_y",
            "xy_condition",
            "xz_x",
            "xz_z",
            "xz_condition",
            "samples_p",
            "samples_condition",
        ):
            getattr(self, f).setflags(write=False)
        if not self.summary:
            object.__setattr__(self, "summary", self.as_summary())

    @property
    def usable(self) -> BoolArray:
        """Reachable grid cells with ``κ <= condition_max``, shape (nx, ny, nz)."""
        with np.errstate(invalid="ignore"):
            return self.reachable & (self.condition <= self.condition_max)

    @property
    def cell_volume(self) -> float:
        """Volume of one grid cell [m³]."""
        return float(np.prod([a[1] - a[0] for a in (self.x, self.y, self.z)]))

    def as_summary(self) -> dict[str, Any]:
        """Numbers of the analysis as plain Python values (``inf`` and NaN become None).

        Keys: ``robot``, ``condition_max``, ``reachable_volume`` and ``usable_volume``
        [m³], ``singularity_free_fraction`` (usable / reachable volume), ``z_range``,
        ``x_range``, ``y_range`` [m] of the reachable joint-space samples,
        ``condition`` (min, median, mean, p90, max over reachable cells),
        ``dexterity_mean`` (mean 1/κ), ``cylinder`` (:meth:`Cylinder.as_dict`) and
        ``sampling`` (the resolutions used).
        """
        reach = self.reachable
        cond = self.condition[reach]
        usable = self.usable
        vol = self.cell_volume
        reach_vol = float(reach.sum() * vol)
        usable_vol = float(usable.sum() * vol)
        p = self.samples_p

        def stat(func: Any) -> float | None:
            return _plain(float(func(cond))) if cond.size else None

        return {
            "robot": self.robot.name,
            "condition_max": self.condition_max,
            "reachable_volume": reach_vol,
            "usable_volume": usable_vol,
            "singularity_free_fraction": usable_vol / reach_vol if reach_vol > 0 else 0.0,
            "x_range": [float(p[:, 0].min()), float(p[:, 0].max())],
            "y_range": [float(p[:, 1].min()), float(p[:, 1].max())],
            "z_range": [float(p[:, 2].min()), float(p[:, 2].max())],
            "condition": {
                "min": stat(np.min),
                "median": stat(np.median),
                "mean": stat(np.mean),
                "p90": stat(lambda c: np.percentile(c, 90)),
                "max": stat(np.max),
            },
            "dexterity_mean": stat(lambda c: np.mean(1.0 / c)),
            "cylinder": self.cylinder.as_dict(),
            "sampling": dict(self.sampling),
        }


def _plain(value: float) -> float | None:
    return value if math.isfinite(value) else None
