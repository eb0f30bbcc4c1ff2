"""The pick-and-place gate: up ``height``, across ``width``, down ``height``, corners blended.

The path of the platform centre from the pick point to the place point, parameterised by
a path coordinate ``s`` [m] (arc length on the straight parts, close to it in the
blends). Each corner of the polyline pick → up → across → down → place is replaced by a
quintic blend that starts ``blend`` before the corner and ends ``blend`` after it, with
the lines' unit tangent and zero curvature at both ends, so ``p(s)`` is twice
continuously differentiable (curvature continuous: no jump of the joint accelerations at
the joins). With ``blend = height`` (the default) the path leaves the pick point and
reaches the place point vertically and has no vertical straight part.

Frames as the rest of the project: z up, the platform below the base (z < 0). The pick
and place points are ``center ∓ (width/2) d̂`` with ``d̂ = (cos heading, sin heading, 0)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validate import positive, real

FloatArray = NDArray[np.float64]

#: the Adept cycle: 25 mm up, 305 mm across, 25 mm down [m]
ADEPT_HEIGHT = 0.025
ADEPT_WIDTH = 0.305


def _hermite5(u: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Quintic Hermite basis for (P0, V0, V1, P1) with zero second derivative at both ends:
    values, first and second derivatives in ``u`` (each (4, N))."""
    u2, u3, u4, u5 = u * u, u**3, u**4, u**5
    h = np.array(
        [
            1 - 10 * u3 + 15 * u4 - 6 * u5,
            u - 6 * u3 + 8 * u4 - 3 * u5,
            -4 * u3 + 7 * u4 - 3 * u5,
            10 * u3 - 15 * u4 + 6 * u5,
        ]
    )
    dh = np.array(
        [
            -30 * u2 + 60 * u3 - 30 * u4,
            1 - 18 * u2 + 32 * u3 - 15 * u4,
            -12 * u2 + 28 * u3 - 15 * u4,
            30 * u2 - 60 * u3 + 30 * u4,
        ]
    )
    ddh = np.array(
        [
            -60 * u + 180 * u2 - 120 * u3,
            -36 * u + 96 * u2 - 60 * u3,
            -24 * u + 84 * u2 - 60 * u3,
            60 * u - 180 * u2 + 120 * u3,
        ]
    )
    return h, dh, ddh


@dataclass(frozen=True)
class _Piece:
    """One piece of the gate on ``[s0, s0 + length]``: a line or a quintic blend."""

    s0: float
    length: float
    start: FloatArray  # (3,) [m]
    end: FloatArray  # (3,) [m]
    t0: FloatArray  # unit tangent at the start (3,)
    t1: FloatArray  # unit tangent at the end (3,)
    line: bool

    def evaluate(self, s: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        u = (s - self.s0) / self.length
        if self.line:
            p = self.start + u[:, None] * (self.end - self.start)
            ps = np.broadcast_to(self.t0, p.shape).copy()
            return p, ps, np.zeros_like(p)
        h, dh, ddh = _hermite5(u)
        coef = np.array([self.start, self.length * self.t0, self.length * self.t1, self.end])
        return (
            h.T @ coef,
            (dh.T @ coef) / self.length,
            (ddh.T @ coef) / self.length**2,
        )


def _blend_length(a: FloatArray, corner: FloatArray, b: FloatArray) -> float:
    """The blend's parameter length: its arc length, found as a fixed point (the blend's
    shape depends on it through the end tangents' scale)."""
    ta = (corner - a) / np.linalg.norm(corner - a)
    tb = (b - corner) / np.linalg.norm(b - corner)
    length = float(np.linalg.norm(b - a))
    u = np.linspace(0.0, 1.0, 401)
    for _ in range(20):
        piece = _Piece(0.0, length, a, b, ta, tb, line=False)
        p = piece.evaluate(u * length)[0]
        new = float(np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1)))
        if abs(new - length) < 1e-12:
            break
        length = new
    return length


@dataclass(frozen=True)
class Gate:
    """The gate path from the pick point to the place point (module docs).

    Parameters
    ----------
    center : (3,) [m]
        Midpoint between the pick and place points (their common height).
    height : float
        Rise above the pick and place points [m], > 0 (Adept: 0.025).
    width : float
        Distance from pick to place [m], > 0 (Adept: 0.305).
    heading : float
        Direction of the move in the XY plane [rad], from +x towards +y.
    blend : float or None
        How far before and after each corner the blend runs [m], in
        ``(0, min(height, width/2)]``; ``None``: ``height``.
    reverse : bool
        The same gate from the place point back to the pick point.
    """

    center: tuple[float, float, float]
    height: float = ADEPT_HEIGHT
    width: float = ADEPT_WIDTH
    heading: float = 0.0
    blend: float | None = None
    reverse: bool = False

    def __post_init__(self) -> None:
        c = tuple(real(v, f"Gate.center[{i}]", unit="m") for i, v in enumerate(self.center))
        if len(c) != 3:
            raise ValueError(f"Gate.center must have 3 coordinates [m], got {self.center!r}")
        object.__setattr__(self, "center", c)
        h = positive(self.height, "Gate.height", unit="m")
        w = positive(self.width, "Gate.width", unit="m")
        real(self.heading, "Gate.heading", unit="rad")
        if self.blend is not None:
            real(self.blend, "Gate.blend", low=0.0, high=min(h, w / 2), low_open=True, unit="m")
        if not isinstance(self.reverse, bool):
            raise ValueError(f"Gate.reverse must be True or False, got {self.reverse!r}")

    @property
    def blend_distance(self) -> float:
        """The blend actually used [m]."""
        return float(self.height if self.blend is None else self.blend)

    def direction(self) -> FloatArray:
        """``d̂`` (3,), the horizontal direction from the pick to the place point."""
        return np.array([math.cos(self.heading), math.sin(self.heading), 0.0])

    def corners(self) -> FloatArray:
        """Start, the two upper corners and the end of the polyline, (4, 3) [m]."""
        c, d = np.array(self.center), self.direction()
        up = np.array([0.0, 0.0, self.height])
        pick, place = c - 0.5 * self.width * d, c + 0.5 * self.width * d
        pts = np.array([pick, pick + up, place + up, place])
        return pts[::-1].copy() if self.reverse else pts

    @property
    def start(self) -> FloatArray:
        """Where the move starts (the pick point, or the place point if ``reverse``) [m]."""
        return self.corners()[0]

    @property
    def end(self) -> FloatArray:
        """Where the move ends [m]."""
        return self.corners()[-1]

    def reversed(self) -> Gate:
        """The return move over the same gate."""
        return Gate(
            self.center, self.height, self.width, self.heading, self.blend, not self.reverse
        )

    def _pieces(self) -> list[_Piece]:
        p0, c1, c2, p3 = self.corners()
        b = self.blend_distance
        t_up = (c1 - p0) / np.linalg.norm(c1 - p0)
        t_across = (c2 - c1) / np.linalg.norm(c2 - c1)
        t_down = (p3 - c2) / np.linalg.norm(p3 - c2)
        a1, b1 = c1 - b * t_up, c1 + b * t_across
        a2, b2 = c2 - b * t_across, c2 + b * t_down
        spec = [
            (p0, a1, t_up, t_up, True),
            (a1, b1, t_up, t_across, False),
            (b1, a2, t_across, t_across, True),
            (a2, b2, t_across, t_down, False),
            (b2, p3, t_down, t_down, True),
        ]
        pieces, s0 = [], 0.0
        for start, end, ta, tb, line in spec:
            if line:
                length = float(np.linalg.norm(end - start))
                if length < 1e-12:
                    continue
            else:
                length = _blend_length(start, c1 if end is b1 else c2, end)
            pieces.append(_Piece(s0, length, start, end, ta, tb, line))
            s0 += length
        return pieces

    @property
    def length(self) -> float:
        """Total path length ``L`` [m]; ``s`` runs over ``[0, L]``."""
        last = self._pieces()[-1]
        return last.s0 + last.length

    def segment_bounds(self) -> FloatArray:
        """``s`` [m] at the starts of the segments up, across, down and at the end, (4,):
        the segments meet at the middle of each blend."""
        blends = [p for p in self._pieces() if not p.line]
        mids = [p.s0 + 0.5 * p.length for p in blends]
        return np.array([0.0, mids[0], mids[1], self.length])

    def evaluate(self, s: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``p`` [m], ``dp/ds`` [-], ``d²p/ds²`` [1/m], each (N, 3), at ``s`` (N,) [m]."""
        ss = np.atleast_1d(np.asarray(s, dtype=float))
        if ss.ndim != 1 or not np.all(np.isfinite(ss)):
            raise ValueError(f"s must be a finite 1-D array [m], got shape {ss.shape}")
        length = self.length
        if ss.size and (ss.min() < -1e-12 or ss.max() > length + 1e-12):
            raise ValueError(f"s must lie within [0, {length:.6g}] m, got {ss.min()}..{ss.max()}")
        ss = np.clip(ss, 0.0, length)
        out = [np.empty((ss.size, 3)) for _ in range(3)]
        pieces = self._pieces()
        starts = np.array([p.s0 for p in pieces])
        idx = np.clip(np.searchsorted(starts, ss, side="right") - 1, 0, len(pieces) - 1)
        for k, piece in enumerate(pieces):
            sel = idx == k
            if np.any(sel):
                for arr, val in zip(out, piece.evaluate(ss[sel]), strict=True):
                    arr[sel] = val
        return out[0], out[1], out[2]

    # --- the Trajectory protocol in s, so that references.joint_reference checks it ----

    @property
    def period(self) -> float | None:
        """None: the gate does not repeat (the :class:`~deltarobot.trajectories.Trajectory`
        protocol with ``s`` in place of time)."""
        return None

    @property
    def duration(self) -> float:
        """The path length [m] (the protocol's ``duration``)."""
        return self.length
