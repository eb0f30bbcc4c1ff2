"""Pareto fronts of precision against chattering: the non-dominated points of a family,
its front curve, and which family dominates over which range of RMS (see
:mod:`.pareto`)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray


def pareto_mask(rms: ArrayLike, chattering: ArrayLike) -> NDArray[np.bool_]:
    """Which points are non-dominated (no other point is at least as good in both and
    better in one); points with a non-finite value are never on the front."""
    r = np.asarray(rms, dtype=float)
    c = np.asarray(chattering, dtype=float)
    ok = np.isfinite(r) & np.isfinite(c)
    mask = np.zeros(r.shape, dtype=bool)
    idx = np.flatnonzero(ok)
    for i in idx:
        dominated = (r[idx] <= r[i]) & (c[idx] <= c[i]) & ((r[idx] < r[i]) | (c[idx] < c[i]))
        mask[i] = not dominated.any()
    return mask


def front_curve(rms: ArrayLike, chattering: ArrayLike, levels: ArrayLike) -> NDArray[np.float64]:
    """``c(r)`` at each level: the least chattering among points with RMS ``<= r`` (inf
    where none)."""
    r = np.asarray(rms, dtype=float)
    c = np.asarray(chattering, dtype=float)
    ok = np.isfinite(r) & np.isfinite(c)
    r, c = r[ok], c[ok]
    out = np.full(np.shape(levels), np.inf)
    for i, level in enumerate(np.asarray(levels, dtype=float)):
        sel = r <= level
        if sel.any():
            out[i] = c[sel].min()
    return out


@dataclass(frozen=True)
class Dominance:
    """A range of precision over which one family has the least chattering.

    ``rms_low``, ``rms_high`` [rad]; ``winner``; ``runner_up``: the family with the
    next least chattering; ``ratio_min``, ``ratio_max``: the runner-up's least
    chattering over the winner's across the range (inf where only the winner reaches
    that precision).
    """

    rms_low: float
    rms_high: float
    winner: str
    runner_up: str
    ratio_min: float
    ratio_max: float


def dominance(
    fronts: Mapping[str, tuple[ArrayLike, ArrayLike]], n_levels: int = 200
) -> list[Dominance]:
    """Ranges of RMS and the family that dominates each (see the module docstring)."""
    names = list(fronts)
    all_r = np.concatenate([np.asarray(r, dtype=float) for r, _ in fronts.values()])
    all_r = all_r[np.isfinite(all_r) & (all_r > 0)]
    if all_r.size == 0 or len(names) < 1:
        return []
    levels = (
        np.geomspace(all_r.min(), all_r.max(), n_levels)
        if all_r.min() < all_r.max()
        else np.array([all_r.min()])
    )
    levels[0], levels[-1] = all_r.min(), all_r.max()  # exact ends: the extreme points count
    curves = np.stack([front_curve(*fronts[n], levels) for n in names])
    out: list[Dominance] = []
    start = 0
    winners: list[tuple[int, bool]] = []  # (winner, whether another family reaches r)
    for i in range(levels.size):
        col = curves[:, i]
        w = int(np.argmin(col)) if np.isfinite(col).any() else -1
        winners.append((w, int(np.isfinite(col).sum()) > 1))
    for i in range(1, levels.size + 1):
        if i == levels.size or winners[i] != winners[start]:
            w = winners[start][0]
            if w >= 0:
                block = curves[:, start:i]
                others = [j for j in range(len(names)) if j != w]
                if others:
                    rest = block[others]
                    runner = others[int(np.argmin(rest.min(axis=1)))]
                    ratios = rest.min(axis=0) / block[w]
                else:
                    runner, ratios = w, np.array([math.inf])
                out.append(
                    Dominance(
                        float(levels[start]),
                        float(levels[i - 1]),
                        names[w],
                        names[runner] if runner != w else "-",
                        float(ratios.min()),
                        float(ratios.max()),
                    )
                )
            start = i
    return out
