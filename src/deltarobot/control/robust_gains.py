"""Gains of the controllers beyond the thesis (docs/controllers.md, "Beyond the thesis").

Each is a frozen dataclass that checks itself (the message names the gain, the value and
the allowed range) and flattens into the kernel's vector (layouts in
:mod:`deltarobot.control._robust_kernels` and ``TV_NFTSM`` in ``_kernels``). The observer
and time-varying variants extend the thesis's gains classes with their own fields, so
every base gain keeps its meaning; the class defaults are the tuned sets.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from .._validate import nonnegative, positive
from . import _kernels as K
from . import _robust_kernels as RK
from .gains import ANFTSMCGains, CSMCGains, FloatArray, Vec3Like, _diag3, _NFTSMGains
from .switching import Switching


class _Appended:
    """Gains that extend a base gains class (the next class in the MRO) with trailing
    scalars, each > 0: named in ``APPENDED`` as ``(field, label, unit)``, checked after
    the base's own checks and appended to its kernel vector in that order (the layouts
    in :data:`LAYOUTS`)."""

    APPENDED: ClassVar[tuple[tuple[str, str, str], ...]] = ()

    def __post_init__(self) -> None:
        super().__post_init__()  # type: ignore[misc]
        for name, label, unit in self.APPENDED:
            value = positive(getattr(self, name), f"{type(self).__name__}.{label}", unit=unit)
            object.__setattr__(self, name, value)

    def vector(self) -> FloatArray:
        """The base's kernel vector, then the appended scalars."""
        base = super().vector()  # type: ignore[misc]
        return np.concatenate([base, [getattr(self, name) for name, _, _ in self.APPENDED]])


_OBSERVER = (("observer_bandwidth", "observer_bandwidth (ω_o)", "rad/s"),)


@dataclass(frozen=True)
class DOBCSMCGains(_Appended, CSMCGains):
    """CSMC on an extended state observer: the CSMC gains and ``observer_bandwidth``.

    Parameters
    ----------
    lam, k_pd, k_s, switching
        As :class:`~deltarobot.control.CSMCGains`, with the observer's rate q̇̂ in
        ``s = ė + Λ e``.
    observer_bandwidth : float
        ω_o > 0 [rad/s]: the observer's three poles at ``-ω_o``. Sampled at period T,
        forward Euler keeps the observer stable for ``ω_o T < 2``.

    Raises
    ------
    ValueError
        A gain is outside its range (the message names it).
    """

    lam: Vec3Like = 63.4
    k_pd: Vec3Like = 4.98
    k_s: Vec3Like = 0.05
    observer_bandwidth: float = 74.4
    APPENDED = _OBSERVER


@dataclass(frozen=True)
class DOBANFTSMCGains(_Appended, ANFTSMCGains):
    """ANFTSMC on an extended state observer: the ANFTSMC gains and
    ``observer_bandwidth`` (as :class:`DOBCSMCGains`).

    Raises
    ------
    ValueError
        A gain is outside its range (the message names it).
    """

    k: float = 415.0
    eta: float = 0.521
    lambda0: float = 0.0
    lambda1: float = 0.0
    lambda2: float = 0.0
    switching: Switching = field(default_factory=lambda: Switching.tanh(1e-3))
    observer_bandwidth: float = 103.5
    APPENDED = _OBSERVER


@dataclass(frozen=True)
class TVNFTSMCGains(_Appended, ANFTSMCGains):
    """ANFTSMC on a time-varying surface: the ANFTSMC gains and ``tv_time``.

    The errors are taken from a reference shifted by ``ψ(t) = (e0 + (ė0 + e0/τ) t)
    e^(-t/τ)``, which starts at the initial errors (``e0``, ``ė0``), so the run starts on
    the surface (no reaching phase), and decays to 0 (the nominal surface).

    Parameters
    ----------
    tv_time : float
        τ > 0 [s], the shift's time constant.

    Raises
    ------
    ValueError
        A gain is outside its range (the message names it).
    """

    k: float = 127.0
    eta: float = 3.0
    switching: Switching = field(default_factory=lambda: Switching.tanh(7.5e-4))
    tv_time: float = 0.1
    APPENDED = (("tv_time", "tv_time (τ)", "s"),)


@dataclass(frozen=True)
class TDENFTSMCGains(_NFTSMGains):
    """Time-delay estimation with NFTSM: ``τ = M̄ u + Ĥ``.

    Parameters
    ----------
    alpha, beta, k1, k2, k, eta, switching, e2_switching
        As :class:`~deltarobot.control.RNFTSMCGains`; the switching gain is η alone (the
        estimate Ĥ stands for the bounds).
    m_bar : None, float or (3,)
        M̄ [kg m²]: None for the controller model's M0(q), else a constant
        diagonal, each > 0. TDE is stable while ``‖I - M⁻¹ M̄‖ < 1``: M̄ below twice
        the true inertia (the drive's reflected rotor included).
    filter_hz : float
        Cut-off [Hz] of the first-order low-pass on Ĥ, >= 0 (0: none).

    Raises
    ------
    ValueError
        A gain is outside its range (the message names it).
    """

    k: float = 441.0
    eta: float = 1.0
    m_bar: Vec3Like | None = 0.00614
    filter_hz: float = 58.4
    switching: Switching = field(default_factory=lambda: Switching.tanh(1e-3))
    e2_switching: Switching | None = None

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.m_bar is not None:
            object.__setattr__(
                self, "m_bar", _diag3("TDENFTSMCGains.m_bar (M̄)", self.m_bar, strict=True)
            )
        object.__setattr__(
            self, "filter_hz", nonnegative(self.filter_hz, "TDENFTSMCGains.filter_hz")
        )

    def _x(self) -> tuple[float, float, float]:
        return 0.0, 0.0, 0.0

    def vector(self) -> FloatArray:
        """Kernel gain vector, layout :data:`~deltarobot.control._robust_kernels.TDE_NFTSM`."""
        m_bar = (0.0, 0.0, 0.0) if self.m_bar is None else self.m_bar
        return np.concatenate([super().vector(), m_bar, [self.filter_hz]])


def levant_condition(k1: float, k2: float, rate: float) -> bool:
    """Levant's (1993) sufficient condition for the super-twisting algorithm to reach
    ``s = ṡ = 0`` in finite time under a perturbation whose rate is bounded by ``rate``
    [rad/s³]: ``k2 > rate`` and ``k1² >= 4 rate (k2 + rate) / (k2 - rate)``."""
    return k2 > rate and k1 * k1 >= 4.0 * rate * (k2 + rate) / (k2 - rate)


@dataclass(frozen=True)
class SuperTwistingGains:
    """Super-twisting (second-order sliding mode) on ``s = ė + Λ e``.

    ``a = q̈_d - Λ ė - k1 |s|^½ sign(s) - k s + w``, ``ẇ = -k2 sign(s)``,
    ``τ = M0 a + C0 q̇ + G0``: the control is continuous (the discontinuity is under the
    integral). Diagonal gains as a scalar or three entries.

    Parameters
    ----------
    lam : float or (3,)
        Λ > 0 [1/s].
    k1 : float or (3,)
        k1 > 0 [rad^½ s^-3/2].
    k2 : float or (3,)
        k2 > 0 [rad/s³].
    k : float or (3,)
        k >= 0 [1/s], a linear term on s.
    disturbance_rate : float
        L >= 0 [rad/s³], the bound on the rate of the lumped perturbation (as an
        acceleration) that the gains are designed for; each joint's (k1, k2) must meet
        :func:`levant_condition` for it.

    Raises
    ------
    ValueError
        A gain is outside its range, or (k1, k2) do not meet the condition for L.
    """

    lam: Vec3Like = 4.45
    k1: Vec3Like = 14.9
    k2: Vec3Like = 151.0
    k: Vec3Like = 20.0
    disturbance_rate: float = 20.0

    def __post_init__(self) -> None:
        n = "SuperTwistingGains"
        k1s = _diag3(f"{n}.k1", self.k1, strict=True)
        k2s = _diag3(f"{n}.k2", self.k2, strict=True)
        object.__setattr__(self, "lam", _diag3(f"{n}.lam (Λ)", self.lam, strict=True))
        object.__setattr__(self, "k1", k1s)
        object.__setattr__(self, "k2", k2s)
        object.__setattr__(self, "k", _diag3(f"{n}.k", self.k, strict=False))
        rate = nonnegative(self.disturbance_rate, f"{n}.disturbance_rate (L)")
        object.__setattr__(self, "disturbance_rate", rate)
        for j, (k1, k2) in enumerate(zip(k1s, k2s, strict=True)):
            if not levant_condition(k1, k2, rate):
                need_k1 = (
                    math.sqrt(4.0 * rate * (k2 + rate) / (k2 - rate)) if k2 > rate else math.inf
                )
                raise ValueError(
                    f"{n}: joint {j}'s k1 = {k1!r}, k2 = {k2!r} do not meet Levant's condition "
                    f"for disturbance_rate L = {rate!r} rad/s³: k2 > L and k1 >= "
                    f"{need_k1:.4g} (k1² >= 4L(k2 + L)/(k2 - L))"
                )

    def vector(self) -> FloatArray:
        """Kernel gain vector, layout :data:`~deltarobot.control._robust_kernels.STA`."""
        return RK.STA.vector(lam=self.lam, k1=self.k1, k2=self.k2, k=self.k)


#: the kernel layouts each gains class fills (tests check their sizes)
LAYOUTS = {
    DOBCSMCGains: RK.DOB_CSMC,
    DOBANFTSMCGains: RK.DOB_NFTSM,
    TVNFTSMCGains: K.TV_NFTSM,
    TDENFTSMCGains: RK.TDE_NFTSM,
    SuperTwistingGains: RK.STA,
}
