"""Versioned prompt templates, shipped as package data in ``templates/NAME.vN.md``.

Format of a template file (Markdown, UTF-8)::

    <!-- free-text header: what the template is for (ignored) -->
    <!-- section: system -->
    You are ...
    <!-- section: user -->
    Park the $vehicle_name from ...

Each ``<!-- section: NAME -->`` line starts a section that runs to the next marker; a section's
text is stripped of leading and trailing blank lines. Placeholders are :class:`string.Template`
names (``$name`` or ``${name}``; ``$$`` is a literal dollar sign). Rendering a section with a
missing placeholder value raises :class:`KeyError` (a bug in the caller, never silently empty).

A template is identified by ``NAME.vN`` (e.g. ``decision.v1``); :attr:`PromptTemplate.sha256`
(of the file bytes) is recorded with every transcript so that an edited file is noticed. Rule:
never edit a released version in place -- copy it to ``NAME.v(N+1).md``.
"""

from __future__ import annotations

import hashlib
import re
import string
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources

from parkmind.errors import ConfigError

TEMPLATE_PACKAGE = "parkmind.decision.llm"
TEMPLATE_DIR = "templates"
_SECTION = re.compile(r"^<!--\s*section:\s*([A-Za-z0-9_]+)\s*-->\s*$", re.MULTILINE)
_TEMPLATE_ID = re.compile(r"^[a-z][a-z0-9_-]*\.v[0-9]+$")


@dataclass(frozen=True)
class PromptTemplate:
    """One parsed template file: named sections of :class:`string.Template` text."""

    template_id: str  # "decision.v1"
    sections: dict[str, str]
    sha256: str

    @property
    def name(self) -> str:
        return self.template_id.rsplit(".v", 1)[0]

    @property
    def version(self) -> int:
        return int(self.template_id.rsplit(".v", 1)[1])

    def render(self, section: str, **values: object) -> str:
        """Substitute ``values`` into ``section``; every placeholder must be given."""
        try:
            text = self.sections[section]
        except KeyError:
            raise KeyError(f"template {self.template_id} has no section {section!r}; "
                           f"sections: {sorted(self.sections)}") from None
        try:
            return string.Template(text).substitute({k: str(v) for k, v in values.items()})
        except KeyError as exc:
            raise KeyError(f"template {self.template_id}, section {section!r}: no value for "
                           f"placeholder ${exc.args[0]}") from None

    def describe(self) -> dict:
        return {"id": self.template_id, "sha256": self.sha256}


def parse_template(template_id: str, text: str) -> PromptTemplate:
    """Split template text into its sections (see module docstring)."""
    marks = list(_SECTION.finditer(text))
    if not marks:
        raise ConfigError(f"prompt template {template_id} has no '<!-- section: NAME -->' markers")
    sections: dict[str, str] = {}
    for k, m in enumerate(marks):
        end = marks[k + 1].start() if k + 1 < len(marks) else len(text)
        name = m.group(1)
        if name in sections:
            raise ConfigError(f"prompt template {template_id} defines section {name!r} twice")
        sections[name] = text[m.end():end].strip("\n").rstrip()
    digest = hashlib.sha256(text.encode("utf-8")).hexdigest()
    return PromptTemplate(template_id=template_id, sections=sections, sha256=digest)


def available_templates() -> list[str]:
    """Ids of the templates shipped with the package, e.g. ``['decision.v1', 'feedback.v1']``."""
    folder = resources.files(TEMPLATE_PACKAGE).joinpath(TEMPLATE_DIR)
    return sorted(p.name[: -len(".md")] for p in folder.iterdir() if p.name.endswith(".md"))


@lru_cache(maxsize=None)
def load_template(template_id: str) -> PromptTemplate:
    """Load ``templates/<template_id>.md`` from the package (cached)."""
    if not isinstance(template_id, str) or not _TEMPLATE_ID.match(template_id):
        raise ConfigError(f"prompt template id must look like 'decision.v1', got {template_id!r}")
    path = resources.files(TEMPLATE_PACKAGE).joinpath(TEMPLATE_DIR, f"{template_id}.md")
    if not path.is_file():
        raise ConfigError(f"unknown prompt template {template_id!r}; available: {', '.join(available_templates())}")
    return parse_template(template_id, path.read_text(encoding="utf-8"))
