"""Conventional sliding-mode control, thesis §4.2.1 (eq. 4.12-4.20)."""

from __future__ import annotations

from . import _kernels as K
from .base import CompiledController
from .gains import CSMC_DEFAULT, CSMCGains


class CSMC(CompiledController):
    """Conventional SMC: ``s = ė + Λ e``,
    ``τ = M0 q̈_r + C0 q̇_r + G0 - K_pd s - K_s φ(s)``.

    ``C0`` includes the viscous damping, so ``C0 q̇_r`` also covers the thesis's
    ``F q̇_r`` term. No internal states.

    Parameters
    ----------
    gains : CSMCGains, optional
        Default :data:`deltarobot.control.gains.CSMC_DEFAULT`.

    Raises
    ------
    ValueError
        ``gains`` is not a :class:`CSMCGains`.
    """

    kind = K.KIND_CSMC
    name = "csmc"

    def __init__(self, gains: CSMCGains = CSMC_DEFAULT) -> None:
        if not isinstance(gains, CSMCGains):
            raise ValueError(f"CSMC needs CSMCGains, got {type(gains).__name__}")
        super().__init__(gains)
