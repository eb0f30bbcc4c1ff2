"""Nonsingular fast terminal sliding-mode control, thesis §4.2.2 (eq. 4.24-4.46).

Surface (eq. 4.24), per joint, ``e1 = q - q_d``, ``e2 = q̇ - q̇_d``::

    s = e1 + k1 |e1|^α sign(e1) + k2 |e2|^β sign(e2)

Control (eq. 4.43, with the switching term of eq. 4.42, i.e. without eq. 4.29's q̈_d)::

    τ = M0 q̈_d + C0 q̇ + G0 - M0/(β k2) |e2|^(2-β) (1 + α k1 |e1|^(α-1)) φ2(e2)
        - M0 [k s + ρ φ(s)],     ρ = b0 + b1 |q| + b2 |q̇|² + η

with known ``b_i`` (RNFTSMC) or adapted estimates ``b̂_i`` (ANFTSMC).
"""

from __future__ import annotations

import enum
from typing import ClassVar

import numpy as np

from . import _kernels as K
from .base import CompiledController, FloatArray
from .gain_sets import ANFTSMC_DEFAULT, RNFTSMC_DEFAULT
from .gains import ANFTSMCGains, RNFTSMCGains


class RNFTSMC(CompiledController):
    """Robust NFTSMC with known uncertainty bounds (eq. 4.30). No internal states.

    ``gains``: a :class:`RNFTSMCGains`, default
    :data:`~deltarobot.control.gain_sets.RNFTSMC_DEFAULT`.
    """

    kind = K.KIND_RNFTSMC
    name = "rnftsmc"
    gains_type = RNFTSMCGains
    default_gains: ClassVar[RNFTSMCGains] = RNFTSMC_DEFAULT


class Adaptation(enum.Enum):
    """How ANFTSMC adapts its bound estimates."""

    PER_JOINT = "per-joint"
    """§4.2.2.2 read per joint: b̂0, b̂1, b̂2 for each joint (9 states)."""
    NORM = "norm"
    """Appendix E: one b̂0, b̂1, b̂2 for the robot from vector norms (3 states),
    with ``w = ‖s‖ ‖e2‖^(β-1)``: ``ḃ0 = λ0 w``, ``ḃ1 = λ1 w ‖q‖``, ``ḃ2 = λ2 w ‖q̇‖²``,
    and the same switching gain ``b̂0 + b̂1 ‖q‖ + b̂2 ‖q̇‖² + η`` on every joint."""


class ANFTSMC(CompiledController):
    """Adaptive NFTSMC (eq. 4.42-4.46), estimates starting from ``gains.b_hat0``.

    Per joint (default), ``z = [b̂0_1..3, b̂1_1..3, b̂2_1..3]`` and, with
    ``w_j = |s_j| |e2_j|^(β-1)``: ``ḃ0_j = λ0 w_j``, ``ḃ1_j = λ1 w_j |q_j|``,
    ``ḃ2_j = λ2 w_j q̇_j²``. The rates are never negative, so the estimates only grow.

    Parameters
    ----------
    gains : ANFTSMCGains, optional
        Default :data:`~deltarobot.control.gain_sets.ANFTSMC_DEFAULT`.
    adaptation : Adaptation or {"per-joint", "norm"}, optional
        Default per joint.

    Raises
    ------
    ValueError
        ``gains`` is not a :class:`ANFTSMCGains` or ``adaptation`` is unknown.
    """

    name = "anftsmc"
    gains_type = ANFTSMCGains
    default_gains: ClassVar[ANFTSMCGains] = ANFTSMC_DEFAULT

    def __init__(
        self,
        gains: ANFTSMCGains = ANFTSMC_DEFAULT,
        adaptation: Adaptation | str = Adaptation.PER_JOINT,
    ) -> None:
        try:
            self.adaptation = Adaptation(adaptation)
        except ValueError:
            raise ValueError(
                f"ANFTSMC adaptation must be one of {[a.value for a in Adaptation]}, "
                f"got {adaptation!r}"
            ) from None
        self.kind = (
            K.KIND_ANFTSMC if self.adaptation is Adaptation.PER_JOINT else (K.KIND_ANFTSMC_NORM)
        )
        super().__init__(gains)

    def initial_state(self) -> FloatArray:
        """``b̂(0)``: shape (9,) per joint (``repeat`` of ``b_hat0``), (3,) norm form."""
        b = np.asarray(self.gains.b_hat0, dtype=np.float64)
        if self.adaptation is Adaptation.PER_JOINT:
            return np.repeat(b, 3)
        return b.copy()

    @property
    def state_names(self) -> tuple[str, ...]:
        """``b0_hat_1 .. b2_hat_3`` per joint, ``b0_hat .. b2_hat`` in the norm form."""
        if self.adaptation is Adaptation.PER_JOINT:
            return tuple(f"b{i}_hat_{j}" for i in range(3) for j in (1, 2, 3))
        return ("b0_hat", "b1_hat", "b2_hat")

    def options(self) -> dict[str, object]:
        """``{"adaptation": ...}``."""
        return {"adaptation": self.adaptation}

    def __repr__(self) -> str:
        return f"ANFTSMC({self.gains!r}, adaptation={self.adaptation.value!r})"
