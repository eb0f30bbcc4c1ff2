"""The run folder: save a result, read it back equal; malformed folders name the file."""

from __future__ import annotations

import dataclasses
import json
import math
import re

import numpy as np
import pytest

import deltarobot as dr
from deltarobot import run_folder
from deltarobot.errors import ScenarioError


def assert_same_result(a, b):
    for f in dataclasses.fields(dr.SimulationResult):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if isinstance(x, np.ndarray):
            assert y.dtype == np.float64 and y.shape == x.shape, f.name
            np.testing.assert_array_equal(y, x, err_msg=f.name, strict=True)  # bit for bit
        else:
            assert y == x, f.name


def test_load_run_gives_back_the_result_that_wrote_it(result, saved):
    loaded = dr.load_run(saved)
    assert_same_result(result, loaded)
    assert loaded.state_names == result.state_names and len(loaded.state_names) > 0
    assert loaded.robot == result.robot and math.isinf(loaded.robot.torque_limit)
    assert loaded.info == result.info
    assert loaded.metrics.to_dict() == result.metrics.to_dict()
    # the files are complete: nothing half-written is left behind
    assert sorted(p.name for p in saved.iterdir()) == [
        "metrics.json",
        "robot.json",
        "timeseries.csv",
    ]


def test_floats_are_written_exactly(saved):
    header, first = (saved / "timeseries.csv").read_text().splitlines()[:2]
    assert header.startswith("t,q1,q2,q3,q1_ref")
    values = first.split(",")
    assert all(repr(float(v)) == v for v in values)


def test_state_names_and_inf_round_trip(result, tmp_path):
    # states whose names collide with a column are written z_<name> and read back
    z = np.column_stack([result.z[:, 0], result.z[:, 1], np.full(result.t.size, np.inf)])
    names = ("x", "z_x", "rho")
    res = dataclasses.replace(result, z=z, state_names=names, info={"limit": math.inf})
    run_folder.write_run(tmp_path, res.columns(), {"e_rms": math.nan}, res.info, res.robot)
    cols = run_folder.read_table(tmp_path / "timeseries.csv")
    assert list(cols)[-3:] == ["z_x", "z_z_x", "rho"]
    assert json.loads((tmp_path / "metrics.json").read_text()) == {
        "e_rms": None,
        "info": {"limit": "inf"},
    }
    back = dr.load_run(tmp_path)
    assert back.state_names == names and back.info == {"limit": math.inf}
    np.testing.assert_array_equal(back.z, z)


def test_a_result_without_states(result, tmp_path):
    res = dataclasses.replace(result, z=np.empty((result.t.size, 0)), state_names=())
    back = dr.load_run(res.save(tmp_path / "r"))
    assert back.z.shape == (result.t.size, 0) and back.state_names == ()


def test_missing_folder_and_files_are_named(saved, tmp_path):
    with pytest.raises(ScenarioError, match="does not exist"):
        dr.load_run(tmp_path / "nowhere")
    for name in ("metrics.json", "robot.json", "timeseries.csv"):
        d = tmp_path / name
        d.mkdir()
        for other in saved.iterdir():
            if other.name != name:
                (d / other.name).write_bytes(other.read_bytes())
        with pytest.raises(ScenarioError, match="missing file " + re.escape(name)):
            dr.load_run(d)


@pytest.mark.filterwarnings("ignore:.*ignoring unknown keys")
@pytest.mark.parametrize(
    ("name", "edit", "message"),
    [
        ("robot.json", lambda text: text[:-5], r"robot\.json: not readable as JSON"),
        ("robot.json", lambda text: text.replace('"rf"', '"rf_"'), r"robot\.json: .*rf"),
        ("metrics.json", lambda text: "[1, 2]", r"metrics\.json: expected a JSON object"),
        ("timeseries.csv", lambda text: text.replace(",tau2,", ",torque2,"), r"tau2"),
        ("timeseries.csv", lambda text: text.replace("\n0.001,", "\nabc,"), r"not a numeric"),
        ("timeseries.csv", lambda text: "", r"timeseries\.csv: empty file"),
    ],
)
def test_malformed_files_are_named(saved, tmp_path, name, edit, message):
    d = tmp_path / "r"
    d.mkdir()
    for other in saved.iterdir():
        (d / other.name).write_bytes(other.read_bytes())
    (d / name).write_text(edit((d / name).read_text()))
    with pytest.raises(ScenarioError, match=message):
        dr.load_run(d)
