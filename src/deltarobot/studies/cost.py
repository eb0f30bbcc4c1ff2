"""The cost that tuning minimises and sweeps report, from the metrics of a gain point's runs.

For one gain point run on ``M`` Monte Carlo samples, the cost is the mean over the
samples of

* a finished run: ``w_rms · e / (1 mrad) + w_chat · c / (1 N m/s) + w_τ · sat``, with
  ``e`` its joint RMS error over ``t >= 2 s`` (``rms_joint_error_rad``: RMS over the
  three joints), ``c`` its chattering index (``chattering_Nm_per_s``) and
  ``sat = max(0, τ_peak / τ_lim - ρ) / (1 - ρ)``: 0 while the peak torque stays below
  ``ρ`` (90 %) of the scenario's torque limit, 1 when it reaches the limit (the
  actuators saturate); 0 without a limit;
* a run that diverged at ``t_stop``: ``w_div · (2 - t_stop / T)``, between ``w_div`` and
  ``2 w_div`` (earlier is worse, so a search sees which way is better);
* gains the controller rejects: ``2 w_div``.

Defaults ``w_rms = 1``, ``w_chat = 0.05``, ``w_τ = 1``, ``w_div = 100``: 1 mrad of RMS
error weighs as much as 20 N m/s of chattering, and any divergence outweighs both.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._validate import checked
from .errors import StudyError


@dataclass(frozen=True)
@checked(
    """
    rms           | >= 0      | –
    chattering    | >= 0      | –
    torque        | >= 0      | –
    diverged      | >= 0      | –
    torque_margin | in [0, 1) | –
    """,
    label="cost weight {field}",
    error=StudyError,
    store=False,
)
class CostWeights:
    """Weights of the cost (see the module docstring).

    Raises
    ------
    StudyError
        A weight is negative or not finite, or ``torque_margin`` is not in [0, 1).
    """

    rms: float = 1.0
    chattering: float = 0.05
    torque: float = 1.0
    diverged: float = 100.0
    torque_margin: float = 0.9


def parse_weights(text: str | None) -> CostWeights:
    """``rms=1,chattering=0.05,torque=1,diverged=100`` (any subset) as :class:`CostWeights`.

    Raises
    ------
    StudyError
        Bad syntax or an unknown weight name (the message lists the allowed ones).
    """
    if not text:
        return CostWeights()
    allowed = ("rms", "chattering", "torque", "diverged", "torque_margin")
    values: dict[str, float] = {}
    for item in text.split(","):
        key, sep, value = (s.strip() for s in item.partition("="))
        if not sep or key not in allowed:
            raise StudyError(
                f"--weights: {item!r} should be NAME=VALUE with NAME one of {', '.join(allowed)}"
            )
        try:
            values[key] = float(value)
        except ValueError:
            raise StudyError(f"--weights {key}: {value!r} is not a number") from None
    return CostWeights(**values)


def sample_cost(
    row: Mapping[str, Any], duration: float, torque_limit: float, w: CostWeights
) -> float:
    """Cost of one run's row of ``results.csv`` (see the module docstring)."""
    status = row["status"]
    if status == "invalid":
        return 2.0 * w.diverged
    if status != "ok":
        t_stop = float(row["stopped_at_s"])
        frac = min(max(t_stop / duration, 0.0), 1.0) if math.isfinite(t_stop) else 0.0
        return w.diverged * (2.0 - frac)
    e = float(row["rms_joint_error_rad"])
    c = float(row["chattering_Nm_per_s"])
    j = w.rms * e / 1e-3 + w.chattering * c
    if math.isfinite(torque_limit) and w.torque:
        peak = float(row["peak_steady_torque_Nm"])  # not the start transient
        j += w.torque * max(0.0, peak / torque_limit - w.torque_margin) / (1.0 - w.torque_margin)
    return j if math.isfinite(j) else 2.0 * w.diverged


def point_summary(
    rows: Sequence[Mapping[str, Any]], duration: float, torque_limit: float, w: CostWeights
) -> dict[str, float]:
    """Cost and means over the runs of one gain point.

    Returns
    -------
    dict
        ``cost``; ``rms_joint_error_rad``, ``chattering_Nm_per_s`` (means over the
        finished runs), ``peak_torque_Nm`` (max), ``diverged`` (fraction not finished);
        ``nan`` means where no run finished.
    """
    if not rows:
        raise StudyError("a gain point without runs has no cost")
    ok = [r for r in rows if r["status"] == "ok"]

    def mean(col: str) -> float:
        return float(np.mean([float(r[col]) for r in ok])) if ok else math.nan

    return {
        "cost": float(np.mean([sample_cost(r, duration, torque_limit, w) for r in rows])),
        "rms_joint_error_rad": mean("rms_joint_error_rad"),
        "chattering_Nm_per_s": mean("chattering_Nm_per_s"),
        "peak_torque_Nm": max((float(r["peak_torque_Nm"]) for r in ok), default=math.nan),
        "diverged": 1.0 - len(ok) / len(rows),
    }
