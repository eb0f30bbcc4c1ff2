"""Studies of a scenario with a drive: the drive's --vary keys, and the studies on it."""

import dataclasses
import math

import numpy as np
import pytest

from deltarobot.cli import main
from deltarobot.scenarios import load_scenario
from deltarobot.sim import simulate
from deltarobot.sim.spec import build_spec
from deltarobot.studies import StudyError, parse_vary, run_montecarlo, sample
from deltarobot.studies.plans import DRIVE_METRIC_COLUMNS, METRIC_COLUMNS, metric_values
from deltarobot.studies.sampling import DRIVE_KEYS, KEYS, spec_texts
from deltarobot.studies.store import read_results

N_SAMPLES = 40


@pytest.fixture(scope="module")
def base():
    return dataclasses.replace(load_scenario("thesis-circle-drive"), duration=2.5)


def _samples(base, option, n=N_SAMPLES, seed=3):
    specs = parse_vary([option])
    return [sample(base, specs, seed, i) for i in range(n)]


def _only_change(base, sc, *, drive=None, sensor=None):
    """``sc`` is ``base`` but for its name and the given drive / sensor."""
    expect = dataclasses.replace(
        base, name=sc.name, drive=drive or base.drive, sensor=sensor or base.sensor
    )
    assert sc == expect


@pytest.mark.parametrize(
    ("option", "field", "low", "high"),
    [
        ("drive_stiffness=0.2", "stiffness", 0.8, 1.2),
        ("drive_stiffness=0.5:2", "stiffness", 0.5, 2.0),
        ("current_bandwidth=0.3", "current_bandwidth", 0.7, 1.3),
        ("current_bandwidth=2:4", "current_bandwidth", 2.0, 4.0),
    ],
)
def test_relative_drive_keys_scale_their_field_only(base, option, field, low, high):
    key = option.split("=")[0]
    factors = []
    for s in _samples(base, option):
        factor = s.values[key]
        assert low <= factor <= high
        nominal = getattr(base.drive, field)
        assert getattr(s.scenario.drive, field) == nominal * factor
        _only_change(base, s.scenario, drive=base.drive.replace(**{field: nominal * factor}))
        factors.append(factor)
    assert np.ptp(factors) > 0.5 * (high - low)  # spread over the range


ARCMIN = math.pi / 10800


@pytest.mark.parametrize(
    ("option", "low", "high"),
    [
        ("drive_backlash=1e-3", 0.0, 1e-3),
        ("drive_backlash=pi/10800:3*pi/10800", ARCMIN, 3 * ARCMIN),
    ],
)
def test_backlash_is_absolute_in_rad(base, option, low, high):
    values = []
    for s in _samples(base, option):
        v = s.values["drive_backlash"]
        assert low <= v <= high
        _only_change(base, s.scenario, drive=base.drive.replace(backlash=v))
        values.append(v)
    assert np.ptp(values) > 0.5 * (high - low)


@pytest.mark.parametrize(("option", "allowed"), [("delay_cycles=0:3", {0, 1, 2, 3}),
                                                 ("delay_cycles=2", {0, 1, 2}),
                                                 ("delay_cycles=1:1", {1})])  # fmt: skip
def test_delay_cycles_are_whole_control_periods(base, option, allowed):
    seen = set()
    for s in _samples(base, option):
        cycles = s.values["delay_cycles"]
        assert type(cycles) is int and cycles in allowed
        sc = s.scenario
        assert sc.sensor.delay == cycles * base.control_period
        assert sc.timing.delay_cycles == cycles
        _only_change(base, sc, sensor=dataclasses.replace(base.sensor, delay=sc.sensor.delay))
        seen.add(cycles)
    assert seen == allowed  # every whole value of the range is drawn


@pytest.mark.parametrize(("option", "low", "high", "distinct"),
                         [("encoder_counts=1024:65536", 1024, 65536, N_SAMPLES // 2),
                          ("encoder_counts=2048", 2048, 2048, 1),
                          ("encoder_counts=0:3", 0, 3, 4)])  # fmt: skip
def test_encoder_counts_are_whole_counts(base, option, low, high, distinct):
    seen = set()
    for s in _samples(base, option):
        counts = s.values["encoder_counts"]
        assert type(counts) is int and low <= counts <= high
        assert type(s.scenario.drive.encoder_counts) is int
        _only_change(base, s.scenario, drive=base.drive.replace(encoder_counts=counts))
        seen.add(counts)
    assert len(seen) >= distinct


def test_drive_keys_combine_and_are_reproducible(base, tmp_path):
    options = ["drive_stiffness=0.2", "drive_backlash=1e-3", "delay_cycles=0:2",
               "encoder_counts=1024:4096", "current_bandwidth=0.5"]  # fmt: skip
    specs = parse_vary(options)
    assert parse_vary(spec_texts(specs)) == specs
    assert "delay_cycles=0:2" in spec_texts(specs) and "encoder_counts=1024:4096" in spec_texts(
        specs
    )
    a = sample(base, specs, 11, 5)
    b = sample(base, tuple(reversed(specs)), 11, 5)
    assert a.values == b.values and a.scenario == b.scenario
    # a key's draws do not depend on the others (its own stream)
    alone = sample(base, parse_vary(["drive_backlash=1e-3"]), 11, 5)
    assert alone.values["drive_backlash"] == a.values["drive_backlash"]
    d = a.scenario.drive
    assert d.stiffness == base.drive.stiffness * a.values["drive_stiffness"]
    assert d.current_bandwidth == base.drive.current_bandwidth * a.values["current_bandwidth"]
    assert (d.backlash, d.encoder_counts) == (
        a.values["drive_backlash"],
        a.values["encoder_counts"],
    )
    # the scenario file holds every sampled value
    path = tmp_path / "run.toml"
    path.write_text(a.scenario.to_toml())
    again = load_scenario(path)
    assert again.drive == d and again.sensor == a.scenario.sensor


def test_key_ids_are_stable():
    ids = {k: v.key_id for k, v in KEYS.items()}
    assert len(set(ids.values())) == len(ids)
    new = (
        "drive_stiffness",
        "drive_backlash",
        "delay_cycles",
        "encoder_counts",
        "current_bandwidth",
    )
    assert [ids[k] for k in new] == [10, 11, 12, 13, 14]
    assert set(DRIVE_KEYS) == set(new) - {"delay_cycles"}


@pytest.mark.parametrize(
    ("option", "message"),
    [
        ("delay_cycles=1.5", "delay_cycles takes whole numbers"),
        ("delay_cycles=0:2.5", "delay_cycles takes whole numbers"),
        ("delay_cycles=-1:2", "must be >= 0"),
        ("encoder_counts=100.5", "encoder_counts takes whole numbers"),
        ("drive_stiffness=1", "relative spread X must be < 1"),
        ("drive_stiffness=0:2", "must be > 0"),
        ("current_bandwidth=1.5", "relative spread X must be < 1"),
        ("drive_backlash=-1e-3:0", "must be >= 0"),
    ],
)
def test_drive_key_errors(option, message):
    with pytest.raises(StudyError, match=message):
        parse_vary([option])


@pytest.mark.parametrize("key", ["drive_stiffness", "drive_backlash", "encoder_counts",
                                 "current_bandwidth"])  # fmt: skip
def test_drive_key_on_an_ideal_drive_is_an_error(key):
    digital = load_scenario("thesis-circle-digital")  # sampled, but torque mode
    option = {"encoder_counts": f"{key}=1024:4096", "drive_backlash": f"{key}=1e-3"}.get(
        key, f"{key}=0.2"
    )
    with pytest.raises(
        StudyError, match=rf"--vary {key}: scenario 'thesis-circle-digital' has no drive"
    ):
        sample(digital, parse_vary([option]), 0, 0)


def test_delay_needs_a_sampled_controller_not_a_drive():
    with pytest.raises(StudyError, match="delay_cycles: measurement delay acts on a sampled"):
        sample(load_scenario("thesis-circle"), parse_vary(["delay_cycles=1"]), 0, 0)
    s = sample(load_scenario("thesis-circle-digital"), parse_vary(["delay_cycles=3:3"]), 0, 0)
    assert s.scenario.timing.delay_cycles == 3


def test_cli_names_the_key_on_an_ideal_drive(tmp_path, capsys):
    args = ["montecarlo", "thesis-circle-digital", "--n", "2", "--duration", "2.5",
            "--vary", "drive_backlash=1e-3", "--out", str(tmp_path / "x")]  # fmt: skip
    assert main(args) == 2
    assert (
        "drive_backlash: scenario 'thesis-circle-digital' has no drive" in capsys.readouterr().err
    )
    assert not (tmp_path / "x" / "results.csv").exists()


# --- studies on the drive scenario -------------------------------------------------------


@pytest.fixture(scope="module")
def study(base, tmp_path_factory):
    out = tmp_path_factory.mktemp("mc-drive") / "s"
    return run_montecarlo(
        base, 3, 2, ["drive_stiffness=0.2"], out, progress=False, figures=False, worst=1
    )


def test_montecarlo_on_the_drive_scenario_reruns_from_its_worst_file(study):
    assert study.counts == {"ok": 3, "diverged": 0, "invalid": 0}
    rows = read_results(study.out / "results.csv")
    assert [r["index"] for r in rows] == [0, 1, 2]
    assert all(0.8 <= r["drive_stiffness"] <= 1.2 for r in rows)
    assert len({r["drive_stiffness"] for r in rows}) == 3
    (path,) = study.worst
    index = int(path.stem.split("-")[1])
    row = next(r for r in study.rows if r["index"] == index)
    sc = load_scenario(path)
    assert sc.drive.stiffness == 1e4 * row["drive_stiffness"]
    rerun = metric_values(simulate(sc).metrics)
    for key in METRIC_COLUMNS:
        assert rerun[key] == pytest.approx(row[key], rel=1e-12), key


def test_drive_study_has_the_drive_metric_columns(study):
    header = (study.out / "results.csv").read_text().splitlines()[0].split(",")
    assert header[-len(DRIVE_METRIC_COLUMNS) :] == DRIVE_METRIC_COLUMNS
    assert {e["metric"] for e in study.summary} >= set(DRIVE_METRIC_COLUMNS)


def test_drive_metric_columns_match_simulate(study):
    (path,) = study.worst
    index = int(path.stem.split("-")[1])
    row = next(r for r in study.rows if r["index"] == index)
    rerun = metric_values(simulate(load_scenario(path)).metrics, drive=True)
    for key in DRIVE_METRIC_COLUMNS:
        assert rerun[key] == pytest.approx(row[key], rel=1e-9), key


def test_a_study_whose_runs_differ_in_substeps(base, tmp_path):
    """Stiffer gears need more plant substeps, which a batch shares: such runs still share
    a chunk of a study, and each gives what ``simulate`` gives."""
    res = run_montecarlo(base, 4, 0, ["drive_stiffness=0.5:2"], tmp_path, progress=False,
                         figures=False, worst=0)  # fmt: skip
    assert res.counts["ok"] == 4
    scenarios = [
        sample(base, parse_vary(["drive_stiffness=0.5:2"]), 0, i).scenario for i in range(4)
    ]
    assert len({build_spec(sc).substeps for sc in scenarios}) > 1
    for row, sc in zip(res.rows, scenarios, strict=True):
        one = metric_values(simulate(sc).metrics)
        assert one["rms_joint_error_rad"] == pytest.approx(row["rms_joint_error_rad"], rel=1e-12)


def test_cli_sweep_and_tune_on_the_drive_scenario(tmp_path, capsys):
    common = ["thesis-circle-drive", "--duration", "2.5", "--no-progress", "--no-figures",
              "--vary", "drive_backlash=1e-3", "--vary", "delay_cycles=0:2"]  # fmt: skip
    sweep = ["sweep", *common, "--controller", "csmc", "--grid", "k_s=0.5,2", "--samples", "1",
             "--out", str(tmp_path / "sweep")]  # fmt: skip
    assert main(sweep) == 0
    rows = read_results(tmp_path / "sweep" / "results.csv")
    assert len(rows) == 2 and all(r["status"] == "ok" for r in rows)
    assert all(type(r["delay_cycles"]) is int for r in rows)
    tune = ["tune", *common, "--budget", "3", "--samples", "2", "--out", str(tmp_path / "tune")]
    assert main(tune) == 0
    assert (tmp_path / "tune" / "tuned.toml").is_file()
    assert load_scenario(tmp_path / "tune" / "tuned.toml").drive.preset == "maxon-re40-precision"
    capsys.readouterr()


def test_cli_montecarlo_prints_and_ranks_by_the_drive_columns(tmp_path, capsys):
    args = ["montecarlo", "thesis-circle-drive", "--n", "2", "--duration", "2.5",
            "--no-progress", "--no-figures", "--vary", "current_bandwidth=0.5",
            "--vary", "encoder_counts=1024:8192", "--rank-by", "rms_current_A",
            "--out", str(tmp_path / "mc")]  # fmt: skip
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "2 finished, 0 diverged" in out
    rows = read_results(tmp_path / "mc" / "results.csv")
    assert all("rms_current_A" in r and "copper_loss_J" in r for r in rows)
    assert all(type(r["encoder_counts"]) is int and 1024 <= r["encoder_counts"] <= 8192
               for r in rows)  # fmt: skip
