"""The offline loop: promotion only without regressions, the skip rule, fixed failures, resume."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

from parkmind.bench.executors import InlineExecutor, LocalExecutor
from parkmind.evolve import EvolveConfig, evolve
from parkmind.evolve.revisers.base import KnowledgeReviser, Revision
from parkmind.knowledge.delta import parse_delta
from parkmind.knowledge.store import load_knowledge

GARAGE = [{"feature": "goal_kind", "in": ["garage"]}]
BAY = [{"feature": "goal_kind", "in": ["perpendicular_bay"]}]
CORRIDOR = [{"feature": "goal_kind", "in": ["corridor"]}]


def add(entry_id, when, *allowed):
    return {"op": "add", "entry": {"id": entry_id, "scene_description": entry_id, "when": when,
                                   "allowed": list(allowed)}}


class Scripted(KnowledgeReviser):
    """Proposes the given deltas in order, whatever the dossier says."""

    name = "scripted"

    def __init__(self, *deltas):
        self.deltas = list(deltas)
        self.requests = []

    def revise(self, request):
        self.requests.append(request)
        if not self.deltas:
            return Revision(None, error="script empty", exhausted=True)
        return Revision(parse_delta({"operations": self.deltas.pop(0)}))


def _config(tmp_path, gated, suite, **kw):
    return EvolveConfig(suite=suite, kb=str(tmp_path / "kb.json"), planner=gated, **kw)


def _log(tmp_path, kind):
    path = tmp_path / "kb.json.evolve" / "candidates.jsonl"
    return [r for r in map(json.loads, path.read_text().splitlines()) if r["type"] == kind]


def test_a_delta_that_breaks_a_solved_scene_is_rejected_and_one_without_regressions_promoted(tmp_path, gated):
    breaking = [add("K1", GARAGE, "fix:yes"), add("K2", BAY, "break:yes")]  # fixes garage-04, breaks bay-reverse-01
    fixing = [add("K3", GARAGE, "fix:yes")]
    reviser = Scripted(breaking, fixing)
    summary = evolve(_config(tmp_path, gated, "garage-04,bay-reverse-01,angled-01"), executor=InlineExecutor(),
                     reviser=reviser)
    decided = _log(tmp_path, "decided")
    assert [d["promoted"] for d in decided] == [False, True]
    assert "regression: bay-reverse-01" in decided[0]["reason"]
    assert [o["scene"] for o in decided[0]["outcomes"]] == ["garage-04", "bay-reverse-01"]  # trigger first, stop at the regression
    kb = load_knowledge(tmp_path / "kb.json")
    assert kb.ids() == ("K3",) and kb.version == summary.knowledge.version
    assert summary.fixed == ("garage-04",) and summary.promotions == 1 and summary.candidates == 2
    p = kb.entries[0].provenance
    assert (p.trigger_scene, p.operation, p.candidate, p.generation, p.reviser) == ("garage-04", "add", 1, 1, "scripted")
    assert p.version == kb.version and p.dossier_id.startswith("D")
    # the rejected candidate's outcome went to the dossier, and the reviser saw it for the second candidate
    dossier = [json.loads(line) for line in (tmp_path / "kb.json.evolve" / "dossier.jsonl").read_text().splitlines()]
    assert [d["kind"] for d in dossier] == ["failure", "verification"] and dossier[1]["scene_id"] == "bay-reverse-01"
    assert reviser.requests[1].earlier[0]["outcome"] == "rejected"
    versions = json.loads((tmp_path / "kb.json.evolve" / "versions" / "index.json").read_text())
    assert [v["version"] for v in versions] == [kb.version]


def test_unaffected_solved_scenes_are_skipped_affected_ones_rerun(tmp_path, gated):
    # K1 retrieves only for garages: of the solved scenes only garage-01 is rerun
    reviser = Scripted([add("K1", GARAGE, "fix:yes")])
    summary = evolve(_config(tmp_path, gated, "garage-04,bay-reverse-01,angled-01,garage-01"),
                     executor=InlineExecutor(), reviser=reviser)
    decided = _log(tmp_path, "decided")[0]
    assert decided["promoted"] and [o["scene"] for o in decided["outcomes"]] == ["garage-04", "garage-01"]
    assert sorted(decided["skipped"]) == ["angled-01", "bay-reverse-01"] and summary.skipped == 2


def test_a_failure_fixed_by_an_earlier_promotion_is_not_revised_again(tmp_path, gated, suite):
    # one entry for every enclosed goal fixes garage-04 and dead-end-04 at once
    enclosed = [{"feature": "goal_lateral_free", "max": 2.0}]
    reviser = Scripted([add("K1", enclosed, "fix:yes")])
    summary = evolve(_config(tmp_path, gated, suite), executor=InlineExecutor(), reviser=reviser)
    assert summary.candidates == 1 and set(summary.fixed) == {"garage-04", "dead-end-04"}
    assert len(reviser.requests) == 1


def test_the_geometric_reviser_evolves_a_base_end_to_end(tmp_path, gated, suite):
    summary = evolve(_config(tmp_path, gated, suite, candidates=6), executor=LocalExecutor(2))
    kb = load_knowledge(tmp_path / "kb.json")
    assert set(summary.fixed) == {"garage-04", "dead-end-04"} and len(summary.solved) == 5
    assert all("segment_cap" in " ".join(e.allowed) for e in kb.entries)
    assert {e.provenance.trigger_scene for e in kb.entries} <= {"garage-04", "dead-end-04"}
    assert all(e.when and e.when[0].feature == "goal_kind" for e in kb.entries)


def test_an_evolution_killed_mid_verification_resumes_to_the_same_base(tmp_path, gated, suite):
    plain = tmp_path / "plain"
    plain.mkdir()
    reference = evolve(_config(plain, gated, suite, candidates=6), executor=InlineExecutor())
    killed = tmp_path / "killed"
    killed.mkdir()
    code = (f"import sys; sys.path.insert(0, {str(os.path.dirname(__file__))!r})\n"
            "from parkmind.bench.executors import InlineExecutor\n"
            "from parkmind.evolve import EvolveConfig, evolve\n"
            f"evolve(EvolveConfig(suite={suite!r}, kb={str(killed / 'kb.json')!r}, planner={gated!r}, candidates=6),"
            " executor=InlineExecutor())\n")
    env = dict(os.environ, PARKMIND_TEST_SLOW="dead-end-04:60")  # the second trigger's verification hangs
    proc = subprocess.Popen([sys.executable, "-c", code], env=env)
    log = killed / "kb.json.evolve" / "candidates.jsonl"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        lines = log.read_text().splitlines() if log.exists() else []
        if sum('"proposed"' in line for line in lines) == 2:
            break
        time.sleep(0.1)
    time.sleep(0.5)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert load_knowledge(killed / "kb.json").version != reference.knowledge.version  # killed before the end
    resumed = evolve(_config(killed, gated, suite, candidates=6), executor=InlineExecutor(), resume=True)
    assert resumed.knowledge.version == reference.knowledge.version
    assert load_knowledge(killed / "kb.json").version == reference.knowledge.version
    assert resumed.cached > 0 and resumed.fixed == reference.fixed
