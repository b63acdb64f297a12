"""Property: whatever the reference and the disturbances, the executed controls and states stay
within the actuator limits, and the recorded controls are the ones that were integrated."""

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from parkmind.control import STATUSES, ControllerParams, Disturbances, simulate
from parkmind.control.reference import gear_segments
from parkmind.scene.vehicle import SEDAN

P = ControllerParams()
TOL = 1e-12

piece = st.tuples(
    st.sampled_from([-0.5, -0.3, -0.15, 0.15, 0.3, 0.5]),  # [m/s] (above the cap too)
    st.floats(-0.45, 0.45),  # [rad] within max_steer = 0.495
    st.floats(1.5, 5.0),  # [s]
)
disturbance = st.builds(
    Disturbances,
    initial_offset=st.tuples(st.floats(-0.2, 0.2), st.floats(-0.2, 0.2), st.floats(-0.1, 0.1)),
    steering_bias=st.floats(-0.05, 0.05),
    accel_noise_std=st.floats(0.0, 0.8),
    steer_rate_noise_std=st.floats(0.0, 0.8),
    seed=st.integers(0, 2**16),
)


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(pieces=st.lists(piece, min_size=1, max_size=3), dist=disturbance)
def test_executed_controls_respect_every_limit(make_reference, make_scene, pieces, dist):
    ref = make_reference(pieces)
    r = simulate(make_scene(ref), ref, disturbances=dist)
    cap = min(P.cruise_speed, SEDAN.max_speed)
    assert np.all(np.abs(r.a) <= P.max_accel + TOL)
    assert np.all(np.abs(r.steer_rate) <= P.max_steer_rate + TOL)
    assert np.all(np.abs(r.delta) <= SEDAN.max_steer + TOL)
    assert np.all(np.abs(r.v) <= cap + TOL)
    np.testing.assert_allclose(np.diff(r.v), r.a[:-1] * P.dt, atol=1e-12)
    np.testing.assert_allclose(np.diff(r.delta), r.steer_rate[:-1] * P.dt, atol=1e-12)
    # the gear of every knot is the direction of the segment being tracked
    directions = np.array([d for _, _, d in gear_segments(ref)])
    assert np.all(r.v * directions[r.segment] >= 0.0)
    assert r.status in STATUSES and r.success == (r.status == "reached")
