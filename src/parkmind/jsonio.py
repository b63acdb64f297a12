"""Strict JSON for every reader: one parser with the same rules for every file and reply.

:func:`loads` is ``json.loads`` plus four rules that the standard parser does not enforce:

* **no duplicate keys** in an object (the last one would silently win);
* **no NaN / Infinity** constants and no number that overflows a float (``1e400``): JSON has no
  such values, and they crash the geometry later;
* **nesting depth** at most :data:`MAX_DEPTH`, checked *before* parsing by scanning the
  brackets outside strings (the recursive parser would raise ``RecursionError`` on a document
  nested 100 000 deep);
* **size** at most :data:`MAX_BYTES` characters (callers may pass a smaller limit).

Every violation raises :class:`JsonInputError` (a :class:`~parkmind.errors.ParkmindError`) with a
one-line message; the readers re-raise it as their own format error naming the file. Used by
the scene, plan, result, transcript, knowledge-base, delta and bench/evolve record readers, the
LLM reply parser and the web API.
"""

from __future__ import annotations

import json
import math
import re
from typing import Any

import numpy as np

from parkmind.errors import ParkmindError

MAX_DEPTH = 64  # [-] deepest nesting of arrays/objects accepted (scenes need 4, results about 8)
MAX_BYTES = 256 * 2**20  # [characters] largest JSON text accepted (a 1e6-knot result is ~150 MB)


class JsonInputError(ParkmindError, ValueError):
    """JSON text that breaks one of the rules of :mod:`parkmind.jsonio` (``detail`` is the message).
    For a syntax error ``msg``, ``lineno`` and ``colno`` are those of ``json.JSONDecodeError``
    (readers word it their way), else they are None."""

    def __init__(self, detail: str, msg: str | None = None, lineno: int | None = None, colno: int | None = None):
        self.detail, self.msg, self.lineno, self.colno = detail, msg, lineno, colno
        super().__init__(detail)

    @property
    def syntax(self) -> bool:
        return self.msg is not None


class _Reject(Exception):
    pass


def _pairs(pairs: list[tuple[str, Any]]) -> dict:
    out: dict = {}
    for key, value in pairs:
        if key in out:
            raise _Reject(f"duplicate key {key!r} in a JSON object; keep only one")
        out[key] = value
    return out


def _constant(name: str):
    raise _Reject(f"{name} is not a JSON number; use a finite number (or null where allowed)")


def _float(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise _Reject(f"number {text[:40]} is out of range (larger than 1.8e308)")
    return value


_KEEP = b'[]{}"\\'  # the only bytes the depth scan needs
_DROP = bytes(c for c in range(256) if c not in _KEEP)
_BYTE_STRING = re.compile(rb'"(?:[^"\\]|\\.)*"', re.DOTALL)
_BIG_NUMBER = re.compile(rb"[eE]\+?0*(?:[1-9]\d{3,}|309|3[1-9]\d|[4-9]\d\d)|\d{309,}")


def nesting_depth(text: str) -> int:
    """The deepest nesting of ``[``/``{`` outside JSON strings (for text that may be malformed)."""
    raw = text.encode("utf-8", "surrogatepass").translate(None, _DROP)  # brackets, quotes, backslashes
    if raw.count(b"[") + raw.count(b"{") <= 1:
        return raw.count(b"[") + raw.count(b"{")
    if b'"' in raw:
        raw = _BYTE_STRING.sub(b"", raw)
    codes = np.frombuffer(raw, dtype=np.uint8)
    step = np.zeros(codes.shape, dtype=np.int64)
    step[(codes == ord("[")) | (codes == ord("{"))] = 1
    step[(codes == ord("]")) | (codes == ord("}"))] = -1
    return int(np.cumsum(step).max(initial=0))


def loads(text: str | bytes, *, max_depth: int = MAX_DEPTH, max_bytes: int = MAX_BYTES,
          nonfinite: bool = False) -> Any:
    """Parse strict JSON (see the module docstring); :class:`JsonInputError` on any problem,
    syntax errors included (with line and column). ``nonfinite=True`` lets NaN, Infinity and
    overflowing numbers through as floats, for a reader that rejects them itself naming the field
    (the scene reader)."""
    if isinstance(text, (bytes, bytearray)):
        try:
            text = bytes(text).decode("utf-8-sig")
        except UnicodeDecodeError as exc:
            raise JsonInputError(f"not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    if not isinstance(text, str):
        raise JsonInputError(f"expected JSON text, got {type(text).__name__}")
    if len(text) > max_bytes:
        raise JsonInputError(f"JSON text of {len(text)} characters is larger than the limit of {max_bytes}")
    depth = nesting_depth(text)
    if depth > max_depth:
        raise JsonInputError(f"JSON nested {depth} levels deep; at most {max_depth} levels are accepted")
    # numbers that overflow to inf are rare: only then is every float checked by a callback
    big = not nonfinite and _BIG_NUMBER.search(text.encode("utf-8", "surrogatepass")) is not None
    try:
        return json.loads(text, object_pairs_hook=_pairs, parse_constant=None if nonfinite else _constant,
                          parse_float=_float if big else None)
    except json.JSONDecodeError as exc:
        raise JsonInputError(f"invalid JSON at line {exc.lineno}, column {exc.colno}: {exc.msg}", exc.msg, exc.lineno,
                             exc.colno) from None
    except _Reject as exc:
        raise JsonInputError(str(exc)) from None
    except (RecursionError, MemoryError) as exc:  # a depth the scan could not see (should not happen)
        raise JsonInputError(f"JSON too complex to read ({type(exc).__name__})") from None
    except ValueError as exc:  # e.g. an integer with too many digits for int()
        raise JsonInputError(f"unreadable JSON number ({exc})") from None
