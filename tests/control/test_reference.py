import math

import numpy as np

from parkmind.control.reference import SegmentPath, gear_segments
from parkmind.scene.vehicle import SEDAN
from parkmind.trajectory import Trajectory
from parkmind.validation.metrics import portions

L = SEDAN.wheelbase


def test_forward_reverse_forward_segments_share_the_cusp_knots(make_reference):
    ref = make_reference([(0.3, 0.0, 5), (-0.3, 0.2, 5), (0.3, 0.0, 5)], dt=0.1)
    segs = gear_segments(ref)
    assert [d for _, _, d in segs] == [1, -1, 1]
    assert segs[0][0] == 0 and segs[-1][1] == len(ref) - 1
    assert segs[0][1] == segs[1][0] == 50 and segs[1][1] == segs[2][0] == 100  # the v = 0 cusp knots
    assert [(a, b) for a, b, _ in segs] == portions(ref.v)  # same cut as the validator's metrics


def test_speed_jump_without_zero_knot_is_cut_at_the_geometric_cusp(make_reference):
    ref = make_reference([(0.3, 0.0, 3), (-0.3, 0.0, 3)], dt=0.1)
    v = ref.v.copy()
    v[30] = -0.3  # the cusp knot now carries the reverse speed: +0.3 -> -0.3 between knots 29, 30, 31
    ref = Trajectory(ref.t, ref.x, ref.y, ref.theta, v, ref.delta, ref.a, ref.steer_rate)
    segs = gear_segments(ref)
    assert [(a, b, d) for a, b, d in segs] == [(0, 30, 1), (30, 60, -1)]


def test_standing_still_and_tiny_wiggles_do_not_make_segments(make_reference):
    ref = make_reference([(0.3, 0.0, 3)], dt=0.1)
    n = len(ref)
    pad = 5  # standing at the start and the end
    idx = np.concatenate([np.zeros(pad, int), np.arange(n), np.full(pad, n - 1)])
    v = np.concatenate([np.zeros(pad), ref.v, np.zeros(pad)])
    x = ref.x[idx].copy()
    x[pad + 10] -= 2e-4  # 0.2 mm backwards wiggle with a reverse speed
    v[pad + 10] = -0.05
    tr = Trajectory(np.arange(len(idx)) * 0.1, x, ref.y[idx], ref.theta[idx], v, ref.delta[idx], v * 0, v * 0)
    assert [d for _, _, d in gear_segments(tr)] == [1]


def test_never_moving_reference_has_no_segments():
    z = np.zeros(4)
    assert gear_segments(Trajectory(np.arange(4.0), z, z, z, z, z, z, z)) == []


def test_front_axle_path_and_arc_length(make_reference):
    ref = make_reference([(0.3, 0.3, 10)], dt=0.1)
    a, b, d = gear_segments(ref)[0]
    path = SegmentPath.from_reference(ref, a, b, d, L)
    np.testing.assert_allclose(path.xf - path.x, L * np.cos(path.theta))
    chord = 0.3 * 0.1 * np.sinc(0.3 * math.tan(0.3) / L * 0.1 / (2 * math.pi))  # exact chord of the arc
    np.testing.assert_allclose(np.diff(path.s), chord, rtol=1e-6)


def test_projection_signs_and_extension(make_reference):
    fwd = make_reference([(0.3, 0.0, 10)], dt=0.1)  # along +x
    p = SegmentPath.from_reference(fwd, 0, len(fwd) - 1, 1, L)
    pr = p.project(1.0, 0.2, 0, 1.5)
    assert math.isclose(pr.cross_track, 0.2) and math.isclose(pr.s, 1.0)  # left of travel is positive
    rev = make_reference([(-0.3, 0.0, 10)], dt=0.1)  # travels along -x, heading 0
    q = SegmentPath.from_reference(rev, 0, len(rev) - 1, -1, L)
    pr = q.project(-1.0, 0.2, 0, 1.5)
    assert math.isclose(pr.cross_track, -0.2) and math.isclose(pr.s, 1.0) and pr.theta == 0.0
    end = p.project(3.5, 0.0, len(p.s) - 2, 1.5)  # 0.5 m beyond the end (length 3 m)
    assert math.isclose(end.s, 3.5) and end.frac > 1.0
    start = p.project(-0.4, 0.0, 0, 1.5)
    assert math.isclose(start.s, -0.4)


def test_progress_is_monotone_on_a_path_that_returns_to_its_start(make_reference):
    # a full circle: the end passes through the start, a global nearest-point search is ambiguous
    delta = math.atan(L / 5.0)
    ref = make_reference([(0.3, delta, 2 * math.pi * 5.0 / 0.3 + 2.0)], dt=0.1)
    path = SegmentPath.from_reference(ref, 0, len(ref) - 1, 1, L)
    far = path.project(path.x[-1], path.y[-1], 0, 1.5)  # the query is at the end point...
    assert far.s < 1.0  # ... but from progress index 0 only the first 1.5 m are searched
    near = path.project(path.x[-1], path.y[-1], len(path.s) - 30, 1.5)
    assert math.isclose(near.s, path.length, abs_tol=1e-9)


def test_split_at_stops_cuts_a_gear_segment_where_the_reference_stops(make_reference):
    # forward, stop and steer at standstill for 1.5 s (knots 80..95), forward again
    ref = make_reference([(0.3, -0.3, 8.0), (0.0, 0.45, 1.5), (0.3, 0.45, 10.0)], dt=0.1)
    assert [(a, b, d) for a, b, d in gear_segments(ref)] == [(0, 195, 1)]
    assert gear_segments(ref, split_at_stops=True) == [(0, 95, 1), (95, 195, 1)]
    # the first knot (v = 0) and the final stop are not interior stops
    plain = make_reference([(0.3, 0.0, 5.0)], dt=0.1)
    assert gear_segments(plain, split_at_stops=True) == gear_segments(plain)


# -- merging of short gear runs: the linked-list merge equals the plain re-scan it replaced ---------------
from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from parkmind.control.reference import _runs, interval_directions  # noqa: E402


def rescan_gear_segments(ref, min_length=1e-3, *, split_at_stops=False):
    """The former quadratic algorithm: re-scan all runs after each merge (the reference)."""
    d = interval_directions(ref)
    stop = (np.abs(ref.v[:-1]) <= 0.01) if split_at_stops else None
    chord = np.hypot(np.diff(ref.x), np.diff(ref.y))
    while True:
        runs = _runs(d, stop)
        short = [r for r in runs if chord[r[0] : r[1] + 1].sum() < min_length]
        if not short or len(runs) == 1:
            break
        a, b, _ = min(short, key=lambda r: chord[r[0] : r[1] + 1].sum())
        d[a : b + 1] = 0
    return [(a, b + 1, direction) for a, b, direction in runs]


Q = 2.0**-12  # [m] about 0.24 mm, exactly representable


def wiggle(steps, speeds) -> Trajectory:
    n = len(steps) + 1
    x = np.concatenate([[0.0], np.cumsum(steps)])
    z = np.zeros(n)
    v = np.resize(np.asarray(speeds, dtype=float), n)
    return Trajectory(np.arange(n, dtype=float), x, z, z, v, z, z, z)


@settings(max_examples=300, deadline=None)
@given(steps=st.lists(st.sampled_from([0.0, 5 * Q, -3 * Q, 2 * Q, -Q, Q, 9 * Q, -9 * Q]), min_size=1, max_size=40),
       speeds=st.lists(st.sampled_from([0.0, 0.5, -0.5]), min_size=1, max_size=5), split=st.booleans())
def test_merge_equals_the_rescan(steps, speeds, split):
    """Dyadic steps: run lengths are exact sums, so ties between equal runs break the same way
    (the merge computes lengths from a cumulative sum, the re-scan with np.sum)."""
    ref = wiggle(steps, speeds)
    assert gear_segments(ref, split_at_stops=split) == rescan_gear_segments(ref, split_at_stops=split)


def test_many_sub_millimetre_runs_merge_in_near_linear_time():
    """2e5 knots that wiggle by sub-millimetre steps (the re-scan took quadratic time: minutes)."""
    n = 200_000
    steps = np.where(np.arange(n - 1) % 3 == 2, -4e-4, 6e-4)
    segs = gear_segments(wiggle(steps, [0.5]))
    assert len(segs) == 1 and segs[0][0] == 0 and segs[0][1] == n - 1
