"""The named gain sets: the thesis's published gains (read in SI) and the tuned defaults.

The readings of the thesis behind them are in docs/thesis-notes.md and
docs/thesis-readings.md; how the tuned sets were found is in docs/controllers.md.
"""

from __future__ import annotations

from ..units import INCH
from .gains import ANFTSMCGains, CSMCGains, PDGains, RNFTSMCGains
from .switching import Switching

#: kg·in² → kg·m² (0.0254²); used to rescale the thesis's CSMC gains to SI.
KG_IN2_TO_KG_M2 = INCH**2

#: Table 5.2 SMC row with K_pd and K_s rescaled kg·in² → kg·m² (docs/thesis-notes.md); Λ kept.
#: The thesis gives only c >= 1; we take c = 1, its lower bound (after rescaling K_s is
#: so small that c hardly matters: joint RMS 0.109 rad with c = 1, 0.102 with c = 100).
CSMC_THESIS = CSMCGains(
    lam=4.0,
    k_pd=250.0 * KG_IN2_TO_KG_M2,
    k_s=(150.0 * KG_IN2_TO_KG_M2, 150.0 * KG_IN2_TO_KG_M2, 250.0 * KG_IN2_TO_KG_M2),
    switching=Switching.arctan(1.0),
)

#: Default CSMC, tuned by `deltarobot tune thesis-circle-digital --controller csmc`
#: (differential evolution, 80 evaluations of 8 Monte Carlo samples: masses ±20 %,
#: payload 0-0.5 kg, disturbance phases ±π; docs/controllers.md): Λ = 169, K_pd = 5.25,
#: K_s = 0.885 with arctan(100 s). Tuned on the 1 kHz sampled loop, where a sharp CSMC
#: chatters (the former Λ = 20, K_s = 2 start: 3,300 N m/s), it is smooth in both modes.
CSMC_DEFAULT = CSMCGains()  # the class defaults are this tuned set

#: §5.8 / appendix E gains (α = 2, β = 1.8, η = 1.3, k1 = 9, k2 = 1, k = 250,
#: λ = 0.01, b̂(0) = 0) with tanh(·/ε); ε = 0.01 is our choice (the thesis gives none).
ANFTSMC_THESIS = ANFTSMCGains(
    alpha=2.0,
    beta=1.8,
    k1=9.0,
    k2=1.0,
    k=250.0,
    eta=1.3,
    lambda0=0.01,
    lambda1=0.01,
    lambda2=0.01,
    b_hat0=(0.0, 0.0, 0.0),
    switching=Switching.tanh(0.01),
)

#: Default ANFTSMC, tuned by `deltarobot tune thesis-circle-digital --controller
#: anftsmc-thesis --gains k,eta,epsilon` from the published gains (same samples and
#: budget as CSMC): k = 316, η = 38.7, ε = 9.96e-4, rounded; λ = 1. Tuned on the sampled
#: loop: the gains tuned on the continuous one (k = 165, η = 84, ε = 7.6e-4, joint RMS
#: 9e-5 rad) chatter at 11,000 N m/s when sampled at 1 kHz.
ANFTSMC_DEFAULT = ANFTSMCGains()  # the class defaults are this tuned set

#: RNFTSMC with the bounds commented out in appendix E (b0 = 9.5, b1 = 2.2, b2 = 2.8)
#: and the default ANFTSMC's k, η and ε.
RNFTSMC_DEFAULT = RNFTSMCGains()  # the class defaults

#: PD with gravity compensation [N m/rad], [N m s/rad]: ω ≈ 36 rad/s, ζ ≈ 1 on ~0.08 kg m².
PD_DEFAULT = PDGains(kp=100.0, kd=6.0)

#: Computed torque [1/s²], [1/s]: critically damped at ω = 30 rad/s.
COMPUTED_TORQUE_DEFAULT = PDGains(kp=900.0, kd=60.0)
