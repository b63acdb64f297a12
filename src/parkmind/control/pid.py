"""Discrete PID on the speed error, with conditional-integration anti-windup.

``a = kp e + ki I + kd (e_k - e_{k-1}) / dt`` with ``e = v_target - v`` [m/s] and
``I = sum e dt``. The integral is frozen while the output (including any feed-forward the caller
adds) is saturated in the direction of the error, so a long saturation does not wind it up. The
derivative uses the backward difference of the error (0 on the first step after a reset).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(eq=False)
class PID:
    """Mutable controller state; ``kp`` [1/s], ``ki`` [1/s^2], ``kd`` [-], ``dt`` [s]."""

    kp: float
    ki: float
    kd: float
    dt: float
    integral: float = 0.0  # [m]
    previous_error: float | None = None  # [m/s]

    def reset(self) -> None:
        self.integral = 0.0
        self.previous_error = None

    def update(self, error: float, *, feedforward: float = 0.0, limit: float = float("inf")) -> float:
        """Saturated output ``clip(feedforward + PID(error), -limit, limit)`` [m/s^2]."""
        derivative = 0.0 if self.previous_error is None else (error - self.previous_error) / self.dt
        self.previous_error = error
        candidate = self.integral + error * self.dt
        raw = feedforward + self.kp * error + self.ki * candidate + self.kd * derivative
        saturated = raw > limit or raw < -limit
        if not (saturated and raw * error > 0.0):
            self.integral = candidate
        else:
            raw = feedforward + self.kp * error + self.ki * self.integral + self.kd * derivative
        return min(max(raw, -limit), limit)
