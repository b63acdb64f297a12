"""A time-parametrised vehicle trajectory: plain numpy arrays, shared by every layer."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

STATE_FIELDS = ("t", "x", "y", "theta", "v", "delta", "a", "steer_rate")


@dataclass(frozen=True, eq=False)
class Trajectory:
    """Knots ``k = 0..K-1`` of a trajectory in the scene's local frame.

    ``t`` [s], ``x``/``y`` [m], ``theta`` [rad], ``v`` signed speed [m/s], ``delta`` steering
    angle [rad], ``a`` acceleration [m/s^2] and ``steer_rate`` [rad/s] applied from knot k to k+1
    (the last entry repeats the previous one), ``segment`` the index of the plan segment that
    produced knot k (a knot shared by two segments belongs to the later one).
    """

    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    v: np.ndarray
    delta: np.ndarray
    a: np.ndarray
    steer_rate: np.ndarray
    segment: np.ndarray = field(default=None)  # type: ignore[assignment]

    def __post_init__(self) -> None:
        n = len(np.asarray(self.t))
        for name in STATE_FIELDS:
            arr = np.asarray(getattr(self, name), dtype=float)
            if arr.shape != (n,):
                raise ValueError(f"trajectory field {name!r} has shape {arr.shape}, expected ({n},)")
            object.__setattr__(self, name, arr)
        seg = np.zeros(n, dtype=int) if self.segment is None else np.asarray(self.segment, dtype=int)
        if seg.shape != (n,):
            raise ValueError(f"trajectory field 'segment' has shape {seg.shape}, expected ({n},)")
        object.__setattr__(self, "segment", seg)

    def __len__(self) -> int:
        return len(self.t)

    @property
    def poses(self) -> np.ndarray:
        """``(K, 3)`` array of ``(x, y, theta)``."""
        return np.column_stack([self.x, self.y, self.theta])

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0]) if len(self.t) else 0.0

    def to_dict(self, origin=(0.0, 0.0)) -> dict:
        """JSON-ready dict; positions shifted by ``origin`` (local -> world)."""
        d = {name: getattr(self, name).tolist() for name in STATE_FIELDS}
        d["x"] = (self.x + origin[0]).tolist()
        d["y"] = (self.y + origin[1]).tolist()
        d["segment"] = self.segment.tolist()
        return d

    @classmethod
    def from_dict(cls, data: dict, origin=(0.0, 0.0)) -> "Trajectory":
        """Inverse of :meth:`to_dict` (world -> local with ``origin``)."""
        kw = {name: np.asarray(data[name], dtype=float) for name in STATE_FIELDS}
        kw["x"] = kw["x"] - origin[0]
        kw["y"] = kw["y"] - origin[1]
        return cls(**kw, segment=data.get("segment"))

    @classmethod
    def concatenate(cls, parts: list["Trajectory"]) -> "Trajectory":
        """Join segment trajectories whose end and start knots coincide.

        Each later part is shifted in time to start where the previous one ended (parts may each
        start at t = 0); the shared knot is kept once and belongs to the later part: it takes the
        later part's segment index and the controls applied from it (``a``, ``steer_rate``).
        """
        if not parts:
            raise ValueError("nothing to concatenate")
        cols = {name: [getattr(parts[0], name)] for name in STATE_FIELDS}
        seg = [parts[0].segment]
        t_end = float(parts[0].t[-1])
        for p in parts[1:]:
            for name in ("a", "steer_rate"):
                cols[name][-1] = np.concatenate([cols[name][-1][:-1], getattr(p, name)[:1]])
            seg[-1] = np.concatenate([seg[-1][:-1], p.segment[:1]])
            for name in STATE_FIELDS:
                values = getattr(p, name)[1:]
                if name == "t":
                    values = values - p.t[0] + t_end
                cols[name].append(values)
            seg.append(p.segment[1:])
            t_end = float(cols["t"][-1][-1]) if len(p) > 1 else t_end
        return cls(**{k: np.concatenate(v) for k, v in cols.items()}, segment=np.concatenate(seg))
