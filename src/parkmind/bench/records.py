"""The per-run records of a benchmark: an append-only JSONL file, one line per finished run.

Writing (:class:`RecordWriter`): each record is one line of strict JSON, written with a single
``write`` call, flushed and ``fsync``-ed before the next run's record, so a crash, a kill or
Ctrl-C loses at most the runs still in flight. Opening a file whose last line was cut off (the
process died while writing it) first truncates that partial line, so new records never get
glued to it.

Reading (:func:`read_records`): a last line that is not valid JSON is a run cut off in the middle
of writing and is ignored (reported in :attr:`RecordFile.truncated`); a bad line anywhere else
means the file was edited or corrupted and raises :class:`~parkmind.errors.SceneFormatError`
naming the line. Records of the same ``run_key`` (a run written twice, e.g. two benchmark
processes on one folder) keep the last one.

:func:`stable_view` drops the fields that legitimately differ between two executions of the same
deterministic run (timing, memory, host, dates) so records can be compared.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable

from parkmind import jsonio
from parkmind.errors import SceneFormatError
from parkmind.redact import redact_text

RECORDS_FILE = "records.jsonl"
#: fields that depend on the machine, its load and the executor, not on the run's result
VOLATILE_FIELDS = ("cost", "host", "started_at", "finished_at")
VOLATILE_PLANNING_FIELDS = ("timing",)


@dataclass(frozen=True)
class RecordFile:
    """What :func:`read_records` found: the ``records`` (in file order, one per run key) and
    whether a ``truncated`` last line was ignored."""

    path: Path
    records: list[dict]
    truncated: bool = False

    @property
    def keys(self) -> set[str]:
        return {r["run_key"] for r in self.records}


def read_records(path: str | os.PathLike) -> RecordFile:
    """Read a records file (a missing file has no records); see the module docstring."""
    path = Path(path)
    if not path.exists():
        return RecordFile(path, [])
    data = path.read_bytes()
    lines = data.split(b"\n")
    by_key: dict[str, dict] = {}
    truncated = False
    last_line = max((i for i, raw in enumerate(lines) if raw.strip()), default=-1)
    for i, raw in enumerate(lines):
        if not raw.strip():
            continue
        last = i == last_line
        try:
            rec = jsonio.loads(raw.decode("utf-8"))
            if not isinstance(rec, dict) or "run_key" not in rec:
                raise ValueError("not a record object with a run_key")
        except (ValueError, UnicodeDecodeError) as exc:
            if last and not data.endswith(b"\n"):
                truncated = True
                continue
            raise SceneFormatError(f"line {i + 1} is not a benchmark record ({exc}); the file was edited or "
                                   "corrupted: remove that line and run again", source=str(path)) from None
        by_key.pop(rec["run_key"], None)
        by_key[rec["run_key"]] = rec
    return RecordFile(path, list(by_key.values()), truncated)


def _repair_tail(path: Path) -> None:
    """Cut a partial last line (no trailing newline) so appends start on a fresh line."""
    if not path.exists() or path.stat().st_size == 0:
        return
    with path.open("rb+") as fh:
        data = fh.read()
        if data.endswith(b"\n"):
            return
        cut = data.rfind(b"\n") + 1  # 0 when the only line is partial
        fh.truncate(cut)
        fh.flush()
        os.fsync(fh.fileno())


class RecordWriter:
    """Append records to ``path`` durably (one line each, flushed and fsync-ed). Use as a
    context manager or call :meth:`close`."""

    def __init__(self, path: str | os.PathLike):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        _repair_tail(self.path)
        self._fh = self.path.open("ab")
        self.written = 0

    def append(self, record: dict) -> None:
        line = redact_text(json.dumps(record, allow_nan=False, separators=(",", ":"), ensure_ascii=False)) + "\n"
        self._fh.write(line.encode("utf-8"))
        self._fh.flush()
        os.fsync(self._fh.fileno())
        self.written += 1

    def extend(self, records: Iterable[dict]) -> None:
        for r in records:
            self.append(r)

    def close(self) -> None:
        if not self._fh.closed:
            self._fh.close()

    def __enter__(self) -> "RecordWriter":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def stable_view(record: dict) -> dict:
    """``record`` without :data:`VOLATILE_FIELDS` and the planning timing: equal for two
    executions of a deterministic run on any executor."""
    out = {k: v for k, v in record.items() if k not in VOLATILE_FIELDS}
    if isinstance(out.get("planning"), dict):
        out["planning"] = {k: v for k, v in out["planning"].items() if k not in VOLATILE_PLANNING_FIELDS}
    return out
