"""Wall-clock deadlines that every layer honours (the planning budget as a promise).

A :class:`Deadline` is a point in ``time.perf_counter()`` time [s]. The planner interface opens
one for the whole run (:func:`deadline_scope`); every layer below reads the active one with
:func:`current_deadline` (or takes one as an argument, defaulting to the active one) and stops
when it has passed: the decider search, geometry preprocessing, each OCP try and joint re-solve,
the feedback step, each LLM request (whose timeout and retries are cut to the time left) and the
closed-loop simulation. Nested scopes keep the earlier deadline, so a layer can only shorten the
time it was given.

The deadline is process state (one planning run per process or thread at a time, like the CLI,
the bench workers and the web workers), so it never becomes part of a cached NLP and lower layers
need no new arguments to honour it. Code that loops calls :meth:`Deadline.check` (raises
:class:`~parkmind.errors.BudgetExhausted`) or :meth:`Deadline.expired` (to stop and keep the best
partial result).

:data:`DEADLINE_GRACE` is how long after the deadline a forked solver child may still run before
it is killed (``parkmind.ocp.budgeted``); a run ends within its budget plus about that grace.
"""

from __future__ import annotations

import math
import threading
import time
from contextlib import contextmanager
from dataclasses import dataclass

from parkmind.errors import BudgetExhausted

DEADLINE_GRACE = 0.5  # [s] a solver child still running this long after the deadline is killed


@dataclass(frozen=True)
class Deadline:
    """``at`` is a ``time.perf_counter()`` value [s] (``inf``: no deadline)."""

    at: float = math.inf

    @classmethod
    def after(cls, seconds: float | None) -> Deadline:
        """The deadline ``seconds`` from now (``None``: none)."""
        return NEVER if seconds is None else cls(time.perf_counter() + float(seconds))

    @property
    def finite(self) -> bool:
        return math.isfinite(self.at)

    def remaining(self) -> float:
        """Seconds left (negative once passed, ``inf`` without a deadline)."""
        return self.at - time.perf_counter()

    def expired(self) -> bool:
        return time.perf_counter() >= self.at

    def check(self, what: str = "planning") -> None:
        """Raise :class:`BudgetExhausted` naming ``what`` if the deadline has passed."""
        if self.expired():
            raise BudgetExhausted(f"time budget exhausted during {what}; give a larger --budget")

    def earliest(self, other: Deadline | float | None) -> Deadline:
        """The earlier of this and ``other`` (a :class:`Deadline`, a perf_counter value or ``None``)."""
        if other is None:
            return self
        at = other.at if isinstance(other, Deadline) else float(other)
        return self if self.at <= at else Deadline(at)

    def within(self, seconds: float | None) -> Deadline:
        """The earlier of this deadline and ``seconds`` from now."""
        return self if seconds is None else self.earliest(time.perf_counter() + float(seconds))


NEVER = Deadline()
_LOCAL = threading.local()


def current_deadline() -> Deadline:
    """The active deadline of this thread (:data:`NEVER` outside any :func:`deadline_scope`)."""
    return getattr(_LOCAL, "deadline", NEVER)


@contextmanager
def deadline_scope(deadline: Deadline | float | None):
    """Within the block :func:`current_deadline` is the earlier of ``deadline`` (a
    :class:`Deadline` or a ``time.perf_counter()`` value; ``None``: none of its own) and the
    enclosing one. Yields the active :class:`Deadline`."""
    previous = current_deadline()
    active = previous.earliest(deadline)
    _LOCAL.deadline = active
    try:
        yield active
    finally:
        _LOCAL.deadline = previous


def deadline_remaining() -> float:
    """Seconds left before the active deadline (``inf`` outside any)."""
    return current_deadline().remaining()


# the name the solver layer has used since the first budgeted IPOPT
solver_deadline = deadline_scope
