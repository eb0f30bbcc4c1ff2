"""Inputs beyond what the package reads (issue 10): scenario files that are not regular
files, too large, not UTF-8 or nested too deeply; fields of the wrong type; numbers on
the command line that are not finite. Each is the package's own error, naming the file
or the option and what is wrong; none is a traceback or a silent change."""

from __future__ import annotations

import dataclasses
import os
import re
import threading

import pytest

import deltarobot as dr
from deltarobot.cli import main
from deltarobot.errors import InvalidInputError, ScenarioError
from deltarobot.scenarios import (
    PlantKind,
    apply_overrides,
    load_scenario,
    read_scenario_dict,
    scenario_from_dict,
)
from deltarobot.scenarios.builtin import MAX_SCENARIO_BYTES
from deltarobot.scenarios.parse import MAX_NESTING

# --- scenario files -------------------------------------------------------------------


@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="needs /dev/zero")
def test_a_device_is_refused_before_reading():
    """``/dev/zero`` would be read without end: refused as not a regular file."""
    with pytest.raises(ScenarioError, match=r"/dev/zero is not a regular file \(a character"):
        load_scenario("/dev/zero")


def test_a_folder_is_refused(tmp_path):
    folder = tmp_path / "scenario.toml"
    folder.mkdir()
    with pytest.raises(ScenarioError, match=r"scenario.toml is not a regular file \(a folder\)"):
        load_scenario(folder)


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs named pipes")
def test_a_pipe_is_refused_without_waiting_for_a_writer(tmp_path):
    fifo = tmp_path / "pipe.toml"
    os.mkfifo(fifo)
    errors: list[BaseException] = []

    def load() -> None:
        try:
            load_scenario(fifo)
        except BaseException as exc:  # handed to the test below
            errors.append(exc)

    thread = threading.Thread(target=load, daemon=True)
    thread.start()
    thread.join(timeout=10)
    assert not thread.is_alive(), "blocked on the pipe"
    assert len(errors) == 1 and isinstance(errors[0], ScenarioError)
    assert "is not a regular file (a pipe)" in str(errors[0])


def test_a_file_over_the_size_cap_is_refused_before_reading(tmp_path):
    big = tmp_path / "big.toml"
    with big.open("wb") as f:  # sparse: the size is there, the bytes are not read
        f.truncate(MAX_SCENARIO_BYTES + 1)
    with pytest.raises(ScenarioError, match=rf"big.toml is {MAX_SCENARIO_BYTES + 1} bytes"):
        load_scenario(big)


def test_a_file_at_the_cap_is_read(tmp_path):
    path = tmp_path / "padded.toml"
    text = 'name = "padded"\n'
    path.write_text(text + "#" * (MAX_SCENARIO_BYTES - len(text) - 1) + "\n")
    assert load_scenario(path).name == "padded"


def test_a_file_that_is_not_utf8_names_the_byte(tmp_path):
    path = tmp_path / "latin1.toml"
    path.write_bytes('name = "ok"\ndescription = "Caf\xe9"\n'.encode("latin-1"))
    with pytest.raises(ScenarioError, match=r"latin1.toml is not UTF-8 text: byte 0xe9 .*line 2"):
        load_scenario(path)


def test_a_utf8_bom_is_accepted(tmp_path):
    path = tmp_path / "bom.toml"
    path.write_bytes(b'\xef\xbb\xbfname = "bom"\n')
    assert load_scenario(path).name == "bom"


@pytest.mark.parametrize("depth", [MAX_NESTING + 1, 5000])
@pytest.mark.parametrize("kind", ["array", "table"])
def test_deeply_nested_toml_is_refused(tmp_path, depth, kind):
    """Beyond the reader's recursion (5000) or beyond the package's limit: a ScenarioError
    naming the file, not a RecursionError."""
    path = tmp_path / "deep.toml"
    if kind == "array":
        value = "[" * depth + "]" * depth
    else:
        value = "{a = " * depth + "1" + "}" * depth
    path.write_text(f"[trajectory]\npoints = {value}\n")
    with pytest.raises(ScenarioError, match=r"deep.toml: .*nest"):
        read_scenario_dict(path)


def test_deep_tables_from_dotted_keys_are_refused(tmp_path):
    path = tmp_path / "dotted.toml"
    path.write_text("[robot." + ".".join(["a"] * 5000) + "]\nx = 1\n")
    with pytest.raises(ScenarioError, match=r"dotted.toml: tables and arrays nest more than"):
        read_scenario_dict(path)


def test_a_deeply_nested_dictionary_is_refused():
    data: dict = {"x": 1}
    for _ in range(5000):
        data = {"a": data}
    with pytest.raises(ScenarioError, match=r"<dict>: tables and arrays nest more than"):
        scenario_from_dict({"controller": {"gains": data}})


def test_a_deeply_nested_set_value_is_refused():
    with pytest.raises(ScenarioError, match="nest too deeply"):
        apply_overrides({}, ["trajectory.points=" + "[" * 5000 + "]" * 5000])


@pytest.mark.parametrize(
    ("toml", "message"),
    [
        ("name = {a = 1}", r"name must be a string, got dict \{'a': 1\}"),
        ("name = 3", "name must be a string, got int 3"),
        ("name = [1, 2]", "name must be a string"),
        ("description = true", "description must be a string, got bool True"),
    ],
)
def test_name_and_description_must_be_strings(tmp_path, toml, message):
    path = tmp_path / "named.toml"
    path.write_text(toml + "\n")
    with pytest.raises(ScenarioError, match=rf"named.toml: {message}"):
        load_scenario(path)


def test_a_non_string_description_is_not_stringified_by_the_cli(tmp_path, capsys):
    path = tmp_path / "described.toml"
    path.write_text("description = {a = 1}\n")
    assert main(["run", str(path), "--duration", "3", "--out", str(tmp_path / "out")]) == 2
    assert "description must be a string" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


# --- the Scenario record --------------------------------------------------------------


def test_an_enum_field_takes_its_toml_spelling():
    sc = load_scenario()
    again = dataclasses.replace(sc, plant="rigid", mode="continuous", controller_model="lumped")
    assert again.plant is PlantKind.RIGID
    assert again.mode is dr.scenarios.ControlMode.CONTINUOUS
    assert again.controller_model is dr.scenarios.ControllerModel.LUMPED


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("plant", "stiff", r"plant.model \(plant\) must be one of PlantKind.RIGID \('rigid'\)"),
        ("plant", None, "plant.model"),
        ("plant", {"a": 1}, "plant.model"),
        ("mode", 1, "controller.mode"),
        ("controller_model", "rigid-ish", "controller.model"),
        ("robot", None, "robot must be a DeltaRobot, got None"),
        ("sensor", {"seed": 1}, "sensor must be a Sensor"),
        ("mismatch", None, "mismatch must be a ModelMismatch"),
        ("disturbance", 1.0, "disturbance must be a ThesisDisturbance or None"),
        ("payload", 0.5, "payload must be a PayloadSquareWave or None"),
        ("friction", 0.1, "friction must be a Friction or None"),
        ("name", None, "name must be a string, got None"),
        ("description", 3, "description must be a string"),
        ("controller_name", 3, "controller_name must be a string"),
    ],
)
def test_fields_of_the_wrong_type_are_a_scenario_error(field, value, message):
    with pytest.raises(ScenarioError, match=message):
        dataclasses.replace(load_scenario(), **{field: value})


# --- numbers on the command line ------------------------------------------------------


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ("nan", r"'nan' is not a finite number \(it is NaN\)"),
        ("inf", r"'inf' is not a finite number$"),
        ("1e400", r"'1e400' is not a finite number \(beyond the largest float"),
        ("-1e400", r"'-1e400' is not a finite number \(beyond the largest float"),
    ],
)
@pytest.mark.parametrize("option", ["--duration", "--fps"])
def test_cli_numbers_that_are_not_finite_say_so(capsys, option, value, message):
    argv = ["animate", "no-run", "--out", "x.gif"] if option == "--fps" else ["run", "--out", "x"]
    with pytest.raises(SystemExit) as info:
        main([*argv, f"{option}={value}"])
    assert info.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert err.startswith(f"deltarobot {argv[0]}: error: argument {option}: ")
    assert re.search(message, err), err


def test_cli_short_duration_message(capsys):
    with pytest.raises(SystemExit):
        main(["run", "--duration", "1"])
    err = capsys.readouterr().err
    assert "argument --duration: 1 s is too short: the metrics are over t >= 2 s" in err


@pytest.mark.parametrize("command", ["workspace", "torques", "cycle"])
@pytest.mark.parametrize("below", [False, True])
def test_an_output_path_that_is_a_file_is_refused_before_the_work(command, below, tmp_path, capsys):
    (tmp_path / "file").write_text("not a folder\n")
    out = tmp_path / "file" / "x" if below else tmp_path / "file"
    assert main([command, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert err.startswith(f"deltarobot {command}: error: ") and "is a file" in err
    assert (tmp_path / "file").read_text() == "not a folder\n"


def test_cycle_grid_is_bounded(capsys):
    with pytest.raises(SystemExit) as info:
        main(["cycle", "--out", "x", "--grid", str(10**9)])
    assert info.value.code == 2
    assert "argument --grid: must be an integer in [20, 200000]" in capsys.readouterr().err


@pytest.mark.parametrize("value", [float("nan"), float("inf"), -1.0])
def test_a_disturbance_scale_that_is_not_finite_is_refused(value):
    # NaN used to pass the `< 0` check and then `scale > 0`: the run had no disturbance
    with pytest.raises(ScenarioError, match=r"disturbance.thesis_scale .*must be a finite number"):
        dr.scenarios.scenario_from_dict({"disturbance": {"thesis_scale": value}})


@pytest.mark.parametrize("func", [dr.inverse_kinematics, dr.forward_kinematics, dr.jacobian])
def test_kinematics_refuse_what_is_not_a_robot(func):
    with pytest.raises(InvalidInputError, match=r"robot must be a DeltaRobot .*got NoneType"):
        func(None, [0.0, 0.0, -0.7])


def test_a_scenario_refuses_what_is_not_a_controller():
    sc = dr.load_scenario("thesis-circle")
    with pytest.raises(ScenarioError, match=r"a Controller .*it has no n_states"):
        dataclasses.replace(sc, controller=None)
    object.__setattr__(sc, "controller", object())  # frozen, not sealed: simulate checks again
    with pytest.raises(ScenarioError, match="controller must be a Controller"):
        dr.simulate(sc)


def test_a_name_that_is_not_utf8_is_refused_before_the_run(tmp_path, capsys):
    # a byte that is not UTF-8 in argv arrives as a lone surrogate: it used to run the
    # simulation and then fail with a traceback writing scenario.toml
    out = tmp_path / "out"
    assert main(["run", "--duration", "2.5", "--out", str(out), "--set", "name=\udcff"]) == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert err.endswith(r"name must be UTF-8 text, got '\udcff' (character 0 is not)"), err
    assert r"--set name=\udcff" in err
    assert not (out / "timeseries.csv").exists()


def test_a_run_folder_that_is_a_file_is_called_a_file(tmp_path):
    (tmp_path / "run").write_text("x\n")
    with pytest.raises(ScenarioError, match="is a file, not a run folder"):
        dr.load_run(tmp_path / "run")
    with pytest.raises(ScenarioError, match="does not exist"):
        dr.load_run(tmp_path / "nosuch")


def test_a_payload_without_mass_or_period_names_them():
    with pytest.raises(ScenarioError, match=r"\[payload\] needs mass .* missing: mass, period"):
        dr.scenarios.scenario_from_dict({"payload": {"duty": 0.5}})


def test_a_short_form_on_a_table_that_is_a_value_reports_the_file(tmp_path, capsys):
    path = tmp_path / "s.toml"
    path.write_text("simulation = 5\n")
    assert main(["run", str(path), "--duration", "2.5", "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert err == f"deltarobot run: error: {path}: [simulation] must be a table, got int"
