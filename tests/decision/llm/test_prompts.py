"""Versioned prompt templates: loading, sections, strict placeholders."""

from __future__ import annotations

import pytest

from parkmind.decision.llm import available_templates, load_template
from parkmind.decision.llm.prompts import parse_template
from parkmind.errors import ConfigError


def test_shipped_templates():
    assert {"decision.v1", "feedback.v1", "scene.v1"} <= set(available_templates())
    t = load_template("decision.v1")
    assert (t.name, t.version, len(t.sha256)) == ("decision", 1, 64)
    assert {"system", "user", "task", "knowledge", "history", "answer"} <= set(t.sections)
    assert {"system", "user", "feedback_text"} <= set(load_template("feedback.v1").sections)
    assert {"vehicle_bicycle", "vehicle_diffdrive", "geometry", "pose"} <= set(load_template("scene.v1").sections)


def test_render_is_strict():
    t = parse_template("x.v1", "<!-- header -->\n<!-- section: a -->\nhello $name, $$5\n\n<!-- section: b -->\nB\n")
    assert t.render("a", name="you") == "hello you, $5"
    assert t.render("b") == "B"
    with pytest.raises(KeyError, match=r"no value for placeholder \$name"):
        t.render("a")
    with pytest.raises(KeyError, match="no section 'c'"):
        t.render("c")


def test_bad_template_ids_and_files():
    with pytest.raises(ConfigError, match="look like 'decision.v1'"):
        load_template("../etc/passwd")
    with pytest.raises(ConfigError, match="unknown prompt template 'decision.v42'; available: decision.v1"):
        load_template("decision.v42")
    with pytest.raises(ConfigError, match="no '<!-- section"):
        parse_template("x.v1", "no sections")
    with pytest.raises(ConfigError, match="twice"):
        parse_template("x.v1", "<!-- section: a -->\n1\n<!-- section: a -->\n2\n")
