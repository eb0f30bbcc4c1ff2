"""The pick-and-place cycle: how many picks per minute a robot makes on its drive.

Modules, one concept each: :mod:`.gate` (the 25/305/25 mm path with blended corners),
:mod:`.limits` (what a drive lets the plan use), :mod:`.joint_path` (the gate in joint
space and the drive's torque along it), :mod:`.topp` (the time-optimal move by TOPP-RA),
:mod:`.plan` (the cycle there and back, binding limits), :mod:`.baselines` (classic
motion laws under the same limits), :mod:`.outputs` (cycle.json, plan.csv, report.md),
:mod:`.closed_loop` (tracking the plan with the controllers on the drive). docs/cycle.md.
"""

from .baselines import LAWS, baselines, shortest_time
from .gate import ADEPT_HEIGHT, ADEPT_WIDTH, Gate
from .joint_path import JointPath, link_torque, motor_torque, with_payload
from .limits import DriveLimits, drive_limits
from .outputs import PLAN_COLUMNS, plan_table, write_outputs
from .plan import CyclePlan, MovePlan, binding, default_center, plan_cycle, utilisation
from .topp import MoveProfile, time_optimal

__all__ = [
    "ADEPT_HEIGHT",
    "ADEPT_WIDTH",
    "LAWS",
    "PLAN_COLUMNS",
    "CyclePlan",
    "DriveLimits",
    "Gate",
    "JointPath",
    "MovePlan",
    "MoveProfile",
    "baselines",
    "binding",
    "default_center",
    "drive_limits",
    "link_torque",
    "motor_torque",
    "plan_cycle",
    "plan_table",
    "shortest_time",
    "time_optimal",
    "utilisation",
    "with_payload",
    "write_outputs",
]
