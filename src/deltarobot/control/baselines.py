"""Baselines: PD with gravity compensation and computed torque."""

from __future__ import annotations

from . import _kernels as K
from .base import CompiledController
from .gains import COMPUTED_TORQUE_DEFAULT, PD_DEFAULT, PDGains


def _check(cls: str, gains: object) -> PDGains:
    if not isinstance(gains, PDGains):
        raise ValueError(f"{cls} needs PDGains, got {type(gains).__name__}")
    return gains


class PDGravity(CompiledController):
    """PD with gravity compensation: ``τ = G0 - Kp e - Kd ė``, ``e = q - q_d``.

    Gains in [N m/rad] and [N m s/rad]. No internal states; the logged variable is e.

    Parameters
    ----------
    gains : PDGains, optional
        Default :data:`deltarobot.control.gains.PD_DEFAULT`.

    Raises
    ------
    ValueError
        ``gains`` is not a :class:`PDGains`.
    """

    kind = K.KIND_PD_GRAVITY
    name = "pd"

    def __init__(self, gains: PDGains = PD_DEFAULT) -> None:
        super().__init__(_check("PDGravity", gains))


class ComputedTorque(CompiledController):
    """Computed torque: ``τ = M0 (q̈_d - Kd ė - Kp e) + C0 q̇ + G0``.

    On an exact model the error obeys ``ë + Kd ė + Kp e = 0``; gains in [1/s²], [1/s].
    No internal states; the logged variable is e.

    Parameters
    ----------
    gains : PDGains, optional
        Default :data:`deltarobot.control.gains.COMPUTED_TORQUE_DEFAULT`.

    Raises
    ------
    ValueError
        ``gains`` is not a :class:`PDGains`.
    """

    kind = K.KIND_COMPUTED_TORQUE
    name = "computed-torque"

    def __init__(self, gains: PDGains = COMPUTED_TORQUE_DEFAULT) -> None:
        super().__init__(_check("ComputedTorque", gains))
