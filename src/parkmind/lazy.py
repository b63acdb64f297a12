"""PEP 562 lazy exports for package ``__init__`` files.

A package lists ``{module: (name, ...)}``; ``from parkmind.ocp import solve_segment`` then imports
:mod:`parkmind.ocp.segment` only when ``solve_segment`` is first asked for, so ``import parkmind``,
``parkmind --help`` and commands that do not need CasADi, shapely or matplotlib do not pay for
importing them (docs/performance.md, start-up).
"""

from __future__ import annotations

import importlib
import sys
from typing import Any, Callable, Mapping, Sequence


def lazy_exports(
    package: str, exports: Mapping[str, Sequence[str]]
) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """The module-level ``__getattr__`` and ``__dir__`` of ``package`` for the names in ``exports``
    (module path -> names it defines). A resolved name is stored on the package, so the lookup
    runs once per name."""
    where = {name: module for module, names in exports.items() for name in names}

    def __getattr__(name: str) -> Any:
        module = where.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(module), name)
        setattr(sys.modules[package], name, value)
        return value

    def __dir__() -> list[str]:
        return sorted(set(vars(sys.modules[package])) | set(where))

    return __getattr__, __dir__
