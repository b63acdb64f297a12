"""Shuffles out of a confined goal pocket (a tight parallel slot): where to stop and shift.

In a slot 1.3 car lengths long the car cannot enter in one or two sweeps: it reverses in at an
angle, then corrects with short forward and reverse moves, each ending close to the car in front
or behind. Every one of those stops must be almost exactly where the move before it ends, a few
centimetres and degrees decide whether the next move fits, and the stops lie well inside the
0.3 m / 8 deg that the candidate trees (:mod:`.candidates`) and the multi-point-turn search
(:mod:`.maneuver`) merge. So a confined goal gets its own, finer search of the same kind of moves.

The goal is a *pocket* when every straight move out of it, forward and reverse, is blocked within
``POCKET_LENGTH``. The search then drives out of the goal (time reversal: the unparking maneuver,
read backwards) breadth-first, gear alternating with every move (a shuffle):

* a move is one sweep at a constant curvature of the OCP's Dubins radii (straight, 1 and 1/1.3 of
  full lock, both sides), driven until its footprint would come within ``swing_margin`` of the
  scene (at most ``MOVE_LENGTH``); its stops are ``pocket_tight`` before the blocking point and at
  ``FRACTIONS`` of the free length (at least ``MIN_MOVE``); when no exit is found that way (a
  slot shorter than about 1.3 car lengths), the search is repeated with two-piece moves too:
  ``PREFIX`` at one of those curvatures, then another (a driver turning the wheel while rolling);
* stops closer than ``CELL`` / ``CELL_HEADING`` and reached in the same gear are one node;
* a stop is an *exit* when one sweep in the other gear brings the footprint to a clearance of at
  least ``pocket_exit`` within ``EXIT_LENGTH`` (out of the pocket, into the lane); exits are not
  expanded further.

The stops of the chains to the first ``pocket_chains`` exits (fewest moves first) become goal-side
candidates (source ``"pocket"``): each reaches the goal along its chain, and each move between
two of them is close to the shortest Dubins path between them, i.e. the OCP's own guess (the
planner tests that). Two more candidates link a chain to the rest of the plan: the pose of the
exit sweep with the most room, and the pose where a counter-sweep (after a straight of
``STRAIGHTEN``) has turned the car parallel to the goal again: the S-curve out of the slot.
Nothing here is a path search from the start: the search only looks at
where a shuffle can stop inside the goal's pocket.
"""

from __future__ import annotations

import math

import numpy as np

from parkmind.deadline import current_deadline
from parkmind.decision.geometric.candidates import Candidate, CandidateBuilder, arc_poses
from parkmind.scene.pose import wrap_angle

POCKET_LENGTH = 1.5  # [m] the goal is a pocket when every straight move out of it is blocked this soon
MOVE_LENGTH = 3.0  # [m] longest shuffle move considered
STEP = 0.04  # [m] footprint sampling along a move (the stops are this precise)
FRACTIONS = (0.25, 0.5, 0.75)  # [-] a move also stops at these fractions of its free length
PREFIX = 0.25  # [m] first piece of a two-piece move (another curvature after it)
MIN_MOVE = 0.10  # [m] shorter moves are not stops
RELIEF = 0.08  # [m] the first part of a move out of the goal only needs C_free (the goal may be tight)
CELL = 0.05  # [m] stops closer than this ...
CELL_HEADING = math.radians(1.5)  # [rad] ... and with headings closer than this are one node
EXIT_LENGTH = 3.0  # [m] an exit sweep reaches the exit clearance within this length
EXIT_STEP = 0.10  # [m] sampling of the exit test
STRAIGHTEN = (0.0, 0.5, 1.0, 1.5, 2.5, 4.0)  # [m] straights tried between the exit sweep and the counter-sweep
MAX_NODES = 4000  # [-] stops of one search, at most (a deterministic budget)


def _prefix(ok: np.ndarray) -> int:
    bad = np.flatnonzero(~ok)
    return int(bad[0]) if len(bad) else len(ok)


class PocketSearch:
    """Breadth-first shuffles out of a confined goal (see the module docstring)."""

    def __init__(self, builder: CandidateBuilder, options):
        self.b = builder
        self.o = options
        kmax = builder.kmax
        self.kappas = [0.0] + [s * kmax / f for f in options.radius_factors[:2] for s in (1.0, -1.0)]

    def _sweeps(self, pose: np.ndarray, gear: int, length: float, kappas, step: float, relief: float):
        """Per curvature: its poses and the length of their free prefix (one batched test)."""
        paths = [arc_poses(pose, gear, k, length, step) for k in kappas]
        allp = np.vstack(paths)
        s = np.concatenate([np.arange(len(p)) * (length / (len(p) - 1)) for p in paths])
        ok = self.b.free.free_many(allp, np.where(s <= relief, 0.0, self.o.swing_margin))
        out, b0 = [], 0
        for k, p in zip(kappas, paths):
            out.append((k, p, _prefix(ok[b0:b0 + len(p)])))
            b0 += len(p)
        return out

    def is_pocket(self, root: np.ndarray) -> bool:
        """Every straight move out of ``root``, forward and reverse, is blocked within POCKET_LENGTH."""
        for gear in (1, -1):
            (_, p, n), = self._sweeps(root, gear, POCKET_LENGTH, [0.0], STEP, RELIEF)
            if n == len(p):
                return False
        return True

    def _moves(self, pose: np.ndarray, gear: int, relief: float, two_piece: bool = False):
        """Stops of the moves out of ``pose`` in ``gear``: ``(pose, kappa, length, note)``. A move is
        one arc (or straight), or with ``two_piece`` also ``PREFIX`` of one curvature, then another."""
        paths = []  # (poses, index where the last piece starts, note words of the first piece)
        for kappa in self.kappas:
            paths.append((arc_poses(pose, gear, kappa, MOVE_LENGTH, STEP), 0, kappa, None))
        if two_piece:
            for first in self.kappas:
                head = arc_poses(pose, gear, first, PREFIX, STEP)
                for kappa in self.kappas:
                    if kappa != first:
                        tail = arc_poses(head[-1], gear, kappa, MOVE_LENGTH - PREFIX, STEP)
                        paths.append((np.vstack([head, tail[1:]]), len(head) - 1, kappa, first))
        allp = np.vstack([p[0] for p in paths])
        s = np.concatenate([np.arange(len(p[0])) * STEP for p in paths])
        ok = self.b.free.free_many(allp, np.where(s <= relief, 0.0, self.o.swing_margin))
        tight = int(round(self.o.pocket_tight / STEP))
        out, b0 = [], 0
        for poses, start, kappa, first in paths:
            n = _prefix(ok[b0:b0 + len(poses)])
            b0 += len(poses)
            free = n - 1
            if free <= start:
                continue  # blocked within the first piece (which the one-piece moves cover)
            idx = {free - tight} if n < len(poses) else {free}
            idx |= {start + int(round(f * (free - start))) for f in FRACTIONS}
            for i in sorted(idx):
                if i > start and i * STEP >= MIN_MOVE:
                    note = _note(gear, kappa, (i - start) * STEP, self.b.kmax)
                    if first is not None:
                        note = f"{_note(gear, first, PREFIX, self.b.kmax)}, then {note.split(' ', 1)[1]}"
                    out.append((poses[i].copy(), kappa, i * STEP, note))
        return out

    def _exit(self, pose: np.ndarray, gear: int):
        """The first exit sweep out of ``pose`` in ``gear``: ``(pose of largest clearance, kappa,
        length)``, or None."""
        for kappa, p, n in self._sweeps(pose, gear, EXIT_LENGTH, self.kappas, EXIT_STEP, 0.0):
            if n > 1:
                clear = self.b.free.clearance(p[:n])
                if float(np.max(clear)) >= self.o.pocket_exit:
                    i = int(np.argmax(clear))
                    return p[i].copy(), kappa, i * EXIT_STEP
        return None

    @staticmethod
    def _cell(pose: np.ndarray) -> tuple:
        return (int(math.floor(pose[0] / CELL)), int(math.floor(pose[1] / CELL)),
                int(math.floor(float(wrap_angle(pose[2])) / CELL_HEADING)))

    def search(self, root, two_piece: bool = False) -> tuple[list, list[int]]:
        """Nodes ``(pose, parent, gear, depth, note)`` and the exit nodes, in breadth-first order."""
        root = np.asarray(root, dtype=float)
        nodes = [(root, -1, 0, 0, "")]
        seen = {(*self._cell(root), 0)}
        exits: list[int] = []
        self.exit_moves: dict[int, tuple] = {}
        frontier = [0]
        for depth in range(1, self.o.pocket_depth + 1):
            current_deadline().check("the geometric decider's pocket search")
            nxt = []
            for i in frontier:
                pose, _, g, _, _ = nodes[i]
                for gear in ((1, -1) if g == 0 else (-g,)):
                    for p, _kappa, _length, note in self._moves(pose, gear, RELIEF if i == 0 else 0.0, two_piece):
                        key = (*self._cell(p), gear)  # the gear decides the next move (a shuffle alternates)
                        if key in seen or len(nodes) >= MAX_NODES:
                            continue
                        seen.add(key)
                        nodes.append((p, i, gear, depth, note))
                        j = len(nodes) - 1
                        out = self._exit(p, -gear)
                        if out is None:
                            nxt.append(j)
                        else:
                            exits.append(j)
                            self.exit_moves[j] = out
            frontier = nxt
            if len(exits) >= self.o.pocket_chains or not frontier:
                break
        return nodes, exits

    def candidates(self, root) -> list[Candidate]:
        """The stops of the chains to the first ``pocket_chains`` exits (none if ``root`` is not in a
        pocket), as goal-side candidates (source ``"pocket"``)."""
        root = np.asarray(root, dtype=float)
        if self.o.pocket_chains == 0 or not self.is_pocket(root):
            return []
        nodes, exits = self.search(root)
        if not exits:  # the slot is too short for single arcs: try moves of two pieces (slower)
            nodes, exits = self.search(root, two_piece=True)
        out: list[Candidate] = []
        taken: set[int] = set()
        for j in exits[: self.o.pocket_chains]:
            chain = []
            k = j
            while k > 0:
                chain.append(k)
                k = nodes[k][1]
            chain.reverse()
            for depth, k in enumerate(chain, start=1):
                if k in taken:
                    continue
                taken.add(k)
                pose, _, gear, _, _ = nodes[k]
                note = "; ".join(nodes[m][4] for m in chain[:depth])
                c = self.b.make(pose, "pocket", depth, nodes[chain[0]][2], note, gear)
                out.append(Candidate(c.pose, c.source, c.clearance, c.openness, c.depth, c.root_gear, c.note,
                                     c.gear, tight=True))
            # the chain's link to the rest of the plan: where the exit sweep has the most room, and
            # after the counter-sweep that turns the car back parallel to the goal (an S-curve out)
            pose, kappa, length = self.exit_moves[j]
            gear = -nodes[j][2]
            note = "; ".join(nodes[m][4] for m in chain) + "; " + _note(gear, kappa, length, self.b.kmax)
            out.append(self.b.make(pose, "pocket", len(chain) + 1, nodes[chain[0]][2], note + " out of the pocket", gear))
            back = self._straighten(pose, gear, -kappa, float(root[2]))
            if back is not None:
                out.append(self.b.make(back, "pocket", len(chain) + 1, nodes[chain[0]][2],
                                       f"{note}, then on until parallel to the goal, out of the pocket", gear))
        return out

    def _straighten(self, pose: np.ndarray, gear: int, kappa: float, heading: float):
        """The pose where a straight of one of ``STRAIGHTEN`` lengths, then a sweep at ``kappa``, out
        of ``pose`` is parallel to ``heading`` again (the shortest such move that is free), or None."""
        turn = abs(float(wrap_angle(heading - pose[2])))
        if kappa == 0.0 or turn < 1e-3:
            return None
        for straight in STRAIGHTEN:
            line = arc_poses(pose, gear, 0.0, straight, EXIT_STEP) if straight > 0.0 else pose[None]
            path = np.vstack([line, arc_poses(line[-1], gear, kappa, turn / abs(kappa), EXIT_STEP)[1:]])
            if np.all(self.b.free.free(path, self.o.swing_margin)):
                return path[-1].copy()
        return None


def _note(gear: int, kappa: float, length: float, kmax: float) -> str:
    word = "forward" if gear > 0 else "reverse"
    if kappa == 0.0:
        return f"{word} {length:.2f} m straight"
    side = "left" if kappa * gear > 0 else "right"
    return f"{word} {length:.2f} m {side} at {abs(kappa) / kmax:.0%} lock"
