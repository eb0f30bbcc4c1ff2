"""The shared validators and the loop's time grid."""

import math

import numpy as np
import pytest

from deltarobot._validate import integer, nonnegative, positive, real
from deltarobot.errors import ScenarioError
from deltarobot.timing import Timing, whole_multiple


@pytest.mark.parametrize("bad", [True, "3", None, math.nan, math.inf, [1.0]])
def test_real_refuses_non_numbers(bad):
    with pytest.raises(ValueError, match=r"gain\.k must be a finite number"):
        real(bad, "gain.k")


def test_real_bounds_and_messages():
    assert real(np.float64(1.5), "beta", low=1, high=2, low_open=True, high_open=True) == 1.5
    with pytest.raises(ValueError, match=r"beta must be a finite number in \(1, 2\), got 2"):
        real(2, "beta", low=1, high=2, low_open=True, high_open=True)
    with pytest.raises(ScenarioError, match=r"x must be a finite number > 0 s, got 0"):
        positive(0, "x", unit="s", error=ScenarioError)
    assert nonnegative(0, "x") == 0.0
    assert real(math.inf, "limit", low=0, allow_inf=True) == math.inf
    with pytest.raises(ValueError, match="must be a number >= 0"):
        real(-math.inf, "limit", low=0, allow_inf=True)


def test_integer():
    assert integer(np.int64(3), "n", low=1) == 3
    for bad in (2.0, True, "2", 0):
        with pytest.raises(ValueError, match=r"n must be an integer >= 1"):
            integer(bad, "n", low=1)


def test_whole_multiple_one_tolerance():
    assert whole_multiple(10.0, 1e-3, "d") == 10000
    assert whole_multiple(0.3, 0.1, "d") == 3  # 2.9999999999999996
    with pytest.raises(ScenarioError, match=r"d is 10000\.5, not a whole number"):
        whole_multiple(10.0005, 1e-3, "d")
    with pytest.raises(ScenarioError, match="not a whole number >= 1"):
        whole_multiple(1e-4, 1e-3, "d")


def test_timing_continuous_and_sampled():
    t = Timing.build(10.0, 1e-3, sampled=False)
    assert (t.n_steps, t.ratio, t.delay_cycles, t.control_period) == (10000, 1, 0, 1e-3)
    s = Timing.build(2.0, 2.5e-4, sampled=True, control_period=1e-3, delay=2e-3)
    assert (s.n_steps, s.ratio, s.delay_cycles) == (8000, 4, 2)
    assert s.control_period == pytest.approx(1e-3)
    with pytest.raises(ScenarioError, match=r"controller\.period 0\.0015 s"):
        Timing.build(1.0, 1e-3, sampled=True, control_period=1.5e-3)
    with pytest.raises(ScenarioError, match=r"sensor\.delay"):
        Timing.build(1.0, 1e-3, sampled=True, control_period=1e-3, delay=1.5e-3)
    with pytest.raises(ScenarioError, match=r"simulation\.dt must be a finite number > 0"):
        Timing.build(1.0, -1e-3, sampled=False)


def test_sensor_seeds_are_32_bit_integers():
    """numba's generator keeps 32 bits: a larger seed would alias a smaller one's noise
    (2**32 gave the noise of 0), so it is refused (issue 10, case 3)."""
    from deltarobot.scenarios import Sensor

    assert Sensor(seed=2**32 - 1).seed == 2**32 - 1
    for bad in (2**32, 2**53 + 1):
        with pytest.raises(
            ScenarioError, match=r"sensor\.seed must be an integer in \[0, 4294967295\]"
        ):
            Sensor(seed=bad)
