"""Structured scene features computed from the geometry alone (no family label).

Knowledge retrieval (:mod:`parkmind.knowledge.retrieval`) matches entries against these
features, so an entry learnt on one scene applies to any scene file of the same kind — a
TPCAP case, a user's own parking lot — whatever its ``family`` says.

Around a pose's footprint (the oriented rectangle of :func:`parkmind.geometry.footprint`), the
**free distance** of each side (front, rear, left, right; in the vehicle frame at that pose) is
the exact distance from that side to the nearest obstacle or workspace boundary inside the strip
swept by moving the side outwards (the strip is as wide as the side), capped at
:data:`SIDE_CAP`. A side is **tight** when its free distance is below :data:`TIGHT_FRACTION`
times the vehicle length. The tight sides classify the pose's surroundings into a *kind*:

==================  =======================================================================
kind                tight sides
==================  =======================================================================
``garage``          left, right and one end, with left and right bounded by the workspace
                    boundary (walls, not parked cars), or all four sides tight
``perpendicular_bay``  left, right and one end; the corridor in front of the open end runs
                    at >= :data:`ANGLED_BELOW` to the heading
``angled_slot``     as a bay, but the corridor runs at less than :data:`ANGLED_BELOW`
``parallel_slot``   front, rear and one side
``corridor``        left and right only (a lane)
``open``            anything else (at most one tight side, or two adjacent ones)
==================  =======================================================================

The **entry side** of a bay, slot or garage is its open side (for ``corridor`` and ``open`` the
side with the most room), and the **corridor width** is the free distance beyond it. The
**corridor angle** is the angle between the vehicle axis and the longest free line through the
point half the corridor width in front of the entry side (90 deg: a perpendicular aisle,
0 deg: a street along the car).

All lengths in metres, angles in degrees (features are for people and predicates; the rest of
parkmind uses radians), counts as integers. :data:`FEATURES` documents every feature.
"""

from __future__ import annotations

import math
import weakref
from dataclasses import asdict, dataclass, fields

import numpy as np
import shapely
from shapely.geometry import LineString, Polygon, box

from parkmind.geometry.cspace import clearance_radius
from parkmind.geometry.footprint import footprint, footprint_corners
from parkmind.scene.pose import Pose, wrap_angle
from parkmind.scene.scene import Scene

SIDE_CAP = 15.0  # [m] free distances are measured up to this far
TIGHT_FRACTION = 0.35  # [-] a side is tight when its free distance is below this times the vehicle length
ANGLED_BELOW = 75.0  # [deg] a bay whose corridor runs at less than this to the heading is an angled slot
NEAR_RADIUS = 5.0  # [m] obstacles within this distance of the goal footprint are counted
RHO_CAP = 1.0  # [m] cap of the clearance radius rho (eq. 3), as in the grounding
STAGGER_STEP = 0.05  # [m] step of the walk out of the slot that finds where its flanks open
STAGGER_DEPTH = 1.0  # [-] x vehicle length: how far that walk goes
SIDES = ("front", "rear", "left", "right")
KINDS = ("perpendicular_bay", "angled_slot", "parallel_slot", "garage", "corridor", "open")


@dataclass(frozen=True)
class FeatureSpec:
    """What one feature is: ``type`` is ``"kind"`` (one of :data:`KINDS`), ``"side"`` (one of
    :data:`SIDES` or ``"none"``), ``"bool"``, ``"int"`` or ``"float"``; ``unit`` for numbers."""

    name: str
    type: str
    unit: str
    description: str

    @property
    def numeric(self) -> bool:
        return self.type in ("int", "float")

    @property
    def choices(self) -> tuple[str, ...]:
        return KINDS if self.type == "kind" else (*SIDES, "none") if self.type == "side" else ()


@dataclass(frozen=True)
class SceneFeatures:
    """The features of one scene (see :data:`FEATURES` for each field's meaning and unit)."""

    goal_kind: str
    start_kind: str
    goal_front_free: float
    goal_rear_free: float
    goal_left_free: float
    goal_right_free: float
    goal_lateral_free: float
    goal_longitudinal_free: float
    slot_width_ratio: float
    slot_length_ratio: float
    goal_entry_side: str
    corridor_width: float
    corridor_angle: float
    goal_enclosed_sides: int
    goal_enclosed_three_sides: bool
    goal_walls: int
    rho_start: float
    rho_goal: float
    start_goal_distance: float
    heading_change: float
    start_enclosed_sides: int
    obstacles_near_goal: int

    def to_dict(self) -> dict:
        return asdict(self)

    def value(self, name: str):
        """The value of feature ``name`` (KeyError for an unknown name)."""
        if name not in FEATURES:
            raise KeyError(name)
        return getattr(self, name)

    def summary(self) -> str:
        """One sentence in words (the text that retrieval compares entry descriptions with)."""
        kind = self.goal_kind.replace("_", " ")
        enclosed = "enclosed on three sides" if self.goal_enclosed_three_sides else \
            f"enclosed on {self.goal_enclosed_sides} sides"
        return (f"goal in a {kind}, {enclosed}, entered from its {self.goal_entry_side} side through a "
                f"{self.corridor_width:.1f} m corridor at {self.corridor_angle:.0f} deg; slot "
                f"{self.slot_width_ratio:.2f} vehicle widths wide and {self.slot_length_ratio:.2f} vehicle lengths long; "
                f"start in a {self.start_kind.replace('_', ' ')}, {self.start_goal_distance:.1f} m away, "
                f"heading change {self.heading_change:.0f} deg; {self.obstacles_near_goal} obstacles near the goal")


_SPECS = (
    ("goal_kind", "kind", "", "kind of the goal's surroundings, from its tight sides (module docstring)"),
    ("start_kind", "kind", "", "kind of the start's surroundings, the same classification"),
    ("goal_front_free", "float", "m", "free distance ahead of the goal footprint's front side (capped at 15 m)"),
    ("goal_rear_free", "float", "m", "free distance behind the goal footprint's rear side"),
    ("goal_left_free", "float", "m", "free distance beside the goal footprint's left side"),
    ("goal_right_free", "float", "m", "free distance beside the goal footprint's right side"),
    ("goal_lateral_free", "float", "m", "left + right free distance (slot width minus vehicle width)"),
    ("goal_longitudinal_free", "float", "m", "front + rear free distance (slot length minus vehicle length)"),
    ("slot_width_ratio", "float", "-", "(lateral free + vehicle width) / vehicle width"),
    ("slot_length_ratio", "float", "-", "(longitudinal free + vehicle length) / vehicle length"),
    ("goal_entry_side", "side", "", "the goal footprint's open side: where the car comes in from"),
    ("corridor_width", "float", "m", "free distance beyond the entry side (aisle or street width)"),
    ("corridor_angle", "float", "deg", "angle between the goal heading axis and the corridor (0..90)"),
    ("goal_enclosed_sides", "int", "-", "tight sides of the goal footprint (0..4)"),
    ("goal_enclosed_three_sides", "bool", "", "at least three tight sides"),
    ("goal_walls", "int", "-", "tight sides of the goal bounded by the workspace boundary rather than obstacles"),
    ("rho_start", "float", "m", "clearance radius rho of the start (eq. 3, capped at 1 m)"),
    ("rho_goal", "float", "m", "clearance radius rho of the goal (eq. 3, capped at 1 m)"),
    ("start_goal_distance", "float", "m", "straight-line distance between start and goal reference points"),
    ("heading_change", "float", "deg", "absolute wrapped heading difference between start and goal"),
    ("start_enclosed_sides", "int", "-", "tight sides of the start footprint (0..4)"),
    ("obstacles_near_goal", "int", "-", "obstacles within 5 m of the goal footprint"),
)
FEATURES: dict[str, FeatureSpec] = {name: FeatureSpec(name, kind, unit, text) for name, kind, unit, text in _SPECS}
assert tuple(FEATURES) == tuple(f.name for f in fields(SceneFeatures))


@dataclass(frozen=True)
class Surroundings:
    """Free distances [m] around one footprint, which sides are tight, and which are walls."""

    free: dict[str, float]
    tight: frozenset[str]
    walls: frozenset[str]
    kind: str
    entry: str


def _blocked(scene: Scene):
    """Everything a footprint may not enter: the obstacles and the outside of W (within a frame)."""
    x0, y0, x1, y1 = scene.workspace.bounds
    frame = box(x0 - SIDE_CAP - 1.0, y0 - SIDE_CAP - 1.0, x1 + SIDE_CAP + 1.0, y1 + SIDE_CAP + 1.0)
    return scene.obstacle_union, frame.difference(scene.workspace)


def _side_segments(corners: np.ndarray) -> dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Per side: its two end points and the outward unit normal (corners: rear-right,
    front-right, front-left, rear-left)."""
    rr, fr, fl, rl = corners
    ahead = (fr - rr) / np.linalg.norm(fr - rr)
    left = (rl - rr) / np.linalg.norm(rl - rr)
    return {"front": (fr, fl, ahead), "rear": (rl, rr, -ahead), "left": (fl, rl, left), "right": (rr, fr, -left)}


def _strip_distance(a: np.ndarray, b: np.ndarray, normal: np.ndarray, geometry) -> float:
    """Exact distance from segment a-b along ``normal`` to ``geometry`` within the swept strip."""
    if geometry.is_empty:
        return SIDE_CAP
    strip = Polygon([a, b, b + SIDE_CAP * normal, a + SIDE_CAP * normal])
    hit = strip.intersection(geometry)
    if hit.is_empty:
        return SIDE_CAP
    coords = shapely.get_coordinates(hit)
    if len(coords) == 0:
        return SIDE_CAP
    return float(np.clip(np.min((coords - a) @ normal), 0.0, SIDE_CAP))


def surroundings(scene: Scene, pose: Pose) -> Surroundings:
    """Free distance of each side of the footprint at ``pose``, its tight sides and kind."""
    obstacles, outside = _blocked(scene)
    corners = footprint_corners(scene.vehicle, pose.as_array())
    free, walls = {}, set()
    for side, (a, b, normal) in _side_segments(corners).items():
        to_obstacle = _strip_distance(a, b, normal, obstacles)
        to_wall = _strip_distance(a, b, normal, outside)
        free[side] = min(to_obstacle, to_wall)
        if to_wall <= to_obstacle:
            walls.add(side)
    limit = TIGHT_FRACTION * scene.vehicle.length
    tight = frozenset(s for s in SIDES if free[s] < limit)
    walls_tight = frozenset(walls) & tight
    kind, entry = _classify(tight, walls_tight, free)
    return Surroundings(free, tight, frozenset(walls), kind, entry)


def _classify(tight: frozenset[str], walls: frozenset[str], free: dict[str, float]) -> tuple[str, str]:
    """(kind, entry side) from the tight sides; the angle test of bays is done by the caller."""
    lateral = {"left", "right"} <= tight
    longitudinal = {"front", "rear"} <= tight
    if len(tight) == 4:
        return "garage", max(SIDES, key=lambda s: (free[s], -SIDES.index(s)))
    if lateral and len(tight) == 3:
        entry = "rear" if "front" in tight else "front"
        return ("garage" if {"left", "right"} <= walls else "perpendicular_bay"), entry
    if longitudinal and len(tight) == 3:
        return "parallel_slot", ("left" if "right" in tight else "right")
    entry = max(SIDES, key=lambda s: (free[s], -SIDES.index(s)))
    if lateral and len(tight) == 2:
        return "corridor", entry
    return "open", entry


def _ray_free(origin: np.ndarray, direction: np.ndarray, blocked, cap: float) -> float:
    """Free length [m] of the ray from ``origin`` along unit ``direction``, up to ``cap``."""
    ray = LineString([origin, origin + cap * direction])
    hit = ray.intersection(blocked)
    if hit.is_empty:
        return cap
    return float(min(cap, np.min(np.linalg.norm(shapely.get_coordinates(hit) - origin, axis=1))))


def corridor_angle(scene: Scene, pose: Pose, entry: str) -> float:
    """Angle [deg, 0..90] between the pose's heading axis and the corridor beyond its entry side.

    Walking out of the slot along the entry side's normal (steps of :data:`STAGGER_STEP`, up to
    :data:`STAGGER_DEPTH` vehicle lengths), each flank of the slot opens where a ray from the
    entry side's end sideways runs free for the tight distance. Equal depths give a corridor
    perpendicular to the normal (a perpendicular bay: 90 deg; a parallel slot entered sideways:
    0 deg); staggered depths tilt it (an angled slot; exact for a straight corridor edge)."""
    veh = scene.vehicle
    corners = footprint_corners(veh, pose.as_array())
    sides = _side_segments(corners)
    a, b, normal = sides[entry]  # a -> b runs counter-clockwise around the footprint
    along = (b - a) / np.linalg.norm(b - a)
    obstacles, outside = _blocked(scene)
    blocked = obstacles.union(outside)
    limit = TIGHT_FRACTION * veh.length
    depths = np.arange(0.0, STAGGER_DEPTH * veh.length + 1e-9, STAGGER_STEP)
    opening = []
    for end, outwards in ((a, -along), (b, along)):
        depth = float(depths[-1])
        for d in depths:
            point = end + d * normal
            if not shapely.contains_xy(scene.free_space, point[0], point[1]):
                continue
            if _ray_free(point, outwards, blocked, limit) >= limit:
                depth = float(d)
                break
        opening.append(depth)
    # a straight corridor edge at angle phi to the normal delays one flank's opening by
    # (side length + ray length) / tan(phi) relative to the other (the ray's far end meets the
    # edge on one flank, its near end on the other)
    span = float(np.linalg.norm(b - a)) + limit
    to_normal = math.degrees(math.atan2(span, abs(opening[0] - opening[1])))
    return to_normal if entry in ("front", "rear") else 90.0 - to_normal


_CACHE: "weakref.WeakKeyDictionary[Scene, SceneFeatures]" = weakref.WeakKeyDictionary()


def scene_features(scene: Scene) -> SceneFeatures:
    """The :class:`SceneFeatures` of ``scene`` (cached per scene object)."""
    if scene not in _CACHE:
        _CACHE[scene] = _compute(scene)
    return _CACHE[scene]


def _compute(scene: Scene) -> SceneFeatures:
    veh = scene.vehicle
    goal = surroundings(scene, scene.goal)
    start = surroundings(scene, scene.start)
    free = goal.free
    corridor = free[goal.entry]
    angle = corridor_angle(scene, scene.goal, goal.entry)
    kind = goal.kind
    if kind == "perpendicular_bay" and angle < ANGLED_BELOW:
        kind = "angled_slot"
    goal_fp = footprint(veh, scene.goal)
    near = sum(1 for o in scene.obstacles if o.distance(goal_fp) <= NEAR_RADIUS)
    lateral = free["left"] + free["right"]
    longitudinal = free["front"] + free["rear"]
    dx, dy = scene.goal.x - scene.start.x, scene.goal.y - scene.start.y
    return SceneFeatures(
        goal_kind=kind,
        start_kind=start.kind,
        goal_front_free=_r(free["front"]),
        goal_rear_free=_r(free["rear"]),
        goal_left_free=_r(free["left"]),
        goal_right_free=_r(free["right"]),
        goal_lateral_free=_r(lateral),
        goal_longitudinal_free=_r(longitudinal),
        slot_width_ratio=_r((lateral + veh.width) / veh.width),
        slot_length_ratio=_r((longitudinal + veh.length) / veh.length),
        goal_entry_side=goal.entry,
        corridor_width=_r(corridor),
        corridor_angle=_r(angle),
        goal_enclosed_sides=len(goal.tight),
        goal_enclosed_three_sides=len(goal.tight) >= 3,
        goal_walls=len(goal.tight & goal.walls),
        rho_start=_r(clearance_radius(scene, scene.start, RHO_CAP)),
        rho_goal=_r(clearance_radius(scene, scene.goal, RHO_CAP)),
        start_goal_distance=_r(math.hypot(dx, dy)),
        heading_change=_r(abs(math.degrees(float(wrap_angle(scene.goal.theta - scene.start.theta))))),
        start_enclosed_sides=len(start.tight),
        obstacles_near_goal=near,
    )


def _r(value: float) -> float:
    """Features are rounded to 1 mm / 0.001 deg so that they print and compare stably."""
    return round(float(value), 3) + 0.0
