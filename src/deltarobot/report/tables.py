"""Text tables and Markdown reports of metrics, and the thesis's claims checked one by one."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from ..drive.model import Drive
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


#: the trajectories and controller families of the thesis's experiments: its claims are
#: about these, and verdicts are given for them only
THESIS_TRAJECTORIES = ("circle", "figure8")
THESIS_CONTROLLERS = ("csmc", "rnftsmc", "anftsmc")


def claims_not_applicable(info: Mapping[str, Any]) -> str | None:
    """Why the thesis's claims say nothing about a run with ``info`` (its trajectory is
    not one of :data:`THESIS_TRAJECTORIES`, or its controller not of
    :data:`THESIS_CONTROLLERS`), or None when they apply."""
    trajectory = info.get("trajectory")
    controller = str(info.get("controller", ""))
    if trajectory not in THESIS_TRAJECTORIES:
        return "the thesis's claims are about its circle and figure-8; this run tracks " + (
            f"'{trajectory}'" if trajectory else "a trajectory its info does not name"
        )
    if not controller.startswith(THESIS_CONTROLLERS):
        return (
            "the thesis's claims are about its sliding-mode controllers (CSMC, RNFTSMC, "
            f"ANFTSMC); this run uses '{controller}'"
        )
    return None


def precision_claims(m: Metrics) -> list[Claim]:
    """The thesis's precision claims checked against one run's metrics."""
    joint = max(m.rms_joint_error_rad)
    xy = max(m.rms_xyz_error_m[:2])
    tol_mrad = m.convergence_tol_rad * 1e3
    return [
        Claim(
            "converged before 2 s",
            f"{m.convergence_time_s:.3g} s (every joint error < {tol_mrad:g} mrad after it)"
            if math.isfinite(m.convergence_time_s)
            else f"never (a joint error is >= {tol_mrad:g} mrad until the end)",
            m.convergence_time_s < CLAIM_CONVERGENCE_S,
        ),
        Claim(
            "joint RMS error 0.002 rad (2 mrad)",
            f"{joint * 1e3:.3g} mrad (worst joint, t ≥ {m.t_steady_s:g} s)",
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


@dataclass(frozen=True)
class ThermalVerdict:
    """The run's RMS current against the drive's continuous (thermal) rating."""

    worst_joint: int  # 1-based
    rms_A: float
    continuous_A: float

    @property
    def sustainable(self) -> bool:
        """True when every joint's RMS current is within the continuous rating."""
        return self.rms_A <= self.continuous_A

    def sentence(self) -> str:
        """The verdict in plain words."""
        ratio = self.rms_A / self.continuous_A
        if self.sustainable:
            return (
                f"The RMS current ({self.rms_A:.3g} A, joint {self.worst_joint}, "
                f"{100 * ratio:.0f} % of the {self.continuous_A:.3g} A continuous rating) is "
                "within the rating: **the drive can sustain this cycle continuously.**"
            )
        return (
            f"The RMS current ({self.rms_A:.3g} A, joint {self.worst_joint}, "
            f"{100 * ratio:.0f} % of the {self.continuous_A:.3g} A continuous rating) is above "
            "the rating: **the drive cannot sustain this cycle continuously** (the winding would "
            "overheat if it were repeated)."
        )


def thermal_verdict(m: Metrics, continuous_current: float) -> ThermalVerdict:
    """The worst joint's RMS current against ``continuous_current`` [A].

    Raises
    ------
    ValueError
        ``m`` has no drive metrics (a run in torque mode).
    """
    if m.rms_current_A is None:
        raise ValueError("the metrics have no drive currents: the run was in torque mode")
    worst = max(range(len(m.rms_current_A)), key=lambda j: m.rms_current_A[j])  # type: ignore[index]
    return ThermalVerdict(worst + 1, float(m.rms_current_A[worst]), float(continuous_current))


def drive_section(m: Metrics, drive: Drive) -> list[str]:
    """The lines of a run report's drive section (``[]`` for a run in torque mode): the
    preset, peak and RMS current against the ratings with the thermal verdict, and the
    energy split electrical = copper + shaft + magnetic."""
    if m.peak_current_A is None or m.rms_current_A is None or drive.ideal:
        return []
    verdict = thermal_verdict(m, drive.continuous_current)
    peak = max(m.peak_current_A)
    at_limit = peak >= drive.peak_current * (1 - 1e-9)
    rows = [
        [f"joint {j + 1}", f"{p:.3g}", f"{r:.3g}"]
        for j, (p, r) in enumerate(zip(m.peak_current_A, m.rms_current_A, strict=True))
    ]
    electrical = float(m.electrical_energy_J or 0.0)
    parts = [float(m.copper_loss_J or 0.0), float(m.shaft_work_J or 0.0)]
    magnetic = float(m.magnetic_energy_change_J or 0.0)
    residual = electrical - sum(parts) - magnetic
    return [
        "## The drive",
        "",
        f"Preset `{drive.preset}`: ratio {drive.ratio:g}, bus {drive.voltage:g} V, peak "
        f"current {drive.peak_current:.3g} A, continuous current {drive.continuous_current:.3g} A, "
        f"backlash {drive.backlash * 1e3:.3g} mrad, gear stiffness {drive.stiffness:.3g} N m/rad.",
        "",
        markdown_table(
            [
                "joint",
                f"peak current [A] (rating {drive.peak_current:.3g})",
                f"RMS current [A] (continuous {drive.continuous_current:.3g})",
            ],
            rows,
        ),
        "",
        f"Peak current {peak:.3g} A: "
        + (
            "at the amplifier's peak rating (it limits the current)."
            if at_limit
            else f"{100 * peak / drive.peak_current:.0f} % of the peak rating."
        ),
        verdict.sentence(),
        "",
        f"Energy (integrated in the loop at its full rate): electrical {electrical:.4g} J = "
        f"copper loss {parts[0]:.4g} J + shaft work {parts[1]:.4g} J + magnetic "
        f"{magnetic:.2g} J (residual {residual:.2g} J).",
        "",
    ]
