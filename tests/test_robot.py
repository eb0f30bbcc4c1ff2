"""DeltaRobot validation and the presets' documented numbers.

Expected values are the sources' own numbers (thesis Table 5.1 and appendix D, the
Clavel and Autonox figures quoted in the preset docstrings), converted here by hand.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import deltarobot as dr
from deltarobot import presets

IN = 0.0254


def test_thesis_preset_is_table_5_1_in_si():
    r = presets.thesis()
    assert r.name == "thesis"
    assert r.f == pytest.approx(0.69342, abs=1e-12)  # 27.30 in
    assert r.e == pytest.approx(0.197866, abs=1e-12)  # 7.79 in
    assert r.rf == pytest.approx(0.3683, abs=1e-12)  # 14.50 in
    assert r.re == pytest.approx(0.680466, abs=1e-12)  # 26.79 in
    assert (r.m_arm, r.m_rod, r.m_platform, r.gravity) == (0.09, 0.12, 0.05, 9.81)
    # appendix D: Im = 15 kg in^2, cd = 1 kg in^2 / s
    assert r.motor_inertia == pytest.approx(9.6774e-3, rel=1e-4)
    assert r.damping == pytest.approx(6.4516e-4, rel=1e-4)
    # appendix D: IA = Im + (ma/3 + mb) a^2 with a = 14.5 in, all in kg in^2
    ia_kg_in2 = 15 + (0.09 / 3 + 0.12) * 14.5**2
    assert r.arm_inertia == pytest.approx(ia_kg_in2 * IN**2, rel=1e-12)
    # eq. (3.1)-(3.2): |OF_i| = f/2 tan 30, |EE_i| = e/2 tan 30
    np.testing.assert_allclose(
        r.geometry(),
        [27.30 * IN / 2 * math.tan(math.pi / 6), 7.79 * IN / 2 * math.tan(math.pi / 6), r.rf, r.re],
        rtol=1e-14,
    )
    assert r.moving_mass == pytest.approx(3 * 0.12 + 0.05)


def test_clavel_preset():
    r = presets.clavel1991()
    assert (r.rf, r.re) == (0.2, 0.4)
    assert r.base_radius - r.platform_radius == pytest.approx(0.63 * 0.2, abs=1e-12)
    assert r.platform_radius == pytest.approx(0.05, abs=1e-12)
    assert (r.m_arm, r.m_elbow, r.m_platform) == (0.1, 0.018, 0.1)
    assert 2 * r.m_rod == pytest.approx(0.045)


def test_autonox_preset():
    r = presets.autonox_rl5_1450()
    assert r.base_radius == pytest.approx(0.330, abs=1e-12)
    assert r.platform_radius == pytest.approx(0.125, abs=1e-12)
    assert (r.rf, r.re) == (0.420, 1.055)
    assert (r.m_arm, r.m_rod, r.m_platform) == (3.696, 0.525, 2.916)
    assert r.motor_inertia == pytest.approx(5e-5 * 55**2)


@pytest.mark.parametrize("name", presets.NAMES)
def test_presets_build_and_home_is_a_central_reachable_pose(name):
    r = presets.get(name)
    assert isinstance(r, dr.DeltaRobot) and r.name == name
    assert presets.get(name) == r  # fresh but equal
    home = r.home_position()
    assert home[0] == 0 and home[1] == 0 and home[2] < 0
    theta = dr.inverse_kinematics(r, home)
    assert np.ptp(theta) < 1e-12  # symmetric pose
    assert np.all((theta > r.theta_min) & (theta < r.theta_max))
    np.testing.assert_allclose(dr.forward_kinematics(r, theta), home, atol=1e-12)
    # mid height of the symmetric poses over the joint range
    sym = np.linspace(r.theta_min, r.theta_max, 2001)
    z = []
    for t in sym:
        try:
            z.append(dr.forward_kinematics(r, [t, t, t])[2])
        except dr.UnreachableError:
            pass
    assert home[2] == pytest.approx(0.5 * (min(z) + max(z)), abs=1e-3 * r.re)


def test_unknown_preset_lists_the_names():
    with pytest.raises(ValueError, match="unknown robot preset 'nope'; choose one of thesis"):
        presets.get("nope")


BASE = dict(f=0.6, e=0.2, rf=0.3, re=0.7, m_arm=0.1, m_rod=0.05, m_platform=0.1)


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("f", 0.0, r"DeltaRobot\.f must be a finite length > 0 m, got 0\.0"),
        ("e", -0.1, r"DeltaRobot\.e must be a finite length > 0 m, got -0\.1"),
        ("rf", math.inf, r"DeltaRobot\.rf must be a finite length > 0 m, got inf"),
        ("re", math.nan, r"DeltaRobot\.re must be a finite length > 0 m, got nan"),
        ("m_arm", -1.0, r"DeltaRobot\.m_arm must be finite and >= 0, got -1\.0"),
        ("m_rod", -0.01, r"DeltaRobot\.m_rod must be finite and >= 0"),
        ("m_platform", -2.0, r"DeltaRobot\.m_platform must be finite and >= 0, got -2\.0"),
        ("motor_inertia", -1e-3, r"DeltaRobot\.motor_inertia"),
        ("damping", -1.0, r"DeltaRobot\.damping"),
        ("gravity", -9.81, r"DeltaRobot\.gravity must be finite and >= 0"),
        ("rod_spacing", 0.0, r"DeltaRobot\.rod_spacing must be > 0 m, got 0\.0"),
        ("theta_min", 2.0, r"theta_min=2\.0"),
        ("theta_max", 4.0, r"theta_max=4\.0"),
        ("torque_limit", 0.0, r"DeltaRobot\.torque_limit must be > 0 N m, got 0\.0"),
        ("f", "1", r"DeltaRobot\.f must be a real number, got '1'"),
        ("rf", True, r"DeltaRobot\.rf must be a real number, got True"),
        ("name", 3, r"DeltaRobot\.name must be a string"),
    ],
)
def test_validation_names_field_and_value(field, value, message):
    with pytest.raises(ValueError, match=message):
        dr.DeltaRobot(**(BASE | {field: value}))


def test_unassemblable_geometry_is_rejected():
    # forearm shorter than the elbows' closest approach to the axis: nothing closes
    with pytest.raises(ValueError, match=r"cannot be assembled: forearm re=0\.05 m"):
        dr.DeltaRobot(**(BASE | {"re": 0.05}))
    # the same forearm closes the loops once the arm may swing over the axis
    ok = dr.DeltaRobot(**(BASE | {"re": 0.05, "theta_min": -math.pi, "theta_max": math.pi}))
    # centres on a circle of radius 0.02 m < re about the axis
    t = math.acos((0.02 - (ok.base_radius - ok.platform_radius)) / ok.rf)
    p = dr.forward_kinematics(ok, [t, t, t])
    assert p[2] == pytest.approx(-ok.rf * math.sin(t) - math.sqrt(0.05**2 - 0.02**2))


def test_needs_some_inertia():
    with pytest.raises(ValueError, match="mass matrix would be singular"):
        dr.DeltaRobot(**(BASE | {"m_arm": 0.0, "m_rod": 0.0}))


def test_numbers_are_stored_as_floats_and_replace_revalidates():
    r = dr.DeltaRobot(**(BASE | {"f": np.float32(0.6), "rf": np.int64(1), "m_arm": 1}))
    assert type(r.f) is float and type(r.rf) is float and type(r.m_arm) is float
    assert r.rf == 1.0 and r.f == pytest.approx(0.6, rel=1e-7)
    assert r.rod_spacing == pytest.approx(0.1 * r.re)
    with pytest.raises(ValueError, match=r"DeltaRobot\.re"):
        r.replace(re=-1.0)
    wider = r.replace(theta_max=2.0)
    assert wider.theta_max == 2.0 and wider.f == r.f
    with pytest.raises(AttributeError):
        r.f = 1.0  # type: ignore[misc]
