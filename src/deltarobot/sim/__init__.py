"""Simulation: fixed-step RK4 with continuous or sampled control, compiled or generic."""

from .result import SimulationResult
from .simulator import simulate

__all__ = ["SimulationResult", "simulate"]
