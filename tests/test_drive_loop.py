"""The drive chain in the closed loop, against independent derivations (docs/drive.md)."""

import dataclasses

import numpy as np
import pytest
import scipy.linalg

import deltarobot as dr
from deltarobot.dynamics.rigid import RigidModel
from deltarobot.scenarios import PlantKind
from deltarobot.studies.batch import Job, run_jobs

DRIVE = dr.load_scenario("thesis-circle-drive")


def short(scenario, duration=2.5, **changes):
    return dataclasses.replace(scenario, duration=duration, **changes)


def test_the_ideal_drive_is_todays_torque_mode():
    digital = short(dr.load_scenario("thesis-circle-digital"))
    a = dr.simulate(digital)
    b = dr.simulate(dataclasses.replace(digital, drive=dr.Drive()))
    for name in ("q", "dq", "tau", "s", "p", "z"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert b.current is None and b.metrics.peak_current_A is None


@pytest.fixture(scope="module")
def drive_run():
    return dr.simulate(short(DRIVE))


def test_the_electrical_power_balance(drive_run):
    """∫ u i = ∫ R i² + ∫ k_t N ω i + Δ(L i² / 2), on thesis-circle-drive."""
    m = drive_run.metrics
    balance = m.copper_loss_J + m.shaft_work_J + m.magnetic_energy_change_J
    assert m.electrical_energy_J > 10.0
    assert m.electrical_energy_J == pytest.approx(balance, rel=1e-3)


def test_the_logged_series_stay_within_the_drive_limits():
    """Also with a bus that limits the current loop (12 V)."""
    for drive in (DRIVE.drive, DRIVE.drive.replace(voltage=12.0)):
        res = dr.simulate(short(DRIVE, drive=drive))
        assert np.abs(res.current).max() <= drive.peak_current * (1 + 1e-12)
        assert np.abs(res.voltage).max() <= drive.voltage * (1 + 1e-12)
        assert max(res.metrics.peak_current_A) <= drive.peak_current * (1 + 1e-12)
    assert np.abs(res.voltage).max() == pytest.approx(12.0)  # the 12 V bus does limit it


@pytest.mark.parametrize("stiffness", [1e6, 1e7])
def test_a_stiff_fast_drive_converges_to_torque_mode(stiffness):
    """Stiffness → ∞, backlash → 0, bandwidth → ∞ with an exact motor sensor: the loop
    becomes torque mode on a link with the rotor's reflected inertia."""
    base = short(
        dr.load_scenario("thesis-circle-digital"), mismatch=dr.ModelMismatch()
    ).with_controller("anftsmc", switching={"kind": "tanh", "parameter": 0.02})
    precise = dr.drive_preset("maxon-re40-precision")
    reflected = precise.reflected_inertia
    drive = precise.replace(
        stiffness=stiffness,
        gear_damping=0.4 * np.sqrt(stiffness * reflected),
        backlash=0.0,
        current_bandwidth=1e5,
        encoder_counts=0,
        velocity_filter=0.0,
        efficiency=1.0,
        backdrive_efficiency=1.0,
        motor_coulomb=0.0,
        motor_viscous=0.0,
        peak_current=1e3,
        continuous_current=1e3,
        voltage=1e5,
    )
    with_drive = dr.simulate(dataclasses.replace(base, drive=drive))
    scale = 1.0 + reflected / base.robot.motor_inertia  # the plant's link: the rotor in it
    torque_mode = dr.simulate(
        dataclasses.replace(base, mismatch=dr.ModelMismatch(inertia_scale=scale))
    )
    gap = np.abs(with_drive.q - torque_mode.q).max()
    assert gap < {1e6: 1e-4, 1e7: 2e-5}[stiffness]


def test_the_gear_mode_rings_at_the_two_mass_frequency():
    """An undamped gear excited at a fixed pose rings at the linear two-mass model's
    frequency (eigenvalues of [M(q) 0; 0 J_m' I] against the gear stiffness), close to
    √(k (1/J_m' + 1/J_l)) / 2π per joint."""
    drive = dr.drive_preset("maxon-re40-precision").replace(
        gear_damping=0.0, backlash=0.0, efficiency=1.0, backdrive_efficiency=1.0,
        motor_coulomb=0.0, motor_viscous=0.0, current_bandwidth=1e4, encoder_counts=0,
    )  # fmt: skip
    # a PD with zero gains holds the model's gravity guess: the gap to the plant's gravity
    # is a torque step at t = 0 that sets the gear ringing; the platform hardly moves
    sc = dataclasses.replace(
        DRIVE, duration=1.0, drive=drive, disturbance=None, mismatch=dr.ModelMismatch(),
        sensor=dr.scenarios.Sensor(), dt=2.5e-4, control_period=1e-3,
    ).with_controller("pd", kp=0.0, kd=0.0)  # fmt: skip
    res = dr.simulate(sc)
    deflection = res.motor_angle[:, 0] - res.q[:, 0]
    spectrum = np.abs(np.fft.rfft((deflection - deflection.mean()) * np.hanning(deflection.size)))
    freqs = np.fft.rfftfreq(deflection.size, d=sc.dt)
    band = freqs > 20.0  # above the slow drift of the unheld platform
    peak = freqs[band][np.argmax(spectrum[band])]
    q0 = res.q.mean(axis=0)
    m, _, _ = RigidModel(sc.robot).terms(q0, np.zeros(3))
    k, jm = drive.stiffness, drive.reflected_inertia
    stiff = k * np.block([[np.eye(3), -np.eye(3)], [-np.eye(3), np.eye(3)]])
    mass = scipy.linalg.block_diag(m, jm * np.eye(3))
    modes = np.sqrt(np.clip(scipy.linalg.eigh(stiff, mass, eigvals_only=True), 0, None)) / (
        2 * np.pi
    )
    elastic = modes[modes > 1.0]
    assert np.min(np.abs(elastic - peak)) < 2.0  # Hz: the FFT bin is 1 Hz
    link = 1.0 / np.linalg.inv(m)[0, 0]
    assert peak == pytest.approx(drive.gear_frequency(link), rel=0.1)


def test_the_motor_crosses_the_backlash_at_each_torque_reversal():
    """With the catalogue gear (about 1° of play) the motor angle leaves the link by more
    than the play where the gear torque reverses, and at every joint by no more than the
    play plus the wind-up of the largest gear torque."""
    drive = dr.drive_preset("maxon-re40-gp42c")
    res = dr.simulate(short(DRIVE, drive=drive))
    deflection = res.motor_angle - res.q
    span = deflection.max(axis=0) - deflection.min(axis=0)
    assert span.max() > drive.backlash  # a joint whose gear torque reverses crosses the play
    wind_up = 2 * drive.stall_torque / drive.stiffness
    assert (span < drive.backlash + wind_up).all()


def test_the_batch_engine_runs_the_drive_as_simulate_does():
    sc = short(DRIVE)
    other = dataclasses.replace(sc, drive=sc.drive.replace(backlash=2 * sc.drive.backlash))
    outcomes = run_jobs([Job(0, sc), Job(1, other)])
    for outcome, scenario in zip(outcomes, (sc, other), strict=True):
        assert outcome.ok, outcome.reason
        expected = dr.simulate(scenario).metrics
        np.testing.assert_allclose(
            outcome.metrics.rms_joint_error_rad, expected.rms_joint_error_rad, rtol=1e-9
        )


def test_the_generic_path_runs_the_drive_as_the_compiled_one():
    """A Python controller on the drive: the same drive kernels around it, the same run
    (smooth switching, so that rounding does not flip the sign of a switching term)."""
    from tests.test_simulator import PythonController

    sc = short(DRIVE, duration=1.0).with_controller(
        "anftsmc", switching={"kind": "tanh", "parameter": 0.02}
    )
    fast = dr.simulate(sc)
    slow = dr.simulate(dataclasses.replace(sc, controller=PythonController(sc.controller)))
    np.testing.assert_allclose(slow.q, fast.q, atol=1e-10)
    np.testing.assert_allclose(slow.current, fast.current, atol=1e-7)
    np.testing.assert_allclose(slow.voltage, fast.voltage, atol=1e-6)
    assert slow.info["drive"]["electrical_J"] == pytest.approx(fast.info["drive"]["electrical_J"])


def test_the_mujoco_plant_with_the_drive_agrees_with_the_rigid_plant():
    """The same drive beside MuJoCo (its gear torque applied to the hinges) and in the
    rigid loop at the same step: the currents and energies agree closely, the tracking
    (a chattering loop, so not sample by sample) within a quarter."""
    pytest.importorskip("mujoco")
    sc = short(DRIVE, duration=3.0, drive=dr.drive_preset("maxon-re40-gp42c"))
    sc = sc.with_controller("csmc")
    rigid = dr.simulate(dataclasses.replace(sc, dt=2.5e-4)).metrics
    mujoco = dr.simulate(dataclasses.replace(sc, plant=PlantKind.MUJOCO)).metrics
    np.testing.assert_allclose(mujoco.rms_current_A, rigid.rms_current_A, rtol=0.02)
    assert mujoco.electrical_energy_J == pytest.approx(rigid.electrical_energy_J, rel=0.03)
    np.testing.assert_allclose(mujoco.rms_joint_error_rad, rigid.rms_joint_error_rad, rtol=0.25)
    balance = mujoco.copper_loss_J + mujoco.shaft_work_J + mujoco.magnetic_energy_change_J
    assert mujoco.electrical_energy_J == pytest.approx(balance, rel=1e-3)


def test_a_drive_run_folder_reads_back(tmp_path, drive_run):
    drive_run.save(tmp_path / "run")
    again = dr.load_run(tmp_path / "run")
    for name in ("current", "voltage", "motor_angle", "q", "tau"):
        np.testing.assert_array_equal(getattr(again, name), getattr(drive_run, name))
    assert again.metrics.electrical_energy_J == drive_run.metrics.electrical_energy_J


def test_the_backlash_hysteresis_is_as_wide_as_the_play():
    """A link with a viscous load behind the gear, its motor swung slowly to and fro: where
    the motor angle passes zero, the link angle going up and coming down differ by the play
    plus the wind-up of the load torque at each flank, ``b + 2 c v / k`` (integrated
    independently with SciPy around the gear kernel)."""
    from scipy.integrate import solve_ivp

    from deltarobot.drive import _kernels as K

    drive = dr.drive_preset("maxon-re40-gp42c").replace(gear_damping=0.5)
    d = drive.params()
    link_inertia, load_damping = 0.01, 2.0  # overdamped: the link stops in the play
    amplitude, freq = 0.05, 0.5  # rad, Hz: slow against the gear's mode

    def motor(t):
        w = 2 * np.pi * freq
        return amplitude * np.sin(w * t), amplitude * w * np.cos(w * t)

    def rhs(t, y):
        qm, wm = motor(t)
        tau = K.gear_torque(d, y[0], y[1], qm, wm)
        return [y[1], (tau - load_damping * y[1]) / link_inertia]

    t = np.linspace(0.0, 4.0 / freq, 40001)
    sol = solve_ivp(rhs, (t[0], t[-1]), [0.0, 0.0], t_eval=t, max_step=1e-4, rtol=1e-9)
    q = sol.y[0]
    qm = motor(t)[0]
    rising, falling = np.cos(2 * np.pi * freq * t) > 0, np.cos(2 * np.pi * freq * t) < 0
    late = t > 2.0 / freq  # after the first turns
    crossing = np.abs(qm) < 2e-4
    up = q[late & crossing & rising].mean()
    down = q[late & crossing & falling].mean()
    speed = amplitude * 2 * np.pi * freq  # the motor's rate where its angle passes zero
    wind_up = load_damping * speed / drive.stiffness
    assert down - up == pytest.approx(drive.backlash + 2 * wind_up, rel=0.01)
    assert 2 * wind_up < 0.1 * drive.backlash  # so the width is the play's
