"""Closed-loop execution of a reference trajectory: Stanley--PID tracking of the kinematic bicycle.

One run (:func:`simulate`):

1. split the reference into gear segments (:mod:`parkmind.control.reference`), by default also
   where the reference stops in gear, and build a speed profile for each
   (:mod:`parkmind.control.speed_profile`);
2. start at rest (``v = 0``) at the reference's first pose (plus any initial-offset disturbance)
   with the reference's first steering angle (clipped to the steering limit);
3. every ``dt``: project the rear axle on the current segment (progress, errors) and, in forward
   driving, the front axle on the front-axle path; Stanley steering
   (:mod:`parkmind.control.stanley`) sets the steering-rate command
   ``(delta_cmd - delta) / dt``; the PID (:mod:`parkmind.control.pid`) tracks the profile speed
   at the projection; the actuators saturate (:mod:`parkmind.control.plant`); RK4 integrates;
4. the exact footprint of every new state is checked against the obstacles and the workspace
   (shapely via :func:`parkmind.geometry.in_cfree`); the first violation is recorded
   (:class:`~parkmind.control.result.Collision`) and, by default, ends the run.

Each segment runs through three phases: ``align`` (at rest, brakes held, until the
steering is within ``align_tolerance`` of the Stanley command, so the car steers at standstill
before moving off), ``track`` (until the along-track distance of the rear axle to the segment
end is at most ``stop_distance``, or negative after an overshoot), ``stop`` (full braking until
``v = 0``). Then the next segment starts; after the last one the run is finished and judged
against the scene goal with the paper's tolerances (0.50 m, 10 deg). A run that has not finished
by the time limit ``TIME_LIMIT_FACTOR * (profile duration) + TIME_LIMIT_MARGIN`` is a timeout.
The time limit (also a given one) is at most ``MAX_SIMULATED_TIME`` (1800 s): the work of one run
is bounded whatever the reference (a reference of 2e5 knots over kilometres ends as a timeout).
"""

from __future__ import annotations

import math

import numpy as np

from parkmind.control.disturbances import Disturbances
from parkmind.control.outcome import final_outcome, violation
from parkmind.control.params import ControllerParams
from parkmind.control.pid import PID
from parkmind.control.plant import saturate, step
from parkmind.control.reference import SegmentPath, gear_segments
from parkmind.control.result import (
    MAX_SIMULATED_TIME,
    Collision,
    SimulationResult,
)
from parkmind.control.speed_profile import speed_profile
from parkmind.control.stanley import stanley_steering
from parkmind.errors import ParkmindError
from parkmind.geometry import in_cfree
from parkmind.kinematics import model_for, require
from parkmind.scene.pose import wrap_angle
from parkmind.scene.scene import Scene
from parkmind.trajectory import Trajectory

TIME_LIMIT_FACTOR = 3.0  # [-] times the duration of the speed profiles
TIME_LIMIT_MARGIN = 10.0  # [s] plus this (alignment at standstill, start-up, stops)
CONTACT_TIME_TOL = 1e-4  # [s] bisection tolerance of Collision.contact_time

ALIGN, TRACK, STOP, DONE = "align", "track", "stop", "done"


def _contact_time(scene: Scene, t0: float, state0, a: float, w: float, dt: float, plant_kw: dict) -> float:
    """First time in ``(t0, t0 + dt]`` at which the integrated footprint leaves C_free (bisection)."""
    lo, hi = 0.0, dt
    while hi - lo > CONTACT_TIME_TOL:
        mid = 0.5 * (lo + hi)
        z = step(state0, a, w, dt=mid, **plant_kw)
        if in_cfree(scene, z[:3]):
            lo = mid
        else:
            hi = mid
    return t0 + hi


def _start_state(reference: Trajectory, offset, max_steer: float):
    x, y, th = float(reference.x[0]), float(reference.y[0]), float(reference.theta[0])
    lon, lat, dth = offset
    c, s = math.cos(th), math.sin(th)
    delta0 = min(max(float(reference.delta[0]), -max_steer), max_steer)
    return (x + c * lon - s * lat, y + s * lon + c * lat, th + dth, 0.0, delta0)


def simulate(
    scene: Scene,
    reference: Trajectory,
    params: ControllerParams = ControllerParams(),
    disturbances: Disturbances | None = None,
    *,
    plan_validated: bool = True,
    stop_on_collision: bool = True,
    time_limit: float | None = None,
) -> SimulationResult:
    """Track ``reference`` (local frame of ``scene``) in closed loop; see the module docstring.

    ``plan_validated`` is whether the reference passed the trajectory validator (closed-loop
    success requires it; the run is simulated either way). ``stop_on_collision=False`` keeps
    driving after the first violation (still counted once, status unchanged). ``time_limit`` [s]
    overrides the default limit; either is capped at ``MAX_SIMULATED_TIME``.
    """
    vehicle = scene.vehicle
    if model_for(vehicle).tracking == "unicycle":  # the robot: rotate in place, then track (control.unicycle)
        from parkmind.control.unicycle import simulate_unicycle

        return simulate_unicycle(scene, reference, disturbances=disturbances, plan_validated=plan_validated,
                                 stop_on_collision=stop_on_collision, time_limit=time_limit)
    require(vehicle, "the Stanley-PID closed-loop simulation", supported=("bicycle",))
    if len(reference) == 0:
        raise ParkmindError("cannot simulate an empty reference trajectory")
    dist = disturbances if disturbances is not None else Disturbances()
    rng = dist.rng()
    L, dt, max_steer = vehicle.wheelbase, params.dt, vehicle.max_steer
    cap = min(params.cruise_speed, vehicle.max_speed)

    segments = gear_segments(reference, split_at_stops=params.stop_at_reference_stops)
    paths = [SegmentPath.from_reference(reference, a, b, d, L) for a, b, d in segments]
    profiles = [speed_profile(p, params, vehicle) for p in paths]
    if time_limit is None:
        time_limit = TIME_LIMIT_FACTOR * sum(p.duration() for p in profiles) + TIME_LIMIT_MARGIN
    time_limit = min(float(time_limit), MAX_SIMULATED_TIME)
    n_max = int(math.ceil(time_limit / dt - 1e-9))
    plant_kw = dict(substeps=params.substeps, wheelbase=L, max_steer=max_steer, bias=dist.steering_bias)

    state = _start_state(reference, dist.draw_initial_offset(rng), max_steer)
    pid = PID(params.kp, params.ki, params.kd, dt)
    seg, phase = 0, (ALIGN if paths else DONE)
    rear_idx = ctrl_idx = 0
    collision: Collision | None = None
    if not in_cfree(scene, state[:3]):
        kind, j, depth = violation(scene, state[:3])
        collision = Collision(0.0, kind, j, tuple(state[:3]), depth, 0.0)  # type: ignore[arg-type]

    rec_state, rec_ctrl, rec_seg, rec_err = [], [], [], []
    k = 0
    while True:
        x, y, th, v, d = state
        if phase == STOP and v == 0.0:
            if seg == len(paths) - 1:
                phase = DONE
            else:
                seg, phase, rear_idx, ctrl_idx = seg + 1, ALIGN, 0, 0
                pid.reset()
        if paths:
            path = paths[seg]
            pr = path.project(x, y, rear_idx, params.search_window)
            rear_idx = pr.index
            rec_err.append((pr.cross_track, wrap_angle(th - pr.theta)))
        else:
            rec_err.append((0.0, 0.0))
        rec_state.append(state)
        rec_seg.append(seg)
        if phase == DONE or (collision is not None and stop_on_collision) or k >= n_max:
            break

        direction = path.direction
        if direction > 0:
            pc = path.project(x + L * math.cos(th), y + L * math.sin(th), ctrl_idx, params.search_window, front=True)
            ctrl_idx = pc.index
        else:
            pc = pr
        delta_cmd = stanley_steering(
            direction=direction,
            cross_track=pc.cross_track,
            theta=th,
            theta_ref=pc.theta,
            speed=v,
            gain=params.stanley_gain,
            softening=params.stanley_softening,
            delta_ff=pc.delta if params.steering_feedforward else 0.0,
            reverse_heading_gain=params.reverse_heading_gain,
        )
        delta_cmd = min(max(delta_cmd, -max_steer), max_steer)
        w_cmd = (delta_cmd - d) / dt

        to_go = path.length - pr.s
        if phase == ALIGN and abs(delta_cmd - d) <= params.align_tolerance:
            phase = TRACK
        if phase == TRACK and to_go <= params.stop_distance:
            phase = STOP
        if phase == TRACK:
            v_t, a_ff = profiles[seg].target(pr.s)
            ff = direction * a_ff if params.speed_feedforward else 0.0
            a_cmd = pid.update(direction * v_t - v, feedforward=ff, limit=params.max_accel)
        else:  # align (hold the brakes) or stop (full braking); the plant stops at v = 0
            a_cmd = -direction * params.max_accel
        if dist.accel_noise_std > 0.0:
            a_cmd += dist.accel_noise_std * rng.standard_normal()
        if dist.steer_rate_noise_std > 0.0:
            w_cmd += dist.steer_rate_noise_std * rng.standard_normal()
        a, w = saturate(
            v, d, a_cmd, w_cmd,
            direction=direction, dt=dt, max_accel=params.max_accel,
            max_steer_rate=params.max_steer_rate, max_steer=max_steer, speed_cap=cap,
        )  # fmt: skip
        rec_ctrl.append((a, w))

        nx, ny, nth, nv, nd = step(state, a, w, dt=dt, **plant_kw)
        lo, hi = (0.0, cap) if direction > 0 else (-cap, 0.0)
        new_state = (nx, ny, nth, min(max(nv, lo), hi), min(max(nd, -max_steer), max_steer))
        k += 1
        if collision is None and not in_cfree(scene, new_state[:3]):
            kind, j, depth = violation(scene, new_state[:3])
            t_contact = _contact_time(scene, (k - 1) * dt, state, a, w, dt, plant_kw)
            collision = Collision(k * dt, kind, j, tuple(new_state[:3]), depth, t_contact)  # type: ignore[arg-type]
        state = new_state

    records = (rec_state, rec_ctrl, rec_seg, rec_err)
    return _result(scene, records, collision, phase, plan_validated, dt, time_limit, len(paths))


def _result(scene, records, collision, phase, plan_validated, dt, time_limit, n_seg) -> SimulationResult:
    rec_state, rec_ctrl, rec_seg, rec_err = records
    st = np.asarray(rec_state, dtype=float).reshape(-1, 5)
    n = len(st)
    ctrl = np.asarray(rec_ctrl, dtype=float).reshape(-1, 2)
    if len(ctrl) < n:  # Trajectory convention: the last control repeats the previous one
        pad = ctrl[-1:] if len(ctrl) else np.zeros((1, 2))
        ctrl = np.vstack([ctrl, np.repeat(pad, n - len(ctrl), axis=0)])
    err = np.asarray(rec_err, dtype=float).reshape(-1, 2)
    status, message, pos_err, head_err = final_outcome(scene, st[-1, :3], collision, phase == DONE, time_limit)
    seg = np.asarray(rec_seg, dtype=int)
    completed = n_seg if phase == DONE else int(seg[-1]) if n_seg else 0
    lat, head = err[:, 0], err[:, 1]
    return SimulationResult(
        success=bool(plan_validated and status == "reached"),
        status=status,  # type: ignore[arg-type]
        plan_validated=bool(plan_validated),
        t=dt * np.arange(n),
        x=st[:, 0], y=st[:, 1], theta=st[:, 2], v=st[:, 3], delta=st[:, 4],
        a=ctrl[:, 0], steer_rate=ctrl[:, 1], segment=seg,
        lateral_error=lat, heading_error=head,
        final_position_error=pos_err,
        final_heading_error_deg=head_err,
        max_lateral_error=float(np.max(np.abs(lat))),
        rms_lateral_error=float(np.sqrt(np.mean(lat**2))),
        max_heading_error_deg=float(math.degrees(np.max(np.abs(head)))),
        rms_heading_error_deg=float(math.degrees(np.sqrt(np.mean(head**2)))),
        collision=collision,
        duration=float(dt * (n - 1)),
        time_limit=float(time_limit),
        segments_total=n_seg,
        segments_completed=completed,
        message=message,
    )  # fmt: skip
