"""Frame timing of an animation: which instants become frames, which sample each shows."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validate import real
from ..errors import ScenarioError

FloatArray = NDArray[np.float64]


def frame_times(t: ArrayLike, fps: float = 25.0, speed: float = 1.0) -> FloatArray:
    """Simulation times [s] of the frames: ``speed`` simulated seconds per second of video.

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times [s], non-decreasing.
    fps : float
        Frames per second of video, in :data:`FPS_RANGE`.
    speed : float
        Playback speed, in :data:`SPEED_RANGE` (2 plays twice as fast as real time).

    Returns
    -------
    ndarray, shape (M,)
        ``t[0] + k speed / fps`` for ``k = 0 .. floor(duration fps / speed)``.

    Raises
    ------
    ScenarioError
        ``fps`` or ``speed`` is not finite or out of range, or ``t`` is empty.
    """
    ta = np.asarray(t, dtype=float).reshape(-1)
    check_rate(fps, speed)
    if ta.size == 0:
        raise ScenarioError("t is empty: need at least one sample")
    duration = float(ta[-1] - ta[0])
    n = math.floor(duration * fps / speed + 1e-9) + 1
    return ta[0] + np.arange(n) * (speed / fps)


#: the frame rates [1/s] and playback speeds an animation accepts
FPS_RANGE = (1.0, 240.0)
SPEED_RANGE = (0.01, 100.0)


def check_rate(fps: float, speed: float) -> None:
    """Raise :class:`ScenarioError` unless ``fps`` and ``speed`` are finite and within
    :data:`FPS_RANGE` and :data:`SPEED_RANGE`."""
    real(fps, "fps", low=FPS_RANGE[0], high=FPS_RANGE[1], error=ScenarioError)
    real(speed, "speed", low=SPEED_RANGE[0], high=SPEED_RANGE[1], error=ScenarioError)


def sample_indices(t: FloatArray, times: FloatArray) -> NDArray[np.intp]:
    """Index of the last sample at or before each time (the state shown)."""
    tol = 1e-9 * max(1.0, float(np.abs(t).max()))
    idx = np.searchsorted(t, times + tol, side="right") - 1
    return np.clip(idx, 0, t.size - 1)
