"""Planners for the evolve tests, importable as ``gated_planners:<name>`` once this folder is on
sys.path (worker processes inherit the parent's sys.path).

:class:`GatedPlanner` plans nothing: its outcome is decided by the knowledge the run receives,
through the real retrieval (scene features, predicates), so the offline loop can be tested in
seconds with real scenes, real knowledge files and the real executors:

* a scene named in :data:`HARD` validates only if a retrieved entry allows ``fix:yes`` or
  ``segment_cap:N`` with N >= 10 (the geometric reviser's lever for "no plan within the cap");
* any scene fails while a retrieved entry allows ``break:yes``;
* every other scene validates.

A failure carries an attempt record like the geometric decider's "no plan" proposal, so the
dossier patterns and the geometric reviser see a realistic failure. With the environment
variable ``PARKMIND_TEST_SLOW`` set to ``<scene>:<seconds>``, planning that scene under a
non-empty knowledge base first sleeps (the resume test kills the process then).
"""

from __future__ import annotations

import os
import re
import time

from parkmind.knowledge.base import EMPTY
from parkmind.planning import Planner, PlannerResult

HARD = ("garage-04", "dead-end-04")
CAP = re.compile(r"segment_cap:(\d+)")


class GatedPlanner(Planner):
    name = "gated"

    def __init__(self, knowledge=EMPTY):
        self.knowledge = knowledge

    def _plan(self, scene, budget):
        slow = os.environ.get("PARKMIND_TEST_SLOW", "")
        if slow and len(self.knowledge):
            name, _, seconds = slow.partition(":")
            if name == scene.name:
                time.sleep(float(seconds))
        retrieved = self.knowledge.retrieve(scene)
        texts = " ".join(t for r in retrieved for t in r.entry.allowed)
        caps = [int(c) for c in CAP.findall(texts)]
        broken = "break:yes" in texts
        fixed = "fix:yes" in texts or any(c >= 10 for c in caps)
        ok = not broken and (scene.name not in HARD or fixed)
        attempts = () if ok else ({
            "index": 0, "success": False, "status": "no_plan", "plan": None,
            "proposal_error": "geometric decider found no plan: no sequence of at most 8 single-gear segments "
                              "connects start and goal", "proposal_notes": ["search from the goal: budget, 6000 states"],
            "segments": [], "validation": None, "evidence": {"stage": "proposal", "message": "no plan"},
            "feedback": None, "timing": {"decide": 0.0, "solve": 0.0, "feedback": 0.0}, "error": None},)
        return PlannerResult(self.name, ok, "validated" if ok else "attempts_exhausted",
                             "gated" if ok else "no plan within the cap", None, (), None, None, {},
                             attempts=attempts,
                             extra={"knowledge_version": self.knowledge.version,
                                    "knowledge_retrieved": [r.to_dict() for r in retrieved]})


def gated(knowledge=EMPTY):
    return GatedPlanner(knowledge)
