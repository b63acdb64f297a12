"""What one planning run does in its own worker process (started by :mod:`parkmind.web.runs`).

The process gets the scene JSON and the plan options, plans with
:func:`parkmind.planning.request.plan_scene` and sends messages to the server over a pipe:
``("event", dict)`` for each progress event (see :mod:`parkmind.decision.online`, plus ``planning``,
``planned``, ``simulating``, ``simulated`` / ``simulation_error``), then exactly one of
``("result", text)`` (the result JSON text, as ``parkmind plan --out`` writes it), ``("error",
message)`` (a :class:`~parkmind.errors.ParkmindError`: bad options, an unreadable transcript) or
``("crash", traceback)`` (a bug). Killing the process cancels the run; nothing else is shared, so
runs cannot interfere.

Importing this module imports the planning stack: the server preloads it in its forkserver so a
run starts without paying the import time.
"""

from __future__ import annotations

import time
import traceback
from dataclasses import replace

import parkmind.control  # noqa: F401 - preloaded with the rest (closed loop)
import parkmind.planning.registry  # noqa: F401 - every planner
from parkmind.errors import ParkmindError, error_text
from parkmind.io import scene_from_dict
from parkmind.io.results import dumps_result
from parkmind.planning.request import PlanRequest, plan_scene, simulate_final


def main(conn, job: dict) -> None:
    """Run ``job`` = ``{"scene": scene JSON, "options": PlanRequest fields}``."""
    t0 = time.perf_counter()

    def send(kind: str, payload) -> None:
        conn.send((kind, payload))

    def progress(event: dict) -> None:
        send("event", {**event, "t": time.perf_counter() - t0})

    try:
        scene = scene_from_dict(job["scene"])
        request = PlanRequest.from_mapping(job["options"])
        progress({"event": "planning", "planner": request.planner, "budget": request.budget,
                  "decider": request.decider if request.planner == "se-llm-ocp" else None})
        outcome = plan_scene(scene, replace(request, simulate=False), progress=progress)
        data = outcome.data
        progress({"event": "planned", "success": outcome.planned, "status": data.get("status"),
                  "message": data.get("message")})
        if request.simulate:
            progress({"event": "simulating"})
            try:
                sim = simulate_final(scene, outcome.trajectory, plan_validated=outcome.planned, data=data)
            except ParkmindError as exc:  # e.g. a vehicle the controller cannot drive: keep the plan
                data.pop("simulation", None)
                progress({"event": "simulation_error", "error": error_text(exc)})
            else:
                progress({"event": "simulated", "status": None if sim is None else sim.status,
                          "success": sim is not None and sim.success,
                          "message": "nothing to execute (no trajectory)" if sim is None else sim.message})
        send("result", dumps_result(data) + "\n")
    except ParkmindError as exc:
        send("error", error_text(exc))
    except Exception:  # noqa: BLE001 - a bug: the server logs the traceback, the page gets a short line
        send("crash", traceback.format_exc())
    finally:
        conn.close()
