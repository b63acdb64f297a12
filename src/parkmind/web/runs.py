"""Planning runs of the web server: one worker process per run, progress events, cancel, files.

Life of a run (docs/web.md): ``queued`` (waiting for one of ``workers`` slots) -> ``running`` (its
own process, :func:`parkmind.web.worker.main`) -> ``done`` (the planner finished: the result JSON
exists, whether it validated or not), ``failed`` (bad options found by the worker, or a crash),
``cancelled`` (by :meth:`RunManager.cancel`: the process is terminated) or ``interrupted`` (the
server stopped while the run was queued or running).

Everything a run produces is written to ``runs_dir/<id>/`` as it comes: ``run.json`` (state),
``scene.json``, ``options.json``, ``events.jsonl`` (one progress event a line), ``result.json``
(byte for byte what ``parkmind plan --out`` writes) and, for an ``openai`` run, ``transcript.jsonl``.
So a restart loses only the runs in flight (they become ``interrupted``); finished runs are read
back from their folder. Processes come from a forkserver that has the planning stack preloaded
(``spawn`` where there is no forkserver), so two runs share no memory and cannot interfere.
"""

from __future__ import annotations

import json
import logging
import multiprocessing
import re
import secrets
import shutil
import threading
from dataclasses import dataclass, field
from datetime import datetime, timezone
from multiprocessing.connection import wait
from pathlib import Path
from typing import Any, Callable

from parkmind.errors import ConfigError
from parkmind.io import scene_to_json
from parkmind.io.results import json_ready
from parkmind.redact import redact, redact_text

log = logging.getLogger("parkmind.web")

STATES = ("queued", "running", "done", "failed", "cancelled", "interrupted")
FINAL_STATES = frozenset(("done", "failed", "cancelled", "interrupted"))
RUN_ID = re.compile(r"[0-9a-f]{12}")
TERMINATE_GRACE = 2.0  # [s] after SIGTERM, a worker that is still alive is killed
WORKER_MODULE = "parkmind.web.worker"


def _now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="milliseconds")


class UnknownRun(KeyError):
    """No run with this id (neither in flight nor in the runs folder)."""


@dataclass(eq=False)
class Run:
    """One planning run. Mutable; every field is guarded by :attr:`lock`."""

    id: str
    folder: Path
    scene: str
    options: dict
    created: str = field(default_factory=_now)
    state: str = "queued"
    started: str | None = None
    finished: str | None = None
    error: str | None = None
    success: bool | None = None
    status: str | None = None
    message: str | None = None
    events: list[dict] = field(default_factory=list)
    cancel_requested: bool = False
    process: Any = None
    thread: threading.Thread | None = field(default=None, repr=False)
    lock: threading.Lock = field(default_factory=threading.Lock, repr=False)

    def info(self) -> dict:
        """JSON of the run (what ``GET /api/runs/{id}`` answers, without events)."""
        return {"id": self.id, "state": self.state, "scene": self.scene, "options": self.options,
                "created": self.created, "started": self.started, "finished": self.finished,
                "success": self.success, "status": self.status, "message": self.message, "error": self.error,
                "event_count": len(self.events), "has_result": (self.folder / "result.json").is_file(),
                "has_transcript": (self.folder / "transcript.jsonl").is_file()}

    def save(self) -> None:
        info = self.info()
        info.pop("event_count")
        info.pop("has_result")
        info.pop("has_transcript")
        tmp = self.folder / "run.json.tmp"
        tmp.write_text(json.dumps(info, indent=1) + "\n", encoding="utf-8")
        tmp.replace(self.folder / "run.json")


class RunManager:
    """Starts, tracks and cancels planning runs; see the module docstring.

    ``workers`` runs execute at once (the others wait, ``queued``)."""

    def __init__(self, runs_dir: Path, *, workers: int = 2, start_method: str | None = None):
        if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
            raise ConfigError(f"workers must be an integer >= 1, got {workers!r}")
        self.runs_dir = Path(runs_dir)
        self.workers = workers
        methods = multiprocessing.get_all_start_methods()
        method = start_method or ("forkserver" if "forkserver" in methods else "spawn")
        self._context = multiprocessing.get_context(method)
        self._slots = threading.Semaphore(workers)
        self._runs: dict[str, Run] = {}
        self._lock = threading.Lock()
        self._closed = False

    # -- lifecycle ---------------------------------------------------------------------------------
    def start(self) -> None:
        """Create the runs folder, mark runs a previous server left in flight ``interrupted`` and
        warm the forkserver up in the background."""
        self.runs_dir.mkdir(parents=True, exist_ok=True)
        for info_file in self.runs_dir.glob("*/run.json"):
            try:
                info = json.loads(info_file.read_text(encoding="utf-8"))
            except (OSError, ValueError):
                continue
            if info.get("state") not in FINAL_STATES:
                info.update(state="interrupted", finished=info.get("finished") or _now(),
                            error="the server stopped while this run was in flight")
                info_file.write_text(json.dumps(info, indent=1) + "\n", encoding="utf-8")
        if self._context.get_start_method() == "forkserver":
            self._context.set_forkserver_preload([WORKER_MODULE])
            threading.Thread(target=self._warm_up, name="parkmind-forkserver-warm-up", daemon=True).start()

    def _warm_up(self) -> None:
        try:
            p = self._context.Process(target=_noop)
            p.start()
            p.join()
        except Exception:  # noqa: BLE001 - only a speed-up; the first run will start it instead
            log.exception("forkserver warm-up failed")

    def shutdown(self) -> None:
        """Cancel every run in flight and wait for the worker processes to end."""
        self._closed = True
        with self._lock:
            live = list(self._runs.values())
        for run in live:
            self.cancel(run.id, reason="interrupted")
        for run in live:
            if run.thread is not None:  # it records the final state once its process has ended
                run.thread.join(2 * TERMINATE_GRACE + 1.0)

    # -- runs ----------------------------------------------------------------------------------------
    def submit(self, scene, scene_dict: dict, options: dict, *, replay_text: str | None = None,
               check: Callable[[dict], None] | None = None) -> Run:
        """Start a run of ``scene`` (a checked :class:`~parkmind.scene.scene.Scene`, ``scene_dict`` its
        JSON) with plan ``options`` (PlanRequest fields, already checked). ``replay_text`` is the
        transcript a ``replay`` decider reads; ``check(job_options)``, if given, runs once the run's
        files are written and before anything starts: if it raises, the run is removed and the
        exception propagates. Raises :class:`ConfigError` after shutdown."""
        if self._closed:
            raise ConfigError("the server is shutting down; no new runs")
        run_id = secrets.token_hex(6)
        folder = self.runs_dir / run_id
        folder.mkdir(parents=True)
        job_options = dict(options)
        if replay_text is not None:
            (folder / "replay.jsonl").write_text(replay_text, encoding="utf-8")
            job_options["transcript"] = str(folder / "replay.jsonl")
        if options.get("planner", "se-llm-ocp") == "se-llm-ocp" and _records_transcript(options.get("decider")):
            job_options["record"] = str(folder / "transcript.jsonl")
        (folder / "scene.json").write_text(scene_to_json(scene), encoding="utf-8")
        (folder / "options.json").write_text(json.dumps(options, indent=1) + "\n", encoding="utf-8")
        if check is not None:
            try:
                check(job_options)
            except BaseException:
                shutil.rmtree(folder, ignore_errors=True)
                raise
        run = Run(run_id, folder, scene.name, dict(options))
        with run.lock:
            run.save()
        with self._lock:
            self._runs[run_id] = run
        job = {"scene": scene_dict, "options": job_options}
        run.thread = threading.Thread(target=self._drive, args=(run, job), name=f"parkmind-run-{run_id}", daemon=True)
        run.thread.start()
        return run

    def folder(self, run_id: str) -> Path:
        """The folder of run ``run_id``; :class:`UnknownRun` if there is no such run."""
        if not RUN_ID.fullmatch(run_id or ""):
            raise UnknownRun(run_id)
        folder = self.runs_dir / run_id
        if not (folder / "run.json").is_file():
            raise UnknownRun(run_id)
        return folder

    def info(self, run_id: str) -> dict:
        """The run's JSON (in flight: from memory; finished: from its folder)."""
        run = self._runs.get(run_id)
        if run is not None:
            with run.lock:
                return run.info()
        folder = self.folder(run_id)
        info = json.loads((folder / "run.json").read_text(encoding="utf-8"))
        info["event_count"] = len(self._read_events(folder))
        info["has_result"] = (folder / "result.json").is_file()
        info["has_transcript"] = (folder / "transcript.jsonl").is_file()
        return info

    def events(self, run_id: str, since: int = 0) -> tuple[list[dict], str]:
        """Progress events ``since`` (0-based sequence number) and the run's state."""
        run = self._runs.get(run_id)
        if run is not None:
            with run.lock:
                return list(run.events[since:]), run.state
        folder = self.folder(run_id)
        state = json.loads((folder / "run.json").read_text(encoding="utf-8")).get("state", "interrupted")
        return self._read_events(folder)[since:], state

    def result_text(self, run_id: str) -> str | None:
        """The result JSON text of a finished run (None while there is none)."""
        path = self.folder(run_id) / "result.json"
        return path.read_text(encoding="utf-8") if path.is_file() else None

    def file_text(self, run_id: str, name: str) -> str | None:
        path = self.folder(run_id) / name
        return path.read_text(encoding="utf-8") if path.is_file() else None

    def list(self, limit: int = 50) -> list[dict]:
        """The newest ``limit`` runs (in flight and finished), newest first."""
        infos = []
        for info_file in self.runs_dir.glob("*/run.json"):
            try:
                infos.append(self.info(info_file.parent.name))
            except (OSError, ValueError, UnknownRun):
                continue
        infos.sort(key=lambda i: i.get("created") or "", reverse=True)
        return infos[:limit]

    def cancel(self, run_id: str, *, reason: str = "cancelled") -> dict:
        """Cancel a queued or running run (its process is terminated); a finished run is left as it is."""
        run = self._runs.get(run_id)
        if run is None:
            return self.info(run_id)  # finished (or unknown: UnknownRun)
        with run.lock:
            if run.state in FINAL_STATES:
                return run.info()
            run.cancel_requested = True
            proc = run.process
            if run.state == "queued":
                self._finish(run, reason, error="cancelled before it started" if reason == "cancelled" else
                             "the server stopped before this run started")
        if proc is not None and proc.is_alive():
            proc.terminate()
            threading.Thread(target=_reap, args=(proc,), daemon=True).start()
        with run.lock:
            return run.info()

    # -- internals ----------------------------------------------------------------------------------
    def _drive(self, run: Run, job: dict) -> None:
        """Thread body: wait for a slot, run the worker, collect its messages, finish the run."""
        with self._slots:
            with run.lock:
                if run.cancel_requested or run.state in FINAL_STATES:
                    self._forget(run)
                    return
                from parkmind.web import worker

                receiver, sender = self._context.Pipe(duplex=False)
                proc = self._context.Process(target=worker.main, args=(sender, job), name=f"parkmind-run-{run.id}")
                proc.start()
                sender.close()
                run.process = proc
                run.state, run.started = "running", _now()
                run.save()
            outcome = self._collect(run, receiver, proc)
            proc.join(TERMINATE_GRACE)
            with run.lock:
                kind, payload = outcome
                if run.cancel_requested:
                    reason = "interrupted" if self._closed else "cancelled"
                    self._finish(run, reason, error=("cancelled by the user" if reason == "cancelled"
                                                     else "the server stopped while this run was in flight"))
                elif kind == "result":
                    self._write_result(run, payload)
                    self._finish(run, "done")
                elif kind == "error":
                    self._finish(run, "failed", error=payload)
                elif kind == "crash":
                    log.error("run %s crashed:\n%s", run.id, payload)
                    last = payload.strip().splitlines()[-1] if payload.strip() else "unknown error"
                    self._finish(run, "failed", error=f"internal error in the worker ({last}); see the server log")
                else:
                    self._finish(run, "failed", error=f"the worker process ended without a result (exit code "
                                                      f"{proc.exitcode})")
            receiver.close()
            self._forget(run)

    def _collect(self, run: Run, receiver, proc) -> tuple[str, Any]:
        """Read the worker's messages until it sends its outcome or dies."""
        while True:
            ready = wait([receiver, proc.sentinel])
            if receiver in ready:
                try:
                    kind, payload = receiver.recv()
                except (EOFError, OSError):
                    return ("ended", None)
                if kind == "event":
                    self._add_event(run, payload)
                    continue
                return (kind, payload)
            if not receiver.poll():
                return ("ended", None)

    def _add_event(self, run: Run, event: dict) -> None:
        with run.lock:
            event = redact({"seq": len(run.events), **json_ready(event)})  # strict JSON: NaN/inf become null
            run.events.append(event)
            with (run.folder / "events.jsonl").open("a", encoding="utf-8") as f:
                f.write(json.dumps(event, allow_nan=False, default=str) + "\n")

    def _write_result(self, run: Run, text: str) -> None:
        text = redact_text(text)
        (run.folder / "result.json").write_text(text, encoding="utf-8")
        data = json.loads(text)
        run.success, run.status, run.message = bool(data.get("success")), data.get("status"), data.get("message")

    def _finish(self, run: Run, state: str, *, error: str | None = None) -> None:
        """Final state (caller holds ``run.lock``): record it, add the closing event, save."""
        run.state, run.finished, run.error = state, _now(), None if error is None else redact_text(error)
        event = {"seq": len(run.events), "event": "finished", "state": state, "success": run.success,
                 "status": run.status, "message": run.message, "error": run.error}
        run.events.append(event)
        with (run.folder / "events.jsonl").open("a", encoding="utf-8") as f:
            f.write(json.dumps(event, allow_nan=False, default=str) + "\n")
        run.save()

    def _forget(self, run: Run) -> None:
        with self._lock:
            self._runs.pop(run.id, None)

    @staticmethod
    def _read_events(folder: Path) -> list[dict]:
        path = folder / "events.jsonl"
        if not path.is_file():
            return []
        events = []
        for line in path.read_text(encoding="utf-8").splitlines():
            try:
                events.append(json.loads(line))
            except ValueError:
                continue
        return events


def _noop() -> None:
    """Target of the warm-up process."""


def _reap(proc) -> None:
    """Kill a terminated worker that did not end within the grace period."""
    proc.join(TERMINATE_GRACE)
    if proc.is_alive():
        proc.kill()
        proc.join(TERMINATE_GRACE)


def _records_transcript(decider: str | None) -> bool:
    """Whether the run's decider writes a transcript (served at /api/runs/{id}/transcript)."""
    from parkmind.decision.registry import DEFAULT_DECIDER, decider_flag

    try:
        return decider_flag(decider or DEFAULT_DECIDER, "records_transcript")
    except ConfigError:  # the options were checked before: an unknown name fails in the worker, as it should
        return False
