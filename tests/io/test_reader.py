"""load_scene: dispatch by suffix, file problems, built-in names."""

from __future__ import annotations

import json
import sys
import types
from pathlib import Path

import pytest

from parkmind.errors import ParkmindError, SceneFormatError, UnknownPresetError
from parkmind.io import load_scene, read_text, scene_from_dict
from parkmind.scene.scene import Scene

SCENE = {
    "name": "lot",
    "workspace": [[0, 0], [30, 0], [30, 20], [0, 20]],
    "obstacles": [],
    "start": [5, 10, 0],
    "goal": [20, 10, 0],
    "vehicle": "sedan",
}


def test_json_by_suffix_any_case(tmp_path):
    for name in ("a.json", "b.JSON"):
        path = tmp_path / name
        path.write_text(json.dumps(SCENE))
        assert load_scene(path).name == "lot"
        assert load_scene(str(path)).name == "lot"


def test_unknown_suffix_existing_file(tmp_path):
    path = tmp_path / "scene.yaml"
    path.write_text("name: lot")
    with pytest.raises(SceneFormatError) as info:
        load_scene(path)
    for needle in ("scene.yaml", "'.yaml'", ".json", ".csv"):
        assert needle in str(info.value)


def test_missing_files(tmp_path):
    for name in ("nope.json", "nope.csv"):
        with pytest.raises(SceneFormatError, match=rf"{name}: no such file.*check the path"):
            load_scene(tmp_path / name)
    with pytest.raises(SceneFormatError, match="no such file.*parkmind scenes list"):
        load_scene(tmp_path / "nope")  # a path without suffix is not looked up as a name
    with pytest.raises(SceneFormatError, match="no such file"):
        load_scene(str(tmp_path / "nope"))


def test_directories(tmp_path):
    (tmp_path / "scenes.json").mkdir()
    with pytest.raises(SceneFormatError, match="scenes.json: is a directory"):
        load_scene(tmp_path / "scenes.json")
    with pytest.raises(SceneFormatError, match="is a directory, not a scene"):
        load_scene(tmp_path)


def test_unreadable_file(tmp_path, monkeypatch):
    path = tmp_path / "locked.json"
    path.write_text(json.dumps(SCENE))

    def deny(self):
        raise PermissionError(13, "Permission denied", str(self))

    monkeypatch.setattr(Path, "read_bytes", deny)  # works even when the tests run as root
    with pytest.raises(SceneFormatError, match="locked.json: cannot read the file.*Permission denied.*permissions"):
        load_scene(path)


def test_not_utf8(tmp_path):
    path = tmp_path / "binary.csv"
    path.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(SceneFormatError, match="binary.csv: is not UTF-8 text"):
        load_scene(path)


def test_byte_order_mark_is_accepted(tmp_path):
    path = tmp_path / "bom.json"
    path.write_bytes(b"\xef\xbb\xbf" + json.dumps(SCENE).encode())
    assert load_scene(path).name == "lot"
    assert read_text(path, kind="scene JSON").startswith("{")


@pytest.mark.parametrize("spec", [None, 3, b"lot.json", ""])
def test_bad_spec_types(spec):
    with pytest.raises(SceneFormatError, match="parkmind scenes list"):
        load_scene(spec)


@pytest.fixture
def fake_builtin(monkeypatch):
    """A stand-in parkmind.scene.builtin with one scene, so the name path is tested even
    before (and independently of) the real suite."""
    scene = scene_from_dict(SCENE)
    module = types.ModuleType("parkmind.scene.builtin")

    def builtin_scene(name: str) -> Scene:
        if name != "lot-01":
            raise UnknownPresetError("built-in scene", name, ["lot-01"])
        return scene

    module.builtin_scene = builtin_scene
    module.builtin_names = lambda: ["lot-01"]
    monkeypatch.setitem(sys.modules, "parkmind.scene.builtin", module)
    return scene


def test_builtin_name_dispatch(fake_builtin, tmp_path, monkeypatch):
    assert load_scene("lot-01") is fake_builtin
    monkeypatch.chdir(tmp_path)
    with pytest.raises(UnknownPresetError) as info:
        load_scene("lot-02")
    message = str(info.value)
    for needle in ("'lot-02'", "neither an existing file nor a built-in scene", "lot-01", "parkmind scenes list"):
        assert needle in message
    assert isinstance(info.value, ParkmindError) and info.value.known == ["lot-01"]
    with pytest.raises(UnknownPresetError, match=r"'.txt' is not a scene file type"):
        load_scene("lot.txt")


def test_existing_file_wins_over_builtin_name(fake_builtin, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("lot-01").write_text("x")
    with pytest.raises(SceneFormatError, match="unknown scene file type"):
        load_scene("lot-01")


def test_real_builtin_suite():
    builtin = pytest.importorskip("parkmind.scene.builtin", reason="parkmind.scene.builtin not written yet")
    if not (hasattr(builtin, "builtin_names") and hasattr(builtin, "builtin_scene")):
        pytest.skip("parkmind.scene.builtin has no builtin_names/builtin_scene yet")
    names = builtin.builtin_names()
    assert names, "the built-in suite is empty"
    scene = load_scene(names[0])
    assert isinstance(scene, Scene) and scene.name == names[0]
    assert scene.pose_violations(scene.start) == [] and scene.pose_violations(scene.goal) == []
    with pytest.raises(UnknownPresetError, match="parkmind scenes list"):
        load_scene("surely-not-a-built-in-scene")
