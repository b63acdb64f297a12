"""Feasibility certificates of scenes: a validated reference trajectory per scene.

A scene that no planner of the project solves with generous settings is not a benchmark scene.
:func:`certify_scene` climbs a ladder of planners (:func:`certify_ladder`), cheapest first, and
stops at the first whose trajectory the common validator accepts:

=====================  ==============  ==========================================================
tier                   planner         settings
=====================  ==============  ==========================================================
``ha-default``         hybrid-astar    ``HybridAStarOptions()`` (0.3 m, 72 headings), 60 s: the bench baseline
``ha-fine``            hybrid-astar    0.15 m cells, 144 headings, 0.5 m primitives, 10^6 expansions
``ha-finer``           hybrid-astar    0.10 m cells, 180 headings, 0.3 m primitives, 7 steering angles
``ha-ocp-fine``        ha-ocp          the ``ha-fine`` search refined by the signed-speed OCP
=====================  ==============  ==========================================================

The generous tiers get ``budget`` seconds each (:data:`GENEROUS_BUDGET`). The certificate
(:func:`build_certificate`, one JSON file per scene, format :data:`CERTIFICATE_FORMAT`) holds the
scene name, family and params, :func:`geometry_hash` of the scene (so a changed scene invalidates
it), the certifying tier with the planner's full settings, every tier tried (the ``ha-default``
attempt says whether default Hybrid A* solves the scene), the reference trajectory in the WORLD
frame with floats rounded to ``digits`` decimals, the grounded segments it was validated against,
the validator's verdict on exactly the stored (rounded) trajectory, its metrics and the parkmind
version. :func:`check_certificate` re-validates a stored certificate on the current scene without
planning. The built-in suite's certificates live in :data:`CERTIFICATE_DIR`
(``parkmind scenes certify`` regenerates them; see docs/builtin-suite.md).

Planners are imported lazily: loading and checking certificates needs only the validator. The
module lives in ``bench`` (not in ``scene``, whose data it certifies) because it runs the
validator and the planners, which sit above ``scene`` in the layer order (docs/architecture.md).
"""

from __future__ import annotations

import hashlib
import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from parkmind.errors import SceneFormatError
from parkmind.plan.types import GroundedSegment
from parkmind.scene import builtin
from parkmind.scene.pose import Pose
from parkmind.scene.scene import Scene
from parkmind.trajectory import Trajectory
from parkmind.validation import ValidationReport, compute_metrics, validate

CERTIFICATE_FORMAT = "parkmind-certificate/1"
CERTIFICATE_DIR = Path(builtin.__file__).resolve().parent / "certificates"  # data of the built-in suite
ROBOT_CERTIFICATE_DIR = CERTIFICATE_DIR / "robot"  # the robot suite (differential drive)
DEFAULT_TIER_BUDGET = 60.0  # [s] budget of the ha-default tier (the bench's planning budget)
GENEROUS_BUDGET = 300.0  # [s] budget of every generous tier
TRAJECTORY_DIGITS = 6  # [-] decimals of the stored trajectory (1 um, 1 urad, 1 us): far below every validator tolerance
HASH_DIGITS = 6  # [-] decimals of the coordinates hashed by geometry_hash (1 um)
_FALLBACK_DIGITS = (9, 17)  # finer roundings tried when the rounded trajectory fails re-validation


# -- geometry hash ----------------------------------------------------------------------------------
def _r(value: float) -> float:
    return round(float(value), HASH_DIGITS) + 0.0  # + 0.0: no negative zero


def geometry_hash(scene: Scene) -> str:
    """sha256 (16 hex digits) of what the validator looks at: W, O, start, goal (world frame,
    rounded to 1 um / 1 urad) and every vehicle parameter. Names, params and descriptions are
    not hashed: two scenes with the same geometry share a certificate."""
    ox, oy = scene.origin

    def ring(poly) -> list:
        return [[_r(x + ox), _r(y + oy)] for x, y in list(poly.exterior.coords)[:-1]]

    def pose(p: Pose) -> list:
        w = scene.to_world(p)
        return [_r(w.x), _r(w.y), _r(w.theta)]

    vehicle = {k: (_r(v) if isinstance(v, float) else v) for k, v in scene.vehicle.to_dict().items()}
    doc = {"workspace": ring(scene.workspace), "obstacles": [ring(o) for o in scene.obstacles],
           "start": pose(scene.start), "goal": pose(scene.goal), "vehicle": vehicle}
    text = json.dumps(doc, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


# -- the ladder -------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Tier:
    """One rung: ``make()`` builds the planner; ``budget`` [s] is its planning budget."""

    label: str
    planner: str
    budget: float  # [s]
    make: Callable[[], Any] = field(repr=False, compare=False)


def fine_search_options():
    """``ha-fine`` search: 0.15 m cells, 144 headings (2.5 deg), 0.5 m primitives, 10^6 expansions."""
    from parkmind.search import HybridAStarOptions

    return HybridAStarOptions(xy_resolution=0.15, heading_bins=144, primitive_length=0.5, max_expansions=1_000_000)


def finer_search_options():
    """``ha-finer`` search: 0.10 m cells, 180 headings (2 deg), 0.3 m primitives, 7 steering angles."""
    from parkmind.search import HybridAStarOptions

    return HybridAStarOptions(xy_resolution=0.10, heading_bins=180, primitive_length=0.3, n_steer=7,
                              max_expansions=3_000_000)


def certify_ladder(budget: float = GENEROUS_BUDGET, vehicle=None) -> list[Tier]:
    """The tiers of the module docstring, cheapest first; generous tiers get ``budget`` [s].

    For a vehicle that turns in place (the robot suite) the ladder is the segment OCPs on the
    geometric decider's straight-move plans (``geometric-ocp``: SE-LLM-OCP with the embedded
    decider, never an LLM): the car's Hybrid A* tiers do not support it."""
    from parkmind.planning import make_planner
    from parkmind.planning.ha_ocp import HAOCPOptions

    if vehicle is not None and vehicle.turns_in_place:
        return [Tier("geometric-ocp", "se-llm-ocp", budget, lambda: make_planner("se-llm-ocp", decider="geometric"))]
    return [
        Tier("ha-default", "hybrid-astar", DEFAULT_TIER_BUDGET, lambda: make_planner("hybrid-astar")),
        Tier("ha-fine", "hybrid-astar", budget, lambda: make_planner("hybrid-astar", options=fine_search_options())),
        Tier("ha-finer", "hybrid-astar", budget,
             lambda: make_planner("hybrid-astar", options=finer_search_options())),
        Tier("ha-ocp-fine", "ha-ocp", budget,
             lambda: make_planner("ha-ocp", options=HAOCPOptions(search=fine_search_options(), search_share=0.7))),
    ]


# -- (de)serialisation ------------------------------------------------------------------------------
def _jsonable(value: Any) -> Any:
    """Planner settings as JSON (tuples -> lists, non-finite floats -> None, others -> str)."""
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if value is None or isinstance(value, (bool, int, str)):
        return value
    return str(value)


def trajectory_to_json(trajectory: Trajectory, origin, digits: int) -> dict:
    """World-frame columns of ``trajectory`` with floats rounded to ``digits`` decimals."""
    d = trajectory.to_dict(origin)
    out = {name: (np.round(np.asarray(d[name], dtype=float), digits) + 0.0).tolist() for name in trajectory.fields}
    out["segment"] = [int(s) for s in d["segment"]]
    if "kinematics" in d:
        out["kinematics"] = d["kinematics"]
    return out


def grounded_to_json(seg: GroundedSegment, origin, digits: int) -> dict:
    """Gamma_i as JSON (world frame), the anchor rounded like the trajectory."""
    return {
        "index": seg.index,
        "anchor": [round(seg.anchor.x + origin[0], digits), round(seg.anchor.y + origin[1], digits),
                   round(seg.anchor.theta, digits)],
        "mode": seg.mode, "rationale": seg.rationale, "rho": seg.rho, "radius": seg.radius,
        "heading_tol": seg.heading_tol, "w_pos": seg.w_pos, "w_theta": seg.w_theta, "is_final": seg.is_final,
    }


def grounded_from_json(data: dict, origin=(0.0, 0.0)) -> GroundedSegment:
    """Inverse of :func:`grounded_to_json` (world -> local with ``origin``)."""
    x, y, th = (float(v) for v in data["anchor"])
    return GroundedSegment(int(data["index"]), Pose(x - origin[0], y - origin[1], th), data["mode"],
                           str(data.get("rationale", "")), None if data.get("rho") is None else float(data["rho"]),
                           float(data["radius"]), float(data["heading_tol"]), float(data["w_pos"]),
                           float(data["w_theta"]), bool(data["is_final"]))


def certificate_trajectory(cert: dict, scene: Scene) -> Trajectory:
    """The stored reference trajectory in ``scene``'s local frame."""
    return Trajectory.from_dict(cert["trajectory"], scene.origin)


def certificate_grounded(cert: dict, scene: Scene) -> tuple[GroundedSegment, ...]:
    """The stored grounded segments in ``scene``'s local frame."""
    return tuple(grounded_from_json(g, scene.origin) for g in cert["grounded"])


def build_certificate(scene: Scene, result, tier: Tier, attempts: Sequence[dict], planner_settings: dict) -> dict:
    """Certificate dict of a validated ``result`` (a :class:`~parkmind.planning.PlannerResult`).

    The trajectory is rounded to :data:`TRAJECTORY_DIGITS` decimals and re-validated; if the
    rounding breaks validity (a tolerance of 1e-6 is involved), finer roundings are tried.
    Raises ``ValueError`` if the result is not a success or no rounding re-validates.
    """
    from parkmind import __version__

    if not result.success or result.trajectory is None:
        raise ValueError(f"{scene.name}: only a validated result can be a certificate, got status {result.status!r}")
    origin = scene.origin
    for digits in (TRAJECTORY_DIGITS, *_FALLBACK_DIGITS):
        traj = trajectory_to_json(result.trajectory, origin, digits)
        grounded = [grounded_to_json(g, origin, digits) for g in result.grounded]
        cert = {"trajectory": traj, "grounded": grounded}
        report = validate(scene, certificate_trajectory(cert, scene), certificate_grounded(cert, scene))
        if report.ok:
            break
    else:
        raise ValueError(f"{scene.name}: the stored trajectory does not re-validate at any rounding")
    metrics = compute_metrics(certificate_trajectory(cert, scene), scene).to_dict()
    return {
        "format": CERTIFICATE_FORMAT,
        "scene": scene.name,
        "family": scene.family,
        "params": {str(k): float(v) for k, v in scene.params.items()},
        "geometry_hash": geometry_hash(scene),
        "parkmind_version": __version__,
        "tier": tier.label,
        "planner": {"name": tier.planner, "budget_s": tier.budget, "settings": _jsonable(planner_settings)},
        "attempts": list(attempts),
        "digits": digits,
        "knots": len(traj["t"]),
        "metrics": _jsonable(metrics),
        "validation": report.to_dict(origin),
        "grounded": grounded,
        "trajectory": traj,
    }


def dumps_certificate(cert: dict) -> str:
    """Compact, line-per-key JSON text (arrays on one line each; about 25 kB per scene)."""
    lines = []
    for key, value in cert.items():
        if key == "trajectory":
            inner = ",\n".join(f"  {json.dumps(k)}: {json.dumps(v, separators=(',', ':'))}" for k, v in value.items())
            lines.append(f'"trajectory": {{\n{inner}\n}}')
        else:
            lines.append(f"{json.dumps(key)}: {json.dumps(value, separators=(',', ':'), allow_nan=False)}")
    return "{\n" + ",\n".join(lines) + "\n}\n"


def certificate_path(name: str, directory: str | Path | None = None) -> Path:
    """``<directory>/<name>.json`` (default :data:`CERTIFICATE_DIR`; the robot suite's scenes:
    :data:`ROBOT_CERTIFICATE_DIR`)."""
    if directory is None:
        from parkmind.scene.builtin import ROBOT_INSTANCES

        directory = ROBOT_CERTIFICATE_DIR if name in ROBOT_INSTANCES else CERTIFICATE_DIR
    return Path(directory) / f"{name}.json"


def write_certificate(cert: dict, directory: str | Path | None = None) -> Path:
    """Write ``cert`` as ``<directory>/<scene>.json`` (directory created) and return the path."""
    path = certificate_path(cert["scene"], directory)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(dumps_certificate(cert), encoding="utf-8")
    return path


def load_certificate(name: str, directory: str | Path | None = None) -> dict:
    """The certificate of scene ``name``; raises :class:`FileNotFoundError` (with the command that
    makes it) or :class:`SceneFormatError` (not a certificate)."""
    path = certificate_path(name, directory)
    if not path.is_file():
        raise FileNotFoundError(f"no certificate for scene {name!r} at {path}; make it with "
                                f"`parkmind scenes certify {name}`")
    try:
        cert = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise SceneFormatError(f"is not valid JSON: {exc}", source=str(path)) from None
    if not isinstance(cert, dict) or cert.get("format") != CERTIFICATE_FORMAT:
        raise SceneFormatError(f"is not a certificate (format must be {CERTIFICATE_FORMAT!r})", source=str(path))
    return cert


# -- checking -------------------------------------------------------------------------------------
@dataclass(frozen=True)
class CertificateCheck:
    """``ok`` iff the certificate is for this scene, its geometry hash matches and its stored
    trajectory passes the common validator on the current scene; ``problems`` say what is wrong."""

    ok: bool
    problems: tuple[str, ...]
    report: ValidationReport | None = None


def check_certificate(scene: Scene, cert: dict) -> CertificateCheck:
    """Re-check ``cert`` against the current ``scene`` (no planning)."""
    problems = []
    if cert.get("scene") != scene.name:
        problems.append(f"certificate is for scene {cert.get('scene')!r}, not {scene.name!r}")
    current = geometry_hash(scene)
    if cert.get("geometry_hash") != current:
        problems.append(f"geometry hash {cert.get('geometry_hash')} != current {current}: the scene changed; "
                        f"recertify with `parkmind scenes certify {scene.name}`")
    report = validate(scene, certificate_trajectory(cert, scene), certificate_grounded(cert, scene))
    if not report.ok:
        problems.append(f"stored trajectory fails the validator: {report.summary()}")
    return CertificateCheck(not problems, tuple(problems), report)


# -- certifying -----------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class CertifyResult:
    """Outcome of :func:`certify_scene`: ``certificate`` is None when no tier validated.
    ``attempts`` are JSON-ready dicts (tier, planner, budget_s, success, status, message, time_s,
    gear_changes)."""

    scene: str
    success: bool
    tier: str | None
    attempts: tuple[dict, ...]
    certificate: dict | None

    @property
    def default_solved(self) -> bool | None:
        """Whether the ``ha-default`` tier (if tried) validated."""
        for a in self.attempts:
            if a["tier"] == "ha-default":
                return bool(a["success"])
        return None


def certify_scene(scene: Scene, *, budget: float = GENEROUS_BUDGET, ladder: Sequence[Tier] | None = None,
                  progress: Callable[[str], None] | None = None) -> CertifyResult:
    """Try each tier of ``ladder`` (default :func:`certify_ladder` with ``budget``) until one
    validates; return its certificate. ``progress`` receives one line per attempt."""
    tiers = list(ladder) if ladder is not None else certify_ladder(budget, scene.vehicle)
    attempts: list[dict] = []
    for tier in tiers:
        planner = tier.make()
        if not planner.supports(scene.vehicle):  # e.g. the car's Hybrid A* tiers on a robot scene
            continue
        t0 = time.perf_counter()
        res = planner.plan(scene, budget=tier.budget)
        elapsed = time.perf_counter() - t0
        attempt = {"tier": tier.label, "planner": tier.planner, "budget_s": tier.budget, "success": bool(res.success),
                   "status": res.status, "message": res.message[:300], "time_s": round(elapsed, 2),
                   "gear_changes": res.diagnostics.get("gear_changes")}
        cert = None
        if res.success:
            try:
                cert = build_certificate(scene, res, tier, attempts + [attempt], planner.describe())
            except ValueError as exc:
                attempt.update(success=False, status="rounding_failed", message=str(exc))
        if progress is not None:
            progress(f"{scene.name}: {tier.label} {attempt['status']} in {elapsed:.1f} s")
        if cert is not None:
            cert["attempts"] = attempts + [attempt]
            return CertifyResult(scene.name, True, tier.label, tuple(attempts + [attempt]), cert)
        attempts.append(attempt)
    return CertifyResult(scene.name, False, None, tuple(attempts), None)


__all__ = [
    "CERTIFICATE_DIR", "CERTIFICATE_FORMAT", "GENEROUS_BUDGET", "CertificateCheck", "CertifyResult", "Tier",
    "build_certificate", "certificate_grounded", "certificate_path", "certificate_trajectory", "certify_ladder",
    "certify_scene", "check_certificate", "dumps_certificate", "fine_search_options", "finer_search_options",
    "geometry_hash", "grounded_from_json", "grounded_to_json", "load_certificate", "trajectory_to_json",
    "write_certificate",
]
