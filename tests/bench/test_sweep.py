import json

import pytest

from parkmind.bench import (
    BenchConfig,
    DeciderSpec,
    InlineExecutor,
    LocalExecutor,
    build_tasks,
    read_records,
    resolve_suite,
    run_bench,
    stable_view,
)
from parkmind.bench.records import RECORDS_FILE
from parkmind.errors import ConfigError
from parkmind.knowledge.base import EMPTY

SMALL_SUITE = "angled-01,garage-01,bay-reverse-01"  # as the conftest fixture small_suite


class CountingExecutor(InlineExecutor):
    def __init__(self):
        self.ran = []

    def run(self, tasks):
        for t in tasks:
            self.ran.append(t.run_key)
        return super().run(tasks)


def _config(**kw):
    return BenchConfig(suite=kw.pop("suite", SMALL_SUITE), planners=kw.pop("planners", ("hybrid-astar",)), **kw)


def test_resume_after_a_kill_runs_only_the_unfinished(tmp_path):
    out = tmp_path / "b"
    first = run_bench(_config(), out, executor=InlineExecutor(), report=False)
    assert first.tally.done == 3 and first.tally.validated == 3
    path = out / RECORDS_FILE
    lines = path.read_text().splitlines()
    original = {json.loads(line)["run_key"]: json.loads(line) for line in lines}
    path.write_text(lines[0] + "\n" + lines[1][: len(lines[1]) // 3])  # killed while writing the second record
    with pytest.raises(ConfigError, match="--resume"):
        run_bench(_config(), out, executor=InlineExecutor(), report=False)
    ex = CountingExecutor()
    second = run_bench(_config(), out, executor=ex, resume=True, report=False)
    assert second.tally.skipped == 1 and second.tally.done == 3 and len(ex.ran) == 2
    assert json.loads(lines[0])["run_key"] not in ex.ran
    got = read_records(path)
    assert not got.truncated and got.keys == set(original)
    assert all(stable_view(r) == stable_view(original[r["run_key"]]) for r in got.records)
    ex = CountingExecutor()
    third = run_bench(_config(), out, executor=ex, resume=True, report=False)
    assert ex.ran == [] and third.tally.skipped == 3
    # other settings may not change on resume
    with pytest.raises(ConfigError, match="budget"):
        run_bench(_config(budget=5.0), out, executor=InlineExecutor(), resume=True, report=False)
    manifest = json.loads((out / "bench.json").read_text())
    assert len(manifest["invocations"]) == 3 and manifest["identity"]["budget"] == 60.0
    assert sorted(p.name for p in (out / "scenes").iterdir()) == sorted(f"{s}.json" for s in SMALL_SUITE.split(","))


def test_a_folder_in_use_by_another_bench_is_refused(tmp_path):
    """A second bench on a folder that one is still writing (e.g. --resume while the
    interrupted run goes on) is a ConfigError; once the first ends, the folder is free."""
    from parkmind.bench.sweep import folder_lock

    out = tmp_path / "b"
    ex = CountingExecutor()
    with folder_lock(out):
        with pytest.raises(ConfigError, match="in use by another parkmind bench \\(pid"):
            run_bench(_config(), out, executor=ex, resume=True, report=False)
    assert ex.ran == [] and not (out / RECORDS_FILE).exists()
    summary = run_bench(_config(), out, executor=InlineExecutor(), report=False)
    assert summary.tally.done == 3


def test_a_raising_run_is_recorded_and_the_sweep_goes_on(tmp_path, fake_planners):
    seen = []
    summary = run_bench(_config(planners=(f"{fake_planners}:raising",)), tmp_path / "b", executor=LocalExecutor(2),
                        report=False, progress=lambda tally, rec: seen.append((tally.done, rec is None)))
    assert summary.tally.crashed == 1 and summary.tally.validated == 2
    assert seen[0] == (0, True) and [d for d, _ in seen[1:]] == [1, 2, 3]
    recs = {r["scene_id"]: r for r in read_records(tmp_path / "b" / RECORDS_FILE).records}
    bad = recs["garage-01"]
    assert bad["outcome"] == "crashed" and bad["error"]["type"] == "RuntimeError"
    assert "injected failure on garage-01" in bad["error"]["traceback"] and bad["host"]["executor"] == "local"
    assert recs["angled-01"]["outcome"] == recs["bay-reverse-01"]["outcome"] == "validated"
    # --retry-crashed runs only the crashed one again
    ex = CountingExecutor()
    run_bench(_config(planners=(f"{fake_planners}:raising",)), tmp_path / "b", executor=ex, resume=True,
              retry_crashed=True, report=False)
    assert ex.ran == [bad["run_key"]]
    # planners may be added on resume: only their runs run
    ex = CountingExecutor()
    s = run_bench(_config(planners=(f"{fake_planners}:raising", "hybrid-astar")), tmp_path / "b", executor=ex,
                  resume=True, report=False)
    assert len(ex.ran) == 3 and s.tally.skipped == 3 and s.tally.total == 6
    manifest = json.loads((tmp_path / "b" / "bench.json").read_text())
    assert manifest["config"]["planners"] == [f"{fake_planners}:raising", "hybrid-astar"]


def test_protocol_runs_per_scene():
    entries = resolve_suite("angled-01,garage-01")
    planners = ("hybrid-astar", "se-llm-ocp")
    det = build_tasks(_config(planners=planners, runs=3), entries, kb_version="kb-x", kb_path=None)
    assert [(t.scene_id, t.planner, t.run_index) for t in det] == [
        ("angled-01", "hybrid-astar", 0), ("angled-01", "se-llm-ocp", 0),
        ("garage-01", "hybrid-astar", 0), ("garage-01", "se-llm-ocp", 0)]
    llm = build_tasks(_config(planners=planners, runs=3, decider=DeciderSpec("openai", base_url="http://x", model="m")),
                      entries, kb_version="kb-x", kb_path=None)
    se = [t for t in llm if t.planner == "se-llm-ocp"]
    assert len(se) == 6 and sorted({t.run_index for t in se}) == [0, 1, 2]
    assert len({t.run_key for t in llm}) == len(llm)
    assert all(t.decider is None and t.attempts is None for t in llm if t.planner == "hybrid-astar")
    assert all(t.kb_version == "kb-x" for t in llm)


def test_config_errors():
    with pytest.raises(ConfigError, match="unknown planner"):
        _config(planners=("nope",)).check()
    with pytest.raises(ConfigError, match="base-url"):
        _config(planners=("se-llm-ocp",), decider=DeciderSpec("openai")).check()
    with pytest.raises(ConfigError, match="transcript"):
        _config(planners=("se-llm-ocp",), decider=DeciderSpec("replay")).check()
    with pytest.raises(ConfigError, match="unknown decider"):
        _config(decider=DeciderSpec("oracle")).check()
    with pytest.raises(ConfigError, match="budget"):
        _config(budget=0.0).check()
    with pytest.raises(ConfigError, match="runs"):
        _config(runs=0).check()


# -- Table II ablation variants ------------------------------------------------------------------
def test_ablation_config_errors(tmp_path):
    with pytest.raises(ConfigError, match="unknown ablation.*nope.*choose from no-knowledge, no-feedback, "
                                          "no-soft-constraints"):
        _config(planners=("se-llm-ocp",), ablations=("no-feedback", "nope")).check()
    with pytest.raises(ConfigError, match="apply to se-llm-ocp only"):
        _config(planners=("hybrid-astar",), ablations=("no-feedback",)).check()
    with pytest.raises(ConfigError, match="no-knowledge needs a non-empty knowledge base"):
        _config(planners=("se-llm-ocp",), ablations=("no-knowledge",), kb="empty").check()
    _config(planners=("se-llm-ocp",), ablations=("no-feedback", "no-soft-constraints")).check()
    empty = tmp_path / "kb.json"
    empty.write_text('{"entries": []}')  # an empty base: the variant would equal the full method
    with pytest.raises(ConfigError, match="no-knowledge needs a non-empty knowledge base"):
        run_bench(_config(planners=("se-llm-ocp",), ablations=("no-knowledge",), kb=str(empty)), tmp_path / "b",
                  executor=InlineExecutor(), report=False)
    assert not (tmp_path / "b").exists()  # refused before anything was written


def test_ablation_tasks():
    entries = resolve_suite("angled-01,garage-01")
    planners = ("hybrid-astar", "se-llm-ocp")
    plain = build_tasks(_config(planners=planners), entries, kb_version="kb-x", kb_path="/kb.json")
    abl = build_tasks(_config(planners=planners, ablations=("no-feedback", "no-soft-constraints", "no-knowledge")),
                      entries, kb_version="kb-x", kb_path="/kb.json")
    assert len(plain) == 4 and len(abl) == 2 * (1 + 1 + 3)
    assert [t.method for t in abl[:5]] == ["hybrid-astar", "se-llm-ocp[geometric]", "se-llm-ocp[geometric,no-feedback]",
                                          "se-llm-ocp[geometric,no-soft-constraints]",
                                          "se-llm-ocp[geometric,no-knowledge]"]
    assert len({t.run_key for t in abl}) == len(abl)
    # the runs without ablation are exactly the runs of a benchmark without --ablations
    assert [t.run_key for t in abl if t.ablation is None] == [t.run_key for t in plain]
    nokb = [t for t in abl if t.ablation == "no-knowledge"]
    assert all(t.kb_path is None and t.kb_version == EMPTY.version for t in nokb)
    assert all(t.kb_version == "kb-x" for t in abl if t.ablation != "no-knowledge")
    # a stochastic decider: runs per variant as for the full method
    llm = build_tasks(_config(planners=("se-llm-ocp",), runs=3, ablations=("no-feedback",),
                              decider=DeciderSpec("openai", base_url="http://x", model="m")),
                      entries[:1], kb_version="kb-x", kb_path=None)
    assert [(t.ablation, t.run_index) for t in llm] == [(None, 0), (None, 1), (None, 2),
                                                        ("no-feedback", 0), ("no-feedback", 1), ("no-feedback", 2)]
