"""``deltarobot serve``: the live tuning page on this machine."""

from __future__ import annotations

import argparse
import sys
import time
import webbrowser
from typing import Any

from ..errors import DeltaRobotError
from ._args import add_command


class ServeError(DeltaRobotError):
    """The live page cannot start (a missing extra, a port in use)."""


def _serve(args: argparse.Namespace) -> int:
    """the live tuning page: pick a scenario, move gain sliders, see the loop re-simulated

    Start a local web app (127.0.0.1 by default) that simulates the chosen scenario on
    every change and draws the same scopes and 3-D view as report.html; it can save the
    run folder (under --out-root) or download the scenario TOML. Ctrl-C stops it.
    """
    try:
        from ..web import server
        from ..web.app import create_app
    except ImportError as exc:
        raise ServeError(f"needs the web extra ({exc}): pip install 'deltarobot[web]'") from None
    from ..scenarios import load_scenario
    from ..sim import simulate

    scenario = load_scenario(args.scenario)  # a bad name or file fails before the server starts
    try:
        sock = server.bind(args.host, args.port)
    except OSError as exc:
        raise ServeError(
            f"cannot listen on {args.host}:{args.port}: {exc.strerror or exc}"
        ) from None
    url = server.url_of(sock)
    if args.host not in ("127.0.0.1", "localhost", "::1"):
        print(
            f"deltarobot serve: warning: listening on {args.host}, not loopback: anyone who "
            f"reaches it can run simulations and write folders under {args.out_root}/",
            file=sys.stderr,
        )
    print(
        f"deltarobot serve: one run of {scenario.name} to load the simulator "
        "(the very first compiles its kernels, about 30 s)…",
        flush=True,
    )
    t0 = time.perf_counter()
    simulate(scenario)  # the first page then answers at once
    print(f"  ready after {time.perf_counter() - t0:.1f} s", flush=True)
    print(f"deltarobot serve: {url}/ (Ctrl-C stops it)", flush=True)
    if args.open:
        webbrowser.open(url + "/")
    try:
        server.run(create_app(args.scenario, args.out_root), sock)
    finally:
        sock.close()
    print("deltarobot serve: stopped", file=sys.stderr)
    return 0


def register(sub: Any) -> None:
    """Add ``serve``."""
    p = add_command(sub, "serve", _serve)
    p.add_argument(
        "scenario",
        nargs="?",
        default="thesis-circle",
        help="built-in scenario name or path to a TOML file shown first (default: thesis-circle)",
    )
    p.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1)")
    p.add_argument("--port", type=int, default=8765, help="port (default 8765; 0: a free one)")
    p.add_argument(
        "--out-root",
        default="runs",
        metavar="DIR",
        help="folder the page's 'save run folder' writes under (default runs/)",
    )
    p.add_argument("--open", action="store_true", help="open the page in the default browser")
