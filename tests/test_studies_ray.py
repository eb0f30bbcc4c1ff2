"""The Ray backend gives the local backend's results for the same seed (a local Ray)."""

import dataclasses
from collections import Counter

import pytest

from deltarobot.errors import MissingExtraError
from deltarobot.scenarios import load_scenario
from deltarobot.studies import RayBackend, run_montecarlo, run_sweep

VARY = ["mass_scale=0.2", "payload=0:0.5", "initial_error=0.005"]


def test_ray_backend_matches_local(tmp_path):
    ray = pytest.importorskip("ray", reason="the ray extra is not installed")
    base = dataclasses.replace(load_scenario("thesis-circle"), duration=2.5)
    local = run_montecarlo(base, 4, 5, VARY, tmp_path / "local", chunk=2, progress=False,
                           figures=False)  # fmt: skip
    with RayBackend(num_cpus=2) as backend:
        remote = run_montecarlo(base, 4, 5, VARY, tmp_path / "ray", chunk=2, progress=False,
                                figures=False, backend=backend)  # fmt: skip
        (node,) = backend.chunks_per_node  # the one node of a local Ray ran both chunks
        assert backend.placement() == f"ray: 2 chunks ran on 1 node ({node[:8]}: 2)"
        sweep = run_sweep(base, ["k_s=1,2"], controller="csmc", out=tmp_path / "sw",
                          backend=backend, chunk=1, progress=False, figures=False)  # fmt: skip
    assert not ray.is_initialized()  # the local Ray it started is shut down
    text = (local.out / "results.csv").read_bytes()
    assert (remote.out / "results.csv").read_bytes() == text
    assert [r["status"] for r in sweep.rows] == ["ok", "ok"]


def test_the_placement_line_counts_chunks_per_node_most_first():
    backend = object.__new__(RayBackend)  # no Ray needed to format the counts
    backend.chunks_per_node = Counter()
    assert backend.placement() == ""  # nothing ran yet
    backend.chunks_per_node.update({"ab" * 28: 3, "cd" * 28: 5})
    assert backend.placement() == "ray: 8 chunks ran on 2 nodes (cdcdcdcd: 5, abababab: 3)"


def test_missing_ray_is_a_clear_error(monkeypatch):
    import builtins

    real = builtins.__import__

    def no_ray(name, *args, **kwargs):
        if name == "ray":
            raise ImportError("no ray")
        return real(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_ray)
    with pytest.raises(MissingExtraError, match=r"deltarobot\[ray\]"):
        RayBackend()
