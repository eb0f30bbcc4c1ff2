"""The product's headline: the thesis's precision claims hold with the shipped defaults.

Bounded invariants (RMS, convergence), not sample values: sliding modes amplify rounding
differences between machines (docs/testing.md).
"""

import dataclasses

import numpy as np
import pytest

import deltarobot as dr
from deltarobot.report.tables import CLAIM_CONVERGENCE_S, CLAIM_JOINT_RMS_RAD, CLAIM_XY_RMS_M
from deltarobot.scenarios import PlantKind


def assert_claims(metrics: dr.metrics.Metrics) -> None:
    assert metrics.convergence_time_s < CLAIM_CONVERGENCE_S
    assert max(metrics.rms_joint_error_rad) <= CLAIM_JOINT_RMS_RAD
    assert max(metrics.rms_xyz_error_m[:2]) <= CLAIM_XY_RMS_M


@pytest.mark.parametrize(
    ("scenario", "controller"),
    [
        ("thesis-circle", "anftsmc"),  # `deltarobot run` with no arguments
        ("thesis-figure8", "anftsmc"),  # `deltarobot run --trajectory figure8`
        ("thesis-circle-digital", "anftsmc"),
        ("thesis-circle", "csmc"),  # `deltarobot run --controller csmc`
    ],
)
def test_defaults_meet_the_thesis_claims(scenario, controller):
    sc = dr.load_scenario(scenario).with_controller(controller)
    assert sc.duration == 10.0
    assert_claims(dr.simulate(sc).metrics)


def test_published_gains_miss_the_joint_claim_in_si_units():
    metrics = dr.simulate(dr.load_scenario().with_controller("anftsmc-thesis")).metrics
    assert max(metrics.rms_joint_error_rad) > 3 * CLAIM_JOINT_RMS_RAD


def test_mujoco_plant_meets_the_thesis_claims():
    pytest.importorskip("mujoco")
    sc = dataclasses.replace(dr.load_scenario(), plant=PlantKind.MUJOCO, duration=3.0)
    res = dr.simulate(sc)
    assert res.info["plant"] == "mujoco" and res.info["dt_s"] == sc.plant_timestep
    assert_claims(res.metrics)


def test_mujoco_plant_with_friction_agrees_with_the_rigid_plant():
    """The same joint friction on both plants, under a PD law that feels it (no robust
    term): the MuJoCo run follows the rigid one, and not the frictionless one."""
    pytest.importorskip("mujoco")
    friction = dr.Friction(viscous=0.05, coulomb=0.3)
    base = dataclasses.replace(dr.load_scenario(), duration=2.5, disturbance=None)
    base = base.with_controller("pd")

    def rms(**changes):
        return max(dr.simulate(dataclasses.replace(base, **changes)).metrics.rms_joint_error_rad)

    mj = rms(plant=PlantKind.MUJOCO, friction=friction)
    assert mj == pytest.approx(rms(friction=friction), rel=0.05)
    assert mj > 1.5 * rms(plant=PlantKind.MUJOCO)


def test_mujoco_plant_measurement_chain():
    pytest.importorskip("mujoco")
    base = dataclasses.replace(dr.load_scenario(), plant=PlantKind.MUJOCO, duration=2.5)
    clean = max(dr.simulate(base).metrics.rms_joint_error_rad)

    def run(**sensor):
        sc = dataclasses.replace(base, sensor=dr.scenarios.Sensor(**sensor))
        return dr.simulate(sc)

    a, b = run(noise_q=2e-4, seed=3), run(noise_q=2e-4, seed=3)
    np.testing.assert_array_equal(a.q, b.q)  # seeded
    assert np.abs(a.q - run(noise_q=2e-4, seed=4).q).max() > 0
    assert max(run(delay=5e-3).metrics.rms_joint_error_rad) > 2 * clean
    assert max(run(counts_per_rev=2**10).metrics.rms_joint_error_rad) > 2 * clean


def test_mujoco_plant_samples_a_sampled_controller_at_its_period():
    """On MuJoCo (0.25 ms physics) a controller sampled at 1 kHz holds its torque over
    four physics steps and tracks as the rigid plant does; the unused simulation.dt is
    reported, not silently rewritten."""
    pytest.importorskip("mujoco")
    digital = dataclasses.replace(dr.load_scenario("thesis-circle-digital"), duration=2.5)
    res = dr.simulate(dataclasses.replace(digital, plant=PlantKind.MUJOCO))
    assert res.info["dt_s"] == 2.5e-4 and res.info["control_period_s"] == pytest.approx(1e-3)
    held = res.tau[: 4 * (len(res.tau) // 4)].reshape(-1, 4, 3)
    np.testing.assert_array_equal(held, np.repeat(held[:, :1], 4, axis=1))
    assert np.abs(np.diff(held[:, 0], axis=0)).max() > 0  # and it changes every period
    assert any("simulation.dt" in note for note in res.info["notes"])
    rigid = max(dr.simulate(digital).metrics.rms_joint_error_rad)
    assert max(res.metrics.rms_joint_error_rad) == pytest.approx(rigid, rel=0.1)
