"""One benchmark run: the task that names it, its stable key, and :func:`execute`, which runs it.

A :class:`RunTask` is everything that determines a run's outcome: scene (id, spec, content
hash), planner, decider (SE-LLM-OCP only), run index, options (closed loop on/off, attempt limit),
planning budget, knowledge-base version and, for a Table II variant of SE-LLM-OCP, the ablation
(:data:`ABLATIONS`). :attr:`RunTask.run_key` is a hash of exactly these
(paths where files are read or written are not part of it), so ``--resume`` recognises a run
whatever the order or executor, and re-runs it when the scene or a setting changed.

:func:`execute` never raises (except ``KeyboardInterrupt``/``SystemExit``): it loads the scene,
builds the planner, plans within the budget and, with ``simulate``, executes a *validated*
trajectory in closed loop with the shared Stanley--PID controller (paper §IV: closed-loop
success requires successful planning; only validated plans enter execution). Any exception
becomes a record with ``outcome = "crashed"`` and ``error = {stage, type, message,
traceback}``, keeping whatever finished before it. The record format is in docs/bench.md.

Planners are the names of :data:`parkmind.planning.PLANNERS` or ``"module:attribute"``, a
callable importable in the worker processes that returns a :class:`~parkmind.planning.Planner`
(your own planner benchmarked on the same scenes, validator and controller); a callable with a
``knowledge`` parameter receives the run's knowledge base.

With ``detail`` (the offline knowledge loop sets it) the record also holds ``attempts_detail``:
per attempt of SE-LLM-OCP a compact summary (:func:`attempt_summary`) of the proposal, its
rationales and notes, the failure evidence, the feedback and the validation errors — what a
failure dossier is made of — and ``knowledge_retrieved``, the entries the decider received.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import json
import os
import platform
import socket
import traceback
from dataclasses import asdict, dataclass, field
from pathlib import Path

from parkmind import __version__
from parkmind.bench.measure import MemoryProbe
from parkmind.decision.base import DeciderOptions
from parkmind.decision.registry import decider_deterministic, decider_flag, decider_identity, make_decider
from parkmind.errors import ConfigError
from parkmind.io.results import json_ready
from parkmind.knowledge.base import EMPTY
from parkmind.plugins import load_object

RECORD_FORMAT = "parkmind-bench-record/1"
DEFAULT_RUNS = 3  # independent runs per scene of a stochastic decider (paper §IV)
DEFAULT_ATTEMPTS = 3  # planning attempts per run of SE-LLM-OCP (paper §IV)
DECIDER_PLANNERS = ("se-llm-ocp",)  # planners that take a decider, attempts and a knowledge base
#: Table II variants of SE-LLM-OCP (one component removed each): name -> the paper's row label,
#: in the paper's row order. ``no-knowledge`` runs with the empty knowledge base, ``no-feedback``
#: with ``OnlineOptions(feedback=False)``, ``no-soft-constraints`` with
#: ``GroundingParams(soft_constraints=False)``.
ABLATIONS = {
    "no-knowledge": "w/o evolved knowledge",
    "no-feedback": "w/o failure feedback",
    "no-soft-constraints": "w/o soft constraints",
}


@dataclass(frozen=True)
class DeciderSpec:
    """How to build the decider in the worker: ``name`` (a name of
    :data:`parkmind.decision.registry.DECIDERS` or ``"module:Class"`` of your own), the server
    ``base_url`` and ``model`` (openai), ``image`` (attach the scene picture) and ``transcript``
    (a decider that replays one: one transcript file for every run, or the ``transcripts`` folder
    of an earlier benchmark with one file per run, see :func:`transcript_name`)."""

    name: str = "geometric"
    base_url: str | None = None
    model: str | None = None
    image: bool = True
    transcript: str | None = None
    timeout: float | None = None  # [s] per LLM request (openai); None: the decider's default
    retries: int | None = None  # [-] retries of an LLM server fault (openai); None: the default

    def options(self, *, record: str | Path | None = None, transcript: str | Path | None = None) -> DeciderOptions:
        """The decider's build options (``record`` / ``transcript``: this run's files)."""
        return DeciderOptions(base_url=self.base_url, model=self.model, image=self.image, record=record,
                              transcript=self.transcript if transcript is None else transcript,
                              timeout=self.timeout, retries=self.retries)

    @property
    def per_run_transcripts(self) -> bool:
        """True when ``transcript`` is a folder with one transcript per run."""
        return self.transcript is not None and Path(self.transcript).is_dir()

    @property
    def deterministic(self) -> bool:
        """True when one run per scene suffices: the decider class says so, except with a
        transcript folder (one transcript per run, so as many runs as were recorded)."""
        if self.per_run_transcripts:
            return False
        return decider_deterministic(self.name)

    @property
    def records_transcript(self) -> bool:
        """The decider writes a transcript (the bench gives each run its own file)."""
        return decider_flag(self.name, "records_transcript")

    def identity(self) -> dict:
        """The fields that decide the outcome (the decider's own :meth:`~parkmind.decision.base.Decider.identity`:
        the server URL does not, the model does)."""
        return decider_identity(self.name, self.options())


def check_ablations(names) -> None:
    """ConfigError unless every name is a key of :data:`ABLATIONS`."""
    unknown = [a for a in names if a not in ABLATIONS]
    if unknown:
        raise ConfigError(f"unknown ablation(s) {', '.join(map(str, unknown))}; choose from {', '.join(ABLATIONS)}")


def transcript_name(scene_id: str, run_index: int, ablation: str | None = None) -> str:
    """File name of one run's LLM transcript in ``<out>/transcripts`` (an ablation variant's
    transcripts carry its name: ``<scene>__<ablation>__r<k>.jsonl``)."""
    return f"{scene_id}{'__' + ablation if ablation else ''}__r{run_index}.jsonl"


@dataclass(frozen=True)
class RunTask:
    """One run (see the module docstring). ``decider`` and ``attempts`` are None for planners
    without a decider; ``kb_path`` is read in the worker and must have version ``kb_version``;
    ``transcript_dir`` is where an openai decider writes this run's transcript; ``ablation`` is
    None (the full method) or a key of :data:`ABLATIONS` (SE-LLM-OCP only)."""

    scene_id: str
    scene_spec: str
    scene_hash: str
    planner: str
    run_index: int = 0
    decider: DeciderSpec | None = None
    simulate: bool = False
    attempts: int | None = None
    budget: float = 60.0
    kb_version: str = field(default_factory=lambda: EMPTY.version)
    kb_path: str | None = None
    transcript_dir: str | None = None
    ablation: str | None = None
    detail: bool = False

    @property
    def options(self) -> dict:
        return {"simulate": self.simulate, "attempts": self.attempts}

    def identity(self) -> dict:
        """What :attr:`run_key` hashes (``ablation`` only when set, so the full method's keys are
        those of benchmarks recorded before ablations existed)."""
        d = {
            "scene_id": self.scene_id,
            "scene_hash": self.scene_hash,
            "planner": self.planner,
            "decider": None if self.decider is None else self.decider.identity(),
            "run_index": self.run_index,
            "options": self.options,
            "budget": float(self.budget),
            "kb_version": self.kb_version,
        }
        if self.ablation is not None:
            d["ablation"] = self.ablation
        if self.detail:
            d["detail"] = True
        return d

    @property
    def run_key(self) -> str:
        """sha256 of :meth:`identity` as canonical JSON, 20 hex digits."""
        blob = json.dumps(self.identity(), sort_keys=True, separators=(",", ":")).encode("utf-8")
        return hashlib.sha256(blob).hexdigest()[:20]

    @property
    def method(self) -> str:
        """Row key in the tables: the planner, with the decider (and the ablation, if any) for
        SE-LLM-OCP, e.g. ``se-llm-ocp[geometric]``, ``se-llm-ocp[geometric,no-feedback]``."""
        if self.decider is None:
            return self.planner
        d = self.decider
        return f"{self.planner}[{d.name}{':' + d.model if d.model else ''}{',' + self.ablation if self.ablation else ''}]"


# -- building the planner ------------------------------------------------------------------------
def resolve_plugin(spec: str):
    """``"module:attribute"`` -> the object (a Planner factory); ConfigError when it is missing."""
    obj = load_object(spec, "planner")
    if not callable(obj):
        raise ConfigError(f"planner {spec!r} is not callable; it must return a Planner")
    return obj


def build_planner(task: RunTask):
    """The planner of ``task`` (decider, attempt limit, knowledge base and ablation switches for
    SE-LLM-OCP)."""
    from parkmind.planning import Planner, make_planner

    if ":" in task.planner:
        factory = resolve_plugin(task.planner)
        if _takes_knowledge(factory):
            planner = factory(knowledge=_read_knowledge(task))
        else:
            planner = factory()
        if not isinstance(planner, Planner):
            raise ConfigError(f"planner {task.planner!r} returned {type(planner).__name__}, not a parkmind Planner")
        return planner
    if task.ablation is not None:
        check_ablations([task.ablation])
        if task.planner not in DECIDER_PLANNERS:
            raise ConfigError(f"ablation {task.ablation!r} applies to {', '.join(DECIDER_PLANNERS)} only, "
                              f"not to {task.planner!r}")
    if task.planner not in DECIDER_PLANNERS:
        return make_planner(task.planner)
    from parkmind.decision.online import OnlineOptions
    from parkmind.ocp.grounding import GroundingParams
    from parkmind.ocp.sequential import PlanOptions

    knowledge = _read_knowledge(task)
    spec = task.decider or DeciderSpec()
    options = OnlineOptions(max_attempts=task.attempts or DEFAULT_ATTEMPTS, feedback=task.ablation != "no-feedback",
                            plan=PlanOptions(grounding=GroundingParams(
                                soft_constraints=task.ablation != "no-soft-constraints")))
    record = transcript = None
    if spec.records_transcript and task.transcript_dir is not None:
        record = Path(task.transcript_dir) / transcript_name(task.scene_id, task.run_index, task.ablation)
        record.parent.mkdir(parents=True, exist_ok=True)
        record.unlink(missing_ok=True)  # a run interrupted earlier left a partial transcript
    if spec.per_run_transcripts:
        transcript = Path(spec.transcript) / transcript_name(task.scene_id, task.run_index, task.ablation)
    decider = make_decider(spec.name, spec.options(record=record, transcript=transcript))
    return make_planner(task.planner, decider=decider, options=options, knowledge=knowledge)


def _takes_knowledge(factory) -> bool:
    import inspect

    try:
        return "knowledge" in inspect.signature(factory).parameters
    except (TypeError, ValueError):
        return False


def _read_knowledge(task: RunTask):
    """The run's knowledge base (the empty one for the no-knowledge ablation), checked against
    the version the benchmark fixed."""
    knowledge = EMPTY
    if task.kb_path is not None and task.ablation != "no-knowledge":
        from parkmind.knowledge.store import load_knowledge

        knowledge = load_knowledge(task.kb_path)
    if knowledge.version != task.kb_version:
        raise ConfigError(f"knowledge base {task.kb_path or '(empty)'} has version {knowledge.version}, but this "
                          f"benchmark fixed {task.kb_version}; the knowledge base changed during the benchmark")
    return knowledge


# -- the record ----------------------------------------------------------------------------------
NOTES_KEPT = 16  # [-] proposal notes kept per attempt in a detailed record
TEXT_KEPT = 4000  # [characters] of feedback text kept per attempt in a detailed record


def attempt_summary(attempt: dict) -> dict:
    """The compact form of one attempt dict (``AttemptRecord.to_dict``) for failure dossiers:
    no trajectories or solver arrays, only what explains the outcome."""
    segments = attempt.get("segments") or []
    validation = attempt.get("validation") or {}
    return {
        "index": attempt.get("index"),
        "status": attempt.get("status"),
        "success": attempt.get("success"),
        "plan": attempt.get("plan"),
        "proposal_error": attempt.get("proposal_error"),
        "proposal_notes": list(attempt.get("proposal_notes") or [])[:NOTES_KEPT],
        "segment_status": [s.get("status") for s in segments],
        "evidence": attempt.get("evidence"),
        "feedback": None if attempt.get("feedback") is None else str(attempt["feedback"])[:TEXT_KEPT],
        "validation_errors": list(validation.get("errors") or [])[:NOTES_KEPT],
        "timing": attempt.get("timing"),
        "error": None if attempt.get("error") is None else str(attempt["error"])[-TEXT_KEPT:],
    }



def _now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="milliseconds")


def _scene_stats(scene) -> dict:
    return {
        "name": scene.name,
        "family": scene.family,
        "obstacles": len(scene.obstacles),
        "workspace_area": float(scene.workspace.area),  # [m^2]
        "free_area": float(scene.free_space.area),  # [m^2]
        "start_goal_distance": float(((scene.start.x - scene.goal.x) ** 2 + (scene.start.y - scene.goal.y) ** 2) ** 0.5),
    }


def _planning(result) -> dict:
    diag = dict(result.diagnostics)
    return {
        "success": bool(result.success),
        "status": result.status,
        "message": result.message,
        "metrics": None if result.metrics is None else result.metrics.to_dict(),
        "attempts": len(result.attempts),
        "attempt_status": list(diag.get("attempt_status", [])),
        "knowledge_version": result.extra.get("knowledge_version"),
        "decider": result.decider,
        "timing": dict(result.timing),
        "diagnostics": diag,
    }


def _execution(scene, sim) -> dict:
    d = sim.summary()
    d["collided"] = bool(sim.collided)
    d["collision"] = None if sim.collision is None else sim.collision.to_dict(scene.origin)
    return d


def new_record(task: RunTask) -> dict:
    """The record skeleton of ``task`` before it runs (every field, empty results)."""
    return {
        "format": RECORD_FORMAT,
        "run_key": task.run_key,
        "method": task.method,
        "scene_id": task.scene_id,
        "scene": {"spec": task.scene_spec, "hash": task.scene_hash},
        "planner": task.planner,
        "decider": None if task.decider is None else asdict(task.decider),
        "run_index": task.run_index,
        "ablation": task.ablation,
        "options": task.options,
        "budget": float(task.budget),
        "knowledge_version": task.kb_version,
        "outcome": "crashed",
        "planning": None,
        "execution": None,
        "trajectory": None,
        "anchors": None,
        "error": None,
        "cost": None,
        "host": None,
        "started_at": None,
        "finished_at": None,
        "parkmind_version": __version__,
    }


def execute(task: RunTask, *, executor: str = "inline") -> dict:
    """Run ``task`` and return its record (never raises for errors of the run itself)."""
    from parkmind.bench.suite import scene_hash

    probe = MemoryProbe.start()
    rec = new_record(task)
    rec["started_at"] = _now()
    stage = "load"
    try:
        from parkmind.io import load_scene

        scene = load_scene(task.scene_spec)
        rec["scene"].update(_scene_stats(scene))
        if scene_hash(scene) != task.scene_hash:
            raise ConfigError(f"scene {task.scene_spec} changed since the suite was read (hash {scene_hash(scene)}, "
                              f"expected {task.scene_hash}); start the benchmark again")
        stage = "setup"
        planner = build_planner(task)
        stage = "plan"
        result = planner.plan(scene, budget=task.budget)
        rec["planning"] = _planning(result)
        if result.trajectory is not None:
            rec["trajectory"] = result.trajectory.to_dict(scene.origin)
        if result.plan is not None:
            rec["anchors"] = [scene.to_world(g.anchor).as_list() for g in result.grounded]
        rec["outcome"] = "validated" if result.success else "failed"
        if task.detail:
            rec["attempts_detail"] = [attempt_summary(a) for a in result.attempts]
            rec["knowledge_retrieved"] = result.extra.get("knowledge_retrieved", [])
        stage = "execute"
        if task.simulate and result.success and result.trajectory is not None and len(result.trajectory) >= 2:
            from parkmind.control import ControllerParams, Disturbances, simulate

            sim = simulate(scene, result.trajectory, ControllerParams(), Disturbances(), plan_validated=True)
            rec["execution"] = _execution(scene, sim)
    except Exception as exc:  # noqa: BLE001 - every failure of a run is data, not a reason to stop the sweep
        rec["outcome"] = "crashed"
        rec["error"] = {"stage": stage, "type": type(exc).__name__, "message": str(exc),
                        "traceback": traceback.format_exc()}
    rec["cost"] = probe.stop()
    if rec["planning"] is not None:
        rec["cost"]["planning_time"] = rec["planning"]["timing"].get("total")
    rec["host"] = {"hostname": socket.gethostname(), "pid": os.getpid(), "executor": executor,
                   "python": platform.python_version()}
    rec["finished_at"] = _now()
    return json_ready(rec)
