"""The live tuning app (`deltarobot serve`) over HTTP, without a browser."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tomllib
import urllib.error
import urllib.request
from pathlib import Path

import pytest

pytest.importorskip("fastapi", reason="the live page needs FastAPI (the web extra)")
pytest.importorskip("uvicorn", reason="the live page needs uvicorn (the web extra)")

from deltarobot.cli import main
from deltarobot.web import server
from deltarobot.web.app import create_app

BASE = {"scenario": "thesis-circle", "duration": "2.5"}


class Answer:
    """An HTTP answer: status, headers, text and its JSON."""

    def __init__(self, status, headers, text):
        self.status_code, self.headers, self.text = status, headers, text

    def json(self):
        return json.loads(self.text)


class Client:
    """Requests to a server started on 127.0.0.1 by the test (stopped by its handle)."""

    def __init__(self, url, root):
        self.url, self.root = url, root

    def _send(self, request):
        try:
            with urllib.request.urlopen(request, timeout=30) as r:
                return Answer(r.status, r.headers, r.read().decode())
        except urllib.error.HTTPError as exc:
            return Answer(exc.code, exc.headers, exc.read().decode())

    def get(self, path):
        return self._send(urllib.request.Request(self.url + path))

    def post(self, path, body):
        data = json.dumps(body).encode()
        headers = {"content-type": "application/json"}
        return self._send(urllib.request.Request(self.url + path, data, headers, method="POST"))


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    root = tmp_path_factory.mktemp("served")
    running = server.start(create_app("thesis-circle", root))
    try:
        yield Client(running.url, root)
    finally:
        running.stop()


def _gains(client, **sel):
    form = client.post("/api/form", body={**BASE, **sel}).json()
    return {g["key"]: g for g in form["gains"]}


def test_choices_list_every_scenario_controller_and_trajectory(client):
    c = client.get("/api/choices").json()
    assert c["default"] == "thesis-circle"
    assert {"thesis-circle", "thesis-circle-drive"} <= set(c["scenarios"])
    assert "anftsmc" in c["controllers"] and "figure8" in c["trajectories"]


def test_the_form_has_a_log_slider_per_positive_gain(client):
    g = _gains(client)
    assert g["k"]["value"] == 320 and g["k"]["min"] == pytest.approx(32)
    assert g["k"]["max"] == pytest.approx(3200)
    assert "switching.parameter" in g  # the ε of tanh
    assert "min" not in g["b_hat0"]  # zero: a text field only
    csmc = _gains(client, controller="csmc")
    assert csmc["lam"]["label"] == "lam (every joint)" and csmc["lam"]["text"] == "170"


def test_a_gain_change_simulates_a_different_result(client):
    first = client.post("/api/simulate", body=BASE).json()
    second = client.post("/api/simulate", body={**BASE, "gains": {"k": "100"}}).json()
    rows = [r["page"]["runs"][0]["metrics"]["rows"][0] for r in (first, second)]
    assert rows[0] != rows[1]
    assert first["sim_ms"] > 0 and first["server_ms"] >= first["sim_ms"]


def test_per_joint_gains_and_the_switching_parameter_reach_the_controller(client):
    sel = {**BASE, "controller": "csmc", "gains": {"lam": "100", "switching.parameter": 50}}
    toml = tomllib.loads(client.post("/api/toml", body=sel).json()["toml"])
    gains = toml["controller"]["gains"]
    assert gains["lam"] == [100, 100, 100]
    assert gains["switching"] == {"kind": "arctan", "parameter": 50}


@pytest.mark.parametrize(
    ("sel", "words"),
    [
        ({"gains": {"k": "-5"}}, "k must be a finite number > 0, got -5"),
        ({"gains": {"k": "abc"}}, "controller.gains for 'anftsmc'"),
        ({"gains": {"nope": 1}}, "unknown gain(s) ['nope']"),
        ({"controller": "fuzzy"}, "fuzzy"),
        ({"trajectory": "square"}, "square"),
        ({"duration": "-1"}, "duration"),
        ({"scenario": "no-such-scenario"}, "no-such-scenario"),
    ],
)
def test_bad_values_get_the_schemas_message(client, sel, words):
    response = client.post("/api/simulate", body={**BASE, **sel})
    assert response.status_code == 400
    assert words in response.json()["error"]


def test_a_malformed_body_is_a_400_with_a_readable_message(client):
    response = client.post("/api/simulate", body={"gains": {}})
    assert response.status_code == 400
    assert response.json()["error"].startswith("bad request: scenario")


def test_the_toml_is_the_scenario_that_ran(client, tmp_path):
    import deltarobot as dr

    res = client.post("/api/toml", body={**BASE, "gains": {"k": 250}, "trajectory": "figure8"})
    path = tmp_path / res.json()["filename"]
    path.write_text(res.json()["toml"])
    sc = dr.load_scenario(path)
    assert sc.controller.gains.k == 250 and sc.duration == 2.5
    assert type(sc.trajectory).__name__ == "Figure8"


def test_save_writes_the_run_folder_once(client):
    sel = {**BASE, "folder": "saved-k400", "gains": {"k": 400}}
    response = client.post("/api/save", body=sel)
    assert response.status_code == 200, response.text
    folder = Path(response.json()["folder"])
    assert folder == client.root / "saved-k400"
    for name in ("report.html", "timeseries.csv", "scenario.toml", "metrics.json", "report.md"):
        assert (folder / name).is_file(), name
    assert "k = 400" in (folder / "scenario.toml").read_text()
    again = client.post("/api/save", body=sel)
    assert again.status_code == 400 and "already holds a run" in again.json()["error"]


@pytest.mark.parametrize("name", ["/tmp/elsewhere", "../outside", "a/../../outside"])
def test_save_stays_under_the_out_root(client, name):
    response = client.post("/api/save", body={**BASE, "folder": name})
    assert response.status_code == 400 and "give a folder under" in response.json()["error"]
    assert not (client.root.parent / "outside").exists()


def test_save_without_a_folder_picks_a_fresh_one_each_time(client):
    folders = [Path(client.post("/api/save", body=BASE).json()["folder"]) for _ in range(2)]
    assert folders[0] != folders[1]
    for f in folders:
        assert f.parent == client.root and f.name.startswith("serve-")
        assert f.name.endswith("-thesis-circle-anftsmc") or f.name.endswith("-2")
        assert (f / "report.html").is_file()


def test_the_page_and_plotly_are_served(client):
    page = client.get("/")
    assert page.status_code == 200 and "/assets/plotly.js" in page.text and "drLive" in page.text
    js = client.get("/assets/plotly.js")
    assert js.headers["content-type"].startswith("text/javascript") and len(js.text) > 1e6


def test_the_thread_server_binds_loopback_on_a_free_port_and_stops():
    running = server.start(create_app())
    try:
        assert running.url.startswith("http://127.0.0.1:")
        with urllib.request.urlopen(running.url + "/api/choices", timeout=10) as r:
            assert r.status == 200
    finally:
        running.stop()
    assert not running.thread.is_alive()


def test_serve_refuses_a_port_in_use(capsys):
    sock = server.bind("127.0.0.1", 0)
    try:
        port = sock.getsockname()[1]
        assert main(["serve", "--port", str(port)]) == 2
    finally:
        sock.close()
    assert "cannot listen on 127.0.0.1" in capsys.readouterr().err


def test_serve_rejects_an_unknown_scenario_before_listening(capsys):
    assert main(["serve", "no-such-scenario", "--port", "0"]) == 2
    assert "no-such-scenario" in capsys.readouterr().err


def test_the_command_serves_until_terminated(tmp_path):
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).parents[1] / "src")}
    cmd = [sys.executable, "-m", "deltarobot", "serve", "--port", "0", "--out-root", str(tmp_path)]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True, env=env)
    try:
        url = None
        for line in proc.stdout:  # type: ignore[union-attr]
            if "http://" in line:
                url = line.split()[2].rstrip("/")
                break
        assert url and url.startswith("http://127.0.0.1:")
        with urllib.request.urlopen(url + "/api/choices", timeout=10) as r:
            assert r.status == 200
    finally:
        proc.terminate()
        proc.wait(timeout=10)
