"""Reachable workspace, its well-conditioned part and the largest usable cylinder.

Definitions (all in SI, z < 0 below the base):

* A Cartesian point is **reachable** when inverse kinematics finds the elbow-out
  solution for all three legs, every angle lies within ``[theta_min, theta_max]`` and
  forward kinematics of those angles comes back to the point (the platform is in the
  robot's usual assembly mode, below the plane of the sphere centres).
* Its **condition number** is ``κ = σ_max / σ_min`` of the Jacobian ``J`` (``ṗ = J θ̇``,
  every entry in m/rad, so κ is free of unit choices); κ = 1 is isotropic, κ → ∞ at
  either kind of singularity (thesis §3.5). **Dexterity** is ``1/κ`` in [0, 1].
* The **usable** (singularity-free) set is the reachable set with ``κ <= condition_max``.
* The **largest usable cylinder** has the z axis as its axis and lies inside the usable
  set. The workspace is cut into horizontal layers; in each layer the usable disc radius
  ``ρ(z)`` is the distance from the axis to the nearest point that is not usable (found
  along rays: a coarse radial scan, then bisection). A cylinder spanning layers ``z_i``
  to ``z_j`` has radius ``min ρ(z_k)`` over those layers. Two criteria:

  - ``height=None`` (default): the cylinder of **largest volume** ``π ρ² h`` among those
    with ``ρ >= min_radius``;
  - ``height=H``: the cylinder of **largest radius** among those at least ``H`` tall
    (its reported height is ``H``, placed where the radius is largest).

  The check is exact at the sampled layers and rays; between them it is as good as
  the sampling (``layers``, ``angles``), which the summary reports.

:func:`analyse_workspace` computes everything at once and returns a frozen
:class:`Workspace`; :func:`condition_map` evaluates arbitrary points; figures are
drawn by :mod:`deltarobot.report.workspace_figures`.

Modules: :mod:`._kernels` (compiled point kernels), :mod:`.points` (the point-wise
API), :mod:`.results` (:class:`Cylinder`, :class:`Workspace`), :mod:`.cylinder` (the
cylinder search), :mod:`.analysis` (:func:`analyse_workspace`).
"""

from ._kernels import JOINT_LIMIT, OTHER_MODE, OUT_OF_REACH, REACHABLE, _conditioning
from .analysis import analyse_workspace
from .cylinder import DEFAULT_CONDITION_MAX, _analyse_cylinder, largest_cylinder
from .points import condition_map, sample_joint_space
from .results import Cylinder, Workspace

__all__ = [
    "DEFAULT_CONDITION_MAX",
    "JOINT_LIMIT",
    "OTHER_MODE",
    "OUT_OF_REACH",
    "REACHABLE",
    "Cylinder",
    "Workspace",
    "_analyse_cylinder",
    "_conditioning",
    "analyse_workspace",
    "condition_map",
    "largest_cylinder",
    "sample_joint_space",
]
