"""File front door: :func:`load_scene` (:mod:`~parkmind.io.reader`) reads a built-in name, a scene
``.json`` or a TPCAP ``.csv`` case; :mod:`~parkmind.io.scene_json` also writes scene JSON (world
frame); :mod:`~parkmind.io.files` holds the file helpers the readers share."""

from parkmind.lazy import lazy_exports

# PEP 562: each name is imported from its module on first use, so importing the package is cheap
__getattr__, __dir__ = lazy_exports(__name__, {
    "parkmind.io.files": ("read_json_object", "read_text"),
    "parkmind.io.reader": ("SUFFIXES", "load_scene"),
    "parkmind.io.results": (
        "read_result_json",
        "reference_from_result",
        "result_plan_and_trajectory",
        "result_trajectory",
        "write_result_json",
    ),
    "parkmind.io.scene_json": (
        "read_scene_json",
        "scene_from_dict",
        "scene_from_json",
        "scene_to_dict",
        "scene_to_json",
        "write_scene_json",
    ),
    "parkmind.io.tpcap": ("WORKSPACE_MARGIN", "parse_tpcap", "read_tpcap_csv", "tpcap_workspace"),
})

__all__ = [
    "SUFFIXES",
    "WORKSPACE_MARGIN",
    "load_scene",
    "parse_tpcap",
    "read_json_object",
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
