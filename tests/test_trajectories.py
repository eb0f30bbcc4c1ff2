import math

import numpy as np
import pytest

from deltarobot import trajectories as T
from deltarobot.trajectories import MotionLaw

INCH = 0.0254


def _grid(traj, n=400, seed=0):
    """Random times inside the trajectory's domain, away from its ends."""
    span = traj.duration if traj.duration is not None else 2.0 * (traj.period or 1.0)
    rng = np.random.default_rng(seed)
    return np.sort(rng.uniform(0.01 * span, 0.99 * span, n))


def _all_defaults():
    return [T.get(name) for name in T.NAMES] + [
        T.PickAndPlace(law=MotionLaw.CYCLOIDAL),
        T.PickAndPlace(law=MotionLaw.TRAPEZOIDAL, ramp_fraction=1 / 3, heading=0.7),
        T.Helix(pitch=-0.03),
        T.Rose(delta=0.2, frequency=0.02),
    ]


# --------------------------------------------------------------------------- circle


def test_circle_radius_centre_speed_and_period():
    c = T.Circle()
    t = np.linspace(0.0, 3.0, 301)
    p, v, a = c.evaluate(t)
    centre = np.array([0.0, 0.0, -30 * INCH])
    np.testing.assert_allclose(np.linalg.norm(p - centre, axis=1), 10 * INCH, rtol=1e-12)
    np.testing.assert_allclose(p[:, 2], -0.762, rtol=1e-12)
    w = 2 * math.pi * 0.5
    np.testing.assert_allclose(np.linalg.norm(v, axis=1), w * 0.254, rtol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(a, axis=1), w * w * 0.254, rtol=1e-12)
    # thesis notes: x = 10 cos(pi t), y = 10 sin(pi t) [in]
    np.testing.assert_allclose(p[:, 0], 10 * INCH * np.cos(np.pi * t), atol=1e-14)
    np.testing.assert_allclose(p[:, 1], 10 * INCH * np.sin(np.pi * t), atol=1e-14)
    assert c.period == pytest.approx(2.0)
    np.testing.assert_allclose(c.evaluate(t + 2.0)[0], p, atol=1e-12)


# --------------------------------------------------------------------------- derivatives


@pytest.mark.parametrize("traj", _all_defaults(), ids=lambda tr: type(tr).__name__)
def test_derivatives_match_finite_differences(traj):
    t = _grid(traj)
    h = 1e-6
    p, v, a = traj.evaluate(t)
    pp, vp, ap = traj.evaluate(t + h)
    pm, vm, am = traj.evaluate(t - h)
    assert p.shape == v.shape == a.shape == (t.size, 3)
    np.testing.assert_allclose((pp - pm) / (2 * h), v, atol=2e-6)
    # trapezoidal accelerations jump: keep points whose stencil stays on one piece
    smooth = np.all(np.abs(ap - am) < 1e-9 + 1e-3 * np.abs(a), axis=1)
    if not (isinstance(traj, T.PickAndPlace) and traj.law is MotionLaw.TRAPEZOIDAL):
        smooth[:] = True
    assert smooth.sum() > 0.8 * t.size
    np.testing.assert_allclose(((vp - vm) / (2 * h))[smooth], a[smooth], atol=5e-5)


# --------------------------------------------------------------------------- thesis shapes


def test_figure8_is_the_thesis_number_eight():
    f8 = T.Figure8(center=(INCH, INCH, -0.762), frequency=1 / (2 * math.pi))
    t = np.linspace(0.0, 7.0, 200)  # the thesis's t is the angle: 1 rad/s
    p, _, _ = f8.evaluate(t)
    x = (1 + 10 * np.cos(t) * np.sin(t)) * INCH
    y = (1 + 10 * np.sin(t)) * INCH
    np.testing.assert_allclose(p[:, 0], x, atol=1e-12)
    np.testing.assert_allclose(p[:, 1], y, atol=1e-12)


def test_rose_approaches_thesis_formula_and_meets_centre_at_rest():
    t = np.linspace(0.0, 6.0, 3001)
    phi = t  # frequency 1/2π Hz: the thesis's t
    r_thesis = 5 * np.sqrt(np.abs(2 * np.sin(5 * phi))) * INCH
    far = np.abs(2 * np.sin(5 * phi)) > 0.5
    for delta, tol in [(0.05, 2e-3), (0.01, 1e-4)]:
        rose = T.Rose(frequency=1 / (2 * math.pi), delta=delta)
        p, _, _ = rose.evaluate(t)
        r = np.hypot(p[:, 0], p[:, 1])
        np.testing.assert_allclose(r[far], r_thesis[far], atol=tol)
    rose = T.Rose()
    k, f = rose.petals_factor, rose.frequency
    t0 = np.arange(1, 6) * math.pi / (k * 2 * math.pi * f)  # sin(k φ) = 0
    p, v, a = rose.evaluate(t0)
    np.testing.assert_allclose(p, np.tile(rose.center, (5, 1)), atol=1e-12)
    np.testing.assert_allclose(v, 0.0, atol=1e-12)
    # acceleration there is finite, 8 A k² ω² δ^-3/2, as documented
    w = 2 * math.pi * f
    expected = 8 * rose.amplitude * k * k * w * w * rose.delta**-1.5
    np.testing.assert_allclose(np.linalg.norm(a, axis=1), expected, rtol=1e-9)
    tips = rose.evaluate(np.array([math.pi / (2 * k) / w]))[0]
    tip = 4 * rose.amplitude * (4 + rose.delta**2) ** -0.75
    assert np.hypot(*(tips[0, :2] - rose.center[:2])) == pytest.approx(tip, rel=1e-12)


def test_spiral_si_reading():
    s = T.Spiral3D()
    t = np.linspace(0.0, s.duration, 500)
    p, v, _ = s.evaluate(t)
    phi = s.rate * t
    a_ = 10 * INCH
    np.testing.assert_allclose(p[:, 0], a_ * np.sin(3 * phi) * np.cos(10 * phi), atol=1e-12)
    np.testing.assert_allclose(p[:, 1], a_ * np.sin(3 * phi) * np.sin(10 * phi), atol=1e-12)
    rise = 2.5 * INCH * s.rate * s.duration
    assert p[0, 2] == pytest.approx(s.center[2] - rise / 2)
    assert p[-1, 2] == pytest.approx(s.center[2] + rise / 2)
    np.testing.assert_allclose(v[:, 2], 2.5 * INCH * s.rate)
    with pytest.raises(ValueError, match=r"\[0, 12.56"):
        s.evaluate([s.duration + 0.1])
    with pytest.raises(ValueError, match=r"t=-0.1"):
        s.evaluate([0.0, -0.1])


@pytest.mark.parametrize("pitch", [0.05, -0.03])
def test_helix_radius_pitch_and_height(pitch):
    h = T.Helix(radius=0.1, pitch=pitch, frequency=0.5, center=(0.01, -0.02, -0.7), height=0.15)
    assert h.duration == pytest.approx(0.15 / (abs(pitch) * 0.5))
    t = np.linspace(0.0, h.duration - 2.0, 50)
    p0 = h.evaluate(t)[0]
    p1 = h.evaluate(t + 2.0)[0]  # one turn later
    np.testing.assert_allclose(np.hypot(p0[:, 0] - 0.01, p0[:, 1] + 0.02), 0.1, rtol=1e-12)
    np.testing.assert_allclose(p1[:, 2] - p0[:, 2], pitch, rtol=1e-12)
    np.testing.assert_allclose(p1[:, :2], p0[:, :2], atol=1e-12)
    ends = h.evaluate([0.0, h.duration])[0][:, 2]
    np.testing.assert_allclose(sorted(ends), [-0.775, -0.625], atol=1e-12)
    assert (ends[1] > ends[0]) == (pitch > 0)


# --------------------------------------------------------------------------- pick and place


@pytest.mark.parametrize("law", list(MotionLaw))
def test_motion_law_boundary_conditions(law):
    s, ds, dds = law.profile(np.array([0.0, 1.0]))
    np.testing.assert_allclose(s, [0.0, 1.0], atol=1e-15)
    np.testing.assert_allclose(ds, [0.0, 0.0], atol=1e-15)
    if law is not MotionLaw.TRAPEZOIDAL:
        np.testing.assert_allclose(dds, [0.0, 0.0], atol=1e-12)
    tau = np.linspace(0.0, 1.0, 2001)
    s, ds, dds = law.profile(tau)
    assert np.all(np.diff(s) >= 0)
    # s' and s'' are the derivatives of s: integrate them back
    np.testing.assert_allclose(np.trapezoid(ds, tau), 1.0, atol=1e-6)
    np.testing.assert_allclose(np.trapezoid(dds, tau), 0.0, atol=1e-2)
    h = 1e-6
    inner = np.linspace(0.013, 0.987, 100)  # misses the kinks of the trapezoid
    sp, dsp, _ = law.profile(inner + h)
    sm, dsm, _ = law.profile(inner - h)
    _, ds_i, dds_i = law.profile(inner)
    np.testing.assert_allclose((sp - sm) / (2 * h), ds_i, atol=1e-6)
    if law is not MotionLaw.TRAPEZOIDAL:
        np.testing.assert_allclose((dsp - dsm) / (2 * h), dds_i, atol=1e-5)


def test_trapezoid_shapes():
    s, ds, dds = MotionLaw.TRAPEZOIDAL.profile(np.array([0.25, 0.5, 0.75]))
    np.testing.assert_allclose(s, [0.125, 0.5, 0.875])  # 2τ², then 1 - 2(1-τ)²
    np.testing.assert_allclose(ds, [1.0, 2.0, 1.0])
    np.testing.assert_allclose(dds, [4.0, -4.0, -4.0])  # τ = 0.5 starts the deceleration
    _, ds, dds = MotionLaw.TRAPEZOIDAL.profile(np.array([0.2, 0.5]), ramp_fraction=1 / 3)
    np.testing.assert_allclose(ds, [0.2 * 4.5, 1.5])
    np.testing.assert_allclose(dds, [4.5, 0.0])
    with pytest.raises(ValueError, match="ramp_fraction"):
        MotionLaw.TRAPEZOIDAL.profile(0.5, ramp_fraction=0.7)


@pytest.mark.parametrize("law", list(MotionLaw))
def test_pick_and_place_hits_adept_waypoints(law):
    pnp = T.PickAndPlace(law=law, cycle_time=1.5, center=(0.02, 0.01, -0.75))
    breaks = pnp.segment_times()
    assert breaks[0] == 0.0 and breaks[-1] == pytest.approx(1.5)
    p, v, _ = pnp.evaluate(breaks)
    pick = np.array([0.02 - 0.1525, 0.01, -0.75])
    up, across = np.array([0, 0, 0.025]), np.array([0.305, 0, 0])
    expected = [pick, pick + up, pick + up + across, pick + across]
    expected += [pick + up + across, pick + up, pick]
    np.testing.assert_allclose(p, np.array(expected), atol=1e-12)
    np.testing.assert_allclose(v, 0.0, atol=1e-12)
    # between pick and lift-off the path is vertical, then horizontal at the top
    t = np.linspace(breaks[1], breaks[2], 50)
    np.testing.assert_allclose(pnp.evaluate(t)[0][:, 2], -0.725, atol=1e-12)
    # periodic, and every segment reaches the same peak acceleration
    t = np.linspace(0.0, 1.5, 3001)
    np.testing.assert_allclose(pnp.evaluate(t + 1.5)[0], pnp.evaluate(t)[0], atol=1e-12)
    a = np.linalg.norm(pnp.evaluate(t)[2], axis=1)
    seg = np.clip(np.searchsorted(breaks, t, side="right") - 1, 0, 5)
    peaks = np.array([a[seg == i].max() for i in range(6)])
    np.testing.assert_allclose(peaks, peaks.max(), rtol=2e-2)


# --------------------------------------------------------------------------- factory, errors


def test_get_and_names():
    assert T.NAMES == ("circle", "figure8", "rose", "spiral", "helix", "pick-and-place")
    for name in T.NAMES:
        assert isinstance(T.get(name), T.Trajectory)
    assert T.get("circle", radius=0.1).radius == 0.1
    assert T.get("pick-and-place", law="cycloidal").law is MotionLaw.CYCLOIDAL
    with pytest.raises(ValueError, match="choose one of circle, figure8"):
        T.get("square")
    with pytest.raises(ValueError, match=r"no parameter 'radios'.*allowed: radius"):
        T.get("circle", radios=0.1)
    with pytest.raises(ValueError, match="law must be one of trapezoidal, cycloidal, quintic"):
        T.get("pick-and-place", law="bang-bang")


@pytest.mark.parametrize(
    ("build", "fragment"),
    [
        (lambda: T.Circle(radius=-0.1), r"Circle.radius must be a finite number > 0, got -0.1"),
        (lambda: T.Circle(frequency=math.nan), r"Circle.frequency .* got nan"),
        (lambda: T.Circle(center=(0.0, 0.0)), r"Circle.center must be 3 finite"),
        (lambda: T.Figure8(amplitude="big"), r"Figure8.amplitude .* got 'big'"),
        (lambda: T.Rose(petals_factor=2.5), r"Rose.petals_factor must be an integer >= 1"),
        (lambda: T.Rose(delta=0.0), r"Rose.delta must be a finite number > 0"),
        (lambda: T.Spiral3D(duration=0.0), r"Spiral3D.duration .* > 0, got 0.0"),
        (lambda: T.Spiral3D(climb=math.inf), r"Spiral3D.climb must be a finite number, got inf"),
        (lambda: T.Helix(pitch=0.0), r"Helix.pitch must be a finite number != 0"),
        (lambda: T.PickAndPlace(law="quintic"), r"PickAndPlace.law must be one of MotionLaw"),
        (
            lambda: T.PickAndPlace(ramp_fraction=0.6),
            r"ramp_fraction must be a finite number in \(0, 0.5\]",
        ),
        (lambda: T.PickAndPlace(cycle_time=-1), r"PickAndPlace.cycle_time .* got -1"),
    ],
)
def test_bad_parameters_are_named(build, fragment):
    with pytest.raises(ValueError, match=fragment):
        build()


def test_bad_times():
    c = T.Circle()
    with pytest.raises(ValueError, match=r"shape \(N,\).*\(2, 2\)"):
        c.evaluate(np.zeros((2, 2)))
    with pytest.raises(ValueError, match=r"finite.*index 1"):
        c.evaluate([0.0, math.nan])
    p, _, _ = c.evaluate(0.5)
    assert p.shape == (1, 3)
