"""Closed-form kinematics of the Delta robot, vectorised over leading dimensions.

Conventions: base plane z = 0 with the platform below (z < 0), gravity along -z;
leg 1 in the YZ plane on the -y side, legs 2 and 3 are leg 1 turned by +120° and
-120° about z; θ = 0 is a horizontal upper arm, positive downward; elbow-out branch.
All functions accept arrays of shape ``(..., 3)`` and return matching shapes.
"""

from __future__ import annotations

from enum import IntEnum
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _kinematics_kernels as K
from ._validate import is_real
from .errors import InvalidInputError, SingularityError, UnreachableError
from .robot import DeltaRobot

FloatArray = NDArray[np.float64]

#: threshold on |det J_p| = |det A| / re^3 (unit forearm rows) below which the Jacobian is
#: not formed. Near a direct singularity det J_p shrinks like the square root of the
#: distance in θ (the platform meets the plane of the sphere centres at a fold of the
#: assembly domain), so a threshold below ~1e-8 could never be met in double precision.
DIRECT_SINGULARITY_TOL = 1e-6


_KINDS = {
    "b": "booleans",
    "U": "strings",
    "S": "bytes",
    "O": "values that are not all real numbers",
    "M": "dates",
    "m": "time deltas",
}


def _short(arr: NDArray[Any]) -> str:
    """The first few entries of ``arr``, flattened."""
    text = repr(arr.ravel()[:6].tolist())
    text = text if len(text) <= 80 else text[:76] + "...]"
    return text if arr.size <= 6 else f"{text[:-1]}, ...] (shape {arr.shape})"


def as_vectors(value: ArrayLike, name: str, unit: str) -> FloatArray:
    """``value`` as a float array of shape (..., 3), finite, or an error naming it.

    Raises
    ------
    InvalidInputError
        (a ``ValueError``) Not real numbers (complex, strings, objects that are not
        numbers: the imaginary part is never dropped), the last axis is not of length 3,
        or some entries are NaN or infinite (the message lists the first offending
        indices).
    """
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError) as exc:  # e.g. ragged nested lists
        raise InvalidInputError(
            f"{name} must be an array of shape (..., 3) [{unit}]: {exc}"
        ) from None
    if raw.dtype.kind == "c":
        raise InvalidInputError(
            f"{name} must be real [{unit}], got complex values (the imaginary part is not "
            "dropped; pass the real part, e.g. np.real(...), if that is what you mean)"
        )
    if raw.dtype.kind not in "iuf" and not (raw.dtype == object and all(map(is_real, raw.flat))):
        raise InvalidInputError(
            f"{name} must be real numbers [{unit}], got "
            f"{_KINDS.get(raw.dtype.kind, f'values of type {raw.dtype}')}: {_short(raw)}"
        )
    try:
        arr = np.asarray(raw, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{name} must be real numbers [{unit}]: {exc}") from None
    if arr.ndim == 0 or arr.shape[-1] != 3:
        raise InvalidInputError(f"{name} must have shape (..., 3) [{unit}], got shape {arr.shape}")
    bad = ~np.isfinite(arr).all(axis=-1)
    if bad.any():
        where = f" at index {_indices(bad)}" if bad.ndim else ""
        raise InvalidInputError(
            f"{name} must be finite [{unit}]; got NaN or inf{where}: {arr[bad].tolist()}"
        )
    return arr


def _geometry(robot: DeltaRobot) -> Any:
    """``robot``'s kernel geometry, or :class:`InvalidInputError` for anything but a robot."""
    if not isinstance(robot, DeltaRobot):
        raise InvalidInputError(
            f"robot must be a DeltaRobot (e.g. dr.presets.thesis()), got {type(robot).__name__}"
        )
    return robot.geometry()


def _where(flat_index: int, lead: tuple[int, ...]) -> tuple[int, ...]:
    """Index into the leading dimensions ``lead`` of flat index ``flat_index``, as ints."""
    if not lead:
        return ()
    return tuple(int(v) for v in np.unravel_index(int(flat_index), lead))


def _at(flat_index: int, lead: tuple[int, ...]) -> str:
    """``"index (i, j) "`` for a batch, nothing for a single point."""
    return f"index {_where(flat_index, lead)} " if lead else ""


def _indices(mask: NDArray[np.bool_], limit: int = 5) -> str:
    idx = np.argwhere(mask)
    shown = ", ".join(
        str(tuple(int(v) for v in row)) if len(row) != 1 else str(int(row[0]))
        for row in idx[:limit]
    )
    if mask.ndim == 0:
        return "()"
    more = f" and {len(idx) - limit} more" if len(idx) > limit else ""
    return shown + more


def inverse_kinematics(robot: DeltaRobot, p: ArrayLike) -> FloatArray:
    """Joint angles that put the platform centre at ``p``.

    Parameters
    ----------
    robot : DeltaRobot
    p : array_like, shape (..., 3)
        Platform centre [m].

    Returns
    -------
    theta : ndarray, shape (..., 3)
        Joint angles [rad], elbow-out branch. Joint limits are not applied here (the
        geometry alone decides); ``check_workspace`` and the workspace analysis apply them.

    Raises
    ------
    InvalidInputError
        (a ``ValueError``) ``p`` is not real numbers (NaN, inf, complex), or has the
        wrong shape.
    UnreachableError
        Some point is outside the workspace (or not below the base plane, z >= 0); the
        message names the indices, the points and the first leg that cannot reach each.
    """
    pts = as_vectors(p, "p", "m")
    flat = np.ascontiguousarray(pts.reshape(-1, 3))
    theta = np.empty_like(flat)
    status = np.empty(flat.shape[0], dtype=np.int64)
    K.ik_batch(_geometry(robot), flat, theta, status)
    # the platform hangs below the base: a point above it is reached, if at all, only in
    # the other assembly mode, whose forward kinematics would not return it
    status[flat[:, 2] >= 0.0] = -1
    if status.any():
        bad = np.flatnonzero(status)

        def why(code: int) -> str:
            return "z >= 0, not below the base plane" if code < 0 else f"leg {code}"

        shown = "; ".join(
            f"{_at(i, pts.shape[:-1])}p={flat[i].tolist()} m ({why(int(status[i]))})"
            for i in bad[:5]
        )
        more = f"; and {bad.size - 5} more" if bad.size > 5 else ""
        raise UnreachableError(
            f"{bad.size} point(s) outside the workspace of {robot.name!r}: {shown}{more}"
        )
    return theta.reshape(pts.shape)


def forward_kinematics(robot: DeltaRobot, theta: ArrayLike) -> FloatArray:
    """Platform centre [m], shape (..., 3), for the joint angles ``theta`` [rad], shape
    (..., 3): the solution below the elbows (the inverse of :func:`inverse_kinematics`).

    Raises
    ------
    InvalidInputError
        (a ``ValueError``) ``theta`` is not real numbers (NaN, inf, complex), or has the
        wrong shape.
    UnreachableError
        The forearms cannot close the loops for some angles (elbows too far apart).
    SingularityError
        The three sphere centres are collinear (degenerate geometry).
    """
    th = as_vectors(theta, "theta", "rad")
    flat = np.ascontiguousarray(th.reshape(-1, 3))
    p = np.empty_like(flat)
    status = np.empty(flat.shape[0], dtype=np.int64)
    K.fk_batch(_geometry(robot), flat, p, status)
    _raise_for_status(status, flat, th.shape, "theta", robot)
    return p.reshape(th.shape)


def _raise_for_status(
    status: NDArray[np.int64],
    flat: FloatArray,
    shape: tuple[int, ...],
    name: str,
    robot: DeltaRobot,
) -> None:
    if not status.any():
        return
    bad = np.flatnonzero(status)
    first = bad[0]
    where = _where(first, shape[:-1])
    n = f"{bad.size} configuration(s), first at index {where}: {name}={flat[first].tolist()}"
    code = status[first]
    if code == K.UNREACHABLE:
        raise UnreachableError(f"forearms of {robot.name!r} cannot close the loops for {n}")
    if code == K.DEGENERATE:
        raise SingularityError(f"sphere centres are collinear (degenerate pose) for {n}")
    raise SingularityError(
        f"direct (parallel) singularity, the platform Jacobian cannot be inverted, for {n}"
    )


def kinematic_state(
    robot: DeltaRobot, theta: ArrayLike, theta_dot: ArrayLike | None = None
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Platform position, Jacobian and its time derivative.

    Parameters
    ----------
    theta : array_like, shape (..., 3)
        Joint angles [rad].
    theta_dot : array_like, shape (..., 3), optional
        Joint rates [rad/s]; zero if omitted (then J̇ = 0).

    Returns
    -------
    p : (..., 3) [m]; J : (..., 3, 3) with ṗ = J θ̇ [m/rad]; J_dot : (..., 3, 3) [m/(rad s)].

    Raises
    ------
    InvalidInputError, UnreachableError, SingularityError
        As :func:`forward_kinematics`; SingularityError also at a direct singularity.
    """
    th = as_vectors(theta, "theta", "rad")
    td = np.zeros_like(th) if theta_dot is None else as_vectors(theta_dot, "theta_dot", "rad/s")
    th, td = np.broadcast_arrays(th, td)
    flat = np.ascontiguousarray(th.reshape(-1, 3))
    flat_d = np.ascontiguousarray(td.reshape(-1, 3))
    n = flat.shape[0]
    p = np.empty((n, 3))
    jac = np.empty((n, 3, 3))
    jdot = np.empty((n, 3, 3))
    status = np.empty(n, dtype=np.int64)
    K.jacobian_batch(_geometry(robot), flat, flat_d, p, jac, jdot, status, DIRECT_SINGULARITY_TOL)
    _raise_for_status(status, flat, th.shape, "theta", robot)
    lead = th.shape[:-1]
    return p.reshape(*lead, 3), jac.reshape(*lead, 3, 3), jdot.reshape(*lead, 3, 3)


def jacobian(robot: DeltaRobot, theta: ArrayLike) -> FloatArray:
    """Jacobian ``J`` with ``ṗ = J θ̇``, shape (..., 3, 3) [m/rad].

    Raises
    ------
    SingularityError
        At a direct singularity, where ``J`` does not exist.
    """
    return kinematic_state(robot, theta)[1]


def jacobian_dot(robot: DeltaRobot, theta: ArrayLike, theta_dot: ArrayLike) -> FloatArray:
    """Time derivative of the Jacobian along ``θ̇``, shape (..., 3, 3) [m/(rad s)]."""
    return kinematic_state(robot, theta, theta_dot)[2]


def thesis_jacobians(robot: DeltaRobot, theta: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """The thesis's two-part Jacobian (eq. 3.48, 3.51-3.53): ``J_p ṗ = J_θ θ̇``.

    Returns
    -------
    J_p : (..., 3, 3)
        Rows are the unit vectors along the forearms, platform side minus elbow side
        (the thesis's ``b̂_i``) [-].
    J_theta : (..., 3, 3)
        Diagonal, ``b̂_i · ∂c_i/∂θ_i`` [m]; its magnitude is the thesis's
        ``a sin θ_2i sin θ_3i``.
    """
    th = as_vectors(theta, "theta", "rad")
    flat = np.ascontiguousarray(th.reshape(-1, 3))
    n = flat.shape[0]
    jp = np.empty((n, 3, 3))
    jt = np.empty((n, 3, 3))
    status = np.empty(n, dtype=np.int64)
    K.thesis_jacobians_batch(_geometry(robot), flat, jp, jt, status)
    _raise_for_status(status, flat, th.shape, "theta", robot)
    lead = th.shape[:-1]
    return jp.reshape(*lead, 3, 3), jt.reshape(*lead, 3, 3)


class Singularity(IntEnum):
    """Kinds of singular configuration (thesis §3.5)."""

    NONE = 0
    INVERSE = 1  #: det J_θ = 0, eq. (3.55)-(3.56): a forearm in the plane of its arm's motion
    DIRECT = 2  #: det J_p = 0, eq. (3.57)-(3.58): the forearms lose their span
    BOTH = 3


def singularity_measures(robot: DeltaRobot, theta: ArrayLike) -> dict[str, FloatArray]:
    """Distances from singularity, each of shape (...,).

    Returns
    -------
    dict with
        ``inverse``: min_i |J_θ,ii| / rf = min_i |sin θ_2i sin θ_3i| in [0, 1];
        ``direct``: smallest singular value of ``J_p`` (unit rows) in [0, 1];
        ``condition``: condition number of ``J`` (inf at either singularity);
        ``sigma_min``: smallest singular value of ``J`` [m/rad].
    """
    jp, jt = thesis_jacobians(robot, theta)
    inverse = np.min(np.abs(np.diagonal(jt, axis1=-2, axis2=-1)), axis=-1) / robot.rf
    direct = np.linalg.svd(jp, compute_uv=False)[..., -1]
    safe = direct > 1e-12
    jac = np.where(
        safe[..., None, None],
        np.linalg.solve(np.where(safe[..., None, None], jp, np.eye(3)), jt),
        0.0,
    )
    sv = np.linalg.svd(jac, compute_uv=False)
    with np.errstate(divide="ignore"):
        cond = np.where(
            sv[..., -1] > 0, sv[..., 0] / np.where(sv[..., -1] > 0, sv[..., -1], 1.0), np.inf
        )
    cond = np.where(safe, cond, np.inf)
    return {"inverse": inverse, "direct": direct, "condition": cond, "sigma_min": sv[..., -1]}


def classify_singularity(
    robot: DeltaRobot, theta: ArrayLike, tol: float = 1e-6
) -> NDArray[np.int64]:
    """:class:`Singularity` code of each configuration, shape (...,).

    A configuration is inverse-singular when ``singularity_measures()["inverse"] < tol``
    and direct-singular when ``singularity_measures()["direct"] < tol``.
    """
    m = singularity_measures(robot, theta)
    code = np.where(m["inverse"] < tol, int(Singularity.INVERSE), 0)
    code = code + np.where(m["direct"] < tol, int(Singularity.DIRECT), 0)
    return np.asarray(code, dtype=np.int64)


def passive_angles(robot: DeltaRobot, theta: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """The thesis's passive angles θ_2i and θ_3i [rad] (Fig. 3.12), each (..., 3).

    θ_3i is the angle between forearm i and its joint axis; θ_2i the angle between
    the upper arm and the forearm's projection on the arm's plane of motion.
    """
    jp, _ = thesis_jacobians(robot, theta)
    th = as_vectors(theta, "theta", "rad")
    phi = np.arctan2(K.SIN_PHI, K.COS_PHI)
    axis = np.stack([np.cos(phi), np.sin(phi), np.zeros(3)], axis=-1)  # joint axis of each leg
    cos3 = np.einsum("...ik,ik->...i", jp, axis)
    theta3 = np.arccos(np.clip(cos3, -1.0, 1.0))
    # arm direction (outward, down by θ) in world frame
    out = np.stack([np.sin(phi), -np.cos(phi), np.zeros(3)], axis=-1)
    arm = np.cos(th)[..., None] * out + np.sin(th)[..., None] * np.array([0.0, 0.0, -1.0])
    proj = jp - cos3[..., None] * axis
    norm = np.linalg.norm(proj, axis=-1)
    cos2 = np.einsum("...ik,...ik->...i", arm, proj) / np.where(norm > 0, norm, 1.0)
    theta2 = np.arccos(np.clip(cos2, -1.0, 1.0))
    return theta2, theta3
