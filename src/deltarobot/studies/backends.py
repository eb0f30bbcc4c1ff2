"""Where the chunks of a study run: in this process, or as Ray tasks on a cluster.

A backend takes a plan (picklable) and chunks of run indices and yields each chunk's
rows **in the order of the chunks**, so the results file is the same whatever the
backend. The plan fixes every run's inputs from ``(study seed, index)`` alone, so a
Ray run gives the same numbers as a local one.

* :class:`LocalBackend`: each chunk runs here, a run per thread over this machine's
  cores (numba's thread count).
* :class:`RayBackend`: each chunk is a Ray task (one CPU, numba limited to one thread
  in it), on an existing cluster (``address="auto"``, ``"ray://host:10001"``) or a
  local one started for the study; it counts the chunks each node ran
  (:meth:`RayBackend.placement`). Needs the ``ray`` extra (``pip install
  'deltarobot[ray]'``); imported only when used.
"""

from __future__ import annotations

import os
from collections import Counter, deque
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path
from typing import Any, Protocol

from ..errors import MissingExtraError
from .errors import StudyError
from .plans import Plan, run_chunk
from .series import check_disk, series_bytes

NAMES = ("local", "ray")


class Backend(Protocol):
    """Runs chunks of a plan; yields each chunk's rows in the order of ``chunks``."""

    def map(self, plan: Plan, chunks: Iterable[Sequence[int]]) -> Iterator[list[dict[str, Any]]]:
        """Rows of each chunk, in order."""
        ...

    def close(self) -> None:
        """Release what the backend started."""
        ...


class LocalBackend:
    """Chunks run one after the other in this process, each over all cores; with
    ``series_dir`` every finished run's series are kept there (:mod:`.series`)."""

    def __init__(self, series_dir: str | Path | None = None) -> None:
        self.series_dir = None if series_dir is None else Path(series_dir)

    def map(self, plan: Plan, chunks: Iterable[Sequence[int]]) -> Iterator[list[dict[str, Any]]]:
        """Rows of each chunk, in order (see :func:`deltarobot.studies.plans.run_chunk`).

        Raises
        ------
        ResourceError
            The series to keep would not fit on the disk (checked before any run).
        """
        chunks = list(chunks)
        base = getattr(plan, "base", None)
        if self.series_dir is not None and base is not None:
            per_run = series_bytes(base.timing.n_steps, not base.drive.ideal)
            check_disk(self.series_dir, sum(len(c) for c in chunks), per_run)
        for chunk in chunks:
            yield run_chunk(plan, chunk, self.series_dir)

    def close(self) -> None:
        """Nothing to release."""

    def __enter__(self) -> LocalBackend:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _ray_chunk(
    plan: Plan, indices: Sequence[int], threads: int
) -> tuple[str, list[dict[str, Any]]]:
    """The body of a Ray task: one chunk, numba held to ``threads`` threads; the id of
    the node it ran on, and its rows."""
    import numba
    import ray

    numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))
    return ray.get_runtime_context().get_node_id(), run_chunk(plan, indices)


def import_ray() -> Any:
    """The ``ray`` module.

    Raises
    ------
    MissingExtraError
        Ray is not installed; the message names the extra.
    """
    try:
        import ray
    except ImportError:
        raise MissingExtraError(
            "the ray backend needs Ray: pip install 'deltarobot[ray]' (or 'ray[default]>=2.9')"
        ) from None
    return ray


class RayBackend:
    """Chunks as Ray tasks, on an existing cluster or on a local one started here.

    Parameters
    ----------
    address : str, optional
        Cluster to join (``"auto"``, ``"ray://host:10001"``, or ``$RAY_ADDRESS``);
        default: start a local Ray with ``num_cpus`` CPUs, shut down by :meth:`close`.
    num_cpus : int, optional
        CPUs of a local Ray; default all of this machine's.
    threads_per_task : int
        numba threads in each task (and the CPUs it asks Ray for); default 1.
    max_in_flight : int, optional
        Tasks submitted ahead of the one being collected; default twice the cluster's CPUs.

    Raises
    ------
    MissingExtraError
        Ray is not installed.
    StudyError
        A count is not a whole number >= 1.
    """

    def __init__(
        self,
        address: str | None = None,
        num_cpus: int | None = None,
        threads_per_task: int = 1,
        max_in_flight: int | None = None,
    ) -> None:
        for name, value in (
            ("num_cpus", num_cpus),
            ("threads_per_task", threads_per_task),
            ("max_in_flight", max_in_flight),
        ):
            if value is not None and (not isinstance(value, int) or value < 1):
                raise StudyError(f"RayBackend {name} must be a whole number >= 1, got {value!r}")
        ray = import_ray()
        self._ray = ray
        self._started = False
        address = address or os.environ.get("RAY_ADDRESS") or None
        if not ray.is_initialized():
            if address:
                ray.init(address=address, log_to_driver=False)
            else:
                ray.init(  # "local": a new Ray even where `ray start` left a cluster
                    address="local",
                    num_cpus=num_cpus or os.cpu_count() or 1,
                    include_dashboard=False,
                    log_to_driver=False,
                )
                self._started = True
        self.threads = threads_per_task
        cpus = int(ray.cluster_resources().get("CPU", 1))
        self.max_in_flight = max_in_flight or max(2, 2 * cpus // threads_per_task)
        self._task = ray.remote(num_cpus=threads_per_task, max_retries=2)(_ray_chunk)
        #: chunks run on each node (by Ray node id), over every :meth:`map`
        self.chunks_per_node: Counter[str] = Counter()

    def map(self, plan: Plan, chunks: Iterable[Sequence[int]]) -> Iterator[list[dict[str, Any]]]:
        """Rows of each chunk, in the order of ``chunks`` (tasks run ahead, in parallel)."""
        ray = self._ray
        plan_ref = ray.put(plan)
        waiting: deque[Any] = deque()

        def collect() -> list[dict[str, Any]]:
            node, rows = ray.get(waiting.popleft())
            self.chunks_per_node[node] += 1
            return rows

        try:
            for chunk in chunks:
                waiting.append(self._task.remote(plan_ref, list(chunk), self.threads))
                if len(waiting) >= self.max_in_flight:
                    yield collect()
            while waiting:
                yield collect()
        finally:
            for ref in waiting:  # interrupted: drop what is still queued
                ray.cancel(ref, force=True)

    def placement(self) -> str:
        """``ray: 8 chunks ran on 2 nodes (1a2b3c4d: 5, 5e6f7a8b: 3)``: the chunks each
        node ran (by the first 8 hex digits of its Ray node id, most first); empty before
        any chunk came back."""
        if not self.chunks_per_node:
            return ""
        counts = self.chunks_per_node.most_common()
        total = sum(n for _, n in counts)
        nodes = f"{len(counts)} node" + ("s" if len(counts) > 1 else "")
        each = ", ".join(f"{node[:8]}: {n}" for node, n in counts)
        return f"ray: {total} chunks ran on {nodes} ({each})"

    def close(self) -> None:
        """Shut down the local Ray this backend started (a joined cluster is left alone)."""
        if self._started and self._ray.is_initialized():
            self._ray.shutdown()
            self._started = False

    def __enter__(self) -> RayBackend:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def get_backend(
    name: str,
    address: str | None = None,
    num_cpus: int | None = None,
    series_dir: str | Path | None = None,
) -> Backend:
    """The backend called ``name`` (one of :data:`NAMES`); ``series_dir``: keep every run's
    series there (the local backend only).

    Raises
    ------
    StudyError
        Unknown name, or series to keep on another backend than the local one.
    MissingExtraError
        ``"ray"`` without Ray installed.
    """
    if name == "local":
        return LocalBackend(series_dir)
    if series_dir is not None:
        raise StudyError(
            "keeping the series (--keep-series, series_dir) writes them into the study "
            f"folder on this machine; it needs the local backend, not {name!r}"
        )
    if name == "ray":
        return RayBackend(address=address, num_cpus=num_cpus)
    raise StudyError(f"--backend {name!r} is not known; choose one of {', '.join(NAMES)}")
