"""The training suite of the offline knowledge loop: seeded, certified, disjoint from the test sets."""

from __future__ import annotations

import json

from parkmind.bench.certify import geometry_hash
from parkmind.bench.suite import resolve_suite
from parkmind.scene.builtin import INSTANCES, builtin_scene
from parkmind.scene.builtin.training import (
    RANGES,
    TRAINING_MANIFEST,
    sample_training,
    training_instances,
    training_names,
)


def test_the_sampler_is_deterministic_and_inside_its_ranges():
    a, b = sample_training(3, seed=5), sample_training(3, seed=5)
    assert a == b and a != sample_training(3, seed=6)
    assert len(a) == 3 * len(RANGES)
    for _, family, params in a:
        for name, spec in RANGES[family].items():
            value = params[name]
            if spec[0] == "u":
                assert spec[1] <= value <= spec[2]
            elif spec[0] == "c":
                assert value in spec[1]
            else:
                assert spec[1] <= value <= spec[2] and isinstance(value, int)


def test_the_shipped_manifest_is_the_certified_part_of_its_sample():
    data = json.loads(TRAINING_MANIFEST.read_text())
    sample = {n: (f, p) for n, f, p in sample_training(data["count_per_family"], data["seed"])}
    assert len(data["instances"]) >= 200  # "a few hundred scenes"
    assert len(data["instances"]) + len(data["dropped"]) == len(sample)
    for item in data["instances"]:
        assert sample[item["name"]] == (item["family"], item["params"])
        assert item["certified_by"] in ("ha-default", "ha-fine")
    for item in data["dropped"]:
        assert "not certified" in item["reason"] or "not buildable" in item["reason"]


def test_training_scenes_load_by_name_and_match_their_certified_geometry():
    data = {i["name"]: i for i in json.loads(TRAINING_MANIFEST.read_text())["instances"]}
    for name in training_names()[::7]:
        scene = builtin_scene(name)
        assert scene.name == name and geometry_hash(scene) == data[name]["geometry_hash"]


def test_training_is_disjoint_from_the_builtin_suite():
    names = set(training_instances())
    assert not names & set(INSTANCES)
    builtin_params = {(f, tuple(sorted(p.items()))) for f, p in INSTANCES.values()}
    assert not any((f, tuple(sorted(p.items()))) in builtin_params for f, p in training_instances().values())


def test_suite_items():
    assert [e.id for e in resolve_suite("train:garage")] == training_names("garage")
    assert len(resolve_suite("train")) == len(training_instances())
