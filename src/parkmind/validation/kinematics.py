"""The validator's own integrator (deliberately independent of :mod:`parkmind.ocp.model`).

Each knot interval ``k -> k+1`` of a trajectory is re-integrated from the stored knot state
``[x, y, theta, v, delta]`` with the stored zero-order-hold controls ``[a, steer_rate]`` by classic
Runge-Kutta 4 with small substeps, for all intervals at once ("lockstep": row ``m`` takes
``n[m]`` steps of size ``h[m]``). Bicycle model (paper eq. 7)::

    x' = v cos(theta), y' = v sin(theta), theta' = v tan(delta) / L, v' = a, delta' = steer_rate

For a differential-drive robot the trajectory has no steering; ``yaw_rate`` (one constant per
row) replaces ``v tan(delta) / L`` and ``delta`` is carried along unchanged.
"""

from __future__ import annotations

import numpy as np


def _rhs(z: np.ndarray, u: np.ndarray, wheelbase: float, yaw_rate: np.ndarray | None) -> np.ndarray:
    theta, v, delta = z[:, 2], z[:, 3], z[:, 4]
    out = np.empty_like(z)
    out[:, 0] = v * np.cos(theta)
    out[:, 1] = v * np.sin(theta)
    if yaw_rate is None:
        out[:, 2] = v * np.tan(delta) / wheelbase
        out[:, 4] = u[:, 1]
    else:
        out[:, 2] = yaw_rate
        out[:, 4] = 0.0
    out[:, 3] = u[:, 0]
    return out


def rk4_lockstep(
    state0: np.ndarray,
    controls: np.ndarray,
    h: np.ndarray,
    n: np.ndarray,
    wheelbase: float,
    *,
    yaw_rate: np.ndarray | None = None,
    record: bool = False,
):
    """Integrate ``M`` independent rows: row ``m`` starts at ``state0[m]`` (5,), holds
    ``controls[m]`` (2,) and takes ``n[m] >= 0`` RK4 steps of ``h[m]`` seconds.

    Returns the final states ``(M, 5)``; with ``record=True`` also ``(row, step, states)``: every
    intermediate state including step 0, ordered by row then step (``sum(n) + M`` entries).
    """
    z = np.array(state0, dtype=float, copy=True)
    u = np.asarray(controls, dtype=float)
    h = np.asarray(h, dtype=float)
    n = np.asarray(n, dtype=int)
    yr = None if yaw_rate is None else np.asarray(yaw_rate, dtype=float)
    rows, steps, states = [np.arange(len(z))], [np.zeros(len(z), dtype=int)], [z.copy()]
    for j in range(int(n.max(initial=0))):
        act = np.nonzero(n > j)[0]
        za, ua, ha = z[act], u[act], h[act][:, None]
        ya = None if yr is None else yr[act]
        k1 = _rhs(za, ua, wheelbase, ya)
        k2 = _rhs(za + 0.5 * ha * k1, ua, wheelbase, ya)
        k3 = _rhs(za + 0.5 * ha * k2, ua, wheelbase, ya)
        k4 = _rhs(za + ha * k3, ua, wheelbase, ya)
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
