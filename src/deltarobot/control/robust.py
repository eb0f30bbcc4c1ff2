"""Controllers beyond the thesis, for a real drive (docs/controllers.md, "Beyond the
thesis"): CSMC and ANFTSMC on an extended state observer, TDE with NFTSM, super-twisting
and ANFTSMC on a time-varying surface. Each is a compiled controller with a gains
dataclass from :mod:`deltarobot.control.robust_gains`."""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from . import _kernels as K
from .base import CompiledController, FloatArray, ReferenceSample
from .nftsmc import ANFTSMC
from .robust_gains import (
    DOBANFTSMCGains,
    DOBCSMCGains,
    SuperTwistingGains,
    TDENFTSMCGains,
    TVNFTSMCGains,
)
from .smc import CSMC

_OBSERVER_NAMES = tuple(f"{v}_{j}" for v in ("q_hat", "dq_hat", "f_hat") for j in (1, 2, 3))


def _observer_start(q0: FloatArray) -> FloatArray:
    """The observer at rest on the first measurement: ``[q0, 0, 0]`` (9,)."""
    return np.concatenate([np.asarray(q0, dtype=float), np.zeros(6)])


class DOBCSMC(CSMC):
    """CSMC on an extended state observer: ``τ = CSMC(q, q̇̂) - M0 f̂``; states the
    observer's ``[q̂, q̇̂, f̂]``. ``gains``: a :class:`DOBCSMCGains`."""

    kind = K.KIND_DOB_CSMC
    name = "dob-csmc"
    gains_type = DOBCSMCGains
    default_gains: ClassVar[DOBCSMCGains] = DOBCSMCGains()

    @property
    def state_names(self) -> tuple[str, ...]:
        """The observer's ``q_hat_1 .. f_hat_3``."""
        return _OBSERVER_NAMES

    def initial_state_at(self, q0: FloatArray, ref0: ReferenceSample) -> FloatArray:
        """The observer on the first measurement ``q0``, at rest, with ``f̂ = 0``."""
        return _observer_start(q0)


class _ExtendedANFTSMC(ANFTSMC):
    """An ANFTSMC variant: per-joint adaptation, its 9 estimates b̂ first, then
    ``extra_names`` states of its own, which :meth:`extra_start` gives at the start."""

    extra_names: ClassVar[tuple[str, ...]]

    def __init__(self, gains: Any = None) -> None:
        super().__init__(self.default_gains if gains is None else gains)
        self.kind = type(self).kind  # ANFTSMC's per-joint kind would stand otherwise

    @property
    def state_names(self) -> tuple[str, ...]:
        """``b0_hat_1 .. b2_hat_3``, then :attr:`extra_names`."""
        return super().state_names + self.extra_names

    def initial_state(self) -> FloatArray:
        """``b̂(0)``, then zeros for the extra states; see :meth:`initial_state_at`."""
        return np.concatenate([super().initial_state(), np.zeros(len(self.extra_names))])

    def initial_state_at(self, q0: FloatArray, ref0: ReferenceSample) -> FloatArray:
        """``b̂(0)``, then :meth:`extra_start` for a start at rest on ``q0``."""
        return np.concatenate([super().initial_state(), self.extra_start(q0, ref0)])

    def extra_start(self, q0: FloatArray, ref0: ReferenceSample) -> FloatArray:
        """The extra states at a start at rest on ``q0`` (3,) [rad]."""
        raise NotImplementedError

    def options(self) -> dict[str, object]:
        """No options: the adaptation is per joint."""
        return {}

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.gains!r})"


class DOBANFTSMC(_ExtendedANFTSMC):
    """ANFTSMC (per-joint adaptation) on an extended state observer:
    ``τ = ANFTSMC(q, q̇̂) - M0 f̂``; states the 9 estimates b̂, then the observer's
    ``[q̂, q̇̂, f̂]``. ``gains``: a :class:`DOBANFTSMCGains`."""

    kind = K.KIND_DOB_ANFTSMC
    name = "dob-anftsmc"
    gains_type = DOBANFTSMCGains
    default_gains: ClassVar[DOBANFTSMCGains] = DOBANFTSMCGains()
    extra_names = _OBSERVER_NAMES

    def extra_start(self, q0: FloatArray, ref0: ReferenceSample) -> FloatArray:
        """The observer on ``q0`` at rest."""
        return _observer_start(q0)


class TVNFTSMC(_ExtendedANFTSMC):
    """ANFTSMC (per-joint adaptation) on a time-varying surface that starts at the
    initial errors and shrinks to the nominal one; states the 9 estimates b̂, then
    ``[e1(0) (3), e2(0) (3)]``. ``gains``: a :class:`TVNFTSMCGains`."""

    kind = K.KIND_TV_NFTSMC
    name = "tv-nftsmc"
    gains_type = TVNFTSMCGains
    default_gains: ClassVar[TVNFTSMCGains] = TVNFTSMCGains()
    extra_names = tuple(f"{v}_0_{j}" for v in ("e1", "e2") for j in (1, 2, 3))

    def extra_start(self, q0: FloatArray, ref0: ReferenceSample) -> FloatArray:
        """The errors at rest on ``q0``: ``q0 - q_d(0)``, ``-q̇_d(0)``."""
        return np.concatenate([np.asarray(q0, dtype=float) - ref0.q, -ref0.dq])


class TDENFTSMC(CompiledController):
    """Time-delay estimation with NFTSM, a sampled controller: ``τ = M̄ u + Ĥ`` with
    ``Ĥ`` the previous sample's torque less ``M̄`` times the acceleration differenced
    from the measured rates; states ``[q̇_prev, τ_prev, Ĥ, started]``.
    ``gains``: a :class:`TDENFTSMCGains`."""

    kind = K.KIND_TDE_NFTSMC
    name = "tde-nftsmc"
    gains_type = TDENFTSMCGains
    default_gains: ClassVar[TDENFTSMCGains] = TDENFTSMCGains()
    sampled_only = True

    @property
    def state_names(self) -> tuple[str, ...]:
        """``dq_prev_1 .. h_hat_3``, ``started``."""
        names = tuple(f"{v}_{j}" for v in ("dq_prev", "tau_prev", "h_hat") for j in (1, 2, 3))
        return (*names, "started")


class SuperTwisting(CompiledController):
    """Super-twisting on ``s = ė + Λ e``; states the integral terms ``w`` (3).
    ``gains``: a :class:`SuperTwistingGains`."""

    kind = K.KIND_SUPER_TWISTING
    name = "super-twisting"
    gains_type = SuperTwistingGains
    default_gains: ClassVar[SuperTwistingGains] = SuperTwistingGains()

    @property
    def state_names(self) -> tuple[str, ...]:
        """``w_1 .. w_3`` [rad/s²]."""
        return ("w_1", "w_2", "w_3")
