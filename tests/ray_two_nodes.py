"""Two Ray nodes on this machine, started as users start them, where nobody else can reach them.

Used by tests/test_ray_cluster.py and benchmarks/bench_ray_cluster.py. Run as a script
(:func:`main`), this file starts a head (``ray start --head``) and a second node
(``ray start --address``) on 127.0.0.1, each in its own session, waits until Ray lists
both alive, runs one ``deltarobot montecarlo`` with ``--backend ray --ray-address`` and
the same study with the local backend, stops both nodes by process group (SIGTERM to
``ray start``, then SIGKILL to whatever of its group is left) and writes a JSON report.

Ray has no setting that binds its servers to one address: the GCS and each raylet
listen on 127.0.0.1 only when their node IP is literally ``127.0.0.1``, else on all
interfaces, and ``ray start`` replaces 127.0.0.1 by this machine's routable address
for every cluster a second node can join (``RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=0``
keeps 127.0.0.1 for the head but refuses ``ray start --address``). So the script runs
in new network and PID namespaces (:func:`run_isolated`: ``unshare --net --pid``): the
network one has only the loopback interface, so nothing of the cluster can be reached
from outside it, and whatever is left in the PID one when the script ends is killed by
the kernel. :func:`namespace_problem` says why such namespaces cannot be made here.

Every process gets the same fresh Ray authentication token (``RAY_AUTH_TOKEN``), a
private ``--temp-dir`` (removed at the end; nothing goes to ``/tmp/ray``) and
``PYTHONPATH`` leading to the deltarobot this file imports, which the workers of both
nodes import in turn.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import deltarobot

PORT = 6379  # the head's GCS port; the namespace is new, so nothing else holds it
ADDRESS = f"127.0.0.1:{PORT}"
#: the study the test runs on both backends (each node has one CPU, so 8 chunks of one
#: run keep both busy)
VARY = ("mass_scale=0.2", "payload=0:0.5", "initial_error=0.005")
SRC = str(Path(deltarobot.__file__).resolve().parents[1])


def unshare_command() -> list[str]:
    """``unshare`` with new network, PID and mount namespaces (a user one when not root)."""
    cmd = ["unshare", "--net", "--pid", "--fork", "--kill-child", "--mount-proc"]
    return cmd if os.geteuid() == 0 else [*cmd, "--map-root-user"]


def _isolated(argv: list[str]) -> list[str]:
    """``argv`` run in the namespaces of :func:`unshare_command`, loopback up."""
    return [*unshare_command(), "sh", "-c", 'ip link set lo up && exec "$0" "$@"', *argv]


def namespace_problem() -> str | None:
    """Why :func:`run_isolated` cannot work here (no ``unshare``, refused, or a host
    whose own name does not resolve to 127.0.0.1 inside the namespace); None if it can."""
    if importlib.util.find_spec("ray") is None:
        return "the ray extra is not installed"
    for tool in ("unshare", "ip"):
        if shutil.which(tool) is None:
            return f"no `{tool}` command to make a loopback-only network namespace"
    unshare = " ".join(unshare_command())
    probe = (  # the interfaces there, and the address Ray would give a node there
        "import json, socket\n"
        "try:\n    from ray._private.services import get_node_ip_address as ip\n"
        "except ImportError:  # moved in another Ray: the run itself will tell\n"
        "    ip = lambda: '127.0.0.1'\n"
        "print(json.dumps([[n for _, n in socket.if_nameindex()], ip()]))"
    )
    cmd = _isolated([sys.executable, "-c", probe])
    try:
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.TimeoutExpired) as exc:
        return f"`{unshare}` failed: {exc}"
    if done.returncode != 0:
        why = (done.stderr.strip().splitlines() or ["no message"])[-1]
        return f"cannot make private network and PID namespaces (`{unshare}`): {why}"
    interfaces, node_ip = json.loads(done.stdout.strip().splitlines()[-1])
    if interfaces != ["lo"]:
        return f"the new network namespace has interfaces {interfaces}, not only lo"
    if node_ip != "127.0.0.1":
        return f"inside a loopback-only namespace Ray takes this host to be {node_ip}"
    return None


def run_isolated(work: Path, args: list[str], timeout: float) -> dict[str, Any]:
    """:func:`main` with ``--work work`` and ``args`` in new namespaces; its report.

    The whole namespace is killed (SIGKILL to the ``unshare`` process group) if it runs
    past ``timeout`` seconds.

    Raises
    ------
    RuntimeError
        The script failed or timed out; the message holds its output.
    """
    work.mkdir(parents=True, exist_ok=True)
    report = work / "report.json"
    argv = [sys.executable, str(Path(__file__).resolve()), "--work", str(work), *args]
    proc = subprocess.Popen(
        _isolated(argv),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,
        env={**os.environ, "PYTHONPATH": _pythonpath()},
    )
    try:
        out, _ = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)  # its own session: unshare and the namespace
        out, _ = proc.communicate()
        raise RuntimeError(f"the two-node run took over {timeout:g} s:\n{out}") from None
    if proc.returncode != 0 or not report.exists():
        raise RuntimeError(f"the two-node run failed (exit status {proc.returncode}):\n{out}")
    result: dict[str, Any] = json.loads(report.read_text())
    result["output"] = out
    return result


def _pythonpath() -> str:
    """``$PYTHONPATH`` led by the folder of the deltarobot imported here."""
    rest = os.environ.get("PYTHONPATH", "")
    if rest.split(os.pathsep)[0] == SRC:
        return rest
    return SRC + (os.pathsep + rest if rest else "")


# ---- inside the namespaces ----------------------------------------------------------


def _command(name: str, module: str) -> list[str]:
    """The console script ``name`` beside this Python (as users run it), else
    ``python -m module``."""
    script = Path(sys.executable).with_name(name)
    return [str(script)] if script.is_file() else [sys.executable, "-m", module]


def _ray(*args: str) -> list[str]:
    return [*_command("ray", "ray.scripts.scripts"), "start", *args]


def _start(cmd: list[str], log: Path, env: dict[str, str]) -> subprocess.Popen[bytes]:
    with log.open("wb") as out:  # a session (and process group) of its own
        return subprocess.Popen(
            cmd, stdout=out, stderr=subprocess.STDOUT, env=env, start_new_session=True
        )


def _wait_for_port(proc: subprocess.Popen[bytes], log: Path, timeout: float) -> None:
    deadline = time.monotonic() + timeout
    while True:
        with socket.socket() as sock:
            if sock.connect_ex(("127.0.0.1", PORT)) == 0:
                return
        if proc.poll() is not None or time.monotonic() > deadline:
            raise RuntimeError(f"the head did not start:\n{log.read_text()[-3000:]}")
        time.sleep(0.2)


def _alive_nodes(want: int, timeout: float) -> list[str]:
    """Ids of the alive nodes once there are ``want`` of them."""
    import ray

    ray.init(address=ADDRESS, log_to_driver=False, logging_level="ERROR")
    try:
        deadline = time.monotonic() + timeout
        while True:
            alive = sorted(n["NodeID"] for n in ray.nodes() if n["Alive"])
            if len(alive) >= want or time.monotonic() > deadline:
                return alive
            time.sleep(0.2)
    finally:
        ray.shutdown()


def _processes() -> list[dict[str, Any]]:
    """Every process of this PID namespace but this one: pid, process group, command."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit() or int(entry.name) == os.getpid():
            continue
        try:
            cmd = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode().strip()
            found.append({"pid": int(entry.name), "pgid": os.getpgid(int(entry.name)), "cmd": cmd})
        except (OSError, ProcessLookupError):
            continue  # ended meanwhile
    return found


def _group_gone(pgid: int) -> bool:
    """True when process group ``pgid`` is empty; reaps the members that ended (this
    script is the PID namespace's init, so the orphans of ``ray start`` are its children)."""
    while True:
        try:
            info = os.waitid(os.P_PGID, pgid, os.WEXITED | os.WNOHANG)
        except ChildProcessError:
            break
        if info is None:
            break
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return True
    return False


def stop(proc: subprocess.Popen[bytes], grace: float = 15.0) -> str:
    """Stop a ``ray start --block`` and its process group: SIGTERM to it (it stops its
    node's processes), SIGKILL to the group after ``grace`` seconds; wait until the group
    is empty. How it went, in words."""
    how = "had ended"
    if proc.poll() is None:
        proc.send_signal(signal.SIGTERM)
        how = "stopped on SIGTERM"
        try:
            proc.wait(grace)
        except subprocess.TimeoutExpired:
            pass
    deadline = time.monotonic() + grace
    while not _group_gone(proc.pid):
        if time.monotonic() > deadline:
            os.killpg(proc.pid, signal.SIGKILL)
            how = "group killed (SIGKILL)"
        time.sleep(0.1)
    proc.wait()
    return how


def _study(work: Path, backend: str, args: argparse.Namespace, env: dict[str, str]) -> dict:
    cmd = [*_command("deltarobot", "deltarobot"), "montecarlo", args.scenario]
    cmd += ["--n", str(args.n), "--duration", str(args.duration), "--chunk", str(args.chunk)]
    cmd += [f"--vary={v}" for v in args.vary or VARY]
    cmd += ["--no-progress", "--no-figures", "--out", str(work / backend), "--backend", backend]
    if backend == "ray":
        cmd += ["--ray-address", ADDRESS]
    t0 = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=args.timeout)
    wall = time.perf_counter() - t0
    return {"cmd": cmd, "returncode": done.returncode, "wall_s": wall,
            "stdout": done.stdout, "stderr": done.stderr}  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--work", type=Path, required=True, help="study folders, logs, report")
    ap.add_argument("--scenario", default="thesis-circle")
    ap.add_argument("--n", type=int, default=8)
    ap.add_argument("--duration", type=float, default=2.5)
    ap.add_argument("--chunk", type=int, default=1)
    ap.add_argument("--vary", action="append")
    ap.add_argument("--cpus-per-node", type=int, default=1)
    ap.add_argument("--timeout", type=float, default=300, help="seconds per study")
    args = ap.parse_args(argv)
    work: Path = args.work
    temp = tempfile.mkdtemp(prefix="drray-")  # short: Ray's socket paths live under it
    os.environ.update(  # for the nodes, the studies and this script's own Ray client
        PYTHONPATH=_pythonpath(),
        RAY_AUTH_TOKEN=secrets.token_hex(32),
        RAY_TMPDIR=temp,
        RAY_USAGE_STATS_ENABLED="0",
    )
    env = dict(os.environ)
    common = [f"--num-cpus={args.cpus_per_node}", f"--temp-dir={temp}", "--block"]
    common += ["--object-store-memory=200000000", "--disable-usage-stats"]
    report: dict[str, Any] = {"interfaces": [n for _, n in socket.if_nameindex()]}
    seconds = report["seconds"] = {}
    t0 = time.perf_counter()
    head = worker = None
    try:
        head_cmd = _ray("--head", "--node-ip-address=127.0.0.1", f"--port={PORT}", *common)
        head = _start([*head_cmd, "--include-dashboard=false"], work / "head.log", env)
        _wait_for_port(head, work / "head.log", 60)
        worker = _start(_ray(f"--address={ADDRESS}", *common), work / "worker.log", env)
        report["groups"] = {"head": head.pid, "worker": worker.pid}
        report["nodes"] = _alive_nodes(2, 60)
        seconds["start"] = time.perf_counter() - t0
        report["ray"] = _study(work, "ray", args, env)
        report["local"] = _study(work, "local", args, env)
        report["nodes_after"] = _alive_nodes(2, 0)
        report["processes"] = _processes()
        if shutil.which("ss"):  # what listens where, in the namespace (for the record)
            listening = subprocess.run(["ss", "-ltnp"], capture_output=True, text=True)
            report["listening"] = listening.stdout
    finally:
        t1 = time.perf_counter()
        report["stopped"] = {  # the second node first: it leaves the head's GCS
            name: stop(proc) for name, proc in (("worker", worker), ("head", head)) if proc
        }
        seconds["stop"] = time.perf_counter() - t1
        report["left"] = _processes()
        report["logs"] = {p.stem: p.read_text()[-3000:] for p in work.glob("*.log")}
        shutil.rmtree(temp, ignore_errors=True)
        (work / "report.json").write_text(json.dumps(report, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
