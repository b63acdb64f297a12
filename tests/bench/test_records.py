import json

import pytest

from parkmind.bench.records import RecordWriter, read_records, stable_view
from parkmind.errors import SceneFormatError


def _rec(key, **kw):
    return {"run_key": key, "outcome": "validated", "cost": {"wall_time": 1.0}, "host": {"pid": 1},
            "started_at": "t0", "finished_at": "t1", "planning": {"success": True, "timing": {"total": 1.0}}, **kw}


def test_round_trip_one_line_per_record(tmp_path):
    path = tmp_path / "records.jsonl"
    recs = [_rec("a", value=1.5), _rec("b", text="ü \n quote\"")]
    with RecordWriter(path) as w:
        w.extend(recs)
    assert w.written == 2
    assert path.read_text(encoding="utf-8").count("\n") == 2
    got = read_records(path)
    assert got.records == recs and not got.truncated and got.keys == {"a", "b"}


def test_missing_file_has_no_records(tmp_path):
    assert read_records(tmp_path / "none.jsonl").records == []


def test_truncated_last_line_is_ignored_and_repaired_on_append(tmp_path):
    path = tmp_path / "records.jsonl"
    with RecordWriter(path) as w:
        w.append(_rec("a"))
    full = json.dumps(_rec("b"))
    with path.open("a") as fh:
        fh.write(full[: len(full) // 2])  # killed while writing
    got = read_records(path)
    assert [r["run_key"] for r in got.records] == ["a"] and got.truncated
    with RecordWriter(path) as w:  # the partial line is cut before appending
        w.append(_rec("c"))
    got = read_records(path)
    assert [r["run_key"] for r in got.records] == ["a", "c"] and not got.truncated


def test_only_partial_line(tmp_path):
    path = tmp_path / "records.jsonl"
    path.write_text('{"run_key": "a", "outc')
    assert read_records(path).records == [] and read_records(path).truncated
    with RecordWriter(path) as w:
        w.append(_rec("b"))
    assert path.read_text().startswith('{"run_key":"b"')


def test_corrupt_middle_line_is_an_error(tmp_path):
    path = tmp_path / "records.jsonl"
    path.write_text(json.dumps(_rec("a")) + "\nnot json\n" + json.dumps(_rec("b")) + "\n")
    with pytest.raises(SceneFormatError, match="line 2"):
        read_records(path)


def test_complete_but_bad_last_line_is_an_error(tmp_path):
    path = tmp_path / "records.jsonl"
    path.write_text(json.dumps(_rec("a")) + "\n[1, 2]\n")  # ends with a newline: not a cut-off write
    with pytest.raises(SceneFormatError, match="line 2"):
        read_records(path)


def test_same_run_key_keeps_the_last(tmp_path):
    path = tmp_path / "records.jsonl"
    with RecordWriter(path) as w:
        w.extend([_rec("a", outcome="crashed"), _rec("b"), _rec("a", outcome="validated")])
    got = read_records(path).records
    assert [(r["run_key"], r["outcome"]) for r in got] == [("b", "validated"), ("a", "validated")]


def test_stable_view_drops_only_volatile_fields():
    a, b = _rec("a"), _rec("a")
    b.update(cost={"wall_time": 9.0}, host={"pid": 2}, started_at="x", finished_at="y")
    b["planning"] = {"success": True, "timing": {"total": 5.0}}
    assert stable_view(a) == stable_view(b)
    b["planning"]["success"] = False
    assert stable_view(a) != stable_view(b)
