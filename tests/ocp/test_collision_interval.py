"""The interval rows (one hyperplane per interval clearing both end footprints) checked exactly
after the solve: what the sampled post-solve sweep missed and the validator's exact sweep found.

``benchmarks/baselines.py`` found two SMC-OCP runs whose segments passed every post-solve check
of the segment OCP but failed the common validator with 0.9 mm and 7.9 mm penetration between
knots. Both solutions keep ``d_safe`` at every knot, but the interval's hyperplane holds only
with a slack of ~0.05 m (the NLP pays the exact penalty where the constraint is infeasible), so
the hull of the two footprints - and the car between them - reaches the obstacle; 3 sampled
poses per interval do not see it. :func:`interval_violations` checks the hulls themselves.
"""

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from parkmind.geometry.clearance import clearance_matrix
from parkmind.geometry.footprint import footprint_corners
from parkmind.ocp.collision import excursion_bound, interval_clearance, interval_hulls, interval_violations
from parkmind.ocp.evaluate import collision_violations, sweep_poses
from parkmind.ocp.model import step
from parkmind.ocp.segment import SegmentOptions
from parkmind.scene import Scene, vehicle_preset
from parkmind.scene.builtin import builtin_scene
from parkmind.validation.kinematics import rk4_lockstep
from parkmind.validation.sweep import Motion, sweep

VEH = vehicle_preset("sedan")
OPT = SegmentOptions().resolved(VEH)

ANGLED_02_SEG3 = dict(  # benchmarks/baselines.py smc-ocp, angled-02 segment 3 (forward): slack 0.0496 m
    scene='angled-02', mode='forward', is_final=True, radius=0.0, heading_tol=0.0,
    anchor=[0.8324945533381275, -1.4419228634059948, -1.0471975511965976],
    x_init=[-1.4049205068477248, 1.1209590789651092, -0.5924808860169053, 0.0, -0.4951331711952022],
    T=5.514619658371613,
    X=[
        [-1.4049205068477248, 1.1209590789651092, -0.5924808860169053, 0.0, -0.4951331711952022],
        [-1.3910182147597736, 1.1115667530723847, -0.595836418793693, 0.12169589875747398, -0.49513327193673207],
        [-1.3495977203046552, 1.0831772642097643, -0.6058796136533405, 0.24254298870330568, -0.4951332726959618],
        [-1.280395790183932, 1.034361447937539, -0.6228172290892207, 0.37173745510905293, -0.49513327295483545],
        [-1.1815264023575927, 0.9614992580490433, -0.6473812959393795, 0.5191332779624971, -0.49513327308905647],
        [-1.0496159578286544, 0.8582463908633253, -0.680886043111183, 0.695991190185105, -0.49513327317208256],
        [-0.8801158350151742, 0.7145756248992513, -0.7253292029198319, 0.9158392363006652, -0.4951332731217425],
        [-0.6954657086556125, 0.5423554721343762, -0.7758342547564703, 0.9158392417751445, -0.4951332723676707],
        [-0.5203475378626091, 0.3626630260884346, -0.8181781872598268, 0.9042608476456023, -0.3581872028770246],
        [-0.3532777156433132, 0.17853416218295148, -0.8482274192779137, 0.8992161756479077, -0.27216321913271974],
        [-0.19218070688582398, -0.008674460384938965, -0.8714603798582364, 0.8922835153750863, -0.22512059590367225],
        [-0.0368414113305783, -0.19717526766189805, -0.891356155329523, 0.8794712206355145, -0.20777526779971936],
        [0.11197377532728257, -0.3850057403386848, -0.9102653848886965, 0.8587542586735413, -0.21205896204951838],
        [0.25293499112835294, -0.5700549983716897, -0.929650772969257, 0.8285880992040902, -0.23066482536563754],
        [0.3843455362679718, -0.7498791236507446, -0.9501624916454383, 0.7869482397093234, -0.256953183973134],
        [0.5042176200602522, -0.9213640126401633, -0.971679279711077, 0.7307056857995279, -0.28503169285753227],
        [0.6102724898127646, -1.0802966615087393, -0.9933612948330661, 0.6552276333394396, -0.30999561150084265],
        [0.699868620154407, -1.2208994428241162, -1.0137515427030923, 0.5541108846394984, -0.3283614332011971],
        [0.7698134895586541, -1.3353694196263441, -1.030952579620674, 0.41893598370956986, -0.3386843480904325],
        [0.8159657075106089, -1.4134374849953397, -1.0428457424303093, 0.23888221636463938, -0.34224735959286556],
        [0.8324945533381275, -1.4419228634059948, -1.0471975511965976, 0.0, -0.34359761960844204],
    ],
    U=[
        [0.44135736020842287, -3.653615389440842e-07],
        [0.43827896546914763, -2.753576535413124e-09],
        [0.46855259078090405, -9.388836169143218e-10],
        [0.5345638756048692, -4.867931194544392e-10],
        [0.6414147236802019, -3.0111932938230123e-10],
        [0.79732804696524, 1.8257357322095218e-10],
        [1.9854859618577805e-08, 2.73486998646276e-09],
        [-0.04199163291046696, 0.49666551081011934],
        [-0.018295629915466596, 0.3119851923514228],
        [-0.02514284098259887, 0.17061058113861582],
        [-0.04646664865070391, 0.0629067068452115],
        [-0.07513468999191475, -0.015535774030674404],
        [-0.10940431544307871, -0.06747831932320869],
        [-0.1510162515033656, -0.09534060455909839],
        [-0.20397618465172118, -0.10183298441584528],
        [-0.2737380168372273, -0.09053722719972018],
        [-0.3667224757413695, -0.06660775480702534],
        [-0.4902419724681964, -0.0374383566933643],
        [-0.6530052062345109, -0.012922057083693933],
        [-0.8663597172330249, -0.00489701954881613],
    ],
)

DEAD_END_02_SEG33 = dict(  # benchmarks/baselines.py smc-ocp, dead-end-02 segment 33 (forward): slack 0.0588 m
    scene='dead-end-02', mode='forward', is_final=False, radius=0.1238428453990831, heading_tol=0.15,
    anchor=[-8.751535363426692, 3.7593302181409203, -3.0316818050036316],
    x_init=[-7.515641340286136, 4.0034266931203115, -2.8057170646939027, 0.0, -0.49513209126408614],
    T=6.428892533345757,
    X=[
        [-7.515641340286136, 4.0034266931203115, -2.8057170646939027, 0.0, -0.49513209126408614],
        [-7.5156413391186465, 4.003426693527886, -2.8057170644500946, -5.7704602556041785e-09, -0.48620050538730747],
        [-7.515641337887815, 4.0034266939575724, -2.8057170641929634, -3.1308501391532346e-10, -0.4951332721300394],
        [-7.548173644541072, 3.992195025230116, -2.8126004086294882, 0.16060334479580887, -0.49513327329149837],
        [-7.7010412573692415, 3.9427339435865507, -2.8447362792864346, 0.589196167299117, -0.4951332733601959],
        [-7.94428355566191, 3.87499446647354, -2.89524133207826, 0.5891961766600571, -0.4951332731507642],
        [-8.158583504135496, 3.8260888902656096, -2.9392068414482897, 0.43661477339503885, -0.4951329924386151],
        [-8.31924579366169, 3.795800544515545, -2.970988097148635, 0.32634454214249775, -0.47024119113926427],
        [-8.440018485184746, 3.77637209371179, -2.99275604740995, 0.2444905845828586, -0.42311435851637175],
        [-8.530949341847325, 3.7634192532558863, -3.007099709944633, 0.1841194265215525, -0.37237396883920115],
        [-8.599835300630215, 3.7544358845781276, -3.0165075539560364, 0.14005543974275755, -0.3265082623061419],
        [-8.652478291418637, 3.7479874539513687, -3.0227694547511677, 0.10743612488593733, -0.28896435713976015],
        [-8.692716555104697, 3.743271694034451, -3.027012524249957, 0.08161830254570648, -0.2608819419995234],
        [-8.722477285342174, 3.739890342137109, -3.0298708550916174, 0.05815172374141344, -0.2424206820104308],
        [-8.741800268628321, 3.737739741370385, -3.031620145640869, 0.03257445894666396, -0.2333474074533593],
        [-8.748738924384849, 3.7369757465571887, -3.032234560458978, 0.0, -0.2332635822747587],
    ],
    U=[
        [-1.3463747618800558e-08, 0.020839326129374315],
        [1.2733222966755294e-08, -0.020842081345647235],
        [0.37472242134041356, -2.7099320110966484e-09],
        [0.9999999695443971, -1.6028604196341907e-10],
        [2.1841074068244062e-08, 4.886489125105199e-10],
        [-0.3560054919288412, 6.549613878756359e-07],
        [-0.2572843549967647, 0.05807796872462464],
        [-0.19098302811273443, 0.10995711713945444],
        [-0.14085899962760215, 0.11838832913036185],
        [-0.10281083379243232, 0.10701463657145523],
        [-0.07610793310625003, 0.08759806989839229],
        [-0.06023857656774705, 0.06552236250994814],
        [-0.05475261567047168, 0.04307412177143089],
        [-0.059677303659340604, 0.021169916536834185],
        [-0.07600327453317633, 0.0001955823141207754],
    ],
)


def _required(scene, x_init):
    c0 = clearance_matrix(scene, np.asarray(x_init, dtype=float)[None, :3])[0]
    return np.minimum(OPT.d_safe, np.maximum(c0, 0.0)) - OPT.slack_tol


def _exact_sweep_hits(scene, X, U, T):
    """The validator's exact sweep of the knot intervals (as ``parkmind.validation.validate``)."""
    N = len(U)
    dt = np.full(N, T / N)
    n = np.maximum(1, np.ceil(dt / 0.02)).astype(int)
    end = rk4_lockstep(X[:-1], U, dt / n, n, VEH.wheelbase)
    mismatch = X[1:, :3] - end[:, :3]
    return sweep(scene, Motion(np.arange(N), X[:-1], U, dt, None, mismatch))


@pytest.mark.parametrize("case", [ANGLED_02_SEG3, DEAD_END_02_SEG33], ids=["angled-02", "dead-end-02"])
def test_formerly_missed_inter_knot_contact_is_caught(case):
    scene = builtin_scene(case["scene"])
    X, U, T = np.array(case["X"]), np.array(case["U"]), case["T"]
    N = len(U)
    times = np.linspace(0.0, T, N + 1)
    required = _required(scene, case["x_init"])
    # what the segment OCP checked: d_safe at the knots, no overlap at 3 poses between knots - clean
    knots, _ = collision_violations(scene, X[1:, :3], required, np.arange(1, N + 1), times[1:], between=False)
    poses, owner, at = sweep_poses(X, U, T / N, VEH.wheelbase, "rk4", 1, OPT.check_substeps)
    between, _ = collision_violations(scene, poses, -OPT.overlap_tol, owner, at, between=True)
    assert knots == [] and between == []
    # what the validator sees: contact between two knots
    hits = _exact_sweep_hits(scene, X, U, T)
    assert len(hits.row) > 0
    hit_obstacles = set(hits.target.tolist())
    # the interval check: the hull of that interval's footprints is within d_safe of the obstacle
    found = interval_violations(scene, X, required, times, U=U, dt=T / N)
    assert found and {v.kind for v in found} == {"obstacle"}
    flagged = {v.obstacle: v for v in found}
    assert hit_obstacles <= set(flagged)
    for j in hit_obstacles:
        v = flagged[j]
        assert v.step - 1 in set(hits.row.tolist()) | set((hits.row + 1).tolist())  # the colliding interval
        assert v.clearance < 0.005 and v.amount > OPT.d_safe - OPT.slack_tol - 0.005
        assert "hull of the footprints" in v.detail


def _corridor():
    return Scene.build(name="corridor", workspace=[[0, 0], [30, 0], [30, 6], [0, 6]],
                       obstacles=[[[8, 4.2], [20, 4.2], [20, 6], [8, 6]]], start=[2, 3, 0], goal=[25, 3, 0],
                       vehicle=VEH)


def test_a_clear_straight_run_passes_and_its_hulls_contain_the_footprints():
    scene = _corridor()
    xs = np.arange(2.0, 24.0, 0.25)
    X = np.column_stack([xs, np.full_like(xs, 3.0), np.zeros_like(xs), np.full_like(xs, 1.0), np.zeros_like(xs)])
    U = np.zeros((len(xs) - 1, 2))
    assert interval_violations(scene, X, OPT.d_safe, U=U, dt=0.25) == []
    hulls = interval_hulls(VEH, X[:, :3])
    fps = shapely.polygons(footprint_corners(VEH, X[:, :3]))
    assert np.all(shapely.covers(hulls, fps[:-1])) and np.all(shapely.covers(hulls, fps[1:]))
    obst, bound, _ = interval_clearance(scene, X[:, :3])
    upper = 3.0 + VEH.half_width  # the car's left side
    assert obst[:, 0].min() == pytest.approx(4.2 - upper, abs=1e-9)
    # nearest wall: the rear bumper at the first knot to x = 0, or the right side to y = 0
    assert bound.min() == pytest.approx(min(2.0 - VEH.rear_overhang, 3.0 - VEH.half_width), abs=1e-9)


def test_a_hull_cutting_an_obstacle_corner_is_flagged_although_both_knots_are_clear():
    # two knots 0.4 rad apart: a small post in the hull's wedge between the two footprints, where
    # it keeps more than d_safe from both knots
    X = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.4]])
    fps = shapely.polygons(footprint_corners(VEH, X))
    wedge = interval_hulls(VEH, X)[0].difference(shapely.union(fps[0], fps[1]))
    gx, gy = np.meshgrid(np.linspace(-3, 6, 181), np.linspace(-3, 6, 181))
    pts = shapely.points(np.column_stack([gx.ravel(), gy.ravel()]))
    pts = pts[shapely.contains(wedge, pts)]
    gap = np.minimum(shapely.distance(pts, fps[0]), shapely.distance(pts, fps[1]))
    c = np.asarray(shapely.get_coordinates(pts[int(np.argmax(gap))]))[0]
    assert gap.max() > OPT.d_safe + 0.02
    post = c + 0.01 * np.array([[1.0, 0.0], [-0.5, 0.87], [-0.5, -0.87]])
    scene = Scene.build(name="post", workspace=[[-10, -10], [20, -10], [20, 10], [-10, 10]], obstacles=[post.tolist()],
                        start=[-5, 5, 0], goal=[5, 5, 0], vehicle=VEH)
    assert shapely.distance(fps, scene.obstacles[0]).min() > OPT.d_safe  # both knots clear
    found = interval_violations(scene, X, OPT.d_safe)
    assert len(found) == 1 and found[0].kind == "obstacle" and found[0].obstacle == 0 and found[0].clearance < 0.0
    assert found[0].step == 1 and "overlaps obstacles[0]" in found[0].detail


def test_a_hull_leaving_a_nonconvex_workspace_between_inside_knots_is_flagged():
    # L-shaped workspace: both footprints inside, the hull cuts the inner (reflex) corner at (10, 10)
    scene = Scene.build(name="L", workspace=[[0, 0], [20, 0], [20, 30], [10, 30], [10, 10], [0, 10]], obstacles=[],
                        start=[4, 5, 0], goal=[15, 25, math.pi / 2], vehicle=VEH)
    X = np.array([[6.0, 8.5, 0.0], [14.0, 14.0, math.pi / 2]])
    fps = shapely.polygons(footprint_corners(VEH, X))
    assert np.all(shapely.covered_by(fps, scene.workspace))
    found = interval_violations(scene, X, OPT.d_safe)
    assert len(found) == 1 and found[0].kind == "boundary" and found[0].clearance < 0.0


def test_wide_steering_swings_raise_the_need_to_the_excursion_bound():
    # lock to lock (0.98 rad at the 0.7 rad/s limit) within one 0.6 m interval, 0.2 m from a wall
    scene = _corridor()
    y = 4.2 - VEH.half_width - 0.2
    dt = 2.0 * VEH.max_steer / VEH.max_steer_rate
    X = np.array([[10.0, y, 0.0, 0.6 / dt, -VEH.max_steer], [10.6, y, 0.0, 0.6 / dt, VEH.max_steer]])
    U = np.array([[0.0, VEH.max_steer_rate]])
    e = excursion_bound(VEH, X, U, dt)[0]
    assert e > 0.2 > OPT.d_safe
    assert interval_violations(scene, X, OPT.d_safe) == []  # the margin alone is met
    found = interval_violations(scene, X, OPT.d_safe, U=U, dt=dt)
    assert len(found) == 1 and found[0].obstacle == 0 and found[0].amount == pytest.approx(e - 0.2)
    assert "may leave the hull by up to" in found[0].detail


@settings(max_examples=150, deadline=None, derandomize=True)
@given(
    v0=st.floats(-2.0, 2.0), a=st.floats(-1.5, 1.5), delta0=st.floats(-0.5, 0.5), omega=st.floats(-0.7, 0.7),
    dt=st.floats(0.02, 0.8), theta=st.floats(-math.pi, math.pi),
)
def test_excursion_bound_covers_the_true_sweep(v0, a, delta0, omega, dt, theta):
    x0 = np.array([1.0, -2.0, theta, v0, delta0])
    u = np.array([a, omega])
    if abs(delta0 + omega * dt) > VEH.max_steer:
        return
    x1 = step(x0, u, dt, VEH.wheelbase, substeps=50)
    X = np.vstack([x0, x1])
    hull = interval_hulls(VEH, X[:, :3])[0]
    bound = excursion_bound(VEH, X, u[None, :], dt)[0]
    z = x0
    worst = 0.0
    for _ in range(80):
        z = step(z, u, dt / 80, VEH.wheelbase, substeps=4)
        corners = footprint_corners(VEH, z[:3])
        worst = max(worst, float(np.max(shapely.distance(hull, shapely.points(corners)))))
    assert worst <= bound + 1e-9
