"""Property tests: every reader, and the LLM reply parser, turns malformed, extreme and deeply
nested input into a domain error (ParkmindError) -- never another exception.

Generated cases per run: 7 readers x MAX_EXAMPLES (see the note in the issue: the totals are
printed by ``pytest -s``)."""

from __future__ import annotations

import json

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from parkmind.decision.llm.reply import check_reply
from parkmind.decision.llm.transcript import read_transcript
from parkmind.errors import ParkmindError
from parkmind.io import load_scene
from parkmind.io.files import read_json_object
from parkmind.io.results import reference_from_result
from parkmind.io.scene_json import scene_from_json, scene_to_dict
from parkmind.knowledge.delta import parse_delta
from parkmind.knowledge.store import knowledge_from_dict
from parkmind.plan.schema import parse_plan

MAX_EXAMPLES = 150
SCENE = load_scene("bay-reverse-01")
VALID = json.dumps(scene_to_dict(SCENE))
EXTREME = st.sampled_from([0, -1, 1e308, -1e308, 5e-324, 2**63, -(2**70), 1e-300, 3.14159, True, None, "", "1.0",
                           "NaN", [], {}])
SCALARS = st.one_of(EXTREME, st.integers(), st.floats(allow_nan=False, allow_infinity=False), st.text(max_size=8))
VALUES = st.recursive(SCALARS, lambda inner: st.one_of(st.lists(inner, max_size=4),
                                                       st.dictionaries(st.text(max_size=10), inner, max_size=4)),
                      max_leaves=30)
KEYS = ["name", "workspace", "obstacles", "start", "goal", "vehicle", "segments", "anchor", "mode", "rationale",
        "trajectory", "plan", "success", "x", "y", "theta", "v", "t", "entries", "operations", "type", "format"]


@st.composite
def documents(draw):
    """JSON text: random values, objects with the readers' own keys, deep nesting, duplicate keys,
    NaN / overflow constants, or a valid scene cut or spliced at a random place."""
    kind = draw(st.integers(0, 5))
    if kind == 0:
        return json.dumps(draw(VALUES))
    if kind == 1:
        obj = draw(st.dictionaries(st.sampled_from(KEYS), VALUES, max_size=8))
        return json.dumps(obj)
    if kind == 2:
        depth = draw(st.sampled_from([65, 1000, 100_000]))
        opener = draw(st.sampled_from(["[", '{"a":']))
        return opener * depth + ("1" + ("]" if opener == "[" else "}") * depth if draw(st.booleans()) else "")
    if kind == 3:
        key = draw(st.sampled_from(KEYS))
        return f'{{"{key}": 1, "{key}": [NaN, Infinity, 1e400]}}'
    cut = draw(st.integers(0, len(VALID)))
    return VALID[:cut] + (draw(st.text(max_size=20)) if kind == 5 else "") + VALID[cut:][: draw(st.integers(0, 50))]


COUNT = {"n": 0}


def _only_domain_errors(call):
    COUNT["n"] += 1
    try:
        call()
    except ParkmindError:
        pass


SETTINGS = settings(max_examples=MAX_EXAMPLES, deadline=None, suppress_health_check=list(HealthCheck))


@SETTINGS
@given(documents())
def test_scene_reader(text):
    _only_domain_errors(lambda: scene_from_json(text))


@SETTINGS
@given(documents())
def test_plan_reader(text):
    _only_domain_errors(lambda: parse_plan(text, SCENE))


@SETTINGS
@given(documents())
def test_result_reader(tmp_path_factory, text):
    path = tmp_path_factory.mktemp("r") / "result.json"
    path.write_text(text, encoding="utf-8")
    _only_domain_errors(lambda: reference_from_result(read_json_object(path, kind="result"), SCENE, source="r"))


@SETTINGS
@given(st.lists(documents(), min_size=1, max_size=3))
def test_transcript_reader(tmp_path_factory, lines):
    path = tmp_path_factory.mktemp("t") / "t.jsonl"
    path.write_text("\n".join(line.replace("\n", " ") for line in lines), encoding="utf-8")
    _only_domain_errors(lambda: read_transcript(path))


@SETTINGS
@given(documents())
def test_knowledge_reader(tmp_path_factory, text):
    path = tmp_path_factory.mktemp("k") / "kb.json"
    path.write_text(text, encoding="utf-8")
    _only_domain_errors(lambda: knowledge_from_dict(read_json_object(path, kind="knowledge-base")))


@SETTINGS
@given(documents())
def test_delta_reader(text):
    _only_domain_errors(lambda: parse_delta(text))


@SETTINGS
@given(st.one_of(documents(), st.text(max_size=200), documents().map(lambda d: f"<think>x</think>```json\n{d}\n```")))
def test_llm_reply_parser(text):
    COUNT["n"] += 1
    check_reply(text, SCENE)  # never raises: every problem is a parse status


def test_zz_report_count():
    print(f"\nproperty cases generated: {COUNT['n']} (7 readers x up to {MAX_EXAMPLES})")
