"""The NLP cache of the transcription is a bounded LRU."""

import pytest

from parkmind.errors import ConfigError
from parkmind.ocp import transcription as tr
from parkmind.ocp.solvers import Ipopt
from parkmind.ocp.transcription import MultipleShooting, build_nlp, cache_info, clear_cache, set_cache_size

MS = MultipleShooting()
SOLVER = Ipopt(max_iter=5)  # a key of its own: these tiny NLPs never mix with the real ones


@pytest.fixture
def small_cache():
    before = cache_info().max_entries
    clear_cache()
    yield
    set_cache_size(before)


def _build(n: int):
    return build_nlp(n, 1, 3, MS, SOLVER)  # N = n intervals, one piece slot, triangles


def test_lru_keeps_at_most_max_entries_and_evicts_the_least_recently_used(small_cache):
    set_cache_size(3)
    first = {n: _build(n) for n in (2, 3, 4)}
    assert _build(2) is first[2]  # a hit refreshes N=2
    _build(5)  # evicts N=3, the least recently used
    info = cache_info()
    assert (info.entries, info.max_entries, info.misses, info.hits, info.evictions) == (3, 3, 4, 1, 1)
    assert _build(2) is first[2] and _build(4) is first[4]
    assert _build(3) is not first[3]  # rebuilt
    assert cache_info().entries == 3 and cache_info().evictions == 2
    for n in range(2, 12):
        _build(n)
        assert cache_info().entries <= 3


def test_shrinking_evicts_at_once_and_the_newest_survives(small_cache):
    set_cache_size(4)
    nlps = [_build(n) for n in (2, 3, 4, 5)]
    set_cache_size(1)
    assert cache_info().entries == 1
    assert _build(5) is nlps[-1]


def test_clear_cache_resets_entries_and_statistics(small_cache):
    _build(2)
    _build(2)
    clear_cache()
    info = cache_info()
    assert (info.entries, info.hits, info.misses, info.evictions) == (0, 0, 0, 0)


def test_bad_sizes_are_rejected(small_cache, monkeypatch):
    for bad in (0, -1, 2.5, True, "8"):
        with pytest.raises(ConfigError, match="cache size"):
            set_cache_size(bad)
    monkeypatch.setenv(tr.CACHE_SIZE_ENV, "7")
    assert tr._env_cache_size() == 7
    monkeypatch.setenv(tr.CACHE_SIZE_ENV, "")
    assert tr._env_cache_size() == tr.DEFAULT_CACHE_SIZE
    for bad in ("zero", "0"):
        monkeypatch.setenv(tr.CACHE_SIZE_ENV, bad)
        with pytest.raises(ConfigError, match=tr.CACHE_SIZE_ENV):
            tr._env_cache_size()


def test_a_solver_with_wrap_wraps_the_built_function(small_cache):
    class Wrapping(Ipopt):
        def key(self):
            return "wrapping:" + super().key()

        def wrap(self, fn):
            return ("wrapped", fn)

    nlp = build_nlp(2, 1, 3, MS, Wrapping(max_iter=5))
    assert nlp.solver[0] == "wrapped"
