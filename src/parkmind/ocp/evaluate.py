"""Independent post-solve checks of a segment OCP iterate, and the diagnostics they produce.

The checks do not trust the NLP: clearances are recomputed on the exact footprint polygons, at
the knots (>= ``d_safe``, or the start's own clearance to an obstacle it starts closer to) and on
a sub-sampled sweep between knots (``check_substeps`` poses per interval, integrated from the knot
with its control; must not overlap). Signed clearances come from
:func:`parkmind.geometry.clearance.clearance_matrix` (distance, or minus the exact penetration
depth), the numbers the validator uses; boundary values also name the workspace edge.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely

from parkmind.geometry.clearance import clearance_matrix
from parkmind.geometry.footprint import footprint_corners, footprints
from parkmind.kinematics import model_for
from parkmind.ocp.collision import interval_violations
from parkmind.ocp.model import BICYCLE
from parkmind.ocp.result import SegmentDiagnostics, Violation
from parkmind.scene.pose import wrap_angle

OVERLAP_FLOOR = 1e-9  # [m] smallest reported penetration when polygons overlap without a deep vertex
DEPTH_GRID = 0.05  # [m] sample spacing of the overlap in the blocked-terminal-region proof


@dataclass(frozen=True, eq=False)
class Clearance:
    """Signed clearances of a batch of poses."""

    obstacle: np.ndarray  # (K, n_obstacles) [m]
    boundary: np.ndarray  # (K,) [m] to the workspace boundary (< 0: footprint leaves W)
    boundary_edge: np.ndarray  # (K,) nearest boundary edge (vertex i -> i + 1), or deepest crossing


def workspace_edges(workspace) -> np.ndarray:
    coords = np.asarray(workspace.exterior.coords)
    return shapely.linestrings(np.stack([coords[:-1], coords[1:]], axis=1))


def _depth(fp, corners: np.ndarray, other, outside: bool = False) -> tuple[float, np.ndarray | None]:
    """Deepest footprint corner inside ``other`` (or, with ``outside``, outside it), or vertex of
    ``other`` inside ``fp``, with its distance to the other shape's boundary (used to name the
    workspace edge a footprint leaves across)."""
    best, where = 0.0, None
    pts = shapely.points(corners)
    inside = ~shapely.covered_by(pts, other) if outside else shapely.covered_by(pts, other)
    if inside.any():
        d = shapely.distance(pts[inside], other.exterior)
        i = int(np.argmax(d))
        best, where = float(d[i]), corners[inside][i]
    verts = np.asarray(other.exterior.coords[:-1])
    vpts = shapely.points(verts)
    vin = shapely.contains(fp, vpts)
    if vin.any():
        d = shapely.distance(vpts[vin], fp.exterior)
        i = int(np.argmax(d))
        if d[i] > best:
            best, where = float(d[i]), verts[vin][i]
    return max(best, OVERLAP_FLOOR), where


def signed_clearance(scene, poses) -> Clearance:
    """Signed clearance of the footprints at ``poses`` ``(K, 3)`` to every obstacle and to the
    workspace boundary (values: :func:`parkmind.geometry.clearance.clearance_matrix`, exact
    penetration depths), plus the boundary edge each boundary value refers to."""
    poses = np.atleast_2d(np.asarray(poses, dtype=float))
    values = clearance_matrix(scene, poses)
    m = len(scene.obstacles)
    corners = footprint_corners(scene.vehicle, poses)
    fps = footprints(scene.vehicle, poses)
    W = scene.workspace
    edges = workspace_edges(W)
    edge = shapely.distance(fps[:, None], edges[None, :]).argmin(axis=1)
    for k in np.flatnonzero(values[:, m] < 0.0):
        # leaving W: the edge nearest the deepest corner outside W (or W vertex inside F)
        _, where = _depth(fps[k], corners[k], W, outside=True)
        if where is not None:
            edge[k] = int(np.argmin(shapely.distance(shapely.points(where), edges)))
    return Clearance(values[:, :m], values[:, m], edge.astype(int))


def sweep_poses(X, U, dt: float, vehicle, integrator: str, substeps: int, per_interval: int):
    """Poses strictly between knots: ``per_interval - 1`` per interval, integrated from each knot
    with its control under the vehicle's model (a number ``vehicle`` is the car's wheelbase).
    Returns ``(poses (M, 3), interval index (M,), time (M,))``."""
    if isinstance(vehicle, (int, float)):
        model, params = BICYCLE, (float(vehicle),)
    else:
        model = model_for(vehicle)
        params = model.parameters(vehicle)
    poses, owner, times = [], [], []
    for t in range(len(U)):
        x = np.asarray(X[t], dtype=float)
        h = dt / per_interval
        for m in range(1, per_interval):
            x = model.step(x, U[t], h, params, integrator=integrator, substeps=max(1, substeps))
            poses.append(x[:3])
            owner.append(t)
            times.append(t * dt + m * h)
    if not poses:
        return np.zeros((0, 3)), np.zeros(0, dtype=int), np.zeros(0)
    return np.array(poses), np.array(owner), np.array(times)


def _pose(p) -> tuple[float, float, float]:
    return (float(p[0]), float(p[1]), float(p[2]))


def collision_violations(scene, poses, required, steps, times, between: bool) -> tuple[list[Violation], tuple]:
    """Per obstacle and per boundary edge the worst shortfall ``required - clearance`` > 0;
    ``required`` [m] per obstacle, then the boundary, shape ``(n_obstacles + 1,)``.

    Also returns ``(min clearance, its step, label)`` over the poses."""
    required = np.broadcast_to(np.asarray(required, dtype=float), (len(scene.obstacles) + 1,))
    out: list[Violation] = []
    if len(poses) == 0:
        return out, (np.inf, -1, "")
    cl = signed_clearance(scene, poses)
    where = "between knots {s} and {s1}" if between else "at knot {s}"
    for i in range(cl.obstacle.shape[1]):
        short = required[i] - cl.obstacle[:, i]
        k = int(np.argmax(short))
        if short[k] > 0.0:
            c = float(cl.obstacle[k, i])
            state = "overlaps" if c < 0 else "is too close to"
            out.append(
                Violation(
                    "obstacle", float(short[k]), "m", int(steps[k]), float(times[k]), _pose(poses[k]), obstacle=i,
                    clearance=c,
                    detail=f"footprint {state} obstacles[{i}] {where.format(s=steps[k], s1=steps[k] + 1)}: "
                    f"clearance {c:.3f} m, required {max(required[i], 0.0):.3f} m",
                )
            )
    for e in np.unique(cl.boundary_edge):
        mask = cl.boundary_edge == e
        short = np.where(mask, required[-1] - cl.boundary, -np.inf)
        k = int(np.argmax(short))
        if short[k] > 0.0:
            c = float(cl.boundary[k])
            state = "leaves the workspace across" if c < 0 else "is too close to"
            out.append(
                Violation(
                    "boundary", float(short[k]), "m", int(steps[k]), float(times[k]), _pose(poses[k]), edge=int(e),
                    clearance=c,
                    detail=f"footprint {state} workspace boundary edge {int(e)} {where.format(s=steps[k], s1=steps[k] + 1)}: "
                    f"clearance {c:.3f} m, required {max(required[-1], 0.0):.3f} m",
                )
            )
    allc = np.column_stack([cl.obstacle, cl.boundary])
    k, j = np.unravel_index(int(np.argmin(allc)), allc.shape)
    label = f"obstacles[{j}]" if j < cl.obstacle.shape[1] else f"workspace boundary edge {int(cl.boundary_edge[k])}"
    return out, (float(allc[k, j]), int(steps[k]), label)


def evaluate_iterate(scene, seg, sol: dict, x_init, anchor_theta: float, options, integrator: str, substeps: int):
    """Check a solution ``sol`` (``X, U, T, S`` arrays) against every constraint of the segment OCP.

    Knots must keep ``d_safe`` (less ``slack_tol``) from every obstacle and the boundary, or the
    start's own clearance to one it starts closer to. Returns ``(violations sorted by
    importance, partial diagnostics dict)``."""
    veh = scene.vehicle
    X, U, T, S = sol["X"], sol["U"], sol["T"], sol["S"]
    N = len(U)
    dt = T / N
    times = np.linspace(0.0, T, N + 1)
    viol: list[Violation] = []
    # -- clearance at the knots (t >= 1) and on the sweep between knots
    start = clearance_matrix(scene, np.asarray(x_init, dtype=float)[None, :3])[0]
    required = np.minimum(options.d_safe, np.maximum(start, 0.0)) - options.slack_tol
    knot_v, knot_min = collision_violations(scene, X[1:, :3], required, np.arange(1, N + 1), times[1:], between=False)
    model = model_for(veh)
    params = model.parameters(veh)
    sweep, owner, st = sweep_poses(X, U, dt, veh, integrator, substeps, options.check_substeps)
    sweep_v, sweep_min = collision_violations(scene, sweep, -options.overlap_tol, owner, st, between=True)
    # the interval rows, exactly: a slack in use or a missed piece shows here (docs/planners.md)
    hull_v = interval_violations(scene, X, required, times, U=U, dt=dt)
    worst: dict = {}
    for v in knot_v + sweep_v + hull_v:  # per obstacle / boundary edge keep the largest shortfall
        key = (v.kind, v.obstacle, v.edge)
        if key not in worst or v.amount > worst[key].amount:
            worst[key] = v
    viol += list(worst.values())
    min_cl = min(knot_min, sweep_min, key=lambda m: m[0])
    # -- terminal region
    anchor = seg.anchor
    pos_err = float(np.hypot(X[-1, 0] - anchor.x, X[-1, 1] - anchor.y))
    head_err = abs(float(wrap_angle(X[-1, 2] - anchor.theta)))
    r = seg.radius
    tol_h = seg.heading_tol
    pose_T = _pose(X[-1])
    if pos_err > r + options.terminal_pos_tol:
        viol.append(
            Violation("terminal_position", pos_err - r, "m", N, float(T), pose_T,
                      detail=f"end position is {pos_err:.3f} m from the anchor, allowed {r:.3f} m")
        )
    if head_err > tol_h + options.terminal_heading_tol:
        viol.append(
            Violation("terminal_heading", head_err - tol_h, "rad", N, float(T), pose_T,
                      detail=f"end heading differs from the anchor by {head_err:.3f} rad, allowed {tol_h:.3f} rad")
        )
    if abs(X[-1, 3]) > options.stop_tol:
        viol.append(
            Violation("terminal_speed", abs(float(X[-1, 3])), "m/s", N, float(T), pose_T,
                      detail=f"not stopped at the segment end: v = {X[-1, 3]:.3f} m/s")
        )
    # -- dynamics defects (the transcription's own integrator)
    defects = np.array(
        [np.abs(X[t + 1] - model.step(X[t], U[t], dt, params, integrator=integrator, substeps=substeps)) for t in range(N)]
    )
    if defects.size and defects.max() > options.dynamics_tol:
        t, i = np.unravel_index(int(np.argmax(defects)), defects.shape)
        names, units = model.state_names, model.state_units
        viol.append(
            Violation("dynamics", float(defects[t, i]), units[i], int(t), float(times[t]), _pose(X[t]),
                      detail=f"dynamics defect {defects[t, i]:.2e} {units[i]} in {names[i]} over interval {t} "
                      "(solver did not converge)")
        )
    # -- bounds
    tol = options.bounds_tol
    d = seg.direction
    x_lo, x_hi = model.state_bounds(veh)
    u_lo, u_hi = model.control_bounds(veh)
    checks = [(f"{model.state_names[i]} |{model.state_names[i]}|", np.abs(X[1:, i]), x_hi[i], model.state_units[i], 1)
              for i in range(3, model.nx)]
    checks += [(f"direction ({seg.mode}) sign of v", -d * X[1:, 3], 0.0, "m/s", 1)]
    checks += [(f"{model.control_names[j]} |{model.control_names[j]}|", np.abs(U[:, j]), u_hi[j], model.control_units[j], 0)
               for j in range(model.nu)]
    rates = np.array(model.interval_rates(X[1:-1].T)).reshape(-1, max(len(X) - 2, 0))
    for rate, limit in zip(rates, model.interval_steps(veh, options.max_step)):
        checks.append(("travel per interval |rate| dt", np.abs(rate) * dt, limit, "m", 1))
    for name, values, limit, unit, offset in checks:
        if not len(values):
            continue
        excess = values - limit
        k = int(np.argmax(excess))
        if excess[k] > tol * max(1.0, limit):
            step_k = k + offset
            viol.append(
                Violation("bounds", float(excess[k]), unit, step_k, float(times[step_k]), _pose(X[step_k]),
                          detail=f"{name} exceeds its limit {limit:.3f} {unit} by {excess[k]:.3g} at knot {step_k}")
            )
    order = {"obstacle": 0, "boundary": 0, "terminal_position": 1, "terminal_heading": 1, "terminal_speed": 1,
             "dynamics": 2, "bounds": 3}
    viol.sort(key=lambda v: (order[v.kind], -v.amount))
    info = {
        "terminal_position_error": pos_err,
        "terminal_heading_error": head_err,
        "terminal_reached": pos_err <= r + options.terminal_pos_tol and head_err <= tol_h + options.terminal_heading_tol,
        "terminal_radius": r,
        "terminal_heading_tol": tol_h,
        "min_clearance": min_cl[0],
        "min_clearance_step": min_cl[1],
        "min_clearance_against": min_cl[2],
        "max_slack": float(np.max(S)) if S.size else 0.0,
    }
    return viol, info


def _overlap_depth(fp, region, outside: bool, reach: float, reach_fixed: float):
    """Does the overlap of footprint ``fp`` with ``region`` (an obstacle, or with ``outside`` the
    complement of the polygon ``region``) survive every displacement within the terminal region?

    Points ``p`` of the overlap are sampled (its vertices and a ``DEPTH_GRID`` grid). A point
    carried by the car stays in the region if its distance to the region's boundary exceeds
    ``reach``; a fixed point of the region stays inside the displaced footprint if its distance
    to the footprint's boundary exceeds ``reach_fixed``. Returns ``(proved, depth, point)`` with
    ``depth`` the largest of the two distances [m]."""
    overlap = fp.difference(region) if outside else fp.intersection(region)
    if overlap.is_empty or overlap.area <= 0.0:
        return False, 0.0, None
    minx, miny, maxx, maxy = overlap.bounds
    gx, gy = np.meshgrid(np.arange(minx, maxx + DEPTH_GRID, DEPTH_GRID), np.arange(miny, maxy + DEPTH_GRID, DEPTH_GRID))
    pts = np.vstack([np.column_stack([gx.ravel(), gy.ravel()]), shapely.get_coordinates(overlap)])
    pts = pts[shapely.covered_by(shapely.points(pts), overlap)]
    if not len(pts):
        return False, 0.0, None
    p = shapely.points(pts)
    carried, fixed = shapely.distance(p, region.exterior), shapely.distance(p, fp.exterior)
    proved = bool(np.any(carried > reach) or np.any(fixed > reach_fixed))
    depth = np.maximum(carried, fixed)
    k = int(np.argmax(depth))
    return proved, float(depth[k]), pts[k]


def blocked_terminal_region(scene, seg) -> list[Violation]:
    """Violations proving that *no* pose of the terminal region ``T_i`` is collision-free.

    A pose of ``T_i`` moves a body point at distance ``rho`` from the reference point by at most
    ``r_i + heading_tol * rho``: footprint points by ``reach = r_i + heading_tol * R_c`` (``R_c`` the
    circumradius), and the body points that end up on the footprint's original area by
    ``reach_fixed = r_i + heading_tol * (R_c + reach)``. A point of the anchor footprint inside an
    obstacle farther than ``reach`` from the obstacle's boundary stays inside; a point of the
    obstacle farther than ``reach_fixed`` inside the footprint stays covered. Either proves the
    region blocked (:func:`_overlap_depth`); likewise for the part of the footprint outside W.
    An empty list proves nothing."""
    veh = scene.vehicle
    r = seg.radius
    tol = seg.heading_tol
    reach = r + tol * veh.circumradius
    reach_fixed = r + tol * (veh.circumradius + reach)
    pose = seg.anchor.as_array()
    fp = shapely.polygons(footprint_corners(veh, pose))
    out = []
    for i, obstacle in enumerate(scene.obstacles):
        if shapely.intersects(fp, obstacle) and not shapely.touches(fp, obstacle):
            proved, depth, _ = _overlap_depth(fp, obstacle, False, reach, reach_fixed)
            if proved:
                out.append(
                    Violation(
                        "obstacle", depth, "m", None, None, _pose(pose), obstacle=i, clearance=-depth,
                        detail=f"the anchor footprint overlaps obstacles[{i}] {depth:.3f} m deep, more than the terminal "
                        f"region lets it move ({reach:.3f} m): no pose of T_i is collision-free; move the anchor",
                    )
                )
    if not shapely.covered_by(fp, scene.workspace):
        proved, depth, where = _overlap_depth(fp, scene.workspace, True, reach, reach_fixed)
        if proved:
            e = int(np.argmin(shapely.distance(shapely.points(where), workspace_edges(scene.workspace))))
            out.append(
                Violation(
                    "boundary", depth, "m", None, None, _pose(pose), edge=e, clearance=-depth,
                    detail=f"the anchor footprint leaves the workspace across boundary edge {e} by {depth:.3f} m, more "
                    f"than the terminal region lets it move ({reach:.3f} m): no pose of T_i is inside W; move the anchor",
                )
            )
    out.sort(key=lambda v: -v.amount)
    return out


def classify(violations, outcome: str) -> str:
    """Status from the checks (they are the truth) and the solver's own outcome."""
    if not violations:
        return "solved"
    kinds = {v.kind for v in violations}
    if kinds & {"obstacle", "boundary"}:
        return "collision"
    if kinds & {"terminal_position", "terminal_heading", "terminal_speed"}:
        return "terminal_region_missed"
    return "max_iter" if outcome == "max_iter" else "solver_failed"


def make_diagnostics(seg, violations, info, anchor_violations, tries, status, solver_status, iterations, note="") -> SegmentDiagnostics:
    worst = violations[0] if violations else None
    head = f"segment {seg.index} ({seg.mode}): {status}"
    if worst is not None:
        pose = f", pose ({worst.pose[0]:.2f}, {worst.pose[1]:.2f}, {worst.pose[2]:.2f})" if worst.pose else ""
        head += f"; worst: {worst.detail}{pose}"
    head += f"; terminal region {'reached' if info['terminal_reached'] else 'missed'}"
    head += f" (position error {info['terminal_position_error']:.3f} m, heading error {info['terminal_heading_error']:.3f} rad)"
    head += f"; min clearance {info['min_clearance']:.3f} m against {info['min_clearance_against']}"
    if anchor_violations:
        head += "; the nominal anchor itself is not collision-free: " + "; ".join(anchor_violations)
    if note:
        head += f"; {note}"
    head += f"; solver: {solver_status} after {iterations} iterations, {len(tries)} tries"
    return SegmentDiagnostics(
        worst=worst,
        violations=tuple(violations),
        anchor_violations=tuple(anchor_violations),
        tries=tuple(tries),
        summary=head,
        **info,
    )
