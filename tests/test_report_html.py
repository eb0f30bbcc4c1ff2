"""report.html: one self-contained file with the run's data, the viewer and Plotly."""

from __future__ import annotations

import base64
import dataclasses
import json
import re

import numpy as np
import pytest

import deltarobot as dr
from deltarobot.cli import main
from deltarobot.web import page, payload, reports

pytest.importorskip("plotly", reason="report.html needs Plotly (the web extra)")


def _data(html: str) -> dict:
    match = re.search(r"<script id='dr-data' type='application/json'>(.*?)</script>", html, re.S)
    assert match, "the page's data element is missing"
    return json.loads(match.group(1))


def _f32(obj: dict) -> np.ndarray:
    return np.frombuffer(base64.b64decode(obj["f32"]), dtype="<f4")


def test_f32_round_trips_float32_values_and_nan():
    values = np.array([[1.5, -2.25, np.nan], [0.0, 1e-6, 3.0]])
    back = _f32(payload.f32(values))
    assert back.shape == (6,)
    np.testing.assert_array_equal(back, values.astype("<f4").ravel())


def test_the_run_payload_holds_every_scope_sample_in_the_shown_units(result, base):
    run = payload.run_payload(result, "anftsmc")
    t = _f32(run["t"])
    assert len(t) == len(result.t)
    by_id = {s["id"]: s for s in run["scopes"]}
    assert list(by_id) == ["joint_errors", "xyz_errors", "torques", "sliding"]  # no drive
    joint1 = _f32(by_id["joint_errors"]["series"][0]["y"])
    np.testing.assert_allclose(joint1, 1e3 * result.e[:, 0], rtol=1e-6, atol=1e-7)  # mrad
    assert by_id["xyz_errors"]["unit"] == "mm"
    assert by_id["sliding"]["unit"] == "rad"  # NFTSMC; rad/s for CSMC


def test_live_payloads_thin_the_scopes_but_keep_the_ends(result):
    run = payload.run_payload(result, "x", max_points=500)
    t = _f32(run["t"])
    assert len(t) <= 500 and t[0] == result.t[0]
    assert len(_f32(run["scopes"][0]["series"][0]["y"])) == len(t)


def test_frames_place_the_robot_by_its_forward_kinematics(result):
    fr = payload.frames(result, max_frames=11)
    n = fr["n"]
    assert n == 11
    platform = _f32(fr["platform"]).reshape(n, 4, 3)
    idx = np.round(np.linspace(0, len(result.t) - 1, n)).astype(int)
    centre = platform[:, :3].mean(axis=1)
    np.testing.assert_allclose(centre, result.p[idx], atol=1e-6)  # [m]
    arms = _f32(fr["arms"]).reshape(n, 8, 3)
    rf = np.linalg.norm(arms[:, 1] - arms[:, 0], axis=-1)
    np.testing.assert_allclose(rf, result.robot.rf, rtol=1e-5)


def test_a_diverged_run_still_gets_a_report(result, base, tmp_path):
    q, p = result.q.copy(), result.p.copy()
    q[1500:] = np.nan
    p[1500:] = np.inf
    diverged = dataclasses.replace(result, q=q, p=p)
    fr = payload.frames(diverged, max_frames=51)
    assert _f32(fr["t"])[-1] < result.t[1500]  # the robot is drawn up to the divergence
    assert np.isfinite(_f32(fr["platform"])).all()
    html = reports.write_run_report(diverged, base, tmp_path).read_text()
    assert _f32(_data(html)["runs"][0]["frames"]["t"])[-1] < result.t[1500]


def test_a_drive_run_adds_the_current_scope():
    sc = dr.load_scenario("thesis-circle-drive")
    res = reports.simulate_quietly(dataclasses.replace(sc, duration=2.1))  # at its limit
    ids = [s["id"] for s in payload.scopes(res)]
    assert ids[-1] == "currents"


def test_script_json_cannot_close_the_script_element():
    text = page.script_json({"description": "</script><script>alert(1)</script> <!--"})
    assert "</" not in text and "<!--" not in text
    assert json.loads(text)["description"].startswith("</script>")


def test_the_report_is_one_offline_file_with_plotly_inline(result, base, tmp_path):
    path = reports.write_run_report(result, base, tmp_path)
    html = path.read_text()
    assert path.name == "report.html"
    assert "https://" not in html.split("<script>", 1)[0]  # no stylesheet or script from a CDN
    assert not re.search(r"<script[^>]+src=", html)
    assert "Plotly" in html and "DeltaViewer" in html
    data = _data(html)
    assert data["title"] == "deltarobot run: thesis-circle"
    assert [c["holds"] for c in data["runs"][0]["claims"]] == [True, True, True]
    assert data["runs"][0]["metrics"]["rows"][0][0] == "anftsmc"


def test_deltarobot_run_writes_report_html_under_10_mb(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["run", "--duration", "10", "--out", str(out)]) == 0
    size = (out / "report.html").stat().st_size
    assert f"interactive report: {out / 'report.html'}" in capsys.readouterr().out
    with capsys.disabled():
        print(f"\n  report.html of a 10 s `deltarobot run`: {size / 1e6:.2f} MB")
    assert size < 10e6
    assert len(_f32(_data((out / "report.html").read_text())["runs"][0]["t"])) == 10001


def test_compare_writes_one_tab_per_controller(tmp_path):
    out = tmp_path / "cmp"
    argv = ["compare", "--duration", "2.5", "--controllers", "anftsmc,pd", "--out", str(out)]
    assert main(argv) == 0
    data = _data((out / "report.html").read_text())
    assert [r["label"] for r in data["runs"]] == ["anftsmc", "pd"]
    assert data["runs"][1]["scopes"][3]["unit"] == "rad"
    anftsmc, pd = data["runs"]
    assert len(anftsmc["claims"]) == 3 and not anftsmc["claims_note"]
    assert pd["claims"] == [] and "sliding-mode controllers" in pd["claims_note"]


def test_compare_of_saved_runs_writes_the_report_too(tmp_path):
    for name, ctrl in (("a", "anftsmc"), ("b", "csmc")):
        argv = ["run", "--duration", "2.5", "--controller", ctrl, "--out", str(tmp_path / name)]
        assert main(argv) == 0
    out = tmp_path / "cmp"
    assert (
        main(["compare", "--runs", str(tmp_path / "a"), str(tmp_path / "b"), "--out", str(out)])
        == 0
    )
    data = _data((out / "report.html").read_text())
    assert [r["label"] for r in data["runs"]] == ["a", "b"]
    assert data["title"].startswith("deltarobot compare: saved runs")


def test_a_missing_plotly_is_a_note_not_a_failure(monkeypatch, result, base, tmp_path):
    def missing():
        raise page.WebDependencyError("report.html needs Plotly: pip install 'deltarobot[web]'")

    monkeypatch.setattr(page, "plotly_js", missing)
    line = reports.html_or_note(reports.write_run_report, result, base, tmp_path)
    assert line.startswith("  note: no report.html:") and "deltarobot[web]" in line
    assert not (tmp_path / "report.html").exists()


def test_montecarlo_report_has_the_summary_and_the_worst_runs(tmp_path):
    out = tmp_path / "mc"
    argv = ["montecarlo", "--n", "3", "--duration", "2.5", "--vary", "mass_scale=0.2"]
    assert main([*argv, "--worst", "2", "--out", str(out), "--no-progress", "--no-figures"]) == 0
    data = _data((out / "report.html").read_text())
    labels = [r["label"] for r in data["runs"]]
    assert len(labels) == 2
    assert {f"worst: {p.stem}" for p in (out / "worst").glob("*.toml")} == set(labels)
    assert data["tables"][0]["caption"] == "Monte Carlo summary"


def test_the_cycle_in_closed_loop_gets_a_report_of_its_runs(tmp_path, capsys):
    argv = ["cycle", "--out", str(tmp_path), "--grid", "300", "--dt", "1e-3"]
    assert main([*argv, "--closed-loop", "csmc", "--cycles", "1"]) == 0
    report = tmp_path / "closed-loop" / "report.html"
    assert f"interactive report: {report}" in capsys.readouterr().out
    data = _data(report.read_text())
    assert [r["label"] for r in data["runs"]] == ["csmc"]
    assert data["title"] == "deltarobot compare: the cycle in closed loop"


def test_a_folder_without_runs_has_no_report(tmp_path):
    with pytest.raises(ValueError, match="holds no run folder"):
        reports.write_folders_report(tmp_path, "nothing")
