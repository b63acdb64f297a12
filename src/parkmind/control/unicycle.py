"""Closed-loop tracking for the differential-drive robot (``DiffDrive``, ``tracking = "unicycle"``).

Time-indexed tracking of the reference with a *reference clock* ``tau`` that may pause:

1. at every control period the reference state at ``tau`` (linear interpolation of the knots:
   ``x_r, y_r, theta_r, v_r, omega_r``) gives the error in the robot frame,
   ``e_x, e_y = R(-theta) (p_r - p)``, ``e_theta = wrap(theta_r - theta)``;
2. **rotate in place** while ``|e_theta| > rotate_threshold``: the clock stops, ``v = 0`` and
   ``omega = k_rotate e_theta`` (then the reference resumes where it was);
3. otherwise **track** (Kanayama et al., 1990): ``v = v_r cos(e_theta) + k_x e_x``,
   ``omega = omega_r + v_r k_y e_y + |v_r| k_theta sin(e_theta) + k_heading e_theta`` (``|v_r|``:
   the heading term stays stabilising in reverse; the last term keeps the heading during the
   reference's own rotations in place, where ``v_r = 0``);
   the clock advances by ``dt``;
4. at the end of every plan segment (a stop of the reference) the clock waits until the robot is
   within ``settle_position`` of the stop and slower than ``settle_speed``;
5. after the reference's end the robot regulates to its last knot until it is within
   ``finish_position`` / ``finish_heading`` and at rest (or the time limit).

Commands become the plant's controls ``a = (v_cmd - v) / dt``, ``yaw_accel = (omega_cmd -
omega) / dt``, saturated by the vehicle's (and the controller's) acceleration limits; ``v`` and
``omega`` are clipped to the speed and yaw-rate limits (and ``v`` to the controller's cruise
speed); the model's RK4 integrates. Every new pose's exact footprint is checked against O and W.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from parkmind.control.disturbances import Disturbances
from parkmind.control.outcome import final_outcome, violation
from parkmind.control.result import (
    MAX_SIMULATED_TIME,
    Collision,
    SimulationResult,
)
from parkmind.errors import ParkmindError
from parkmind.geometry import in_cfree
from parkmind.kinematics import require
from parkmind.scene.pose import wrap_angle
from parkmind.scene.scene import Scene
from parkmind.trajectory import Trajectory

TIME_LIMIT_FACTOR = 3.0  # [-] times the reference duration
TIME_LIMIT_MARGIN = 10.0  # [s]


@dataclass(frozen=True)
class UnicycleParams:
    """Gains and limits of the unicycle tracker (SI units)."""

    dt: float = 0.05  # [s] control period
    k_x: float = 1.5  # [1/s] along-track gain
    k_y: float = 4.0  # [1/m^2]... (times v_r: [1/s]) cross-track gain
    k_theta: float = 2.0  # [1/m] (times v_r) heading gain
    k_heading: float = 1.0  # [1/s] heading gain independent of the speed
    k_rotate: float = 2.0  # [1/s] rotation-in-place gain
    rotate_threshold: float = math.radians(20.0)  # [rad] heading error that stops the reference and rotates
    cruise_speed: float | None = None  # [m/s] speed cap; None: the vehicle's max_speed (a lower cap makes the robot lag and cut corners)
    accel_share: float = 0.9  # [-] share of the vehicle's acceleration limits the controller uses
    settle_position: float = 0.02  # [m] at a segment end the reference waits until the robot is this close along its heading
    settle_speed: float = 0.02  # [m/s] ... and this slow
    max_wait: float = 3.0  # [s] ... or at most this long
    finish_position: float = 0.02  # [m]
    finish_heading: float = math.radians(1.0)  # [rad]
    substeps: int = 4  # RK4 steps per control period


def _reference_at(ref: Trajectory, tau: float) -> np.ndarray:
    t = ref.t
    cols = (ref.x, ref.y, np.unwrap(ref.theta), ref.v, ref.omega)
    return np.array([np.interp(tau, t, c) for c in cols])


def simulate_unicycle(
    scene: Scene,
    reference: Trajectory,
    params: UnicycleParams = UnicycleParams(),
    disturbances: Disturbances | None = None,
    *,
    plan_validated: bool = True,
    stop_on_collision: bool = True,
    time_limit: float | None = None,
) -> SimulationResult:
    """Track ``reference`` (a ``diffdrive`` trajectory, local frame) in closed loop (module docstring)."""
    veh = scene.vehicle
    model = require(veh, "the unicycle tracking controller", capability="turns_in_place")
    if reference.kinematics != model.name:
        raise ParkmindError(f"the reference is a {reference.kinematics!r} trajectory; the vehicle is {model.name!r}")
    if len(reference) == 0:
        raise ParkmindError("cannot simulate an empty reference trajectory")
    dist = disturbances if disturbances is not None else Disturbances()
    rng = dist.rng()
    dt = params.dt
    t0, t_end = float(reference.t[0]), float(reference.t[-1])
    if time_limit is None:
        time_limit = TIME_LIMIT_FACTOR * (t_end - t0) + TIME_LIMIT_MARGIN
    time_limit = min(float(time_limit), MAX_SIMULATED_TIME)  # bounded work whatever the reference
    n_max = int(math.ceil(time_limit / dt - 1e-9))
    a_max, alpha_max = params.accel_share * veh.max_accel, params.accel_share * veh.max_yaw_accel
    v_cap = veh.max_speed if params.cruise_speed is None else min(params.cruise_speed, veh.max_speed)
    w_cap = veh.max_yaw_rate
    mparams = model.parameters(veh)

    lon, lat, dth = dist.draw_initial_offset(rng)
    x0, y0, th0 = float(reference.x[0]), float(reference.y[0]), float(reference.theta[0])
    c, s = math.cos(th0), math.sin(th0)
    state = np.array([x0 + c * lon - s * lat, y0 + s * lon + c * lat, th0 + dth, 0.0, 0.0])
    collision: Collision | None = None
    if not in_cfree(scene, state[:3]):
        kind, j, depth = violation(scene, state[:3])
        collision = Collision(0.0, kind, j, tuple(state[:3]), depth, 0.0)  # type: ignore[arg-type]
    change = np.flatnonzero(np.diff(reference.segment) != 0) + 1
    holds = [float(reference.t[i]) for i in change] + [t_end]  # the clock waits at every segment end
    tau, done, k, waited = t0, False, 0, 0.0
    rec_state, rec_ctrl, rec_seg, rec_err = [], [], [], []
    while True:
        ref = _reference_at(reference, tau)
        seg = int(reference.segment[min(int(np.searchsorted(reference.t, tau, side="right")) - 1, len(reference) - 1)])
        dx, dy = ref[0] - state[0], ref[1] - state[1]
        ct, st = math.cos(state[2]), math.sin(state[2])
        e_x, e_y = ct * dx + st * dy, -st * dx + ct * dy
        e_th = float(wrap_angle(ref[2] - state[2]))
        rec_state.append(state.copy())
        rec_seg.append(seg)
        rec_err.append((e_y, -e_th))
        at_rest = abs(state[3]) < 1e-3 and abs(state[4]) < 1e-3
        finished = tau >= t_end - 1e-9 and at_rest and ((abs(e_x) <= params.finish_position and abs(e_th) <= params.finish_heading)
                                                 or waited > params.max_wait)
        if finished:
            done = True
        if done or (collision is not None and stop_on_collision) or k >= n_max:
            break
        hold = next((h for h in holds if h >= tau - 1e-9), t_end)
        waiting = tau >= hold - 1e-9
        v_r, w_r = (0.0, 0.0) if waiting else (ref[3], ref[4])
        if abs(e_th) > params.rotate_threshold:
            v_cmd, w_cmd = 0.0, params.k_rotate * e_th
        else:
            v_cmd = v_r * math.cos(e_th) + params.k_x * e_x
            w_cmd = w_r + v_r * params.k_y * e_y + abs(v_r) * params.k_theta * math.sin(e_th) + params.k_heading * e_th
            waited = waited + dt if waiting else 0.0
            settled = (abs(e_x) <= params.settle_position and abs(state[3]) < params.settle_speed) or waited > params.max_wait
            if not waiting or (settled and hold < t_end):
                tau = (hold if tau + dt > hold - 1e-6 else tau + dt) if not waiting else min(hold + 1e-6, t_end)
        v_cmd = min(max(v_cmd, -v_cap), v_cap)
        w_cmd = min(max(w_cmd, -w_cap), w_cap)
        a = min(max((v_cmd - state[3]) / dt, -a_max), a_max)
        alpha = min(max((w_cmd - state[4]) / dt, -alpha_max), alpha_max)
        if dist.accel_noise_std > 0.0:
            a += dist.accel_noise_std * rng.standard_normal()
        u = np.array([a, alpha])
        rec_ctrl.append(u)
        new = model.step(state, u, dt, mparams, substeps=params.substeps)
        new[3] = min(max(new[3], -veh.max_speed), veh.max_speed)
        new[4] = min(max(new[4], -w_cap), w_cap)
        k += 1
        if collision is None and not in_cfree(scene, new[:3]):
            kind, j, depth = violation(scene, new[:3])
            collision = Collision(k * dt, kind, j, tuple(new[:3]), depth, k * dt)  # type: ignore[arg-type]
        state = new
    return _result(scene, rec_state, rec_ctrl, rec_seg, rec_err, collision, done, plan_validated, dt, time_limit,
                   int(reference.segment.max()) + 1 if len(reference) else 0)


def _result(scene, rec_state, rec_ctrl, rec_seg, rec_err, collision, done, plan_validated, dt, time_limit, n_seg):
    st = np.asarray(rec_state, dtype=float).reshape(-1, 5)
    n = len(st)
    ctrl = np.asarray(rec_ctrl, dtype=float).reshape(-1, 2)
    if len(ctrl) < n:
        pad = ctrl[-1:] if len(ctrl) else np.zeros((1, 2))
        ctrl = np.vstack([ctrl, np.repeat(pad, n - len(ctrl), axis=0)])
    err = np.asarray(rec_err, dtype=float).reshape(-1, 2)
    status, message, pos_err, head_err = final_outcome(scene, st[-1, :3], collision, done, time_limit)
    seg = np.asarray(rec_seg, dtype=int)
    lat, head = err[:, 0], err[:, 1]
    return SimulationResult(
        success=bool(plan_validated and status == "reached"), status=status,  # type: ignore[arg-type]
        plan_validated=bool(plan_validated), t=dt * np.arange(n),
        x=st[:, 0], y=st[:, 1], theta=st[:, 2], v=st[:, 3], delta=st[:, 4], a=ctrl[:, 0], steer_rate=ctrl[:, 1],
        segment=seg, lateral_error=lat, heading_error=head,
        final_position_error=pos_err, final_heading_error_deg=head_err,
        max_lateral_error=float(np.max(np.abs(lat))), rms_lateral_error=float(np.sqrt(np.mean(lat**2))),
        max_heading_error_deg=float(math.degrees(np.max(np.abs(head)))),
        rms_heading_error_deg=float(math.degrees(np.sqrt(np.mean(head**2)))),
        collision=collision, duration=float(dt * (n - 1)), time_limit=float(time_limit), segments_total=n_seg,
        segments_completed=n_seg if done else int(seg[-1]) if n_seg else 0, message=message,
        kinematics="diffdrive",
    )
