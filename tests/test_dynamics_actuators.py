"""DC motor with gearbox: steady states, time constants, the preset's data sheet."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import expm

import deltarobot as dr
from deltarobot.dynamics import MOTOR_NAMES, DCMotor, DriveMode, motor_preset
from deltarobot.dynamics.actuators import (
    MAXON_RE40_148877,
    motor_current_rate,
    motor_joint_torque,
)

MOTOR = DCMotor(
    resistance=2.0,
    inductance=5e-3,
    torque_constant=0.05,
    back_emf_constant=0.05,
    gear_ratio=20.0,
    rotor_inertia=2e-5,
    mode=DriveMode.VOLTAGE,
)


def _spin_up(motor: DCMotor, voltage: float, load_inertia: float, duration: float, dt: float):
    """RK4 of one joint driven only by its motor: J θ̈ = K_r K_m i, with the kernels."""
    p = motor.params()
    inertia = load_inertia + motor.reflected_inertia
    v = np.full(3, voltage)
    di = np.empty(3)
    tq = np.empty(3)

    def f(x):
        w, i = x[:3], x[3:]
        motor_current_rate(p, v, i, w, di)
        motor_joint_torque(p, v, i, tq)
        return np.concatenate([tq / inertia, di])

    x = np.zeros(6)
    for _ in range(round(duration / dt)):
        k1 = f(x)
        k2 = f(x + 0.5 * dt * k1)
        k3 = f(x + 0.5 * dt * k2)
        k4 = f(x + dt * k3)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x[:3], x[3:]


def test_locked_rotor_current_rises_to_v_over_r():
    p = MOTOR.params()
    v, w, di = np.full(3, 12.0), np.zeros(3), np.empty(3)
    i, dt = np.zeros(3), 1e-5
    tau_e = MOTOR.inductance / MOTOR.resistance
    for _ in range(round(tau_e / dt)):  # one electrical time constant, RK4 on di/dt
        k = []
        for a, b in ((0, 0), (0.5, 0), (0.5, 1), (1, 2)):
            motor_current_rate(p, v, i + a * dt * (k[b] if k else 0), w, di)
            k.append(di.copy())
        i = i + dt / 6 * (k[0] + 2 * k[1] + 2 * k[2] + k[3])
    np.testing.assert_allclose(i, 12.0 / 2.0 * (1 - math.exp(-1.0)), rtol=1e-8)
    np.testing.assert_allclose(MOTOR.current_rate(12.0, 12.0 / 2.0, np.zeros(3)), 0.0, atol=1e-12)


def test_no_load_speed_is_v_over_kb_kr():
    w, i = _spin_up(MOTOR, 12.0, load_inertia=0.0, duration=0.6, dt=2e-4)
    np.testing.assert_allclose(w, 12.0 / (0.05 * 20.0), rtol=1e-6)
    np.testing.assert_allclose(i, 0.0, atol=1e-5)


def test_spin_up_with_load_matches_the_exact_linear_solution():
    """Motor plus a joint-side load is linear in (ω, i): compare with its matrix exponential."""
    load, volts, t_end = 0.01, 12.0, 0.02
    inertia = load + MOTOR.reflected_inertia
    kr, r, ell = MOTOR.gear_ratio, MOTOR.resistance, MOTOR.inductance
    a = np.array(
        [
            [0.0, MOTOR.torque_gain / inertia, 0.0],
            [-MOTOR.back_emf_constant * kr / ell, -r / ell, volts / ell],
            [0.0, 0.0, 0.0],
        ]
    )
    w_exact, i_exact, _ = expm(a * t_end) @ np.array([0.0, 0.0, 1.0])
    w, i = _spin_up(MOTOR, volts, load, duration=t_end, dt=1e-5)
    np.testing.assert_allclose(w, w_exact, rtol=1e-8)
    np.testing.assert_allclose(i, i_exact, rtol=1e-8)


def test_torque_mode_passes_the_command_and_has_no_current_dynamics():
    motor = MOTOR.with_mode(DriveMode.TORQUE)
    p, out = motor.params(), np.empty(3)
    command = np.array([1.5, -2.0, 0.25])
    motor_joint_torque(p, command, np.full(3, 99.0), out)
    np.testing.assert_array_equal(out, command)
    motor_current_rate(p, np.full(3, 48.0), np.zeros(3), np.ones(3), out)
    np.testing.assert_array_equal(out, 0.0)
    np.testing.assert_allclose(motor.joint_torque(motor.current_for_torque(command)), command)


def test_reflected_inertia_and_fit_to_robot():
    assert MOTOR.reflected_inertia == pytest.approx(20.0**2 * 2e-5)
    robot = dr.presets.thesis()
    assert MOTOR.fit_to(robot).motor_inertia == pytest.approx(8e-3)
    added = MOTOR.fit_to(robot, replace_inertia=False).motor_inertia
    assert added == pytest.approx(robot.motor_inertia + 8e-3)


def test_preset_is_consistent_with_its_data_sheet():
    """The model parameters reproduce data-sheet values that they were not taken from."""
    assert MOTOR_NAMES == ("maxon-re40-gp42c",)
    m = motor_preset("maxon-re40-gp42c")
    sheet = MAXON_RE40_148877
    v = m.nominal_voltage
    assert v == 48.0 and m.mode is DriveMode.TORQUE
    assert v / m.resistance == pytest.approx(sheet["stall_current"], rel=0.01)
    assert m.torque_constant * v / m.resistance == pytest.approx(sheet["stall_torque"], rel=0.01)
    assert v / m.back_emf_constant == pytest.approx(sheet["no_load_speed"], rel=0.01)
    rotor_only = sheet["rotor_inertia"]
    tau_m = m.resistance * rotor_only / (m.torque_constant * m.back_emf_constant)
    assert tau_m == pytest.approx(sheet["mechanical_time_constant"], rel=0.02)
    assert m.gear_ratio == pytest.approx(343 / 8)
    assert 0.01 < m.reflected_inertia < 0.05  # 0.028 kg m², beside the thesis's 0.0097


def test_unknown_preset_and_validation():
    with pytest.raises(ValueError, match="unknown motor preset 'nope'; choose one of"):
        motor_preset("nope")
    with pytest.raises(ValueError, match=r"DCMotor\.resistance must be a finite number > 0"):
        DCMotor(0.0, 1e-3, 0.05, 0.05)
    with pytest.raises(ValueError, match=r"DCMotor\.inductance"):
        DCMotor(1.0, math.nan, 0.05, 0.05)
    with pytest.raises(ValueError, match=r"DCMotor\.rotor_inertia must be a finite number >= 0"):
        DCMotor(1.0, 1e-3, 0.05, 0.05, rotor_inertia=-1.0)
    with pytest.raises(ValueError, match=r"DCMotor\.gear_ratio"):
        DCMotor(1.0, 1e-3, 0.05, 0.05, gear_ratio=0.0)
    with pytest.raises(ValueError, match=r"DCMotor\.mode must be a DriveMode"):
        DCMotor(1.0, 1e-3, 0.05, 0.05, mode="voltage")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="broadcast to shape"):
        MOTOR.current_rate(np.zeros(2), 0.0, 0.0)
