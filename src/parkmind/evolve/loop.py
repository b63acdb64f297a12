"""The offline knowledge self-evolution loop (paper §III-B, Fig. 2).

:func:`evolve` runs the online pipeline (the same planner, decider, attempt limit, budget,
grounding, solver and acceptance settings as ``parkmind bench``, through the bench's executors)
over a training suite with the retained knowledge base; every failure becomes a dossier item.
Failure by failure, in suite order, the reviser proposes a delta (:mod:`parkmind.knowledge.delta`)
and the candidate base is **verified**: the triggering scene first, then every previously
successful scene, stopping at the first one that does not validate. The candidate is promoted
only if all pass; otherwise the retained base stays and the outcome is appended to the dossier
for the next revision of the same failure (at most ``per_trigger`` candidates per failure).
The offline budget is ``candidates`` candidate deltas in all; the loop ends when it is spent or
every failure has been addressed.

**Skipped verification runs.** A previously successful scene is not rerun when the candidate
leaves the entries retrieved for it unchanged (same entries, same content, same order, the
same matched predicates: :func:`parkmind.knowledge.retrieval.retrieval_signature`) *and* the
decider is deterministic: the run's inputs are then identical, so its outcome is too. With an
LLM decider every regression scene is rerun.

**A fixed failure.** Before a failure gets a candidate, it is rerun if a promotion since it
failed changed what it retrieves; if it now validates it joins the solved scenes for free.

**Resume.** The loop is a deterministic function of its settings, the reviser's deltas and the
run outcomes; all three are in the evolve folder (:mod:`parkmind.evolve.workdir`). ``resume``
replays it: recorded runs come from ``runs.jsonl`` and recorded deltas from
``candidates.jsonl``, so an interrupted evolution continues exactly where it stopped and ends
with the same base as an uninterrupted one.
"""

from __future__ import annotations

import datetime as _dt
import time
from contextlib import closing
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Callable

from parkmind.bench.executors import Executor, InlineExecutor
from parkmind.bench.suite import SceneEntry, resolve_suite
from parkmind.bench.tasks import DEFAULT_ATTEMPTS, DeciderSpec, RunTask
from parkmind.errors import ConfigError, KnowledgeFormatError
from parkmind.evolve.dossier import DossierItem, item_from_record
from parkmind.evolve.revisers.base import KnowledgeReviser, Revision, RevisionRequest
from parkmind.evolve.workdir import Workdir
from parkmind.io import load_scene
from parkmind.knowledge.base import EMPTY, KnowledgeBase, Provenance
from parkmind.knowledge.delta import apply_delta, parse_delta
from parkmind.knowledge.features import scene_features
from parkmind.knowledge.retrieval import retrieval_signature, retrieve
from parkmind.knowledge.store import load_knowledge, save_knowledge
from parkmind.plan.schema import MAX_SEGMENTS

START_FILE = "start.json"  # the base the evolution started from, in the evolve folder
PER_TRIGGER = 3  # [-] candidates per failure, at most
DEFAULT_CANDIDATES = 40  # [-] the offline budget: candidate deltas in all


@dataclass(frozen=True)
class EvolveConfig:
    """Settings of one evolution (see the module docstring). ``kb`` is the output base (its
    current content, if the file exists, is the starting point); ``work`` the evolve folder
    (default ``<kb>.evolve``)."""

    suite: str
    kb: str
    work: str | None = None
    planner: str = "se-llm-ocp"
    decider: DeciderSpec = field(default_factory=DeciderSpec)
    attempts: int = DEFAULT_ATTEMPTS
    budget: float = 60.0
    candidates: int = DEFAULT_CANDIDATES
    per_trigger: int = PER_TRIGGER
    max_segments: int = MAX_SEGMENTS

    def check(self) -> None:
        for name, value, lo in (("candidates", self.candidates, 0), ("per_trigger", self.per_trigger, 1),
                                ("attempts", self.attempts, 1)):
            if isinstance(value, bool) or not isinstance(value, int) or value < lo:
                raise ConfigError(f"{name} must be an integer >= {lo}, got {value!r}")
        if isinstance(self.budget, bool) or not isinstance(self.budget, (int, float)) or not self.budget > 0:
            raise ConfigError(f"budget must be a number of seconds > 0, got {self.budget!r}")

    @property
    def work_path(self) -> Path:
        return Path(self.work) if self.work else Path(f"{self.kb}.evolve")


@dataclass
class EvolveProgress:
    """Counts so far (handed to the progress callback after every event)."""

    phase: str = "evaluate"  # "evaluate" (the suite with the starting base), "verify", "done"
    runs: int = 0  # online runs executed in this invocation
    cached: int = 0  # runs taken from runs.jsonl
    skipped: int = 0  # verification runs skipped by the retrieval rule
    candidates: int = 0  # candidates used of the budget
    budget: int = 0
    promotions: int = 0
    solved: int = 0
    scenes: int = 0
    message: str = ""


@dataclass(frozen=True)
class EvolveSummary:
    """What :func:`evolve` did."""

    knowledge: KnowledgeBase
    initial_solved: tuple[str, ...]
    initial_failed: tuple[str, ...]
    solved: tuple[str, ...]
    fixed: tuple[str, ...]  # failures of the starting base that validate at the end
    promotions: int
    candidates: int
    runs: int
    cached: int
    skipped: int
    wall_time: float  # [s]
    work: Path

    def to_dict(self) -> dict:
        return {"knowledge_version": self.knowledge.version, "entries": len(self.knowledge),
                "initial_solved": len(self.initial_solved), "initial_failed": list(self.initial_failed),
                "solved": len(self.solved), "fixed": list(self.fixed), "promotions": self.promotions,
                "candidates": self.candidates, "runs": self.runs, "cached": self.cached, "skipped": self.skipped,
                "wall_time": self.wall_time, "work": str(self.work)}


def _now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")


class _Loop:
    """One evolution (state of :func:`evolve`)."""

    def __init__(self, config: EvolveConfig, work: Workdir, executor: Executor, reviser: KnowledgeReviser,
                 progress: Callable[[EvolveProgress], None] | None):
        self.config = config
        self.work = work
        self.executor = executor
        self.reviser = reviser
        self.progress_fn = progress
        self.state = EvolveProgress(budget=config.candidates)
        self.entries: list[SceneEntry] = resolve_suite(config.suite)
        self.by_id = {e.id: e for e in self.entries}
        self.scenes = {e.id: load_scene(e.spec) for e in self.entries}
        self.deterministic = bool(config.decider.deterministic)
        self.dossier_count = 0

    # -- runs ----------------------------------------------------------------------------------------
    def _task(self, scene_id: str, knowledge: KnowledgeBase) -> RunTask:
        e = self.by_id[scene_id]
        path = self.work.candidate_file(knowledge) if len(knowledge) else None
        return RunTask(e.id, e.spec, e.hash, self.config.planner, decider=self.config.decider,
                       attempts=self.config.attempts, budget=float(self.config.budget),
                       kb_version=knowledge.version, kb_path=None if path is None else str(path), detail=True)

    def _run(self, scene_ids: list[str], knowledge: KnowledgeBase, stop_on_failure: bool = False):
        """Records of ``scene_ids`` under ``knowledge``, cached ones first, then fresh ones as
        they complete; with ``stop_on_failure`` the stream ends after the first failed record."""
        tasks = [self._task(s, knowledge) for s in scene_ids]
        todo = []
        for t in tasks:
            rec = self.work.runs.get(t.run_key)
            if rec is None:
                todo.append(t)
                continue
            self.state.cached += 1
            yield rec
            if stop_on_failure and rec.get("outcome") != "validated":
                return
        if not todo:
            return
        with closing(self.executor.run(todo)) as stream:
            for rec in stream:
                self.work.add_run(rec)
                self.state.runs += 1
                self._report()
                yield rec
                if stop_on_failure and rec.get("outcome") != "validated":
                    return

    def _report(self, message: str = "") -> None:
        if message:
            self.state.message = message
        if self.progress_fn is not None:
            self.progress_fn(self.state)

    # -- dossier -------------------------------------------------------------------------------------
    def _dossier(self, record: dict, kind: str = "failure", candidate: int | None = None, reason: str = "") -> DossierItem:
        self.dossier_count += 1
        item = item_from_record(f"D{self.dossier_count:04d}", record, scene_features(self.scenes[record["scene_id"]]),
                                kind=kind, max_segments=self.config.max_segments, candidate=candidate, reason=reason)
        self.work.add_dossier(item.to_dict())
        return item

    def _signature(self, knowledge: KnowledgeBase, scene_id: str) -> tuple:
        return retrieval_signature(retrieve(knowledge, self.scenes[scene_id]))

    # -- the loop ------------------------------------------------------------------------------------
    def run(self, start: KnowledgeBase) -> EvolveSummary:
        t0 = time.perf_counter()
        current = start
        generation = len(self.work.versions())
        self.state.scenes = len(self.entries)
        self._report(f"evaluating {len(self.entries)} scenes with {current.version}")
        records = {r["scene_id"]: r for r in self._run([e.id for e in self.entries], current)}
        solved = [e.id for e in self.entries if records[e.id].get("outcome") == "validated"]
        failed = [e.id for e in self.entries if e.id not in solved]
        initial_solved, initial_failed = tuple(solved), tuple(failed)
        failure_items = {s: self._dossier(records[s]) for s in failed}
        failed_under = {s: self._signature(current, s) for s in failed}
        self.state.solved = len(solved)
        self.state.phase = "verify"
        used = 0  # candidates of the offline budget spent
        asked = 0  # revisions asked for (the log's candidate numbers); a reviser with nothing to propose costs no budget
        related_by_kind: dict[str, list[DossierItem]] = {}
        for item in failure_items.values():
            related_by_kind.setdefault(item.features["goal_kind"], []).append(item)
        for trigger in failed:
            if used >= self.config.candidates:
                break
            if self._signature(current, trigger) != failed_under[trigger]:
                rec = next(iter(self._run([trigger], current)))
                if rec.get("outcome") == "validated":
                    solved.append(trigger)
                    self.state.solved = len(solved)
                    self._report(f"{trigger} validates with {current.version} (fixed by an earlier promotion)")
                    continue
                failure_items[trigger] = self._dossier(rec)
                failed_under[trigger] = self._signature(current, trigger)
            earlier: list[dict] = []
            tried = 0
            while tried < self.config.per_trigger and used < self.config.candidates:
                index = asked
                asked += 1
                item = failure_items[trigger]
                related = tuple(i for i in related_by_kind.get(item.features["goal_kind"], []) if i.scene_id != trigger)
                revision = self._revision(index, trigger, item, current, tuple(earlier), related)
                if revision.delta is None and revision.exhausted:
                    self._report(f"{trigger}: the reviser has nothing (more) to propose")
                    break
                tried += 1
                used += 1
                self.state.candidates = used
                outcome = self._candidate(index, trigger, item, current, revision, solved, generation)
                earlier.append(outcome["earlier"])
                if outcome["promoted"] is not None:
                    current = outcome["promoted"]
                    generation += 1
                    solved.append(trigger)
                    self.state.promotions += 1
                    self.state.solved = len(solved)
                    break
                if outcome["dossier"] is not None and outcome["dossier"].scene_id == trigger:
                    failure_items[trigger] = outcome["dossier"]  # the trigger's newest failure
        self.state.phase = "done"
        self._report(f"done: {len(current)} entries, {self.state.promotions} promotion(s)")
        fixed = tuple(s for s in initial_failed if s in solved)
        order = {e.id: i for i, e in enumerate(self.entries)}
        return EvolveSummary(current, initial_solved, initial_failed, tuple(sorted(solved, key=order.get)), fixed,
                             self.state.promotions, used, self.state.runs, self.state.cached, self.state.skipped,
                             time.perf_counter() - t0, self.work.path)

    def _revision(self, index: int, trigger: str, item: DossierItem, current: KnowledgeBase,
                  earlier: tuple[dict, ...], related: tuple[DossierItem, ...]) -> Revision:
        """Candidate ``index``'s revision: from the log when it was proposed before, else asked."""
        logged = self.work.proposed.get(index)
        if logged is not None:
            if logged.get("trigger") != trigger or logged.get("knowledge_before") != current.version:
                raise ConfigError(f"{self.work.path}: candidate {index} in candidates.jsonl belongs to another "
                                  "evolution state; the folder does not match these settings")
            rev = logged["revision"]
            delta = None
            if rev.get("delta") is not None:
                try:
                    delta = parse_delta(rev["delta"])
                except KnowledgeFormatError as exc:
                    return Revision(None, error=f"logged delta unreadable: {exc}")
            return Revision(delta, rev.get("error"), rev.get("raw"), tuple(rev.get("calls") or ()),
                            bool(rev.get("exhausted")))
        self._report(f"candidate {index}: revising for {trigger}")
        request = RevisionRequest(item, current, earlier, related, index, self.config.max_segments)
        try:
            revision = self.reviser.revise(request)
        except Exception as exc:  # noqa: BLE001 - a reviser bug is a rejected candidate, not a lost evolution
            revision = Revision(None, error=f"reviser {self.reviser.name} raised {type(exc).__name__}: {exc}")
        self.work.log_proposed({
            "candidate": index, "trigger": trigger, "dossier": item.excerpt(), "knowledge_before": current.version,
            "reviser": self.reviser.describe(), "time": _now(),
            "revision": {"delta": None if revision.delta is None else revision.delta.to_dict(),
                         "error": revision.error, "raw": revision.raw, "calls": list(revision.calls),
                         "exhausted": revision.exhausted},
        })
        return revision

    def _candidate(self, index: int, trigger: str, item: DossierItem, current: KnowledgeBase, revision: Revision,
                   solved: list[str], generation: int) -> dict:
        """Verify candidate ``index``; the log line, and the promoted base (or None)."""
        t0 = time.perf_counter()
        delta_dict = None if revision.delta is None else revision.delta.to_dict()
        decided = {"candidate": index, "trigger": trigger, "knowledge_before": current.version,
                   "knowledge_after": None, "promoted": False, "reason": "", "outcomes": [], "skipped": []}
        candidate = None
        if revision.delta is None:
            decided["reason"] = f"no delta: {revision.error}"
        else:
            try:
                candidate = apply_delta(current, revision.delta)
            except KnowledgeFormatError as exc:
                decided["reason"] = f"rejected delta: {exc}"
            else:
                if candidate.version == current.version:
                    decided["reason"] = "the delta changes nothing"
                    candidate = None
        dossier_item = None
        if candidate is not None:
            decided["knowledge_after"] = candidate.version
            self._report(f"candidate {index}: verifying {revision.delta.describe()} on {trigger}")
            ok, reason, failed_record = self._verify(candidate, current, trigger, solved, decided)
            decided["reason"] = reason
            if ok:
                decided["promoted"] = True
            elif failed_record is not None:
                dossier_item = self._dossier(failed_record, kind="verification", candidate=index, reason=reason)
        logged = self.work.decided.get(index)
        decided["time"] = logged["time"] if logged else _now()
        decided["elapsed"] = logged["elapsed"] if logged else time.perf_counter() - t0
        self.work.log_decided(decided)
        promoted = None
        if decided["promoted"]:
            promoted = self._stamp(candidate, current, trigger, item, index, generation + 1, decided["time"])
            self.work.promote(promoted, generation + 1, Path(self.config.kb),
                              f"evolved by parkmind evolve on {self.config.suite}: generation {generation + 1}")
            self._report(f"candidate {index}: promoted {promoted.version} ({len(promoted)} entries)")
        earlier = {"candidate": index, "delta": delta_dict, "outcome": "promoted" if decided["promoted"] else "rejected",
                   "reason": decided["reason"]}
        return {"promoted": promoted, "dossier": dossier_item, "earlier": earlier}

    def _verify(self, candidate: KnowledgeBase, current: KnowledgeBase, trigger: str, solved: list[str],
                decided: dict) -> tuple[bool, str, dict | None]:
        for rec in self._run([trigger], candidate):
            decided["outcomes"].append(_outcome(rec))
            if rec.get("outcome") != "validated":
                return False, f"the triggering scene {trigger} still fails ({_status(rec)})", rec
        regress = []
        for s in solved:
            if self.deterministic and self._signature(candidate, s) == self._signature(current, s):
                decided["skipped"].append(s)
                self.state.skipped += 1
            else:
                regress.append(s)
        for rec in self._run(regress, candidate, stop_on_failure=True):
            decided["outcomes"].append(_outcome(rec))
            if rec.get("outcome") != "validated":
                return False, f"regression: {rec['scene_id']} no longer validates ({_status(rec)})", rec
        return True, f"{trigger} validates and {len(regress)} affected solved scene(s) still do " \
                     f"({len(decided['skipped'])} unaffected, skipped)", None

    def _stamp(self, candidate: KnowledgeBase, current: KnowledgeBase, trigger: str, item: DossierItem, index: int,
               generation: int, when: str) -> KnowledgeBase:
        """``candidate`` with provenance on the entries the delta wrote."""
        before = {e.id: e.content() for e in current.entries}
        ops = {o.entry.id: o.op for o in self._ops(index) if o.entry is not None}
        entries = []
        for e in candidate.entries:
            if before.get(e.id) == e.content():
                entries.append(next(x for x in current.entries if x.id == e.id))
                continue
            entries.append(e.with_provenance(Provenance(
                trigger_scene=trigger, dossier_id=item.id, version=candidate.version, generation=generation,
                operation=ops.get(e.id, "modify"), reviser=self.reviser.name, candidate=index, created_at=when)))
        return replace(candidate, entries=tuple(entries))

    def _ops(self, index: int):
        logged = self.work.proposed.get(index) or {}
        delta = (logged.get("revision") or {}).get("delta")
        return () if delta is None else parse_delta(delta).operations


def _status(record: dict) -> str:
    planning = record.get("planning") or {}
    return planning.get("status") or record.get("outcome") or "crashed"


def _outcome(record: dict) -> dict:
    planning = record.get("planning") or {}
    return {"scene": record.get("scene_id"), "outcome": record.get("outcome"), "status": _status(record),
            "run_key": record.get("run_key"), "time": (planning.get("timing") or {}).get("total")}


def evolve(config: EvolveConfig, *, executor: Executor | None = None, reviser: KnowledgeReviser | None = None,
           resume: bool = False, progress: Callable[[EvolveProgress], None] | None = None) -> EvolveSummary:
    """Evolve the knowledge base ``config.kb`` on ``config.suite`` (see the module docstring)."""
    from parkmind.evolve.revisers import make_reviser

    config.check()
    reviser = reviser or make_reviser("geometric")
    executor = executor or InlineExecutor()
    kb_path = Path(config.kb)
    work = Workdir(config.work_path)
    try:
        entries = resolve_suite(config.suite)
        start_file = work.path / START_FILE
        if resume and start_file.exists():
            start = load_knowledge(start_file)  # the output file has moved on with the promotions
        elif kb_path.exists():
            start = load_knowledge(kb_path)
        else:
            start = EMPTY
        identity = {
            "suite": [[e.id, e.hash] for e in entries], "planner": config.planner,
            "decider": config.decider.identity(), "attempts": config.attempts, "budget": float(config.budget),
            "candidates": config.candidates, "per_trigger": config.per_trigger, "max_segments": config.max_segments,
            "reviser": reviser.describe().get("name"), "start_version": start.version,
        }
        work.check_manifest(identity, resume)
        if not start_file.exists():
            save_knowledge(start, start_file)
        return _Loop(config, work, executor, reviser, progress).run(start)
    finally:
        work.close()
