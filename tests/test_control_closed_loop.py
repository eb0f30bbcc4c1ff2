"""Each built-in controller tracks a sinusoidal joint reference on a model-mismatched plant.

Plant: the exact rigid model; controller model: the lumped model; a tiny RK4 written here
(continuous controller, z integrated with the plant; a sampled-only one held over each
1 ms step, z advanced by forward Euler), 0.5 s at 1 ms, starting 0.05 rad off the
reference with the reference velocity.
"""

import numpy as np
import pytest

import deltarobot as dr
import deltarobot.control as ctl
from deltarobot.control import ReferenceSample

ROBOT = dr.presets.thesis()
PLANT = dr.RigidModel(ROBOT)
CMODEL = dr.LumpedModel(ROBOT)
Q0 = np.array([0.6, 0.6, 0.6])
AMP = 0.15
W = 2.0 * np.pi
PHASE = np.array([0.0, 2.0, 4.0])


def reference(t):
    a = W * t + PHASE
    return ReferenceSample(Q0 + AMP * np.sin(a), AMP * W * np.cos(a), -AMP * W * W * np.sin(a))


def rhs(ctrl, t, x, held=None):
    q, dq, z = x[:3], x[3:6], x[6:]
    if held is None:
        tau, zdot, _ = ctrl.evaluate(t, q, dq, reference(t), z, CMODEL.terms(q, dq))
    else:
        tau, zdot = held, np.zeros_like(z)
    ddq = PLANT.forward_dynamics(q, dq, tau)
    return np.concatenate([dq, ddq, zdot])


def simulate(ctrl, t_end=0.5, dt=1e-3):
    r0 = reference(0.0)
    q0 = r0.q + 0.05
    x = np.concatenate([q0, r0.dq, ctrl.initial_state_at(q0, r0)])
    errors = []
    for n in range(round(t_end / dt)):
        t = n * dt
        errors.append(x[:3] - reference(t).q)
        held = None
        if ctrl.sampled_only:
            q, dq = x[:3], x[3:6]
            held, zdot, _ = ctrl.evaluate(
                t, q, dq, reference(t), x[6:], CMODEL.terms(q, dq), period=dt
            )
            x[6:] += dt * zdot
        k1 = rhs(ctrl, t, x, held)
        k2 = rhs(ctrl, t + dt / 2, x + dt / 2 * k1, held)
        k3 = rhs(ctrl, t + dt / 2, x + dt / 2 * k2, held)
        k4 = rhs(ctrl, t + dt, x + dt * k3, held)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        assert np.all(np.isfinite(x))
    return np.array(errors), x


# RMS joint error over the last 0.1 s must fall below this fraction of the 0.05 rad start
# error (measured: 0.001 to 0.07; the thesis CSMC gains, rescaled to SI, are weak,
# K_pd/M ≈ 2/s: 0.65; super-twisting's set, tuned for a drive whose gear mode allows
# only a slow surface, Λ = 4.45/s: 0.14)
BOUND = {"csmc-thesis": 0.8, "super-twisting": 0.2}


@pytest.mark.parametrize("name", ctl.NAMES)
def test_controller_reduces_tracking_error(name):
    ctrl = ctl.get(name)
    err, x = simulate(ctrl)
    final = np.sqrt(np.mean(err[-100:] ** 2))
    assert final < BOUND.get(name, 0.1) * 0.05, final
    if isinstance(ctrl, ctl.ANFTSMC):
        assert np.all(x[6:15] >= 0.0)  # adaptive estimates start at 0 and only grow


def test_without_control_the_error_grows():
    """The plant falls away from the reference under gravity compensation alone."""
    ctrl = ctl.PDGravity(ctl.PDGains(kp=0.0, kd=0.0))
    err, _ = simulate(ctrl)
    assert np.sqrt(np.mean(err[-100:] ** 2)) > 0.05
