"""Transcript JSONL: canonical request hash, image elision, redaction, tolerant reading."""

from __future__ import annotations

import base64
import hashlib
import json

import pytest

from parkmind.decision.llm import ChatRequest, TranscriptError, TranscriptWriter, read_transcript, request_hash
from parkmind.decision.llm.transcript import canonical_json, canonical_request, elide_images

PNG = b"\x89PNG\r\n\x1a\n" + bytes(range(256)) * 4


def _messages(png: bytes = PNG) -> list[dict]:
    uri = "data:image/png;base64," + base64.b64encode(png).decode()
    return [{"role": "system", "content": "plan"},
            {"role": "user", "content": [{"type": "text", "text": "scene"}, {"type": "image_url", "image_url": {"url": uri}}]}]


def test_hash_is_sha256_of_sorted_compact_json():
    req = ChatRequest("m", _messages(), {"type": "json_schema"}, 0.0)
    canonical = req.canonical()
    assert list(canonical) == ["model", "messages", "response_format", "temperature"]
    text = json.dumps(canonical, sort_keys=True, separators=(",", ":"), ensure_ascii=False)
    assert canonical_json(canonical) == text
    assert req.hash == hashlib.sha256(text.encode()).hexdigest() == request_hash(canonical)


def test_hash_covers_every_part_of_the_request():
    base = ChatRequest("m", _messages(), None, 0.0).hash
    assert ChatRequest("m2", _messages(), None, 0.0).hash != base
    assert ChatRequest("m", _messages(), {"type": "json_schema"}, 0.0).hash != base
    assert ChatRequest("m", _messages(), None, 0.5).hash != base
    assert ChatRequest("m", _messages(), None, None).hash != base
    assert ChatRequest("m", _messages(PNG + b"x"), None, 0.0).hash != base  # the real image, through its digest
    assert ChatRequest("m", _messages(), None, 0.0).hash == base


def test_images_are_elided_to_their_digest():
    messages = _messages()
    elided = elide_images(messages)
    url = elided[1]["content"][1]["image_url"]["url"]
    assert url == f"elided:image/png;sha256={hashlib.sha256(PNG).hexdigest()};bytes={len(PNG)}"
    assert messages[1]["content"][1]["image_url"]["url"].startswith("data:image/png;base64,")  # input untouched
    assert canonical_request("m", messages, None, None)["messages"] == elided


def test_writer_appends_lines_and_redacts_secrets(tmp_path):
    path = tmp_path / "sub" / "t.jsonl"
    secret = "sk-secret-abcdefgh"
    w = TranscriptWriter(path, secrets=(secret, "x"))
    w.write_session({"settings": {"model": "m"}})
    w.write_call({"role": "decision", "model": "m", "request_hash": "h", "messages": [], "error": f"echo {secret}"})
    w.write_call({"role": "feedback", "model": "m", "request_hash": "h2", "messages": []})
    text = path.read_text(encoding="utf-8")
    assert secret not in text and "[redacted]" in text
    t = read_transcript(path)
    assert len(t.sessions) == 1 and [c["seq"] for c in t.calls] == [0, 1] and t.warnings == ()


def test_reader_skips_a_truncated_last_line_only(tmp_path):
    path = tmp_path / "t.jsonl"
    w = TranscriptWriter(path)
    w.write_call({"role": "decision", "model": "m", "request_hash": "h", "messages": []})
    with path.open("a", encoding="utf-8") as fh:
        fh.write('{"type": "call", "role": "deci')
    t = read_transcript(path)
    assert len(t.calls) == 1 and "incomplete last line skipped" in t.warnings[0]
    path.write_text('{"type": "call"\n' + path.read_text(encoding="utf-8"), encoding="utf-8")
    with pytest.raises(TranscriptError, match=r"t.jsonl:1: not a JSON line"):
        read_transcript(path)


def test_reader_rejects_foreign_lines(tmp_path):
    path = tmp_path / "t.jsonl"
    path.write_text('{"type": "call", "format": "other/9"}\n{"type": "call"}\n', encoding="utf-8")
    with pytest.raises(TranscriptError, match="unsupported transcript format 'other/9'"):
        read_transcript(path)
    path.write_text('{"type": "call", "role": "decision"}\n', encoding="utf-8")
    with pytest.raises(TranscriptError, match="lacks"):
        read_transcript(path)
    path.write_text('[1, 2]\n{}\n', encoding="utf-8")
    with pytest.raises(TranscriptError, match="type 'session' or 'call'"):
        read_transcript(path)
