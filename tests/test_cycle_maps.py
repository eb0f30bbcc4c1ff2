"""Cycle-time maps, the payload curve and the cycle's figures."""

from __future__ import annotations

import numpy as np

import deltarobot as dr
from deltarobot.cycle import plan_cycle
from deltarobot.cycle.maps import payload_curve, workspace_map
from deltarobot.report.cycle_figures import map_figure, payload_figure, plan_figure

ROBOT, DRIVE = dr.presets.thesis(), dr.drive_preset("maxon-re40-precision")


def test_workspace_map_marks_gates_that_do_not_fit(tmp_path):
    data = workspace_map(ROBOT, DRIVE, x=[0.0, 0.6], z=[-0.52, -0.62], grid=100)
    ct = data["cycle_time"]
    assert ct.shape == (2, 2)
    assert np.all(np.isnan(ct[:, 1]))  # 0.6 m off the axis: out of reach
    assert np.all(ct[:, 0] > 0.1)
    assert ct[1, 0] < ct[0, 0]  # lower is faster on the thesis robot (docs/cycle.md)
    assert map_figure(data, tmp_path / "map.png", "map").stat().st_size > 0


def test_payload_curve_rises_with_the_payload(tmp_path):
    rows = payload_curve(ROBOT, DRIVE, [0.0, 0.5, 1.0], grid=100)
    times = [r["cycle_time_s"] for r in rows]
    assert times == sorted(times) and times[0] < times[-1]
    assert all(r["binding_constraint"] for r in rows)
    assert payload_figure(rows, tmp_path / "payload.png", "curve").stat().st_size > 0


def test_plan_figure(tmp_path):
    plan = plan_cycle(ROBOT, DRIVE, grid=100)
    assert plan_figure(plan, tmp_path / "plan.png", samples=201).stat().st_size > 0
