"""A time-parametrised vehicle trajectory: plain numpy arrays, shared by every layer.

The columns are ``t`` and the state and control names of the vehicle's kinematic model
(:mod:`parkmind.kinematics`): for the car ``x, y, theta, v, delta, a, steer_rate``, for the
differential-drive robot ``x, y, theta, v, omega, a, yaw_accel``. Columns are attributes
(``traj.delta``, ``traj.omega``); :attr:`Trajectory.states` / :attr:`Trajectory.controls` stack
them in the model's order. The JSON form is unchanged for the car; other models add a
``"kinematics"`` key.
"""

from __future__ import annotations

import numpy as np

from parkmind.kinematics.registry import get_model

STATE_FIELDS = ("t", "x", "y", "theta", "v", "delta", "a", "steer_rate")  # the car's columns (bicycle)


def trajectory_fields(kinematics: str = "bicycle") -> tuple[str, ...]:
    """``("t",)`` + the model's state and control names."""
    return ("t",) + get_model(kinematics).columns


class Trajectory:
    """Knots ``k = 0..K-1`` of a trajectory in the scene's local frame (immutable).

    ``t`` [s], ``x``/``y`` [m], ``theta`` [rad], ``v`` signed speed [m/s], the model's further
    states, and its controls applied from knot k to k+1 (the last entry repeats the previous
    one); ``segment`` the index of the plan segment that produced knot k (a knot shared by two
    segments belongs to the later one); ``kinematics`` the model name (default the car's)."""

    __slots__ = ("_columns", "segment", "kinematics")

    def __init__(self, t, x, y, theta, v, *more, segment=None, kinematics: str = "bicycle", **columns) -> None:
        model = get_model(kinematics)
        names = ("t",) + model.columns
        rest = names[5:]  # positional: the further states, the controls, then optionally ``segment``
        if len(more) > len(rest) + 1:
            raise TypeError(f"Trajectory takes at most {len(rest) + 6} positional arguments, got {len(more) + 5}")
        if len(more) == len(rest) + 1:
            *more, segment = more
        columns.update(zip(rest, more))
        given = {"t": t, "x": x, "y": y, "theta": theta, "v": v, **columns}
        unknown = sorted(set(given) - set(names))
        missing = [name for name in names if name not in given]
        if unknown or missing:
            raise ValueError(
                f"a {kinematics!r} trajectory has the columns {', '.join(names)}"
                + (f"; unknown: {', '.join(unknown)}" if unknown else "")
                + (f"; missing: {', '.join(missing)}" if missing else "")
            )
        n = len(np.asarray(t))
        cols = {}
        for name in names:
            arr = np.asarray(given[name], dtype=float)
            if arr.shape != (n,):
                raise ValueError(f"trajectory field {name!r} has shape {arr.shape}, expected ({n},)")
            cols[name] = arr
        seg = np.zeros(n, dtype=int) if segment is None else np.asarray(segment, dtype=int)
        if seg.shape != (n,):
            raise ValueError(f"trajectory field 'segment' has shape {seg.shape}, expected ({n},)")
        object.__setattr__(self, "_columns", cols)
        object.__setattr__(self, "segment", seg)
        object.__setattr__(self, "kinematics", kinematics)

    def __getattr__(self, name: str):
        try:
            return object.__getattribute__(self, "_columns")[name]
        except KeyError:
            raise AttributeError(f"{type(self).__name__} ({self.kinematics}) has no column {name!r}") from None

    def __setattr__(self, name, value) -> None:
        raise AttributeError("Trajectory is immutable")

    def __getstate__(self):
        return (self._columns, self.segment, self.kinematics)

    def __setstate__(self, state) -> None:
        for name, value in zip(("_columns", "segment", "kinematics"), state):
            object.__setattr__(self, name, value)

    def __len__(self) -> int:
        return len(self._columns["t"])

    def __repr__(self) -> str:
        return f"Trajectory({self.kinematics}, {len(self)} knots, {self.duration:.2f} s)"

    # -- views -------------------------------------------------------------------------------
    @property
    def model(self):
        return get_model(self.kinematics)

    @property
    def fields(self) -> tuple[str, ...]:
        """``t`` then the model's states and controls (the JSON columns besides ``segment``)."""
        return tuple(self._columns)

    @property
    def states(self) -> np.ndarray:
        """``(K, nx)`` in the model's state order."""
        return np.column_stack([self._columns[n] for n in self.model.state_names])

    @property
    def controls(self) -> np.ndarray:
        """``(K, nu)`` in the model's control order (row k applies from knot k to k + 1)."""
        return np.column_stack([self._columns[n] for n in self.model.control_names])

    @property
    def poses(self) -> np.ndarray:
        """``(K, 3)`` array of ``(x, y, theta)``."""
        return np.column_stack([self.x, self.y, self.theta])

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0]) if len(self.t) else 0.0

    def with_columns(self, **columns) -> "Trajectory":
        """A copy with some columns (or ``segment``) replaced."""
        kw = dict(self._columns)
        kw["segment"] = self.segment
        kw.update(columns)
        return Trajectory(**kw, kinematics=self.kinematics)

    # -- construction ------------------------------------------------------------------------
    @classmethod
    def from_arrays(cls, t, X, U, segment=None, kinematics: str = "bicycle") -> "Trajectory":
        """From states ``X (K, nx)`` and controls ``U`` with ``K - 1`` rows (the last control is
        repeated) or ``K`` rows."""
        model = get_model(kinematics)
        X, U = np.asarray(X, dtype=float), np.asarray(U, dtype=float)
        if len(U) == len(X) - 1:
            U = np.vstack([U, U[-1:]]) if len(U) else np.zeros((len(X), model.nu))
        cols = {name: X[:, i] for i, name in enumerate(model.state_names)}
        cols.update({name: U[:, i] for i, name in enumerate(model.control_names)})
        return cls(t=t, **cols, segment=segment, kinematics=kinematics)

    def to_dict(self, origin=(0.0, 0.0)) -> dict:
        """JSON-ready dict; positions shifted by ``origin`` (local -> world)."""
        d = {name: arr.tolist() for name, arr in self._columns.items()}
        d["x"] = (self.x + origin[0]).tolist()
        d["y"] = (self.y + origin[1]).tolist()
        d["segment"] = self.segment.tolist()
        if self.kinematics != "bicycle":
            d["kinematics"] = self.kinematics
        return d

    @classmethod
    def from_dict(cls, data: dict, origin=(0.0, 0.0)) -> "Trajectory":
        """Inverse of :meth:`to_dict` (world -> local with ``origin``)."""
        kinematics = data.get("kinematics", "bicycle")
        kw = {name: np.asarray(data[name], dtype=float) for name in trajectory_fields(kinematics)}
        kw["x"] = kw["x"] - origin[0]
        kw["y"] = kw["y"] - origin[1]
        return cls(**kw, segment=data.get("segment"), kinematics=kinematics)

    @classmethod
    def concatenate(cls, parts: list["Trajectory"]) -> "Trajectory":
        """Join segment trajectories whose end and start knots coincide.

        Each later part is shifted in time to start where the previous one ended (parts may each
        start at t = 0); the shared knot is kept once and belongs to the later part: it takes the
        later part's segment index and the controls applied from it.
        """
        if not parts:
            raise ValueError("nothing to concatenate")
        kinematics = parts[0].kinematics
        if any(p.kinematics != kinematics for p in parts):
            raise ValueError("cannot concatenate trajectories of different kinematic models")
        names = parts[0].fields
        controls = parts[0].model.control_names
        cols = {name: [getattr(parts[0], name)] for name in names}
        seg = [parts[0].segment]
        t_end = float(parts[0].t[-1])
        for p in parts[1:]:
            for name in controls:
                cols[name][-1] = np.concatenate([cols[name][-1][:-1], getattr(p, name)[:1]])
            seg[-1] = np.concatenate([seg[-1][:-1], p.segment[:1]])
            for name in names:
                values = getattr(p, name)[1:]
                if name == "t":
                    values = values - p.t[0] + t_end
                cols[name].append(values)
            seg.append(p.segment[1:])
            t_end = float(cols["t"][-1][-1]) if len(p) > 1 else t_end
        return cls(**{k: np.concatenate(v) for k, v in cols.items()}, segment=np.concatenate(seg), kinematics=kinematics)
