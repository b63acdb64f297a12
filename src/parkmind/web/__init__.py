"""``parkmind serve``: a local web app over the library: open, draw and edit a scene, validate it,
plan it in a worker process with live progress, and watch the maneuver (docs/web.md).

A thin layer: scene checks are :func:`parkmind.io.scene_from_dict`, planning is
:func:`parkmind.planning.request.plan_scene` (the result JSON of ``parkmind plan``), pictures are
:mod:`parkmind.viz`. Needs the ``web`` extra (Starlette and uvicorn): ``pip install 'parkmind[web]'``.

Modules: :mod:`~parkmind.web.app` (the ASGI app), :mod:`~parkmind.web.api` (the HTTP endpoints),
:mod:`~parkmind.web.runs` (planning runs: worker processes, progress, cancel, files),
:mod:`~parkmind.web.worker` (what a worker process does), :mod:`~parkmind.web.catalog` (scenes,
planners, deciders and vehicles offered by the page), :mod:`~parkmind.web.render` (PNG and GIF),
:mod:`~parkmind.web.server` (uvicorn on a loopback socket), ``static/`` (the page).
"""
