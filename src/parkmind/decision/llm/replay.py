"""The ``replay`` decider: answers from a recorded transcript instead of a server.

It builds its requests with exactly the code of the ``openai`` decider
(:class:`~parkmind.decision.llm.core.ChatDecider`), from the settings in the transcript's first
``session`` line, and looks each request up by its hash. A recorded reply is returned with its
recorded usage, latency and retry count, and goes through the same reply checks, so plans,
errors, the ``response_format`` fallback, feedback texts and the recorded ``LLMCall`` records of
the original run come out identical -- without network access.

* The n-th occurrence of a request hash gets the n-th recorded answer to it; further
  occurrences get the last one.
* A recorded server failure replays as the same failure (``Proposal.error`` ``server: ...``).
* An unknown hash is a normal failed exchange: ``Proposal(plan=None, error="replay: no recorded
  reply for request <hash> ...")``; the message says whether only the scene image differs
  (e.g. another matplotlib version renders the picture differently).
"""

from __future__ import annotations

import os
from collections import defaultdict
from pathlib import Path
from typing import Any

from parkmind.decision.base import DeciderOptions
from parkmind.decision.llm.client import ChatOutcome, ChatRequest
from parkmind.decision.llm.core import ChatDecider, LLMSettings
from parkmind.decision.llm.transcript import (
    TranscriptError,
    canonical_request,
    read_transcript,
    request_hash,
    strip_images,
)
from parkmind.errors import ConfigError


def _text_hash(model: str, messages: list[dict], response_format: dict | None, temperature: float | None) -> str:
    return request_hash(canonical_request(model, strip_images(messages), response_format, temperature))


class ReplayDecider(ChatDecider):
    """Replay the LLM calls of ``transcript_path``. ``overrides`` (LLMSettings fields, e.g.
    ``model``) replace values from the session header; a transcript without a header needs at
    least ``model``, else the model of its first call is used."""

    name = "replay"
    deterministic = True
    replays_transcript = True

    @classmethod
    def check_options(cls, options: DeciderOptions) -> None:
        if options.transcript is None:
            raise ConfigError("--decider replay needs --transcript FILE (written by --record)")

    @classmethod
    def from_options(cls, options: DeciderOptions) -> "ReplayDecider":
        cls.check_options(options)
        return cls(options.transcript)

    @classmethod
    def identity(cls, name: str, options: DeciderOptions) -> dict:
        """The model and image switch, and the transcript replayed (absolute path)."""
        transcript = None if options.transcript is None else os.path.abspath(options.transcript)
        return {"name": name, "model": options.model, "image": options.image, "transcript": transcript}

    def __init__(self, transcript_path: str | Path, **overrides: Any):
        self.transcript = read_transcript(transcript_path)
        calls = self.transcript.calls
        if not calls:
            raise TranscriptError(f"{self.transcript.path}: the transcript holds no LLM calls to replay")
        header = self.transcript.sessions[0].get("settings", {}) if self.transcript.sessions else {}
        base = dict(header) or {"model": calls[0]["model"]}
        try:
            settings = LLMSettings.from_dict(base, **overrides)
        except TypeError as exc:
            raise TranscriptError(f"{self.transcript.path}: bad session settings ({exc})") from None
        super().__init__(settings)
        self._by_hash: dict[str, list[dict]] = defaultdict(list)
        self._by_text: dict[str, list[str]] = defaultdict(list)
        for record in calls:
            self._by_hash[record["request_hash"]].append(record)
            req = record.get("request") or {}
            self._by_text[_text_hash(record["model"], record["messages"], req.get("response_format"),
                                     req.get("temperature"))].append(record["request_hash"])
        self._used: dict[str, int] = defaultdict(int)

    def __repr__(self) -> str:
        return f"ReplayDecider({str(self.transcript.path)!r})"

    @property
    def warnings(self) -> tuple[str, ...]:
        return self.transcript.warnings

    def _complete(self, request: ChatRequest) -> ChatOutcome:
        h = request.hash
        records = self._by_hash.get(h)
        if not records:
            return ChatOutcome(error=self._miss_message(request, h), error_kind="replay_miss")
        k = self._used[h]
        self._used[h] = k + 1
        r = records[min(k, len(records) - 1)]
        o = r.get("outcome") or {}
        failed = r.get("parse_status") in ("server_error", "unsupported_response_format") or o.get("error_kind")
        error = None
        if failed:  # the recorded failure text is "server: <error>"; ChatOutcome keeps the bare error
            text = r.get("error") or "recorded server failure"
            error = text[len("server: "):] if text.startswith("server: ") else text
        return ChatOutcome(
            content=None if failed else r.get("response"), refusal=o.get("refusal"),
            finish_reason=o.get("finish_reason"), usage=r.get("usage"), latency=float(r.get("latency", 0.0)),
            retries=int(r.get("retries", 0)), error=error,
            error_kind=(o.get("error_kind") or "server_error") if failed else None, status_code=o.get("status_code"),
            retry_errors=tuple(o.get("retry_errors", ())),
        )

    def _miss_message(self, request: ChatRequest, h: str) -> str:
        text = _text_hash(request.model, request.messages, request.response_format, request.temperature)
        if self._by_text.get(text):
            why = (f"a recorded request ({self._by_text[text][0]}) has the same text but another scene image: the "
                   "picture renders differently here (matplotlib or font version?)")
        else:
            why = ("no recorded request has this text: the scene, knowledge, earlier attempts, settings or prompt "
                   "templates differ from the recorded run")
        return (f"replay: no recorded reply for request {h} in {self.transcript.path} "
                f"({len(self.transcript.calls)} recorded call(s)); {why}")

    def describe(self) -> dict:
        recorded = self.transcript.sessions[0].get("decider") if self.transcript.sessions else None
        return {**super().describe(), "transcript": str(self.transcript.path), "recorded_decider": recorded}
