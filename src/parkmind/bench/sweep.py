"""``run_bench``: the paper's evaluation protocol (§IV) over a suite, written as it goes.

Protocol: the same scenes, vehicle, controller, validator and metric definitions for every
planner. Deterministic planners (the baselines) and SE-LLM-OCP with a deterministic decider
(``geometric``, ``replay`` of one transcript) run once per scene; SE-LLM-OCP with a stochastic
decider (``openai``) runs ``runs`` independent times per scene (default 3), all of which are
recorded and enter the tables (no best-run selection). Each SE-LLM-OCP run has at most
``attempts`` planning attempts (default 3). ``ablations`` (Table II) adds, for SE-LLM-OCP only,
the runs of each variant with one component removed (:data:`parkmind.bench.tasks.ABLATIONS`),
as many per scene as the full method; ``no-knowledge`` needs ``kb`` (without it, or with an empty
base, the variant would be the full method: a ConfigError). The knowledge base is read once,
its version is fixed for the whole benchmark (a worker that finds another version records a
crash) and written into every record and the manifest.

Output folder ``out``: ``records.jsonl`` (one line per finished run, :mod:`parkmind.bench.records`),
``bench.json`` (the manifest: settings, suite with scene hashes, knowledge-base version,
controller settings, one entry per invocation), ``scenes/<id>.json`` (copies of the scenes run),
``transcripts/`` (openai decider), then ``table1.md``, ``table1.csv`` (``table2.md``,
``table2.csv`` with ablations), ``figures/`` and ``report.html`` (:func:`parkmind.bench.report.build_outputs`).

Resume: with ``resume=True`` the runs whose ``run_key`` is already in ``records.jsonl`` are
skipped (``retry_crashed=True`` runs crashed ones again); the settings must be those of the
manifest (planners and ablations may be added). Without ``resume`` a folder that holds
records is an error, so nothing is overwritten by accident. Tasks go out scene by scene (every
planner of a scene before the next scene), so an interrupted benchmark has complete
comparisons for its first scenes.
"""

from __future__ import annotations

import datetime as _dt
import json
import math
import os
import time
from contextlib import closing, contextmanager
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Callable

from parkmind import __version__
from parkmind.bench.executors import Executor, LocalExecutor
from parkmind.bench.records import RECORDS_FILE, RecordWriter, read_records
from parkmind.bench.report import MANIFEST_FILE, SCENES_DIR, Outputs, build_outputs
from parkmind.bench.suite import SceneEntry, resolve_suite
from parkmind.bench.tasks import (
    DECIDER_PLANNERS,
    DEFAULT_ATTEMPTS,
    DEFAULT_RUNS,
    DeciderSpec,
    RunTask,
    check_ablations,
)
from parkmind.decision.registry import check_decider, decider_factory, decider_flag
from parkmind.errors import ConfigError, UnsupportedPlatformError
from parkmind.knowledge.base import EMPTY

MANIFEST_FORMAT = "parkmind-bench/1"
NO_KNOWLEDGE_NEEDS_KB = ("ablation no-knowledge needs a non-empty knowledge base (--kb FILE or the shipped one): "
                         "with the empty base the full method already is the no-knowledge variant")
TRANSCRIPTS_DIR = "transcripts"


@dataclass(frozen=True)
class BenchConfig:
    """What is benchmarked (see the module docstring); ``kb`` is a knowledge-base JSON file,
    ``"shipped"`` (the evolved base that ships with parkmind, the default) or ``"empty"`` / None
    (the paper's zero-shot setting); ``ablations`` are keys of
    :data:`~parkmind.bench.tasks.ABLATIONS` (Table II variants of SE-LLM-OCP, besides the full
    method)."""

    suite: str = "builtin"
    planners: tuple[str, ...] = ("hybrid-astar", "direct-ocp", "ha-ocp", "smc-ocp", "se-llm-ocp")
    decider: DeciderSpec = field(default_factory=DeciderSpec)
    runs: int = DEFAULT_RUNS
    simulate: bool = False
    budget: float = 60.0
    attempts: int = DEFAULT_ATTEMPTS
    kb: str | None = "shipped"
    ablations: tuple[str, ...] = ()

    def check(self) -> None:
        """ConfigError for anything that would fail only later, in a worker."""
        from parkmind.planning import PLANNERS

        if not self.planners:
            raise ConfigError(f"no planners given; choose from {', '.join(PLANNERS)} (or 'module:attribute')")
        unknown = [p for p in self.planners if p not in PLANNERS and ":" not in p]
        if unknown:
            raise ConfigError(f"unknown planner(s) {', '.join(unknown)}; choose from {', '.join(PLANNERS)} "
                              "(or 'module:attribute' for your own)")
        for name, value, lo in (("runs", self.runs, 1), ("attempts", self.attempts, 1)):
            if isinstance(value, bool) or not isinstance(value, int) or value < lo:
                raise ConfigError(f"{name} must be an integer >= {lo}, got {value!r}")
        b = self.budget
        if isinstance(b, bool) or not isinstance(b, (int, float)) or not (math.isfinite(b) and b > 0):
            raise ConfigError(f"budget must be a finite number of seconds > 0, got {b!r}")
        d = self.decider
        decider_factory(d.name)  # unknown names fail here whatever the planners
        check_ablations(self.ablations)
        if self.ablations and not any(p in DECIDER_PLANNERS for p in self.planners):
            raise ConfigError(f"ablations apply to {', '.join(DECIDER_PLANNERS)} only; add it to --planners")
        if "no-knowledge" in self.ablations and self.kb in (None, "empty"):
            raise ConfigError(NO_KNOWLEDGE_NEEDS_KB)
        if any(p in DECIDER_PLANNERS for p in self.planners):
            if decider_flag(d.name, "replays_transcript") and (d.transcript is None or not Path(d.transcript).exists()):
                raise ConfigError(f"--decider {d.name} needs --transcript FILE or the transcripts folder of an earlier "
                                  f"benchmark; {d.transcript!r} does not exist")
            check_decider(d.name, d.options())

    def identity(self, entries: list[SceneEntry], kb_version: str) -> dict:
        """Settings that must not change between an interrupted benchmark and its ``--resume``."""
        return {
            "suite": [[e.id, e.hash] for e in entries],
            "decider": self.decider.identity(),
            "runs": self.runs,
            "simulate": self.simulate,
            "budget": float(self.budget),
            "attempts": self.attempts,
            "knowledge_version": kb_version,
        }


@dataclass
class Tally:
    """Counts so far: ``total`` runs of the benchmark, ``skipped`` (already recorded), ``done``
    (recorded, skipped ones included), and among the done runs ``validated``, ``failed``
    (planning failed), ``crashed``, ``cl_success`` (closed-loop successes)."""

    total: int = 0
    skipped: int = 0
    done: int = 0
    validated: int = 0
    failed: int = 0
    crashed: int = 0
    cl_success: int = 0

    def add(self, record: dict) -> None:
        self.done += 1
        outcome = record.get("outcome")
        if outcome == "crashed":
            self.crashed += 1
        elif outcome == "validated":
            self.validated += 1
        else:
            self.failed += 1
        if (record.get("execution") or {}).get("success"):
            self.cl_success += 1


@dataclass(frozen=True)
class BenchSummary:
    """What :func:`run_bench` did: the folder, the tally, the outputs, the wall time [s]."""

    out: Path
    tally: Tally
    outputs: Outputs | None
    wall_time: float
    executor: dict
    refused: dict = field(default_factory=dict)  # planner -> scene ids it does not support (no runs)


def _supports(planner: str, kinematics: str) -> bool:
    """Whether the built-in planner ``planner`` plans for ``kinematics`` (plugins: assumed yes)."""
    from parkmind.planning import PLANNERS
    from parkmind.planning.registry import planner_platforms

    return planner not in PLANNERS or kinematics in planner_platforms(planner)


def unsupported_runs(config: BenchConfig, entries: list[SceneEntry]) -> dict[str, list[str]]:
    """Planner -> the scene ids it refuses (its ``platforms`` do not include the scene's kinematics)."""
    out: dict[str, list[str]] = {}
    for p in dict.fromkeys(config.planners):
        refused = [e.id for e in entries if not _supports(p, e.kinematics)]
        if refused:
            out[p] = refused
    return out


def build_tasks(config: BenchConfig, entries: list[SceneEntry], *, kb_version: str, kb_path: str | None,
                out: Path | None = None) -> list[RunTask]:
    """Every run of the benchmark, scene by scene, planner by planner (SE-LLM-OCP: the full
    method, then each ablation variant in the given order), run by run."""
    planners = list(dict.fromkeys(config.planners))
    tasks = []
    transcript_dir = None if out is None else str(Path(out).resolve() / TRANSCRIPTS_DIR)
    for e in entries:
        for p in planners:
            if not _supports(p, e.kinematics):  # refused: see unsupported_runs
                continue
            if p in DECIDER_PLANNERS:
                n = 1 if config.decider.deterministic else config.runs
                kw = dict(decider=config.decider, attempts=config.attempts, kb_version=kb_version, kb_path=kb_path,
                          transcript_dir=transcript_dir if config.decider.records_transcript else None)
                variants = [kw] + [
                    dict(kw, ablation=a, **(dict(kb_version=EMPTY.version, kb_path=None) if a == "no-knowledge" else {}))
                    for a in dict.fromkeys(config.ablations)]
            else:
                n, variants = 1, [dict(kb_version=kb_version)]
            for kw in variants:
                for k in range(n):
                    tasks.append(RunTask(e.id, e.spec, e.hash, p, run_index=k, simulate=config.simulate,
                                         budget=float(config.budget), **kw))
    return tasks


def _now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")


def _knowledge(config: BenchConfig) -> tuple[str, str | None]:
    from parkmind.knowledge.store import knowledge_path, resolve_knowledge

    knowledge = resolve_knowledge(config.kb)
    if knowledge.version == EMPTY.version:
        return EMPTY.version, None
    return knowledge.version, knowledge_path(config.kb)


def _prepare_folder(out: Path, config: BenchConfig, entries: list[SceneEntry], kb_version: str,
                    executor: Executor, resume: bool) -> None:
    """Check the folder against ``resume``, write the manifest and the scene copies."""
    from parkmind.io import load_scene, write_scene_json

    existing = read_records(out / RECORDS_FILE)
    manifest_path = out / MANIFEST_FILE
    manifest = None
    if manifest_path.exists():
        try:
            manifest = json.loads(manifest_path.read_text(encoding="utf-8"))
        except ValueError as exc:
            raise ConfigError(f"{manifest_path}: not a benchmark manifest ({exc}); restore it or choose another --out") from None
    identity = config.identity(entries, kb_version)
    if existing.records and not resume:
        raise ConfigError(f"{out} already holds {len(existing.records)} benchmark records; pass --resume to finish "
                          "that benchmark, or choose an empty --out folder")
    if resume and manifest is not None and manifest.get("identity") != identity:
        old = manifest.get("identity") or {}
        diff = sorted(k for k in set(old) | set(identity) if old.get(k) != identity.get(k))
        raise ConfigError(f"{out} holds a benchmark with other settings ({', '.join(diff)} differ); --resume needs "
                          "the same suite, decider, runs, --simulate, budget, attempts and knowledge base "
                          "(planners and ablations may be added), or choose another --out")
    old = (manifest or {}).get("config", {})
    cfg = asdict(config)
    for added in ("planners", "ablations"):  # may be added on resume: the manifest lists all so far
        cfg[added] = list(dict.fromkeys([*(old.get(added) or []), *getattr(config, added)]))
    from parkmind.control import ControllerParams

    new = {
        "format": MANIFEST_FORMAT,
        "config": cfg,
        "identity": identity,
        "knowledge_version": kb_version,
        "suite": [asdict(e) for e in entries],
        "controller": ControllerParams().to_dict(),
        "parkmind_version": __version__,
        "created": (manifest or {}).get("created", _now()),
        "invocations": [*((manifest or {}).get("invocations") or []),
                        {"started": _now(), "resume": resume, "planners": list(config.planners),
                         "ablations": list(config.ablations), "executor": executor.describe()}],
    }
    tmp = manifest_path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(new, indent=1) + "\n", encoding="utf-8")
    tmp.replace(manifest_path)
    scenes = out / SCENES_DIR
    scenes.mkdir(exist_ok=True)
    for e in entries:
        path = scenes / f"{e.id}.json"
        if not path.exists():
            write_scene_json(load_scene(e.spec), path)


ProgressFn = Callable[[Tally, "dict | None"], None]


def run_bench(
    config: BenchConfig,
    out: str | Path,
    *,
    executor: Executor | None = None,
    resume: bool = False,
    retry_crashed: bool = False,
    progress: ProgressFn | None = None,
    report: bool = True,
    figures: bool = True,
) -> BenchSummary:
    """Run the benchmark ``config`` into the folder ``out`` (see the module docstring).

    ``executor`` defaults to :class:`~parkmind.bench.executors.LocalExecutor` (one worker per
    core). ``progress(tally, record)`` is called once before the first run (record None) and
    after each record is on disk. ``report`` builds the tables and report.html at the end (with
    the per-scene ``figures``). A ``KeyboardInterrupt`` propagates after the workers are
    stopped; every record written before it stays in ``records.jsonl``."""
    t0 = time.perf_counter()
    config.check()
    out = Path(out)
    executor = executor or LocalExecutor()
    entries = resolve_suite(config.suite)
    refused = unsupported_runs(config, entries)
    if refused and all(len(ids) == len(entries) for ids in refused.values()) and len(refused) == len(set(config.planners)):
        kinds = sorted({e.kinematics for e in entries})
        raise UnsupportedPlatformError(
            f"no planner of {', '.join(dict.fromkeys(config.planners))} supports the suite's vehicles "
            f"(kinematics {', '.join(kinds)}); for the robot suite use --planners se-llm-ocp")
    kb_version, kb_path = _knowledge(config)
    if "no-knowledge" in config.ablations and kb_version == EMPTY.version:
        raise ConfigError(f"{NO_KNOWLEDGE_NEEDS_KB} ({config.kb} has no entries)")
    with folder_lock(out):
        _prepare_folder(out, config, entries, kb_version, executor, resume)
        tasks = build_tasks(config, entries, kb_version=kb_version, kb_path=kb_path, out=out)
        existing = read_records(out / RECORDS_FILE)
        done = {r["run_key"]: r for r in existing.records if not (retry_crashed and r.get("outcome") == "crashed")}
        todo = [t for t in tasks if t.run_key not in done]
        tally = Tally(total=len(tasks), skipped=len(tasks) - len(todo))
        for t in tasks:
            if t.run_key in done:
                tally.add(done[t.run_key])
        if progress is not None:
            progress(tally, None)
        with RecordWriter(out / RECORDS_FILE) as writer, closing(executor.run(todo)) as records:
            for record in records:
                writer.append(record)
                tally.add(record)
                if progress is not None:
                    progress(tally, record)
        outputs = build_outputs(out, figures=figures) if report else None
    return BenchSummary(out, tally, outputs, time.perf_counter() - t0, executor.describe(), refused)


LOCK_FILE = ".bench.lock"


@contextmanager
def folder_lock(out: Path):
    """Hold an exclusive lock on ``out`` for one benchmark (``flock`` on ``out/.bench.lock``,
    released when the process ends, however it ends): a second ``parkmind bench`` on the same
    folder -- e.g. a ``--resume`` while the interrupted one still runs -- is a ConfigError, not
    two writers appending to one records.jsonl. Where ``fcntl`` is missing (Windows) there is
    no lock."""
    out.mkdir(parents=True, exist_ok=True)
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX
        yield
        return
    with open(out / LOCK_FILE, "a+", encoding="utf-8") as fh:
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            fh.seek(0)
            holder = fh.read().strip() or "another process"
            raise ConfigError(f"{out} is in use by another parkmind bench ({holder}); wait for it to finish "
                              "(or stop it), or choose another --out") from None
        fh.seek(0)
        fh.truncate()
        fh.write(f"pid {os.getpid()}\n")
        fh.flush()
        try:
            yield
        finally:
            fh.seek(0)
            fh.truncate()
            fcntl.flock(fh.fileno(), fcntl.LOCK_UN)
