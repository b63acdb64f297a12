"""The kinematic-model component: what every platform (car, robot, ...) implements.

A :class:`KinematicModel` is a stateless object that describes one planar vehicle model with
state ``[x, y, theta, v, ...]`` (the first four are always the reference-point position [m],
heading [rad] and signed travel speed [m/s]) and a control vector. Every layer takes sizes,
names, bounds and capabilities from it instead of assuming the kinematic bicycle:

* the OCP (:mod:`parkmind.ocp`) builds its NLP from :attr:`nx`, :attr:`nu`, :meth:`rhs`
  (with ``lib=casadi``), :meth:`parameters`, :meth:`state_bounds`, :meth:`control_bounds`,
  :attr:`stage_terms` and picks initial guesses from :attr:`guess_families`;
* :class:`parkmind.trajectory.Trajectory` stores the columns :attr:`state_names` and
  :attr:`control_names`;
* the validator re-integrates with :meth:`rhs` (numpy, batched) and checks :meth:`limits`;
* the metrics use :meth:`curvature` and :meth:`in_place_rotation`;
* controllers and planners ask capabilities (:attr:`turns_in_place`, :attr:`tracking`) and refuse
  with :class:`parkmind.errors.UnsupportedPlatformError` when a platform is not theirs.

Module layer: this package sits at the bottom with ``errors.py`` (numpy only; the vehicle is read
duck-typed), so every other layer may import it. CasADi is never imported here: :meth:`rhs` uses
the ``cos``/``sin``/``tan`` of the backend module passed as ``lib``. See docs/adding-a-platform.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

MODE_SIGN = {"forward": 1, "reverse": -1}  # a segment's mode is the sign of the travel speed v
INTEGRATORS = ("rk4", "euler")


@dataclass(frozen=True)
class Limit:
    """One actuator limit the validator checks: ``|column| <= bound``.

    ``kind`` is the violation kind reported (e.g. ``"steer_limit"``), ``column`` a state or control
    name of the model, ``control`` whether it is a control (checked on live intervals only)."""

    kind: str
    column: str
    bound: float
    unit: str
    control: bool = False
    label: str = ""  # how the limit is spelled in messages (default: the column name)


class KinematicModel:
    """Base class of the vehicle models (see the module docstring and docs/adding-a-platform.md).

    Subclasses set the class attributes and implement :meth:`rhs`, :meth:`parameters`,
    :meth:`state_bounds`, :meth:`control_bounds`, :meth:`limits`, :meth:`max_step_for_budget`,
    :meth:`excursion_bound` and :meth:`curvature`."""

    name: ClassVar[str]  # the ``vehicle.kinematics`` value that selects this model
    state_names: ClassVar[tuple[str, ...]]  # first four: x, y, theta, v
    state_units: ClassVar[tuple[str, ...]]
    control_names: ClassVar[tuple[str, ...]]
    control_units: ClassVar[tuple[str, ...]]
    parameter_names: ClassVar[tuple[str, ...]] = ()  # what :meth:`parameters` returns, in order
    guess_families: ClassVar[tuple[str, ...]] = ()  # initial-guess families the OCP may use (parkmind.ocp.guess)
    # stage cost of the OCP: sum over terms (kind "x" state / "u" control, index, CostWeights field)
    # of weight * value^2, integrated over time
    stage_terms: ClassVar[tuple[tuple[str, int, str], ...]]
    curvature_source: ClassVar[str] = "steering"  # metrics: "steering" (knot curvature) or "heading"
    turns_in_place: ClassVar[bool] = False  # may rotate with v = 0
    tracking: ClassVar[str | None] = None  # the tracking controller family (parkmind.control), None: none
    description: ClassVar[str] = ""

    # -- sizes -------------------------------------------------------------------------------
    @property
    def nx(self) -> int:
        return len(self.state_names)

    @property
    def nu(self) -> int:
        return len(self.control_names)

    @property
    def n_params(self) -> int:
        return len(self.parameter_names)

    @property
    def extra_state_names(self) -> tuple[str, ...]:
        """States after ``x, y, theta, v``."""
        return self.state_names[4:]

    @property
    def columns(self) -> tuple[str, ...]:
        """Trajectory columns besides ``t``: states then controls."""
        return self.state_names + self.control_names

    # -- dynamics ----------------------------------------------------------------------------
    def parameters(self, vehicle) -> tuple[float, ...]:
        """Numeric parameters of :meth:`rhs` for ``vehicle`` (e.g. the wheelbase)."""
        raise NotImplementedError

    def rhs(self, x, u, params, lib=np):
        """``x' = f(x, u)`` for one state ``(nx,)`` and control ``(nu,)``; numpy or CasADi
        (``lib``); ``params`` as returned by :meth:`parameters` (numbers or symbols)."""
        raise NotImplementedError

    def rhs_batch(self, z: np.ndarray, u: np.ndarray, params) -> np.ndarray:
        """Row-wise :meth:`rhs` for ``z (M, nx)``, ``u (M, nu)`` (numpy). The default loops."""
        return np.array([self.rhs(zi, ui, params) for zi, ui in zip(z, u)]).reshape(z.shape)

    def step(self, x, u, dt, params, *, integrator: str = "rk4", substeps: int = 1, lib=np):
        """One interval ``dt`` [s] with zero-order-hold control: ``substeps`` explicit steps."""
        if integrator not in INTEGRATORS:
            raise ValueError(f"unknown integrator {integrator!r}; known: {', '.join(INTEGRATORS)}")
        h = dt / substeps
        for _ in range(substeps):
            if integrator == "euler":
                x = x + h * self.rhs(x, u, params, lib)
            else:
                k1 = self.rhs(x, u, params, lib)
                k2 = self.rhs(x + 0.5 * h * k1, u, params, lib)
                k3 = self.rhs(x + 0.5 * h * k2, u, params, lib)
                k4 = self.rhs(x + h * k3, u, params, lib)
                x = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        return x

    def simulate(self, x0, controls, dt: float, vehicle, *, integrator: str = "rk4", substeps: int = 1) -> np.ndarray:
        """Roll out ``controls (K, nu)`` from ``x0`` with constant ``dt``; returns ``(K + 1, nx)``."""
        params = self.parameters(vehicle)
        xs = [np.asarray(x0, dtype=float)]
        for u in np.asarray(controls, dtype=float):
            xs.append(self.step(xs[-1], u, dt, params, integrator=integrator, substeps=substeps))
        return np.array(xs)

    # -- bounds ------------------------------------------------------------------------------
    def state_bounds(self, vehicle) -> tuple[np.ndarray, np.ndarray]:
        """``(lo, hi)`` of the state; ``x``, ``y``, ``theta`` unbounded (the OCP adds the
        workspace), ``v`` in ``[-max_speed, max_speed]`` (the mode narrows it)."""
        raise NotImplementedError

    def control_bounds(self, vehicle) -> tuple[np.ndarray, np.ndarray]:
        raise NotImplementedError

    def mode_speed_bounds(self, vehicle, direction: int) -> tuple[float, float]:
        """What a mode means: ``v >= 0`` forward (+1), ``v <= 0`` reverse (-1), free for 0."""
        return (0.0 if direction > 0 else -vehicle.max_speed), (0.0 if direction < 0 else vehicle.max_speed)

    def limits(self, vehicle) -> tuple[Limit, ...]:
        """The limits the validator checks (speed first, then the model's own)."""
        raise NotImplementedError

    # -- cost, collision between knots -------------------------------------------------------
    def interval_rates(self, x, lib=np) -> list:
        """Rows of the states ``x (nx, M)`` (numpy or CasADi) whose value times ``dt`` the OCP
        bounds per interval by :meth:`interval_steps` (travel; for turning-in-place models also
        the heading)."""
        return [x[3, :]]

    def interval_steps(self, vehicle, max_step: float) -> tuple[float, ...]:
        """Bounds of :meth:`interval_rates` ``* dt``: the travel bound ``max_step`` [m] (and more)."""
        return (float(max_step),)

    def max_step_for_budget(self, vehicle, budget: float, cap: float, bulge_factor: float) -> float:
        """Largest travel per interval [m] keeping the convex hull of two knot footprints within
        ``budget`` [m] of the swept footprint (docs/ocp.md)."""
        raise NotImplementedError

    def excursion_bound(self, vehicle, X, U, dt: float) -> np.ndarray:
        """Upper bound ``(N,)`` [m] on how far the swept footprint of each interval leaves the
        convex hull of its two end footprints, under the interval's constant controls."""
        raise NotImplementedError

    def yaw_rate_bound(self, z0: np.ndarray, u: np.ndarray, dt: np.ndarray, vehicle) -> np.ndarray:
        """Largest ``|theta'|`` [rad/s] on each interval from state ``z0 (M, nx)`` under the
        constant control ``u (M, nu)`` for ``dt (M,)`` (the validator's sweep sampling)."""
        raise NotImplementedError

    # -- metrics -----------------------------------------------------------------------------
    def curvature(self, trajectory, vehicle) -> np.ndarray:
        """Signed path curvature [1/m] of the reference point at the knots; NaN where it is
        undefined (e.g. rotation in place). Metrics average it over the translating samples."""
        raise NotImplementedError

    def in_place_rotation(self, trajectory, speed_tol: float = 1.0e-3) -> float:
        """Total heading change [rad] on intervals where the reference point does not translate
        (both end speeds below ``speed_tol``); 0 for models that cannot turn in place."""
        if not self.turns_in_place or len(trajectory) < 2:
            return 0.0
        still = (np.abs(trajectory.v[:-1]) < speed_tol) & (np.abs(trajectory.v[1:]) < speed_tol)
        dtheta = np.abs(np.diff(trajectory.theta))
        return float(np.sum(dtheta[still]))

    # -- helpers -----------------------------------------------------------------------------
    @staticmethod
    def body_corners(vehicle) -> np.ndarray:
        """Footprint corners ``(4, 2)`` in the body frame (reference point at the origin)."""
        back, front, half = -vehicle.rear_overhang, vehicle.length - vehicle.rear_overhang, 0.5 * vehicle.width
        return np.array([[back, -half], [front, -half], [front, half], [back, half]], dtype=float)

    def describe(self) -> dict:
        """JSON-ready summary (names, units, capabilities)."""
        return {
            "name": self.name,
            "states": dict(zip(self.state_names, self.state_units)),
            "controls": dict(zip(self.control_names, self.control_units)),
            "guess_families": list(self.guess_families),
            "turns_in_place": self.turns_in_place,
            "tracking": self.tracking,
        }


def travelled(v0: np.ndarray, v1: np.ndarray, dt) -> np.ndarray:
    """Distance covered on intervals where a rate goes linearly from ``v0`` to ``v1`` (abs)."""
    flip = v0 * v1 < 0.0
    speed = np.maximum(np.abs(v0) + np.abs(v1), 1e-300)
    return np.where(flip, 0.5 * dt * (v0**2 + v1**2) / speed, 0.5 * dt * (np.abs(v0) + np.abs(v1)))


def wrap(angle):
    return (np.asarray(angle) + math.pi) % (2.0 * math.pi) - math.pi
