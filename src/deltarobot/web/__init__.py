"""Results in the browser: the self-contained ``report.html`` and the live tuning page.

Modules: :mod:`.payload` (a run as the JSON the viewer draws), :mod:`.page` (the HTML
pages), :mod:`.reports` (``report.html`` of run, compare and montecarlo), :mod:`.session`
(the live page's choices as a scenario), :mod:`.app` (the FastAPI app) and
:mod:`.server` (uvicorn). The report needs Plotly; the live page FastAPI and uvicorn
too (``pip install 'deltarobot[web]'``). docs/web.md tells the whole story.
"""
