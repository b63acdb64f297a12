"""``GeometricDecider``: the embedded, deterministic maneuver decider (no network).

One proposal:

1. per scene, once (cached): the free-space model (:class:`~.reach.FreeSpace`), the staging-pose
   candidates (:mod:`.candidates`, :mod:`.bridges`), the search graph and its caches;
2. per call: the knowledge rules (:mod:`.knowledge`) and the revision from the earlier attempts
   (:mod:`.revise`: bans, hot spots, shifted anchors, mode penalties);
3. the search (:mod:`.planner`) for the cheapest plan under both, grown from the more confined
   end (and from the other one if that finds nothing); guesses that miss ``edge_margin`` are
   priced, not excluded, so a plan is proposed whenever the candidates allow one;
4. a rationale per segment (:mod:`.explain`), with exact guess clearances.

``feedback`` writes the maneuver-level diagnosis of a failed attempt in words. The decider
never raises on a scene it cannot plan: the proposal then has ``plan=None`` and an ``error``.
"""

from __future__ import annotations

import math
import time
import weakref
from dataclasses import dataclass, replace
from typing import Any, Mapping

import numpy as np

from parkmind.deadline import Deadline, current_deadline, deadline_scope
from parkmind.decision.base import Decider, DecisionContext, FailureEvidence, Feedback, Proposal
from parkmind.decision.geometric import dubins
from parkmind.decision.geometric.bridges import rs_bridges
from parkmind.decision.geometric.candidates import CandidateBuilder, deduplicate
from parkmind.decision.geometric.explain import diagnosis, segment_rationales
from parkmind.decision.geometric.graph import (
    GOAL,
    START,
    CandidatePlan,
    Constraints,
    EdgeCache,
    Graph,
    Penalties,
    rs_distance,
)
from parkmind.decision.geometric.heuristic import GoalDistance
from parkmind.decision.geometric.inplace import InPlacePlanner
from parkmind.decision.geometric.knowledge import read_rules
from parkmind.decision.geometric.maneuver import ManeuverSearch, multi_point_turns
from parkmind.decision.geometric.options import GeometricOptions
from parkmind.decision.geometric.planner import Planner
from parkmind.decision.geometric.pocket import PocketSearch
from parkmind.decision.geometric.reach import Connector, FreeSpace
from parkmind.decision.geometric.revise import Reviser
from parkmind.errors import ConfigError, ParkmindError
from parkmind.plan.types import ManeuverPlan, PlanSegment
from parkmind.scene.pose import Pose
from parkmind.scene.scene import Scene

ESCALATE_OVERLAP = 1.0  # [m] of guess path through the scene in the cheapest plan that extends the goal search


@dataclass
class SceneModel:
    """Everything the decider precomputes for one scene."""

    free: FreeSpace
    builder: CandidateBuilder
    connector: Connector
    graph: Graph
    cache: EdgeCache
    side_axis: np.ndarray  # unit vector: "beyond the goal" seen from the start
    counts: dict[str, int]
    build_time: float  # [s]
    from_start: GoalDistance  # free-space distance from the start (heuristic of the search from the goal)
    options: GeometricOptions  # what it was built with (the decider's options + knowledge overrides)
    escalated: bool = False  # the search out of the goal was extended (maneuver_goal_extend)


class GeometricDecider(Decider):
    """Staging poses from the scene geometry, single-gear reachability, a ranked search over mode
    sequences, revision from failure evidence. See ``docs/decision-geometric.md``."""

    name = "geometric"
    deterministic = True

    def __init__(self, options: GeometricOptions | Mapping[str, Any] | None = None, **overrides: Any):
        if isinstance(options, GeometricOptions):
            if overrides:
                options = GeometricOptions.from_mapping({**options.to_dict(), **overrides})
        elif options is None or isinstance(options, Mapping):
            options = GeometricOptions.from_mapping({**dict(options or {}), **overrides})
        else:
            raise ConfigError(f"GeometricDecider options must be GeometricOptions or a mapping, got {type(options).__name__}")
        self.options: GeometricOptions = options
        # per scene: one model per set of knowledge overrides (usually one)
        self._models: "weakref.WeakKeyDictionary[Scene, dict[tuple, SceneModel]]" = weakref.WeakKeyDictionary()

    def describe(self) -> dict:
        return {"name": self.name, "deterministic": self.deterministic, "options": self.options.to_dict()}

    def for_budget(self, seconds: float) -> "GeometricDecider":
        """This decider with its search-time cap (``time_budget``) lowered to the planning budget."""
        cap = max(1e-3, float(seconds))
        if self.options.time_budget <= cap:
            return self
        return GeometricDecider(self.options, time_budget=cap)

    # -- per-scene model ------------------------------------------------------------------------
    def effective_options(self, overrides: Mapping[str, Any] | None = None) -> GeometricOptions:
        """The decider's options with the knowledge overrides applied (``KnowledgeRules.options``)."""
        if not overrides:
            return self.options
        return GeometricOptions.from_mapping({**self.options.to_dict(), **overrides})

    def model(self, scene: Scene, overrides: Mapping[str, Any] | None = None) -> SceneModel:
        """The cached :class:`SceneModel` of ``scene`` under the knowledge ``overrides`` (built on first use)."""
        key = tuple(sorted((overrides or {}).items()))
        per_scene = self._models.setdefault(scene, {})
        if key in per_scene:
            return per_scene[key]
        o = self.effective_options(overrides)
        t0 = time.perf_counter()
        free = FreeSpace(scene, o.sdf_resolution)
        builder = CandidateBuilder(scene, free, o)
        ground = GoalDistance(free, scene.goal.as_array()[:2])
        from_start = GoalDistance(free, scene.start.as_array()[:2])
        r_min = scene.vehicle.min_turning_radius
        # each side's back-and-forth tree grows towards the other end of the task: ranked by the
        # shorter single-gear Dubins distance (either direction; obstacles ignored) to it, or the
        # free-space distance if that is larger
        def towards(end: np.ndarray, field: GoalDistance):
            def rank(poses: np.ndarray) -> np.ndarray:
                walls = field.distance(poses[:, :2])
                rows = []
                if o.tree_rank in ("both", "dubins"):
                    one_gear = np.minimum(dubins.shortest(end[None], poses, r_min)[0],
                                          dubins.shortest(poses, end[None], r_min)[0])
                    rows.append(np.maximum(one_gear, walls))
                if o.tree_rank in ("both", "reeds_shepp"):
                    multi_gear = rs_distance(end, poses, r_min)  # symmetric: end -> pose = pose -> end
                    rows.append(np.maximum(multi_gear, walls))
                return np.array(rows)
            return rank

        to_start = towards(scene.start.as_array(), from_start)
        to_goal = towards(scene.goal.as_array(), ground)
        deadline = current_deadline()
        deadline.check("the geometric decider's free-space model")
        goal_side = builder.tree(scene.goal.as_array(), "goal", depth=o.swing_depth, rank=to_start)
        start_side = builder.tree(scene.start.as_array(), "start", depth=o.start_depth, rank=to_goal)
        open_area = builder.open_area()
        # gear-change poses of collision-free Reeds-Shepp maneuvers between the two sides
        sources = [scene.start.as_array()] + [c.array for c in start_side + open_area]
        targets = [scene.goal.as_array()] + [c.array for c in goal_side]
        deadline.check("the geometric decider's staging poses")
        bridge = rs_bridges(builder, free, sources, targets, o.edge_margin, o.bridge_pairs, o.swing_margin)
        connector = Connector(free, o.radius_factors, o.sample_spacing, o.hermite)
        # multi-point turns: chains of stops out of either end that join the other side
        start_targets = np.array([scene.start.as_array()] + [c.array for c in start_side])
        search = ManeuverSearch(builder, connector, o)

        def turns_with(goal_extend: int, resume=None) -> list:
            if o.maneuver_budget == 0:
                return []
            return multi_point_turns(search, scene, ground, from_start, start_targets, np.array(targets), goal_extend,
                                     resume)

        # shuffles out of a confined goal pocket: finer than the merge below, so they come first, unmerged
        pocket = PocketSearch(builder, o).candidates(scene.goal.as_array()) if o.pocket_depth > 0 else []
        start = builder.make(scene.start.as_array(), "start", note="the start pose")
        goal = builder.make(scene.goal.as_array(), "goal", note="the goal pose")

        def graph_with(turns: list) -> tuple[Graph, dict]:
            cands = pocket + deduplicate(goal_side[: o.max_goal_side] + turns + bridge + start_side[: o.max_start_side]
                                         + open_area)
            counts = {k: sum(c.source.startswith(k) for c in cands)
                      for k in ("goal", "start", "open", "bridge", "maneuver", "pocket")}
            return Graph(start, goal, cands, scene.vehicle.min_turning_radius, ground), counts

        # "beyond the goal" (knowledge tag stage:far_side): along the start heading if it points
        # towards the goal, else along start -> goal
        heading = np.array([math.cos(scene.start.theta), math.sin(scene.start.theta)])
        chord = scene.goal.as_array()[:2] - scene.start.as_array()[:2]
        if float(heading @ chord) > 0.0 or np.hypot(*chord) < 1e-9:
            axis = heading
        else:
            axis = chord / np.hypot(*chord)
        cache = EdgeCache(connector)
        deadline.check("the geometric decider's multi-point turns")
        graph, counts = graph_with(turns_with(o.maneuver_extend))
        escalated = False
        if o.maneuver_budget > 0 and o.maneuver_goal_extend > o.maneuver_extend:
            # if the cheapest plan through these candidates needs a guess that cuts through the scene,
            # a maneuver is missing: search longer out of the goal (a turn-around in front of a bay)
            if o.maneuver_escalate_always:
                overlap = math.inf
            else:
                probe = self._probe(scene, graph, cache, axis, from_start, o)
                overlap = math.inf if probe is None else sum(st.reach.colliding for st in probe.steps
                                                             if not st.reach.feasible)
            if overlap >= ESCALATE_OVERLAP and not search.last_goal_tree.joined:
                graph, counts = graph_with(turns_with(o.maneuver_goal_extend, search.last_goal_tree))
                escalated = True
        model = SceneModel(free, builder, connector, graph, cache, axis, counts,
                           time.perf_counter() - t0, from_start, o, escalated)
        per_scene[key] = model
        return model

    def _probe(self, scene: Scene, graph: Graph, cache: EdgeCache, axis: np.ndarray,
               from_start: GoalDistance, options: GeometricOptions) -> CandidatePlan | None:
        """The cheapest plan through ``graph`` with no knowledge and no revision (as a first proposal)."""
        o = options
        penalties = Penalties(similar_position=o.similar_position, similar_heading=o.similar_heading)  # no history
        return self._cheapest(graph, cache, Constraints(), penalties, axis, from_start, o)[0]

    def _cheapest(self, graph: Graph, cache: EdgeCache, constraints, penalties, axis: np.ndarray,
                  from_start: GoalDistance, options: GeometricOptions
                  ) -> tuple[CandidatePlan | None, list[str], Planner]:
        """The search, grown from the more confined end (fewer connections to test there), the other
        direction only if that finds nothing: (plan or None, one note per search, the last planner)."""
        o = options
        backward = bool(graph.clearance[GOAL] <= graph.clearance[START])
        plan, tried, planner = None, [], None
        for back in (backward, not backward):
            planner = Planner(graph, cache, o, constraints, penalties, axis, back, from_start)
            plan, stats = planner.search(deadline=current_deadline().within(o.time_budget).at)
            tried.append(f"search {'from the goal' if back else 'from the start'}"
                         f"{' for the sequence ' + _letters(constraints.sequence) if constraints.sequence else ''}: "
                         f"{stats.status}, "
                         f"{stats.expansions} states, {stats.edges_evaluated} connections estimated, {stats.time:.2f} s")
            if plan is not None:
                break
        return plan, tried, planner

    # -- decision step ------------------------------------------------------------------------
    def propose(self, scene: Scene, context: DecisionContext) -> Proposal:
        t0 = time.perf_counter()
        if scene.vehicle.turns_in_place:
            return self._propose_inplace(scene, context, t0)
        try:
            rules = read_rules(tuple(context.knowledge), self.options)
            m = self.model(scene, rules.options)  # bounded by the planning deadline only
            o = m.options
            rev = Reviser(scene, m.free, o, m.connector).revision(context)
            graph = m.graph.with_nodes(rev.extra) if rev.extra else m.graph
            plan, tried = None, []
            with deadline_scope(Deadline.after(o.time_budget)):  # all searches of this proposal together
                for sequence in rules.constraints.sequences_first:  # knowledge: these gear sequences first
                    constrained = replace(rules.constraints, sequence=sequence)
                    plan, notes, planner = self._cheapest(graph, m.cache, constrained, rev.penalties, m.side_axis,
                                                          m.from_start, o)
                    tried += notes
                    if plan is not None:
                        break
                if plan is None:
                    plan, notes, planner = self._cheapest(graph, m.cache, rules.constraints, rev.penalties, m.side_axis,
                                                          m.from_start, o)
                    tried += notes
        except ParkmindError as exc:
            return Proposal(plan=None, error=f"geometric decider could not plan: {exc}")
        notes = [f"candidates: {len(m.graph) - 2} staging poses (goal side {m.counts['goal']}, start side "
                 f"{m.counts['start']}, open area {m.counts['open']}, Reeds-Shepp cusps {m.counts['bridge']}, multi-point "
                 f"turns {m.counts['maneuver']}{' (goal search extended)' if m.escalated else ''}, pocket shuffles "
                 f"{m.counts['pocket']}) + "
                 f"{len(rev.extra)} revised; model built in {m.build_time:.2f} s", *tried]
        notes += [f"knowledge: {a}" for a in rules.applied] + [f"knowledge ignored: {a}" for a in rules.ignored]
        if rules.options:
            notes.append("knowledge options: " + ", ".join(f"{k}={v}" for k, v in sorted(rules.options.items())))
        notes += [f"revision: {n}" for n in rev.notes]
        if plan is None:
            return Proposal(plan=None, error="geometric decider found no plan: no sequence of at most "
                            f"{planner.max_segments} single-gear segments connects start and goal through the "
                            "staging-pose candidates under the current rules", notes=tuple(notes))
        maneuver = self._maneuver(scene, graph, plan, m.connector)
        overlapping = [i for i, st in enumerate(plan.steps) if not st.reach.feasible]
        notes.append(f"chosen: {_signature(plan)}, cost {plan.cost:.1f} m"
                     + (f" (the guesses of segments {overlapping} do not keep the {o.edge_margin:.2f} m margin; "
                        "the OCP has to push them clear)" if overlapping else ""))
        notes.append(f"proposal time {time.perf_counter() - t0:.2f} s")
        raw = "; ".join(f"{s.mode} -> ({s.anchor.x:.2f}, {s.anchor.y:.2f}, {math.degrees(s.anchor.theta):.0f} deg)"
                        for s in maneuver.segments)
        return Proposal(plan=maneuver, raw=f"geometric plan {_signature(plan)}: {raw}", notes=tuple(notes))

    def _propose_inplace(self, scene: Scene, context: DecisionContext, t0: float) -> Proposal:
        """Vehicles that turn in place: straight moves between turning spots (:mod:`.inplace`);
        each later attempt keeps a wider margin."""
        planner = InPlacePlanner(scene)
        margin = planner.options.margin + planner.options.margin_step * context.attempt
        try:
            plan, notes = planner.plan(margin)
        except ParkmindError as exc:
            return Proposal(plan=None, error=f"geometric decider could not plan: {exc}")
        notes = [*notes, f"proposal time {time.perf_counter() - t0:.2f} s"]
        if plan is None:
            return Proposal(plan=None, error="geometric decider found no plan for the robot: no sequence of straight "
                            f"moves and in-place rotations keeps the {margin:.2f} m margin", notes=tuple(notes))
        raw = "; ".join(f"{s.mode} -> ({s.anchor.x:.2f}, {s.anchor.y:.2f}, {math.degrees(s.anchor.theta):.0f} deg)"
                        for s in plan.segments)
        gears = _letters(1 if s.mode == "forward" else -1 for s in plan.segments)
        return Proposal(plan=plan, raw=f"geometric plan {len(plan.segments)} segment(s) {'-'.join(gears)}: {raw}",
                        notes=tuple(notes))

    def _maneuver(self, scene: Scene, graph: Graph, plan: CandidatePlan, connector: Connector) -> ManeuverPlan:
        clear, prev = [], graph.poses[START]
        for st in plan.steps:
            b = graph.poses[st.node]
            clear.append(connector.exact_clearance(prev, b, st.direction, st.reach.factor))
            prev = b
        texts = segment_rationales(scene, graph, plan, clear, self.options.edge_margin)
        segs = []
        for step, text in zip(plan.steps, texts):
            anchor = scene.goal if step.node == GOAL else Pose(*graph.poses[step.node])
            segs.append(PlanSegment(anchor=anchor, mode="forward" if step.direction > 0 else "reverse", rationale=text))
        return ManeuverPlan(segments=tuple(segs))

    # -- feedback step ------------------------------------------------------------------------
    def feedback(self, scene: Scene, evidence: FailureEvidence, context: DecisionContext) -> Feedback:
        from parkmind.decision.evidence import describe_evidence

        base = describe_evidence(evidence)
        if scene.vehicle.turns_in_place:
            return Feedback(text=f"{base}\nnext attempt: the straight moves keep a wider margin from walls and obstacles",
                            evidence=evidence)
        try:
            m = self.model(scene, read_rules(tuple(context.knowledge), self.options).options)
            probe = DecisionContext(attempt=context.attempt, max_attempts=context.max_attempts,
                                    history=((evidence.plan, Feedback("", evidence)),), feedback_enabled=True)
            notes = Reviser(scene, m.free, m.options, m.connector).revision(probe).notes
            notes = [n for n in notes if "no feedback" not in n]
            text = diagnosis(scene, evidence, base, notes)
        except ParkmindError as exc:
            text = f"{base}\n(maneuver-level diagnosis unavailable: {exc})"
        return Feedback(text=text, evidence=evidence)


def _letters(gears) -> str:
    return "".join("F" if d > 0 else "R" for d in gears)


def _signature(plan: CandidatePlan) -> str:
    return f"{len(plan.steps)} segment(s) " + "-".join("F" if d > 0 else "R" for d in plan.gears)
