"""Exact footprint sweep between knots, with a guarantee that no contact is missed.

The continuous motion on knot interval ``k`` (duration ``dt``) is the re-integration of the
stored knot state under the stored controls (:mod:`parkmind.validation.kinematics`) plus a linear
blend ``tau * m_k`` of the end mismatch ``m_k = pose_{k+1} - ode(1)`` (heading wrapped), so that
it starts at knot ``k`` and ends exactly at knot ``k+1``; ``tau = (t - t_k) / dt`` in [0, 1].
(For a dynamically consistent trajectory ``m_k`` ~ 0 and this is the motion the controls produce;
otherwise the dynamics check reports the mismatch and the sweep still covers both knots.)

Sampling. Every point of the footprint is within the circumradius R of the reference point, so
its speed is at most ``|v| + R |theta'|`` (+ the blend rates). With ``V`` the largest ``|v|`` on the
interval, ``Omega`` the largest ``|theta'|`` (the model's ``yaw_rate_bound``; the car:
``V max|tan delta| / L``), the travel of any footprint
point over the interval is at most ``B = (V + R Omega) dt + |m_xy| + R |m_theta|`` and the heading
change at most ``H = Omega dt + |m_theta|``. The interval is cut into
``n = max(ceil(B / spacing), ceil(H / heading_step), ceil(dt / max_step))`` equal time steps, so
between consecutive samples no footprint point moves more than ``spacing`` (default 0.02 m) and
the heading changes by at most ``heading_step`` (default 0.5 deg).

Exact tests per sample (shapely 2, vectorised, STRtree over the obstacles): obstacle ``j`` is hit
iff ``F.intersects(O_j)`` (closed sets: touching counts, as in :meth:`Scene.pose_violations`);
the boundary is violated iff ``not W.contains(F)`` (touching W from inside is allowed).

No contact is missed. If the footprint meets target g at a time between two samples, it is
within ``spacing / 2`` of the nearer sample's footprint, so that sample is *near* g
(``dwithin(F, g, spacing / 2)``; for the boundary, g is the closed outside ``frame \\ W``). A near
sample without an exact hit on g at itself or its neighbours has both adjacent steps refined 8x
(re-integrated from the sample's state) and re-tested with ``spacing / 8``, down to
``floor_spacing`` (default 1e-4 m). Pairs still near at the floor are reported as contacts
(``near_only``): the validator is conservative by at most ``floor_spacing / 2``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import box

from parkmind.geometry.footprint import footprint_corners
from parkmind.kinematics import model_for
from parkmind.scene.scene import Scene
from parkmind.validation.kinematics import rk4_lockstep

REFINE = 8  # [-] time subdivision factor per refinement level
MAX_SAMPLES_PER_INTERVAL = 20_000  # [-] cap for absurd intervals (|delta| near pi/2 etc.)
BOUNDARY = -1  # target id of the workspace boundary


@dataclass(frozen=True)
class Motion:
    """Per knot interval ``m``: start knot ``knot[m]``, its state ``z0 (M, nx)``, controls
    ``u (M, nu)``, duration ``dt (M,)`` [s], ``yaw`` (unused, None: the model's state carries the
    yaw rate), and the end mismatch ``mismatch (M, 3)`` of the pose blend."""

    knot: np.ndarray
    z0: np.ndarray
    u: np.ndarray
    dt: np.ndarray
    yaw: np.ndarray | None
    mismatch: np.ndarray


@dataclass(frozen=True)
class SweepHits:
    """Contacts found: arrays over hits. ``row`` indexes the :class:`Motion` interval, ``tau`` the
    fraction of it, ``pose (H, 3)``, ``target`` the obstacle index or :data:`BOUNDARY`,
    ``near_only`` true for floor-level contacts that could not be excluded."""

    row: np.ndarray
    tau: np.ndarray
    pose: np.ndarray
    target: np.ndarray
    near_only: np.ndarray
    n_samples: int


def sample_counts(motion: Motion, scene: Scene, spacing: float, heading_step: float, max_step: float) -> np.ndarray:
    """Number of equal time steps per interval (see module docstring)."""
    veh = scene.vehicle
    z0, u, dt = motion.z0, motion.u, motion.dt
    speed = np.maximum(np.abs(z0[:, 3]), np.abs(z0[:, 3] + u[:, 0] * dt))
    omega = model_for(veh).yaw_rate_bound(z0, u, dt, veh)
    r = veh.circumradius
    m_xy = np.hypot(motion.mismatch[:, 0], motion.mismatch[:, 1])
    m_th = np.abs(motion.mismatch[:, 2])
    travel = (speed + r * omega) * dt + m_xy + r * m_th
    turn = omega * dt + m_th
    n = np.maximum.reduce([np.ones_like(dt), np.ceil(travel / spacing), np.ceil(turn / heading_step), np.ceil(dt / max_step)])
    return np.minimum(n, MAX_SAMPLES_PER_INTERVAL).astype(int)


class _Targets:
    """Obstacles (STRtree) and the workspace, prepared copies."""

    def __init__(self, scene: Scene, frame_bounds):
        copy = lambda g: shapely.from_wkb(shapely.to_wkb(g))  # noqa: E731
        self.obstacles = np.array([copy(o) for o in scene.obstacles], dtype=object)
        shapely.prepare(self.obstacles)
        self.tree = shapely.STRtree(self.obstacles) if len(self.obstacles) else None
        self.workspace = copy(scene.workspace)
        shapely.prepare(self.workspace)
        x0, y0, x1, y1 = frame_bounds
        self.outside = box(x0 - 1.0, y0 - 1.0, x1 + 1.0, y1 + 1.0).difference(scene.workspace)
        shapely.prepare(self.outside)

    def exact(self, fps) -> tuple[np.ndarray, np.ndarray]:
        """Pairs (sample, target) in contact."""
        s = [np.flatnonzero(~shapely.contains(self.workspace, fps))]
        g = [np.full(len(s[0]), BOUNDARY)]
        if self.tree is not None:
            i, j = self.tree.query(fps, predicate="intersects")
            s.append(i)
            g.append(j)
        return np.concatenate(s), np.concatenate(g)

    def near(self, fps, eps: float) -> tuple[np.ndarray, np.ndarray]:
        """Pairs (sample, target) within ``eps`` [m]."""
        s = [np.flatnonzero(shapely.dwithin(fps, self.outside, eps))]
        g = [np.full(len(s[0]), BOUNDARY)]
        if self.tree is not None:
            i, j = self.tree.query(fps, predicate="dwithin", distance=eps)
            s.append(i)
            g.append(j)
        return np.concatenate(s), np.concatenate(g)


def _sample(motion: Motion, vehicle, rows, z_start, tau_a, tau_len, n):
    """Samples of sub-intervals ``[tau_a, tau_a + tau_len]`` of intervals ``rows`` in ``n`` steps.
    Returns (batch index, step, tau, ode state, pose), ordered by batch then step."""
    h = tau_len * motion.dt[rows] / n
    model = model_for(vehicle)
    _, (b, step, z) = rk4_lockstep(z_start, motion.u[rows], h, n, model, model.parameters(vehicle), record=True)
    tau = tau_a[b] + step / n[b] * tau_len[b]
    pose = z[:, :3] + tau[:, None] * motion.mismatch[rows[b]]
    return b, step, tau, z, pose


def sweep(
    scene: Scene,
    motion: Motion,
    *,
    spacing: float = 0.02,
    heading_step: float = math.radians(0.5),
    floor_spacing: float = 1e-4,
    max_step: float = 0.02,
) -> SweepHits:
    """All contacts of the swept footprint along ``motion`` (see module docstring)."""
    veh = scene.vehicle
    m = len(motion.dt)
    empty = np.zeros(0)
    if m == 0:
        return SweepHits(empty.astype(int), empty, np.zeros((0, 3)), empty.astype(int), empty.astype(bool), 0)
    n = sample_counts(motion, scene, spacing, heading_step, max_step)
    rows = np.arange(m)
    batch = (rows, motion.z0, np.zeros(m), np.ones(m), n)
    out_row, out_tau, out_pose, out_target, out_near = [], [], [], [], []
    targets: _Targets | None = None
    step_len = spacing
    n_samples = 0
    while True:
        rows, z_start, tau_a, tau_len, nb = batch
        b, step, tau, z, pose = _sample(motion, veh, rows, z_start, tau_a, tau_len, nb)
        n_samples += len(b)
        corners = footprint_corners(veh, pose)
        if targets is None:
            targets = _Targets(scene, (*corners.reshape(-1, 2).min(axis=0), *corners.reshape(-1, 2).max(axis=0)))
        fps = shapely.polygons(corners)
        es, eg = targets.exact(fps)
        out_row.append(rows[b[es]])
        out_tau.append(tau[es])
        out_pose.append(pose[es])
        out_target.append(eg)
        out_near.append(np.zeros(len(es), dtype=bool))

        ns, ng = targets.near(fps, 0.5 * step_len)
        if len(ns) == 0:
            break
        # exact hits at a sample or its neighbours (same sub-interval) settle a near pair
        hit = set(zip(es.tolist(), eg.tolist()))
        keep = np.array(
            [not any((s + d, g) in hit and 0 <= s + d < len(b) and b[s + d] == b[s] for d in (-1, 0, 1))
             for s, g in zip(ns.tolist(), ng.tolist())],
            dtype=bool,
        )
        ns, ng = ns[keep], ng[keep]
        if len(ns) == 0:
            break
        if step_len <= floor_spacing:
            out_row.append(rows[b[ns]])
            out_tau.append(tau[ns])
            out_pose.append(pose[ns])
            out_target.append(ng)
            out_near.append(np.ones(len(ns), dtype=bool))
            break
        # refine the steps on both sides of each near sample: step (s-1 -> s) and (s -> s+1)
        starts = np.unique(np.concatenate([ns - 1, ns]))
        starts = starts[(starts >= 0) & (starts + 1 < len(b))]
        starts = starts[b[starts] == b[starts + 1]]
        if len(starts) == 0:
            break
        sub_len = tau_len[b[starts]] / nb[b[starts]]
        batch = (rows[b[starts]], z[starts], tau[starts], sub_len, np.full(len(starts), REFINE))
        step_len /= REFINE

    return SweepHits(
        np.concatenate(out_row).astype(int),
        np.concatenate(out_tau),
        np.concatenate(out_pose).reshape(-1, 3),
        np.concatenate(out_target).astype(int),
        np.concatenate(out_near).astype(bool),
        n_samples,
    )
