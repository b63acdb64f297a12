"""The front door: :func:`load_scene` turns a built-in name, a ``.json`` scene file or a TPCAP
``.csv`` case into a :class:`~parkmind.scene.scene.Scene`.

The format is chosen from the file suffix (as commonroad-io's ``file_reader`` does), never by
sniffing the content. A spec that is not a path to an existing file and has no separator is
looked up as a built-in scene name. Every failure is a :class:`~parkmind.errors.ParkmindError`
whose message names the file and says what to do.

The readers (:mod:`~parkmind.io.scene_json`, :mod:`~parkmind.io.tpcap`) import only the file
helpers of :mod:`parkmind.io.files`, never this module, so the front door imports them without a
cycle (commonroad-io's common/reader split).
"""

from __future__ import annotations

import os
from pathlib import Path

from parkmind.errors import SceneFormatError, UnknownPresetError
from parkmind.io.files import read_json_object, read_text
from parkmind.io.scene_json import read_scene_json
from parkmind.io.tpcap import read_tpcap_csv
from parkmind.scene.scene import Scene

__all__ = ["SUFFIXES", "load_scene", "read_json_object", "read_text"]

#: file suffix (lower case) -> human name of the format; the dispatch is in :func:`load_scene`
SUFFIXES: dict[str, str] = {".json": "scene JSON", ".csv": "TPCAP case CSV"}

_HOW_TO = "pass a .json scene file, a TPCAP .csv case or a built-in scene name (`parkmind scenes list` shows them)"


def load_scene(spec: str | os.PathLike) -> Scene:
    """Load a scene from a built-in name, a ``.json`` scene file or a TPCAP ``.csv`` case.

    Resolution order: a spec ending in a known suffix (``.json``, ``.csv``, any case) is a file;
    any other existing path is rejected (directory or unknown suffix); a bare name (no path
    separator) is looked up with :func:`parkmind.scene.builtin.builtin_scene`.

    Raises :class:`SceneFormatError` for file problems (missing, directory, unreadable, unknown
    suffix, malformed content), :class:`UnknownPresetError` for a name that is neither a file nor a
    built-in scene (or an unknown vehicle preset inside a file) and :class:`CollisionError` when
    the start or goal footprint is not collision-free.
    """
    if not isinstance(spec, (str, os.PathLike)):
        raise SceneFormatError(f"scene spec must be a string or a path, got {type(spec).__name__}; {_HOW_TO}")
    text = os.fspath(spec)
    if not text.strip():
        raise SceneFormatError(f"empty scene spec; {_HOW_TO}")
    path = Path(text)
    suffix = path.suffix.lower()
    if suffix == ".json":
        return read_scene_json(path)
    if suffix == ".csv":
        return read_tpcap_csv(path)
    if path.is_dir():
        raise SceneFormatError(f"is a directory, not a scene; {_HOW_TO}", source=text)
    if path.exists():
        raise SceneFormatError(
            f"unknown scene file type {path.suffix or '(no suffix)'!r}; known: "
            + ", ".join(f"{s} ({name})" for s, name in SUFFIXES.items()),
            source=text,
        )
    if isinstance(spec, os.PathLike) or any(sep and sep in text for sep in (os.sep, os.altsep)):
        raise SceneFormatError(
            f"no such file; {_HOW_TO}" + ("" if suffix else " (scene files need a .json or .csv suffix)"),
            source=text,
        )
    from parkmind.scene.builtin import builtin_scene  # lazy: the suite is only needed for names

    try:
        return builtin_scene(text)
    except UnknownPresetError as exc:
        err = UnknownPresetError("built-in scene", text, exc.known)
        hint = "" if not suffix else f" (and {path.suffix!r} is not a scene file type: use .json or .csv)"
        err.args = (
            f"{text!r} is neither an existing file nor a built-in scene{hint}; known built-in scenes: "
            f"{', '.join(err.known) or '(none)'}. Run `parkmind scenes list` for the built-in names, "
            "or pass a path to a .json scene file or a TPCAP .csv case.",
        )
        raise err from None
