"""Running the live app with uvicorn: in the foreground (the CLI) or in a thread (tests).

The socket is bound here (``port=0`` picks a free port), so the URL is known before the
server answers and nothing has to guess a port.
"""

from __future__ import annotations

import socket
import threading
import time
from dataclasses import dataclass
from typing import Any

import uvicorn


def bind(host: str = "127.0.0.1", port: int = 0) -> socket.socket:
    """A listening TCP socket on ``host:port`` (0: a free port).

    Raises
    ------
    OSError
        The port is taken or the host is not an address of this machine.
    """
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind((host, port))
    except OSError:
        sock.close()
        raise
    sock.listen(128)
    sock.set_inheritable(True)
    return sock


def _server(app: Any) -> uvicorn.Server:
    config = uvicorn.Config(app, log_level="warning", access_log=False, lifespan="off")
    return uvicorn.Server(config)


def url_of(sock: socket.socket) -> str:
    """``http://host:port`` of a bound socket."""
    host, port = sock.getsockname()[:2]
    return f"http://{f'[{host}]' if ':' in host else host}:{port}"


@dataclass
class RunningServer:
    """A server started by :func:`start`: its ``url``; :meth:`stop` ends it."""

    url: str
    server: uvicorn.Server
    thread: threading.Thread
    sock: socket.socket

    def stop(self, timeout: float = 10.0) -> None:
        """Ask the server to exit and wait for its thread."""
        self.server.should_exit = True
        self.thread.join(timeout)
        self.sock.close()


def start(app: Any, host: str = "127.0.0.1", port: int = 0, timeout: float = 20.0) -> RunningServer:
    """Serve ``app`` from a background thread; returns once it answers.

    Raises
    ------
    OSError
        The port cannot be bound.
    TimeoutError
        The server did not start within ``timeout`` seconds.
    """
    sock = bind(host, port)
    server = _server(app)
    thread = threading.Thread(target=server.run, kwargs={"sockets": [sock]}, daemon=True)
    thread.start()
    deadline = time.monotonic() + timeout
    while not server.started:
        if not thread.is_alive() or time.monotonic() > deadline:
            server.should_exit = True
            sock.close()
            raise TimeoutError("the live server did not start")
        time.sleep(0.02)
    return RunningServer(url_of(sock), server, thread, sock)


def run(app: Any, sock: socket.socket) -> None:
    """Serve ``app`` on ``sock`` in the foreground until Ctrl-C."""
    _server(app).run(sockets=[sock])
