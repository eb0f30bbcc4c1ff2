"""Conventional sliding-mode control, thesis §4.2.1 (eq. 4.12-4.20)."""

from __future__ import annotations

from typing import ClassVar

from . import _kernels as K
from .base import CompiledController
from .gain_sets import CSMC_DEFAULT
from .gains import CSMCGains


class CSMC(CompiledController):
    """Conventional SMC: ``s = ė + Λ e``,
    ``τ = M0 q̈_r + C0 q̇_r + G0 - K_pd s - K_s φ(s)``.

    ``C0`` includes the viscous damping, so ``C0 q̇_r`` also covers the thesis's
    ``F q̇_r`` term. No internal states. ``gains``: a :class:`CSMCGains`, default
    :data:`~deltarobot.control.gain_sets.CSMC_DEFAULT`.
    """

    kind = K.KIND_CSMC
    name = "csmc"
    gains_type = CSMCGains
    default_gains: ClassVar[CSMCGains] = CSMC_DEFAULT
