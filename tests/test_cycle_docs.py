"""docs/cycle.md's closed-loop numbers for DOB-CSMC on the compensated drive, against runs."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import deltarobot as dr
from deltarobot.cycle import plan_cycle
from deltarobot.cycle.closed_loop import track_cycle

DOC = (Path(__file__).resolve().parents[1] / "docs" / "cycle.md").read_text()
ROBOT, DRIVE = dr.presets.thesis(), dr.drive_preset("maxon-re40-precision")


def test_the_dob_csmc_row_on_the_compensated_drive():
    row = re.search(
        r"\n\| dob-csmc \| compensated drive \| \**(\d+)\** \| – \| ([\d.]+) / ([\d.]+) \| "
        r"([\d.]+) \| ([\d.]+) \(3\.41\) \|",
        DOC,
    )
    assert row, "docs/cycle.md: no dob-csmc row on the compensated drive"
    plan = plan_cycle(ROBOT, DRIVE, payload=0.1)  # 4,000 intervals, as the CLI
    (r,) = track_cycle(plan, ["dob-csmc"], loop="compensated drive")
    assert r["settle_0.1mm_s"] == pytest.approx(1e-3 * float(row[1]), abs=2e-3)
    assert r["settle_0.05mm_s"] is None
    assert r["path_error_max_mm"] == pytest.approx(float(row[2]), abs=0.06)
    assert r["path_error_rms_mm"] == pytest.approx(float(row[3]), abs=0.06)
    assert r["residual_vibration_mm"] == pytest.approx(float(row[4]), abs=0.006)
    assert max(r["rms_current_A"]) == pytest.approx(float(row[5]), abs=0.06)


def test_a_slower_plan_does_not_settle_dob_csmc_much_sooner():
    """At 60 % of the peak torque the plan alone is below 200 picks per minute and DOB-CSMC
    still takes more than 150 ms to 0.1 mm (185 ms against 190 at full torque)."""
    slow = plan_cycle(ROBOT, DRIVE, payload=0.1, grid=1000, torque_share=0.6)
    assert slow.picks_per_minute == pytest.approx(194.7, abs=0.1)
    (r,) = track_cycle(slow, ["dob-csmc"], loop="compensated drive")
    assert r["settle_0.1mm_s"] == pytest.approx(0.185, abs=2e-3)
    assert r["picks_per_minute_0.1mm"] == pytest.approx(88.5, abs=0.1)
