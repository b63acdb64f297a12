"""Reeds-Shepp bridges: gear-change poses that connect a start-side pose to a goal-side pose.

Two staging candidates that no single-gear segment connects may still be joined by a short
multi-gear maneuver. The shortest such maneuver in free space is the Reeds-Shepp path between
them (Reeds & Shepp 1990; ``parkmind.search.reeds_shepp.reeds_shepp_path`` gives its words and
segment lengths, tested against OMPL's ``ReedsSheppStateSpace``). When its sampled footprints
are collision-free with the margin, its **cusps** -- the poses where it changes gear -- are
exactly the anchors such a maneuver needs: every single-gear piece of a shortest Reeds-Shepp
path is a shortest Dubins path between its ends, i.e. the segment OCP's own initial guess.
The cusps become candidates (source ``"bridge"``); the search then decides whether to use them.

Only the ``max_pairs`` pairs with the shortest Reeds-Shepp distance (OMPL) are tried.
"""

from __future__ import annotations

import math

import numpy as np

from parkmind.deadline import current_deadline
from parkmind.decision.geometric.candidates import Candidate, CandidateBuilder, arc_poses
from parkmind.decision.geometric.graph import rs_distance
from parkmind.decision.geometric.reach import FreeSpace
from parkmind.scene.pose import wrap_angle
from parkmind.search.reeds_shepp import reeds_shepp_path

SAMPLE = 0.20  # [m] footprint sampling along a bridge
PRESELECT = 3  # [-] pairs preselected by the cheap proxy, per pair tried
MIN_PIECE = 0.30  # [m] bridges with a single-gear piece shorter than this are not used (fragile stops)


def bridge_path(a, b, radius: float):
    """The Reeds-Shepp path a -> b as (poses (M, 3) sampled every SAMPLE, cusp poses, piece lengths)."""
    path = reeds_shepp_path(tuple(a), tuple(b), radius)
    pose = np.asarray(a, dtype=float)
    samples = [pose[None]]
    cusps, pieces = [], []
    run, last_gear = 0.0, 0
    for seg in path.segments:
        gear = 1 if seg.length > 0 else -1
        kappa = {"L": 1.0, "R": -1.0, "S": 0.0}[seg.kind] / radius
        if last_gear and gear != last_gear:
            cusps.append(pose.copy())
            pieces.append(run)
            run = 0.0
        arc = arc_poses(pose, gear, kappa, abs(seg.length), SAMPLE)
        samples.append(arc[1:])
        pose = arc[-1]
        run += abs(seg.length)
        last_gear = gear
    pieces.append(run)
    return np.vstack(samples), cusps, pieces


def rs_bridges(builder: CandidateBuilder, free: FreeSpace, sources: list[np.ndarray], targets: list[np.ndarray],
               margin: float, max_pairs: int, anchor_margin: float) -> list[Candidate]:
    """Cusp poses of collision-free Reeds-Shepp bridges from ``sources`` to ``targets`` (poses)."""
    if not sources or not targets:
        return []
    r_min = free.vehicle.min_turning_radius
    src = np.array(sources, dtype=float)
    dst = np.array(targets, dtype=float)
    # preselect by a cheap proxy (distance plus the arc length of the heading difference), then
    # rank the preselected pairs by their Reeds-Shepp distance (OMPL)
    proxy = (np.hypot(src[:, None, 0] - dst[None, :, 0], src[:, None, 1] - dst[None, :, 1])
             + r_min * np.abs(wrap_angle(src[:, None, 2] - dst[None, :, 2])))
    pre = np.argsort(proxy, axis=None, kind="stable")[: PRESELECT * max_pairs]
    pairs = [np.unravel_index(int(f), proxy.shape) for f in pre]
    dist = np.array([rs_distance(src[i], dst[j][None], r_min)[0] for i, j in pairs])
    out: list[Candidate] = []
    for k in np.argsort(dist, kind="stable")[:max_pairs]:
        current_deadline().check("the geometric decider's Reeds-Shepp bridges")
        i, j = pairs[int(k)]
        if not math.isfinite(dist[k]) or dist[k] < 1e-6:
            continue
        poses, cusps, pieces = bridge_path(src[i], dst[j], r_min)
        if not cusps or min(pieces) < MIN_PIECE:
            continue
        margins = np.full(len(poses), margin)
        ends = free.clearance(poses[[0, -1]])
        s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(poses[:, :2], axis=0).T))])
        if ends[0] < margin:
            margins[s <= 1.0] = 0.0
        if ends[1] < margin:
            margins[s >= s[-1] - 1.0] = 0.0
        if not np.all(free.free_many(poses, margins, stop_on_collision=True)):
            continue
        for n, c in enumerate(cusps):
            cand = builder.make(c, "bridge", 1, 0, f"cusp {n + 1} of {len(cusps)} of a {dist[k]:.1f} m "
                                f"Reeds-Shepp maneuver between two staging candidates")
            if cand.clearance >= anchor_margin:
                out.append(cand)
    return out
