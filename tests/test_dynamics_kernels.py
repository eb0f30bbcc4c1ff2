"""The compiled one-step kernels agree with the vectorised model API."""

from __future__ import annotations

import numpy as np
import pytest

import deltarobot as dr
from deltarobot._kinematics_kernels import OK, UNREACHABLE
from deltarobot.dynamics import Friction, LumpedModel, RigidModel
from deltarobot.dynamics import _kernels as K
from deltarobot.kinematics import DIRECT_SINGULARITY_TOL


@pytest.mark.parametrize("name", dr.presets.NAMES)
@pytest.mark.parametrize("cls", [LumpedModel, RigidModel])
@pytest.mark.parametrize("friction", [None, Friction(viscous=0.1, coulomb=0.3, static=0.4)])
def test_compiled_step_matches_the_api(name, cls, friction):
    robot = dr.presets.get(name)
    model = cls(robot, friction)
    rng = np.random.default_rng(5)
    home = dr.inverse_kinematics(robot, robot.home_position())
    geom = robot.geometry()
    ws = K.dynamics_work()
    out = np.empty(3)
    for _ in range(5):
        theta = home + rng.normal(0.0, 0.1, 3)
        qd, tau = rng.normal(0.0, 1.0, 3), rng.normal(0.0, 5.0, 3)
        status = K.forward_dynamics(
            geom, model.params, model.friction_params, theta, qd, tau, *ws, out,
            DIRECT_SINGULARITY_TOL,
        )  # fmt: skip
        assert status == OK
        qdd = model.forward_dynamics(theta, qd, tau)
        np.testing.assert_allclose(out, qdd, rtol=1e-11, atol=1e-11 * np.abs(qdd).max())
        m, _, g = model.terms(theta, qd)
        np.testing.assert_allclose(ws[4], m, rtol=1e-14)
        np.testing.assert_allclose(ws[6], g, rtol=1e-14)
        status = K.inverse_dynamics(
            geom, model.params, model.friction_params, theta, qd, qdd, *ws, out,
            DIRECT_SINGULARITY_TOL,
        )  # fmt: skip
        assert status == OK
        np.testing.assert_allclose(out, tau, rtol=1e-10, atol=1e-10 * np.abs(tau).max())


def test_compiled_step_reports_an_unreachable_pose():
    robot = dr.presets.thesis()
    model = LumpedModel(robot)
    out = np.full(3, -7.0)
    status = K.forward_dynamics(
        robot.geometry(), model.params, model.friction_params, np.array([3.0, 0.0, 0.0]),
        np.zeros(3), np.zeros(3), *K.dynamics_work(), out, DIRECT_SINGULARITY_TOL,
    )  # fmt: skip
    assert status == UNREACHABLE
    np.testing.assert_array_equal(out, -7.0)  # untouched
