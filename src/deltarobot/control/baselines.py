"""Baselines: PD with gravity compensation and computed torque."""

from __future__ import annotations

from typing import ClassVar

from . import _kernels as K
from .base import CompiledController
from .gain_sets import COMPUTED_TORQUE_DEFAULT, PD_DEFAULT
from .gains import PDGains


class PDGravity(CompiledController):
    """PD with gravity compensation: ``τ = G0 - Kp e - Kd ė``, ``e = q - q_d``.

    Gains in [N m/rad] and [N m s/rad]. No internal states; the logged variable is e.
    ``gains``: a :class:`PDGains`, default :data:`~deltarobot.control.gain_sets.PD_DEFAULT`.
    """

    kind = K.KIND_PD_GRAVITY
    name = "pd"
    gains_type = PDGains
    default_gains: ClassVar[PDGains] = PD_DEFAULT


class ComputedTorque(CompiledController):
    """Computed torque: ``τ = M0 (q̈_d - Kd ė - Kp e) + C0 q̇ + G0``.

    On an exact model the error obeys ``ë + Kd ė + Kp e = 0``; gains in [1/s²], [1/s].
    No internal states; the logged variable is e. ``gains``: a :class:`PDGains`, default
    :data:`~deltarobot.control.gain_sets.COMPUTED_TORQUE_DEFAULT`.
    """

    kind = K.KIND_COMPUTED_TORQUE
    name = "computed-torque"
    gains_type = PDGains
    default_gains: ClassVar[PDGains] = COMPUTED_TORQUE_DEFAULT
