"""Gain validation and the controller registry."""

import dataclasses

import numpy as np
import pytest

import deltarobot.control as ctl
from deltarobot.control import (
    ANFTSMCGains,
    CSMCGains,
    PDGains,
    RNFTSMCGains,
    Switching,
    SwitchingKind,
)


@pytest.mark.parametrize("beta", [1.0, 2.0, 0.5, 2.5, float("nan")])
def test_beta_outside_open_interval_is_rejected_with_its_name(beta):
    for cls in (RNFTSMCGains, ANFTSMCGains):
        with pytest.raises(ValueError, match=r"beta") as info:
            cls(beta=beta, alpha=3.0)
        if np.isfinite(beta):
            assert "(1, 2)" in str(info.value)
            assert repr(beta) in str(info.value)


def test_alpha_must_exceed_beta():
    with pytest.raises(ValueError, match=r"alpha.*> beta = 1.8.*1.5"):
        ANFTSMCGains(alpha=1.5, beta=1.8)
    with pytest.raises(ValueError, match=r"alpha"):
        RNFTSMCGains(alpha=1.8, beta=1.8)
    assert ANFTSMCGains(alpha=1.81, beta=1.8).alpha == 1.81


@pytest.mark.parametrize(
    ("field", "value", "pattern"),
    [
        ("k", 0.0, r"ANFTSMCGains\.k must be a finite number > 0, got 0\.0"),
        ("k1", -1.0, r"k1 must be a finite number > 0"),
        ("k2", 0.0, r"k2 must be a finite number > 0"),
        ("eta", 0.0, r"eta \(η\) must be a finite number > 0"),
        ("lambda1", -0.1, r"lambda1 must be a finite number >= 0, got -0\.1"),
        ("b_hat0", (0.0, -1.0, 0.0), r"b_hat0\[1\] must be a finite number >= 0"),
        ("b_hat0", (0.0, 0.0), r"b_hat0 must hold the 3"),
        ("k", float("inf"), r"k must be a finite number"),
        ("switching", "tanh", r"must be a Switching"),
    ],
)
def test_anftsmc_gain_errors_name_field_and_value(field, value, pattern):
    with pytest.raises(ValueError, match=pattern):
        dataclasses.replace(ctl.ANFTSMC_DEFAULT, **{field: value})


def test_rnftsmc_bounds_must_be_nonnegative():
    with pytest.raises(ValueError, match=r"RNFTSMCGains\.b2 must be a finite number >= 0, got -2"):
        RNFTSMCGains(b2=-2)


def test_switching_parameters_are_checked():
    with pytest.raises(ValueError, match=r"tanh switching ε must be > 0, got 0\.0"):
        Switching.tanh(0.0)
    with pytest.raises(ValueError, match=r"saturation boundary-layer width must be > 0"):
        Switching.saturation(-0.1)
    with pytest.raises(ValueError, match=r"c must be >= 1.*0\.5"):
        Switching.arctan(0.5)
    with pytest.raises(ValueError, match=r"Switching\.kind must be one of"):
        Switching(7, 1.0)  # type: ignore[arg-type]
    assert Switching(2, 0.1).kind is SwitchingKind.TANH


def test_switching_functions_values():
    x = np.array([-2.0, -0.05, 0.0, 0.05, 2.0])
    np.testing.assert_array_equal(Switching.sign()(x), [-1, -1, 0, 1, 1])
    np.testing.assert_allclose(Switching.saturation(0.1)(x), [-1, -0.5, 0, 0.5, 1])
    np.testing.assert_allclose(Switching.tanh(0.1)(x), np.tanh(x / 0.1))
    np.testing.assert_allclose(Switching.arctan(3.0)(x), np.arctan(3.0 * x))


def test_csmc_and_pd_gains():
    g = CSMCGains(lam=(1, 2, 3), k_pd=0, k_s=[1, 1, 2])
    assert g.lam == (1.0, 2.0, 3.0) and g.k_pd == (0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match=r"lam \(Λ\)\[1\] must be a finite number > 0, got 0"):
        CSMCGains(lam=(1, 0, 3))
    with pytest.raises(ValueError, match=r"k_s\[2\] must be a finite number >= 0"):
        CSMCGains(k_s=(1, 1, -1))
    with pytest.raises(ValueError, match=r"scalar or the 3 diagonal entries"):
        CSMCGains(lam=(1, 2))
    with pytest.raises(ValueError, match=r"PDGains\.kd\[0\] must be a finite number >= 0"):
        PDGains(kp=1.0, kd=(-1, 0, 0))


def test_thesis_gain_sets():
    g = ctl.ANFTSMC_THESIS
    assert (g.alpha, g.beta, g.eta, g.k1, g.k2, g.k) == (2.0, 1.8, 1.3, 9.0, 1.0, 250.0)
    assert (g.lambda0, g.lambda1, g.lambda2, g.b_hat0) == (0.01, 0.01, 0.01, (0.0, 0.0, 0.0))
    c = ctl.CSMC_THESIS
    np.testing.assert_allclose(c.k_pd, 250 * 0.0254**2)
    np.testing.assert_allclose(c.k_s, np.array([150, 150, 250]) * 0.0254**2)
    assert c.lam == (4.0, 4.0, 4.0)


def test_registry():
    assert set(ctl.NAMES) == {
        "csmc",
        "csmc-thesis",
        "rnftsmc",
        "anftsmc",
        "anftsmc-thesis",
        "anftsmc-norm",
        "pd",
        "computed-torque",
        "dob-csmc",
        "dob-anftsmc",
        "tde-nftsmc",
        "super-twisting",
        "tv-nftsmc",
    }
    for name in ctl.NAMES:
        c = ctl.get(name)
        assert isinstance(c, ctl.Controller)
        assert c.initial_state().shape == (c.n_states,)
    assert ctl.get("anftsmc").n_states == 9
    assert ctl.get("anftsmc-norm").n_states == 3
    with pytest.raises(ValueError, match=r"unknown controller 'smc'.*anftsmc-thesis"):
        ctl.get("smc")
    with pytest.raises(ValueError, match=r"adaptation must be one of"):
        ctl.ANFTSMC(adaptation="global")
    with pytest.raises(ValueError, match=r"CSMC needs CSMCGains"):
        ctl.CSMC(ctl.ANFTSMC_DEFAULT)  # type: ignore[arg-type]
