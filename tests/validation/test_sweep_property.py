"""Property: the validator never misses a contact that an exact, very dense polygon test sees.

Random trajectories made of exact circular arcs (constant v and delta per knot interval, zero
controls, so the validator's re-integration follows the same arcs) run near random obstacles.
The brute force evaluates the analytic arc poses on a grid 16x denser than the validator's
(≤ 1.25 mm travel of any footprint point) and tests each footprint with shapely.
"""

import math

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from parkmind.geometry.footprint import footprint_corners
from parkmind.plan.types import GroundedSegment
from parkmind.scene.scene import Scene
from parkmind.scene.vehicle import vehicle_preset
from parkmind.trajectory import Trajectory
from parkmind.validation import validate
from parkmind.validation.sweep import Motion, sample_counts

SEDAN = vehicle_preset("sedan")
WS = [[-15, -15], [15, -15], [15, 15], [-15, 15]]


def arc(pose, kappa, dist):
    """Pose after driving signed distance ``dist`` on curvature ``kappa`` (vectorised in dist)."""
    x, y, th = pose
    dist = np.asarray(dist, dtype=float)
    if abs(kappa) < 1e-12:
        return np.stack([x + dist * math.cos(th), y + dist * math.sin(th), np.full_like(dist, th)], axis=-1)
    th1 = th + kappa * dist
    return np.stack([x + (np.sin(th1) - math.sin(th)) / kappa, y - (np.cos(th1) - math.cos(th)) / kappa, th1], axis=-1)


def build(v, delta, dt, start=(0.0, 0.0, 0.3)):
    poses = [np.array(start)]
    for vk, dk, tk in zip(v, delta, dt):
        poses.append(arc(poses[-1], math.tan(dk) / SEDAN.wheelbase, vk * tk))
    poses = np.array(poses)
    t = np.concatenate([[0.0], np.cumsum(dt)])
    n = len(t)
    vv = np.append(v, v[-1])
    dd = np.append(delta, delta[-1])
    traj = Trajectory(t=t, x=poses[:, 0], y=poses[:, 1], theta=poses[:, 2], v=vv, delta=dd, a=np.zeros(n),
                      steer_rate=np.zeros(n), segment=np.zeros(n, dtype=int))
    return traj, poses


def brute_force(scene, poses, v, delta, dt, samples_per_interval):
    """Set of targets (obstacle index, or -1 for leaving W) the dense analytic sweep touches."""
    found = set()
    for k in range(len(dt)):
        m = samples_per_interval[k] * 16 + 1
        dense = arc(poses[k], math.tan(delta[k]) / SEDAN.wheelbase, v[k] * dt[k] * np.linspace(0.0, 1.0, m))
        fps = shapely.polygons(footprint_corners(SEDAN, dense))
        if not np.all(shapely.contains(scene.workspace, fps)):
            found.add(-1)
        for j, obstacle in enumerate(scene.obstacles):
            if np.any(shapely.intersects(fps, obstacle)):
                found.add(j)
    return found


obstacle_st = st.tuples(
    st.floats(-6.0, 6.0), st.floats(-6.0, 6.0),  # centre
    st.floats(0.05, 1.5), st.floats(0.05, 1.5),  # half sizes
    st.floats(-math.pi, math.pi),  # rotation
    st.booleans(),  # triangle instead of rectangle
)


def make_polygon(cx, cy, hx, hy, rot, tri):
    pts = np.array([[-hx, -hy], [hx, -hy], [0.0, hy]] if tri else [[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
    c, s = math.cos(rot), math.sin(rot)
    return (pts @ np.array([[c, s], [-s, c]]) + [cx, cy]).tolist()


def grazing_obstacle(poses, v, delta, dt, k, tau, corner, offset, size):
    """A needle whose tip sits ``offset`` [m] outside (negative: inside) the path of footprint
    corner ``corner`` at time ``tau`` of interval ``k``, measured normal to the corner's velocity
    and away from the footprint: near the outer envelope of a turn this gives contacts that last
    only millimetres of travel."""
    kappa = math.tan(delta[k]) / SEDAN.wheelbase
    step = v[k] * dt[k] * np.array([tau - 1e-6, tau, tau + 1e-6])
    cs = footprint_corners(SEDAN, arc(poses[k], kappa, step))  # (3, 4, 2)
    c, vel = cs[1, corner], cs[2, corner] - cs[0, corner]
    normal = np.array([-vel[1], vel[0]]) / max(np.hypot(*vel), 1e-300)
    if np.dot(normal, c - cs[1].mean(axis=0)) < 0.0:
        normal = -normal
    tang = np.array([-normal[1], normal[0]])
    tip = c + offset * normal
    return [tip.tolist(), (tip + size * normal + 0.01 * tang).tolist(), (tip + size * normal - 0.01 * tang).tolist()]


grazing_st = st.tuples(
    st.floats(0.0, 1.0), st.floats(0.02, 0.98),  # interval (fraction of n) and tau
    st.integers(0, 3), st.one_of(st.floats(-0.004, -1e-5), st.floats(-0.02, 0.02)),  # corner, tip offset [m]
    st.floats(0.2, 2.0),  # needle length [m]
)
steer_st = st.one_of(st.floats(0.1, 0.49), st.floats(-0.49, -0.1), st.floats(-0.49, 0.49))  # mostly turning


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    v=st.lists(st.floats(-2.0, 2.0), min_size=1, max_size=5),
    data=st.data(),
    obstacles=st.lists(obstacle_st, min_size=0, max_size=3),
    grazing=st.lists(grazing_st, min_size=0, max_size=3),
    ws_shrink=st.floats(0.0, 10.0),
)
def test_validator_never_misses_a_contact(v, data, obstacles, grazing, ws_shrink):
    n = len(v)
    delta = data.draw(st.lists(steer_st, min_size=n, max_size=n))
    dt = data.draw(st.lists(st.floats(0.1, 2.0), min_size=n, max_size=n))
    v, delta, dt = np.array(v), np.array(delta), np.array(dt)
    traj, poses = build(v, delta, dt)
    polys = [make_polygon(*o) for o in obstacles]
    for kf, tau, corner, offset, size in grazing:
        k = min(int(kf * n), n - 1)
        if abs(v[k]) > 1e-3:
            polys.append(grazing_obstacle(poses, v, delta, dt, k, tau, corner, offset, size))
    half = 15.0 - ws_shrink
    scene = Scene.build(name="p", workspace=[[-half, -half], [half, -half], [half, half], [-half, half]],
                        obstacles=polys, start=list(poses[0]), goal=list(poses[-1]), vehicle=SEDAN, check=False)
    final = GroundedSegment(0, scene.goal, "forward", "", None, 0.0, 0.0, 1000.0, 2000.0, True)
    report = validate(scene, traj, (final,))
    reported = {e.obstacle for e in report.errors if e.kind == "collision"}
    if any(e.kind == "boundary" for e in report.errors):
        reported.add(-1)
    z0 = np.column_stack([traj.x, traj.y, traj.theta, traj.v, traj.delta])[:-1]
    motion = Motion(np.arange(n), z0, np.zeros((n, 2)), dt, None, np.zeros((n, 3)))
    counts = sample_counts(motion, scene, 0.02, math.radians(0.5), 0.02)
    seen = brute_force(scene, poses, v, delta, dt, counts)
    assert seen <= reported, f"missed {seen - reported}"


DELTA = 0.4  # [rad] steering of the needle test's left turn
OMEGA = math.tan(DELTA) / SEDAN.wheelbase  # [rad/s] its yaw rate at v = 1 m/s


def _needle_scene(depth, dtheta):
    """Left turn from the origin at 1 m/s for 3 s; a needle whose tip lies ``depth`` inside the
    circle swept by the outer (front-right) corner, which reaches it after turning ``dtheta``. A
    sharp corner meets the tip only during ~2.5 * depth of travel."""
    radius = 1.0 / OMEGA  # rear-axle turning radius, centre (0, radius)
    front, hw = SEDAN.length - SEDAN.rear_overhang, SEDAN.half_width
    rc = math.hypot(front, radius + hw)
    phi = math.atan2(-(radius + hw), front) + dtheta
    u, w = np.array([math.cos(phi), math.sin(phi)]), np.array([-math.sin(phi), math.cos(phi)])
    c = np.array([0.0, radius])
    tip = c + (rc - depth) * u
    needle = [tip.tolist(), (c + (rc + 1.0) * u + 2e-3 * w).tolist(), (c + (rc + 1.0) * u - 2e-3 * w).tolist()]
    v, d, dt = np.array([1.0]), np.array([DELTA]), np.array([3.0])
    traj, poses = build(v, d, dt, start=(0.0, 0.0, 0.0))
    scene = Scene.build(name="g", workspace=WS, obstacles=[needle], start=list(poses[0]), goal=list(poses[-1]),
                        vehicle=SEDAN, check=False)
    final = GroundedSegment(0, scene.goal, "forward", "", None, 0.0, 0.0, 1000.0, 2000.0, True)
    return scene, traj, (final,), (poses, v, d, dt)


def test_grazing_contact_between_samples_is_not_missed():
    scene, traj, grounded, (poses, v, d, dt) = _needle_scene(0.002, 0.2)
    z0 = np.column_stack([traj.x, traj.y, traj.theta, traj.v, traj.delta])[:-1]
    counts = sample_counts(Motion(np.arange(1), z0, np.zeros((1, 2)), dt, None, np.zeros((1, 3))), scene,
                           0.02, math.radians(0.5), 0.02)
    t_mid = (round(0.2 / OMEGA / (3.0 / counts[0])) + 0.5) * 3.0 / counts[0]  # halfway between two samples
    scene, traj, grounded, (poses, v, d, dt) = _needle_scene(0.002, OMEGA * t_mid)
    assert brute_force(scene, poses, v, d, dt, counts) == {0}  # the exact dense test sees the contact
    plain = arc(poses[0], math.tan(DELTA) / SEDAN.wheelbase, 3.0 * np.arange(counts[0] + 1) / counts[0])
    assert not np.any(shapely.intersects(shapely.polygons(footprint_corners(SEDAN, plain)), scene.obstacles[0]))
    # ... the contact lies between the validator's plain samples, and refinement finds it exactly:
    report = validate(scene, traj, grounded)
    assert [(e.kind, e.obstacle) for e in report.errors] == [("collision", 0)]
    assert "penetration" in report.errors[0].message  # an exact hit, not a floor-level near contact
    assert 0.0 < report.errors[0].amount < 0.002
    assert report.errors[0].time == pytest.approx(t_mid, abs=0.005)
    clear, traj2, grounded2, _ = _needle_scene(-1e-3, OMEGA * t_mid)  # 1 mm outside the swept circle
    assert validate(clear, traj2, grounded2).ok


def test_contact_below_the_floor_is_reported_conservatively():
    t_mid = 1.2
    scene, traj, grounded, _ = _needle_scene(1e-7, OMEGA * t_mid)  # 0.1 micron: too brief for any sample
    report = validate(scene, traj, grounded)
    assert [(e.kind, e.obstacle, e.amount) for e in report.errors] == [("collision", 0, 0.0)]
    assert "cannot be excluded" in report.errors[0].message
    clear, traj2, grounded2, _ = _needle_scene(-5e-5, OMEGA * t_mid)  # 50 microns clear: resolved
    assert validate(clear, traj2, grounded2).ok
