"""The drive's notch filter on the torque command, against SciPy's bilinear transform."""

import dataclasses

import numpy as np
import pytest
from scipy import signal

import deltarobot as dr
from deltarobot.drive._kernels import notch_coefficients, notch_step
from deltarobot.errors import ResultWarning, ScenarioError
from deltarobot.scenarios import load_scenario
from deltarobot.sim import simulate

PERIOD = 1e-3


@pytest.mark.parametrize(("f0", "zeta"), [(126.6, 0.5), (40.0, 1.0), (300.0, 0.2)])
def test_coefficients_are_the_prewarped_bilinear_notch(f0, zeta):
    w = 2 * np.pi * f0
    k = w / np.tan(w * PERIOD / 2)  # s = k (z - 1)/(z + 1): SciPy's bilinear at fs = k/2
    b, a = signal.bilinear([1.0, 0.0, w * w], [1.0, 2 * zeta * w, w * w], fs=k / 2)
    b0, b1, b2, a1, a2 = notch_coefficients(f0, zeta, PERIOD)
    np.testing.assert_allclose([b0, b1, b2], b / a[0], rtol=1e-12)
    np.testing.assert_allclose([1.0, a1, a2], a / a[0], rtol=1e-12)
    _, h = signal.freqz([b0, b1, b2], [1.0, a1, a2], worN=[0.0, f0], fs=1 / PERIOD)
    assert abs(h[0]) == pytest.approx(1.0, abs=1e-12)  # passes a held torque
    assert abs(h[1]) < 1e-9  # removes the gear's resonance


def test_the_filter_runs_as_scipy_lfilter_from_rest_on_its_first_input():
    d = dr.drive_preset("maxon-re40-precision").replace(notch_frequency=126.6).params()
    rng = np.random.default_rng(3)
    u = 2.0 + rng.normal(0, 0.5, 400)
    state = np.zeros(3)
    got = np.array([notch_step(d, PERIOD, state, x) for x in u])
    b0, b1, b2, a1, a2 = notch_coefficients(126.6, d[-1], PERIOD)
    zi = signal.lfilter_zi([b0, b1, b2], [1.0, a1, a2]) * u[0]
    want, _ = signal.lfilter([b0, b1, b2], [1.0, a1, a2], u, zi=zi)
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)


def test_a_notch_at_the_gear_mode_calms_a_fast_observer():
    """DOB-CSMC with a 150 rad/s observer on thesis-circle-drive excites the gear's
    127 Hz mode (measured 2,250 N m/s chattering); a notch there takes most of it out."""
    base = dataclasses.replace(
        load_scenario("thesis-circle-drive"),
        duration=3.0,
        delay_compensation=dr.scenarios.DelayCompensation.ALIGN,
        gear_compensation=True,
    ).with_controller("dob-csmc", observer_bandwidth=150.0)
    f0 = base.drive.gear_frequency(0.0364)
    with pytest.warns(ResultWarning, match="at its ±10 N m limit"):  # it saturates
        plain = simulate(base).metrics
    notched = simulate(
        dataclasses.replace(base, drive=base.drive.replace(notch_frequency=f0, notch_damping=1.0))
    ).metrics
    assert notched.chattering_Nm_per_s < 0.3 * plain.chattering_Nm_per_s
    assert max(notched.rms_joint_error_rad) < max(plain.rms_joint_error_rad)


def test_the_notch_must_sit_below_half_the_control_rate():
    sc = load_scenario("thesis-circle-drive")
    with pytest.raises(ScenarioError, match=r"notch_frequency = 600 Hz must be below .* 500 Hz"):
        dataclasses.replace(sc, drive=sc.drive.replace(notch_frequency=600.0))
    with pytest.raises(ValueError, match="notch_damping"):
        sc.drive.replace(notch_damping=0.0)
