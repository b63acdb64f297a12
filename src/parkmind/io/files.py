"""File helpers shared by the readers: text and JSON-object files whose every problem becomes a
:class:`~parkmind.errors.SceneFormatError` naming the file and saying what to do.

The format readers (:mod:`parkmind.io.scene_json`, :mod:`parkmind.io.tpcap`) and other file
readers (knowledge bases) import these; the front door :mod:`parkmind.io.reader` imports the
readers (no import cycle).
"""

from __future__ import annotations

import os
from pathlib import Path

from parkmind import jsonio
from parkmind.errors import SceneFormatError


def read_json_object(path: str | os.PathLike, *, kind: str) -> dict:
    """Read a JSON file that must hold one object (result files, knowledge bases); every problem
    becomes a :class:`SceneFormatError` naming the file (line and column for syntax errors)."""
    text = read_text(path, kind=kind)
    try:
        data = jsonio.loads(text)
    except jsonio.JsonInputError as exc:
        detail = f"malformed JSON at line {exc.lineno}, column {exc.colno}: {exc.msg}" if exc.syntax else exc.detail
        raise SceneFormatError(detail, source=str(path)) from None
    if not isinstance(data, dict):
        raise SceneFormatError(f"a {kind} file must hold a JSON object", source=str(path))
    return data


def read_text(path: str | os.PathLike, *, kind: str) -> str:
    """Read a UTF-8 text file, turning every I/O problem into a :class:`SceneFormatError`
    that names the file (``kind`` says what the file should be, e.g. ``"scene JSON"``)."""
    p = Path(path)
    source = str(p)
    if not p.exists():
        raise SceneFormatError(
            f"no such file (looked in {p.resolve().parent}); check the path of the {kind} file",
            source=source,
        )
    if p.is_dir():
        raise SceneFormatError(f"is a directory; pass the {kind} file itself", source=source)
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise SceneFormatError(
            f"cannot read the file ({exc.strerror or exc}); check its permissions", source=source
        ) from None
    try:
        return data.decode("utf-8-sig")  # tolerate a byte-order mark written by some editors
    except UnicodeDecodeError as exc:
        raise SceneFormatError(
            f"is not UTF-8 text (undecodable byte at offset {exc.start}); is this really a {kind} file?",
            source=source,
        ) from None
