"""Reachable workspace, its well-conditioned part and the largest usable cylinder.

Definitions (all in SI, z < 0 below the base):

* A Cartesian point is **reachable** when inverse kinematics finds the elbow-out
  solution for all three legs, every angle lies within ``[theta_min, theta_max]`` and
  forward kinematics of those angles comes back to the point (the platform is in the
  robot's usual assembly mode, below the plane of the sphere centres).
* Its **condition number** is ``κ = σ_max / σ_min`` of the Jacobian ``J`` (``ṗ = J θ̇``,
  every entry in m/rad, so κ is free of unit choices); κ = 1 is isotropic, κ → ∞ at
  either kind of singularity (thesis §3.5). **Dexterity** is ``1/κ`` in [0, 1].
* The **usable** (singularity-free) set is the reachable set with ``κ <= condition_max``.
* The **largest usable cylinder** has the z axis as its axis and lies inside the usable
  set. The workspace is cut into horizontal layers; in each layer the usable disc radius
  ``ρ(z)`` is the distance from the axis to the nearest point that is not usable (found
  along rays: a coarse radial scan, then bisection). A cylinder spanning layers ``z_i``
  to ``z_j`` has radius ``min ρ(z_k)`` over those layers. Two criteria:

  - ``height=None`` (default): the cylinder of **largest volume** ``π ρ² h`` among those
    with ``ρ >= min_radius``;
  - ``height=H``: the cylinder of **largest radius** among those at least ``H`` tall
    (its reported height is ``H``, placed where the radius is largest).

  The check is exact at the sampled layers and rays; between them it is as good as
  the sampling (``layers``, ``angles``), which the summary reports.

:func:`analyse_workspace` computes everything at once and returns a frozen
:class:`Workspace`; :func:`condition_map` evaluates arbitrary points; figures are
drawn by :mod:`deltarobot.report.workspace_figures`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _kinematics_kernels as K
from ._jit import njit
from .errors import UnreachableError
from .kinematics import as_vectors
from .robot import DeltaRobot

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

#: default bound on the condition number of J for the usable (singularity-free) set
DEFAULT_CONDITION_MAX = 4.0

# status codes of the point kernels
REACHABLE = 0
OUT_OF_REACH = 1  #: some leg cannot close its loop
JOINT_LIMIT = 2  #: an angle is outside [theta_min, theta_max]
OTHER_MODE = 3  #: not the elbow-out / platform-below assembly mode


# --- compiled kernels ---------------------------------------------------------------------


@njit
def _conditioning(jac):
    """``(κ, σ_min)`` of a 3x3 matrix from the eigenvalues of ``JᵀJ`` (closed form).

    σ_min is taken as ``|det J| / (σ_1 σ_2)``, which keeps its relative accuracy far
    closer to a singularity than the smallest eigenvalue itself would.
    """
    m00 = jac[0, 0] * jac[0, 0] + jac[1, 0] * jac[1, 0] + jac[2, 0] * jac[2, 0]
    m11 = jac[0, 1] * jac[0, 1] + jac[1, 1] * jac[1, 1] + jac[2, 1] * jac[2, 1]
    m22 = jac[0, 2] * jac[0, 2] + jac[1, 2] * jac[1, 2] + jac[2, 2] * jac[2, 2]
    m01 = jac[0, 0] * jac[0, 1] + jac[1, 0] * jac[1, 1] + jac[2, 0] * jac[2, 1]
    m02 = jac[0, 0] * jac[0, 2] + jac[1, 0] * jac[1, 2] + jac[2, 0] * jac[2, 2]
    m12 = jac[0, 1] * jac[0, 2] + jac[1, 1] * jac[1, 2] + jac[2, 1] * jac[2, 2]
    det = (
        jac[0, 0] * (jac[1, 1] * jac[2, 2] - jac[1, 2] * jac[2, 1])
        - jac[0, 1] * (jac[1, 0] * jac[2, 2] - jac[1, 2] * jac[2, 0])
        + jac[0, 2] * (jac[1, 0] * jac[2, 1] - jac[1, 1] * jac[2, 0])
    )
    q = (m00 + m11 + m22) / 3.0
    off = m01 * m01 + m02 * m02 + m12 * m12
    p2 = (m00 - q) ** 2 + (m11 - q) ** 2 + (m22 - q) ** 2 + 2.0 * off
    if p2 <= 1e-30 * q * q:
        if q <= 0.0:
            return math.inf, 0.0
        return 1.0, math.sqrt(q)  # isotropic
    p = math.sqrt(p2 / 6.0)
    b00 = (m00 - q) / p
    b11 = (m11 - q) / p
    b22 = (m22 - q) / p
    b01 = m01 / p
    b02 = m02 / p
    b12 = m12 / p
    r = 0.5 * (
        b00 * (b11 * b22 - b12 * b12)
        - b01 * (b01 * b22 - b12 * b02)
        + b02 * (b01 * b12 - b11 * b02)
    )
    r = min(1.0, max(-1.0, r))
    phi = math.acos(r) / 3.0
    lam1 = q + 2.0 * p * math.cos(phi)
    lam3 = q + 2.0 * p * math.cos(phi + 2.0 * math.pi / 3.0)
    lam2 = 3.0 * q - lam1 - lam3
    if lam2 < lam3:
        lam2 = lam3
    if det == 0.0 or lam1 <= 0.0 or lam2 <= 0.0:
        return math.inf, 0.0
    s1 = math.sqrt(lam1)
    s_min = abs(det) / (s1 * math.sqrt(lam2))
    return s1 / s_min, s_min


@njit
def _measure_points(geom, lo, hi, points, theta_out, cond_out, sigma_out, status_out):
    """Reachability and conditioning of Cartesian ``points`` (N, 3); NaN where unreachable."""
    work = np.empty((K.N_WORK, 3, 3))
    p = np.empty(3)
    jac = np.empty((3, 3))
    jdot = np.empty((3, 3))
    zero = np.zeros(3)
    tol = 1e-9 * (geom[2] + geom[3])
    for n in range(points.shape[0]):
        th = theta_out[n]
        cond_out[n] = math.nan
        sigma_out[n] = math.nan
        if K.ik_point(geom, points[n, 0], points[n, 1], points[n, 2], th) != K.OK:
            status_out[n] = OUT_OF_REACH
            continue
        if th[0] < lo or th[0] > hi or th[1] < lo or th[1] > hi or th[2] < lo or th[2] > hi:
            status_out[n] = JOINT_LIMIT
            continue
        st = K.kinematic_state(geom, th, zero, work, p, jac, jdot, 0.0)
        if st != K.OK and st != K.DIRECT_SINGULAR:
            status_out[n] = OTHER_MODE
            continue
        err = abs(p[0] - points[n, 0]) + abs(p[1] - points[n, 1]) + abs(p[2] - points[n, 2])
        if err > tol:
            status_out[n] = OTHER_MODE
            continue
        status_out[n] = REACHABLE
        if st == K.DIRECT_SINGULAR:
            cond_out[n] = math.inf
            sigma_out[n] = 0.0
        else:
            cond_out[n], sigma_out[n] = _conditioning(jac)


@njit
def _measure_joints(geom, theta, p_out, cond_out, status_out):
    """Forward kinematics and conditioning of joint samples ``theta`` (N, 3).

    ``status_out`` is REACHABLE for elbow-out poses (``(p - c_i)·∂c_i/∂θ_i > 0`` for
    every leg, the branch inverse kinematics returns), else OTHER_MODE or OUT_OF_REACH.
    """
    work = np.empty((K.N_WORK, 3, 3))
    jac = np.empty((3, 3))
    jdot = np.empty((3, 3))
    zero = np.zeros(3)
    for n in range(theta.shape[0]):
        cond_out[n] = math.nan
        st = K.kinematic_state(geom, theta[n], zero, work, p_out[n], jac, jdot, 0.0)
        if st != K.OK and st != K.DIRECT_SINGULAR:
            status_out[n] = OUT_OF_REACH
            continue
        c = work[K.W_C]
        u = work[K.W_U]
        status_out[n] = REACHABLE
        for i in range(3):
            b = 0.0
            for k in range(3):
                b += (p_out[n, k] - c[i, k]) * u[i, k]
            if b <= 0.0:
                status_out[n] = OTHER_MODE
        if status_out[n] == REACHABLE:
            if st == K.DIRECT_SINGULAR:
                cond_out[n] = math.inf
            else:
                cond_out[n] = _conditioning(jac)[0]


# --- point-wise API ---------------------------------------------------------------------


def condition_map(robot: DeltaRobot, points: ArrayLike) -> tuple[BoolArray, FloatArray]:
    """Reachability and condition number of ``J`` at Cartesian points.

    Parameters
    ----------
    robot : DeltaRobot
    points : array_like, shape (..., 3)
        Platform centres [m].

    Returns
    -------
    reachable : ndarray of bool, shape (...,)
        Elbow-out, within the joint limits, in the usual assembly mode (module docs).
    condition : ndarray, shape (...,)
        ``κ(J)`` [-], ``inf`` at a singularity, NaN where not reachable.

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
    _check_int("n", n, 2)
    axis = np.linspace(robot.theta_min, robot.theta_max, n)
    grid = np.stack(np.meshgrid(axis, axis, axis, indexing="ij"), axis=-1).reshape(-1, 3)
    grid = np.ascontiguousarray(grid)
    p = np.empty_like(grid)
    cond = np.empty(grid.shape[0])
    status = np.empty(grid.shape[0], dtype=np.int64)
    _measure_joints(robot.geometry(), grid, p, cond, status)
    keep = status == REACHABLE
    return grid[keep], p[keep], cond[keep]


# --- results ------------------------------------------------------------------------------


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


# --- the analysis -----------------------------------------------------------------------


def _check_int(name: str, value: object, minimum: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")


def _check_criterion(condition_max: float, min_radius: float, height: float | None) -> None:
    if not (isinstance(condition_max, int | float) and 1.0 < condition_max < math.inf):
        raise ValueError(f"condition_max must be a finite number > 1, got {condition_max!r}")
    if not (isinstance(min_radius, int | float) and 0.0 <= min_radius < math.inf):
        raise ValueError(f"min_radius must be finite and >= 0 m, got {min_radius!r}")
    if height is not None and not (isinstance(height, int | float) and 0.0 < height < math.inf):
        raise ValueError(f"height must be None or a finite length > 0 m, got {height!r}")


class _Usable:
    """``usable(points)`` (..., 3) -> (...,) for one robot and condition bound."""

    def __init__(self, robot: DeltaRobot, condition_max: float) -> None:
        self.robot = robot
        self.condition_max = condition_max

    def __call__(self, pts: FloatArray) -> BoolArray:
        reach, cond, _, _ = _evaluate(self.robot, pts.reshape(-1, 3))
        with np.errstate(invalid="ignore"):
            ok = reach & (cond <= self.condition_max)
        return ok.reshape(pts.shape[:-1])


def _layer_radii(
    usable: _Usable, layer_z: FloatArray, r_max: float, angles: int, radial: int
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
    _check_criterion(condition_max, min_radius, height)
    _check_int("layers", layers, 2)
    _check_int("angles", angles, 3)
    _check_int("radial", radial, 2)
    if samples_p is None:
        samples_p = sample_joint_space(robot)[1]
    if samples_p.shape[0] == 0:
        raise UnreachableError(f"no elbow-out pose of {robot.name!r} within its joint limits")
    z_lo, z_hi = float(samples_p[:, 2].min()), float(samples_p[:, 2].max())
    r_max = 1.05 * float(np.hypot(samples_p[:, 0], samples_p[:, 1]).max()) + 1e-3 * robot.re
    layer_z = np.linspace(z_lo, z_hi, layers)
    rho = _layer_radii(_Usable(robot, condition_max), layer_z, r_max, angles, radial)
    return _best_cylinder(layer_z, rho, min_radius, height), layer_z, rho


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
    condition_max : float
        Bound on ``κ(J)`` for the usable set [-], > 1.
    min_radius, height : float
        Cylinder criterion (module docs, :func:`largest_cylinder`) [m].
    resolution : int
        Grid points per axis of the 3-D grid (volumes and statistics), >= 4.
    joint_samples : int
        Points per joint of the joint-space grid (bounds and the scatter), >= 2.
    layers, angles, radial : int
        Cylinder search sampling (:func:`largest_cylinder`).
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
    _check_criterion(condition_max, min_radius, height)
    _check_int("resolution", resolution, 4)
    _check_int("slice_resolution", slice_resolution, 4)
    _, samples_p, samples_cond = sample_joint_space(robot, joint_samples)
    cylinder, layer_z, rho = _analyse_cylinder(
        robot, condition_max, min_radius, height, layers, angles, radial, samples_p
    )
    lo = samples_p.min(axis=0)
    hi = samples_p.max(axis=0)
    pad = 0.02 * (hi - lo).max()
    lo, hi = lo - pad, hi + pad
    edges = [np.linspace(lo[k], hi[k], resolution + 1) for k in range(3)]
    x, y, z = (0.5 * (e[1:] + e[:-1]) for e in edges)
    grid = np.stack(np.meshgrid(x, y, z, indexing="ij"), axis=-1)
    reach, cond, _, _ = _evaluate(robot, grid.reshape(-1, 3))
    shape = grid.shape[:-1]

    half = max(abs(lo[0]), abs(hi[0]), abs(lo[1]), abs(hi[1]))
    xy_x = np.linspace(-half, half, slice_resolution)
    xy_y = xy_x.copy()
    gx, gy = np.meshgrid(xy_x, xy_y, indexing="ij")
    xy_pts = np.stack([gx, gy, np.full_like(gx, cylinder.z_centre)], axis=-1)
    xy_cond = _evaluate(robot, xy_pts.reshape(-1, 3))[1].reshape(gx.shape)
    xz_x = xy_x.copy()
    xz_z = np.linspace(lo[2], hi[2], slice_resolution)
    gx, gz = np.meshgrid(xz_x, xz_z, indexing="ij")
    xz_pts = np.stack([gx, np.zeros_like(gx), gz], axis=-1)
    xz_cond = _evaluate(robot, xz_pts.reshape(-1, 3))[1].reshape(gx.shape)

    return Workspace(
        robot=robot,
        condition_max=float(condition_max),
        x=x,
        y=y,
        z=z,
        reachable=reach.reshape(shape),
        condition=cond.reshape(shape),
        layer_z=layer_z,
        layer_radius=rho,
        cylinder=cylinder,
        xy_z=cylinder.z_centre,
        xy_x=xy_x,
        xy_y=xy_y,
        xy_condition=xy_cond,
        xz_x=xz_x,
        xz_z=xz_z,
        xz_condition=xz_cond,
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
    )
