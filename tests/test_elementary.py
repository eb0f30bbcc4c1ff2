"""The loop's own elementary functions against extended precision and libm."""

import math

import numpy as np
import pytest

from deltarobot import _elementary


def ulps(approx, exact):
    """Error of float64 ``approx`` in units in the last place of the long-double ``exact``."""
    return np.abs((approx - exact) / np.spacing(np.abs(exact.astype(np.float64))))


@pytest.mark.parametrize(
    ("lo", "hi"),
    [(1e-300, 1e-8), (1e-8, 0.05), (0.05, _elementary.TANH_SPLIT), (_elementary.TANH_SPLIT, 3.0),
     (3.0, _elementary.TANH_ONE), (_elementary.TANH_ONE, 1e3)],
)  # fmt: skip
def test_tanh_within_two_ulp(lo, hi):
    rng = np.random.default_rng(0)
    x = np.exp(rng.uniform(np.log(lo), np.log(hi), 20000))
    x = np.concatenate([x, [lo, hi, np.nextafter(lo, 0.0), np.nextafter(hi, np.inf)]])
    x = np.concatenate([x, -x])
    got = np.array([_elementary.tanh(v) for v in x])
    exact = np.tanh(x.astype(np.longdouble))
    assert ulps(got, exact).max() <= 2.0
    libm = np.array([math.tanh(v) for v in x])
    assert np.abs(got - libm).max() <= 4 * np.spacing(np.abs(libm)).max()


def test_tanh_edges():
    assert _elementary.tanh(0.0) == 0.0
    assert math.copysign(1.0, _elementary.tanh(-0.0)) == -1.0
    assert _elementary.tanh(math.inf) == 1.0
    assert _elementary.tanh(-math.inf) == -1.0
    assert math.isnan(_elementary.tanh(math.nan))
    assert _elementary.tanh(5e-324) == 5e-324
