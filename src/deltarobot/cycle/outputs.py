"""What ``deltarobot cycle`` writes: ``cycle.json``, ``plan.csv`` and ``report.md``.

``plan.csv`` holds one cycle of the plan at a fixed step with the columns ``t, x, y, z,
q1..q3, dq1..dq3, ddq1..ddq3, tau1..tau3, tau_motor1..tau_motor3`` (SI: s, m, rad, rad/s,
rad/s², N m; ``tau`` the link torque of the rigid model with the payload, ``tau_motor``
the motor shaft torque with the rotor's reflected inertia and the gear's efficiency).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from .._atomic import write_text
from ..run_folder import write_json, write_table
from .plan import CyclePlan
from .thermal import thermal

#: the columns of plan.csv, in order
PLAN_COLUMNS = (
    "t", "x", "y", "z",
    *(f"{k}{j}" for k in ("q", "dq", "ddq", "tau", "tau_motor") for j in (1, 2, 3)),
)  # fmt: skip


def plan_table(plan: CyclePlan, dt: float = 1e-4) -> dict[str, np.ndarray]:
    """One cycle of ``plan`` every ``dt`` [s] (the last sample at the cycle time), as the
    columns of :data:`PLAN_COLUMNS`."""
    n = max(2, math.ceil(plan.cycle_time / dt) + 1)
    t = np.linspace(0.0, plan.cycle_time, n)
    st = plan.states(t[:-1])
    st = {k: np.concatenate([v, v[:1]]) for k, v in st.items()}  # t = T is t = 0 again
    cols: dict[str, np.ndarray] = {"t": t}
    for axis, name in enumerate("xyz"):
        cols[name] = st["p"][:, axis]
    for key in ("q", "dq", "ddq", "tau", "tau_motor"):
        for j in range(3):
            cols[f"{key}{j + 1}"] = st[key][:, j]
    return cols


def summary(
    plan: CyclePlan, robot_name: str, baselines: list[dict[str, Any]] | None
) -> dict[str, Any]:
    """cycle.json's content."""
    gate = plan.gate
    segs = plan.segments()
    lim = plan.limits
    return {
        "robot": robot_name,
        "drive": lim.preset,
        "payload_kg": plan.payload,
        "cycle_time_s": plan.cycle_time,
        "picks_per_minute": plan.picks_per_minute,
        "move_times_s": [m.duration for m in plan.moves],
        "dwell_s": plan.dwell,
        "binding_constraint": {
            f"{r['move']} {r['segment']}": r["binding_constraint"] for r in segs
        },
        "segments": segs,
        "torque_share": lim.torque_share,
        "torque_limit_Nm": [lim.torque_limit] * 3,
        "speed_limit_rad_s": [lim.speed_limit] * 3,
        "limits": lim.summary(),
        "gate": {
            "center_m": list(gate.center),
            "height_m": gate.height,
            "width_m": gate.width,
            "heading_rad": gate.heading,
            "blend_m": gate.blend_distance,
            "pick_m": gate.start.tolist(),
            "place_m": gate.end.tolist(),
        },
        "thermal": thermal(plan),
        "baselines": baselines or [],
    }


def _joint_text(joints: dict[str, list[int]]) -> str:
    return "; ".join(f"{k}: {', '.join(map(str, j))}" for k, j in joints.items()) or "–"


def report(data: dict[str, Any]) -> str:
    """report.md: the cycle, its segments and the baselines."""
    gate = data["gate"]
    lines = [
        f"# Pick-and-place cycle: {data['robot']} on {data['drive']}, {data['payload_kg']:g} kg",
        "",
        f"Gate {1e3 * gate['height_m']:g} / {1e3 * gate['width_m']:g} / "
        f"{1e3 * gate['height_m']:g} mm about {np.round(gate['center_m'], 4).tolist()} m, "
        f"blend {1e3 * gate['blend_m']:g} mm.",
        "",
        f"**Cycle time {data['cycle_time_s']:.4f} s, {data['picks_per_minute']:.1f} picks per "
        f"minute** (time-optimal by TOPP-RA; link torque limit "
        f"{data['torque_limit_Nm'][0]:.4g} N m, link rate limit "
        f"{data['speed_limit_rad_s'][0]:.4g} rad/s).",
        "",
        "| move | segment | time [s] | binding constraint | joints | samples on a limit |",
        "|---|---|---|---|---|---|",
    ]
    for r in data["segments"]:
        lines.append(
            f"| {r['move']} | {r['segment']} | {r['time_s']:.4f} | {r['binding_constraint']} | "
            f"{_joint_text(r['binding_joints'])} | {100 * r['active_share']:.0f} % |"
        )
    th = data["thermal"]
    lines += [
        "",
        f"RMS motor current over the cycle {max(th['rms_current_A']):.2f} A against the "
        f"continuous rating {th['continuous_current_A']:.2f} A: "
        + ("sustainable." if th["sustainable"] else "not sustainable back to back; ")
        + (
            ""
            if th["sustainable"] or th["sustainable_dwell_s"] is None
            else f"a rest of {th['sustainable_dwell_s']:.3f} s at each end makes it so "
            f"({th['sustainable_cycle_time_s']:.3f} s, "
            f"{th['sustainable_picks_per_minute']:.0f} picks per minute)."
        ),
    ]
    if "sustainable_torque_share" in th:
        lines += [
            "",
            f"Planned with {100 * th['sustainable_torque_share']:.1f} % of the peak torque, the "
            f"cycle is sustainable back to back: {th['sustainable_share_cycle_time_s']:.4f} s, "
            f"{th['sustainable_share_picks_per_minute']:.1f} picks per minute.",
        ]
    if data["baselines"]:
        lines += [
            "",
            "| law (same limits) | cycle time [s] | picks/min | set by |",
            "|---|---|---|---|",
        ]
        for b in data["baselines"]:
            lines.append(
                f"| {b['law']} | {b['cycle_time_s']:.4f} | {b['picks_per_minute']:.1f} | "
                f"{', '.join(b['binding_constraint'])} |"
            )
    return "\n".join(lines) + "\n"


def write_outputs(
    plan: CyclePlan,
    out: str | Path,
    robot_name: str,
    baselines: list[dict[str, Any]] | None,
    *,
    dt: float = 1e-4,
) -> dict[str, Any]:
    """Write cycle.json, plan.csv and report.md into ``out``; return cycle.json's content."""
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    data = summary(plan, robot_name, baselines)
    write_json(folder / "cycle.json", data)
    write_table(folder / "plan.csv", plan_table(plan, dt))
    write_text(folder / "report.md", report(data))
    return data
