"""Applicability predicates of knowledge entries: conditions on :mod:`.features`.

A predicate names one feature of :data:`~parkmind.knowledge.features.FEATURES` and either a set
of allowed values (kinds, sides, booleans, integers) or a closed numeric range ``[min, max]``
(either end may be open). In files::

    {"feature": "goal_kind", "in": ["parallel_slot"]}
    {"feature": "corridor_width", "min": 4.0, "max": 5.5}
    {"feature": "goal_enclosed_three_sides", "in": [true]}

Predicates are checked when they are read (unknown features, a range on a kind, a value that
is not a choice of the feature, ``min > max``), so an entry that reaches retrieval can always be
evaluated.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from parkmind.errors import KnowledgeFormatError
from parkmind.knowledge.features import FEATURES, SceneFeatures


@dataclass(frozen=True)
class Predicate:
    """One condition on a scene feature: ``values`` (membership) or ``low``/``high`` (range)."""

    feature: str
    values: tuple[Any, ...] = ()
    low: float | None = None
    high: float | None = None

    def __post_init__(self) -> None:
        spec = FEATURES.get(self.feature)
        if spec is None:
            raise KnowledgeFormatError(f"unknown feature {self.feature!r}; features are {', '.join(FEATURES)}")
        ranged = self.low is not None or self.high is not None
        if self.values and ranged:
            raise KnowledgeFormatError(f"predicate on {self.feature}: give either 'in' or 'min'/'max', not both")
        if not self.values and not ranged:
            raise KnowledgeFormatError(f"predicate on {self.feature}: needs 'in' or 'min'/'max'")
        if ranged:
            if not spec.numeric:
                raise KnowledgeFormatError(f"predicate on {self.feature}: a {spec.type} feature takes 'in', not a range")
            for end in (self.low, self.high):
                if end is not None and (isinstance(end, bool) or not isinstance(end, (int, float))
                                        or not math.isfinite(end)):
                    raise KnowledgeFormatError(f"predicate on {self.feature}: range ends must be finite numbers, "
                                               f"got {end!r}")
            if self.low is not None and self.high is not None and self.low > self.high:
                raise KnowledgeFormatError(f"predicate on {self.feature}: min {self.low} > max {self.high}")
            object.__setattr__(self, "low", None if self.low is None else float(self.low))
            object.__setattr__(self, "high", None if self.high is None else float(self.high))
        for value in self.values:
            if not _fits(spec.type, spec.choices, value):
                allowed = ", ".join(spec.choices) if spec.choices else spec.type
                raise KnowledgeFormatError(f"predicate on {self.feature}: {value!r} is not a value of this feature "
                                           f"({allowed})")
        object.__setattr__(self, "values", tuple(self.values))

    def holds(self, features: SceneFeatures) -> bool:
        value = features.value(self.feature)
        if self.values:
            return value in self.values
        return (self.low is None or value >= self.low) and (self.high is None or value <= self.high)

    def describe(self, features: SceneFeatures | None = None) -> str:
        """In words, e.g. ``4 <= corridor_width <= 5.5 m`` (with the scene's value if given)."""
        spec = FEATURES[self.feature]
        unit = f" {spec.unit}" if spec.unit not in ("", "-") else ""
        if self.values:
            text = f"{self.feature} in {{{', '.join(_fmt(v) for v in self.values)}}}"
        elif self.low is not None and self.high is not None:
            text = f"{_fmt(self.low)} <= {self.feature} <= {_fmt(self.high)}{unit}"
        elif self.low is not None:
            text = f"{self.feature} >= {_fmt(self.low)}{unit}"
        else:
            text = f"{self.feature} <= {_fmt(self.high)}{unit}"
        if features is not None:
            text += f" (scene: {_fmt(features.value(self.feature))}{unit})"
        return text

    def to_dict(self) -> dict:
        if self.values:
            return {"feature": self.feature, "in": list(self.values)}
        d: dict[str, Any] = {"feature": self.feature}
        if self.low is not None:
            d["min"] = self.low
        if self.high is not None:
            d["max"] = self.high
        return d

    @classmethod
    def from_dict(cls, data: Any) -> "Predicate":
        if not isinstance(data, dict):
            raise KnowledgeFormatError(f"a predicate must be an object like {{'feature': ..., 'in': [...]}}, got {data!r}")
        unknown = sorted(set(data) - {"feature", "in", "min", "max"})
        if unknown:
            raise KnowledgeFormatError(f"unknown predicate key(s) {unknown}; use 'feature' with 'in' or 'min'/'max'")
        if "feature" not in data:
            raise KnowledgeFormatError("a predicate needs a 'feature'")
        values = data.get("in", ())
        if not isinstance(values, (list, tuple)):
            raise KnowledgeFormatError(f"predicate on {data['feature']}: 'in' must be a list, got {values!r}")
        return cls(str(data["feature"]), tuple(values), data.get("min"), data.get("max"))


def _fits(kind: str, choices: tuple[str, ...], value: Any) -> bool:
    if choices:
        return isinstance(value, str) and value in choices
    if kind == "bool":
        return isinstance(value, bool)
    if kind == "int":
        return isinstance(value, int) and not isinstance(value, bool)
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _fmt(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)
