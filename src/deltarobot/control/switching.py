"""Switching functions, the stand-ins for ``sign`` in the sliding-mode laws.

:class:`Switching` pairs a :class:`SwitchingKind` (the compiled kernel's ``SW_*`` code)
with its one parameter; the kernel evaluates it as
:func:`deltarobot.control._kernels.switch`, :meth:`Switching.__call__` with NumPy.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._validate import real
from . import _primitives as K

FloatArray = NDArray[np.float64]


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
        p = real(self.parameter, "Switching.parameter")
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


def check_switching(name: str, value: Any) -> Switching:
    """``value`` if it is a :class:`Switching`, else ValueError naming ``name``."""
    if not isinstance(value, Switching):
        raise ValueError(f"{name} must be a Switching (e.g. Switching.tanh(0.01)), got {value!r}")
    return value
