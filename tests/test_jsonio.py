"""Strict JSON: depth checked before parsing, duplicate keys, NaN/Infinity and overflow rejected."""

import json

import pytest

from parkmind.errors import PlanFormatError, SceneFormatError
from parkmind.io import load_scene
from parkmind.io.reader import read_json_object
from parkmind.jsonio import MAX_DEPTH, JsonInputError, loads, nesting_depth
from parkmind.plan.schema import parse_plan


@pytest.mark.parametrize("text, fragment", [
    ("[" * 100_000, "nested 100000 levels"),
    ("{" * 5000 + "}" * 5000, "nested"),
    ('{"a": 1, "a": 2}', "duplicate key 'a'"),
    ("[NaN]", "NaN"), ("[-Infinity]", "Infinity"), ("[1e400]", "out of range"), ("[-2E+309]", "out of range"),
    ("[1,", "invalid JSON at line 1"),
])
def test_rejected(text, fragment):
    with pytest.raises(JsonInputError, match=fragment):
        loads(text)


def test_accepted_and_depth_ignores_strings():
    assert loads('{"s": "[[[[{{{{", "x": [1e308, -0.5]}') == {"s": "[[[[{{{{", "x": [1e308, -0.5]}
    assert nesting_depth('["\\"[[[", [[1]]]') == 3
    assert loads("[" * MAX_DEPTH + "]" * MAX_DEPTH) is not None
    with pytest.raises(JsonInputError, match="larger than the limit"):
        loads("[1, 2, 3]", max_bytes=4)


def test_readers_use_it(tmp_path):
    scene = load_scene("bay-reverse-01")
    segs = '[{"anchor": [0.0, -3.8, 1.5707963267948966], "mode": "reverse"}]'
    with pytest.raises(PlanFormatError, match="duplicate key 'segments'"):
        parse_plan('{"segments": [], "segments": ' + segs + "}", scene)
    path = tmp_path / "deep.json"
    path.write_text("[" * 100_000, encoding="utf-8")
    with pytest.raises(SceneFormatError, match="nested"):
        read_json_object(path, kind="result")
    path.write_text(json.dumps({"success": True})[:-1] + ', "success": false}', encoding="utf-8")
    with pytest.raises(SceneFormatError, match="duplicate key"):
        read_json_object(path, kind="result")
