"""ZV and ZVD input shaping, against a damped oscillator simulated with SciPy."""

import dataclasses
import tomllib

import numpy as np
import pytest
from scipy import signal

import deltarobot as dr
from deltarobot.errors import ScenarioError
from deltarobot.scenarios import load_scenario, scenario_from_dict
from deltarobot.shaping import InputShaper, Shaped, ShaperKind
from deltarobot.sim import simulate


def residual_of_shaped_step(shaper, f, zeta, t_end=0.5):
    """Peak of the oscillation left after a shaped unit step into ω²/(s² + 2ζω s + ω²)."""
    w = 2 * np.pi * f
    t = np.linspace(0.0, t_end, 50001)
    amp, delays = shaper.impulses()
    u = sum(a * (t >= d) for a, d in zip(amp, delays, strict=True))
    _, y, _ = signal.lsim(([w * w], [1.0, 2 * zeta * w, w * w]), u, t)
    after = t > delays[-1] + 1e-6
    return np.abs(y[after] - 1.0).max()


@pytest.mark.parametrize("kind", list(ShaperKind))
@pytest.mark.parametrize("zeta", [0.0, 0.05, 0.2])
def test_the_shaper_cancels_its_mode(kind, zeta):
    shaper = InputShaper(kind, 20.0, zeta)
    amp, delays = shaper.impulses()
    assert amp.sum() == pytest.approx(1.0) and np.all(amp > 0) and delays[0] == 0.0
    assert shaper.residual_vibration(20.0) < 1e-12
    unshaped = residual_of_shaped_step(InputShaper(kind, 1e6, 0.0), 20.0, zeta)
    assert residual_of_shaped_step(shaper, 20.0, zeta) < 2e-3 * unshaped


def test_zvd_is_the_robust_one():
    zv, zvd = InputShaper("zv", 20.0, 0.05), InputShaper("zvd", 20.0, 0.05)
    assert zvd.delay == pytest.approx(2 * zv.delay)
    for f in (16.0, 24.0):  # a 20 % error in the mode's frequency
        assert zvd.residual_vibration(f) < 0.5 * zv.residual_vibration(f)
        simulated = residual_of_shaped_step(zvd, f, 0.05), residual_of_shaped_step(zv, f, 0.05)
        assert simulated[0] < 0.5 * simulated[1]


def test_a_shaped_trajectory_is_the_weighted_sum_of_delayed_copies():
    path = dr.trajectories.get("pick-and-place", cycle_time=0.8)
    shaper = InputShaper("zvd", 30.0, 0.1)
    shaped = Shaped(path, shaper)
    t = np.linspace(0.0, 1.6, 3201)
    p, v, a = shaped.evaluate(t)
    amp, delays = shaper.impulses()
    for k in (400, 1200, 2999):
        want = sum(
            ai * path.evaluate([t[k] - di])[0][0] for ai, di in zip(amp, delays, strict=True)
        )
        np.testing.assert_allclose(p[k], want, atol=1e-12)
    np.testing.assert_allclose(np.gradient(p, t, axis=0)[5:-5], v[5:-5], atol=2e-3)
    np.testing.assert_allclose(np.gradient(v, t, axis=0)[5:-5], a[5:-5], atol=0.5)
    np.testing.assert_allclose(p[0], path.evaluate([0.0])[0][0])  # a start at rest
    assert (shaped.period, shaped.duration) == (path.period, path.duration)


def test_a_scenario_shapes_its_reference_and_saves_the_shaper():
    base = dataclasses.replace(load_scenario("thesis-circle-drive-compensated"), duration=0.5)
    shaper = InputShaper("zv", 126.6, 0.05)
    shaped = dataclasses.replace(base, shaping=shaper)
    a, b = simulate(base), simulate(shaped)
    # the shaped reference lags the path by about half the shaper's delay
    k = 300
    lag = np.linalg.norm(b.p_ref[k] - a.p_ref[k]) / np.linalg.norm(a.p_ref[k + 1] - a.p_ref[k])
    assert lag * base.dt == pytest.approx(0.5 * shaper.delay, rel=0.1)
    again = scenario_from_dict(tomllib.loads(shaped.to_toml()), "file")
    assert again.shaping == shaper


@pytest.mark.parametrize(
    ("table", "match"),
    [
        ({"kind": "zv"}, r"\[shaping\] needs frequency"),
        ({"kind": "zvdd", "frequency": 10.0}, r"shaping.kind must be one of 'zv', 'zvd'"),
        ({"frequency": 10.0, "damping": 1.0}, r"shaping.damping"),
        ({"frequency": -1.0}, r"shaping.frequency"),
    ],
)
def test_bad_shaping_tables_are_named(table, match):
    data = tomllib.loads(load_scenario("thesis-circle-drive").to_toml())
    data["shaping"] = table
    with pytest.raises(ScenarioError, match=match):
        scenario_from_dict(data, "file")
