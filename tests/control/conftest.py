"""Shared builders: references integrated in closed form (exact arcs of the bicycle model, not
the simulator's RK4) and open scenes around them."""

from __future__ import annotations

import math

import numpy as np
import pytest

from parkmind.scene.scene import Scene
from parkmind.scene.vehicle import SEDAN
from parkmind.trajectory import Trajectory


def arc(pose, v: float, delta: float, t: np.ndarray, wheelbase: float) -> np.ndarray:
    """Exact poses ``(len(t), 3)`` after driving ``t`` seconds at constant ``v`` and ``delta``."""
    x, y, th = pose
    kappa = math.tan(delta) / wheelbase
    th_t = th + v * kappa * t
    if abs(kappa) < 1e-12:
        return np.column_stack([x + v * t * math.cos(th), y + v * t * math.sin(th), th_t])
    return np.column_stack(
        [x + (np.sin(th_t) - math.sin(th)) / kappa, y - (np.cos(th_t) - math.cos(th)) / kappa, th_t]
    )


def build_reference(pieces, start=(0.0, 0.0, 0.0), dt: float = 0.1, wheelbase: float = SEDAN.wheelbase) -> Trajectory:
    """Reference from constant ``(v, delta, duration)`` pieces. Knot speeds: the piece's speed,
    0 at the first and last knot and at every gear change (the cusp). A piece with ``v = 0`` is a
    stop at which the reference steers at standstill, linearly from the previous steering angle to
    ``delta``; elsewhere the steering steps at the shared knot."""
    xs, ths, vs, ds, ts = [], [], [], [], []
    pose, t0 = tuple(float(c) for c in start), 0.0
    prev_v, prev_delta = None, None
    for i, (v, delta, duration) in enumerate(pieces):
        n = max(1, int(round(duration / dt)))
        tt = dt * np.arange(n + 1)
        p = arc(pose, v, delta, tt, wheelbase)
        first = 0 if i == 0 else 1
        xs.append(p[first:, :2])
        ths.append(p[first:, 2])
        vv = np.full(n + 1 - first, float(v))
        if v == 0.0 and prev_delta is not None:
            dd = np.linspace(prev_delta, delta, n + 1)[first:]
        else:
            dd = np.full(n + 1 - first, float(delta))
        if i > 0:
            vs[-1][-1] = 0.0 if np.sign(prev_v) != np.sign(v) else v  # shared knot: cusp or not
            if v != 0.0 and prev_v != 0.0:
                ds[-1][-1] = delta
        vs.append(vv)
        ds.append(dd)
        ts.append(t0 + tt[first:])
        pose, t0, prev_v, prev_delta = tuple(p[-1]), t0 + tt[-1], v, delta
    xy = np.vstack(xs)
    v = np.concatenate(vs)
    v[0] = v[-1] = 0.0
    n = len(v)
    return Trajectory(
        t=np.concatenate(ts), x=xy[:, 0], y=xy[:, 1], theta=np.concatenate(ths), v=v,
        delta=np.concatenate(ds), a=np.zeros(n), steer_rate=np.zeros(n),
    )  # fmt: skip


def open_scene(reference: Trajectory, *, margin: float = 6.0, obstacles=(), vehicle=SEDAN, name="open") -> Scene:
    """A rectangular workspace ``margin`` metres around the reference; goal = its last pose."""
    x0, x1 = reference.x.min() - margin, reference.x.max() + margin
    y0, y1 = reference.y.min() - margin, reference.y.max() + margin
    return Scene.build(
        name=name,
        workspace=[[x0, y0], [x1, y0], [x1, y1], [x0, y1]],
        obstacles=[[list(map(float, c)) for c in o] for o in obstacles],
        start=[float(reference.x[0]), float(reference.y[0]), float(reference.theta[0])],
        goal=[float(reference.x[-1]), float(reference.y[-1]), float(reference.theta[-1])],
        vehicle=vehicle,
    )


@pytest.fixture(scope="session")
def make_reference():
    return build_reference


@pytest.fixture(scope="session")
def make_scene():
    return open_scene
