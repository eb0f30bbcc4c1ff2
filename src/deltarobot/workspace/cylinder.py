"""The largest usable cylinder on the z axis: the usable disc radius of each layer
(rays, then bisection) and the search over the layer intervals (criteria in
:mod:`deltarobot.workspace`)."""

from __future__ import annotations

import math

import numpy as np

from .._validate import integer, nonnegative, positive, real
from ..errors import UnreachableError
from ..robot import DeltaRobot
from .points import FloatArray, Usable, sample_joint_space
from .results import Cylinder

#: default bound on the condition number of J for the usable (singularity-free) set
DEFAULT_CONDITION_MAX = 4.0


def check_criterion(condition_max: float, min_radius: float, height: float | None) -> None:
    """Check the cylinder criterion (``ValueError`` naming the bad one)."""
    real(condition_max, "condition_max", low=1.0, low_open=True)
    nonnegative(min_radius, "min_radius", unit="m")
    if height is not None:
        positive(height, "height", unit="m")


def _layer_radii(
    usable: Usable, layer_z: FloatArray, r_max: float, angles: int, radial: int
) -> FloatArray:
    """Usable disc radius of each layer, shape (L,) [m] (module docs)."""
    phi = np.linspace(0.0, 2 * math.pi, angles, endpoint=False)
    radius = np.linspace(0.0, r_max, radial + 1)
    cx, sy = np.cos(phi), np.sin(phi)
    zz, pp, rr = np.meshgrid(layer_z, np.arange(angles), radius, indexing="ij")
    pts = np.stack([rr * cx[pp], rr * sy[pp], zz], axis=-1)
    ok = usable(pts)  # (L, A, R)
    first_bad = np.where(ok.all(axis=-1), radial + 1, np.argmin(ok, axis=-1))
    # a ray that never leaves the usable set is cut at r_max
    lo = np.where(first_bad > 0, radius[np.clip(first_bad - 1, 0, radial)], 0.0)
    hi = np.where(first_bad <= radial, radius[np.clip(first_bad, 0, radial)], r_max)
    bisect = (first_bad > 0) & (first_bad <= radial)
    z3 = np.broadcast_to(layer_z[:, None], lo.shape)
    c3 = np.broadcast_to(cx[None, :], lo.shape)
    s3 = np.broadcast_to(sy[None, :], lo.shape)
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        good = usable(np.stack([mid * c3, mid * s3, z3], axis=-1))
        lo = np.where(bisect & good, mid, lo)
        hi = np.where(bisect & ~good, mid, hi)
    ray = np.where(first_bad == 0, 0.0, lo)
    return np.asarray(ray.min(axis=1))


def _best_cylinder(
    layer_z: FloatArray, rho: FloatArray, min_radius: float, height: float | None
) -> Cylinder:
    """Search the layer intervals for the cylinder of the chosen criterion."""
    slack = 1e-9 * (layer_z[-1] - layer_z[0])
    best: tuple[float, float, float, float] | None = None  # (score, radius, z_min, z_max)
    for i in range(layer_z.size):
        radius = np.minimum.accumulate(rho[i:])  # radius of the cylinder from layer i up to j
        span = layer_z[i:] - layer_z[i]
        if height is None:
            vol = np.where(radius >= min_radius, math.pi * radius**2 * span, 0.0)
            j = int(np.argmax(vol))
            if vol[j] > 0 and (best is None or vol[j] > best[0]):
                best = (float(vol[j]), float(radius[j]), float(layer_z[i]), float(layer_z[i + j]))
        elif span[-1] >= height - slack:  # the cylinder ends below the top layer
            r = float(radius[np.flatnonzero(span <= height + slack)[-1]])
            if r > 0 and r >= min_radius and (best is None or r > best[0]):
                best = (r, r, float(layer_z[i]), float(layer_z[i]) + height)
    if best is None:
        need = f"height {height} m and " if height is not None else ""
        raise UnreachableError(
            f"no cylinder with {need}radius >= {min_radius} m fits in the usable workspace; "
            f"the largest usable layer radius is {float(rho.max()):.6g} m"
        )
    criterion = "max-volume" if height is None else "max-radius"
    return Cylinder(radius=best[1], z_min=best[2], z_max=best[3], criterion=criterion)


def largest_cylinder(
    robot: DeltaRobot,
    *,
    condition_max: float = DEFAULT_CONDITION_MAX,
    min_radius: float = 0.0,
    height: float | None = None,
    layers: int = 120,
    angles: int = 72,
    radial: int = 40,
) -> Cylinder:
    """The largest usable cylinder on the z axis (criteria in the module docs).

    Parameters
    ----------
    robot : DeltaRobot
    condition_max : float
        Bound on ``κ(J)`` [-], > 1.
    min_radius : float
        Smallest admissible radius [m] (``height=None``: the volume is maximised over
        cylinders at least this wide).
    height : float, optional
        Required height [m]; then the radius is maximised.
    layers, angles, radial : int
        Sampling: horizontal layers over the workspace's z range, rays per layer, and
        coarse radial steps per ray before bisection.

    Returns
    -------
    Cylinder

    Raises
    ------
    ValueError
        A parameter is out of range.
    UnreachableError
        No cylinder meets ``min_radius`` / ``height``.
    """
    return _analyse_cylinder(robot, condition_max, min_radius, height, layers, angles, radial)[0]


def _analyse_cylinder(
    robot: DeltaRobot,
    condition_max: float,
    min_radius: float,
    height: float | None,
    layers: int,
    angles: int,
    radial: int,
    samples_p: FloatArray | None = None,
) -> tuple[Cylinder, FloatArray, FloatArray]:
    check_criterion(condition_max, min_radius, height)
    integer(layers, "layers", low=2)
    integer(angles, "angles", low=3)
    integer(radial, "radial", low=2)
    if samples_p is None:
        samples_p = sample_joint_space(robot)[1]
    if samples_p.shape[0] == 0:
        raise UnreachableError(f"no elbow-out pose of {robot.name!r} within its joint limits")
    z_lo, z_hi = float(samples_p[:, 2].min()), float(samples_p[:, 2].max())
    r_max = 1.05 * float(np.hypot(samples_p[:, 0], samples_p[:, 1]).max()) + 1e-3 * robot.re
    layer_z = np.linspace(z_lo, z_hi, layers)
    rho = _layer_radii(Usable(robot, condition_max), layer_z, r_max, angles, radial)
    return _best_cylinder(layer_z, rho, min_radius, height), layer_z, rho
