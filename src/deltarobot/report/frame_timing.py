"""Frame timing of an animation: which instants become frames, which sample each shows."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validate import positive
from ..errors import ScenarioError

FloatArray = NDArray[np.float64]


def frame_times(t: ArrayLike, fps: float = 25.0, speed: float = 1.0) -> FloatArray:
    """Simulation times [s] of the frames: ``speed`` simulated seconds per second of video.

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times [s], non-decreasing.
    fps : float
        Frames per second of video, > 0.
    speed : float
        Playback speed, > 0 (2 plays twice as fast as real time).

    Returns
    -------
    ndarray, shape (M,)
        ``t[0] + k speed / fps`` for ``k = 0 .. floor(duration fps / speed)``.

    Raises
    ------
    ScenarioError
        ``fps`` or ``speed`` is not finite and positive, or ``t`` is empty.
    """
    ta = np.asarray(t, dtype=float).reshape(-1)
    check_rate(fps, speed)
    if ta.size == 0:
        raise ScenarioError("t is empty: need at least one sample")
    duration = float(ta[-1] - ta[0])
    n = math.floor(duration * fps / speed + 1e-9) + 1
    return ta[0] + np.arange(n) * (speed / fps)


def check_rate(fps: float, speed: float) -> None:
    """Raise :class:`ScenarioError` unless ``fps`` and ``speed`` are finite and > 0."""
    positive(fps, "fps", error=ScenarioError)
    positive(speed, "speed", error=ScenarioError)


def sample_indices(t: FloatArray, times: FloatArray) -> NDArray[np.intp]:
    """Index of the last sample at or before each time (the state shown)."""
    tol = 1e-9 * max(1.0, float(np.abs(t).max()))
    idx = np.searchsorted(t, times + tol, side="right") - 1
    return np.clip(idx, 0, t.size - 1)
