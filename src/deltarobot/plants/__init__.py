"""Plants: things that advance the robot's state under joint torques.

:mod:`deltarobot.plants.mujoco` holds the MuJoCo multibody plant (optional dependency
``mujoco``, imported only when a plant is built; the MJCF it builds comes from
:mod:`deltarobot.plants._mjcf`) and :mod:`deltarobot.plants.validation` checks it
against the exact rigid model. Nothing heavy is imported here.
"""

from __future__ import annotations

__all__: list[str] = []
