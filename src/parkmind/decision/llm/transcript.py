"""LLM transcripts: one JSON object per line (JSONL), appended as the run goes, and the canonical
request hash that keys replay.

Line types (``"type"``):

``session``  written before the first call of a decider: ``format`` (:data:`TRANSCRIPT_FORMAT`),
             ``created`` (UTC ISO time), ``decider`` (``describe()``, no secrets), ``settings``
             (:class:`~parkmind.decision.llm.core.LLMSettings` as a dict: what a replay needs to
             rebuild the same requests), ``templates`` (ids and sha256 of the prompt files),
             ``versions`` (parkmind, openai).
``call``     one chat-completion exchange: the :class:`~parkmind.decision.base.LLMCall` fields
             (``role``, ``model``, ``request_hash``, ``messages``, ``response``, ``usage``,
             ``latency``, ``parse_status``, ``error``, ``retries``) plus ``seq`` (0-based call
             number in the session), ``request`` (``response_format``, ``temperature``),
             ``outcome`` (``refusal``, ``finish_reason``, ``error_kind``, ``status_code``,
             ``retry_errors``) and ``created``.

Canonical request and hash. ``canonical_request`` is ``{"model", "messages", "response_format",
"temperature"}`` where every image data URI ``data:<mime>;base64,<data>`` in the messages is
replaced by ``elided:<mime>;sha256=<hex of the decoded bytes>;bytes=<n>``. ``request_hash`` is
the sha256 hex digest of its canonical JSON (sorted keys, no whitespace, UTF-8, no NaN). So the
hash covers the real image (through its digest), the transcript holds exactly the hashed form,
and a reader can recompute ``request_hash`` from a ``call`` line. API keys are never part of a
request; the writer also refuses to let a known secret reach the file (it is replaced by
``[redacted]``).
"""

from __future__ import annotations

import base64
import binascii
import copy
import datetime as _dt
import hashlib
import json
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable

from parkmind import jsonio
from parkmind.errors import ParkmindError
from parkmind.redact import MIN_SECRET_CHARS, redact_text

TRANSCRIPT_FORMAT = "parkmind.llm-transcript/1"
_DATA_URI = re.compile(r"^data:([\w.+-]+/[\w.+-]+);base64,(.*)$", re.DOTALL)


class TranscriptError(ParkmindError, ValueError):
    """A transcript file cannot be read (missing, not JSONL, wrong format)."""


# -- canonical request ---------------------------------------------------------------------------------------
def elide_data_uri(url: str) -> str:
    """``data:<mime>;base64,...`` -> ``elided:<mime>;sha256=<hex>;bytes=<n>``; other URLs unchanged."""
    m = _DATA_URI.match(url) if isinstance(url, str) else None
    if m is None:
        return url
    try:
        raw = base64.b64decode(m.group(2), validate=True)
    except (binascii.Error, ValueError):
        raw = m.group(2).encode("ascii", "replace")
    return f"elided:{m.group(1)};sha256={hashlib.sha256(raw).hexdigest()};bytes={len(raw)}"


def elide_images(messages: list[dict]) -> list[dict]:
    """A deep copy of ``messages`` with every ``image_url`` data URI elided to its digest."""
    out = copy.deepcopy(messages)
    for message in out:
        content = message.get("content")
        if not isinstance(content, list):
            continue
        for part in content:
            if isinstance(part, dict) and part.get("type") == "image_url" and isinstance(part.get("image_url"), dict):
                part["image_url"]["url"] = elide_data_uri(part["image_url"].get("url", ""))
    return out


def strip_images(messages: list[dict]) -> list[dict]:
    """``messages`` with the image parts removed (to tell "only the picture differs" in replay)."""
    out = []
    for message in messages:
        content = message.get("content")
        if isinstance(content, list):
            message = {**message, "content": [p for p in content if not (isinstance(p, dict) and p.get("type") == "image_url")]}
        out.append(message)
    return out


def canonical_json(value: Any) -> str:
    return json.dumps(value, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False)


def canonical_request(model: str, messages: list[dict], response_format: dict | None,
                      temperature: float | None) -> dict:
    return {"model": model, "messages": elide_images(messages), "response_format": response_format,
            "temperature": temperature}


def request_hash(canonical: dict) -> str:
    """sha256 hex digest of the *redacted* canonical JSON of a :func:`canonical_request` dict
    (:mod:`parkmind.redact`): the transcript holds the redacted text, so recording and replay
    hash the same text whether or not a secret was echoed into a request."""
    return hashlib.sha256(redact_text(canonical_json(canonical)).encode("utf-8")).hexdigest()


def record_request_hash(record: dict) -> str:
    """Recompute the request hash of a transcript ``call`` line."""
    req = record.get("request") or {}
    return request_hash({"model": record["model"], "messages": record["messages"],
                         "response_format": req.get("response_format"), "temperature": req.get("temperature")})


# -- writing -----------------------------------------------------------------------------------------------
def utc_now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="milliseconds")


class TranscriptWriter:
    """Append JSONL records to ``path`` (one ``open``/``flush`` per line, so a crash loses at most
    the line being written). ``secrets`` are replaced by ``[redacted]`` wherever they appear."""

    def __init__(self, path: str | Path, *, secrets: Iterable[str] = ()):
        self.path = Path(path)
        self._secrets = tuple(s for s in secrets if isinstance(s, str) and len(s) >= MIN_SECRET_CHARS)
        self._session_written = False
        self._seq = 0

    def __repr__(self) -> str:
        return f"TranscriptWriter({str(self.path)!r})"

    def _append(self, record: dict) -> None:
        line = redact_text(json.dumps(record, sort_keys=True, ensure_ascii=False, allow_nan=False, default=str),
                           self._secrets)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        with self.path.open("a", encoding="utf-8") as fh:
            fh.write(line + "\n")
            fh.flush()

    def write_session(self, header: dict) -> None:
        self._append({"type": "session", "format": TRANSCRIPT_FORMAT, "created": utc_now(), **header})
        self._session_written = True

    @property
    def session_written(self) -> bool:
        return self._session_written

    def write_call(self, record: dict) -> None:
        self._append({"type": "call", "format": TRANSCRIPT_FORMAT, "seq": self._seq, "created": utc_now(), **record})
        self._seq += 1


# -- reading -----------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Transcript:
    """A parsed transcript: session headers and call records in file order."""

    path: Path
    sessions: tuple[dict, ...]
    calls: tuple[dict, ...]
    warnings: tuple[str, ...] = field(default=())


def read_transcript(path: str | Path) -> Transcript:
    """Read a transcript; a truncated *last* line (a run that was killed) is skipped with a warning,
    any other unreadable line raises :class:`TranscriptError` naming the line."""
    path = Path(path)
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except FileNotFoundError:
        raise TranscriptError(f"{path}: transcript file not found; record one with the openai decider "
                              "(transcript=PATH, CLI --record PATH)") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise TranscriptError(f"{path}: cannot read transcript ({exc})") from None
    sessions, calls, warnings = [], [], []
    numbered = [(k + 1, s) for k, s in enumerate(lines) if s.strip()]
    for pos, (lineno, text) in enumerate(numbered):
        try:
            record = jsonio.loads(text)
        except jsonio.JsonInputError as exc:
            if exc.syntax and pos == len(numbered) - 1:
                warnings.append(f"{path}:{lineno}: incomplete last line skipped ({exc.msg})")
                continue
            why = f"{exc.msg} at column {exc.colno}" if exc.syntax else exc.detail
            raise TranscriptError(f"{path}:{lineno}: not a JSON line ({why})") from None
        if not isinstance(record, dict) or record.get("type") not in ("session", "call"):
            raise TranscriptError(f"{path}:{lineno}: expected an object with type 'session' or 'call'")
        fmt = record.get("format", TRANSCRIPT_FORMAT)
        if fmt != TRANSCRIPT_FORMAT:
            raise TranscriptError(f"{path}:{lineno}: unsupported transcript format {fmt!r} (this version reads "
                                  f"{TRANSCRIPT_FORMAT!r})")
        if record["type"] == "session":
            sessions.append(record)
            continue
        missing = [k for k in ("role", "model", "request_hash", "messages") if k not in record]
        if missing:
            raise TranscriptError(f"{path}:{lineno}: call record lacks {missing}")
        calls.append(record)
    return Transcript(path=path, sessions=tuple(sessions), calls=tuple(calls), warnings=tuple(warnings))
