"""A decider of one's own, for the registry tests: importable as ``toy_deciders:<name>`` once this
folder is on sys.path (the ``toy_deciders`` fixture of tests/conftest.py; bench worker processes
inherit the parent's sys.path)."""

from parkmind.decision.base import Decider, Feedback, Proposal
from parkmind.plan.types import ManeuverPlan, PlanSegment
from parkmind.scene import Pose

SCENE = "bay-reverse-01"  # the one scene the toy knows


class ToyDecider(Decider):
    """Proposes a fixed two-segment plan for bay-reverse-01 (pull past the bay, reverse in) and
    refuses other scenes. ``label`` comes from ``options.model`` (to show options reach it)."""

    name = "toy"
    deterministic = True

    def __init__(self, label: str = "toy"):
        self.label = label

    @classmethod
    def from_options(cls, options):
        return cls(label=options.model or "toy")

    @classmethod
    def identity(cls, name, options):
        return {"name": name, "label": options.model}

    def describe(self) -> dict:
        return {**super().describe(), "label": self.label}

    def propose(self, scene, context):
        if scene.name != SCENE:
            return Proposal(plan=None, error=f"the toy decider knows {SCENE} only, not {scene.name}")
        return Proposal(plan=ManeuverPlan((
            PlanSegment(Pose(6.0, 3.5, 0.5), "forward", "pull past the bay"),
            PlanSegment(scene.goal, "reverse", "reverse into the bay"),
        )), raw=f"toy decider {self.label}")

    def feedback(self, scene, evidence, context):
        return Feedback(text="the toy decider has no diagnosis", evidence=evidence)


def make_toy():
    """A factory (not a class): called without arguments."""
    return ToyDecider(label="factory")


def not_a_decider():
    return object()


class NotADecider:
    pass
