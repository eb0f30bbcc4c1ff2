"""Robustness studies at scale: Monte Carlo, gain sweeps, tuning, Pareto fronts.

Every study runs its closed loops on the batch engine (:mod:`.batch`: chunks of runs of
the compiled loop ``simulate`` uses, one per thread over all cores), writes one row per run to
``results.csv`` as chunks finish (resumable, see :mod:`.store`), and can run its chunks
on a Ray cluster (:mod:`.backends`) with the same results for the same seed.

* :func:`run_montecarlo`: sample uncertain parameters (``--vary``, :mod:`.sampling`),
  report the distribution of every metric and keep the worst runs as scenarios;
* :func:`run_sweep`: a grid of gains, heat maps;
* :func:`run_tune`: minimise a documented cost (:mod:`.cost`) with scipy.optimize;
* :func:`run_pareto`: precision against chattering per controller family.
"""

from .backends import Backend, LocalBackend, RayBackend, get_backend
from .batch import Job, Outcome, run_jobs
from .cost import CostWeights
from .errors import StudyError
from .montecarlo import MonteCarloResult, run_montecarlo
from .pareto import ParetoResult, pareto_mask, run_pareto
from .plans import GainPlan, MonteCarloPlan, run_chunk
from .sampling import VARY_KEYS, VarySpec, parse_vary, run_seed, sample
from .series import load_series
from .sweep import SweepResult, parse_grid, run_sweep
from .tune import TuneResult, run_tune

__all__ = [
    "VARY_KEYS",
    "Backend",
    "CostWeights",
    "GainPlan",
    "Job",
    "LocalBackend",
    "MonteCarloPlan",
    "MonteCarloResult",
    "Outcome",
    "ParetoResult",
    "RayBackend",
    "StudyError",
    "SweepResult",
    "TuneResult",
    "VarySpec",
    "get_backend",
    "load_series",
    "pareto_mask",
    "parse_grid",
    "parse_vary",
    "run_chunk",
    "run_jobs",
    "run_montecarlo",
    "run_pareto",
    "run_seed",
    "run_sweep",
    "run_tune",
    "sample",
]
