import shutil
from pathlib import Path

import pytest

from parkmind.bench.suite import resolve_suite, scene_hash
from parkmind.errors import ConfigError, SceneFormatError, UnknownPresetError
from parkmind.io import load_scene, write_scene_json
from parkmind.scene.builtin import INSTANCES, builtin_names

TPCAP = Path("/work/shared/data/tpcap")


def test_builtin_is_every_builtin_scene_in_order():
    entries = resolve_suite("builtin")
    assert [e.id for e in entries] == builtin_names()
    assert all(e.spec == e.id and e.source == "builtin" for e in entries)
    assert {e.family for e in entries} == {fam for fam, _ in INSTANCES.values()}


def test_builtin_family_filter():
    entries = resolve_suite("builtin:clutter")
    assert entries and {e.family for e in entries} == {"clutter"}
    with pytest.raises(ConfigError, match="families"):
        resolve_suite("builtin:nonsense")


def test_scene_names_and_union_keep_order():
    entries = resolve_suite("garage-01, angled-01")
    assert [e.id for e in entries] == ["garage-01", "angled-01"]
    assert entries[0].hash == scene_hash(load_scene("garage-01"))


def test_folder_of_scene_files_in_natural_order(tmp_path):
    for name in ("s10", "s2", "s1"):
        write_scene_json(load_scene("angled-01"), tmp_path / f"{name}.json")
    (tmp_path / "notes.txt").write_text("ignored")
    entries = resolve_suite(str(tmp_path))
    assert [e.id for e in entries] == ["s1", "s2", "s10"]
    assert all(Path(e.spec).is_absolute() for e in entries)
    assert len({e.hash for e in entries}) == 1  # same content, same hash


@pytest.mark.skipif(not TPCAP.is_dir(), reason="TPCAP cases not available")
def test_tpcap_prefix_and_bare_folder(tmp_path):
    for n in (1, 2, 10):
        shutil.copy(TPCAP / f"Case{n}.csv", tmp_path / f"Case{n}.csv")
    entries = resolve_suite(f"tpcap:{tmp_path}")
    assert [e.id for e in entries] == ["Case1", "Case2", "Case10"]
    assert {e.family for e in entries} == {"tpcap"}
    assert [e.id for e in resolve_suite(str(tmp_path))] == ["Case1", "Case2", "Case10"]


def test_errors(tmp_path):
    with pytest.raises(ConfigError, match="tpcap:PATH"):
        resolve_suite("tpcap")
    with pytest.raises(ConfigError, match="not a folder"):
        resolve_suite(f"tpcap:{tmp_path / 'missing'}")
    with pytest.raises(ConfigError, match="no scene files"):
        resolve_suite(str(tmp_path))
    with pytest.raises(ConfigError, match="twice"):
        resolve_suite("angled-01,angled-01")
    with pytest.raises(ConfigError, match="empty suite"):
        resolve_suite("  ")
    with pytest.raises(UnknownPresetError):
        resolve_suite("no-such-scene")
    bad = tmp_path / "bad.json"
    bad.write_text("{")
    with pytest.raises(SceneFormatError):  # a broken scene stops the benchmark before any run
        resolve_suite(str(tmp_path))
