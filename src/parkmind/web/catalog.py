"""What the page offers, read from the library: built-in scenes, TPCAP cases of a folder, planners
(:data:`parkmind.planning.registry.PLANNERS`), deciders (:data:`parkmind.decision.registry.DECIDERS`)
with the settings each needs, vehicle presets (:data:`parkmind.scene.vehicle.PRESETS`) and the
planning defaults (:class:`parkmind.planning.request.PlanRequest`)."""

from __future__ import annotations

import re
from dataclasses import fields
from pathlib import Path

from parkmind.decision.registry import DECIDERS
from parkmind.errors import UnknownPresetError
from parkmind.io import load_scene, scene_to_dict
from parkmind.knowledge.store import NAMES as KNOWLEDGE_NAMES
from parkmind.planning.registry import DEFAULT_PLANNER, PLANNERS
from parkmind.planning.request import PlanRequest
from parkmind.scene.builtin import INSTANCES, builtin_names, builtin_scene
from parkmind.scene.vehicle import PRESETS

#: the settings a decider needs besides its name (deciders not listed need none); ``type`` is how
#: the page asks for it: ``text``, ``bool`` or ``file`` (the file's text is sent)
DECIDER_FIELDS: dict[str, list[dict]] = {
    "openai": [
        {"name": "base_url", "type": "text", "label": "server URL", "required": True,
         "placeholder": "http://localhost:11434/v1", "help": "any OpenAI-compatible chat API; the key comes from "
                                                             "the server's environment (OPENAI_API_KEY)"},
        {"name": "model", "type": "text", "label": "model", "required": True, "placeholder": "qwen2.5vl"},
        {"name": "image", "type": "bool", "label": "send the scene picture", "default": True},
    ],
    "replay": [
        {"name": "transcript", "type": "file", "label": "transcript (.jsonl)", "required": True, "accept": ".jsonl",
         "help": "a transcript written by an openai run (parkmind plan --record, or this page's transcript download)"},
    ],
}
DEFAULT_SCENE = "bay-reverse-01"  # the scene the page opens first (the one of ./dev demo)
#: settings of the request that apply to se-llm-ocp only
ONLINE_ONLY = ("decider", "attempts", "feedback", "soft_constraints", "knowledge")


def _natural(name: str) -> list:
    return [int(part) if part.isdigit() else part for part in re.split(r"(\d+)", name)]


def tpcap_cases(folder: Path | None) -> list[str]:
    """Stems of the ``*.csv`` files in ``folder`` in natural order (``Case1``, ``Case2``, ..., ``Case12``)."""
    if folder is None or not folder.is_dir():
        return []
    return sorted((p.stem for p in folder.iterdir() if p.suffix.lower() == ".csv" and p.is_file()), key=_natural)


def builtin_scene_dict(name: str) -> dict:
    """A built-in scene as scene JSON (world frame); UnknownPresetError for unknown names."""
    return scene_to_dict(builtin_scene(name))


def tpcap_scene_dict(folder: Path | None, name: str) -> dict:
    """The TPCAP case ``name`` of ``folder`` as scene JSON; UnknownPresetError if there is none."""
    cases = tpcap_cases(folder)
    if name not in cases:
        raise UnknownPresetError("TPCAP case", name, cases)
    return scene_to_dict(load_scene(next(p for p in folder.iterdir() if p.stem == name and p.suffix.lower() == ".csv")))


def scene_list(tpcap_folder: Path | None) -> dict:
    """``{"builtin": [{name, family, description, vehicle}], "tpcap": [names]}``."""
    builtin = []
    for name in builtin_names():
        scene = builtin_scene(name)
        builtin.append({"name": name, "family": INSTANCES[name][0], "description": scene.description,
                        "vehicle": scene.vehicle.name})
    return {"builtin": builtin, "tpcap": tpcap_cases(tpcap_folder)}


def vehicle_presets() -> dict:
    """Preset name -> all :class:`VehicleParams` fields plus the derived ``max_steer`` [rad] and
    ``front_overhang`` [m] (the page draws footprints with them)."""
    return {name: {**v.to_dict(), "max_steer": v.max_steer, "front_overhang": v.front_overhang}
            for name, v in PRESETS.items()}


def knowledge_choices(default: str = "shipped") -> list[str]:
    """The knowledge bases a run of the page may use, the default first: ``parkmind serve --kb``
    (``shipped``, ``empty`` or a file), then the other named bases. No other file of the server
    is offered (a request cannot name a path)."""
    names = ["shipped", *(n for n in KNOWLEDGE_NAMES if n != "shipped")]
    return [default, *(n for n in names if n != default)]


def options(knowledge: list[str] | None = None) -> dict:
    """Planners, deciders with their settings, knowledge bases, vehicle presets and the planning
    defaults (``knowledge``: :func:`knowledge_choices`)."""
    knowledge = knowledge or knowledge_choices()
    defaults = PlanRequest(knowledge=knowledge[0]).to_dict()
    for key in ("record", "transcript"):
        defaults.pop(key)
    return {
        "planners": list(PLANNERS),
        "default_planner": DEFAULT_PLANNER,
        "deciders": [{"name": name, "fields": DECIDER_FIELDS.get(name, [])} for name in DECIDERS],
        "online_only": list(ONLINE_ONLY),
        "knowledge": knowledge,
        "vehicles": vehicle_presets(),
        "defaults_vehicle": next(iter(PRESETS)),
        "default_scene": DEFAULT_SCENE if DEFAULT_SCENE in INSTANCES else (builtin_names() or [None])[0],
        "defaults": defaults,
        "request_fields": [f.name for f in fields(PlanRequest) if f.name != "record"],
    }
