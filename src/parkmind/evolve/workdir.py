"""The evolve folder: every file the offline loop writes, each crash-safe.

=======================  ========================================================================
file                     content
=======================  ========================================================================
``evolve.json``          the manifest: settings that must not change between a run and its
                         ``--resume`` (suite with scene hashes, planner, decider, attempts,
                         budget, reviser, starting knowledge version), written atomically
``runs.jsonl``           one detailed record per online run (initial evaluation, trigger checks,
                         verification runs), keyed by the bench's run key — the run cache
``candidates.jsonl``     the candidate log: a ``proposed`` line (the delta, or why there is none)
                         before verification and a ``decided`` line (per-scene verification
                         outcomes, promoted or not, times) after it
``dossier.jsonl``        the failure dossier: failures and the outcomes of rejected candidates
``candidates/<v>.json``  every candidate base, read by the verification runs (atomic)
``versions/<v>.json``    every promoted version, with ``versions/index.json`` (generation order)
=======================  ========================================================================

JSONL files are append-only, one ``fsync``-ed line per record (:class:`~parkmind.bench.records.RecordWriter`):
a ``kill -9`` loses at most the line being written, which the readers ignore. Knowledge files are
written atomically (:func:`parkmind.knowledge.store.save_knowledge`). The output base itself is
replaced only at a promotion, so it is always loadable. ``--resume`` replays the loop with
these files (:mod:`parkmind.evolve.loop`).
"""

from __future__ import annotations

import json
from pathlib import Path

from parkmind import jsonio
from parkmind.bench.records import RecordWriter, read_records
from parkmind.errors import ConfigError
from parkmind.knowledge.base import KnowledgeBase
from parkmind.knowledge.store import load_knowledge, save_knowledge, write_json_atomic

MANIFEST = "evolve.json"
RUNS = "runs.jsonl"
CANDIDATES = "candidates.jsonl"
DOSSIER = "dossier.jsonl"
EVOLVE_FORMAT = "parkmind-evolve/1"


def _read_jsonl(path: Path, key: str) -> list[dict]:
    """Records of a JSONL log that carry ``key`` (a cut-off last line is ignored)."""
    if not path.exists():
        return []
    out = []
    lines = path.read_bytes().split(b"\n")
    last = max((i for i, raw in enumerate(lines) if raw.strip()), default=-1)
    for i, raw in enumerate(lines):
        if not raw.strip():
            continue
        try:
            rec = jsonio.loads(raw.decode("utf-8"))
        except (ValueError, UnicodeDecodeError):
            if i == last:
                continue  # written while the process was killed
            raise ConfigError(f"{path}: line {i + 1} is not JSON; the evolve folder was edited or corrupted") from None
        if isinstance(rec, dict) and key in rec:
            out.append(rec)
    return out


class Workdir:
    """The files of one evolve folder (see the module docstring)."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.path.mkdir(parents=True, exist_ok=True)
        (self.path / "candidates").mkdir(exist_ok=True)
        (self.path / "versions").mkdir(exist_ok=True)
        self.runs: dict[str, dict] = {r["run_key"]: r for r in read_records(self.path / RUNS).records}
        self.proposed: dict[int, dict] = {}
        self.decided: dict[int, dict] = {}
        for rec in _read_jsonl(self.path / CANDIDATES, "candidate"):
            (self.proposed if rec.get("type") == "proposed" else self.decided)[int(rec["candidate"])] = rec
        self.dossier_ids = {r["id"] for r in _read_jsonl(self.path / DOSSIER, "id")}
        self._runs_writer = RecordWriter(self.path / RUNS)
        self._candidates_writer = RecordWriter(self.path / CANDIDATES)
        self._dossier_writer = RecordWriter(self.path / DOSSIER)

    def close(self) -> None:
        for w in (self._runs_writer, self._candidates_writer, self._dossier_writer):
            w.close()

    # -- manifest ----------------------------------------------------------------------------------
    def check_manifest(self, identity: dict, resume: bool) -> None:
        """Write the manifest, or with ``resume`` check that it matches ``identity``."""
        path = self.path / MANIFEST
        if path.exists():
            old = json.loads(path.read_text(encoding="utf-8"))
            if not resume:
                raise ConfigError(f"{self.path} already holds an evolution; add --resume to continue it or choose "
                                  "another --work folder")
            if old.get("identity") != identity:
                changed = sorted(k for k in set(old.get("identity", {})) | set(identity)
                                 if old.get("identity", {}).get(k) != identity.get(k))
                raise ConfigError(f"{self.path}: --resume needs the same settings as the evolution it continues; "
                                  f"changed: {', '.join(changed)}")
            return
        if resume and any(self.path.iterdir()) and (self.path / RUNS).exists():
            raise ConfigError(f"{self.path} has evolve files but no manifest; remove the folder and start again")
        write_json_atomic(path, {"format": EVOLVE_FORMAT, "identity": identity})

    # -- appends -----------------------------------------------------------------------------------
    def add_run(self, record: dict) -> None:
        self.runs[record["run_key"]] = record
        self._runs_writer.append(record)

    def log_proposed(self, record: dict) -> None:
        if int(record["candidate"]) not in self.proposed:
            self.proposed[int(record["candidate"])] = record
            self._candidates_writer.append({"type": "proposed", **record})

    def log_decided(self, record: dict) -> None:
        if int(record["candidate"]) not in self.decided:
            self.decided[int(record["candidate"])] = record
            self._candidates_writer.append({"type": "decided", **record})

    def add_dossier(self, item: dict) -> None:
        if item["id"] not in self.dossier_ids:
            self.dossier_ids.add(item["id"])
            self._dossier_writer.append(item)

    # -- knowledge files ---------------------------------------------------------------------------
    def candidate_file(self, knowledge: KnowledgeBase) -> Path:
        """The file the verification runs read for ``knowledge`` (written once, atomically)."""
        path = self.path / "candidates" / f"{knowledge.version}.json"
        if not path.exists():
            save_knowledge(knowledge, path)
        return path

    def promote(self, knowledge: KnowledgeBase, generation: int, output: Path, description: str) -> None:
        """Keep ``knowledge`` as version ``generation`` and replace the output base with it."""
        save_knowledge(knowledge, self.path / "versions" / f"{knowledge.version}.json", description)
        index_path = self.path / "versions" / "index.json"
        index = json.loads(index_path.read_text(encoding="utf-8")) if index_path.exists() else []
        if not any(v["version"] == knowledge.version for v in index):
            index.append({"generation": generation, "version": knowledge.version, "entries": len(knowledge)})
            write_json_atomic(index_path, index)
        save_knowledge(knowledge, output, description)

    def versions(self) -> list[dict]:
        path = self.path / "versions" / "index.json"
        return json.loads(path.read_text(encoding="utf-8")) if path.exists() else []

    def load_version(self, version: str) -> KnowledgeBase:
        return load_knowledge(self.path / "versions" / f"{version}.json")
