"""Figures of the pick-and-place cycle (``deltarobot cycle``), headless (Agg, no pyplot).

* ``cycle_plan.png``: the plan's path, and the share of the torque and rate limits each
  joint uses over the cycle (the bang-bang structure: some limit at 100 % almost always);
* ``cycle_map.png``: the cycle time over gate centres ``(x, 0, z)``;
* ``cycle_payload.png``: cycle time and picks per minute against the payload.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..cycle.plan import CyclePlan, utilisation
from ..run_folder import save_figure

MM = 1e3


def plan_figure(plan: CyclePlan, path: str | Path, *, samples: int = 2001) -> Path:
    """``cycle_plan.png`` (module docs)."""
    t = np.linspace(0.0, plan.cycle_time, samples)
    st = plan.states(t)
    u = utilisation(st, plan.limits)
    fig = Figure(figsize=(10, 6.5))
    FigureCanvasAgg(fig)
    ax_path, ax_tau, ax_rate = (
        fig.add_subplot(3, 1, 1),
        fig.add_subplot(3, 1, 2),
        fig.add_subplot(3, 1, 3),
    )
    d = plan.gate.direction()
    along = (st["p"] - plan.gate.start) @ d
    ax_path.plot(MM * along, MM * (st["p"][:, 2] - plan.gate.start[2]), color="k")
    ax_path.set_xlabel("along the move [mm]")
    ax_path.set_ylabel("height [mm]")
    ax_path.set_aspect("equal")
    for j in range(3):
        ax_tau.plot(
            t, 100 * st["tau_motor"][:, j] / plan.limits.motor_shaft_limit, label=f"joint {j + 1}"
        )
        ax_rate.plot(t, 100 * st["dq"][:, j] / plan.limits.speed_limit, label=f"joint {j + 1}")
    most = 100 * np.maximum(u["torque"].max(axis=1), u["speed"].max(axis=1))
    ax_tau.plot(t, most, color="k", lw=0.8, ls=":", label="largest share of any limit")
    ax_tau.set_ylabel("motor torque [% of peak]")
    ax_rate.set_ylabel("link rate [% of limit]")
    ax_rate.set_xlabel("t [s]")
    ax_tau.legend(fontsize=7, ncol=4)
    fig.suptitle(
        f"{plan.robot.name} on {plan.limits.preset}, {plan.payload:g} kg: "
        f"{plan.cycle_time:.4f} s, {plan.picks_per_minute:.1f} picks/min"
    )
    fig.tight_layout()
    return save_figure(fig, path)


def map_figure(data: dict[str, Any], path: str | Path, title: str) -> Path:
    """``cycle_map.png`` from :func:`~deltarobot.cycle.maps.workspace_map`."""
    fig = Figure(figsize=(6.5, 4.5))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    mesh = ax.pcolormesh(MM * data["x"], MM * data["z"], data["cycle_time"], shading="nearest")
    fig.colorbar(mesh, ax=ax, label="cycle time [s]")
    ax.set_xlabel("gate centre x [mm]")
    ax.set_ylabel("gate centre z [mm]")
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    return save_figure(fig, path)


def payload_figure(rows: list[dict[str, Any]], path: str | Path, title: str) -> Path:
    """``cycle_payload.png`` from :func:`~deltarobot.cycle.maps.payload_curve`."""
    fig = Figure(figsize=(6.5, 4))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    m = [r["payload_kg"] for r in rows]
    ax.plot(m, [r["cycle_time_s"] for r in rows], "o-", color="C0")
    ax.set_xlabel("payload [kg]")
    ax.set_ylabel("cycle time [s]", color="C0")
    twin = ax.twinx()
    twin.plot(m, [r["picks_per_minute"] for r in rows], "s--", color="C1")
    twin.set_ylabel("picks per minute", color="C1")
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    return save_figure(fig, path)
