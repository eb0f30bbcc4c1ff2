"""Iterative learning (deltarobot.learning, docs/controllers.md "Iterative learning")."""

from __future__ import annotations

import dataclasses
import itertools
import re
import warnings
from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure
from scipy.signal import butter, sosfreqz

import deltarobot as dr
from deltarobot.cli import main
from deltarobot.errors import InvalidInputError, ResultWarning
from deltarobot.learning import LearningSettings, learn, measured_angles
from deltarobot.learning.learn import LEAD_PER_DELAY_CYCLE
from deltarobot.learning.signals import sample_times
from deltarobot.learning.update import Q_ORDER, corrected_reference, q_filter, shifted
from deltarobot.run_folder import read_table
from deltarobot.sim.simulator import half_step_reference

COMPENSATED = dr.load_scenario("thesis-circle-drive-compensated")


def short(scenario, duration=3.0, **changes):
    return dataclasses.replace(scenario, duration=duration, **changes)


@pytest.fixture(scope="module")
def learnt():
    """DOB-CSMC on the compensated drive, 3 s, 3 updates on the controller's reading."""
    return learn(short(COMPENSATED), LearningSettings(iterations=3))


def test_the_error_falls_trial_after_trial(learnt):
    joint = [tr.joint_rms_rad for tr in learnt.trials]
    reading = [tr.measured_rms_rad for tr in learnt.trials]
    assert len(joint) == 4
    assert all(b < a for a, b in itertools.pairwise(joint)), joint
    assert all(b < a for a, b in itertools.pairwise(reading)), reading
    assert joint[-1] < joint[0] / 4  # L = 0.5 halves the repeating error per trial
    assert learnt.trials[0].correction_rms_rad == 0.0
    xy = [max(tr.x_rms_m, tr.y_rms_m) for tr in learnt.trials]
    assert xy[-1] < xy[0] / 3


def test_the_final_trial_is_the_run_with_the_correction(learnt):
    again = learnt.run()
    np.testing.assert_array_equal(again.q, learnt.final.q)
    reference = half_step_reference(learnt.scenario)
    np.testing.assert_array_equal(learnt.final.q_ref, reference.q[::2])  # the desired path
    assert learnt.final.q[0] == pytest.approx(reference.q[0], abs=1e-12)  # starts on it


def test_learning_is_deterministic(learnt):
    again = learn(short(COMPENSATED), LearningSettings(iterations=3))
    np.testing.assert_array_equal(again.correction, learnt.correction)
    assert again.columns().keys() == learnt.columns().keys()
    for key, column in learnt.columns().items():
        np.testing.assert_array_equal(again.columns()[key], column, err_msg=key)


def test_the_corrected_reference_has_the_derivatives_of_its_angles():
    sc = short(COMPENSATED, duration=1.0)
    nominal = half_step_reference(sc)
    t = sample_times(sc)
    rng = np.random.default_rng(3)
    correction = q_filter(1e-3 * rng.standard_normal((t.size, 3)), 20.0, 1e-3)
    ref = corrected_reference(nominal, t, correction)
    h = ref.t[1] - ref.t[0]
    for name, x, dx in (("dq", ref.q, ref.dq), ("ddq", ref.dq, ref.ddq)):
        # central differences over h and 2h: second order, so the gap falls by 4 with h
        gap_h = np.max(np.abs((x[4:] - x[:-4]) / (4 * h) - dx[2:-2]))
        gap_2h = np.max(np.abs((x[3:-1] - x[1:-3]) / (2 * h) - dx[2:-2]))
        assert gap_2h < 1e-3 * np.max(np.abs(dx)), name
        assert gap_h / gap_2h == pytest.approx(4.0, rel=0.1), name
    np.testing.assert_allclose(ref.q[::2] - nominal.q[::2], correction, atol=1e-15)
    np.testing.assert_array_equal(ref.p, nominal.p)  # the platform's desired path


def test_a_sine_correction_gets_its_analytic_derivatives():
    sc = short(COMPENSATED, duration=1.0)
    nominal = half_step_reference(sc)
    t = sample_times(sc)
    w = 2 * np.pi * 3.0
    ref = corrected_reference(nominal, t, np.outer(1e-3 * np.sin(w * t), [1.0, -1.0, 0.5]))
    tt = ref.t
    inner = (tt > 0.05) & (tt < 0.95)  # the spline's ends are free
    np.testing.assert_allclose(
        (ref.dq - nominal.dq)[inner, 0], 1e-3 * w * np.cos(w * tt[inner]), atol=1e-9
    )
    np.testing.assert_allclose(
        (ref.ddq - nominal.ddq)[inner, 1], 1e-3 * w**2 * np.sin(w * tt[inner]), atol=1e-6
    )


def test_the_q_filter_is_zero_phase_with_the_squared_butterworth_gain():
    period, cutoff = 1e-3, 20.0
    t = np.arange(20001) * period
    sos = butter(Q_ORDER, cutoff, fs=1 / period, output="sos")
    for f in (5.0, 20.0, 40.0):
        x = np.sin(2 * np.pi * f * t)[:, None] * np.ones(3)
        y = q_filter(x, cutoff, period)[5000:15000, 0]
        _, response = sosfreqz(sos, worN=[f], fs=1 / period)
        gain = abs(response[0]) ** 2
        xs = x[5000:15000, 0]
        assert np.dot(y, xs) / np.dot(xs, xs) == pytest.approx(gain, abs=1e-4), f
        quadrature = np.cos(2 * np.pi * f * t[5000:15000])
        assert abs(np.dot(y, quadrature) / np.dot(xs, xs)) < 1e-4  # no phase
    assert gain < 0.01  # 40 Hz: an octave above, 1/(1 + 2^8)


def test_the_lead_follows_the_known_delay():
    settings = LearningSettings()
    sensor = COMPENSATED.sensor
    for cycles, lead in ((0, 5), (1, 5), (2, 10), (3, 15)):
        sc = dataclasses.replace(
            COMPENSATED, sensor=dataclasses.replace(sensor, delay=cycles * 1e-3)
        )
        assert settings.lead_for(sc) == lead == LEAD_PER_DELAY_CYCLE * max(cycles, 1)
        assert LearningSettings(lead=3).lead_for(sc) == 3


def test_the_safeguard_keeps_the_error_from_growing():
    """A gain of 2 with no lead makes the learning grow the error; the safeguard goes back
    to the last kept correction and halves the gain, so no kept trial is worse."""
    sc = short(COMPENSATED, duration=2.5)
    wild = LearningSettings(iterations=4, gain=2.0, lead=0, cutoff_hz=60.0, signal="link")
    with warnings.catch_warnings():  # it ends at the torque limit
        warnings.simplefilter("ignore", ResultWarning)
        free = learn(sc, dataclasses.replace(wild, safeguard=False))
    guarded = learn(sc, wild)
    joint = [tr.joint_rms_rad for tr in free.trials]
    assert all(b > a for a, b in itertools.pairwise(joint))  # it grows without the safeguard
    assert all(tr.kept for tr in free.trials)
    assert [tr.kept for tr in guarded.trials].count(False) >= 1
    kept = [tr for tr in guarded.trials if tr.kept]
    assert all(b.joint_rms_rad <= a.joint_rms_rad for a, b in itertools.pairwise(kept))
    np.testing.assert_array_equal(guarded.run().q, guarded.final.q)  # the kept correction's
    assert max(guarded.final.metrics.rms_joint_error_rad) == kept[-1].joint_rms_rad
    assert kept[-1].joint_rms_rad < joint[0] / 4


def test_the_lead_reads_the_error_later():
    e = np.arange(12.0).reshape(4, 3)
    np.testing.assert_array_equal(shifted(e, 0), e)
    np.testing.assert_array_equal(shifted(e, 1), e[[1, 2, 3, 3]])
    np.testing.assert_array_equal(shifted(e, 9), e[[3, 3, 3, 3]])


class Recorder:
    """PD with gravity compensation that records the angle it is given at each sample."""

    n_states = 0

    def __init__(self):
        self.seen = []

    def initial_state(self):
        return np.zeros(0)

    def output(self, t, q, dq, ref, z, terms):
        self.seen.append(np.array(q))
        return terms[2] - 100.0 * (q - ref.q) - 6.0 * (dq - ref.dq)

    def state_derivative(self, t, q, dq, ref, z, terms):
        return np.zeros(0)


@pytest.mark.parametrize(("cycles", "side"), [(0, 0.05), (2, 0.05), (1, 3.0)])
def test_the_reading_is_what_the_controller_was_given(cycles, side):
    """With the encoder, the gear compensation (its side torque ``side`` [N m]) and the
    delay, the reading rebuilt from the logs is what the loop handed the controller
    ``cycles`` samples later."""
    ctrl = Recorder()
    sc = dataclasses.replace(
        COMPENSATED,
        duration=0.3,
        controller=ctrl,
        controller_name="recorder",
        delay_compensation=dr.scenarios.DelayCompensation.NONE,
        gear_side_torque=side,
        sensor=dataclasses.replace(COMPENSATED.sensor, delay=cycles * 1e-3),
    )
    result = dr.simulate(sc)
    reading = measured_angles(sc, result)
    seen = np.array(ctrl.seen[-len(reading) :])  # after a first call's short compiling run
    assert len(ctrl.seen) in (len(reading), len(reading) + 3)
    np.testing.assert_array_equal(seen[cycles:], reading[: len(reading) - cycles])
    np.testing.assert_array_equal(seen[:cycles], np.repeat(reading[:1], cycles, axis=0))
    assert np.max(np.abs(reading - result.q)) > 1e-4  # the gear holds the link elsewhere


@pytest.mark.parametrize(
    ("changes", "named"),
    [
        ({"iterations": 0}, r"iterations must be an integer >= 1, got 0"),
        ({"iterations": 2.0}, r"iterations must be an integer"),
        ({"iterations": True}, r"iterations must be an integer"),
        ({"gain": 0.0}, r"gain must be a finite number in \(0, 2\], got 0.0"),
        ({"gain": 2.5}, r"gain must be .* in \(0, 2\]"),
        ({"gain": float("nan")}, r"gain must be a finite number"),
        ({"cutoff_hz": 0.0}, r"cutoff_hz must be a finite number > 0 Hz"),
        ({"lead": -1}, r"lead must be an integer >= 0"),
        ({"signal": "laser"}, r"signal must be one of measured, link, got 'laser'"),
        ({"start_s": -0.1}, r"start_s must be a finite number >= 0 s"),
        ({"lead": 2.0}, r"lead must be an integer"),
        ({"safeguard": 1}, r"safeguard must be True or False, got 1"),
    ],
)
def test_bad_settings_are_refused_by_name(changes, named):
    with pytest.raises(InvalidInputError, match=named):
        LearningSettings(**changes)


def test_bad_uses_are_refused_by_name():
    sc = short(COMPENSATED)
    with pytest.raises(InvalidInputError, match=r"cutoff_hz must be below .* 500 Hz"):
        learn(sc, LearningSettings(cutoff_hz=500.0))
    with pytest.raises(InvalidInputError, match=r"start_s must be below the run's 3 s"):
        learn(sc, LearningSettings(start_s=3.0))
    with pytest.raises(InvalidInputError, match=r"plant must be one of rigid, lumped, mujoco"):
        learn(sc, plant="stiff")
    with pytest.raises(InvalidInputError, match=r"scenario must be a Scenario .*, got str"):
        learn("thesis-circle")  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match=r"settings must be a LearningSettings"):
        learn(sc, {"iterations": 2})  # type: ignore[arg-type]


def test_simulate_refuses_a_reference_off_its_grid():
    sc = short(COMPENSATED)
    other = half_step_reference(short(COMPENSATED, duration=2.0))
    with pytest.raises(InvalidInputError, match=r"half-step grid: 6001 times .* got 4001"):
        dr.simulate(sc, other)
    with pytest.raises(InvalidInputError, match=r"reference must be a JointReference"):
        dr.simulate(sc, other.q)  # type: ignore[arg-type]


def test_the_figure_draws_the_errors_on_log_scales(learnt):
    fig = learnt.figure()
    assert isinstance(fig, Figure)
    axes = fig.get_axes()
    assert [ax.get_yscale() for ax in axes] == ["log", "log"]
    joint = axes[0].get_lines()[0].get_ydata()
    np.testing.assert_allclose(joint, [1e3 * tr.joint_rms_rad for tr in learnt.trials])


def test_the_command_writes_its_files(tmp_path, capsys):
    out = tmp_path / "learn"
    argv = ["learn", "thesis-circle-drive-compensated", "--duration", "2.5"]
    assert main([*argv, "--iterations", "1", "--signal", "link", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert re.search(r"trial 1/1: joint RMS [\d.]+ mrad", printed)
    for name in ("learning.csv", "correction.csv", "learning.png", "timeseries.csv", "report.md"):
        assert (out / name).is_file(), name
    table = read_table(out / "learning.csv")
    assert table["index"].tolist() == [0.0, 1.0]
    assert table["joint_rms_rad"][1] < table["joint_rms_rad"][0]
    assert read_table(out / "correction.csv")["t"].size == 2501
    assert main([*argv, "--out", str(out)]) == 2  # holds a run: refused without --overwrite
    assert "already holds a run" in capsys.readouterr().err


#: the rows of docs/controllers.md's table checked here: the set-up's label, the trial
#: column's words before "6–16", the side torque [N m] and the learning settings
DOC_ROWS = {
    "measured, default": ("compensated", "measured", 0.05, LearningSettings(signal="measured")),
    "link, default": ("compensated", "link", 0.05, LearningSettings(signal="link")),
    "measured, wide": (
        "compensated, τ_s = 3 N m",
        "measured, wide",
        3.0,
        LearningSettings(signal="measured", cutoff_hz=18.0, safeguard=False),
    ),
    "link, wide": (
        "compensated, τ_s = 3 N m",
        "link, wide",
        3.0,
        LearningSettings(signal="link", cutoff_hz=18.0, safeguard=False),
    ),
}


@pytest.mark.parametrize("row_name", list(DOC_ROWS))
def test_the_docs_quote_what_learning_gives(row_name):
    """docs/controllers.md's rows of DOB-CSMC learning on the compensated drive (rigid):
    the median and range over trials 6 to 16 of the joint RMS, the median X / Y RMS."""
    setup, trial, side, settings = DOC_ROWS[row_name]
    text = (Path(__file__).resolve().parents[1] / "docs" / "controllers.md").read_text()
    row = re.search(
        rf"\n\| `dob-csmc` \| {re.escape(setup)} \| rigid \| {trial}, 6–16 \| ([\d.]+) "
        r"\(([\d.]+)–([\d.]+)\) \| ([\d.]+) / ([\d.]+) \(",
        text,
    )
    assert row, f"docs/controllers.md: no row of dob-csmc learning, {row_name}"
    scenario = dataclasses.replace(COMPENSATED, gear_side_torque=side)
    trials = learn(scenario, dataclasses.replace(settings, iterations=16)).trials[6:]
    joint = [1e3 * tr.joint_rms_rad for tr in trials]
    median, low, high, x, y = map(float, row.groups())
    assert median == pytest.approx(np.median(joint), rel=0.1)
    assert low == pytest.approx(min(joint), rel=0.2)
    assert high == pytest.approx(max(joint), rel=0.2)
    assert x == pytest.approx(np.median([1e3 * tr.x_rms_m for tr in trials]), rel=0.1)
    assert y == pytest.approx(np.median([1e3 * tr.y_rms_m for tr in trials]), rel=0.1)
