"""The cost of gain vectors for the tuner: each evaluation runs the gains on the same
Monte Carlo samples as one batch, is memoised and recorded as it finishes."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..budget import check_memory
from ..scenarios import Scenario
from . import store as _store
from .backends import Backend
from .cost import CostWeights, point_summary
from .plans import ROW_BYTES, GainPlan, chunks


class Objective:
    """Cost of gain vectors, each evaluation recorded as it finishes."""

    def __init__(
        self,
        base: Scenario,
        name: str,
        ctrl: Any,
        keys: tuple[str, ...],
        specs: tuple[Any, ...],
        seed: int,
        n_samples: int,
        weights: CostWeights,
        backend: Backend,
        chunk: int,
        store: _store.ResultStore,
        budget: int,
        progress: bool,
    ) -> None:
        self.base, self.name, self.ctrl, self.keys = base, name, ctrl, keys
        self.specs, self.seed, self.n_samples = specs, seed, n_samples
        self.weights, self.backend, self.chunk, self.store = weights, backend, chunk, store
        self.budget = budget
        self.evaluations: list[dict[str, Any]] = []
        self._memo: dict[tuple[float, ...], float] = {}
        from tqdm import tqdm

        self.bar = tqdm(total=budget, unit="eval", desc="tune", disable=not progress)

    def gains(self, u: np.ndarray) -> dict[str, float]:
        return {k: float(math.exp(v)) for k, v in zip(self.keys, u, strict=True)}

    def many(self, us: Sequence[np.ndarray]) -> list[float]:
        """Costs of several log-gain vectors, run as one batch (memoised)."""
        keys = [tuple(np.round(np.asarray(u, dtype=float), 12)) for u in us]
        todo = [k for k in dict.fromkeys(keys) if k not in self._memo]
        room = self.budget - len(self.evaluations)
        over = todo[max(room, 0) :]
        todo = todo[: max(room, 0)]
        for k in over:  # past the budget: not run, so never chosen
            self._memo.setdefault(k, math.inf)
        if todo:
            points = [self.gains(np.asarray(k)) for k in todo]
            plan = GainPlan.from_points(
                self.base, self.name, self.ctrl, points, self.specs, self.seed, self.n_samples
            )
            check_memory(  # a population of differential_evolution: all its runs at once
                ROW_BYTES * plan.n_runs,
                f"{len(todo)} evaluation(s) of {self.n_samples:,} samples",
                "give fewer --samples",
            )
            rows = [
                r
                for rs in self.backend.map(plan, chunks(list(range(plan.n_runs)), self.chunk))
                for r in rs
            ]
            by_point: dict[int, list[dict[str, Any]]] = {}
            for r in rows:
                by_point.setdefault(int(r["point"]), []).append(r)
            records = []
            for p, k in enumerate(todo):
                s = point_summary(
                    by_point[p], self.base.duration, self.base.effective_torque_limit, self.weights
                )
                self._memo[k] = s["cost"]
                rec = {"index": len(self.evaluations), **points[p], **s}
                self.evaluations.append(rec)
                records.append(rec)
            self.store.append(records)
            self.bar.update(len(records))
            best = min(e["cost"] for e in self.evaluations)
            self.bar.set_postfix_str(f"best cost {best:.4g}", refresh=False)
        return [self._memo[k] for k in keys]

    def __call__(self, u: np.ndarray) -> float:
        return self.many([u])[0]

    def vectorised(self, x: np.ndarray) -> np.ndarray:
        """differential_evolution's vectorised call: ``x`` (D, S) -> (S,)."""
        arr = np.atleast_2d(np.asarray(x, dtype=float))
        return np.asarray(self.many([arr[:, i] for i in range(arr.shape[1])]))
