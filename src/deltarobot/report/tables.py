"""Text tables and Markdown reports of metrics, and the thesis's claims checked one by one."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

from ..metrics import Metrics
from ..units import INCH

#: the thesis's claims (§5.8, §5.9, §6.1) as numbers in SI
CLAIM_CONVERGENCE_S = 2.0
CLAIM_JOINT_RMS_RAD = 0.002
CLAIM_XY_RMS_M = 0.01 * INCH


def _fmt(value: float, scale: float = 1.0, digits: int = 3) -> str:
    if not math.isfinite(value):
        return "never" if value > 0 else "nan"
    return f"{value * scale:.{digits}g}"


def metrics_rows(metrics: Mapping[str, Metrics]) -> tuple[list[str], list[list[str]]]:
    """Header and rows of the standard metrics table, one row per labelled run."""
    header = [
        "run",
        "joint RMS [mrad]",
        "XY RMS [mm]",
        "Z RMS [mm]",
        "converged [s]",
        "peak τ [N m]",
        "peak τ t≥2 s",
        "chattering [N m/s]",
        "energy [J]",
    ]
    rows = []
    for label, m in metrics.items():
        rows.append(
            [
                label,
                " ".join(_fmt(v, 1e3) for v in m.rms_joint_error_rad),
                " ".join(_fmt(v, 1e3) for v in m.rms_xyz_error_m[:2]),
                _fmt(m.rms_xyz_error_m[2], 1e3),
                _fmt(m.convergence_time_s),
                _fmt(max(m.peak_torque_Nm)),
                _fmt(max(m.peak_steady_torque_Nm)),
                _fmt(m.chattering_Nm_per_s),
                _fmt(m.control_energy_J),
            ]
        )
    return header, rows


def text_table(header: list[str], rows: list[list[str]]) -> str:
    """A fixed-width table for the terminal."""
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(len(header))]
    line = "  ".join(h.ljust(w) for h, w in zip(header, widths, strict=True))
    sep = "  ".join("-" * w for w in widths)
    body = ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)) for r in rows]
    return "\n".join([line, sep, *body])


def metrics_text(metrics: Mapping[str, Metrics]) -> str:
    """The standard metrics table (:func:`metrics_rows`) for the terminal."""
    return text_table(*metrics_rows(metrics))


def markdown_table(header: list[str], rows: list[list[str]]) -> str:
    """The same table in Markdown."""
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out)


@dataclass(frozen=True)
class Claim:
    """One claim of the thesis beside what was measured."""

    claim: str
    measured: str
    holds: bool


def precision_claims(m: Metrics) -> list[Claim]:
    """The thesis's precision claims checked against one run's metrics."""
    joint = max(m.rms_joint_error_rad)
    xy = max(m.rms_xyz_error_m[:2])
    return [
        Claim(
            "converged before 2 s",
            f"{m.convergence_time_s:.3g} s (every joint error < {m.convergence_tol_rad:g} rad "
            "after it)"
            if math.isfinite(m.convergence_time_s)
            else f"never (a joint error is >= {m.convergence_tol_rad:g} rad until the end)",
            m.convergence_time_s < CLAIM_CONVERGENCE_S,
        ),
        Claim(
            "joint RMS error 0.002 rad",
            f"{joint:.2e} rad (worst joint, t ≥ {m.t_steady_s:g} s)",
            joint <= CLAIM_JOINT_RMS_RAD,
        ),
        Claim(
            "X and Y RMS error 0.01 in (0.254 mm)",
            f"{xy * 1e3:.3f} mm (worse of X, Y)",
            xy <= CLAIM_XY_RMS_M,
        ),
    ]


def claims_table(claims: list[Claim]) -> str:
    """Markdown table of claims with a verdict column."""
    rows = [[c.claim, c.measured, "holds" if c.holds else "**does not hold**"] for c in claims]
    return markdown_table(["thesis claim", "measured here", "verdict"], rows)
