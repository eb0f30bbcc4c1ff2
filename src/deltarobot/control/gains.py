"""Controller gains: frozen dataclasses that check themselves, and the named gain sets.

Every gains class validates in ``__post_init__`` (the message names the gain, the value
and the allowed range) and flattens itself with :meth:`vector` into the float64 vector
that the compiled kernel :func:`deltarobot.control._kernels.control_law` reads. Variants
come from :func:`dataclasses.replace`, which validates again.

Units are SI: joint errors in rad, sliding variables of the terminal surfaces in rad
(``s = e1 + k1 sig(e1)^α + k2 sig(e2)^β``), the CSMC surface in rad/s.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _kernels as K

FloatArray = NDArray[np.float64]
Vec3Like = ArrayLike

#: kg·in² → kg·m² (0.0254²); used to rescale the thesis's CSMC gains to SI.
KG_IN2_TO_KG_M2 = 0.0254**2


class SwitchingKind(enum.IntEnum):
    """Which function stands in for ``sign`` (the value is the kernel's code)."""

    SIGN = K.SW_SIGN
    """``sign(x)``, with ``sign(0) = 0`` (thesis eq. 4.8)."""
    SATURATION = K.SW_SATURATION
    """``sat(x / Φ)``: linear inside the boundary layer ``|x| < Φ``, ±1 outside."""
    TANH = K.SW_TANH
    """``tanh(x / ε)`` (thesis Remark 4, §5.8)."""
    ARCTAN = K.SW_ARCTAN
    """``arctan(c x)``, ranging over (-π/2, π/2) as written in thesis §4.2.1."""


@dataclass(frozen=True)
class Switching:
    """A switching function: the kind and its one parameter.

    Build it with :meth:`sign`, :meth:`saturation`, :meth:`tanh` or :meth:`arctan`.

    Parameters
    ----------
    kind : SwitchingKind
    parameter : float
        Ignored for ``SIGN``; the boundary-layer width Φ > 0 for ``SATURATION`` and
        ε > 0 for ``TANH`` (both in the units of the switched variable); the slope
        ``c >= 1`` for ``ARCTAN`` (per unit of the switched variable, thesis §4.2.1).

    Raises
    ------
    ValueError
        The kind is unknown or the parameter is outside its range.
    """

    kind: SwitchingKind
    parameter: float = 0.0

    def __post_init__(self) -> None:
        try:
            kind = SwitchingKind(self.kind)
        except ValueError:
            raise ValueError(
                f"Switching.kind must be one of {[k.name for k in SwitchingKind]}, "
                f"got {self.kind!r}"
            ) from None
        object.__setattr__(self, "kind", kind)
        p = _finite("Switching.parameter", self.parameter)
        object.__setattr__(self, "parameter", p)
        if kind is SwitchingKind.SATURATION and not p > 0.0:
            raise ValueError(f"saturation boundary-layer width must be > 0, got {p!r}")
        if kind is SwitchingKind.TANH and not p > 0.0:
            raise ValueError(f"tanh switching ε must be > 0, got {p!r}")
        if kind is SwitchingKind.ARCTAN and not p >= 1.0:
            raise ValueError(f"arctan switching slope c must be >= 1 (thesis §4.2.1), got {p!r}")

    @classmethod
    def sign(cls) -> Switching:
        """The discontinuous ``sign``."""
        return cls(SwitchingKind.SIGN, 0.0)

    @classmethod
    def saturation(cls, width: float) -> Switching:
        """``sat(x / width)``, boundary layer of half-width ``width``."""
        return cls(SwitchingKind.SATURATION, width)

    @classmethod
    def tanh(cls, epsilon: float) -> Switching:
        """``tanh(x / epsilon)``."""
        return cls(SwitchingKind.TANH, epsilon)

    @classmethod
    def arctan(cls, c: float) -> Switching:
        """``arctan(c x)``."""
        return cls(SwitchingKind.ARCTAN, c)

    def __call__(self, x: Any) -> FloatArray:
        """Evaluate element-wise on an array (NumPy, for plotting and tests)."""
        x = np.asarray(x, dtype=float)
        if self.kind is SwitchingKind.SIGN:
            return np.sign(x)
        if self.kind is SwitchingKind.SATURATION:
            return np.clip(x / self.parameter, -1.0, 1.0)
        if self.kind is SwitchingKind.TANH:
            return np.tanh(x / self.parameter)
        return np.arctan(self.parameter * x)

    def _codes(self) -> tuple[float, float]:
        return float(int(self.kind)), float(self.parameter)


def _finite(name: str, value: Any) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number, got {value!r}") from None
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return v


def _positive(name: str, value: Any) -> float:
    v = _finite(name, value)
    if not v > 0.0:
        raise ValueError(f"{name} must be > 0, got {value!r}")
    return v


def _nonnegative(name: str, value: Any) -> float:
    v = _finite(name, value)
    if not v >= 0.0:
        raise ValueError(f"{name} must be >= 0, got {value!r}")
    return v


def _diag3(name: str, value: Any, *, strict: bool) -> tuple[float, float, float]:
    """A scalar or three diagonal entries -> a tuple of three checked floats."""
    arr = np.asarray(value, dtype=object)
    if arr.ndim == 0:
        items = [value] * 3
    elif arr.shape == (3,):
        items = list(arr)
    else:
        raise ValueError(
            f"{name} must be a scalar or the 3 diagonal entries, got shape {arr.shape}"
        )
    check = _positive if strict else _nonnegative
    out = tuple(check(f"{name}[{i}]", v) for i, v in enumerate(items))
    return (out[0], out[1], out[2])


def _switching(name: str, value: Any) -> Switching:
    if not isinstance(value, Switching):
        raise ValueError(f"{name} must be a Switching (e.g. Switching.tanh(0.01)), got {value!r}")
    return value


@dataclass(frozen=True)
class CSMCGains:
    """Conventional sliding-mode control (thesis eq. 4.12-4.20).

    ``s = ė + Λ e``, ``τ = M0 q̈_r + C0 q̇_r + G0 - K_pd s - K_s φ(s)`` with
    ``q̇_r = q̇_d - Λ e`` and ``q̈_r = q̈_d - Λ ė``. Diagonal gains are given as a scalar
    (the same on every joint) or three entries.

    Parameters
    ----------
    lam : float or (3,)
        Λ, surface slopes [1/s], each > 0.
    k_pd : float or (3,)
        K_pd, the linear gain on s [N m s/rad], each >= 0.
    k_s : float or (3,)
        K_s, the switching gain [N m], each >= 0 (``K_s φ`` peaks at ``K_s π/2``
        with ``arctan``).
    switching : Switching
        φ; default ``arctan(100 s)``.

    Raises
    ------
    ValueError
        A gain is outside its range (the message names it).
    """

    lam: Vec3Like = 170.0
    k_pd: Vec3Like = 5.25
    k_s: Vec3Like = 0.885
    switching: Switching = field(default_factory=lambda: Switching.arctan(100.0))

    def __post_init__(self) -> None:
        object.__setattr__(self, "lam", _diag3("CSMCGains.lam (Λ)", self.lam, strict=True))
        object.__setattr__(self, "k_pd", _diag3("CSMCGains.k_pd", self.k_pd, strict=False))
        object.__setattr__(self, "k_s", _diag3("CSMCGains.k_s", self.k_s, strict=False))
        _switching("CSMCGains.switching", self.switching)

    def vector(self) -> FloatArray:
        """Kernel gain vector, layout ``_kernels.CS_*``, shape (``CS_N``,)."""
        v = np.zeros(K.CS_N)
        v[K.CS_LAM : K.CS_LAM + 3] = self.lam
        v[K.CS_KPD : K.CS_KPD + 3] = self.k_pd
        v[K.CS_KS : K.CS_KS + 3] = self.k_s
        v[K.CS_SW], v[K.CS_SWP] = self.switching._codes()
        return v


def _check_nftsm_surface(cls: str, alpha: Any, beta: Any, k1: Any, k2: Any) -> tuple:
    b = _finite(f"{cls}.beta (β)", beta)
    if not 1.0 < b < 2.0:
        raise ValueError(f"{cls}.beta (β) must be in (1, 2) (thesis eq. 4.24), got {beta!r}")
    a = _finite(f"{cls}.alpha (α)", alpha)
    if not a > b:
        raise ValueError(f"{cls}.alpha (α) must be > beta = {b!r} (thesis eq. 4.24), got {alpha!r}")
    return a, b, _positive(f"{cls}.k1", k1), _positive(f"{cls}.k2", k2)


class _NFTSMSwitching:
    """What RNFTSMC and ANFTSMC gains share besides their fields."""

    switching: Switching
    e2_switching: Switching | None

    @property
    def phi2(self) -> Switching:
        """The switching function used on e2 in the equivalent control."""
        return self.switching if self.e2_switching is None else self.e2_switching


def _check_nftsm_common(g: Any) -> str:
    """Validate (and store as floats) the surface, reaching and switching gains shared by
    RNFTSMC and ANFTSMC; returns the class name for further messages."""
    n = type(g).__name__
    a, b, k1, k2 = _check_nftsm_surface(n, g.alpha, g.beta, g.k1, g.k2)
    for name, val in (("alpha", a), ("beta", b), ("k1", k1), ("k2", k2)):
        object.__setattr__(g, name, val)
    object.__setattr__(g, "k", _positive(f"{n}.k", g.k))
    object.__setattr__(g, "eta", _positive(f"{n}.eta (η)", g.eta))
    _switching(f"{n}.switching", g.switching)
    if g.e2_switching is not None:
        _switching(f"{n}.e2_switching", g.e2_switching)
    return n


@dataclass(frozen=True)
class RNFTSMCGains(_NFTSMSwitching):
    """Robust nonsingular fast terminal SMC with known bounds (thesis eq. 4.24-4.30).

    ``s = e1 + k1 |e1|^α sign(e1) + k2 |e2|^β sign(e2)``;
    ``τ = M0 q̈_d + C0 q̇ + G0 - M0/(β k2) |e2|^(2-β) (1 + α k1 |e1|^(α-1)) φ2(e2)
    - M0 [k s + (b0 + b1 |q| + b2 |q̇|² + η) φ(s)]`` (the switching term without q̈_d,
    the reading of eq. 4.42 for the slip in eq. 4.29).

    Parameters
    ----------
    alpha, beta : float
        Exponents, ``1 < β < 2`` and ``α > β``.
    k1 [rad^(1-α)], k2 [s^β rad^(1-β)], k [1/s²] : float, each > 0
        Surface weights and the linear reaching gain (``k`` acts on s through M0:
        sampled at 1 kHz, ``k · dt`` must stay well below 2).
    eta : float
        η > 0, the margin in the switching gain [rad/s²].
    b0 [rad/s²], b1 [1/s²], b2 [1/rad] : float, each >= 0
        Known bound ``|D1| <= b0 + b1 |q| + b2 |q̇|²`` on the lumped uncertainty
        expressed as an acceleration (eq. 4.6).
    switching : Switching
        φ on s; default ``tanh(s / 0.001)``.
    e2_switching : Switching or None
        φ2 on e2 in the equivalent control; ``None`` (default) uses ``switching``, as
        §5.8 writes ``tanh(e2/ε)`` there. ``Switching.sign()`` gives eq. 4.28 exactly.

    Raises
    ------
    ValueError
        A gain is outside its range (the message names it).
    """

    alpha: float = 2.0
    beta: float = 1.8
    k1: float = 9.0
    k2: float = 1.0
    k: float = 320.0
    eta: float = 40.0
    b0: float = 9.5
    b1: float = 2.2
    b2: float = 2.8
    switching: Switching = field(default_factory=lambda: Switching.tanh(1e-3))
    e2_switching: Switching | None = None

    def __post_init__(self) -> None:
        n = _check_nftsm_common(self)
        for name in ("b0", "b1", "b2"):
            object.__setattr__(self, name, _nonnegative(f"{n}.{name}", getattr(self, name)))

    def vector(self) -> FloatArray:
        """Kernel gain vector, layout ``_kernels.NF_*``, shape (``NF_N``,)."""
        return _nf_vector(self, self.b0, self.b1, self.b2)


@dataclass(frozen=True)
class ANFTSMCGains(_NFTSMSwitching):
    """Adaptive NFTSMC (thesis eq. 4.42-4.46): RNFTSMC with estimated bounds b̂.

    Per joint j (default), with ``w_j = |s_j| |e2_j|^(β-1)``:
    ``ḃ0_j = λ0 w_j``, ``ḃ1_j = λ1 w_j |q_j|``, ``ḃ2_j = λ2 w_j q̇_j²`` (eq. 4.44-4.46
    write λ0 in all three; we read λ0, λ1, λ2). The appendix-E option uses norms.

    Parameters
    ----------
    alpha, beta, k1, k2, k, eta : float
        As :class:`RNFTSMCGains`.
    lambda0, lambda1, lambda2 : float
        Adaptation rates λ_i >= 0 (0 freezes that estimate).
    b_hat0 : (3,) floats
        Initial estimates ``(b̂0(0), b̂1(0), b̂2(0))``, each >= 0, the same on every joint.
    switching, e2_switching : Switching
        As :class:`RNFTSMCGains`.

    Raises
    ------
    ValueError
        A gain is outside its range (the message names it).
    """

    alpha: float = 2.0
    beta: float = 1.8
    k1: float = 9.0
    k2: float = 1.0
    k: float = 320.0
    eta: float = 40.0
    lambda0: float = 1.0
    lambda1: float = 1.0
    lambda2: float = 1.0
    b_hat0: tuple[float, float, float] = (0.0, 0.0, 0.0)
    switching: Switching = field(default_factory=lambda: Switching.tanh(1e-3))
    e2_switching: Switching | None = None

    def __post_init__(self) -> None:
        n = _check_nftsm_common(self)
        for name in ("lambda0", "lambda1", "lambda2"):
            object.__setattr__(self, name, _nonnegative(f"{n}.{name}", getattr(self, name)))
        b0 = np.asarray(self.b_hat0, dtype=object)
        if b0.shape != (3,):
            raise ValueError(
                f"{n}.b_hat0 must hold the 3 initial estimates (b̂0, b̂1, b̂2), got {self.b_hat0!r}"
            )
        vals = tuple(_nonnegative(f"{n}.b_hat0[{i}]", v) for i, v in enumerate(b0))
        object.__setattr__(self, "b_hat0", vals)

    def vector(self) -> FloatArray:
        """Kernel gain vector, layout ``_kernels.NF_*``, shape (``NF_N``,)."""
        return _nf_vector(self, self.lambda0, self.lambda1, self.lambda2)


def _nf_vector(g: RNFTSMCGains | ANFTSMCGains, x0: float, x1: float, x2: float) -> FloatArray:
    v = np.zeros(K.NF_N)
    v[K.NF_ALPHA] = g.alpha
    v[K.NF_BETA] = g.beta
    v[K.NF_K1] = g.k1
    v[K.NF_K2] = g.k2
    v[K.NF_K] = g.k
    v[K.NF_ETA] = g.eta
    # known bounds b_i (RNFTSMC) or adaptation rates λ_i (ANFTSMC)
    v[K.NF_X0], v[K.NF_X1], v[K.NF_X2] = x0, x1, x2
    v[K.NF_SW], v[K.NF_SWP] = g.switching._codes()
    v[K.NF_SW2], v[K.NF_SWP2] = g.phi2._codes()
    return v


@dataclass(frozen=True)
class PDGains:
    """Diagonal PD gains for the baselines.

    Parameters
    ----------
    kp : float or (3,)
        Proportional gains, each >= 0: [N m/rad] for PD with gravity compensation,
        [1/s²] for computed torque.
    kd : float or (3,)
        Derivative gains, each >= 0: [N m s/rad] for PD, [1/s] for computed torque.

    Raises
    ------
    ValueError
        A gain is negative, not finite or of the wrong shape.
    """

    kp: Vec3Like
    kd: Vec3Like

    def __post_init__(self) -> None:
        object.__setattr__(self, "kp", _diag3(f"{type(self).__name__}.kp", self.kp, strict=False))
        object.__setattr__(self, "kd", _diag3(f"{type(self).__name__}.kd", self.kd, strict=False))

    def vector(self) -> FloatArray:
        """Kernel gain vector, layout ``_kernels.PD_*``, shape (``PD_N``,)."""
        v = np.zeros(K.PD_N)
        v[K.PD_KP : K.PD_KP + 3] = self.kp
        v[K.PD_KD : K.PD_KD + 3] = self.kd
        return v


# ---------------------------------------------------------------------------------------
# named gain sets

#: Table 5.2 SMC row with K_pd and K_s rescaled kg·in² → kg·m² (THESIS-NOTES); Λ kept.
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
