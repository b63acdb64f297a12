"""Benchmark suites: a suite string -> an ordered list of scenes with stable ids.

A suite is one item or several joined by commas (``builtin,tpcap:/data/tpcap``); each item is

* ``builtin``: every built-in car scene (:func:`parkmind.scene.builtin.builtin_names` order);
  ``builtin:<family>`` only that family (``builtin:clutter``); ``builtin:robot`` the robot scenes
  (:func:`parkmind.scene.builtin.robot_names`, differential drive, paper §IV-C);
* ``train``: the training suite of the offline knowledge loop (``train-<family>-NNN``,
  :mod:`parkmind.scene.builtin.training`); ``train:<family>`` only that family;
* ``tpcap:<folder>``: the TPCAP cases ``Case*.csv`` in ``<folder>`` (Case1, Case2, ..., Case12);
* a folder path: every ``.json`` and ``.csv`` scene file in it (not recursive);
* anything else: one scene spec for :func:`parkmind.io.load_scene` (a built-in name or a
  ``.json`` / ``.csv`` file), so ``angled-01,garage-01`` is a two-scene suite.

Folder contents are ordered naturally (``Case2`` before ``Case10``). A scene's id is its built-in
name or its file name without the suffix; two scenes with the same id are an error (ids name
records, figures and the copies of the scenes in the output folder). Every scene is loaded once
here, so a broken scene file stops the benchmark before any run starts, and its content hash
(:func:`scene_hash`) goes into every run key: a scene that changes between two invocations is
run again on ``--resume``.
"""

from __future__ import annotations

import hashlib
import re
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from parkmind.errors import ConfigError

if TYPE_CHECKING:  # scenes (numpy, shapely) are imported when a suite is resolved: SUITE_HELP stays cheap
    from parkmind.scene.scene import Scene

SUITE_HELP = ("builtin, builtin:<family>, train, train:<family>, tpcap:<folder>, a folder of .json/.csv scene files, "
              "or scene names/files; "
              "several joined by commas")


@dataclass(frozen=True)
class SceneEntry:
    """One scene of a suite: ``id`` (stable, unique in the suite), ``spec`` (what
    :func:`parkmind.io.load_scene` reads), scene ``name`` and ``family``, content ``hash`` and
    ``source`` (the suite item it came from)."""

    id: str
    spec: str
    name: str
    family: str
    hash: str
    source: str
    kinematics: str = "bicycle"  # the scene vehicle's kinematic model (planners refuse models they do not support)


def scene_hash(scene: Scene) -> str:
    """Content hash of a scene: sha256 of its scene JSON (world frame, exact floats), 16 hex digits."""
    from parkmind.io.scene_json import scene_to_json

    return hashlib.sha256(scene_to_json(scene).encode("utf-8")).hexdigest()[:16]


def _natural_key(path: Path) -> list:
    return [int(part) if part.isdigit() else part.lower() for part in re.split(r"(\d+)", path.name)]


def _folder_specs(folder: Path, pattern: str | None, item: str) -> list[tuple[str, str]]:
    from parkmind.io.reader import SUFFIXES

    if not folder.is_dir():
        raise ConfigError(f"suite item {item!r}: {folder} is not a folder; suites are {SUITE_HELP}")
    if pattern is not None:
        files = sorted(folder.glob(pattern), key=_natural_key)
    else:
        files = sorted((p for p in folder.iterdir() if p.is_file() and p.suffix.lower() in SUFFIXES), key=_natural_key)
    if not files:
        what = pattern or " or ".join(f"*{s}" for s in SUFFIXES)
        raise ConfigError(f"suite item {item!r}: no scene files ({what}) in {folder}")
    return [(p.stem, str(p.resolve())) for p in files]


def _item_specs(item: str) -> list[tuple[str, str]]:
    """``(id, spec)`` pairs of one suite item."""
    from parkmind.io.reader import SUFFIXES
    from parkmind.scene.builtin import INSTANCES, ROBOT_INSTANCES, builtin_names, robot_names

    if item == "builtin":
        return [(n, n) for n in builtin_names()]
    if item == "builtin:robot":
        return [(n, n) for n in robot_names()]
    if item.startswith("builtin:"):
        family = item.split(":", 1)[1]
        everything = {**INSTANCES, **ROBOT_INSTANCES}
        names = [n for n in sorted(everything) if everything[n][0] == family]
        if not names:
            families = sorted({fam for fam, _ in everything.values()} | {"robot"})
            raise ConfigError(f"suite item {item!r}: no built-in family {family!r}; families: {', '.join(families)}")
        return [(n, n) for n in names]
    if item == "train" or item.startswith("train:"):
        from parkmind.scene.builtin.training import RANGES, training_names

        family = item.split(":", 1)[1] if ":" in item else None
        if family is not None and family not in RANGES:
            raise ConfigError(f"suite item {item!r}: no family {family!r}; families: {', '.join(RANGES)}")
        names = training_names(family)
        if not names:
            raise ConfigError(f"suite item {item!r}: the training suite is empty (no manifest shipped; "
                              "`parkmind scenes generate` writes one)")
        return [(n, n) for n in names]
    if item == "tpcap":
        raise ConfigError("suite 'tpcap' needs the folder of the TPCAP cases: --suite tpcap:PATH (e.g. tpcap:../shared/data/tpcap)")
    if item.startswith("tpcap:"):
        return _folder_specs(Path(item.split(":", 1)[1]).expanduser(), "Case*.csv", item)
    path = Path(item).expanduser()
    if path.is_dir():
        return _folder_specs(path, None, item)
    if path.suffix.lower() in SUFFIXES:
        return [(path.stem, str(path.resolve()))]
    return [(item, item)]  # a built-in name (load_scene says what to do if it is none)


def resolve_suite(suite: str) -> list[SceneEntry]:
    """The scenes of ``suite`` in order (see the module docstring); raises :class:`ConfigError`
    for an empty or ambiguous suite and the loader's errors for a scene that cannot be read."""
    from parkmind.io import load_scene

    if not isinstance(suite, str) or not suite.strip():
        raise ConfigError(f"empty suite; give {SUITE_HELP}")
    entries: list[SceneEntry] = []
    seen: dict[str, str] = {}
    for item in (part.strip() for part in suite.split(",")):
        if not item:
            continue
        for sid, spec in _item_specs(item):
            if sid in seen:
                raise ConfigError(f"scene id {sid!r} occurs twice in the suite ({seen[sid]} and {spec}); "
                                  "rename one of the files or drop one suite item")
            seen[sid] = spec
            scene = load_scene(spec)
            entries.append(SceneEntry(sid, spec, scene.name, scene.family, scene_hash(scene), item,
                                      scene.vehicle.kinematics))
    if not entries:
        raise ConfigError(f"the suite {suite!r} has no scenes; give {SUITE_HELP}")
    return entries
