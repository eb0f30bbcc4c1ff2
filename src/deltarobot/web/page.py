"""HTML pages around the viewer: the self-contained ``report.html`` and the live page.

Both load the same ``assets/viewer.js`` and ``assets/viewer.css``; the report inlines
them with Plotly's JavaScript and the run's data, so it opens from disk with no network.
"""

from __future__ import annotations

import html
import json
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any

from .._atomic import write_text
from ..errors import DeltaRobotError


class WebDependencyError(DeltaRobotError, ImportError):
    """Plotly (the ``web`` extra) is not installed."""


ASSETS = resources.files("deltarobot.web") / "assets"


def asset(name: str) -> str:
    """The text of ``assets/<name>`` (viewer.js, viewer.css, live.js)."""
    return (ASSETS / name).read_text(encoding="utf-8")


@cache
def plotly_js() -> str:
    """Plotly's minified JavaScript, from the ``plotly`` Python package (no network).

    Raises
    ------
    WebDependencyError
        The package is not installed (``pip install 'deltarobot[web]'``).
    """
    try:
        source = resources.files("plotly") / "package_data" / "plotly.min.js"
        return source.read_text(encoding="utf-8")
    except (ModuleNotFoundError, FileNotFoundError):
        raise WebDependencyError(
            "report.html and `deltarobot serve` need Plotly: pip install 'deltarobot[web]'"
        ) from None


def script_json(data: Any) -> str:
    """``data`` as JSON safe inside a ``<script>`` element (no ``</`` or ``<!--``)."""
    text = json.dumps(data, separators=(",", ":"), allow_nan=False)
    return text.replace("<", "\\u003c").replace("\u2028", "\\u2028").replace("\u2029", "\\u2029")


def _shell(title: str, subtitle: str, head: str, body: str) -> str:
    return (
        "<!DOCTYPE html>\n<html lang='en'>\n<head>\n<meta charset='utf-8'>\n"
        "<meta name='viewport' content='width=device-width, initial-scale=1'>\n"
        "<link rel='icon' href='data:,'>\n"
        f"<title>{html.escape(title)}</title>\n{head}\n</head>\n<body>\n"
        f"<header class='dr-header'><h1 id='dr-title'>{html.escape(title)}</h1>"
        f"<p id='dr-subtitle'>{html.escape(subtitle)}</p></header>\n{body}\n</body>\n</html>\n"
    )


def report_html(page: dict[str, Any]) -> str:
    """One self-contained HTML document showing ``page`` (:func:`..payload.page_payload`)."""
    head = (
        f"<style>{asset('viewer.css')}</style>\n"
        f"<script>{plotly_js()}</script>\n<script>{asset('viewer.js')}</script>"
    )
    body = (
        "<main class='dr-page'><div id='dr-root'></div></main>\n"
        "<footer class='dr-footer'>deltarobot report · drag the time slider or click a scope "
        "to move the robot · drag in a scope to zoom all of them, double-click to reset</footer>\n"
        f"<script id='dr-data' type='application/json'>{script_json(page)}</script>\n"
        "<script>window.drViewer = new DeltaViewer.Viewer(document.getElementById('dr-root'));"
        "window.drViewer.show(JSON.parse(document.getElementById('dr-data').textContent))"
        ".then(() => { document.body.dataset.ready = '1'; });</script>"
    )
    return _shell(page["title"], page.get("subtitle", ""), head, body)


def write_report_html(page: dict[str, Any], path: str | Path) -> Path:
    """Write :func:`report_html` of ``page`` to ``path`` (whole or not at all); the path."""
    out = Path(path)
    write_text(out, report_html(page))
    return out


def live_html(title: str) -> str:
    """The live tuning page of ``deltarobot serve``; Plotly comes from ``/assets/plotly.js``."""
    head = (
        f"<style>{asset('viewer.css')}</style>\n"
        "<script src='/assets/plotly.js'></script>\n"
        f"<script>{asset('viewer.js')}</script>"
    )
    body = (
        "<main class='dr-page'><div class='dr-live'>"
        "<aside class='dr-card dr-panel' id='dr-panel'></aside>"
        "<div id='dr-root'></div></div></main>\n"
        f"<script>{asset('live.js')}</script>"
    )
    return _shell(
        title, "live tuning: change a gain and the closed loop is simulated again", head, body
    )
