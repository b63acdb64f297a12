"""Objects named ``"module:attribute"``: how a registry finds a built-in implementation lazily
and a plugin of your own (``--planners mypkg.planners:make``, ``--decider mypkg.deciders:Mine``).

``attribute`` may be dotted (``module:Class.factory``). The module must be importable where the
object is used (for the bench: in its worker processes).
"""

from __future__ import annotations

import importlib
from typing import Any

from parkmind.errors import ConfigError


def is_plugin_spec(spec: str) -> bool:
    """True for ``"module:attribute"`` (a name without a colon is a registry name)."""
    return isinstance(spec, str) and ":" in spec


def load_object(spec: str, kind: str) -> Any:
    """The object ``spec`` = ``"module:attribute"`` names; ConfigError (saying which ``kind`` of
    plugin, e.g. ``planner``) when the module or attribute is missing."""
    module_name, _, attr = spec.partition(":")
    if not module_name or not attr:
        raise ConfigError(f"{kind} {spec!r}: a plugin is named 'module:attribute', e.g. 'mypkg.mine:Thing'")
    try:
        obj = importlib.import_module(module_name)
        for part in attr.split("."):
            obj = getattr(obj, part)
    except (ImportError, AttributeError) as exc:
        raise ConfigError(f"{kind} {spec!r}: cannot import it ({exc}); give a built-in {kind} name or "
                          "'module:attribute' importable here (for the bench: in the worker processes)") from None
    return obj
