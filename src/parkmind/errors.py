"""Domain exceptions, all in one module (python-control style).

Every exception subclasses :class:`ParkmindError` and a matching built-in, so callers can catch
either. Messages say what is wrong, where (file, field, index) and, where it helps, what to do.
The CLI turns any :class:`ParkmindError` into one readable line and exit code 2, the web server
into the same line in a 4xx answer (:func:`error_text` makes the line).
"""

from __future__ import annotations


def error_text(exc: BaseException) -> str:
    """The one-line message shown for ``exc``: newlines folded into '; ', an OSError as
    ``<file>: <reason>``."""
    if isinstance(exc, OSError) and exc.strerror:
        target = exc.filename if exc.filename is not None else ""
        text = f"{target}: {exc.strerror}" if target else exc.strerror
        if exc.filename2 is not None:
            text += f" (-> {exc.filename2})"
    else:
        text = str(exc).strip() or type(exc).__name__
    from parkmind.redact import redact_text  # errors.py is imported by everything: keep it light

    return redact_text("; ".join(part.strip() for part in text.splitlines() if part.strip()))


class ParkmindError(Exception):
    """Base class of every error parkmind raises on purpose."""


class SceneFormatError(ParkmindError, ValueError):
    """A scene (or plan) file or object is malformed: bad syntax, missing field, bad number,
    degenerate or self-intersecting polygon."""

    def __init__(self, message: str, *, source: str | None = None, field: str | None = None):
        self.source = source
        self.field = field
        self.detail = message
        where = ", ".join(p for p in (source, f"field {field!r}" if field else None) if p)
        super().__init__(f"{where}: {message}" if where else message)


class UnknownPresetError(ParkmindError, KeyError):
    """A vehicle preset or built-in scene name is not known."""

    def __init__(self, kind: str, name: str, known: list[str]):
        self.kind = kind
        self.name = name
        self.known = sorted(known)
        super().__init__(f"unknown {kind} {name!r}; known: {', '.join(self.known)}")

    def __str__(self) -> str:  # KeyError would quote the whole message
        return str(self.args[0])


class CollisionError(ParkmindError, ValueError):
    """A pose that must be collision-free (start, goal, plan anchor) is in collision or outside
    the workspace."""


class SolverError(ParkmindError, RuntimeError):
    """A numerical back end could not be set up (not: did not converge, which is a status)."""


class PlanFormatError(ParkmindError, ValueError):
    """A maneuver plan is malformed or inconsistent with its scene."""


class ConfigError(ParkmindError, TypeError):
    """An options/parameters object got an unknown key or a value of the wrong type."""


class KnowledgeFormatError(SceneFormatError):
    """A knowledge base, entry, predicate or knowledge delta is malformed (file, field and what
    to change in the message, like :class:`SceneFormatError`)."""


class BudgetExhausted(ParkmindError, TimeoutError):
    """The planning deadline passed inside a layer that cannot return a partial result
    (:mod:`parkmind.deadline`); planners turn it into the status ``budget_exhausted``."""
class PictureSizeError(ParkmindError, ValueError):
    """A picture (size, pixel count, frame count) is beyond the limits of :mod:`parkmind.viz.limits`."""


class UnsupportedPlatformError(ParkmindError, ValueError):
    """A planner, controller or OCP does not support the vehicle's kinematic model (or the model
    name is unknown): the message names the platform and what is needed instead."""
