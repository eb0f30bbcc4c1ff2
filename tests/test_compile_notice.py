"""The notice while kernels compile, and compile time kept out of throughput (_compiling)."""

from __future__ import annotations

import math
import time
from types import SimpleNamespace

from deltarobot import _compiling
from deltarobot.studies.runner import Progress


def test_a_slow_first_call_prints_one_line_and_counts_its_time(monkeypatch, capsys):
    monkeypatch.setattr(_compiling, "NOTICE_AFTER_S", 0.01)
    kernel = SimpleNamespace(signatures=[])
    before = _compiling.compile_seconds()
    with _compiling.first_call(kernel):
        time.sleep(0.2)
    err = capsys.readouterr().err
    assert err.startswith(_compiling.NOTICE) and " done in 0." in err
    assert err.count("\n") == 1
    assert _compiling.compile_seconds() - before >= 0.2


def test_a_fast_or_compiled_call_prints_nothing(monkeypatch, capsys):
    monkeypatch.setattr(_compiling, "NOTICE_AFTER_S", 0.5)
    before = _compiling.compile_seconds()
    with _compiling.first_call(SimpleNamespace(signatures=[])):  # loaded from the cache
        pass
    with _compiling.first_call(SimpleNamespace(signatures=["sig"])):  # compiled already
        time.sleep(0.01)
    with _compiling.first_call(lambda: None):  # NUMBA_DISABLE_JIT: a plain function
        pass
    assert capsys.readouterr().err == ""
    assert _compiling.compile_seconds() == before


def test_throughput_leaves_out_the_chunks_that_compiled():
    p = Progress(total=64, skipped=0, ran=64, wall_s=12.0, simulated_s=640.0)
    p.compile_s, p.compile_simulated_s = 11.0, 320.0
    assert p.throughput == 320.0
    assert "320 simulated robot-seconds per wall-second" in p.summary()
    assert "11.0 s of it compiling" in p.summary()
    p.compile_s, p.compile_simulated_s = 12.0, 640.0  # the only chunk compiled
    assert math.isnan(p.throughput)
    assert "throughput not measured" in p.summary()
