"""Feasibility certificates of the built-in suite (parkmind.bench.certify, `parkmind scenes certify`)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from parkmind.bench.certify import (
    CERTIFICATE_DIR,
    CERTIFICATE_FORMAT,
    Tier,
    certificate_grounded,
    certificate_trajectory,
    certify_scene,
    check_certificate,
    geometry_hash,
    load_certificate,
    write_certificate,
)
from parkmind.cli.main import app
from parkmind.scene.builtin import FAMILIES, builtin_names, builtin_scene
from parkmind.validation import validate

NAMES = builtin_names()
TIERS = {"ha-default", "ha-fine", "ha-finer", "ha-ocp-fine"}
MAX_TOTAL_BYTES = 2_000_000  # [B] all certificates of the suite together
MIN_DEFAULT_FAILURES = 4  # [-] scenes default Hybrid A* must fail: the suite stays hard (issue 7)


@pytest.fixture(scope="module")
def certificates() -> dict:
    return {name: load_certificate(name) for name in NAMES}


# -- the stored certificates (no planning) --------------------------------------------------------
@pytest.mark.parametrize("name", NAMES)
def test_builtin_scene_has_a_valid_certificate(name, certificates):
    scene, cert = builtin_scene(name), certificates[name]
    assert cert["format"] == CERTIFICATE_FORMAT and cert["scene"] == name and cert["family"] == scene.family
    assert cert["geometry_hash"] == geometry_hash(scene), "scene changed: run `parkmind scenes certify " + name + "`"
    assert cert["params"] == pytest.approx(dict(scene.params))
    traj, grounded = certificate_trajectory(cert, scene), certificate_grounded(cert, scene)
    report = validate(scene, traj, grounded)  # the common validator on the CURRENT scene
    assert report.ok, report.summary()
    assert cert["validation"]["ok"] and check_certificate(scene, cert).ok
    # provenance: the certifying tier is the last attempt, every earlier attempt failed
    assert cert["tier"] in TIERS and cert["attempts"][-1]["tier"] == cert["tier"]
    assert cert["attempts"][-1]["success"] and not any(a["success"] for a in cert["attempts"][:-1])
    assert cert["attempts"][0]["tier"] == "ha-default" and cert["attempts"][0]["budget_s"] == 60.0
    assert cert["planner"]["name"] == cert["attempts"][-1]["planner"] and cert["planner"]["settings"]
    assert cert["parkmind_version"] and cert["knots"] == len(traj)


def test_certificates_are_small_and_the_suite_stays_hard(certificates):
    total = sum(p.stat().st_size for p in CERTIFICATE_DIR.glob("*.json"))
    assert total < MAX_TOTAL_BYTES, total
    assert sorted(p.stem for p in CERTIFICATE_DIR.glob("*.json")) == NAMES  # no orphans
    failed = [n for n, c in certificates.items() if not c["attempts"][0]["success"]]
    assert MIN_DEFAULT_FAILURES <= len(failed) < 0.25 * len(NAMES), failed
    hard_families = {builtin_scene(n).family for n in failed}
    assert 2 <= len(hard_families) < len(FAMILIES), hard_families  # not every family made harder


def test_check_detects_a_changed_scene_and_a_tampered_trajectory(certificates):
    scene = builtin_scene("bay-reverse-01")
    cert = certificates["bay-reverse-01"]
    narrower = FAMILIES["bay-reverse"](**{**scene.params, "bay_width": 2.5}, name="bay-reverse-01")
    check = check_certificate(narrower, cert)
    assert not check.ok and any("geometry hash" in p for p in check.problems)
    tampered = json.loads(json.dumps(cert))
    tampered["trajectory"]["y"] = (np.asarray(tampered["trajectory"]["y"]) - 1.5).tolist()  # into the bay row
    check = check_certificate(scene, tampered)
    assert not check.ok and any("validator" in p for p in check.problems)
    assert not check_certificate(builtin_scene("angled-01"), cert).ok  # another scene's certificate


def test_missing_certificate_names_the_command(tmp_path):
    with pytest.raises(FileNotFoundError, match="parkmind scenes certify angled-01"):
        load_certificate("angled-01", tmp_path)


# -- certifying (plans; a second or two) -----------------------------------------------------------
def test_certify_climbs_the_ladder_and_the_certificate_validates(tmp_path):
    from parkmind.planning import make_planner
    from parkmind.search import HybridAStarOptions

    scene = builtin_scene("angled-01")
    ladder = [
        Tier("starved", "hybrid-astar", 5.0, lambda: make_planner("hybrid-astar", options=HybridAStarOptions(
            max_expansions=1, analytic_interval=1000))),
        Tier("ha-default", "hybrid-astar", 20.0, lambda: make_planner("hybrid-astar")),
    ]
    result = certify_scene(scene, ladder=ladder)
    assert result.success and result.tier == "ha-default"
    assert [a["tier"] for a in result.attempts] == ["starved", "ha-default"]
    assert not result.attempts[0]["success"] and result.default_solved
    cert = result.certificate
    assert cert["tier"] == "ha-default" and cert["geometry_hash"] == geometry_hash(scene)
    path = write_certificate(cert, tmp_path)
    again = load_certificate("angled-01", tmp_path)
    assert path.stat().st_size < 50_000 and again["trajectory"] == cert["trajectory"]
    assert check_certificate(scene, again).ok
    assert validate(scene, certificate_trajectory(again, scene), certificate_grounded(again, scene)).ok


def test_certify_reports_failure_without_a_certificate():
    from parkmind.planning import make_planner
    from parkmind.search import HybridAStarOptions

    ladder = [Tier("starved", "hybrid-astar", 5.0, lambda: make_planner("hybrid-astar", options=HybridAStarOptions(
        max_expansions=1, analytic_interval=1000)))]
    result = certify_scene(builtin_scene("dead-end-01"), ladder=ladder)
    assert not result.success and result.certificate is None and result.tier is None
    assert result.attempts[0]["status"] != "validated"


# -- CLI ------------------------------------------------------------------------------------------
def test_cli_certify_then_check(tmp_path):
    runner = CliRunner()
    res = runner.invoke(app, ["scenes", "certify", "angled-01", "--out", str(tmp_path)])
    assert res.exit_code == 0, res.output
    assert "angled-01" in res.output and "certified" in res.output and (tmp_path / "angled-01.json").is_file()
    res = runner.invoke(app, ["scenes", "certify", "angled-01", "--out", str(tmp_path)])  # kept, no planning
    assert res.exit_code == 0 and "valid" in res.output
    res = runner.invoke(app, ["scenes", "certify", "angled-01", "angled-02", "--check", "--out", str(tmp_path)])
    assert res.exit_code == 1 and "angled-02" in res.output and "missing" in res.output
    res = runner.invoke(app, ["scenes", "certify", "no-such-scene", "--out", str(tmp_path)])
    assert res.exit_code != 0 and "no-such-scene" in res.output
