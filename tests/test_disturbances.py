import math

import numpy as np
import pytest

import deltarobot as dr
from deltarobot import disturbances as D

# --------------------------------------------------------------------------- torques


def test_thesis_disturbance_by_hand():
    d = D.ThesisDisturbance()
    # t = 0: sines vanish, cosines are 1 -> (16, 21, 27) N in
    # t = 0.2: sin(0.5 pi) = 1, cos(pi) = -1 -> (26 - 16, 21 - 21, 19 - 27) = (10, 0, -8) N in
    # t = 0.6: sin(1.5 pi) = -1, cos(3 pi) = -1 -> (-42, -42, -46) N in
    tau = d.torque(np.array([0.0, 0.2, 0.6]))
    expected = np.array(
        [[0.4064, 0.5334, 0.6858], [0.254, 0.0, -0.2032], [-1.0668, -1.0668, -1.1684]]
    )
    np.testing.assert_allclose(tau, expected, atol=1e-12)
    assert tau.shape == (3, 3)


def test_thesis_disturbance_formula_and_scale():
    t = np.linspace(0.0, 3.0, 301)
    s, c = np.sin(2.5 * np.pi * t), np.cos(5 * np.pi * t)
    nin = np.stack([26 * s + 16 * c, 21 * c + 21 * s, 19 * s + 27 * c], axis=1)
    np.testing.assert_allclose(D.ThesisDisturbance().torque(t), 0.0254 * nin, atol=1e-12)
    np.testing.assert_allclose(
        D.ThesisDisturbance(scale=2.5).torque(t), 2.5 * 0.0254 * nin, atol=1e-12
    )
    assert isinstance(D.ThesisDisturbance(), D.TorqueDisturbance)
    with pytest.raises(ValueError, match=r"ThesisDisturbance.scale must be a finite number >= 0"):
        D.ThesisDisturbance(scale=-1.0)


def test_sinusoidal_per_joint_phases_and_scaling():
    d = D.SinusoidalDisturbance(
        amplitudes=[[1.0, 0.0], [0.0, 2.0], [0.5, 0.5]],
        frequencies=[1.0, 3.0],
        phases=[[0.0, 0.0], [0.0, math.pi / 2], [math.pi, 0.0]],
    )
    t = np.array([0.1, 0.37])
    tau = d.torque(t)
    w1, w3 = 2 * np.pi * t, 6 * np.pi * t
    np.testing.assert_allclose(tau[:, 0], np.sin(w1))
    np.testing.assert_allclose(tau[:, 1], 2 * np.cos(w3))
    np.testing.assert_allclose(tau[:, 2], -0.5 * np.sin(w1) + 0.5 * np.sin(w3), atol=1e-15)
    np.testing.assert_allclose(d.scaled(-2.0).torque(t), -2.0 * tau)
    hash(d)  # stored as tuples: usable as a key


@pytest.mark.parametrize(
    ("kwargs", "fragment"),
    [
        (
            {"amplitudes": [[1.0], [1.0]], "frequencies": [1.0]},
            r"amplitudes must have shape \(3, 1\)",
        ),
        ({"amplitudes": [[1.0]] * 3, "frequencies": [-1.0]}, r"frequencies must be >= 0"),
        ({"amplitudes": [[1.0]] * 3, "frequencies": []}, r"frequencies must have shape \(k,\)"),
        ({"amplitudes": [[1.0]] * 3, "frequencies": [1.0], "phases": [0, 1]}, r"phases must"),
        ({"amplitudes": [[math.nan]] * 3, "frequencies": [1.0]}, r"amplitudes must be finite"),
    ],
)
def test_sinusoidal_validation(kwargs, fragment):
    with pytest.raises(ValueError, match=fragment):
        D.SinusoidalDisturbance(**kwargs)


# --------------------------------------------------------------------------- payload, model


def test_payload_square_wave():
    # on while frac(t / period + phase) < duty: here for t mod 2 in [1.8, 2) U [0, 0.3)
    w = D.PayloadSquareWave(mass=0.4, period=2.0, duty=0.25, phase=0.1)
    m = w.mass_at([0.0, 0.29, 0.31, 1.79, 1.81, 2.2, 4.35])
    np.testing.assert_allclose(m, [0.4, 0.4, 0.0, 0.0, 0.4, 0.4, 0.0])
    t = np.linspace(0.0, 10.0, 100001)[:-1]
    assert w.mass_at(t).mean() == pytest.approx(0.25 * 0.4, rel=1e-3)
    np.testing.assert_array_equal(D.PayloadSquareWave(0.4, 1.0, duty=0.0).mass_at(t), 0.0)
    np.testing.assert_array_equal(D.PayloadSquareWave(0.4, 1.0, duty=1.0).mass_at(t), 0.4)
    for kwargs, field in [
        ({"mass": -1.0, "period": 1.0}, "mass"),
        ({"mass": 1.0, "period": 0.0}, "period"),
        ({"mass": 1.0, "period": 1.0, "duty": 1.5}, "duty"),
    ]:
        with pytest.raises(ValueError, match=f"PayloadSquareWave.{field}"):
            D.PayloadSquareWave(**kwargs)


def test_model_mismatch_scales_masses_and_inertia():
    robot = dr.presets.clavel1991()
    mm = D.ModelMismatch(mass_scale=1.2, inertia_scale=0.5, damping_scale=3.0, payload=0.05)
    true = mm.apply(robot)
    assert true.m_arm == pytest.approx(1.2 * 0.1)
    assert true.m_rod == pytest.approx(1.2 * 0.0225)
    assert true.m_elbow == pytest.approx(1.2 * 0.018)
    assert true.m_platform == pytest.approx(1.2 * 0.1 + 0.05)
    assert true.motor_inertia == pytest.approx(0.5e-4)
    assert true.damping == 0.0
    for field in ("f", "e", "rf", "re", "gravity", "theta_min", "theta_max", "name"):
        assert getattr(true, field) == getattr(robot, field)
    assert D.ModelMismatch().apply(robot) == robot
    thesis = dr.presets.thesis()
    assert D.ModelMismatch(damping_scale=2.0).apply(thesis).damping == pytest.approx(
        2 * thesis.damping
    )
    with pytest.raises(ValueError, match="singular"):
        D.ModelMismatch(mass_scale=0.0, inertia_scale=0.0).apply(thesis)
    with pytest.raises(ValueError, match=r"ModelMismatch.inertia_scale .* got -0.1"):
        D.ModelMismatch(inertia_scale=-0.1)


# --------------------------------------------------------------------------- measurement


# --------------------------------------------------------------------------- field checks


def test_payload_messages_give_the_bound_and_the_unit():
    with pytest.raises(
        ValueError, match=r"PayloadSquareWave\.mass must be a finite number >= 0 kg"
    ):
        D.PayloadSquareWave(mass=-1.0, period=1.0)
    with pytest.raises(ValueError, match=r"PayloadSquareWave\.period must be .* > 0 s, got 0"):
        D.PayloadSquareWave(mass=1.0, period=0)
    with pytest.raises(ValueError, match=r"PayloadSquareWave\.duty .* in \[0, 1\], got 1\.5"):
        D.PayloadSquareWave(mass=1.0, period=1.0, duty=1.5)
    w = D.PayloadSquareWave(mass=np.float64(1), period=2)  # stored back as plain floats
    assert type(w.mass) is float and type(w.period) is float


class _Record:
    def __init__(self, **fields):
        vars(self).update(fields)


@pytest.mark.parametrize(
    ("rule", "good", "bad", "message"),
    [
        ("> 0 | s", 1e-9, 0.0, r"r\.x must be a finite number > 0 s, got 0\.0"),
        ("<= 2.5 | –", -3, 2.6, r"must be a finite number <= 2\.5, got 2\.6"),
        ("in (1, 2) | –", 1.5, 2.0, r"must be a finite number in \(1, 2\), got 2\.0"),
        ("real | rad", -1e9, math.inf, r"must be a finite number rad, got inf"),
        (">= 0 or None | N m", None, -1, r"must be a finite number >= 0 N m, got -1"),
        ("integer >= 1 | –", 3, 0, r"r\.x must be an integer >= 1, got 0"),
        ("integer | –", 3, 3.0, r"must be an integer, got 3\.0"),
        (">= 0 | –", 0, True, r"must be a finite number >= 0, got True"),
    ],
)
def test_check_fields_rules(rule, good, bad, message):
    from deltarobot._validate import check_fields

    check_fields(_Record(x=good), f"x | {rule}", label="r.{field}")
    with pytest.raises(KeyError, match=message):
        check_fields(_Record(x=bad), f"x | {rule}", label="r.{field}", error=KeyError)


def test_check_fields_rejects_an_unreadable_table():
    from deltarobot._validate import check_fields

    for table, message in [
        ("x | >= 0", r"'x \| >= 0' should have 3 cells"),
        ("x | positive | –", r"x: cannot read the rule 'positive'"),
        ("x | integer > 0 | –", r"x: write integer bounds with >= or <="),
        ("x | integer >= 0 | s", r"x: an integer takes no unit"),
    ]:
        with pytest.raises(ValueError, match=message):
            check_fields(_Record(x=1), table)


def test_checked_runs_before_the_class_own_post_init():
    from dataclasses import dataclass

    from deltarobot._validate import checked

    seen = []

    @dataclass(frozen=True)
    @checked("x | >= 1 | m", store=True)
    class Rec:
        x: float

        def __post_init__(self):
            seen.append(self.x)

    assert type(Rec(np.float64(2.0)).x) is float and seen == [2.0]
    with pytest.raises(ValueError, match=r"Rec\.x must be a finite number >= 1 m, got 0"):
        Rec(0)
    assert seen == [2.0]
    with pytest.raises(ValueError, match=r"cannot read the rule 'big'"):
        checked("x | big | m")
