"""From searched pieces to a :class:`HybridAStarResult`: path samples, gears and the trajectory.

Transitions (:mod:`parkmind.search.timing`):

* ``transition="stop"``: one time parametrisation of all pieces with stop-and-steer; the geometry
  is the searched one, whose sweep the search has proved collision-free.
* ``transition="rolling"`` (default): the searched pieces before the analytic expansion (the
  *head*) are driven with rolling curvature blends inside each gear; the Reeds–Shepp *tail* is then
  re-planned from the pose the blended head actually reaches (so the trajectory still ends exactly
  at the goal) and driven with stop-and-steer. The blended geometry is new, so the whole trajectory
  is re-proved with the search's sweep rule (:func:`sweep_violations`). Blends near a violation
  become stops and the attempt is repeated (at most ``ROLLING_ATTEMPTS`` times); a tail with a
  different number of gears, or no success, falls back to ``"stop"``.

Safety net (``exact_check``): every trajectory knot footprint is tested with shapely (inside W,
touching no obstacle). A failure there would be a bug; the result is then ``'trajectory_failed'``.
"""

from __future__ import annotations

import time
from typing import Protocol, Sequence

import numpy as np
import shapely

from parkmind.geometry.footprint import footprint, footprints
from parkmind.plan.types import GroundedSegment
from parkmind.scene.pose import Pose
from parkmind.scene.scene import Scene
from parkmind.search.collision import SegmentChecker
from parkmind.search.options import HybridAStarOptions, HybridAStarResult
from parkmind.search.pieces import Piece, merge_pieces, rs_pieces, sample_pieces
from parkmind.search.reeds_shepp import reeds_shepp_path
from parkmind.search.timing import Limits, gear_groups, time_parametrize
from parkmind.trajectory import Trajectory


class SearchSweep(Protocol):
    """What the assembly needs of the search (:mod:`parkmind.search.hybrid_astar`): its sweep
    checker and the start and goal clearances [m] its sweep rule was relative to."""

    checker: SegmentChecker
    start_clear: float
    goal_clear: float

ROLLING_ATTEMPTS = 4  # [-] rolling parametrisations tried before falling back to stop-and-steer
BLAME_BEFORE = 3.0  # [m] blends up to this far before a violation are turned into stops
CHUNK = 512  # [-] poses per vectorised clearance call (memory)


def exact_clearance(scene: Scene, pose: Pose) -> tuple[float, str]:
    """Exact clearance [m] of the footprint at ``pose`` (0 and the reason if it is not free)."""
    problems = scene.pose_violations(pose)
    if problems:
        return 0.0, "; ".join(problems)
    fp = footprint(scene.vehicle, pose)
    d = fp.distance(scene.workspace.boundary)
    if scene.obstacles:
        d = min(d, fp.distance(scene.obstacle_union))
    return float(d), ""


def knot_violations(scene: Scene, poses: np.ndarray) -> np.ndarray:
    """Indices of poses whose footprint leaves W or touches an obstacle (exact, shapely)."""
    fps = footprints(scene.vehicle, poses)
    bad = ~shapely.contains(scene.workspace, fps)
    if scene.obstacles:
        tree = shapely.STRtree(list(scene.obstacles))
        hit, _ = tree.query(fps, predicate="intersects")
        bad[hit] = True
    return np.flatnonzero(bad)


def sweep_violations(checker: SegmentChecker, traj: Trajectory, safety: float, start_clear: float,
                     goal_clear: float) -> np.ndarray:
    """Knots k at which the search's sweep rule fails on sample k or on the interval k -> k+1
    (intervals at constant steering are refined like search steps; blended ones are not)."""
    poses = traj.poses
    n = len(poses)
    idx = checker.in_box(*poses[:, :2].min(axis=0), *poses[:, :2].max(axis=0))
    lb = np.concatenate([checker.lower_bounds(poses[i : i + CHUNK], idx) for i in range(0, n, CHUNK)])
    r = np.full(n, safety)
    lb[0], r[0] = max(lb[0], start_clear), min(safety, start_clear)
    lb[-1], r[-1] = max(lb[-1], goal_clear), min(safety, goal_clear)
    slack = lb - r
    arc = 0.5 * (np.abs(traj.v[:-1]) + np.abs(traj.v[1:])) * np.diff(traj.t)
    kappa = np.tan(traj.delta) / checker.vehicle.wheelbase
    travel = checker.travel_bound(arc, np.maximum(np.abs(kappa[:-1]), np.abs(kappa[1:])))
    bad = slack < 0.0
    pair = ~bad[:-1] & ~bad[1:] & (slack[:-1] + slack[1:] < travel)
    fix = np.flatnonzero(pair & (traj.delta[:-1] == traj.delta[1:]))
    if len(fix):
        sign = np.sign(traj.v[fix] + traj.v[fix + 1])
        ok = checker.steps_ok(idx, poses[fix], sign * arc[fix], kappa[fix], slack[fix], slack[fix + 1], safety)
        pair[fix[ok]] = False
    bad[:-1] |= pair
    return np.flatnonzero(bad)


def _join(a: Trajectory, b: Trajectory) -> Trajectory:
    """``a`` then ``b`` (which starts where ``a`` ends, at rest); the shared knot takes b's controls."""
    cols = {name: np.concatenate([getattr(a, name)[:-1], getattr(b, name)]) for name in a.fields}
    cols["t"] = np.concatenate([a.t[:-1], b.t + a.t[-1]])
    return Trajectory(**cols, segment=np.concatenate([a.segment[:-1], b.segment]), kinematics=a.kinematics)


def _arc_at_knots(traj: Trajectory) -> np.ndarray:
    arc = 0.5 * (np.abs(traj.v[:-1]) + np.abs(traj.v[1:])) * np.diff(traj.t)
    return np.concatenate([[0.0], np.cumsum(arc)])


def _rolling(scene, opt, search, head, tail0, lim, start_clear, goal_clear):
    """Rolling-transition trajectory, or None to fall back to stop-and-steer."""
    veh = scene.vehicle
    eligible = [head[i].direction == head[i + 1].direction for i in range(len(head) - 1)]
    if not any(eligible):
        return None, ""
    roll = list(eligible)
    switch_s = np.cumsum([p.length for p in head])[:-1]
    n_gears0 = len(gear_groups(head + tail0))
    for _ in range(ROLLING_ATTEMPTS):
        tr_head = time_parametrize(scene.start.as_array(), head, lim, knot_spacing=opt.knot_spacing,
                                   rolling=roll, blend_length=opt.blend_length)
        end = tr_head.poses[-1]
        tail = merge_pieces(rs_pieces(reeds_shepp_path(end, scene.goal.as_array(), veh.min_turning_radius),
                                      veh.max_steer, veh.wheelbase))
        if len(gear_groups(head + tail)) != n_gears0:
            return None, ""
        traj = tr_head
        if tail:
            same = tail[0].direction == head[-1].direction
            tr_tail = time_parametrize(end, tail, lim, knot_spacing=opt.knot_spacing,
                                       start_steer=float(tr_head.delta[-1]),
                                       first_gear=int(tr_head.segment[-1]) + (0 if same else 1))
            traj = _join(tr_head, tr_tail)
        bad = sweep_violations(search.checker, traj, opt.safety_margin, start_clear, goal_clear)
        if len(bad) == 0:
            return traj, "rolling" if roll == eligible else "mixed"
        s_head = _arc_at_knots(tr_head)
        s_bad = s_head[np.minimum(bad, len(tr_head) - 1)]
        changed = False
        for j, s_sw in enumerate(switch_s):
            if roll[j] and np.any((s_sw >= s_bad - BLAME_BEFORE) & (s_sw <= s_bad + opt.blend_length)):
                roll[j] = False
                changed = True
        if not changed or not any(roll):
            return None, ""
    return None, ""


def _gear_ranges(directions: np.ndarray) -> tuple[tuple[int, int], ...]:
    change = np.flatnonzero(np.diff(directions[:-1]) != 0) + 1  # first knot leaving in the new gear
    bounds = [0, *change.tolist(), len(directions) - 1]
    return tuple((bounds[i], bounds[i + 1]) for i in range(len(bounds) - 1))


def build_result(scene: Scene, opt: HybridAStarOptions, search: SearchSweep, head: Sequence[Piece],
                 tail: Sequence[Piece], message: str, expansions: int, t0: float,
                 search_time: float) -> HybridAStarResult:
    """The result of a successful search: ``head`` are the primitives, ``tail`` the analytic
    expansion (see the module docstring for the trajectory)."""
    head, tail = merge_pieces(head), merge_pieces(tail)
    pieces = merge_pieces(list(head) + list(tail))
    start = scene.start.as_array()
    lim = Limits.of(scene.vehicle, opt.speed_limit)
    start_clear, goal_clear = search.start_clear, search.goal_clear
    traj, transition = None, "stop"
    if opt.transition == "rolling" and head:
        traj, transition = _rolling(scene, opt, search, list(head), list(tail), lim, start_clear, goal_clear)
    if traj is None:
        traj, transition = time_parametrize(start, pieces, lim, knot_spacing=opt.knot_spacing), "stop"
    if opt.exact_check:
        bad = knot_violations(scene, traj.poses)
        if len(bad) and transition != "stop":
            traj, transition = time_parametrize(start, pieces, lim, knot_spacing=opt.knot_spacing), "stop"
            bad = knot_violations(scene, traj.poses)
        if len(bad):
            k = int(bad[0])
            where = tuple(np.round(traj.poses[k], 3).tolist())
            return HybridAStarResult(False, "trajectory_failed",
                                     f"internal error: trajectory knot {k} at {where} is in collision "
                                     f"({len(bad)} knots); please report", expansions=expansions,
                                     time=time.perf_counter() - t0, search_time=search_time)
    samp = sample_pieces(start, pieces, opt.collision_step)
    if pieces:
        directions = np.array([pieces[i].direction for i in samp.piece])
        steering = np.array([pieces[i].steer for i in samp.piece])
    else:
        directions, steering = np.ones(1, dtype=int), np.zeros(1)
    gears = _gear_ranges(directions) if len(directions) > 1 else ((0, 0),)
    return HybridAStarResult(
        True, "found", message, samp.poses, directions, steering, gears, traj, tuple(pieces), expansions,
        time.perf_counter() - t0, search_time, transition,
    )


def gear_grounded_segments(scene: Scene, trajectory: Trajectory) -> list[GroundedSegment]:
    """One :class:`GroundedSegment` per gear of an HA* trajectory (for :func:`parkmind.validation.validate`).

    Intermediate segments end where the trajectory changes gear: their anchor is that knot with a
    zero-size terminal region (the search has no anchors of its own); the last one is the goal.
    The weights and ``rho`` carry no meaning here (0 / None).
    """
    seg = trajectory.segment
    change = np.flatnonzero(np.diff(seg) != 0) + 1
    out = []
    n = int(seg.max()) + 1 if len(seg) else 1
    for i in range(n):
        d = 1 if np.all(trajectory.v[seg == i] >= 0.0) else -1
        mode = "forward" if d > 0 else "reverse"
        if i < n - 1:
            k = int(change[i])
            anchor = Pose(float(trajectory.x[k]), float(trajectory.y[k]), float(trajectory.theta[k]))
            out.append(GroundedSegment(i, anchor, mode, "Hybrid A* gear", None, 0.0, 0.0, 0.0, 0.0, False))
        else:
            out.append(GroundedSegment(i, scene.goal, mode, "Hybrid A* gear", None, 0.0, 0.0, 0.0, 0.0, True))
    return out
