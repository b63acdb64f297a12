"""The active deadline: nesting keeps the earlier one, check raises the domain error."""

import math
import time

import pytest

from parkmind.deadline import NEVER, Deadline, current_deadline, deadline_remaining, deadline_scope
from parkmind.errors import BudgetExhausted, ParkmindError


def test_no_deadline_outside_a_scope():
    assert current_deadline() == NEVER and deadline_remaining() == math.inf
    NEVER.check()


def test_nested_scopes_keep_the_earlier_deadline():
    with deadline_scope(Deadline.after(10.0)) as outer:
        with deadline_scope(Deadline.after(100.0)) as inner:
            assert inner == outer
        with deadline_scope(Deadline.after(1.0)) as inner:
            assert inner.at < outer.at and current_deadline() == inner
        assert current_deadline() == outer
    assert current_deadline() == NEVER


def test_check_raises_a_domain_error_after_the_deadline():
    d = Deadline(time.perf_counter() - 0.01)
    assert d.expired() and d.remaining() < 0
    with pytest.raises(BudgetExhausted, match="during decider search") as info:
        d.check("decider search")
    assert isinstance(info.value, ParkmindError)


def test_within_caps_by_seconds():
    d = Deadline.after(100.0).within(1.0)
    assert 0.5 < d.remaining() <= 1.0
    assert Deadline.after(1.0).within(None).remaining() <= 1.0
