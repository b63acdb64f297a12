"""Deciders by name: ``make_decider(name, options)``, like :mod:`parkmind.planning.registry` for
planners.

===============  ==============================================  =================================
``geometric``    ``parkmind.decision.geometric:GeometricDecider``  embedded, deterministic (default)
``openai``       ``parkmind.decision.llm:OpenAIDecider``          any OpenAI-compatible server
``replay``       ``parkmind.decision.llm:ReplayDecider``          a recorded transcript
===============  ==============================================  =================================

A name with a colon is a plugin: ``"module:attribute"``, a :class:`~parkmind.decision.base.Decider`
subclass (built with its :meth:`~parkmind.decision.base.Decider.from_options`) or a callable that
takes no arguments and returns a Decider. Built-in classes are imported on first use, so the
geometric path never loads the ``openai`` package. Every decider builds itself from
:class:`~parkmind.decision.base.DeciderOptions` and reports its identity
(:meth:`~parkmind.decision.base.Decider.identity`); nothing outside a decider's module branches
on its name.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from parkmind.decision.base import Decider, DeciderOptions
from parkmind.errors import ConfigError
from parkmind.plugins import is_plugin_spec, load_object

_CLASSES: dict[str, str] = {
    "geometric": "parkmind.decision.geometric:GeometricDecider",
    "openai": "parkmind.decision.llm:OpenAIDecider",
    "replay": "parkmind.decision.llm:ReplayDecider",
}
DECIDERS: tuple[str, ...] = tuple(_CLASSES)
DEFAULT_DECIDER = "geometric"


def decider_factory(name: str) -> Any:
    """The class (or, for a plugin, the callable) behind ``name``: a key of :data:`DECIDERS` or
    ``"module:attribute"``; ConfigError for anything else."""
    if is_plugin_spec(name):
        obj = load_object(name, "decider")
        if isinstance(obj, type) and not issubclass(obj, Decider):
            raise ConfigError(f"decider {name!r} is the class {obj.__name__}, not a parkmind Decider subclass")
        if not callable(obj):
            raise ConfigError(f"decider {name!r} is not callable; give a Decider subclass or a callable returning one")
        return obj
    spec = _CLASSES.get(name) if isinstance(name, str) else None
    if spec is None:
        raise ConfigError(f"unknown decider {name!r}; choose one of {', '.join(DECIDERS)} (or 'module:Class' of your own)")
    return load_object(spec, "decider")


def _is_class(factory: Any) -> bool:
    return isinstance(factory, type) and issubclass(factory, Decider)


def check_decider(name: str, options: DeciderOptions = DeciderOptions()) -> None:
    """ConfigError when ``name`` is unknown or cannot be built from ``options`` (nothing built)."""
    factory = decider_factory(name)
    if _is_class(factory):
        factory.check_options(options)


def decider_identity(name: str, options: DeciderOptions = DeciderOptions()) -> dict:
    """The identity of decider ``name`` built from ``options`` (benchmark run keys)."""
    factory = decider_factory(name)
    return factory.identity(name, options) if _is_class(factory) else {"name": name}


def decider_deterministic(name: str) -> bool:
    """The ``deterministic`` flag of decider ``name`` (True when it does not say)."""
    return bool(getattr(decider_factory(name), "deterministic", True))


def decider_flag(name: str, flag: str) -> bool:
    """A capability flag of decider ``name`` (``records_transcript``, ``replays_transcript``);
    False when the decider does not declare it."""
    return bool(getattr(decider_factory(name), flag, False))


def make_decider(
    name: str = DEFAULT_DECIDER,
    options: DeciderOptions | None = None,
    *,
    base_url: str | None = None,
    model: str | None = None,
    image: bool = True,
    record: str | Path | None = None,
    transcript: str | Path | None = None,
    timeout: float | None = None,
    retries: int | None = None,
) -> Decider:
    """Build decider ``name`` from ``options`` (or from the keyword arguments, the fields of
    :class:`DeciderOptions`): ``record`` is where a decider that writes a transcript (``openai``)
    writes it, ``transcript`` what ``replay`` reads; ``timeout`` [s] per LLM request and ``retries``
    of a server fault (``openai``; its defaults when None; both are also cut to the planning
    deadline). The API key comes from the environment only."""
    if options is None:
        options = DeciderOptions(base_url=base_url, model=model, image=image, record=record, transcript=transcript,
                                 timeout=timeout, retries=retries)
    factory = decider_factory(name)
    decider = factory.from_options(options) if _is_class(factory) else factory()
    if not isinstance(decider, Decider):
        raise ConfigError(f"decider {name!r} returned {type(decider).__name__}, not a parkmind Decider")
    return decider
