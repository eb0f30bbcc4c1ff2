"""The drive model: the Drive record, its presets against hand computations, the [drive]
scenario section, and the drive kernels against their analytic forms."""

import dataclasses
import math
import tomllib

import numpy as np
import pytest

import deltarobot as dr
from deltarobot.drive import _kernels as K
from deltarobot.drive import presets as P
from deltarobot.drive.model import PARAMETER_NAMES, Drive
from deltarobot.dynamics.actuators import MAXON_GP42C_203120, MAXON_RE40_148877
from deltarobot.errors import ScenarioError
from deltarobot.scenarios import (
    ControlMode,
    Sensor,
    apply_overrides,
    load_scenario,
    load_with_overrides,
    read_scenario_dict,
    scenario_from_dict,
)
from deltarobot.units import ARCMIN, DEGREE

TWO_PI = 2.0 * math.pi


def precision(**changes):
    return dr.drive_preset("maxon-re40-precision").replace(**changes)


# --- the record ------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("ratio", 0.0, r"drive\.ratio must be a finite number > 0, got 0\.0"),
        ("efficiency", 0.0, r"drive\.efficiency must be a finite number in \(0, 1\], got 0\.0"),
        ("backdrive_efficiency", 1.5, r"drive\.backdrive_efficiency must be .* in \(0, 1\]"),
        ("backlash", -1e-3, r"drive\.backlash must be a finite number >= 0 rad, got -0\.001"),
        ("stiffness", math.inf, r"drive\.stiffness must be a finite number > 0 N m/rad, got inf"),
        ("gear_damping", -1.0, r"drive\.gear_damping must be a finite number >= 0 N m s/rad"),
        ("resistance", 0.0, r"drive\.resistance must be a finite number > 0 ohm"),
        ("inductance", -1.0, r"drive\.inductance must be a finite number > 0 H"),
        ("torque_constant", 0.0, r"drive\.torque_constant must be a finite number > 0 N m/A"),
        ("back_emf_constant", 0.0, r"drive\.back_emf_constant must be .* > 0 V s/rad"),
        ("rotor_inertia", 0.0, r"drive\.rotor_inertia must be a finite number > 0 kg m\^2"),
        ("motor_viscous", -1.0, r"drive\.motor_viscous must be a finite number >= 0"),
        ("motor_coulomb", math.nan, r"drive\.motor_coulomb must be a finite number >= 0 N m"),
        ("voltage", 0.0, r"drive\.voltage must be a finite number > 0 V, got 0\.0"),
        ("peak_current", -1.0, r"drive\.peak_current must be a finite number > 0 A"),
        ("continuous_current", 0.0, r"drive\.continuous_current must be a finite number > 0 A"),
        ("current_bandwidth", 0.0, r"drive\.current_bandwidth must be a finite number > 0 Hz"),
        ("encoder_counts", -1, r"drive\.encoder_counts must be an integer >= 0, got -1"),
        ("encoder_counts", 4096.0, r"drive\.encoder_counts must be an integer >= 0, got 4096\.0"),
        ("velocity_filter", -1.0, r"drive\.velocity_filter must be a finite number >= 0 Hz"),
        ("ratio", True, r"drive\.ratio must be a finite number > 0, got True"),
        ("voltage", "48", r"drive\.voltage must be a finite number > 0 V, got '48'"),
    ],
)
def test_each_bound_names_the_field_the_bound_and_the_value(field, value, message):
    with pytest.raises(ValueError, match=message):
        precision(**{field: value})


def test_cross_checks_and_the_ideal_drive_taking_no_parameters():
    with pytest.raises(ValueError, match=r"continuous_current must be <= drive\.peak_current"):
        precision(continuous_current=20.0)
    with pytest.raises(ValueError, match=r"'ideal' is torque mode .* got backlash, stiffness"):
        Drive(backlash=1e-3, stiffness=1e4)
    with pytest.raises(ValueError, match=r"drive\.preset must be a non-empty name"):
        precision(preset="")
    assert Drive() == dr.drive_preset("ideal") and Drive().ideal
    assert not precision().ideal
    # a drive of your own is any other label with every field
    own = Drive(preset="custom", **precision().parameters())
    assert not own.ideal and own.parameters() == precision().parameters()


def test_fields_are_stored_as_plain_numbers():
    d = precision(ratio=np.float64(40), encoder_counts=np.int64(1024), backlash=0)
    assert type(d.ratio) is float and type(d.backlash) is float
    assert type(d.encoder_counts) is int and d.encoder_counts == 1024


def test_params_follow_the_drive_layout():
    assert PARAMETER_NAMES == K.DRIVE.names[1:] and K.DRIVE.names[0] == "active"
    for name in dr.DRIVE_NAMES:
        d = dr.drive_preset(name)
        v = d.params()
        assert v.shape == (K.N_DRIVE,) and v.dtype == np.float64
        if d.ideal:
            np.testing.assert_array_equal(v, np.zeros(K.N_DRIVE))
        else:
            assert K.DRIVE.unpack(v) == {"active": 1.0, **d.parameters()}
            assert v[K.D_BACKLASH] == d.backlash and v[K.D_ENCODER_COUNTS] == d.encoder_counts


# --- presets and their derived values ----------------------------------------------------


def test_preset_names_and_unknown_preset():
    assert dr.DRIVE_NAMES == (
        "ideal",
        "maxon-re40-gp42c",
        "maxon-re40-precision",
        "am8063-planetary",
    )
    for name in dr.DRIVE_NAMES:
        assert dr.drive_preset(name).preset == name
        assert dr.drive_preset(name) == dr.drive_preset(name)  # fresh and equal
    with pytest.raises(ValueError, match=r"unknown drive preset 'x'; choose one of ideal, "):
        dr.drive_preset("x")


def test_ideal_derived_values_are_the_torque_mode_limits():
    d = Drive()
    assert (d.reflected_inertia, d.encoder_quantum, d.current_time_constant) == (0.0, 0.0, 0.0)
    assert d.stall_torque == d.no_load_speed == d.gear_frequency(0.04) == math.inf


@pytest.mark.parametrize("name", ["maxon-re40-gp42c", "maxon-re40-precision"])
def test_maxon_presets_use_the_catalogue_values(name):
    d = dr.drive_preset(name)
    m, g = MAXON_RE40_148877, MAXON_GP42C_203120
    assert d.ratio == g["ratio"] == 343 / 8
    assert (d.resistance, d.inductance, d.torque_constant) == (1.13, 0.33e-3, 60.3e-3)
    # k_e = k_t: the speed constant 158 rpm/V is the same constant within its rounding
    assert d.back_emf_constant == d.torque_constant
    assert d.back_emf_constant == pytest.approx(1.0 / m["speed_constant"], rel=2.5e-3)
    assert d.rotor_inertia == pytest.approx(152e-7, rel=1e-12)  # rotor 137 + input 15 g cm²
    assert d.voltage == m["nominal_voltage"] == 48.0
    assert (d.peak_current, d.encoder_counts, d.current_bandwidth) == (15.0, 4096, 1500.0)
    assert d.motor_coulomb == pytest.approx(60.3e-3 * 68.6e-3, rel=1e-12)
    # thermal rating from Rth1 + Rth2 = 6.58 K/W and R(155 °C) = 1.13 (1 + 0.0039 * 130)
    assert d.continuous_current == pytest.approx(math.sqrt(130 / (6.58 * 1.13 * 1.507)), 1e-12)
    assert 3.3 < d.continuous_current < 3.5 < 15.0
    # hand computations of the derived values
    assert d.reflected_inertia == pytest.approx(152e-7 * 42.875**2, rel=1e-12)  # 0.02794
    assert d.reflected_inertia == pytest.approx(0.0279416375, rel=1e-12)
    assert d.stall_torque == pytest.approx(42.875 * 0.0603 * 15.0 * d.efficiency, rel=1e-14)
    assert d.encoder_quantum == pytest.approx(TWO_PI / (4096 * 42.875), rel=1e-14)
    assert d.encoder_quantum == pytest.approx(3.5778e-5, rel=1e-4)  # 0.123 arcmin
    assert d.no_load_speed == pytest.approx(48.0 / (0.0603 * 42.875), rel=1e-12)
    assert d.current_time_constant == pytest.approx(1.0 / (TWO_PI * 1500.0), rel=1e-15)
    assert d.electrical_time_constant == pytest.approx(0.33e-3 / 1.13, rel=1e-15)


def test_the_two_maxon_gears():
    cat, prec = dr.drive_preset("maxon-re40-gp42c"), dr.drive_preset("maxon-re40-precision")
    assert (cat.backlash, cat.efficiency, cat.stiffness) == (1.0 * DEGREE, 0.72, 3000.0)
    assert (prec.backlash, prec.efficiency, prec.stiffness) == (3.0 * ARCMIN, 0.94, 1e4)
    assert cat.backlash == pytest.approx(math.pi / 180.0, rel=1e-15)
    assert prec.backlash == pytest.approx(math.pi / 3600.0, rel=1e-15)
    assert cat.backdrive_efficiency == pytest.approx(2.0 - 1.0 / 0.72, rel=1e-15)  # 0.611
    assert prec.stall_torque == pytest.approx(36.4536, rel=1e-5)
    assert cat.stall_torque == pytest.approx(27.9219, rel=1e-5)
    # the scenarios' 10 N m limit takes 3.87 A: within the peak, above the thermal rating
    assert cat.continuous_current < 10.0 / (42.875 * 0.0603) < cat.peak_current


def test_industrial_preset():
    d = dr.drive_preset("am8063-planetary")
    assert (d.ratio, d.torque_constant, d.back_emf_constant) == (10.0, 3.33, 3.33)
    assert d.peak_current * d.torque_constant == pytest.approx(111.0, rel=1e-15)
    assert d.continuous_current * d.torque_constant == pytest.approx(29.0, rel=1e-15)
    assert d.stall_torque == pytest.approx(10 * 111.0 * 0.97, rel=1e-14)
    assert d.continuous_torque == pytest.approx(10 * 29.0 * 0.97, rel=1e-14)
    assert d.encoder_counts == 2**20
    assert d.encoder_quantum == pytest.approx(TWO_PI / (2**20 * 10), rel=1e-14)
    assert d.reflected_inertia == pytest.approx(0.33, rel=1e-14)
    assert d.stiffness == pytest.approx(50.0 / ARCMIN, rel=1e-15)
    # the back-EMF at the rated 1,500 rpm stays within the 565 V bus
    assert d.voltage == pytest.approx(400 * math.sqrt(2), rel=1e-15)
    assert 3.33 * 1500 * TWO_PI / 60 < d.voltage
    assert d.no_load_speed > 1500 * TWO_PI / 60 / 10


@pytest.mark.parametrize(
    ("robot", "inertia"),
    [("thesis", P.THESIS_LINK_INERTIA), ("autonox-rl5-1450", P.RL5_LINK_INERTIA)],
)
def test_link_inertias_of_the_presets_are_the_robots(robot, inertia):
    r = dr.presets.get(robot)
    m = dr.RigidModel(r).mass_matrix(np.zeros(3))
    assert m[0, 0] - r.motor_inertia == pytest.approx(inertia, rel=2e-5)


@pytest.mark.parametrize(
    ("name", "link"),
    [
        ("maxon-re40-gp42c", P.THESIS_LINK_INERTIA),
        ("maxon-re40-precision", P.THESIS_LINK_INERTIA),
        ("am8063-planetary", P.RL5_LINK_INERTIA),
    ],
)
def test_gear_frequency_and_damping_by_hand(name, link):
    d = dr.drive_preset(name)
    jm = d.rotor_inertia * d.ratio**2
    assert d.gear_frequency(link) == pytest.approx(
        math.sqrt(d.stiffness * (1 / jm + 1 / link)) / TWO_PI, rel=1e-14
    )
    assert d.damping_ratio(link) == pytest.approx(P.GEAR_DAMPING_RATIO, rel=1e-12)
    assert 50.0 < d.gear_frequency(link) < 200.0  # well below a 1 kHz loop's Nyquist
    with pytest.raises(ValueError, match=r"link_inertia must be a finite number > 0"):
        d.gear_frequency(0.0)
    # sqrt(1e4 (1/0.0279416 + 1/0.036385)) / 2 pi = 126.6 Hz
    assert precision().gear_frequency(0.036385) == pytest.approx(126.598, rel=1e-5)


# --- the [drive] section ------------------------------------------------------------------


def test_builtin_thesis_circle_drive():
    sc = load_scenario("thesis-circle-drive")
    assert sc.drive == dr.drive_preset("maxon-re40-precision")
    assert sc.mode is ControlMode.SAMPLED and sc.control_period == 1e-3
    assert sc.timing.delay_cycles == 1 and sc.sensor.delay == 1e-3
    assert sc.mismatch.payload == 0.3 and sc.torque_limit == 10.0
    assert sc.controller_name == "anftsmc" and sc.plant is dr.scenarios.PlantKind.RIGID
    assert sc.sensor.counts_per_rev == 0  # the encoder is the drive's, on the motor shaft


def test_ideal_is_the_default_and_is_not_written():
    sc = load_scenario("thesis-circle")
    assert sc.drive == Drive() and sc.drive.ideal
    assert "drive" not in sc.to_dict()
    assert scenario_from_dict({"drive": {"preset": "ideal"}}).drive == Drive()


def test_toml_round_trip_gives_an_equal_drive():
    sc, _ = load_with_overrides(
        "thesis-circle-drive", items=["drive.backlash=0.002", "drive.encoder_counts=1024"]
    )
    again = scenario_from_dict(tomllib.loads(sc.to_toml()), "round trip")
    assert again.drive == sc.drive and again.drive.backlash == 0.002
    assert again.drive.encoder_counts == 1024 and again.drive.preset == "maxon-re40-precision"
    own = dataclasses.replace(sc, drive=Drive(preset="my-gear", **precision().parameters()))
    assert scenario_from_dict(tomllib.loads(own.to_toml())).drive == own.drive


def test_set_drive_keys_through_the_overrides():
    data, _ = read_scenario_dict("thesis-circle-digital")
    changed = apply_overrides(
        data, ["drive.preset=maxon-re40-gp42c", "drive.stiffness=5e3", "drive.velocity_filter=0"]
    )
    d = scenario_from_dict(changed).drive
    assert d == dr.drive_preset("maxon-re40-gp42c").replace(stiffness=5e3, velocity_filter=0.0)
    sc, _ = load_with_overrides("thesis-circle-drive", items=["drive.backlash=0.001"])
    assert sc.drive == precision(backlash=0.001)


@pytest.mark.parametrize(
    ("items", "message"),
    [
        (["drive.efficiency=2"], r"drive\.efficiency must be a finite number in \(0, 1\], got 2"),
        (["drive.wheel=1"], r"unknown key\(s\) \['wheel'\] in \[drive\]; allowed: \['back_emf"),
        (["drive.preset=maxon"], r"'maxon' is not a drive preset .* missing: ratio, efficiency"),
        (["drive.preset=ideal", "drive.backlash=0.001"], r"'ideal' is torque mode .* backlash"),
        (["drive.preset=1"], r"drive\.preset must be a name \(a string\), got 1"),
        (["controller.mode=continuous"], r"digital drive.* set controller\.mode = 'sampled'"),
    ],
)
def test_bad_drive_settings_name_the_key(items, message):
    with pytest.raises(ScenarioError, match=message):
        load_with_overrides("thesis-circle-drive", items=items)


def test_a_real_drive_needs_a_sampled_controller():
    with pytest.raises(ScenarioError, match=r"'maxon-re40-gp42c' is a digital drive"):
        scenario_from_dict({"drive": {"preset": "maxon-re40-gp42c"}}, "test")
    sc = load_scenario("thesis-circle-drive")
    with pytest.raises(ScenarioError, match=r"controller\.mode = 'sampled'"):
        dataclasses.replace(sc, mode=ControlMode.CONTINUOUS)
    with pytest.raises(ScenarioError, match=r"drive must be a deltarobot\.Drive"):
        dataclasses.replace(sc, drive="maxon-re40-gp42c")
    ideal = dataclasses.replace(sc, mode=ControlMode.CONTINUOUS, drive=Drive(), sensor=Sensor())
    assert ideal.drive.ideal


# --- the kernels against their analytic forms ----------------------------------------------


def _steps(d, i0, i_cmd, wm, h, n):
    i, us = i0, []
    for _ in range(n):
        i, _, u = K.current_step(d, i, i_cmd, wm, h)
        us.append(u)
    return i, np.array(us)


def test_current_step_is_the_exact_first_order_response():
    d = precision().params()
    wc = TWO_PI * 1500.0
    i0, i_cmd, wm, t = 0.5, 2.0, 0.5, 1e-3
    exact = i_cmd + (i0 - i_cmd) * math.exp(-wc * t)
    one, di0, u0 = K.current_step(d, i0, i_cmd, wm, t)
    many, us = _steps(d, i0, i_cmd, wm, t / 1000, 1000)
    assert abs(one - exact) < 1e-12 and abs(many - exact) < 1e-12
    assert np.abs(us).max() < 48.0  # never saturated
    assert di0 == pytest.approx(wc * (i_cmd - i0), rel=1e-15)
    assert u0 == pytest.approx(1.13 * i0 + 0.33e-3 * di0 + 0.0603 * 42.875 * wm, rel=1e-15)
    assert u0 == K.voltage_needed(d, i0, di0, wm)


@pytest.mark.parametrize(
    ("i0", "i_cmd", "wm", "t"),
    [
        (0.0, 15.0, 18.0, 5e-3),  # near the no-load speed: the command is out of reach
        (0.0, 15.0, 2.0, 1e-5),  # a step at the peak current, before the loop can take over
        (0.0, -15.0, -18.0, 5e-3),  # the same, negative
    ],
)
def test_current_step_at_the_bus_voltage_is_the_exact_rl_response(i0, i_cmd, wm, t):
    d = precision().params()
    r, ell, emf = 1.13, 0.33e-3, 0.0603 * 42.875 * wm
    u = math.copysign(48.0, i_cmd)
    steady = (u - emf) / r
    exact = steady + (i0 - steady) * math.exp(-r * t / ell)
    one, di0, u0 = K.current_step(d, i0, i_cmd, wm, t)
    many, us = _steps(d, i0, i_cmd, wm, t / 1000, 1000)
    assert u0 == u and np.all(us == u)  # saturated at every small step
    assert abs(one - exact) < 1e-12 and abs(many - exact) < 1e-12
    assert di0 == pytest.approx((u - r * i0 - emf) / ell, rel=1e-15)


@pytest.mark.parametrize(
    ("i0", "i_cmd", "wm"),
    [
        (0.0, 15.0, 2.0),  # saturated for 15 µs, then the loop takes over: one step overshoots
        (20.0, 15.0, 13.0),  # unsaturated at first, then 48 V cannot hold 15 A at this speed
    ],
)
def test_current_step_across_the_saturation_boundary(i0, i_cmd, wm):
    """A step in which the bus voltage starts or stops limiting the loop is still exact."""
    d = precision().params()
    one, _, _ = K.current_step(d, i0, i_cmd, wm, 1e-3)
    many, _ = _steps(d, i0, i_cmd, wm, 1e-8, 100_000)
    assert one == pytest.approx(many, rel=1e-6)


def test_gear_torque_is_zero_in_the_play_and_linear_outside():
    d = precision(gear_damping=0.3).params()
    b, k, c = 3.0 * ARCMIN, 1e4, 0.3
    for delta in np.linspace(-0.499 * b, 0.499 * b, 11):
        assert K.gear_torque(d, 0.2, 1.0, 0.2 + delta, -3.0) == 0.0  # whatever the rates
    for delta in (0.6 * b, 2 * b, 0.01):
        assert K.gear_torque(d, 0.2, 0.0, 0.2 + delta, 0.0) == pytest.approx(
            k * (delta - b / 2), rel=1e-9
        )
        assert K.gear_torque(d, 0.2, 0.0, 0.2 - delta, 0.0) == pytest.approx(
            -k * (delta - b / 2), rel=1e-9
        )
        assert K.gear_torque(d, 0.0, 0.5, delta, 1.5) == pytest.approx(
            k * (delta - b / 2) + c * 1.0, rel=1e-12
        )


def test_backlash_hysteresis_width_is_the_play():
    d = precision(gear_damping=0.0).params()
    qm = np.linspace(-1e-3, 1e-3, 200_001)  # 1e-8 rad apart
    tau = np.array([K.gear_torque(d, 0.0, 0.0, x, 0.0) for x in qm])
    free = qm[tau == 0.0]
    assert free.max() - free.min() == pytest.approx(3.0 * ARCMIN, abs=2.1e-8)


def test_motor_acceleration_signs_and_efficiency_direction():
    drive = precision(motor_viscous=1e-5)
    d = drive.params()
    n, kt, jm = drive.ratio, drive.torque_constant, drive.rotor_inertia
    eta, eta_b = drive.efficiency, drive.backdrive_efficiency
    inertia = n * n * jm
    # a positive current accelerates the motor forward: k_t i / (N J_m) at rest, free
    assert K.motor_acceleration(d, 2.0, 0.0, 0.0) == pytest.approx(kt * 2.0 / (n * jm), 1e-14)
    assert K.motor_acceleration(d, -2.0, 0.0, 0.0) < 0.0
    # friction opposes the motion: viscous N² b_m ω, Coulomb N F_c tanh(ω / ω_s)
    w = 0.3
    fr = n * n * 1e-5 * w + n * drive.motor_coulomb * math.tanh(w / K.COULOMB_SMOOTHING)
    assert K.motor_acceleration(d, 0.0, w, 0.0) == pytest.approx(-fr / inertia, rel=1e-12)
    assert K.motor_acceleration(d, 0.0, -w, 0.0) == pytest.approx(fr / inertia, rel=1e-12)
    dn = precision(motor_coulomb=0.0).params()  # the gear alone below
    tau = 5.0
    # the motor drives the link (τ_g ω > 0): the gear takes τ_g / η from the motor
    for sign in (1.0, -1.0):
        got = K.motor_acceleration(dn, 0.0, sign * w, sign * tau)
        assert got == pytest.approx(-sign * tau / eta / inertia, rel=1e-12)
        # the link drives the motor back (τ_g ω < 0): the motor feels only τ_g η_b
        got = K.motor_acceleration(dn, 0.0, -sign * w, sign * tau)
        assert got == pytest.approx(-sign * tau * eta_b / inertia, rel=1e-12)
    # the gear never makes power: the motor's work on the mesh >= the work on the link
    for tau_g in (-5.0, 5.0):
        for wm in (-w, w):
            mesh = -K.motor_acceleration(dn, 0.0, wm, tau_g) * inertia
            assert mesh * wm - tau_g * wm >= 0.0
    # holding a torque at rest takes τ / (η N k_t) of current
    i_hold = tau / (eta * n * kt)
    assert K.motor_acceleration(dn, i_hold, 0.0, tau) == pytest.approx(0.0, abs=1e-9)


def test_current_command_is_the_torque_over_n_kt_within_the_peak():
    drive = precision()
    d = drive.params()
    gain = drive.ratio * drive.torque_constant
    assert K.current_command(d, 10.0) == pytest.approx(10.0 / gain, rel=1e-15)
    assert K.current_command(d, -10.0) == pytest.approx(-10.0 / gain, rel=1e-15)
    assert K.current_command(d, 1e3) == 15.0 and K.current_command(d, -1e3) == -15.0
