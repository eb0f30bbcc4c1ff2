"""The controllers beyond the thesis against independent NumPy forms of their equations
(docs/controllers.md, "Beyond the thesis"), and on every path of the loop."""

import dataclasses
import importlib.util
import math

import numpy as np
import pytest

import deltarobot as dr
import deltarobot.control as ctl
from deltarobot.control import ReferenceSample
from deltarobot.control._kernels import tv_shift
from deltarobot.control.robust_gains import LAYOUTS, levant_condition
from deltarobot.errors import ScenarioError
from deltarobot.scenarios import load_scenario
from deltarobot.sim import simulate
from deltarobot.studies import Job, run_jobs

ROBOT = dr.presets.thesis()
MODEL = dr.LumpedModel(ROBOT)
PERIOD = 1e-3  # s
LIMIT = 1.0  # N m, low enough that some random cases saturate
NEW = ("dob-csmc", "dob-anftsmc", "tde-nftsmc", "super-twisting", "tv-nftsmc")


def sig(x, p):
    return np.abs(x) ** p * np.sign(x)


def nftsm_acceleration(g, e1, e2, ddqd, rho):
    """Eq. 4.24 and 4.43 per joint: ``(q̈_d + v_eq + v_sw, s)``, written anew."""
    s = e1 + g.k1 * sig(e1, g.alpha) + g.k2 * sig(e2, g.beta)
    v_eq = (
        -np.abs(e2) ** (2 - g.beta) * (1 + g.alpha * g.k1 * np.abs(e1) ** (g.alpha - 1))
        * g.phi2(e2) / (g.beta * g.k2)
    )  # fmt: skip
    return ddqd + v_eq - (g.k * s + rho * g.switching(s)), s


def eso_derivative(omega, q, obs, terms, tau):
    """A linear ESO with its poles at -ω: ``[q̂', q̇̂', f̂']``."""
    m, c, g = terms
    q_hat, v_hat, f_hat = obs[0:3], obs[3:6], obs[6:9]
    eps = q - q_hat
    a_nom = np.linalg.solve(m, tau - c @ v_hat - g)
    return np.concatenate(
        [v_hat + 3 * omega * eps, f_hat + a_nom + 3 * omega**2 * eps, omega**3 * eps]
    )


def adaptive_rates(g, s, e2, q, dq):
    w = np.abs(s) * np.abs(e2) ** (g.beta - 1)
    return np.concatenate([g.lambda0 * w, g.lambda1 * w * np.abs(q), g.lambda2 * w * dq**2])


def adaptive_gain(g, b, q, dq):
    return b[0:3] + b[3:6] * np.abs(q) + b[6:9] * dq**2 + g.eta


def law(name, g, t, q, dq, ref, z, terms, limit=LIMIT):
    """τ (saturated at ``limit``), ż, s of controller ``name`` with gains ``g``, in NumPy."""
    m, c, gv = terms
    e1, e2 = q - ref.q, dq - ref.dq
    if name == "dob-csmc":
        v = z[3:6]
        lam = np.array(g.lam)
        s = v - ref.dq + lam * e1
        tau = (
            m @ (ref.ddq - lam * (v - ref.dq)) + c @ (ref.dq - lam * e1) + gv
            - np.array(g.k_pd) * s - np.array(g.k_s) * g.switching(s) - m @ z[6:9]
        )  # fmt: skip
        tau = np.clip(tau, -limit, limit)
        return tau, eso_derivative(g.observer_bandwidth, q, z, terms, tau), s
    if name == "dob-anftsmc":
        v = z[12:15]
        a, s = nftsm_acceleration(g, e1, v - ref.dq, ref.ddq, adaptive_gain(g, z, q, v))
        tau = np.clip(m @ a + c @ v + gv - m @ z[15:18], -limit, limit)
        rates = adaptive_rates(g, s, v - ref.dq, q, v)
        obs = eso_derivative(g.observer_bandwidth, q, z[9:18], terms, tau)
        return tau, np.concatenate([rates, obs]), s
    if name == "tv-nftsmc":
        tc = g.tv_time
        e0, de0 = z[9:12], z[12:15]
        b = de0 + e0 / tc
        psi = (e0 + b * t) * np.exp(-t / tc)
        dpsi = (de0 - b * t / tc) * np.exp(-t / tc)
        ddpsi = (b * t / tc**2 - (b + de0) / tc) * np.exp(-t / tc)
        a, s = nftsm_acceleration(
            g, e1 - psi, e2 - dpsi, ref.ddq + ddpsi, adaptive_gain(g, z, q, dq)
        )
        tau = np.clip(m @ a + c @ dq + gv, -limit, limit)
        rates = adaptive_rates(g, s, e2 - dpsi, q, dq)
        return tau, np.concatenate([rates, np.zeros(6)]), s
    if name == "tde-nftsmc":
        u, s = nftsm_acceleration(g, e1, e2, ref.ddq, g.eta)
        m_bar = m if g.m_bar is None else np.diag(g.m_bar)
        raw = z[3:6] - m_bar @ ((dq - z[0:3]) / PERIOD)
        blend = 1 - math.exp(-2 * math.pi * g.filter_hz * PERIOD) if g.filter_hz > 0 else 1.0
        h = z[6:9] + blend * (raw - z[6:9])  # filter_hz = 0: no filter, the raw estimate
        if z[9] == 0.0:  # the first sample: the model's bias
            h = c @ dq + gv
        tau = np.clip(m_bar @ u + h, -limit, limit)
        new = np.concatenate([dq, tau, h, [1.0]])
        return tau, (new - z) / PERIOD, s
    assert name == "super-twisting"
    lam, k1, k2, k = (np.array(x) for x in (g.lam, g.k1, g.k2, g.k))
    s = e2 + lam * e1
    a = ref.ddq - lam * e2 - k1 * np.sqrt(np.abs(s)) * np.sign(s) - k * s + z[0:3]
    return np.clip(m @ a + c @ dq + gv, -limit, limit), -k2 * np.sign(s), s


def random_case(rng, n_states):
    q = rng.uniform(0.3, 1.0, 3)
    dq = rng.uniform(-1.5, 1.5, 3)
    ref = ReferenceSample(
        q + rng.normal(0, 0.02, 3), dq + rng.normal(0, 0.1, 3), rng.normal(0, 5, 3)
    )
    z = rng.uniform(0, 1, n_states)
    return q, dq, ref, z, MODEL.terms(q, dq)


VARIANTS = [(name, {}) for name in NEW] + [
    ("tde-nftsmc", {"filter_hz": 0.0}),  # no filter: the raw estimate
    ("tde-nftsmc", {"m_bar": None}),  # M̄ from the model's M0(q)
]


@pytest.mark.parametrize(("name", "change"), VARIANTS)
def test_kernel_equals_the_numpy_form(name, change):
    rng = np.random.default_rng(7)
    base = ctl.get(name)
    ctrl = type(base)(dataclasses.replace(base.gains, **change)) if change else base
    saturated = 0
    for case in range(40):
        q, dq, ref, z, terms = random_case(rng, ctrl.n_states)
        if name == "tde-nftsmc":
            z[9] = 1.0  # past the first sample
            z[0:3] = dq + rng.normal(0, 2e-3, 3)  # the previous sample's rates
            z[3:9] *= 5.0  # torques and estimates [N m]
        if name in ("dob-csmc", "dob-anftsmc"):
            z[-9:-6] = q + rng.normal(0, 1e-3, 3)  # the observer near the measurement
        t = 0.05 * case
        limit = LIMIT if case % 2 else np.inf  # every other case without a limit
        got = ctrl.evaluate(t, q, dq, ref, z, terms, period=PERIOD, torque_limit=limit)
        want = law(name, ctrl.gains, t, q, dq, ref, z, terms, limit=limit)
        for g_, w_, what in zip(got, want, ("tau", "zdot", "s"), strict=True):
            np.testing.assert_allclose(g_, w_, rtol=1e-9, atol=1e-9, err_msg=f"{name} {what}")
        saturated += bool(np.any(np.abs(got[0]) == LIMIT))
    assert saturated > 0  # the limit was exercised


def test_tde_first_sample_uses_the_model_bias():
    ctrl = ctl.get("tde-nftsmc")
    q = np.array([0.4, 0.5, 0.6])
    ref = ReferenceSample(q, np.zeros(3), np.zeros(3))
    terms = MODEL.terms(q)
    tau, zdot, _ = ctrl.evaluate(
        0.0, q, np.zeros(3), ref, ctrl.initial_state(), terms, period=PERIOD
    )
    np.testing.assert_allclose(tau, terms[2], atol=1e-14)  # at rest on the reference: G0
    np.testing.assert_allclose(zdot * PERIOD, np.concatenate([np.zeros(3), tau, tau, [1.0]]))
    with pytest.raises(ValueError, match="sampled controller: pass period"):
        ctrl.evaluate(0.0, q, np.zeros(3), ref, ctrl.initial_state(), terms)
    continuous = dataclasses.replace(load_scenario("thesis-circle"), duration=0.1)
    with pytest.raises(ScenarioError, match="'tde-nftsmc' is a sampled controller"):
        continuous.with_controller("tde-nftsmc")


def test_tv_shift_starts_at_the_initial_errors_and_its_derivatives_are_right():
    e0, de0, tc = 0.03, -0.2, 0.08
    assert tv_shift(e0, de0, tc, 0.0)[:2] == pytest.approx((e0, de0), abs=1e-15)
    t = np.linspace(0.0, 0.6, 6001)
    psi = np.array([tv_shift(e0, de0, tc, x) for x in t])
    np.testing.assert_allclose(np.gradient(psi[:, 0], t), psi[:, 1], atol=2e-4)
    np.testing.assert_allclose(np.gradient(psi[:, 1], t), psi[:, 2], atol=5e-3)
    assert abs(psi[-1, 0]) < 5e-3 * abs(e0)  # gone after 7.5 τ


def test_tv_nftsmc_has_no_reaching_phase():
    base = dataclasses.replace(
        load_scenario("thesis-circle"), duration=1.0, initial_error=(0.04, -0.03, 0.02)
    )
    # the tuned ANFTSMC (the thesis's world: a torque source) on both surfaces
    g = ctl.ANFTSMC_DEFAULT
    same = {f.name: getattr(g, f.name) for f in dataclasses.fields(ctl.ANFTSMCGains)}
    tv_ctrl = ctl.TVNFTSMC(ctl.TVNFTSMCGains(**same, tv_time=0.1))
    tv = simulate(dataclasses.replace(base, controller=tv_ctrl))
    plain = simulate(dataclasses.replace(base, controller=ctl.ANFTSMC(g)))
    # the time-varying surface starts at 0; the nominal one at the initial error
    assert np.max(np.abs(tv.s[0])) < 1e-12
    assert np.max(np.abs(plain.s[0])) > 1.0
    early = tv.t < 0.1
    assert np.max(np.abs(tv.s[early])) < 0.01 * np.max(np.abs(plain.s[early]))
    # so the start does not saturate (10 N m), and the run converges once ψ has decayed
    assert np.abs(plain.tau).max() == pytest.approx(10.0)
    assert np.abs(tv.tau).max() < 0.5 * 10.0
    late = tv.t > 0.95
    assert np.max(np.abs(tv.q[late] - tv.q_ref[late])) < 2e-4


def test_super_twisting_gains_meet_levant_condition():
    assert levant_condition(31.3, 2000.0, 200.0)
    assert not levant_condition(31.2, 2000.0, 200.0)
    assert not levant_condition(1e3, 150.0, 200.0)  # k2 must exceed the rate bound
    with pytest.raises(ValueError, match=r"joint 1's k1 = 10.0, k2 = 2000.0 .* k1 >= 31.27"):
        ctl.SuperTwistingGains(k1=(40.0, 10.0, 40.0), k2=2000.0, disturbance_rate=200.0)
    with pytest.raises(ValueError, match="disturbance_rate"):
        ctl.SuperTwistingGains(disturbance_rate=-1.0)
    ctl.SuperTwistingGains(k1=1.0, k2=1.0, disturbance_rate=0.0)  # no bound: any k1, k2 > 0


@pytest.mark.parametrize(
    ("gains", "match"),
    [
        (lambda: ctl.DOBCSMCGains(observer_bandwidth=0.0), "observer_bandwidth"),
        (lambda: ctl.DOBANFTSMCGains(observer_bandwidth=math.nan), "observer_bandwidth"),
        (lambda: ctl.TDENFTSMCGains(m_bar=(0.02, -0.01, 0.02)), r"m_bar \(M̄\)\[1\]"),
        (lambda: ctl.TDENFTSMCGains(filter_hz=-1.0), "filter_hz"),
        (lambda: ctl.TVNFTSMCGains(tv_time=0.0), "tv_time"),
        (lambda: ctl.TVNFTSMCGains(beta=2.0), "beta"),
    ],
)
def test_bad_gains_are_named(gains, match):
    with pytest.raises(ValueError, match=match):
        gains()


def test_the_observer_estimates_the_lumped_acceleration():
    """Holding a pose with an unknown 0.4 kg payload: at rest the plant's gravity G is
    what the torque holds, so the lumped acceleration the ESO must find is
    f = M0⁻¹ (G0 - G); with it cancelled the holding error vanishes (CSMC alone keeps a
    steady error)."""
    hold = dr.trajectories.get("circle", radius=1e-9, frequency=1e-6)
    base = dataclasses.replace(
        load_scenario("thesis-circle"),
        trajectory=hold,
        plant=dr.scenarios.PlantKind.LUMPED,
        disturbance=None,
        mismatch=dr.ModelMismatch(payload=0.4),
        duration=1.5,
    )
    r = simulate(base.with_controller("dob-csmc", k_s=0.0))
    q = r.q[-1]
    m0, _, g0 = MODEL.terms(q)
    g_true = dr.LumpedModel(base.mismatch.apply(ROBOT)).terms(q)[2]
    np.testing.assert_allclose(r.z[-1, 6:9], np.linalg.solve(m0, g0 - g_true), rtol=1e-4)
    np.testing.assert_allclose(r.z[-1, 0:3], q, atol=1e-9)  # q̂ on the measurement
    plain = simulate(base.with_controller("csmc", k_s=0.0))
    held = np.abs(r.q[-1] - r.q_ref[-1]).max()
    assert held < 1e-3 * np.abs(plain.q[-1] - plain.q_ref[-1]).max()


@pytest.mark.parametrize("name", NEW)
def test_batch_equals_simulate(name):
    base = dataclasses.replace(load_scenario("thesis-circle-drive"), duration=2.5)
    sc = base.with_controller(name)
    (out,) = run_jobs([Job(0, sc)])
    assert out.ok, out.reason
    single = simulate(sc).metrics
    np.testing.assert_allclose(
        out.metrics.rms_joint_error_rad, single.rms_joint_error_rad, rtol=1e-9
    )
    assert out.metrics.chattering_Nm_per_s == pytest.approx(single.chattering_Nm_per_s, rel=1e-9)


def test_gain_vectors_fill_their_layouts():
    for cls, layout in LAYOUTS.items():
        assert cls().vector().shape == (layout.size,), cls.__name__


class Twin:
    """The NumPy form of a built-in controller as a user's Python controller (the
    generic path), starting from the compiled one's initial state."""

    def __init__(self, name, z0, limit):
        self.name, self.gains, self.z0, self.limit = name, ctl.get(name).gains, z0, limit
        self.n_states = z0.size

    def initial_state(self):
        return self.z0.copy()

    def _law(self, *inputs):
        return law(self.name, self.gains, *inputs, limit=self.limit)

    def output(self, *inputs):
        return self._law(*inputs)[0]

    def state_derivative(self, *inputs):
        return self._law(*inputs)[1]

    def sliding_variable(self, *inputs):
        return self._law(*inputs)[2]


@pytest.mark.parametrize("name", NEW)
def test_generic_path_with_the_numpy_twin_matches_the_compiled_path(name):
    sc = dataclasses.replace(load_scenario("thesis-circle-drive"), duration=0.3).with_controller(
        name
    )
    fast = simulate(sc)
    twin = Twin(name, fast.z[0], sc.effective_torque_limit)
    slow = simulate(dataclasses.replace(sc, controller=twin))
    np.testing.assert_allclose(slow.q, fast.q, atol=1e-9)
    np.testing.assert_allclose(slow.tau, fast.tau, atol=1e-6)


needs_mujoco = pytest.mark.skipif(
    importlib.util.find_spec("mujoco") is None, reason="needs the mujoco extra"
)


@needs_mujoco
@pytest.mark.parametrize("name", NEW)
def test_the_mujoco_plant_runs_them_like_the_rigid_model(name):
    rigid = dataclasses.replace(load_scenario("thesis-circle-drive"), duration=0.4)
    sc = rigid.with_controller(name)
    a = simulate(sc)
    b = simulate(dataclasses.replace(sc, plant=dr.scenarios.PlantKind.MUJOCO))
    assert np.all(np.isfinite(b.q)) and np.all(np.isfinite(b.z))
    # two plants of the same robot: the same closed loop to a fraction of its error
    gap = np.abs(b.q[::4] - a.q).max()  # MuJoCo steps at 0.25 ms
    assert gap < 0.5 * np.abs(a.q - a.q_ref).max() + 1e-4, gap


def test_a_controller_takes_its_own_gains_class_only():
    with pytest.raises(ValueError, match="CSMC needs CSMCGains, got DOBCSMCGains"):
        ctl.CSMC(ctl.DOBCSMCGains())  # the observer's bandwidth would be ignored


def test_a_law_that_refuses_to_run_stops_the_loop():
    from deltarobot.sim._compiled import run_one
    from deltarobot.sim.records import CONTROL_FAILED, new_outputs
    from deltarobot.sim.spec import build_spec

    for name in ("thesis-circle", "thesis-circle-digital"):  # RK4 stages, samples
        spec = build_spec(dataclasses.replace(load_scenario(name), duration=0.01))
        spec = spec._replace(kind=99)  # no such controller
        status, step = run_one(spec, new_outputs(spec.n_steps, spec.nz))
        assert (status, step) == (CONTROL_FAILED, 0)
