"""The independent trajectory validator (paper §III-A.3, "Feedback and Replanning").

:func:`validate` checks an assembled trajectory against the scene and the grounded plan without
using anything of the OCP: collisions are exact shapely polygon tests of a densely sampled sweep
(:mod:`parkmind.validation.sweep`), the dynamics are re-integrated with the validator's own RK4
(:mod:`parkmind.validation.kinematics`); nothing is imported from :mod:`parkmind.ocp`. It never
raises on bad data; every problem is a :class:`ValidationError` in the report.

Knot/segment convention (:class:`~parkmind.trajectory.Trajectory`): ``segment[k]`` labels knot k
and the interval k -> k+1 it starts (its controls ``a[k]``, ``steer_rate[k]`` act there). Where
the label changes from i to i+1 at knot b:

* ``t[b] == t[b-1]`` (within ``time_tol``): the two knots are the end of segment i and the start
  of segment i+1 ("duplicated" boundary); continuity compares them; the zero-length interval
  ``b-1 -> b`` is not integrated or swept;
* otherwise knot b is shared: it is the end of segment i and the start of segment i+1.

Poses in errors are in the scene's local frame (``to_dict(origin)`` shifts them); messages print
world coordinates.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal, Sequence

import numpy as np
import shapely

from parkmind.geometry.clearance import boundary_penetration, clearance_matrix
from parkmind.geometry.footprint import footprint_corners
from parkmind.kinematics import model_for
from parkmind.plan.types import GroundedSegment
from parkmind.scene.pose import Pose, wrap_angle
from parkmind.scene.scene import Scene
from parkmind.trajectory import Trajectory
from parkmind.validation.kinematics import rk4_lockstep
from parkmind.validation.sweep import BOUNDARY, Motion, sweep

ErrorKind = Literal[
    "collision", "boundary", "goal_position", "goal_heading", "continuity", "terminal_region",
    "speed_limit", "accel_limit", "steer_limit", "steer_rate_limit", "yaw_rate_limit", "yaw_accel_limit", "mode",
    "dynamics", "nonfinite", "kinematics",
]
DEPTH_SAMPLES = 24  # [-] colliding samples per (segment, target) at which the exact depth is evaluated


@dataclass(frozen=True, slots=True)
class ValidationOptions:
    """Tolerances of the validator (all absolute unless noted)."""

    goal_position_tol: float = 0.05  # [m] task tolerance, last knot vs goal position
    goal_heading_tol: float = math.radians(1.0)  # [rad] task tolerance, last knot vs goal heading
    terminal_position_slack: float = 1e-3  # [m] numerical slack on r_i of T_i (eq. 5)
    terminal_heading_slack: float = 1e-3  # [rad] numerical slack on Delta theta_tol of T_i
    continuity_tol: float = 1e-6  # [m, rad, m/s] start pose and duplicated boundary knots
    limit_rel_tol: float = 1e-3  # [-] relative slack on |v|, |a|, |delta|, |steer_rate|, |yaw rate|
    limit_abs_tol: float = 1e-6  # [SI] absolute slack on the same limits
    mode_speed_tol: float = 1e-3  # [m/s] wrong-direction speed tolerated by the mode check
    dynamics_position_tol: float = 0.01  # [m] knot vs re-integration, per interval
    dynamics_heading_tol: float = 0.01  # [rad]
    dynamics_speed_tol: float = 1e-3  # [m/s]
    dynamics_steer_tol: float = 1e-3  # [rad]
    integration_step: float = 0.02  # [s] largest RK4 substep of the re-integration
    sweep_spacing: float = 0.02  # [m] largest travel of any footprint point between sweep samples
    sweep_heading_step: float = math.radians(0.5)  # [rad] largest heading change between samples
    sweep_floor_spacing: float = 1e-4  # [m] finest refinement; contacts are resolved to half of it
    time_tol: float = 1e-9  # [s] knots closer in time are a duplicated segment boundary

    def __post_init__(self) -> None:
        for name in self.__dataclass_fields__:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not (value >= 0.0 and math.isfinite(value)):
                raise ValueError(f"ValidationOptions.{name} must be a finite number >= 0, got {value!r}")
        for name in ("integration_step", "sweep_spacing", "sweep_heading_step", "sweep_floor_spacing"):
            if getattr(self, name) <= 0.0:
                raise ValueError(f"ValidationOptions.{name} must be > 0")


@dataclass(frozen=True, slots=True)
class ValidationError:
    """One failed check. ``segment`` is the plan segment index; ``time`` [s] and ``pose`` (local
    frame) where it happens; ``obstacle`` the obstacle index (collision) or the workspace edge
    index (boundary; edge i runs from exterior vertex i to i+1); ``amount`` the penetration depth
    [m] or the excess over the limit/tolerance in the unit of the checked quantity."""

    kind: ErrorKind
    segment: int | None
    time: float | None
    pose: tuple[float, float, float] | None
    obstacle: int | None
    amount: float
    message: str

    def to_dict(self, origin=(0.0, 0.0)) -> dict:
        pose = None if self.pose is None else [self.pose[0] + origin[0], self.pose[1] + origin[1], self.pose[2]]
        return {"kind": self.kind, "segment": self.segment, "time": self.time, "pose": pose,
                "obstacle": self.obstacle, "amount": self.amount, "message": self.message}


@dataclass(frozen=True, slots=True)
class ValidationReport:
    """``ok`` iff ``errors`` is empty; ``n_sweep_samples`` footprints tested."""

    ok: bool
    errors: list[ValidationError] = field(default_factory=list)
    n_sweep_samples: int = 0

    @property
    def status(self) -> str:
        return "valid" if self.ok else "invalid"

    def kinds(self) -> set[str]:
        return {e.kind for e in self.errors}

    def for_segment(self, index: int) -> list[ValidationError]:
        return [e for e in self.errors if e.segment == index]

    def summary(self) -> str:
        if self.ok:
            return "trajectory valid"
        return f"{len(self.errors)} validation error(s): " + "; ".join(e.message for e in self.errors)

    def to_dict(self, origin=(0.0, 0.0)) -> dict:
        return {"ok": self.ok, "status": self.status, "n_sweep_samples": self.n_sweep_samples,
                "errors": [e.to_dict(origin) for e in self.errors]}


# -- helpers ---------------------------------------------------------------------------------------
class _Ctx:
    def __init__(self, scene: Scene, traj: Trajectory, opts: ValidationOptions):
        self.scene, self.traj, self.opts = scene, traj, opts
        self.errors: list[ValidationError] = []

    def pose(self, k: int) -> tuple[float, float, float]:
        tr = self.traj
        return (float(tr.x[k]), float(tr.y[k]), float(tr.theta[k]))

    def fmt(self, pose) -> str:
        w = self.scene.to_world(Pose(*pose))
        return f"({w.x:.3f}, {w.y:.3f}, {math.degrees(w.theta):.1f} deg)"

    def add(self, kind, segment, k_or_time, pose, amount, message, obstacle=None):
        if isinstance(k_or_time, (int, np.integer)):
            time, pose = float(self.traj.t[k_or_time]), self.pose(int(k_or_time))
        else:
            time = None if k_or_time is None else float(k_or_time)
        seg = "" if segment is None else f"segment {segment}: "
        at = "" if time is None else f" at t={time:.2f} s"
        where = "" if pose is None else f", pose {self.fmt(pose)}"
        self.errors.append(ValidationError(kind, None if segment is None else int(segment), time,
                                           None if pose is None else tuple(float(p) for p in pose),
                                           obstacle, float(amount), f"{seg}{message}{at}{where}"))


def _limit(ctx: _Ctx, kind: str, values: np.ndarray, knots: np.ndarray, limit: float, what: str, unit: str) -> None:
    """Worst violation of ``|values| <= limit`` per segment."""
    o = ctx.opts
    bound = limit * (1.0 + o.limit_rel_tol) + o.limit_abs_tol
    excess = np.abs(values) - bound
    seg = ctx.traj.segment[knots]
    for i in np.unique(seg[excess > 0.0]):
        sel = np.flatnonzero((seg == i) & (excess > 0.0))
        w = sel[np.argmax(excess[sel])]
        k = int(knots[w])
        ctx.add(kind, i, k, None, abs(values[w]) - limit,
                f"|{what}| = {abs(values[w]):.4g} {unit} exceeds the limit {limit:.4g} {unit} "
                f"({len(sel)} knot(s) over)")


# -- the checks ------------------------------------------------------------------------------------
def _check_finite(ctx: _Ctx) -> bool:
    for name in ctx.traj.fields:
        bad = np.flatnonzero(~np.isfinite(getattr(ctx.traj, name)))
        if len(bad):
            k = int(bad[0])
            ctx.add("nonfinite", int(ctx.traj.segment[k]), None, None, 0.0,
                    f"trajectory field {name!r} is not finite at knot {k} ({len(bad)} knot(s)); nothing else was checked")
    return not ctx.errors


def _check_structure(ctx: _Ctx, n_seg: int) -> bool:
    seg = ctx.traj.segment
    labels = np.unique(seg)
    if len(ctx.traj) < 2:
        ctx.add("continuity", None, None, None, 0.0, f"trajectory has {len(ctx.traj)} knot(s); needs at least 2")
        return False
    if np.any(np.diff(seg) < 0) or not np.array_equal(labels, np.arange(n_seg)):
        ctx.add("continuity", None, None, None, 0.0,
                f"knot segment labels {labels.tolist()} do not run 0..{n_seg - 1} in order as the plan's {n_seg} segment(s)")
        return False
    return True


def _boundaries(ctx: _Ctx):
    """(end knot of each segment, start knot of each segment, duplicated-boundary interval mask)."""
    tr, o = ctx.traj, ctx.opts
    change = np.flatnonzero(np.diff(tr.segment) != 0) + 1  # first knot with the new label
    dup = np.abs(tr.t[change] - tr.t[change - 1]) <= o.time_tol
    ends = np.where(dup, change - 1, change).tolist() + [len(tr) - 1]
    starts = [0] + change.tolist()
    degenerate = np.zeros(len(tr) - 1, dtype=bool)
    degenerate[change[dup] - 1] = True
    return ends, starts, degenerate


def _check_continuity(ctx: _Ctx, ends, starts) -> None:
    tr, o, scene = ctx.traj, ctx.opts, ctx.scene
    d0 = math.hypot(tr.x[0] - scene.start.x, tr.y[0] - scene.start.y)
    h0 = abs(wrap_angle(tr.theta[0] - scene.start.theta))
    if d0 > o.continuity_tol or h0 > o.continuity_tol:
        ctx.add("continuity", 0, 0, None, max(d0, h0),
                f"trajectory does not start at the start pose {ctx.fmt(scene.start.as_array())} "
                f"({d0:.4g} m, {math.degrees(h0):.3g} deg away)")
    for i, (e, s) in enumerate(zip(ends[:-1], starts[1:])):
        if e == s:
            continue
        gaps = {
            "position [m]": math.hypot(tr.x[s] - tr.x[e], tr.y[s] - tr.y[e]),
            "heading [rad]": abs(wrap_angle(tr.theta[s] - tr.theta[e])),
            "speed [m/s]": abs(tr.v[s] - tr.v[e]),
            "steering [rad]": abs(tr.delta[s] - tr.delta[e]),
        }
        bad = {k: v for k, v in gaps.items() if v > o.continuity_tol}
        if bad:
            ctx.add("continuity", i + 1, s, None, max(bad.values()),
                    "state jumps between the end of segment "
                    f"{i} and the start of segment {i + 1}: " + ", ".join(f"{k} {v:.4g}" for k, v in bad.items()))


def _check_terminal(ctx: _Ctx, grounded: Sequence[GroundedSegment], ends) -> None:
    o = ctx.opts
    for i, (seg, k) in enumerate(zip(grounded, ends)):
        pose = Pose(*ctx.pose(k))
        if seg.is_final:
            goal = ctx.scene.goal
            dpos, dth = pose.distance_to(goal), pose.heading_error(goal)
            if dpos > o.goal_position_tol:
                ctx.add("goal_position", i, k, None, dpos - o.goal_position_tol,
                        f"ends {dpos:.3f} m from the goal {ctx.fmt(goal.as_array())} (tolerance {o.goal_position_tol} m)")
            if dth > o.goal_heading_tol:
                ctx.add("goal_heading", i, k, None, dth - o.goal_heading_tol,
                        f"ends {math.degrees(dth):.2f} deg off the goal heading "
                        f"(tolerance {math.degrees(o.goal_heading_tol):.2f} deg)")
            continue
        dpos, dth = pose.distance_to(seg.anchor), pose.heading_error(seg.anchor)
        pos_x = dpos - seg.radius - o.terminal_position_slack
        th_x = dth - seg.heading_tol - o.terminal_heading_slack
        if pos_x > 0.0 or th_x > 0.0:
            ctx.add("terminal_region", i, k, None, dpos - seg.radius if pos_x > 0.0 else dth - seg.heading_tol,
                    f"endpoint misses its terminal region T_{i} around the anchor {ctx.fmt(seg.anchor.as_array())}: "
                    f"{dpos:.3f} m (allowed {seg.radius:.3f} m), {math.degrees(dth):.2f} deg "
                    f"(allowed {math.degrees(seg.heading_tol):.2f} deg)")


def _check_limits_and_mode(ctx: _Ctx, grounded: Sequence[GroundedSegment], live: np.ndarray) -> None:
    tr, veh, o = ctx.traj, ctx.scene.vehicle, ctx.opts
    allk = np.arange(len(tr))
    for lim in model_for(veh).limits(veh):  # the car: v, a, delta, steer_rate; the robot: v, a, omega, yaw_accel
        values = getattr(tr, lim.column)
        if lim.control:
            _limit(ctx, lim.kind, values[live], live, lim.bound, lim.label or lim.column, lim.unit)
        else:
            _limit(ctx, lim.kind, values, allk, lim.bound, lim.label or lim.column, lim.unit)
    # mode: on every interval of segment i, both end speeds have the segment's sign (v is linear)
    for i, seg in enumerate(grounded):
        ks = live[tr.segment[live] == i]
        if len(ks) == 0:
            continue
        both = np.concatenate([ks, ks + 1])
        wrong = -seg.direction * tr.v[both]
        if np.any(wrong > o.mode_speed_tol):
            w = int(np.argmax(wrong))
            ctx.add("mode", i, int(both[w]), None, float(wrong[w]),
                    f"moves {'backward' if seg.direction > 0 else 'forward'} (v = {tr.v[both[w]]:.3f} m/s) "
                    f"in a {seg.mode} segment")


def _motion(ctx: _Ctx, live: np.ndarray) -> tuple[Motion, np.ndarray]:
    """Re-integrate every live interval; returns the sweep motion and the end states (M, nx)."""
    tr, veh, o = ctx.traj, ctx.scene.vehicle, ctx.opts
    model = model_for(veh)
    z0 = tr.states[live]
    u = tr.controls[live]
    dt = tr.t[live + 1] - tr.t[live]
    n = np.maximum(1, np.ceil(dt / o.integration_step)).astype(int)
    end = rk4_lockstep(z0, u, dt / n, n, model, model.parameters(veh))
    nxt = np.column_stack([tr.x, tr.y, tr.theta])[live + 1]
    mismatch = nxt - end[:, :3]
    mismatch[:, 2] = wrap_angle(mismatch[:, 2])
    return Motion(live, z0, u, dt, None, mismatch), end


def _check_dynamics(ctx: _Ctx, motion: Motion, end: np.ndarray) -> None:
    tr, o = ctx.traj, ctx.opts
    k1 = motion.knot + 1
    errs = {
        "position": (np.hypot(motion.mismatch[:, 0], motion.mismatch[:, 1]), o.dynamics_position_tol, "m"),
        "heading": (np.abs(motion.mismatch[:, 2]), o.dynamics_heading_tol, "rad"),
        "speed": (np.abs(tr.v[k1] - end[:, 3]), o.dynamics_speed_tol, "m/s"),
    }
    model = model_for(ctx.scene.vehicle)
    for i, name in enumerate(model.extra_state_names, start=4):  # the car: steering (delta)
        label = "steering" if name == "delta" else name
        errs[label] = (np.abs(getattr(tr, name)[k1] - end[:, i]), o.dynamics_steer_tol, model.state_units[i])
    ratio = np.max([e / max(tol, 1e-300) for e, tol, _ in errs.values()], axis=0)
    seg = tr.segment[motion.knot]
    for i in np.unique(seg[ratio > 1.0]):
        sel = np.flatnonzero((seg == i) & (ratio > 1.0))
        w = sel[np.argmax(ratio[sel])]
        k = int(motion.knot[w])
        worst = max(errs, key=lambda name: errs[name][0][w] / max(errs[name][1], 1e-300))
        e, tol, unit = errs[worst]
        detail = ", ".join(f"{name} {v[w]:.3g} {u_}" for name, (v, _, u_) in errs.items())
        ctx.add("dynamics", i, k, None, float(e[w] - tol),
                f"knot {k + 1} is not reached by integrating the model from knot {k} with the stored controls "
                f"({detail}; worst: {worst}, tolerance {tol} {unit}; {len(sel)} interval(s) off)")


def _boundary_edge(scene: Scene, pose) -> int:
    """Workspace edge nearest to the footprint corner farthest outside W."""
    corners = footprint_corners(scene.vehicle, np.asarray(pose, dtype=float))
    pts = shapely.points(corners)
    worst = pts[int(np.argmax(shapely.distance(pts, scene.workspace) * ~shapely.covers(scene.workspace, pts)))]
    ring = np.asarray(scene.workspace.exterior.coords)
    edges = shapely.linestrings(np.stack([ring[:-1], ring[1:]], axis=1))
    return int(np.argmin(shapely.distance(edges, worst)))


def _check_sweep(ctx: _Ctx, motion: Motion) -> int:
    tr, o, scene = ctx.traj, ctx.opts, ctx.scene
    hits = sweep(scene, motion, spacing=o.sweep_spacing, heading_step=o.sweep_heading_step,
                 floor_spacing=o.sweep_floor_spacing, max_step=o.integration_step)
    if len(hits.row) == 0:
        return hits.n_samples
    knot = motion.knot[hits.row]
    time = tr.t[knot] + hits.tau * motion.dt[hits.row]
    seg = tr.segment[knot]
    for i, g in sorted(set(zip(seg.tolist(), hits.target.tolist()))):
        sel = np.flatnonzero((seg == i) & (hits.target == g))
        sel = sel[np.argsort(time[sel], kind="stable")]
        first = sel[0]
        exact = sel[~hits.near_only[sel]]
        probe = exact[np.unique(np.linspace(0, len(exact) - 1, min(len(exact), DEPTH_SAMPLES)).round().astype(int))]
        t0, t1 = float(time[first]), float(time[sel].max())
        pose = tuple(hits.pose[first])
        if g == BOUNDARY:
            depths = np.array([boundary_penetration(scene, hits.pose[s]) for s in probe])
            depth = float(depths.max()) if len(depths) else 0.0
            edge = _boundary_edge(scene, hits.pose[probe[np.argmax(depths)]] if len(depths) else hits.pose[first])
            ctx.add("boundary", i, t0, pose, depth,
                    f"footprint leaves the workspace across edge {edge} "
                    + (f"(by up to {depth:.3g} m, outside until t={t1:.2f} s)" if len(exact) else
                       "(contact within the sweep resolution; cannot be excluded)"), obstacle=edge)
        else:
            depth = float(-clearance_matrix(scene, hits.pose[probe])[:, g].min()) if len(probe) else 0.0
            ctx.add("collision", i, t0, pose, max(depth, 0.0),
                    f"footprint hits obstacle {g} "
                    + (f"(penetration up to {max(depth, 0.0):.3g} m, in contact until t={t1:.2f} s)" if len(exact) else
                       "(contact within the sweep resolution; cannot be excluded)"), obstacle=int(g))
    return hits.n_samples


# -- entry point -----------------------------------------------------------------------------------
def validate(
    scene: Scene,
    trajectory: Trajectory,
    grounded_segments: Sequence[GroundedSegment],
    options: ValidationOptions = ValidationOptions(),
) -> ValidationReport:
    """Check ``trajectory`` against ``scene`` and the grounded plan; see the module docstring.

    Checks: finiteness; segment labels; start pose and continuity at segment boundaries;
    endpoint of every intermediate segment in its T_i and final pose at the goal (task
    tolerance); the kinematic model's limits (the car: |v|, |a|, |delta|, |steer_rate|; the robot: |v|, |a|,
    |omega|, |yaw_accel|);
    sign of v per segment mode; dynamics consistency of every knot interval; collision-free sweep
    against every obstacle and the workspace boundary (first contact per (segment, target)).
    """
    ctx = _Ctx(scene, trajectory, options)
    if trajectory.kinematics != scene.vehicle.kinematics:
        ctx.add("kinematics", None, None, None, 0.0,
                f"the trajectory is for kinematics {trajectory.kinematics!r}, the scene's vehicle "
                f"{scene.vehicle.name!r} has {scene.vehicle.kinematics!r}; plan with the scene's vehicle")
        return ValidationReport(False, ctx.errors)
    if not _check_finite(ctx):
        return ValidationReport(False, ctx.errors)
    if not _check_structure(ctx, len(grounded_segments)):
        return ValidationReport(False, ctx.errors)
    tr = trajectory
    ends, starts, degenerate = _boundaries(ctx)
    dt = np.diff(tr.t)
    bad_time = np.flatnonzero((dt <= options.time_tol) & ~degenerate)
    for i in np.unique(tr.segment[bad_time]):
        k = int(bad_time[tr.segment[bad_time] == i][0])
        ctx.add("dynamics", i, k, None, float(-dt[k]), f"time does not increase from knot {k} to {k + 1} (dt = {dt[k]:.3g} s)")
    live = np.flatnonzero(~degenerate & (dt > options.time_tol))

    _check_continuity(ctx, ends, starts)
    _check_terminal(ctx, grounded_segments, ends)
    _check_limits_and_mode(ctx, grounded_segments, live)
    motion, end = _motion(ctx, live)
    _check_dynamics(ctx, motion, end)
    n_samples = _check_sweep(ctx, motion)
    return ValidationReport(not ctx.errors, ctx.errors, n_samples)
