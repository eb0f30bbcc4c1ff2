"""Iterative learning control: a feed-forward correction of the joint reference learnt
over repeated trials of the same path (docs/controllers.md, "Iterative learning").

* :func:`learn`, :class:`LearningSettings`, :class:`LearningResult`, :class:`Trial`
  (:mod:`.learn`);
* the learning law and the corrected reference (:mod:`.update`);
* the error signal a real machine logs (:mod:`.signals`).
"""

from .learn import LearningResult, LearningSettings, Trial, learn, run_corrected
from .signals import SIGNALS, measured_angles

__all__ = [
    "SIGNALS",
    "LearningResult",
    "LearningSettings",
    "Trial",
    "learn",
    "measured_angles",
    "run_corrected",
]
