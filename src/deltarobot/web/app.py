"""The live tuning page of ``deltarobot serve``: a FastAPI app around the simulator.

Routes: ``GET /`` the page; ``GET /assets/plotly.js``; ``GET /api/choices``;
``POST /api/form``, ``/api/simulate``, ``/api/toml`` and ``/api/save`` with a
:class:`~.session.Selection` as JSON. Bad input is answered with status 400 and
``{"error": message}``, the message the scenario schema gives for a file.
"""

from __future__ import annotations

import re
import time
from pathlib import Path
from typing import Any

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import HTMLResponse, JSONResponse, Response
from pydantic import BaseModel, Field

from ..errors import DeltaRobotError
from ..report import outputs
from ..scenarios import Scenario
from .page import live_html, plotly_js
from .reports import run_page, simulate_quietly, write_run_report
from .session import Selection, build_scenario, choices, form

#: most samples per scope series sent to the page, about one per pixel of a scope's width,
#: and most 3-D frames (the report keeps every sample and 401 frames)
LIVE_POINTS = 1000
LIVE_FRAMES = 201


class SelectionBody(BaseModel):
    """The JSON body of the API's POST routes (see :class:`~.session.Selection`)."""

    scenario: str
    controller: str | None = None
    trajectory: str | None = None
    duration: Any = None
    gains: dict[str, Any] = Field(default_factory=dict)
    folder: str | None = None

    def selection(self) -> Selection:
        return Selection(self.scenario, self.controller, self.trajectory, self.duration, self.gains)


def _error(exc: Exception) -> JSONResponse:
    return JSONResponse({"error": str(exc)}, status_code=400)


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "-", text).strip(".-")[:48] or "run"


def _folder(root: Path, name: str | None, sc: Scenario) -> Path:
    """``root / name``; when ``name`` is empty, a fresh ``serve-<stamp>-<scenario>-<controller>``.

    Raises
    ------
    OutputError
        ``name`` is absolute or leads out of ``root`` (the page writes under it only).
    """
    if name:
        path = root / name
        if Path(name).is_absolute() or not path.resolve().is_relative_to(root.resolve()):
            raise outputs.OutputError(
                f"run folder {name!r}: give a folder under {root}/ (no absolute path, no '..')"
            )
        return path
    stamp = time.strftime("%Y%m%d-%H%M%S")
    base = root / f"serve-{stamp}-{_slug(sc.name)}-{_slug(sc.controller_name)}"
    path, n = base, 1
    while path.exists():
        n += 1
        path = base.with_name(f"{base.name}-{n}")
    return path


def create_app(default: str = "thesis-circle", out_root: str | Path = "runs") -> FastAPI:
    """The app; ``default`` is the scenario shown first, ``out_root`` the folder the page
    saves run folders under (and nowhere else)."""
    app = FastAPI(title="deltarobot serve", docs_url="/api/docs", redoc_url=None)
    root = Path(out_root)

    @app.exception_handler(RequestValidationError)
    async def _bad_body(request: Request, exc: RequestValidationError) -> JSONResponse:
        parts = [f"{'.'.join(str(p) for p in e['loc'][1:])}: {e['msg']}" for e in exc.errors()]
        return JSONResponse({"error": "bad request: " + "; ".join(parts)}, status_code=400)

    @app.get("/", response_class=HTMLResponse)
    def index() -> str:
        return live_html("deltarobot serve")

    @app.get("/assets/plotly.js")
    def plotly() -> Response:
        headers = {"Cache-Control": "max-age=86400"}
        return Response(plotly_js(), media_type="text/javascript", headers=headers)

    @app.get("/api/choices")
    def api_choices() -> dict[str, Any]:
        return choices(default)

    @app.post("/api/form")
    def api_form(body: SelectionBody) -> Any:
        try:
            return form(body.selection())
        except (DeltaRobotError, ValueError) as exc:
            return _error(exc)

    @app.post("/api/simulate")
    def api_simulate(body: SelectionBody) -> Any:
        t0 = time.perf_counter()
        try:
            sc = build_scenario(body.selection())
            t1 = time.perf_counter()
            result = simulate_quietly(sc)
            t2 = time.perf_counter()
            page = run_page(result, sc, max_points=LIVE_POINTS, max_frames=LIVE_FRAMES)
        except (DeltaRobotError, ValueError) as exc:
            return _error(exc)
        return {
            "page": page,
            "sim_ms": 1e3 * (t2 - t1),
            "server_ms": 1e3 * (time.perf_counter() - t0),
        }

    @app.post("/api/toml")
    def api_toml(body: SelectionBody) -> Any:
        try:
            sc = build_scenario(body.selection())
            return {"toml": sc.to_toml(), "filename": f"{_slug(sc.name)}.toml"}
        except (DeltaRobotError, ValueError) as exc:
            return _error(exc)

    @app.post("/api/save")
    def api_save(body: SelectionBody) -> Any:
        from ..report.run_report import save_run

        try:
            sc = build_scenario(body.selection())
            folder = _folder(root, body.folder, sc)
            outputs.prepare_folder(folder, overwrite=False)
            result = simulate_quietly(sc)
            save_run(result, sc, folder)
            write_run_report(result, sc, folder)
        except (DeltaRobotError, ValueError, OSError) as exc:
            return _error(exc)
        return {"folder": str(folder)}

    return app
