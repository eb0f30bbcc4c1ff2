"""The control laws against independent NumPy forms of the thesis's equations."""

import dataclasses

import numpy as np
import pytest
from scipy.optimize import brentq

import deltarobot as dr
import deltarobot.control as ctl
from deltarobot.control import ReferenceSample, Switching
from deltarobot.control import _kernels as K
from deltarobot.control._law import control_law

ROBOT = dr.presets.thesis()
MODEL = dr.LumpedModel(ROBOT)
RNG = np.random.default_rng(20240611)
PERIOD = 1e-3  # s, the control period the sampled-only laws are evaluated at


def sig(x, p):
    return np.abs(x) ** p * np.sign(x)


def nftsm_surface(g, e1, e2):
    """Eq. 4.24, written independently of the kernel."""
    return e1 + g.k1 * sig(e1, g.alpha) + g.k2 * sig(e2, g.beta)


def nftsm_surface_rate(g, e1, e2, de2):
    """Eq. 4.25."""
    return (
        e2
        + g.alpha * g.k1 * np.abs(e1) ** (g.alpha - 1) * e2
        + g.beta * g.k2 * np.abs(e2) ** (g.beta - 1) * de2
    )


def random_case(rng=RNG):
    q = rng.uniform(0.3, 1.0, 3)
    dq = rng.uniform(-1.5, 1.5, 3)
    ref = ReferenceSample(
        q + rng.uniform(-0.1, 0.1, 3), dq + rng.uniform(-0.5, 0.5, 3), rng.uniform(-5, 5, 3)
    )
    return q, dq, ref, MODEL.terms(q, dq)


def accel(terms, dq, tau):
    m, c, g = terms
    return np.linalg.solve(m, tau - c @ dq - g)


def test_surface_derivative_matches_finite_difference():
    g = ctl.ANFTSMC_THESIS
    ctrl = ctl.ANFTSMC(g)
    t = np.linspace(0.0, 2.0, 401)
    h = 1e-6

    def errors(tt):
        e1 = np.stack([0.3 * np.sin(3 * tt), 0.1 * np.cos(2 * tt + 1), -0.2 * np.sin(tt)], -1)
        e2 = np.stack([0.9 * np.cos(3 * tt), -0.2 * np.sin(2 * tt + 1), -0.2 * np.cos(tt)], -1)
        de2 = np.stack([-2.7 * np.sin(3 * tt), -0.4 * np.cos(2 * tt + 1), 0.2 * np.sin(tt)], -1)
        return e1, e2, de2

    qd = np.array([0.6, 0.7, 0.8])
    zero3 = np.zeros(3)
    terms = MODEL.terms(qd)

    def s_kernel(tt):
        e1, e2, _ = errors(tt)
        out = []
        for a, b in zip(e1, e2, strict=True):
            ref = ReferenceSample(qd, zero3, zero3)
            out.append(ctrl.sliding_variable(0.0, qd + a, b, ref, ctrl.initial_state(), terms))
        return np.array(out)

    s = s_kernel(t)
    e1, e2, de2 = errors(t)
    np.testing.assert_allclose(s, nftsm_surface(g, e1, e2), rtol=1e-12, atol=1e-15)
    fd = (s_kernel(t + h) - s_kernel(t - h)) / (2 * h)
    rate = nftsm_surface_rate(g, e1, e2, de2)
    # |e2|^(β-1) has an unbounded second derivative where e2 crosses 0
    mask = np.abs(e2) > 1e-3
    np.testing.assert_allclose(fd[mask], rate[mask], rtol=1e-5, atol=1e-6)


def on_surface_state(g, e2, qd):
    """e1 with s(e1, e2) = 0 (s is strictly increasing in e1)."""
    e1 = np.array(
        [brentq(lambda x, b=b: nftsm_surface(g, x, b), -10.0, 10.0, xtol=1e-15) for b in e2]
    )
    return qd + e1


@pytest.mark.parametrize("kind", ["rnftsmc", "anftsmc", "anftsmc-norm"])
def test_equivalent_control_keeps_sliding_variable_constant(kind):
    base = ctl.get(kind)
    g = dataclasses.replace(base.gains, e2_switching=Switching.sign())
    ctrl = type(base)(g) if kind == "rnftsmc" else ctl.ANFTSMC(g, adaptation=base.adaptation)
    z = RNG.uniform(0.0, 3.0, ctrl.n_states)
    for _ in range(5):
        qd = RNG.uniform(0.4, 0.9, 3)
        e2 = RNG.uniform(-1.0, 1.0, 3)
        q = on_surface_state(g, e2, qd)
        dqd = RNG.uniform(-1, 1, 3)
        dq = dqd + e2
        ref = ReferenceSample(qd, dqd, RNG.uniform(-5, 5, 3))
        terms = MODEL.terms(q, dq)
        tau, _, s = ctrl.evaluate(0.0, q, dq, ref, z, terms)
        np.testing.assert_allclose(s, 0.0, atol=1e-12)
        de2 = accel(terms, dq, tau) - ref.ddq
        np.testing.assert_allclose(nftsm_surface_rate(g, q - qd, e2, de2), 0.0, atol=1e-9)


def test_rnftsmc_reaching_law_on_exact_model():
    """ṡ = -β k2 |e2|^(β-1) [k s + ρ φ(s)] off the surface (proof of theorem 1)."""
    g = dataclasses.replace(ctl.RNFTSMC_DEFAULT, e2_switching=Switching.sign())
    ctrl = ctl.RNFTSMC(g)
    for _ in range(5):
        q, dq, ref, terms = random_case()
        tau, _, s = ctrl.evaluate(0.0, q, dq, ref, np.zeros(0), terms)
        e1, e2 = q - ref.q, dq - ref.dq
        de2 = accel(terms, dq, tau) - ref.ddq
        rho = g.b0 + g.b1 * np.abs(q) + g.b2 * dq**2 + g.eta
        eps = g.switching.parameter
        expect = -g.beta * g.k2 * np.abs(e2) ** (g.beta - 1) * (g.k * s + rho * np.tanh(s / eps))
        np.testing.assert_allclose(nftsm_surface_rate(g, e1, e2, de2), expect, rtol=1e-9)


def test_anftsmc_adaptation_rates():
    g = ctl.ANFTSMC_DEFAULT
    g = dataclasses.replace(g, lambda0=0.5, lambda1=2.0, lambda2=3.0)
    per_joint = ctl.ANFTSMC(g)
    norm = ctl.ANFTSMC(g, adaptation="norm")
    for _ in range(20):
        q, dq, ref, terms = random_case()
        for ctrl in (per_joint, norm):
            z = RNG.uniform(0, 2, ctrl.n_states)
            _, zdot, s = ctrl.evaluate(0.0, q, dq, ref, z, terms)
            assert np.all(zdot >= 0.0)
        e2 = dq - ref.dq
        _, zdot, s = per_joint.evaluate(0.0, q, dq, ref, np.zeros(9), terms)
        w = np.abs(s) * np.abs(e2) ** (g.beta - 1)
        np.testing.assert_allclose(zdot[:3], 0.5 * w, rtol=1e-12)
        np.testing.assert_allclose(zdot[3:6], 2.0 * w * np.abs(q), rtol=1e-12)
        np.testing.assert_allclose(zdot[6:], 3.0 * w * dq**2, rtol=1e-12)
        _, zdot, s = norm.evaluate(0.0, q, dq, ref, np.zeros(3), terms)
        wn = np.linalg.norm(s) * np.linalg.norm(e2) ** (g.beta - 1)
        np.testing.assert_allclose(
            zdot, wn * np.array([0.5, 2.0 * np.linalg.norm(q), 3.0 * dq @ dq]), rtol=1e-12
        )
    # on the surface (s = 0), and with e2 = 0 (then s = 0 needs e1 = 0 too), no adaptation
    qd = np.array([0.5, 0.6, 0.7])
    e2 = np.array([0.3, -0.2, 0.0])
    q = on_surface_state(g, e2, qd)
    ref = ReferenceSample(qd, np.zeros(3), np.zeros(3))
    for ctrl in (per_joint, norm):
        zdot = ctrl.state_derivative(0.0, q, e2, ref, ctrl.initial_state(), MODEL.terms(q, e2))
        np.testing.assert_allclose(zdot, 0.0, atol=1e-12)


def test_anftsmc_estimates_raise_the_switching_gain():
    g = ctl.ANFTSMC_DEFAULT
    ctrl = ctl.ANFTSMC(g)
    q, dq, ref, terms = random_case()
    z = np.array([1.0, 2.0, 3.0, 0.5, 0.1, 0.2, 0.3, 0.4, 0.6])
    tau0, _, s = ctrl.evaluate(0.0, q, dq, ref, np.zeros(9), terms)
    tau1, _, _ = ctrl.evaluate(0.0, q, dq, ref, z, terms)
    drho = z[:3] + z[3:6] * np.abs(q) + z[6:] * dq**2
    np.testing.assert_allclose(tau1 - tau0, -terms[0] @ (drho * np.tanh(s / 2e-3)), rtol=1e-10)


def test_computed_torque_error_dynamics():
    gains = ctl.PDGains(kp=(400.0, 900.0, 100.0), kd=(40.0, 60.0, 20.0))
    ctrl = ctl.ComputedTorque(gains)
    for _ in range(5):
        q, dq, ref, terms = random_case()
        tau = ctrl.output(0.0, q, dq, ref, np.zeros(0), terms)
        e, de = q - ref.q, dq - ref.dq
        dde = accel(terms, dq, tau) - ref.ddq
        np.testing.assert_allclose(
            dde + np.array(gains.kd) * de + np.array(gains.kp) * e, 0.0, atol=1e-9
        )


def test_pd_gravity_law():
    gains = ctl.PDGains(kp=(10.0, 20.0, 30.0), kd=(1.0, 2.0, 3.0))
    q, dq, ref, terms = random_case()
    tau, _, s = ctl.PDGravity(gains).evaluate(0.0, q, dq, ref, np.zeros(0), terms)
    e, de = q - ref.q, dq - ref.dq
    np.testing.assert_allclose(tau, terms[2] - np.array(gains.kp) * e - np.array(gains.kd) * de)
    np.testing.assert_allclose(s, e)


@pytest.mark.parametrize(
    "switching",
    [Switching.arctan(30.0), Switching.tanh(0.05), Switching.saturation(0.1), Switching.sign()],
)
def test_csmc_closed_loop_surface_dynamics(switching):
    """Exact model: M ṡ + C s = -K_pd s - K_s φ(s) (eq. 4.17-4.20)."""
    gains = ctl.CSMCGains(
        lam=(4.0, 8.0, 12.0), k_pd=(1.0, 2.0, 3.0), k_s=(0.5, 1.0, 1.5), switching=switching
    )
    ctrl = ctl.CSMC(gains)
    lam = np.array(gains.lam)
    for _ in range(5):
        q, dq, ref, terms = random_case()
        tau, _, s = ctrl.evaluate(0.0, q, dq, ref, np.zeros(0), terms)
        e, de = q - ref.q, dq - ref.dq
        np.testing.assert_allclose(s, de + lam * e, rtol=1e-12)
        sdot = accel(terms, dq, tau) - ref.ddq + lam * de
        m, c, _ = terms
        lhs = m @ sdot + c @ s
        rhs = -np.array(gains.k_pd) * s - np.array(gains.k_s) * switching(s)
        np.testing.assert_allclose(lhs, rhs, atol=1e-10)


@pytest.mark.parametrize("name", ctl.NAMES)
def test_python_object_matches_kernel(name):
    ctrl = ctl.get(name)
    q, dq, ref, terms = random_case()
    z = RNG.uniform(0, 1, ctrl.n_states)
    tau = np.full(3, np.nan)
    zdot = np.full(ctrl.n_states, np.nan)
    s = np.full(3, np.nan)
    m, c, g = (np.ascontiguousarray(a) for a in terms)
    if ctrl.sampled_only:
        z[-1] = 1.0  # TDE's "started" flag: past its first sample
    status = control_law(
        ctrl.kind, ctrl.gain_vector, 0.1, PERIOD, np.inf, q, dq, ref.q, ref.dq, ref.ddq, z, m, c,
        g, tau, zdot, s,
    )  # fmt: skip
    assert status == K.OK
    again = ctrl.evaluate(0.1, q, dq, ref, z, terms, period=PERIOD)
    for got, want in zip(again, (tau, zdot, s), strict=True):
        np.testing.assert_array_equal(got, want)
    if not ctrl.sampled_only:  # the protocol's methods take no period
        np.testing.assert_array_equal(ctrl.output(0.1, q, dq, ref, z, terms), tau)
        np.testing.assert_array_equal(ctrl.state_derivative(0.1, q, dq, ref, z, terms), zdot)
        np.testing.assert_array_equal(ctrl.sliding_variable(0.1, q, dq, ref, z, terms), s)
    assert np.all(np.isfinite(tau))


def test_kernel_is_safe_at_zero_errors_and_rejects_unknown_kinds():
    qd = np.array([0.5, 0.6, 0.7])
    ref = ReferenceSample(qd, np.zeros(3), np.zeros(3))
    terms = MODEL.terms(qd)
    for name in ctl.NAMES:
        ctrl = ctl.get(name)
        z0 = ctrl.initial_state_at(qd, ref)
        tau, zdot, s = ctrl.evaluate(0.0, qd, np.zeros(3), ref, z0, terms, period=PERIOD)
        # on the reference at rest: pure gravity compensation, nothing to adapt (TDE
        # records its first sample)
        np.testing.assert_allclose(tau, terms[2], atol=1e-14)
        if not ctrl.sampled_only:
            np.testing.assert_array_equal(zdot, 0.0)
        np.testing.assert_array_equal(s, 0.0)
    out = np.full(3, 7.0)
    status = control_law(
        99,
        np.zeros(13),
        0.0,
        PERIOD,
        np.inf,
        qd,
        qd,
        qd,
        qd,
        qd,
        np.zeros(0),
        terms[0],
        terms[1],
        terms[2],
        out,
        np.zeros(0),
        np.zeros(3),
    )
    assert status == K.UNKNOWN_KIND
    np.testing.assert_array_equal(out, 7.0)


def test_python_inputs_are_validated():
    ctrl = ctl.get("anftsmc")
    q, dq, ref, terms = random_case()
    with pytest.raises(ValueError, match=r"z must have shape \(9,\)"):
        ctrl.output(0.0, q, dq, ref, np.zeros(3), terms)
    with pytest.raises(ValueError, match=r"q must have shape \(3,\)"):
        ctrl.output(0.0, q[:2], dq, ref, np.zeros(9), terms)
    with pytest.raises(ValueError, match=r"model_terms M0 must have shape \(3, 3\)"):
        ctrl.output(0.0, q, dq, ref, np.zeros(9), (np.eye(2), terms[1], terms[2]))
    with pytest.raises(ValueError, match=r"ReferenceSample\.ddq must be finite"):
        ReferenceSample(q, dq, [0.0, np.nan, 0.0])
    with pytest.raises(ValueError, match=r"ref must be a ReferenceSample"):
        ctrl.output(0.0, q, dq, (q, dq, dq), np.zeros(9), terms)  # type: ignore[arg-type]
