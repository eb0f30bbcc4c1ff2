"""The whole analysis at once: :func:`analyse_workspace`."""

from __future__ import annotations

from typing import Any

import numpy as np

from .._validate import integer
from ..budget import check_memory
from ..robot import DeltaRobot
from .cylinder import DEFAULT_CONDITION_MAX, _analyse_cylinder, check_criterion
from .points import FloatArray, _evaluate, sample_joint_space
from .results import Workspace

#: about what one sampled point takes with its temporaries (pose, angles, J, κ, masks)
POINT_BYTES = 256


def analyse_workspace(
    robot: DeltaRobot,
    *,
    condition_max: float = DEFAULT_CONDITION_MAX,
    min_radius: float = 0.0,
    height: float | None = None,
    resolution: int = 50,
    joint_samples: int = 25,
    layers: int = 120,
    angles: int = 72,
    radial: int = 40,
    slice_resolution: int = 201,
) -> Workspace:
    """Sample the workspace: reachable set, conditioning, slices and the usable cylinder.

    Parameters
    ----------
    robot : DeltaRobot
    condition_max, min_radius, height, layers, angles, radial
        The bound on ``κ(J)`` of the usable set, the cylinder criterion and the cylinder
        search's sampling, as for :func:`largest_cylinder`.
    resolution : int
        Grid points per axis of the 3-D grid (volumes and statistics), >= 4.
    joint_samples : int
        Points per joint of the joint-space grid (bounds and the scatter), >= 2.
    slice_resolution : int
        Points per axis of the two planar slices, >= 4.

    Returns
    -------
    Workspace

    Raises
    ------
    ValueError
        A parameter is out of range.
    UnreachableError
        No cylinder meets ``min_radius`` / ``height``, or no pose is reachable.
    """
    check_criterion(condition_max, min_radius, height)
    integer(resolution, "resolution", low=4)
    integer(slice_resolution, "slice_resolution", low=4)
    points = resolution**3 + joint_samples**3 + layers * angles * radial + 2 * slice_resolution**2
    check_memory(
        POINT_BYTES * points,
        f"the workspace analysis at resolution {resolution} ({resolution**3:,} grid points)",
        "give a smaller resolution",
    )
    _, samples_p, samples_cond = sample_joint_space(robot, joint_samples)
    cylinder, layer_z, rho = _analyse_cylinder(
        robot, condition_max, min_radius, height, layers, angles, radial, samples_p
    )
    lo = samples_p.min(axis=0)
    hi = samples_p.max(axis=0)
    pad = 0.02 * (hi - lo).max()
    lo, hi = lo - pad, hi + pad
    return Workspace(
        robot=robot,
        condition_max=float(condition_max),
        layer_z=layer_z,
        layer_radius=rho,
        cylinder=cylinder,
        samples_p=samples_p,
        samples_condition=samples_cond,
        sampling={
            "resolution": int(resolution),
            "joint_samples": int(joint_samples),
            "layers": int(layers),
            "angles": int(angles),
            "radial": int(radial),
            "slice_resolution": int(slice_resolution),
        },
        **_grid(robot, lo, hi, resolution),
        **_slices(robot, lo, hi, cylinder.z_centre, slice_resolution),
    )


def _grid(robot: DeltaRobot, lo: FloatArray, hi: FloatArray, n: int) -> dict[str, Any]:
    """The 3-D grid fields of :class:`Workspace`: ``n`` cells per axis over ``[lo, hi]``."""
    edges = [np.linspace(lo[k], hi[k], n + 1) for k in range(3)]
    x, y, z = (0.5 * (e[1:] + e[:-1]) for e in edges)
    grid = np.stack(np.meshgrid(x, y, z, indexing="ij"), axis=-1)
    reach, cond, _, _ = _evaluate(robot, grid.reshape(-1, 3))
    shape = grid.shape[:-1]
    reachable, condition = reach.reshape(shape), cond.reshape(shape)
    return {"x": x, "y": y, "z": z, "reachable": reachable, "condition": condition}


def _slices(
    robot: DeltaRobot, lo: FloatArray, hi: FloatArray, z_mid: float, n: int
) -> dict[str, Any]:
    """The slice fields of :class:`Workspace`: ``n`` points per axis, horizontal at
    ``z_mid`` and vertical at ``y = 0``."""
    half = max(abs(lo[0]), abs(hi[0]), abs(lo[1]), abs(hi[1]))
    xy_x = np.linspace(-half, half, n)
    xy_y = xy_x.copy()
    gx, gy = np.meshgrid(xy_x, xy_y, indexing="ij")
    xy_pts = np.stack([gx, gy, np.full_like(gx, z_mid)], axis=-1)
    xy_cond = _evaluate(robot, xy_pts.reshape(-1, 3))[1].reshape(gx.shape)
    xz_x = xy_x.copy()
    xz_z = np.linspace(lo[2], hi[2], n)
    gx, gz = np.meshgrid(xz_x, xz_z, indexing="ij")
    xz_pts = np.stack([gx, np.zeros_like(gx), gz], axis=-1)
    xz_cond = _evaluate(robot, xz_pts.reshape(-1, 3))[1].reshape(gx.shape)
    return {
        "xy_z": z_mid,
        "xy_x": xy_x,
        "xy_y": xy_y,
        "xy_condition": xy_cond,
        "xz_x": xz_x,
        "xz_z": xz_z,
        "xz_condition": xz_cond,
    }
