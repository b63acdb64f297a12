import math

import pytest

from parkmind.control.pid import PID
from parkmind.control.stanley import stanley_steering

K = dict(gain=0.8, softening=0.1)


def test_forward_signs():
    # on the path, aligned: the feed-forward steering only
    assert stanley_steering(direction=1, cross_track=0.0, theta=0.3, theta_ref=0.3, speed=0.3, delta_ff=0.1, **K) == 0.1
    # left of the path -> steer right; path heading to the left of the car -> steer left
    assert stanley_steering(direction=1, cross_track=0.1, theta=0.0, theta_ref=0.0, speed=0.3, **K) < 0
    assert stanley_steering(direction=1, cross_track=0.0, theta=0.0, theta_ref=0.1, speed=0.3, **K) == pytest.approx(0.1)
    assert stanley_steering(direction=1, cross_track=0.3, theta=0.0, theta_ref=0.0, speed=0.3, **K) == pytest.approx(
        -math.atan(0.8)
    )


def test_reverse_signs():
    # rear axle left of the path (seen in the direction of travel): turning the travel direction
    # right while reversing needs the front wheels to the left
    assert stanley_steering(direction=-1, cross_track=0.1, theta=0.0, theta_ref=0.0, speed=-0.3, **K) > 0
    # car heading rotated counter-clockwise from the reference (theta_e < 0): steer left (delta > 0)
    d = stanley_steering(direction=-1, cross_track=0.0, theta=0.1, theta_ref=0.0, speed=-0.3, reverse_heading_gain=4.0, **K)
    assert d == pytest.approx(0.4)


def test_softening_and_wrap():
    slow = stanley_steering(direction=1, cross_track=0.05, theta=0.0, theta_ref=0.0, speed=0.0, **K)
    assert slow == pytest.approx(-math.atan(0.8 * 0.05 / 0.1))
    wrapped = stanley_steering(direction=1, cross_track=0.0, theta=math.pi - 0.05, theta_ref=-math.pi + 0.05, speed=0.3, **K)
    assert wrapped == pytest.approx(0.1)


def test_pid_terms_and_anti_windup():
    pid = PID(kp=1.5, ki=0.1, kd=0.03, dt=0.05)
    assert pid.update(0.2) == pytest.approx(1.5 * 0.2 + 0.1 * 0.2 * 0.05)  # no derivative on the first step
    out = pid.update(0.1)
    assert out == pytest.approx(1.5 * 0.1 + 0.1 * 0.3 * 0.05 + 0.03 * (0.1 - 0.2) / 0.05)
    pid.reset()
    for _ in range(1000):  # saturated in the direction of the error: the integral stays frozen
        assert pid.update(1.0, limit=0.64) == 0.64
    assert pid.integral == pytest.approx(0.0)
    assert pid.update(-0.01, limit=0.64) < 0  # so it recovers at once
