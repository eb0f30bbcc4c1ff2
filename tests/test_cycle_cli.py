"""``deltarobot cycle``: what it writes and prints, for the thesis robot and the RL5."""

from __future__ import annotations

import json

import numpy as np
import pytest

from deltarobot.cli import main
from deltarobot.cycle import PLAN_COLUMNS
from deltarobot.run_folder import read_table


@pytest.mark.parametrize(
    ("preset", "drive"),
    [("thesis", "maxon-re40-precision"), ("autonox-rl5-1450", "am8063-planetary")],
)
def test_cycle_writes_json_csv_and_report(tmp_path, capsys, preset, drive):
    out = tmp_path / preset
    assert (
        main(["cycle", "--preset", preset, "--out", str(out), "--grid", "600", "--dt", "1e-3"]) == 0
    )
    text = capsys.readouterr().out
    assert "picks per minute" in text and drive in text
    data = json.loads((out / "cycle.json").read_text())
    assert data["drive"] == drive and data["payload_kg"] == 0.1
    assert data["picks_per_minute"] == pytest.approx(60.0 / data["cycle_time_s"])
    assert data["cycle_time_s"] == pytest.approx(sum(data["move_times_s"]))
    assert len(data["torque_limit_Nm"]) == 3 and len(data["speed_limit_rad_s"]) == 3
    kinds = {"torque", "speed", "torque + speed", "speed + torque", "none"}
    assert set(data["binding_constraint"].values()) <= kinds
    assert len(data["segments"]) == 6
    assert sum(r["time_s"] for r in data["segments"]) == pytest.approx(data["cycle_time_s"])
    table = read_table(out / "plan.csv")
    assert tuple(table) == PLAN_COLUMNS
    assert table["t"][-1] == pytest.approx(data["cycle_time_s"])
    tau = np.column_stack([table[f"tau{j}"] for j in (1, 2, 3)])
    assert np.abs(tau).max() <= 1.01 * data["torque_limit_Nm"][0]
    assert "Cycle time" in (out / "report.md").read_text()


def test_cycle_refuses_bad_input(tmp_path, capsys):
    assert main(["cycle", "--out", str(tmp_path), "--center", "0", "0", "-2"]) == 2
    assert "the gate from" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["cycle", "--out", str(tmp_path), "--payload", "-1"])
    assert main(["cycle", "--preset", "clavel1991", "--out", str(tmp_path)]) == 2
    assert "--drive" in capsys.readouterr().err


def test_cycle_closed_loop_writes_a_run_folder_per_controller(tmp_path, capsys):
    args = ["cycle", "--out", str(tmp_path), "--grid", "300", "--dt", "1e-3"]
    assert main([*args, "--closed-loop", "csmc", "--compensated", "--cycles", "1"]) == 0
    text = capsys.readouterr().out
    assert "| csmc | drive |" in text and "thermally sustainable" in text
    assert "| csmc | compensated drive |" in text
    folder = tmp_path / "closed-loop"
    assert (folder / "csmc" / "timeseries.csv").exists()
    assert (folder / "csmc-compensated-drive" / "timeseries.csv").exists()
    rows = json.loads((folder / "closed_loop.json").read_text())["runs"]
    assert rows[0]["controller"] == "csmc" and rows[0]["continuous_current_A"] > 0
    assert [r["loop"] for r in rows] == ["drive", "compensated drive"]
    assert "notch_frequency_Hz" not in rows[0] and 100 < rows[1]["notch_frequency_Hz"] < 130
    data = json.loads((tmp_path / "cycle.json").read_text())
    assert 0 < data["thermal"]["sustainable_torque_share"] < 1
    assert main([*args, "--closed-loop", "csmc:k"]) == 2


def test_cycle_closed_loop_alone_runs_the_default_controllers(monkeypatch, tmp_path):
    import deltarobot.cycle.closed_loop as cl

    seen = []
    monkeypatch.setattr(
        cl,
        "track_cycle",
        lambda plan, controllers, *a, **k: seen.append((list(controllers), k["loop"])) or [],
    )
    args = ["cycle", "--out", str(tmp_path), "--grid", "100", "--dt", "1e-3"]
    assert main([*args, "--closed-loop", "--torque-mode"]) == 0
    assert seen == [
        (list(cl.DEFAULT_CONTROLLERS), "drive"),
        (list(cl.DEFAULT_CONTROLLERS), "torque mode"),
    ]
