"""Joint friction: the documented law, its limits, dissipation and validation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from deltarobot.dynamics import Friction
from deltarobot.dynamics.friction import friction_params, friction_torque

FULL = Friction(
    viscous=0.05,
    coulomb=0.4,
    static=0.7,
    stribeck_velocity=0.2,
    smoothing_velocity=0.02,
    ripple_amplitude=0.3,
    ripple_order=4.0,
    ripple_phase=0.5,
)


def test_default_is_no_friction():
    w = np.linspace(-5, 5, 11)
    theta = np.stack([w, -w, 0 * w], axis=-1)
    np.testing.assert_array_equal(Friction().torque(theta, theta[:, ::-1]), 0.0)
    np.testing.assert_array_equal(friction_params(None), Friction().params())


def test_matches_the_written_law():
    rng = np.random.default_rng(0)
    theta, w = rng.uniform(-3, 3, (50, 3)), rng.uniform(-1, 1, (50, 3))
    f = FULL
    dry = f.coulomb + (f.static - f.coulomb) * np.exp(-((w / f.stribeck_velocity) ** 2))
    dry = dry * (1 + f.ripple_amplitude * np.cos(f.ripple_order * theta + f.ripple_phase))
    expected = f.viscous * w + dry * np.tanh(w / f.smoothing_velocity)
    np.testing.assert_allclose(f.torque(theta, w), expected, rtol=1e-14, atol=1e-15)


def test_limits_viscous_coulomb_and_breakaway():
    f = Friction(viscous=0.1, coulomb=0.5, static=0.8, stribeck_velocity=0.05)
    fast = np.array([3.0, -3.0, 10.0])
    np.testing.assert_allclose(f.torque(np.zeros(3), fast), 0.1 * fast + 0.5 * np.sign(fast))
    # just past the smoothing band, well inside the Stribeck band: the breakaway torque
    slow = np.array([0.2, -0.2, 0.2]) * 0.05
    tau = Friction(coulomb=0.5, static=0.8, stribeck_velocity=1.0, smoothing_velocity=1e-4)
    np.testing.assert_allclose(tau.torque(np.zeros(3), slow), 0.8 * np.sign(slow), rtol=1e-4)
    np.testing.assert_array_equal(f.torque(np.zeros(3), np.zeros(3)), 0.0)  # smooth through 0


def test_ripple_has_the_stated_period():
    f = Friction(coulomb=1.0, ripple_amplitude=0.2, ripple_order=3.0)
    theta = np.array([0.1, 0.7, -1.2])
    w = np.full(3, 5.0)
    np.testing.assert_allclose(f.torque(theta + 2 * math.pi / 3, w), f.torque(theta, w))
    assert not np.allclose(f.torque(theta + 0.5, w), f.torque(theta, w))


@settings(max_examples=60, deadline=None)
@given(
    theta=st.tuples(*(st.floats(-10, 10),) * 3),
    w=st.tuples(*(st.floats(-20, 20),) * 3),
)
def test_friction_dissipates_and_is_odd_without_ripple(theta, w):
    theta, w = np.asarray(theta), np.asarray(w)
    tau = FULL.torque(theta, w)
    assert np.all(tau * w >= 0.0)
    plain = Friction(viscous=0.05, coulomb=0.4, static=0.2)  # static < coulomb is allowed
    np.testing.assert_allclose(plain.torque(theta, -w), -plain.torque(theta, w), atol=1e-15)
    assert np.all(plain.torque(theta, w) * w >= 0.0)


def test_kernel_writes_into_the_given_array():
    out = np.full(3, np.nan)
    friction_torque(FULL.params(), np.array([0.1, 0.2, 0.3]), np.array([1.0, -1.0, 0.0]), out)
    np.testing.assert_array_equal(out, FULL.torque([0.1, 0.2, 0.3], [1.0, -1.0, 0.0]))


def test_torque_broadcasts_and_checks_shapes():
    assert FULL.torque(np.zeros((4, 2, 3)), np.ones(3)).shape == (4, 2, 3)
    with pytest.raises(ValueError, match="theta_dot must have shape"):
        FULL.torque(np.zeros(3), np.zeros(2))
    with pytest.raises(ValueError, match="theta must be finite"):
        FULL.torque([math.nan, 0, 0], np.zeros(3))


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("viscous", -0.1, "viscous must be a finite number >= 0"),
        ("coulomb", math.inf, "coulomb must be a finite number"),
        ("static", -1.0, "static must be a finite number >= 0"),
        ("stribeck_velocity", 0.0, "stribeck_velocity must be a finite number > 0"),
        ("smoothing_velocity", -1e-3, "smoothing_velocity must be a finite number > 0"),
        ("ripple_amplitude", 1.0, r"ripple_amplitude must be a finite number in \[0, 1\)"),
        ("ripple_amplitude", -0.1, r"ripple_amplitude must be a finite number in \[0, 1\)"),
        ("ripple_order", -2.0, "ripple_order must be a finite number >= 0"),
        ("ripple_phase", math.nan, "ripple_phase must be a finite number"),
        ("coulomb", "0.3", "coulomb must be a finite number"),
        ("coulomb", True, "coulomb must be a finite number"),  # a bool is not 1 N m
    ],
)
def test_validation_names_the_field(field, value, message):
    with pytest.raises(ValueError, match=message):
        Friction(**{field: value})
