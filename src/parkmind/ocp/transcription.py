"""Direct multiple-shooting transcription of the segment OCP (paper eq. 8) into a CasADi NLP.

Sizes and the dynamics come from the vehicle's kinematic model (:mod:`parkmind.kinematics`,
``nx`` states, ``nu`` controls; the car: 5 and 2).

Decision vector ``w`` (in this order): knot states ``X (N+1, nx)``, controls ``U (N, nu)``, the
free horizon ``T`` [s] (``dt = T / N``), and per knot ``t = 1..N`` and environment piece ``j``
the hyperplane angle ``PHI``, offset ``B`` and obstacle slack ``S`` (each ``(N, P)``).

Everything except the *structure* ``(N, P, V, integrator, substeps, solver)`` is a parameter or
a bound: initial state, anchor, terminal tolerances, mode (via the velocity bounds), cost
weights, vehicle geometry and the piece vertices. The NLP is built once per structure with SX
symbols (``expand`` is implicit for SX) and cached, so a typical segment only pays for IPOPT.
The cache is a bounded LRU (:data:`DEFAULT_CACHE_SIZE` structures, :func:`set_cache_size`,
environment variable ``PARKMIND_NLP_CACHE_SIZE``; :func:`cache_info` has the statistics).
Each knot ``t`` has its own ``P`` piece slots (the pieces near that part of the guess), so the
row count grows with the local clutter, not with the whole scene. Unused slots hold far-away
dummy triangles, and pieces with fewer than ``V`` vertices repeat their centroid (a strictly
interior point, so its rows are never active).

Constraint rows ``g`` (in this order): dynamics defects ``(N, nx) == 0``; separation rows
``(N, P, 8 + V) >= 0`` (:func:`parkmind.ocp.collision.separation_rows`: the corners of knot
``t`` and of knot ``t - 1`` against the same hyperplane, then the piece vertices); then
per rate of the model's ``interval_rates`` (the car: ``v``; the robot: ``v``, ``omega``) its
value times ``dt`` for knots 1..N-1 (travel per interval, ``|.| <= max_step``: bounds the motion
between knots, see docs/ocp.md); terminal disc ``|p_T - p_i|^2 <= r_i^2``. The terminal heading window,
``v_T = 0``, the exact-point goal (a goal region of radius 0), the mode sign of ``v`` and the actuator limits are bounds.
"""

from __future__ import annotations

import os
from collections import OrderedDict
from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np

from parkmind.errors import ConfigError
from parkmind.kinematics import Bicycle, KinematicModel, get_model
from parkmind.ocp.collision import footprint_corner_expr, separation_rows
from parkmind.ocp.model import INTEGRATORS

# parameter layout (names and sizes, before the N- and P-dependent blocks): the model's stage-term
# weights (``KinematicModel.stage_terms``), then these
SCALAR_WEIGHT_NAMES = ("w_time", "w_slack", "w_slack2", "w_stop", "w_plane")
WEIGHT_NAMES = ("w_a", "w_steer_rate", "w_delta", "w_v") + SCALAR_WEIGHT_NAMES  # the car's (bicycle)


def weight_names(model: KinematicModel) -> tuple[str, ...]:
    """:class:`parkmind.ocp.segment.CostWeights` fields in parameter order for ``model``."""
    return tuple(term[2] for term in model.stage_terms) + SCALAR_WEIGHT_NAMES
N_MIN_ALLOWED = 2


@dataclass(frozen=True)
class MultipleShooting:
    """Multiple shooting with ``N`` intervals (``None``: chosen per segment from the guess length,
    see :class:`parkmind.ocp.segment.SegmentOptions`) and an explicit ``integrator`` (``"rk4"`` or
    ``"euler"``) with ``substeps`` steps per interval."""

    N: int | None = None
    integrator: str = "rk4"
    substeps: int = 1

    def __post_init__(self) -> None:
        if self.integrator not in INTEGRATORS:
            raise ValueError(f"unknown integrator {self.integrator!r}; known: {', '.join(INTEGRATORS)}")
        if self.N is not None and int(self.N) < N_MIN_ALLOWED:
            raise ValueError(f"N must be >= {N_MIN_ALLOWED}, got {self.N}")
        if int(self.substeps) < 1:
            raise ValueError(f"substeps must be >= 1, got {self.substeps}")


@dataclass(frozen=True)
class Layout:
    """Sizes and offsets of the decision vector, parameters and constraints of one structure."""

    N: int
    P: int
    V: int
    model_name: str = "bicycle"

    @property
    def model(self) -> KinematicModel:
        return get_model(self.model_name)

    @property
    def nx(self) -> int:
        return self.model.nx

    @property
    def nu(self) -> int:
        return self.model.nu

    @property
    def n_rates(self) -> int:
        """Rows per knot bounded per interval (``interval_rates``)."""
        return len(self.model.interval_rates(np.zeros((self.nx, 1))))

    # decision vector
    @property
    def n_x(self) -> int:
        return (self.N + 1) * self.nx

    @property
    def n_u(self) -> int:
        return self.N * self.nu

    @property
    def n_w(self) -> int:
        return self.n_x + self.n_u + 1 + 3 * self.N * self.P

    def split_w(self, w: np.ndarray) -> dict:
        w = np.asarray(w, dtype=float).ravel()
        o = 0
        X = w[o : o + self.n_x].reshape(self.N + 1, self.nx)
        o += self.n_x
        U = w[o : o + self.n_u].reshape(self.N, self.nu)
        o += self.n_u
        T = float(w[o])
        o += 1
        npj = self.N * self.P
        PHI = w[o : o + npj].reshape(self.N, self.P)
        B = w[o + npj : o + 2 * npj].reshape(self.N, self.P)
        S = w[o + 2 * npj : o + 3 * npj].reshape(self.N, self.P)
        return {"X": X, "U": U, "T": T, "PHI": PHI, "B": B, "S": S}

    def join_w(self, X, U, T, PHI, B, S) -> np.ndarray:
        return np.concatenate([np.ravel(X), np.ravel(U), [float(T)], np.ravel(PHI), np.ravel(B), np.ravel(S)])

    # parameters: model parameters (the car: wheelbase), body corners (4x2), anchor (3), w_pos,
    # w_theta, weights, margins per (knot 1..N, slot) (N, P), piece vertices per knot (N, P, V, 2),
    # plane references PHI0, B0 (N, P)
    @property
    def n_weights(self) -> int:
        return len(self.model.stage_terms) + len(SCALAR_WEIGHT_NAMES)

    @property
    def n_p(self) -> int:
        return self.model.n_params + 8 + 3 + 2 + self.n_weights + self.N * self.P * (1 + self.V * 2 + 2)

    def join_p(self, model_params, corners_body, anchor, w_pos, w_theta, weights, margins, vertices, phi0, b0) -> np.ndarray:
        return np.concatenate(
            [
                np.asarray(model_params, dtype=float).ravel(),
                np.asarray(corners_body, dtype=float).ravel(),
                np.asarray(anchor, dtype=float),
                [float(w_pos), float(w_theta)],
                np.asarray(weights, dtype=float),
                np.asarray(margins, dtype=float).ravel(),
                np.asarray(vertices, dtype=float).ravel(),
                np.ravel(phi0),
                np.ravel(b0),
            ]
        )

    # constraints
    @property
    def n_g_dyn(self) -> int:
        return self.N * self.nx

    @property
    def rows_per_pair(self) -> int:
        return 8 + self.V

    @property
    def n_g_sep(self) -> int:
        return self.N * self.P * self.rows_per_pair

    @property
    def n_g(self) -> int:
        return self.n_g_dyn + self.n_g_sep + self.n_rates * (self.N - 1) + 1


@dataclass(frozen=True, eq=False)
class SegmentNLP:
    """A built, cached NLP: the CasADi solver plus its layout (internal to ``parkmind.ocp``)."""

    layout: Layout
    solver: object  # casadi.Function (nlpsol)
    integrator: str
    substeps: int


def _symbolic_problem(layout: Layout, integrator: str, substeps: int) -> dict:
    N, P, V = layout.N, layout.P, layout.V
    model, NX, NU = layout.model, layout.nx, layout.nu
    w = ca.SX.sym("w", layout.n_w)
    p = ca.SX.sym("p", layout.n_p)
    # -- unpack decision variables
    o = 0
    X = ca.reshape(w[o : o + layout.n_x], NX, N + 1)  # column t = knot t
    o += layout.n_x
    U = ca.reshape(w[o : o + layout.n_u], NU, N)
    o += layout.n_u
    T = w[o]
    o += 1
    npj = N * P
    PHI = ca.reshape(w[o : o + npj], P, N)  # column t-1 = knot t
    B = ca.reshape(w[o + npj : o + 2 * npj], P, N)
    S = ca.reshape(w[o + 2 * npj : o + 3 * npj], P, N)
    # -- unpack parameters
    o = 0
    L = p[o : o + model.n_params]
    o += model.n_params
    cb = ca.reshape(p[o : o + 8], 2, 4)  # column k = corner k
    o += 8
    anchor = p[o : o + 3]
    o += 3
    w_pos, w_theta = p[o], p[o + 1]
    o += 2
    names = weight_names(model)
    wt = {name: p[o + i] for i, name in enumerate(names)}
    o += len(names)
    margins = ca.reshape(p[o : o + npj], P, N)  # column t-1 = knot t
    o += npj
    nv = N * P * V
    verts = ca.reshape(p[o : o + nv * 2], 2, nv)  # column (t*P + j)*V + m = vertex m, slot j, knot t+1
    o += nv * 2
    PHI0 = ca.reshape(p[o : o + npj], P, N)
    B0 = ca.reshape(p[o + npj : o + 2 * npj], P, N)

    dt = T / N
    step_fn, stage_fn, sep_fn = _knot_functions(P, V, integrator, substeps, model.name)
    # mapped over the N intervals / knots 1..N (built in C++, not in a Python loop)
    x_next = step_fn.map(N)(X[:, :N], U, dt, L)
    g_dyn = [ca.vec(X[:, 1:] - x_next)]  # column t = interval t
    weights_stage = ca.vertcat(*[wt[term[2]] for term in model.stage_terms])
    stage = dt * ca.sum2(stage_fn.map(N)(X[:, :N], U, weights_stage))
    rows = sep_fn.map(N)(X[:, 1:], X[:, :N], PHI, B, S, margins, verts, cb)  # (P * (8 + V), N)
    g_sep = [ca.vec(rows)]
    slack_cost = wt["w_slack"] * ca.sum1(ca.vec(S)) + wt["w_slack2"] * ca.sumsqr(S)
    plane_cost = wt["w_plane"] * (ca.sumsqr(PHI - PHI0) + ca.sumsqr(B - B0))
    xT = X[:, N]
    dtheta = xT[2] - anchor[2]
    terminal = w_pos * ((xT[0] - anchor[0]) ** 2 + (xT[1] - anchor[1]) ** 2) + w_theta * dtheta**2
    terminal += wt["w_stop"] * xT[3] ** 2
    f = stage + wt["w_time"] * T + slack_cost + plane_cost + terminal
    # travel (and turn) per interval of knots 1..N-1, bounded by the model's interval steps
    g_step = ca.vertcat(*[(rate * dt).T for rate in model.interval_rates(X[:, 1:N], lib=ca)])
    g_term = (xT[0] - anchor[0]) ** 2 + (xT[1] - anchor[1]) ** 2
    g = ca.vertcat(*g_dyn, *g_sep, g_step, g_term)
    assert g.shape[0] == layout.n_g
    return {"x": w, "p": p, "f": f, "g": g}


@lru_cache(maxsize=64)
def _knot_functions(P: int, V: int, integrator: str, substeps: int, model_name: str = "bicycle"):
    """CasADi functions of one interval / knot: RK4 step, stage cost, separation rows."""
    model = get_model(model_name)
    NX = model.nx
    x, u, dt = ca.SX.sym("x", NX), ca.SX.sym("u", model.nu), ca.SX.sym("dt")
    L = ca.SX.sym("L", model.n_params)
    step_fn = ca.Function("step", [x, u, dt, L], [model.step(x, u, dt, L, integrator=integrator, substeps=substeps, lib=ca)])
    terms = model.stage_terms
    wst = ca.SX.sym("w", len(terms))
    stage = 0
    for i, (kind, index, _) in enumerate(terms):
        stage = stage + wst[i] * (u if kind == "u" else x)[index] ** 2
    stage_fn = ca.Function("stage", [x, u, wst], [stage])
    phi, b, sl = ca.SX.sym("phi", P), ca.SX.sym("b", P), ca.SX.sym("s", P)
    x_prev, margin = ca.SX.sym("x_prev", NX), ca.SX.sym("margin", P)
    verts, cb = ca.SX.sym("verts", 2, P * V), ca.SX.sym("cb", 2, 4)
    body = [(cb[0, k], cb[1, k]) for k in range(4)]
    corners, corners_prev = footprint_corner_expr(x, body), footprint_corner_expr(x_prev, body)
    rows = []
    for j in range(P):
        vj = [(verts[0, j * V + m], verts[1, j * V + m]) for m in range(V)]
        rows.extend(separation_rows(corners, phi[j], b[j], sl[j], margin[j], []))
        # the same hyperplane also clears the previous knot's footprint: it then separates their
        # convex hull, which contains the swept footprint of the interval up to the arc sagitta
        rows.extend(separation_rows(corners_prev, phi[j], b[j], sl[j], margin[j], vj))
    sep_fn = ca.Function("separation", [x, x_prev, phi, b, sl, margin, verts, cb], [ca.vertcat(*rows)])
    return step_fn, stage_fn, sep_fn


# -- the cache of built NLPs: least recently used, bounded ------------------------------------------
DEFAULT_CACHE_SIZE = 32  # [-] built NLP structures kept; override with PARKMIND_NLP_CACHE_SIZE or set_cache_size
CACHE_SIZE_ENV = "PARKMIND_NLP_CACHE_SIZE"


def _env_cache_size() -> int:
    raw = os.environ.get(CACHE_SIZE_ENV, "").strip()
    if not raw:
        return DEFAULT_CACHE_SIZE
    try:
        value = int(raw)
    except ValueError:
        raise ConfigError(f"{CACHE_SIZE_ENV}={raw!r} is not an integer; set it to the number of NLPs to keep (>= 1)") from None
    if value < 1:
        raise ConfigError(f"{CACHE_SIZE_ENV}={raw!r} must be >= 1 (the NLP being solved must stay cached)")
    return value


@dataclass(frozen=True)
class CacheInfo:
    """Statistics of the NLP cache (since the process started or :func:`clear_cache`)."""

    entries: int  # NLPs cached now
    max_entries: int  # the LRU bound
    hits: int
    misses: int  # builds
    evictions: int


_CACHE: "OrderedDict[tuple, SegmentNLP]" = OrderedDict()  # least recently used first
_STATS = {"max_entries": None, "hits": 0, "misses": 0, "evictions": 0}


def _max_entries() -> int:
    if _STATS["max_entries"] is None:
        _STATS["max_entries"] = _env_cache_size()
    return _STATS["max_entries"]


def _evict(limit: int) -> None:
    while len(_CACHE) > limit:
        _CACHE.popitem(last=False)
        _STATS["evictions"] += 1


def set_cache_size(max_entries: int) -> None:
    """Keep at most ``max_entries`` (>= 1) built NLPs; evicts the least recently used at once."""
    if isinstance(max_entries, bool) or not isinstance(max_entries, int) or max_entries < 1:
        raise ConfigError(f"the NLP cache size must be an integer >= 1, got {max_entries!r}")
    _STATS["max_entries"] = max_entries
    _evict(max_entries)


def cache_info() -> CacheInfo:
    """Entries, bound, hits, misses (builds) and evictions of the NLP cache."""
    return CacheInfo(len(_CACHE), _max_entries(), _STATS["hits"], _STATS["misses"], _STATS["evictions"])


def build_nlp(N: int, P: int, V: int, transcription: MultipleShooting, solver, model: KinematicModel = Bicycle()) -> SegmentNLP:
    """The NLP for one structure, built on first use and cached (keyed also on the solver).

    The cache is an LRU of at most ``cache_info().max_entries`` NLPs (default
    :data:`DEFAULT_CACHE_SIZE`, or the environment variable ``PARKMIND_NLP_CACHE_SIZE``, or
    :func:`set_cache_size`): an entry costs about 30 MB at N=40, P=4 and 380 MB at N=300, P=16
    (docs/planners.md). A solver with a ``wrap(function)`` method (e.g.
    :class:`parkmind.ocp.budgeted.BudgetedIpopt`) wraps the built ``nlpsol`` function."""
    key = (N, P, V, transcription.integrator, transcription.substeps, solver.key(), model.name)
    nlp = _CACHE.get(key)
    if nlp is not None:
        _CACHE.move_to_end(key)
        _STATS["hits"] += 1
        return nlp
    layout = Layout(N, P, V, model.name)
    problem = _symbolic_problem(layout, transcription.integrator, transcription.substeps)
    prefix = "segment" if model.name == "bicycle" else "segment_" + "".join(c if c.isalnum() else "x" for c in model.name)
    fn = ca.nlpsol(f"{prefix}_N{N}_P{P}_V{V}", solver.plugin, problem, solver.options())
    wrap = getattr(solver, "wrap", None)
    nlp = SegmentNLP(layout, wrap(fn) if wrap is not None else fn, transcription.integrator, transcription.substeps)
    _STATS["misses"] += 1
    _CACHE[key] = nlp
    _evict(_max_entries())
    return nlp


def clear_cache() -> None:
    """Forget every built NLP (frees memory; the next solve rebuilds) and reset the statistics."""
    _CACHE.clear()
    _STATS.update(hits=0, misses=0, evictions=0)
