"""File front door: :func:`load_scene` reads a built-in name, a scene ``.json`` or a TPCAP
``.csv`` case; :mod:`~parkmind.io.scene_json` also writes scene JSON (world frame)."""

from parkmind.io.reader import SUFFIXES, load_scene, read_text
from parkmind.io.results import (
    read_result_json,
    reference_from_result,
    result_plan_and_trajectory,
    result_trajectory,
    write_result_json,
)
from parkmind.io.scene_json import (
    read_scene_json,
    scene_from_dict,
    scene_from_json,
    scene_to_dict,
    scene_to_json,
    write_scene_json,
)
from parkmind.io.tpcap import WORKSPACE_MARGIN, parse_tpcap, read_tpcap_csv, tpcap_workspace

__all__ = [
    "SUFFIXES",
    "WORKSPACE_MARGIN",
    "load_scene",
    "parse_tpcap",
    "read_result_json",
    "read_scene_json",
    "reference_from_result",
    "result_plan_and_trajectory",
    "result_trajectory",
    "read_text",
    "read_tpcap_csv",
    "scene_from_dict",
    "scene_from_json",
    "scene_to_dict",
    "scene_to_json",
    "tpcap_workspace",
    "write_result_json",
    "write_scene_json",
]
