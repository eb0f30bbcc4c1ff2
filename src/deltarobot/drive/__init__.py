"""The drive chain of each joint: amplifier, motor, gear and encoder (docs/drive.md).

:class:`Drive` is the record (:mod:`.model`), :func:`drive_preset` and
:data:`DRIVE_NAMES` the named drives with their sources (:mod:`.presets`), and
:mod:`._kernels` the compiled kernels that the loop runs them with.
"""

from .model import Drive
from .presets import DRIVE_NAMES, drive_preset

__all__ = ["DRIVE_NAMES", "Drive", "drive_preset"]
