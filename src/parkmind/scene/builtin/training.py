"""The training suite of the offline knowledge loop: seeded scenes from the built-in generators.

Knowledge evolution needs failures to learn from, and its measurement needs scenes it never
saw. :func:`sample_training` draws generator parameters for every family from
:data:`RANGES` — the test suite's tightness ranges widened on both sides, so the training set
holds easier and harder scenes than the 40 built-in ones — with ``random.Random(seed)``
(deterministic across platforms and Python versions). :func:`parkmind.evolve.training.generate_training`
keeps a sample only if a planner of the project certifies it (a validated reference trajectory,
:mod:`parkmind.bench.certify`) and writes the manifest; the one shipped with parkmind is
:data:`TRAINING_MANIFEST` (``train-<family>-NNN`` names, resolved by
:func:`parkmind.scene.builtin.builtin_scene` like the built-in names, suite items ``train`` and
``train:<family>``). The 40 built-in scenes and the TPCAP cases are never in it.
"""

from __future__ import annotations

import json
import math
import random
from functools import lru_cache
from pathlib import Path
from typing import Mapping

TRAINING_MANIFEST = Path(__file__).resolve().parent / "training.json"
TRAINING_FORMAT = "parkmind-training/1"
PREFIX = "train-"
DEFAULT_COUNT = 30  # [-] samples per family
DEFAULT_SEED = 16  # [-]
_DEG = math.pi / 180.0

#: family -> parameter -> ("u", low, high) uniform [m or rad], ("c", choices) or ("i", low, high) integer
RANGES: dict[str, dict[str, tuple]] = {
    "bay-reverse": {"aisle_width": ("u", 4.8, 6.8), "bay_width": ("u", 2.40, 2.85),
                    "neighbour_offset": ("u", 0.0, 0.25), "start_x": ("u", -12.0, 0.0)},
    "parallel": {"slot_length": ("u", 5.70, 6.80), "street_width": ("u", 4.8, 6.8)},
    "angled": {"bay_angle": ("u", 40 * _DEG, 80 * _DEG), "aisle_width": ("u", 4.8, 6.0),
               "bay_width": ("u", 2.45, 2.85), "back_in": ("c", (0.0, 1.0))},
    "garage": {"street_width": ("u", 4.8, 6.8), "door_width": ("u", 2.20, 2.90),
               "driveway_length": ("u", 0.0, 3.5), "back_in": ("c", (0.0, 1.0))},
    "dead-end": {"corridor_width": ("u", 4.5, 5.8), "pocket_width": ("u", 2.7, 3.6),
                 "pocket_depth": ("u", 2.0, 5.5), "pocket_offset": ("u", 4.0, 6.0), "end_length": ("u", 10.5, 12.5)},
    "aisle-exit": {"aisle_width": ("u", 5.0, 6.8), "lane_width": ("u", 2.45, 2.85), "gap_width": ("u", 2.5, 3.6),
                   "lane_length": ("u", 5.0, 5.8), "foot_length": ("u", 1.0, 3.2), "mouth_chamfer": ("u", 1.5, 2.6)},
    "l-corridor": {"corridor_width": ("u", 3.9, 5.6), "aisle_width": ("u", 4.9, 5.8), "bay_width": ("u", 2.35, 2.85),
                   "end_margin": ("u", 2.8, 4.2), "pillar": ("c", (0.0, 0.3, 0.6)), "back_in": ("c", (0.0, 1.0))},
    "clutter": {"seed": ("i", 7, 9999), "clearance": ("u", 0.15, 0.45), "n_obstacles": ("i", 20, 32)},
}


def _draw(rng: random.Random, spec: tuple) -> float:
    kind = spec[0]
    if kind == "u":
        return round(spec[1] + (spec[2] - spec[1]) * rng.random(), 3)
    if kind == "c":
        return spec[1][min(len(spec[1]) - 1, int(rng.random() * len(spec[1])))]
    return int(spec[1] + min(spec[2] - spec[1], int(rng.random() * (spec[2] - spec[1] + 1))))


def sample_training(count_per_family: int = DEFAULT_COUNT, seed: int = DEFAULT_SEED) -> list[tuple[str, str, dict]]:
    """``(name, family, params)`` samples, families in :data:`RANGES` order, ``count_per_family``
    each, named ``train-<family>-NNN``."""
    rng = random.Random(seed)
    out = []
    for family, ranges in RANGES.items():
        for k in range(1, count_per_family + 1):
            params = {name: _draw(rng, spec) for name, spec in ranges.items()}
            out.append((f"{PREFIX}{family}-{k:03d}", family, params))
    return out


@lru_cache(maxsize=1)
def training_instances() -> dict[str, tuple[str, Mapping[str, float]]]:
    """The shipped training suite: name -> (family, params) (empty if no manifest ships)."""
    if not TRAINING_MANIFEST.exists():
        return {}
    data = json.loads(TRAINING_MANIFEST.read_text(encoding="utf-8"))
    return {i["name"]: (i["family"], dict(i["params"])) for i in data.get("instances", [])}


def training_names(family: str | None = None) -> list[str]:
    """Names of the shipped training scenes (of one family), in manifest order."""
    return [n for n, (fam, _) in training_instances().items() if family is None or fam == family]
