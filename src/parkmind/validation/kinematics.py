"""The validator's own integrator (independent of :mod:`parkmind.ocp`).

Each knot interval ``k -> k+1`` of a trajectory is re-integrated from the stored knot state with
the stored zero-order-hold controls by classic Runge-Kutta 4 with small substeps, for all
intervals at once ("lockstep": row ``m`` takes ``n[m]`` steps of size ``h[m]``). The right-hand
side is the vehicle's kinematic model (:meth:`parkmind.kinematics.KinematicModel.rhs_batch`;
the car: paper eq. 7, ``x' = v cos(theta), y' = v sin(theta), theta' = v tan(delta) / L,
v' = a, delta' = steer_rate``; the robot: ``theta' = omega, omega' = yaw_accel``). Only the
model's equations are shared with the OCP; the integration, step sizes and tolerances are the
validator's own.
"""

from __future__ import annotations

import numpy as np

from parkmind.kinematics import Bicycle, KinematicModel


def rk4_lockstep(
    state0: np.ndarray,
    controls: np.ndarray,
    h: np.ndarray,
    n: np.ndarray,
    model: KinematicModel | float,
    params=None,
    *,
    record: bool = False,
):
    """Integrate ``M`` independent rows: row ``m`` starts at ``state0[m]`` (nx,), holds
    ``controls[m]`` (nu,) and takes ``n[m] >= 0`` RK4 steps of ``h[m]`` seconds under ``model``
    with ``params`` (a number ``model`` is the car's wheelbase).

    Returns the final states ``(M, nx)``; with ``record=True`` also ``(row, step, states)``: every
    intermediate state including step 0, ordered by row then step (``sum(n) + M`` entries).
    """
    if not isinstance(model, KinematicModel):
        model, params = Bicycle(), (float(model),)
    z = np.array(state0, dtype=float, copy=True)
    u = np.asarray(controls, dtype=float)
    h = np.asarray(h, dtype=float)
    n = np.asarray(n, dtype=int)
    f = lambda zz, uu: model.rhs_batch(zz, uu, params)  # noqa: E731
    rows, steps, states = [np.arange(len(z))], [np.zeros(len(z), dtype=int)], [z.copy()]
    for j in range(int(n.max(initial=0))):
        act = np.nonzero(n > j)[0]
        za, ua, ha = z[act], u[act], h[act][:, None]
        k1 = f(za, ua)
        k2 = f(za + 0.5 * ha * k1, ua)
        k3 = f(za + 0.5 * ha * k2, ua)
        k4 = f(za + ha * k3, ua)
        z[act] = za + (ha / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        if record:
            rows.append(act)
            steps.append(np.full(len(act), j + 1))
            states.append(z[act].copy())
    if not record:
        return z
    row, step, st = np.concatenate(rows), np.concatenate(steps), np.concatenate(states)
    order = np.lexsort((step, row))
    return z, (row[order], step[order], st[order])
