"""Controller gains: frozen dataclasses that check themselves.

Every gains class validates in ``__post_init__`` (the message names the gain, the value
and the allowed range) and flattens itself with :meth:`vector` into the float64 vector
that the compiled dispatcher :func:`deltarobot.control._law.control_law` reads (layouts
:data:`~deltarobot.control._kernels.PD`, ``CSMC`` and ``NFTSM``). Variants come from
:func:`dataclasses.replace`, which validates again. The class defaults are the tuned
sets; the named sets are in :mod:`deltarobot.control.gain_sets`.

Units are SI: joint errors in rad, sliding variables of the terminal surfaces in rad
(``s = e1 + k1 sig(e1)^α + k2 sig(e2)^β``), the CSMC surface in rad/s.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validate import nonnegative, positive, real
from . import _kernels as K
from .switching import Switching, check_switching

FloatArray = NDArray[np.float64]
Vec3Like = ArrayLike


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
    check = positive if strict else nonnegative
    out = tuple(check(v, f"{name}[{i}]") for i, v in enumerate(items))
    return (out[0], out[1], out[2])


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
        check_switching("CSMCGains.switching", self.switching)

    def vector(self) -> FloatArray:
        """Kernel gain vector, layout :data:`~deltarobot.control._kernels.CSMC`."""
        sw, swp = self.switching._codes()
        return K.CSMC.vector(lam=self.lam, k_pd=self.k_pd, k_s=self.k_s, sw=sw, sw_param=swp)


@dataclass(frozen=True)
class _NFTSMGains:
    """The surface, reaching and switching gains that RNFTSMC and ANFTSMC share
    (defaults: the tuned set), their checks and their kernel vector."""

    alpha: float = 2.0
    beta: float = 1.8
    k1: float = 9.0
    k2: float = 1.0
    k: float = 320.0
    eta: float = 40.0
    if TYPE_CHECKING:  # fields of the subclasses, after their own gains (field order)

        @property
        def switching(self) -> Switching: ...
        @property
        def e2_switching(self) -> Switching | None: ...

    def __post_init__(self) -> None:
        n = type(self).__name__
        b = real(self.beta, f"{n}.beta (β)", low=1.0, high=2.0, low_open=True, high_open=True)
        a = real(self.alpha, f"{n}.alpha (α)")
        if not a > b:
            raise ValueError(
                f"{n}.alpha (α) must be > beta = {b!r} (thesis eq. 4.24), got {self.alpha!r}"
            )
        object.__setattr__(self, "alpha", a)
        object.__setattr__(self, "beta", b)
        for name, label in (("k1", "k1"), ("k2", "k2"), ("k", "k"), ("eta", "eta (η)")):
            object.__setattr__(self, name, positive(getattr(self, name), f"{n}.{label}"))
        check_switching(f"{n}.switching", self.switching)
        if self.e2_switching is not None:
            check_switching(f"{n}.e2_switching", self.e2_switching)

    def _nonnegative(self, *names: str) -> None:
        for name in names:
            value = nonnegative(getattr(self, name), f"{type(self).__name__}.{name}")
            object.__setattr__(self, name, value)

    def _x(self) -> tuple[float, float, float]:
        """The known bounds b_i (RNFTSMC) or the adaptation rates λ_i (ANFTSMC)."""
        raise NotImplementedError

    @property
    def phi2(self) -> Switching:
        """The switching function used on e2 in the equivalent control."""
        return self.switching if self.e2_switching is None else self.e2_switching

    def vector(self) -> FloatArray:
        """Kernel gain vector, layout :data:`~deltarobot.control._kernels.NFTSM`."""
        x0, x1, x2 = self._x()
        sw, swp = self.switching._codes()
        sw2, swp2 = self.phi2._codes()
        return K.NFTSM.vector(
            alpha=self.alpha, beta=self.beta, k1=self.k1, k2=self.k2, k=self.k, eta=self.eta,
            x0=x0, x1=x1, x2=x2, sw=sw, sw_param=swp, sw2=sw2, sw2_param=swp2,
        )  # fmt: skip


@dataclass(frozen=True)
class RNFTSMCGains(_NFTSMGains):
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
        A gain is outside its range, or ``α <= β`` (the message names it).
    """

    b0: float = 9.5
    b1: float = 2.2
    b2: float = 2.8
    switching: Switching = field(default_factory=lambda: Switching.tanh(1e-3))
    e2_switching: Switching | None = None

    def __post_init__(self) -> None:
        super().__post_init__()
        self._nonnegative("b0", "b1", "b2")

    def _x(self) -> tuple[float, float, float]:
        return self.b0, self.b1, self.b2


@dataclass(frozen=True)
class ANFTSMCGains(_NFTSMGains):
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
        As :class:`RNFTSMCGains`, or ``b_hat0`` is not three estimates >= 0.
    """

    lambda0: float = 1.0
    lambda1: float = 1.0
    lambda2: float = 1.0
    b_hat0: tuple[float, float, float] = (0.0, 0.0, 0.0)
    switching: Switching = field(default_factory=lambda: Switching.tanh(1e-3))
    e2_switching: Switching | None = None

    def __post_init__(self) -> None:
        super().__post_init__()
        self._nonnegative("lambda0", "lambda1", "lambda2")
        n = type(self).__name__
        b0 = np.asarray(self.b_hat0, dtype=object)
        if b0.shape != (3,):
            raise ValueError(
                f"{n}.b_hat0 must hold the 3 initial estimates (b̂0, b̂1, b̂2), got {self.b_hat0!r}"
            )
        vals = tuple(nonnegative(v, f"{n}.b_hat0[{i}]") for i, v in enumerate(b0))
        object.__setattr__(self, "b_hat0", vals)

    def _x(self) -> tuple[float, float, float]:
        return self.lambda0, self.lambda1, self.lambda2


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
        object.__setattr__(self, "kp", _diag3("PDGains.kp", self.kp, strict=False))
        object.__setattr__(self, "kd", _diag3("PDGains.kd", self.kd, strict=False))

    def vector(self) -> FloatArray:
        """Kernel gain vector, layout :data:`~deltarobot.control._kernels.PD`."""
        return K.PD.vector(kp=self.kp, kd=self.kd)
