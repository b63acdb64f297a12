"""`parkmind kb show/diff/match`, `parkmind evolve` and the features of `parkmind scenes show`."""

from __future__ import annotations

import json
from pathlib import Path

from typer.testing import CliRunner

from parkmind.cli.main import app
from parkmind.knowledge import KnowledgeBase, KnowledgeEntry, Predicate
from parkmind.knowledge.store import load_knowledge, save_knowledge

runner = CliRunner()
EVOLVE_TESTS = Path(__file__).resolve().parent.parent / "evolve"


def run(*args: str):
    return runner.invoke(app, list(args), env={"COLUMNS": "200"})


def _kb(tmp_path, name="kb.json", *entries):
    entries = entries or (KnowledgeEntry("K1", "tight garages", (Predicate("goal_kind", ("garage",)),),
                                         ("up to 12 segments (segment_cap:12)",)),)
    return str(save_knowledge(KnowledgeBase(entries), tmp_path / name))


def test_show_lists_entries_and_json(tmp_path):
    path = _kb(tmp_path)
    out = run("kb", "show", path)
    assert out.exit_code == 0 and "[K1] tight garages" in out.output and "goal_kind in {garage}" in out.output
    data = json.loads(run("kb", "show", path, "--json").output)
    assert data["entries"][0]["id"] == "K1"
    empty = run("kb", "show", "empty")
    assert empty.exit_code == 0 and "0 entries" in empty.output


def test_diff_exit_codes_and_changes(tmp_path):
    a = _kb(tmp_path)
    b = _kb(tmp_path, "b.json", KnowledgeEntry("K1", "tight garages", (Predicate("goal_kind", ("garage",)),),
                                               ("up to 10 segments (segment_cap:10)",)),
            KnowledgeEntry("K2", "slots", (Predicate("goal_kind", ("parallel_slot",)),)))
    same = run("kb", "diff", a, a)
    assert same.exit_code == 0 and "no difference" in same.output
    diff = run("kb", "diff", a, b)
    assert diff.exit_code == 1 and "+ K2" in diff.output and "~ K1" in diff.output and "segment_cap:10" in diff.output


def test_match_explains_which_entries_apply(tmp_path):
    path = _kb(tmp_path)
    out = run("kb", "match", "garage-04", "--kb", path)
    assert out.exit_code == 0 and "[K1] APPLIES" in out.output and "matched  goal_kind in {garage}" in out.output
    other = run("kb", "match", "parallel-01", "--kb", path)
    assert "[K1] no" in other.output and "failed   goal_kind in {garage} (scene: parallel_slot)" in other.output
    data = json.loads(run("kb", "match", "garage-04", "--kb", path, "--json").output)
    assert data["received"] == ["K1"]


def test_bad_knowledge_file_is_one_line_exit_2(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"entries": [{"id": "K1", "when": [{"feature": "goal_colour", "in": ["red"]}]}]}')
    out = run("kb", "show", str(bad))
    assert out.exit_code == 2 and "unknown feature 'goal_colour'" in out.stderr and "Traceback" not in out.output


def test_scenes_show_prints_features():
    out = run("scenes", "show", "parallel-03")
    assert out.exit_code == 0 and "goal_kind" in out.output and "parallel_slot" in out.output
    assert "corridor_width" in out.output


def test_evolve_command_writes_a_base_and_resumes(tmp_path, monkeypatch):
    monkeypatch.syspath_prepend(str(EVOLVE_TESTS))
    kb = tmp_path / "kb.json"
    args = ["evolve", "--suite", "angled-01,garage-04", "--kb", str(kb), "--planner", "gated_planners:gated",
            "--workers", "0", "--budget", "4"]
    out = run(*args)
    assert out.exit_code == 0, out.output + out.stderr
    assert "1 promotion(s)" in out.output and "1 failures fixed" in out.output
    assert len(load_knowledge(kb)) == 1
    again = run(*args)
    assert again.exit_code == 2 and "--resume" in again.stderr
    resumed = run(*args, "--resume")
    assert resumed.exit_code == 0 and load_knowledge(kb).version in resumed.output
