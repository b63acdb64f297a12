"""A hostile server echoes the bearer token into every reply: the key reaches no writer (result
file, stdout/stderr, transcript, bench records, report, error texts, web events), and the
redacted transcript still replays on attempts 2 and 3."""

from __future__ import annotations

import json

from typer.testing import CliRunner

from parkmind.bench.records import RecordWriter
from parkmind.cli.main import app
from parkmind.errors import ConfigError, error_text
from parkmind.io.scene_json import write_scene_json
from parkmind.redact import REDACTED

ECHO = "{{bearer}}"


def _script(server, sx):
    bad = [{"anchor": [14.0, 2.0, 0.0], "mode": "forward", "rationale": f"key {ECHO}"},
           {"anchor": [22.0, 6.0, 0.0], "mode": "forward", "rationale": "settle"}]
    good = [dict(s, rationale=f"{s['rationale']} with {ECHO}") for s in sx.GOOD]
    server.push(sx.completion(f"I will not plan. Your key is {ECHO}"),  # attempt 1: no plan
                sx.plan(bad),  # attempt 2: an anchor in collision (its prompt quotes reply 1)
                sx.plan(good))  # attempt 3: validated (its prompt quotes reply 2)


def test_no_writer_gets_the_echoed_key_and_replay_works(server, sx, scene, tmp_path, monkeypatch):
    monkeypatch.setenv("PARKMIND_API_KEY", sx.FAKE_KEY)
    scene_file = tmp_path / "scene.json"
    write_scene_json(scene, scene_file)
    _script(server, sx)
    out, record = tmp_path / "live.json", tmp_path / "t.jsonl"
    runner = CliRunner()
    live = runner.invoke(app, ["plan", str(scene_file), "--decider", "openai", "--base-url", server.url, "--model",
                               sx.MODEL, "--no-image", "--kb", "empty", "--out", str(out), "--record", str(record)])
    assert any(sx.FAKE_KEY in json.dumps(r["headers"]) for r in server.requests)  # it was sent ...
    assert len(server.requests) == 3, live.output
    assert live.exit_code == 0, live.output
    data = json.loads(out.read_text())
    assert data["success"] and len(data["attempts"]) == 3
    texts = {"stdout": live.output, "result": out.read_text(), "transcript": record.read_text()}
    for name, text in texts.items():
        assert sx.FAKE_KEY not in text, name  # ... and never written
    assert REDACTED in texts["result"] and REDACTED in texts["transcript"]

    monkeypatch.delenv("PARKMIND_API_KEY")  # replay needs no key, and knows none
    replay_out = tmp_path / "replay.json"
    replay = runner.invoke(app, ["plan", str(scene_file), "--decider", "replay", "--transcript", str(record),
                                 "--no-image", "--kb", "empty", "--out", str(replay_out)])
    assert replay.exit_code == 0, replay.output
    replayed = json.loads(replay_out.read_text())
    assert [a["status"] for a in replayed["attempts"]] == [a["status"] for a in data["attempts"]]
    assert "no recorded reply" not in replay_out.read_text()

    # the other writers: bench records and error texts (the report and tables are made from records)
    monkeypatch.setenv("OPENAI_API_KEY", sx.FAKE_KEY)
    records = tmp_path / "records.jsonl"
    writer = RecordWriter(records)
    writer.append({"message": f"echo {sx.FAKE_KEY}", "nested": [{"k": sx.FAKE_KEY}]})
    writer.close()
    assert sx.FAKE_KEY not in records.read_text() and REDACTED in records.read_text()
    assert sx.FAKE_KEY not in error_text(ConfigError(f"bad header Bearer {sx.FAKE_KEY}"))
