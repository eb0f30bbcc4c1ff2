"""The time-optimal rest-to-rest move along a joint path, by TOPP-RA (``toppra``).

TOPP-RA (Pham and Pham, IEEE T-RO 2018) discretises the path into ``N`` intervals and
finds, by reachability analysis, the largest path speed profile ``ṡ(s)`` whose path
acceleration is constant on each interval and which meets every constraint at every
grid point. Ours are the drive's motor torque (:mod:`.joint_path`, linear in
``(s̈, ṡ²)``, given to TOPP-RA as a canonical linear constraint computed for all grid
points at once) and the link rate (toppra's ``JointVelocityConstraint``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._validate import integer
from ..errors import MissingExtraError
from .joint_path import JointPath

FloatArray = NDArray[np.float64]


def _toppra() -> Any:
    try:
        import toppra
    except ImportError as exc:  # pragma: no cover - the extra is installed in tests
        raise MissingExtraError(
            "the cycle planner needs toppra: pip install 'deltarobot[cycle]'"
        ) from exc
    return toppra


def _toppra_path(path: JointPath) -> Any:
    """``path`` as a toppra geometric path (q, q_s, q_ss from the exact kinematics)."""
    toppra = _toppra()

    base: Any = toppra.interpolator.AbstractGeometricPath

    class _Path(base):
        def __call__(self, ss: Any, order: int = 0) -> FloatArray:
            scalar = np.isscalar(ss)
            c = path.coefficients(np.atleast_1d(ss))
            out = (c.q, c.qs, c.qss)[order]
            return out[0] if scalar else out

        @property
        def dof(self) -> int:
            return 3

        @property
        def path_interval(self) -> FloatArray:
            return np.array([0.0, path.length])

    return _Path()


def _torque_constraint(path: JointPath) -> Any:
    """The motor-torque limit ``|a s̈ + b ṡ² + c| <= planning_limit`` as toppra's
    canonical linear constraint (interpolation: each interval's constant ``s̈`` meets it
    at both of its ends)."""
    toppra = _toppra()
    from toppra.constraint.linear_constraint import canlinear_colloc_to_interpolate

    limit = path.planning_limit()

    base: Any = toppra.constraint.LinearConstraint

    class _Torque(base):
        def __init__(self) -> None:
            super().__init__()
            self.identical = True
            self.discretization_type = toppra.constraint.DiscretizationType.Interpolation

        def get_dof(self) -> int:
            return 3

        def compute_constraint_params(self, _path: Any, gridpoints: Any, *_: Any, **__: Any) -> Any:
            c = path.coefficients(np.asarray(gridpoints))
            f = np.vstack([np.eye(3), -np.eye(3)])
            g = np.full(6, limit)
            return canlinear_colloc_to_interpolate(
                c.a, c.b, c.c, f, g, None, None, np.asarray(gridpoints), identical=True
            )

    return _Torque()


@dataclass(frozen=True)
class MoveProfile:
    """A rest-to-rest path speed profile on a grid, constant ``s̈`` per interval.

    Attributes
    ----------
    s : (K+1,) [m]
        Grid points, 0 to the path length.
    sd : (K+1,) [m/s]
        Path speed at the grid points; 0 at both ends.
    t : (K+1,) [s]
        Time at the grid points (``t[-1]`` is the move's duration).
    """

    s: FloatArray
    sd: FloatArray
    t: FloatArray

    @property
    def sdd(self) -> FloatArray:
        """Path acceleration on each interval (K,) [m/s²]: ``(ṡ²ᵢ₊₁ − ṡ²ᵢ) / 2Δs``."""
        return np.diff(self.sd**2) / (2.0 * np.diff(self.s))

    @property
    def duration(self) -> float:
        """The move's time [s]."""
        return float(self.t[-1])

    @classmethod
    def from_speeds(cls, s: FloatArray, sd: FloatArray) -> MoveProfile:
        """The profile through ``(s, ṡ)``; time from ``Δt = 2Δs / (ṡᵢ + ṡᵢ₊₁)``."""
        sd = np.maximum(np.asarray(sd, dtype=float), 0.0)
        sd[0] = sd[-1] = 0.0
        mean = sd[:-1] + sd[1:]
        if np.any(mean <= 0.0):
            raise ValueError("the speed profile stops inside the path")
        t = np.concatenate([[0.0], np.cumsum(2.0 * np.diff(s) / mean)])
        return cls(np.asarray(s, dtype=float), sd, t)

    def sample(self, times: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(s, ṡ, s̈)`` at ``times`` (M,) [s] in ``[0, duration]``: exact for constant
        ``s̈`` per interval (``s̈`` of the interval the time falls in)."""
        tt = np.clip(np.asarray(times, dtype=float), 0.0, self.duration)
        k = np.clip(np.searchsorted(self.t, tt, side="right") - 1, 0, self.s.size - 2)
        tau = tt - self.t[k]
        u = self.sdd[k]
        sd = np.maximum(self.sd[k] + u * tau, 0.0)
        s = np.minimum(self.s[k] + self.sd[k] * tau + 0.5 * u * tau**2, self.s[-1])
        return s, sd, u


def time_optimal(path: JointPath, *, grid: int = 800) -> MoveProfile:
    """The time-optimal rest-to-rest :class:`MoveProfile` along ``path`` on ``grid``
    intervals (>= 20) by TOPP-RA.

    Raises
    ------
    RuntimeError
        TOPP-RA finds no feasible profile (the drive cannot hold the robot still on some
        part of the path: gravity alone exceeds the torque limit).
    """
    n = integer(grid, "grid", low=20)
    toppra = _toppra()
    s = np.linspace(0.0, path.length, n + 1)
    vel = toppra.constraint.JointVelocityConstraint(np.full(3, path.limits.speed_limit))
    algo = toppra.algorithm.TOPPRA(
        [_torque_constraint(path), vel], _toppra_path(path), gridpoints=s, solver_wrapper="seidel"
    )
    _, sd, _ = algo.compute_parameterization(0.0, 0.0)
    if sd is None:
        raise RuntimeError(
            f"TOPP-RA found no feasible motion along the gate for drive "
            f"{path.limits.preset!r}: the torque limit cannot hold the robot on the path"
        )
    return MoveProfile.from_speeds(s, np.asarray(sd, dtype=float))
