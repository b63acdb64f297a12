"""Planners for the benchmark tests, importable as ``fake_planners:<name>`` once this folder is
on sys.path (worker processes inherit the parent's sys.path)."""

from parkmind.planning import Planner, make_planner

CRASH_SCENE = "garage-01"


class RaisingPlanner(Planner):
    """Hybrid A* everywhere except on CRASH_SCENE, where it raises a bug-like exception."""

    name = "raising"

    def __init__(self):
        self.inner = make_planner("hybrid-astar")

    def plan(self, scene, *, budget=60.0):
        if scene.name == CRASH_SCENE:
            raise RuntimeError(f"injected failure on {scene.name}")
        return self.inner.plan(scene, budget=budget)

    def _plan(self, scene, budget):  # pragma: no cover - plan() is overridden
        raise NotImplementedError


def raising():
    return RaisingPlanner()


def not_a_planner():
    return object()
