"""Sweeps: every technique's verdicts and margins over a grid of configurations and parameters.

A grid is the product of :class:`Axis` values: joint coordinates (``q2=-pi:pi:181``) and model
parameters (``m3=0.1:1:10``).  At each point armrank builds the operating point, runs the
techniques and records, per technique, the verdicts, the ranks and two margins of each test:

- ``sigma_min``: the smallest of the 2n singular values of the Kalman matrix ``C0`` / ``O0``
  (eqs. 6-7), the quantity whose rank the paper reads (scale-dependent, tiny for long chains);
- ``staircase`` (when the rank test ran one): the smallest singular value of the full-rank blocks
  of the staircase form that decided the verdict;
- ``pbh``: the PBH margin ``min over eigenvalues s of A0 of sigma_min([A0 - s I, B0])`` (and of
  ``[A0 - s I; D0]`` for observability): zero exactly where the test fails, less sensitive to the
  conditioning of the Kalman matrix;

and, when the model has an end effector, ``lel_sigma_min``, the smallest singular value of the
end-effector Jacobian ``J(q)`` (where theorem LEL of Kreutz loses rank).  With the metric
``distance`` (not in the default set: it costs one Gu test per rank test and point, ~10-300 ms)
each recorded test also has ``tau`` and ``tau_lower``, the bracket of the distance to
uncontrollability (unobservability) of :func:`~armrank.core.linear.distance.distance`, of which the
PBH margin is only an upper bound.

An under-actuated arm can be held only on its equilibria (``X(q) = u`` with ``u`` zero on the
passive joints).  With ``hold="equilibria"`` (the default) armrank solves, at each point, the
passive joints that are not on a grid axis for ``X_passive(q) = 0``, following the branch of
equilibria through the ``at`` point (continuation, :func:`~armrank.core.operating.continuation.follow_branch`); a point that still is
not an equilibrium is recorded with ``equilibrium = false`` and no verdicts.  ``hold="any"`` evaluates it anyway (the linearization of a moving arm).

The grid is cut into chunks; each worker builds the model once (a per-process cache keyed by the
model's recipe) and evaluates whole chunks.  Local runs use a process pool; ``scheduler=`` sends
the chunks to a Dask ``distributed`` cluster.  Results do not depend on the chunking.
"""

from __future__ import annotations

import contextlib
import gc
import math
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import Any, TypeGuard

import numpy as np

from armrank.core.errors import ComputationError, InputError
from armrank.core.linear.registry import IDS, TechniqueFn
from armrank.core.linear.result import RankTest
from armrank.core.model.io import IO
from armrank.core.model.protocol import ArmDynamics
from armrank.core.numbers import number
from armrank.core.operating.continuation import follow_branch
from armrank.core.operating.point import OperatingPoint

SCHEMA = "armrank.sweep/1"
TECHNIQUE_IDS = IDS
METRICS = ("controllability", "observability", "lel", "distance")
DEFAULT_METRICS = ("controllability", "observability", "lel")  # "distance" is opt-in: a Gu test per rank test and point
MAX_POINTS = 2_000_000
CHUNK_TIMEOUT_S = 900.0
"""Seconds a Dask sweep waits for the next chunk to finish before it stops (a worker hung on a chunk)."""
POLL_S = 0.1  # the Dask driver's polling period: the latency of a signal and of the timeout
BLAS_ENV = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


@dataclass(frozen=True)
class Recipe:
    """How to build the model in any process: the CLI's TARGET and options."""

    target: str
    n: int | None = None
    sets: tuple[tuple[str, str], ...] = ()
    base: str | None = None
    tip: str | None = None

    def build(self):
        return self.resolve()[0]

    def resolve(self):
        """``(model, default_actuated, default_sensed)`` as :func:`~armrank.core.arms.targets.resolve` gives them
        (an under-actuated preset such as ``pendubot`` brings its own actuation)."""
        from armrank.core.arms.targets import resolve

        return resolve(self.target, self.n, dict(self.sets), base=self.base, tip=self.tip)


@dataclass
class Axis:
    name: str
    kind: str  # "q" (joint coordinate, index) | "param"
    values: np.ndarray
    index: int | None = None  # joint index for kind "q"

    def as_dict(self) -> dict:
        return {"name": self.name, "kind": self.kind, "values": self.values}


@dataclass(frozen=True)
class TestMargins:
    """One rank test at one grid point: the verdict and its margins (see the module docstring)."""

    full: bool
    rank: int
    method: str
    sigma_min: float  # smallest of the 2n singular values of C0 / O0 (eqs. 6-7)
    pbh: float  # min over the eigenvalues s of A0 of sigma_min([A0 - sI, B0]) (or [A0 - sI; D0])
    staircase: float | None = None  # smallest singular value of the staircase blocks, when one ran
    tau: float | None = None  # the distance to losing the rank, upper bound (metric "distance")
    tau_lower: float | None = None  # its certified lower bound

    def to_json(self, prefix: str) -> dict:
        """The flat keys of the sweep JSON: ``ctrb_full``, ``ctrb_rank`` ... (``prefix`` ctrb | obsv)."""
        out: dict = {f"{prefix}_full": self.full, f"{prefix}_rank": self.rank, f"{prefix}_method": self.method,
                     f"{prefix}_sigma_min": self.sigma_min, f"{prefix}_pbh": self.pbh}
        for key in ("staircase", "tau", "tau_lower"):
            if getattr(self, key) is not None:
                out[f"{prefix}_{key}"] = getattr(self, key)
        return out

    @classmethod
    def from_json(cls, d: dict, prefix: str) -> TestMargins | None:
        if f"{prefix}_full" not in d:
            return None
        return cls(bool(d[f"{prefix}_full"]), int(d[f"{prefix}_rank"]), str(d[f"{prefix}_method"]),
                   float(d[f"{prefix}_sigma_min"]), float(d[f"{prefix}_pbh"]), d.get(f"{prefix}_staircase"),
                   d.get(f"{prefix}_tau"), d.get(f"{prefix}_tau_lower"))


TEST_PREFIXES = {"ctrb": "controllability", "obsv": "observability"}
MARGIN_NAMES = {"pbh": "margin (PBH)", "staircase": "staircase margin", "sigma_min": "smallest singular value of the Kalman matrix",
                "full": "verdict (1 = full rank)", "rank": "rank", "tau": "distance (tau, upper bound)",
                "tau_lower": "distance (tau, certified lower bound)"}


def metric_name(key: str) -> str:
    """The words for a flat metric key: ``ctrb_pbh`` -> ``controllability margin (PBH)``,
    ``lel_sigma_min`` -> ``smallest singular value of J(q) (LEL)``; an unknown key is returned as is.
    Margins are singular values of matrices that mix the units of positions and velocities (1/s, 1/s^2
    and the inputs' units), so they are compared on a log scale, not read as a physical quantity."""
    if key == "lel_sigma_min":
        return "smallest singular value of J(q) (LEL)"
    if key == "equilibrium":
        return "equilibrium (1 = yes)"
    prefix, _, rest = key.partition("_")
    if prefix in TEST_PREFIXES and rest in MARGIN_NAMES:
        return f"{TEST_PREFIXES[prefix]} {MARGIN_NAMES[rest]}"
    return key


@dataclass(frozen=True)
class TechniquePoint:
    """One technique at one grid point: not applicable (with the reason) or its rank tests."""

    applicable: bool
    reason: str | None = None
    controllability: TestMargins | None = None
    observability: TestMargins | None = None

    def to_json(self) -> dict:
        if not self.applicable:
            return {"applicable": False, "reason": self.reason}
        out: dict = {"applicable": True}
        if self.controllability is not None:
            out.update(self.controllability.to_json("ctrb"))
        if self.observability is not None:
            out.update(self.observability.to_json("obsv"))
        return out

    @classmethod
    def from_json(cls, d: dict) -> TechniquePoint:
        if not d.get("applicable"):
            return cls(False, d.get("reason"))
        return cls(True, None, TestMargins.from_json(d, "ctrb"), TestMargins.from_json(d, "obsv"))

    def metric(self, key: str) -> float | None:
        """A flat key such as ``ctrb_pbh`` or ``obsv_full`` as a number (None when not recorded)."""
        prefix, _, name = key.partition("_")
        test = getattr(self, TEST_PREFIXES[prefix]) if prefix in TEST_PREFIXES else None
        v = None if test is None else getattr(test, name, None)
        return None if v is None else float(v)


@dataclass(frozen=True)
class SweepPoint:
    """One evaluated grid point: where (``index`` into the axes, ``q``, the holding ``u``), whether it is
    an equilibrium, and per technique its tests (``techniques`` None: not evaluated, not an equilibrium)."""

    index: list[int]
    q: np.ndarray
    u: np.ndarray
    equilibrium: bool
    solved_passive: bool
    lel_sigma_min: float | None = None  # smallest singular value of the end-effector Jacobian
    techniques: dict[str, TechniquePoint] | None = None

    def to_json(self) -> dict:
        out: dict = {"index": self.index, "q": self.q, "u": self.u, "equilibrium": self.equilibrium,
                     "solved_passive": self.solved_passive}
        if self.lel_sigma_min is not None:
            out["lel_sigma_min"] = self.lel_sigma_min
        out["techniques"] = None if self.techniques is None else {k: t.to_json() for k, t in self.techniques.items()}
        return out

    @classmethod
    def from_json(cls, d: dict) -> SweepPoint:
        techs = d.get("techniques")
        return cls([int(i) for i in d["index"]], np.asarray(d["q"], float), np.asarray(d["u"], float),
                   bool(d["equilibrium"]), bool(d.get("solved_passive", False)), d.get("lel_sigma_min"),
                   None if techs is None else {k: TechniquePoint.from_json(t) for k, t in techs.items()})

    def metric(self, key: str, technique: str | None = None) -> float | None:
        """``key`` of the point itself (``equilibrium``, ``lel_sigma_min``) or of one technique."""
        if technique is None:
            v = {"equilibrium": self.equilibrium, "solved_passive": self.solved_passive,
                 "lel_sigma_min": self.lel_sigma_min}.get(key)
            return None if v is None else float(v)
        t = (self.techniques or {}).get(technique)
        return None if t is None else t.metric(key)


@dataclass
class SweepOptions:
    actuated: str | None = None
    sensed: str | None = None
    at: str = "origin"
    techniques: tuple[str, ...] = TECHNIQUE_IDS
    metrics: tuple[str, ...] = DEFAULT_METRICS
    hold: str = "equilibria"  # "equilibria" | "any"


@dataclass
class SweepResult:
    recipe: Recipe | None
    model_name: str
    n: int
    axes: list[Axis]
    options: SweepOptions
    actuated: list[int]
    sensed: list[str]
    points: list[SweepPoint | None]  # grid order (C order over the axes); None = not computed
    interrupted: bool = False
    workers: int = 1
    scheduler: str | None = None
    notes: list[str] = field(default_factory=list)
    stopped: str = ""  # why the run ended short of the grid other than by an interrupt (a chunk that timed out)

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(a.values) for a in self.axes)

    @property
    def done(self) -> int:
        return sum(p is not None for p in self.points)

    def grid(self, key: str, technique: str | None = None) -> np.ndarray:
        """A float grid of one metric (NaN where not computed): ``key`` like ``ctrb_pbh``,
        ``obsv_sigma_min``, ``controllable``, ``lel_sigma_min``, ``equilibrium``."""
        out = np.full(len(self.points), np.nan)
        for i, p in enumerate(self.points):
            v = None if p is None else p.metric(key, technique)
            if v is not None:
                out[i] = v
        return out.reshape(self.shape)

    def as_dict(self) -> dict:
        return {
            "schema": SCHEMA,
            "target": None if self.recipe is None else {
                "target": self.recipe.target, "n": self.recipe.n, "sets": dict(self.recipe.sets),
                "base": self.recipe.base, "tip": self.recipe.tip},
            "arm": {"name": self.model_name, "n": self.n},
            "axes": [a.as_dict() for a in self.axes],
            "shape": list(self.shape),
            "actuated": [j + 1 for j in self.actuated],
            "sensed": self.sensed,
            "at": self.options.at,
            "hold": self.options.hold,
            "techniques": list(self.options.techniques),
            "metrics": list(self.options.metrics),
            "points": [None if p is None else p.to_json() for p in self.points],
            "done": self.done,
            "complete": self.done == len(self.points),
            "notes": self.notes,
        }


# --- parsing -------------------------------------------------------------------------------
def parse_over(text: str, model: ArmDynamics) -> Axis:
    """``NAME=start:stop:count`` (inclusive, evenly spaced) or ``NAME=v1,v2,...``; NAME is ``qK`` or
    a parameter of the model."""
    field_name = "over"
    if "=" not in text:
        raise InputError(field_name, f"{text!r} is not NAME=start:stop:count", "q2=-pi:pi:181, m3=0.1:1:10, l1=0.2,0.3")
    name, spec = (s.strip() for s in text.split("=", 1))
    params = list(model.param_values())
    m = re.fullmatch(r"q(\d+)", name)
    if m:
        k = int(m.group(1))
        if not 1 <= k <= model.n:
            raise InputError(field_name, f"{name!r}: the arm has joints 1..{model.n}", f"q1..q{model.n}")
        kind, index = "q", k - 1
    elif name in params:
        kind, index = "param", None
    else:
        raise InputError(field_name, f"{name!r} is neither a joint coordinate nor a parameter of {model.name!r}",
                         f"q1..q{model.n}, " + ", ".join(params))
    f = f"over {name}"
    if ":" in spec:
        parts = spec.split(":")
        if len(parts) != 3:
            raise InputError(f, f"{spec!r} is not start:stop:count", "e.g. -pi:pi:181")
        a, b = number(parts[0], f), number(parts[1], f)
        try:
            cnt = int(parts[2]) if len(parts[2].strip()) <= 12 else MAX_POINTS + 1
        except ValueError:
            raise InputError(f, f"count {parts[2]!r} is not an integer", "an integer >= 1") from None
        if not 1 <= cnt <= MAX_POINTS:  # before anything is allocated
            raise InputError(f, f"count {parts[2].strip()} is out of range", f"1..{MAX_POINTS}, the grid's cap")
        values = np.linspace(a, b, cnt)
    else:
        if not spec.strip():
            raise InputError(f, "no values given", "start:stop:count or v1,v2,...")
        items = spec.split(",")
        if len(items) > MAX_POINTS:
            raise InputError(f, f"{len(items)} values", f"at most {MAX_POINTS} (the grid's cap)")
        values = np.array([number(p, f) for p in items])
    if kind == "param" and np.any(values < 0):
        raise InputError(f, "parameter values must be >= 0")
    return Axis(name, kind, values, index)


# --- evaluation of one chunk ----------------------------------------------------------------
_MODELS: dict[Any, Any] = {}  # per-process cache: recipe -> (model, default actuated, default sensed), built once per worker


def _resolved(recipe: Recipe):
    r = _MODELS.get(recipe)
    if r is None:
        r = _MODELS[recipe] = recipe.resolve()
    return r


def _model_for(recipe: Recipe | None, model: ArmDynamics | None = None) -> ArmDynamics:
    """``model`` when given (in-process runs), else the recipe's model, built once per process."""
    if model is not None:
        return model
    if recipe is None:
        raise InputError("TARGET", "a sweep needs a TARGET or a model")
    return _resolved(recipe)[0]


def _pbh_margin(A: np.ndarray, M: np.ndarray, observe: bool) -> float:
    """``min_s sigma_min([A - s I, B])`` (or of ``[A - s I; D]``) over the eigenvalues s of A."""
    N = A.shape[0]
    if M.size == 0:
        return 0.0
    lam = np.linalg.eigvals(A)
    shifted = A[None, :, :] - lam[:, None, None] * np.eye(N)[None]
    Mb = np.broadcast_to(M.astype(complex), (lam.size,) + M.shape)
    P = np.concatenate([shifted, Mb], axis=1 if observe else 2)
    return float(np.linalg.svd(P, compute_uv=False)[:, -1].min())


def _margins(t: RankTest, A: np.ndarray, M: np.ndarray, observe: bool, with_distance: bool = False) -> TestMargins:
    sv = np.asarray(t.singular_values, float)
    N = t.required
    details = t.details if isinstance(t.details, dict) else {}
    pb = details.get("pbh")
    pbh = pb.get("margin") if isinstance(pb, dict) else None  # the rank test's own PBH, when it ran one
    st = details.get("staircase")
    stair = st.get("margin") if isinstance(st, dict) else None  # smallest singular value of the staircase blocks
    return TestMargins(
        full=bool(t.full),
        rank=int(t.rank),
        method=t.method,
        sigma_min=float(sv[N - 1]) if sv.size >= N else 0.0,
        pbh=float(pbh) if isinstance(pbh, (int, float)) else _pbh_margin(A, M, observe),
        staircase=float(stair) if isinstance(stair, (int, float)) else None,
        **(_tau(details.get("distance"), A, M, observe) if with_distance else {}),
    )


def _tau(d: Any, A: np.ndarray, M: np.ndarray, observe: bool) -> dict:
    """``tau`` and ``tau_lower`` of a test: the rank test's own bracket, or computed on ``(A, B)`` (``(A^T, D^T)``)."""
    if not (isinstance(d, dict) and _is_real(d.get("upper")) and _is_real(d.get("lower"))):
        from armrank.core.linear.distance import distance

        t = distance(A.T, M.T) if observe else distance(A, M)
        return {"tau": t.upper, "tau_lower": float(t.lower or 0.0)}
    return {"tau": float(d["upper"]), "tau_lower": float(d["lower"])}


def _wrap(q: np.ndarray, types: Sequence[str]) -> np.ndarray:
    out = q.copy()
    for i, t in enumerate(types):
        if t == "R":
            out[i] = math.remainder(out[i], 2 * math.pi)
    return out + 0.0


def evaluate_chunk(recipe: Recipe | None, axes: list[Axis], opts: SweepOptions, indices: list[int],
                   model: ArmDynamics | None = None, batched: bool = True) -> list[tuple[int, SweepPoint]]:
    """Evaluate the grid points with flat ``indices``; the model is built once per process.

    ``batched`` evaluates the points of one model together on stacked arrays (:mod:`~armrank.core.sweep.batch`);
    ``False`` runs each technique's full analysis point by point (the reference the batched path is tested
    against).  A sweep is a map of float64 verdicts and margins: no rank test goes to extended precision here,
    nor computes the distance to uncontrollability within the rank test (the opt-in metric ``distance``
    computes it once per recorded test, :func:`_tau`)."""
    from armrank.core.linear import distance
    from armrank.core.linear.float64 import float64_only

    with float64_only(), distance.skipped(), paused_gc():
        return _evaluate_chunk(recipe, axes, opts, indices, model, batched)


@contextlib.contextmanager
def paused_gc():
    """The cyclic garbage collector off while a sweep builds its points (and their JSON): the points are
    trees of arrays, numbers and dicts, which reference counting frees, but each automatic collection
    walks every live object, the symbolic model's expressions included (0.7 of 4.9 s on the 181 x 181
    2R sweep).  Collection resumes afterwards, as it was."""
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()


def _evaluate_chunk(recipe: Recipe | None, axes: list[Axis], opts: SweepOptions, indices: list[int],
                    model: ArmDynamics | None, batched: bool = True) -> list[tuple[int, SweepPoint]]:
    from armrank.core.model.io import ee_unavailable, parse_actuated, parse_sensed
    from armrank.core.operating.point import parse_at

    base_model = _model_for(recipe, model)
    io = IO(parse_actuated(opts.actuated, base_model.n), parse_sensed(opts.sensed, base_model.n, ee_unavailable(base_model)))
    q_base = parse_at(opts.at, base_model, io).q
    shape = tuple(len(a.values) for a in axes)
    q_axes = {a.index for a in axes if a.kind == "q"}
    passive = [j for j in range(base_model.n) if j not in io.actuated]
    free = [j for j in passive if j not in q_axes]
    groups: dict[tuple, list[tuple[int, tuple, np.ndarray, bool]]] = {}  # parameter values -> (flat, index, q, solved)
    models: dict[tuple, ArmDynamics] = {}
    for flat in indices:
        idx = np.unravel_index(flat, shape)
        q = q_base.copy()
        pvals = {}
        for a, i in zip(axes, idx, strict=True):
            if a.kind == "q":
                q[a.index] = a.values[i]
            else:
                pvals[a.name] = float(a.values[i])
        key = tuple(sorted(pvals.items()))
        m = models.get(key)
        if m is None:
            m = models[key] = base_model.with_params(pvals) if pvals else base_model
        solved = False
        if passive and free and opts.hold == "equilibria":
            qs, ok = follow_branch(m, q_base, q, free)
            if ok:
                qs = _wrap(qs, base_model.joint_types)
                solved = bool(np.abs(qs - q).max() > 1e-12)
                q = qs
        groups.setdefault(key, []).append((flat, tuple(int(i) for i in idx), q, solved))
    out: list[tuple[int, SweepPoint]] = []
    for key, pts in groups.items():
        evaluate = _points_batched if batched else _points_pointwise
        out += evaluate(models[key], pts, io, opts)
    out.sort(key=lambda fr: fr[0])
    return out


def _points_pointwise(m: ArmDynamics, pts: list, io: IO, opts: SweepOptions) -> list[tuple[int, SweepPoint]]:
    """Each point on its own: the operating point, the LEL Jacobian, each technique's full analysis."""
    from armrank.core.linear.common import end_effector_jacobian
    from armrank.core.linear.registry import REGISTRY
    from armrank.core.operating.point import operating_point

    technique_fn = {t.id: t.run for t in REGISTRY}
    out = []
    for flat, idx, q, solved in pts:
        pt = operating_point(m, q, io, "sweep point")
        lel = None
        if m.ee is not None and "lel" in opts.metrics:
            lel = _lel(end_effector_jacobian(m, q))
        techs: dict[str, TechniquePoint] | None = None
        if pt.equilibrium or opts.hold != "equilibria":
            techs = {tid: _technique_point(technique_fn[tid], m, pt, io, opts.metrics) for tid in opts.techniques}
        out.append((flat, SweepPoint(list(idx), q, pt.u, bool(pt.equilibrium), bool(solved), lel, techs)))
    return out


def _lel(J: np.ndarray) -> float:
    """Smallest singular value of the end-effector Jacobian (zero when it has more rows than columns)."""
    return float(np.linalg.svd(J, compute_uv=False).min()) if J.shape[0] <= J.shape[1] else 0.0


def _points_batched(m: ArmDynamics, pts: list, io: IO, opts: SweepOptions) -> list[tuple[int, SweepPoint]]:
    """All points of one model at once (:mod:`~armrank.core.sweep.batch`); the staircase and the points the
    stacked path leaves out run pointwise."""
    from armrank.core.errors import ComputationError
    from armrank.core.linear.rank import DECIDER
    from armrank.core.linear.registry import REGISTRY
    from armrank.core.operating.point import held_inputs, operating_point
    from armrank.core.sweep import batch

    Q = np.array([q for _, _, q, _ in pts], dtype=float).reshape(len(pts), m.n)
    st = m.eval_batch(Q)
    U, held = held_inputs(m, st.X, io)
    run = held | (opts.hold != "equilibria")
    lel = None
    if m.ee is not None and "lel" in opts.metrics:
        J = st.J
        assert J is not None
        lel = np.linalg.svd(J, compute_uv=False).min(axis=1) if J.shape[1] <= J.shape[2] else np.zeros(len(pts))
    sel = np.flatnonzero(run)
    stacked: dict[str, batch.StackedTechnique] = {}
    if sel.size:
        sub = _select(st, sel)
        usable = batch.usable_inertia(sub)
        try:
            D0 = batch.output_stack(sub, io, m.n)
        except ComputationError:
            D0 = None
        if D0 is not None:
            for tid in opts.techniques:
                if batch.batchable(tid, m):
                    stacked[tid] = batch.stacked_technique(tid, m, sub, U[sel], D0, io, usable)
    row_of = {int(p): r for r, p in enumerate(sel)}
    technique_fn = {t.id: t.run for t in REGISTRY}
    out = []
    for p, (flat, idx, q, solved) in enumerate(pts):
        techs: dict[str, TechniquePoint] | None = None
        if run[p]:
            techs = {}
            pt = None
            for tid in opts.techniques:
                s, r = stacked.get(tid), row_of[p]
                if s is None or s.pointwise[r]:
                    pt = pt or operating_point(m, q, io, "sweep point")
                    techs[tid] = _technique_point(technique_fn[tid], m, pt, io, opts.metrics)
                    continue
                N2 = 2 * m.n
                dist = "distance" in opts.metrics
                techs[tid] = TechniquePoint(
                    True, None,
                    TestMargins(bool(s.ctrb_dim[r] >= N2), int(s.ctrb_dim[r]), DECIDER, float(s.ctrb.sigma_min[r]),
                                float(s.ctrb.pbh[r]), float(s.ctrb_margin[r]),
                                **(_tau(None, s.A0[r], s.B0[r], False) if dist else {})) if "controllability" in opts.metrics else None,
                    TestMargins(bool(s.obsv_dim[r] >= N2), int(s.obsv_dim[r]), DECIDER, float(s.obsv.sigma_min[r]),
                                float(s.obsv.pbh[r]), float(s.obsv_margin[r]),
                                **(_tau(None, s.A0[r], s.D0[r], True) if dist else {})) if "observability" in opts.metrics else None,
                )
        out.append((flat, SweepPoint(list(idx), q, U[p], bool(held[p]), bool(solved),
                                     None if lel is None else float(lel[p]), techs)))
    return out


def _select(st, rows: np.ndarray):
    """The stacked dynamics at some of its points."""
    from armrank.core.model.stacked import StackedDynamics

    return StackedDynamics(st.Q[rows], st.W[rows], st.X[rows], st.dX[rows], st.Vlin[rows], st.F[rows],
                           lambda: st.dW[rows], lambda: None if st.J is None else st.J[rows])


def _technique_point(fn: TechniqueFn, m: ArmDynamics, pt: OperatingPoint, io: IO, metrics: tuple[str, ...]) -> TechniquePoint:
    """One technique at one point: its margins for the requested metrics, or why it does not apply."""
    from armrank.core.errors import ComputationError

    try:
        r = fn(m, pt, io)
    except ComputationError as e:
        return TechniquePoint(False, str(e))
    if not r.applicable:
        return TechniquePoint(False, r.reason)
    (A0, B0, D0), (ctr, obs) = r.system(), r.tests()
    dist = "distance" in metrics
    return TechniquePoint(
        True, None,
        _margins(ctr, A0, B0, False, dist) if "controllability" in metrics else None,
        _margins(obs, A0, D0, True, dist) if "observability" in metrics else None,
    )


def _dask_chunk(args):
    recipe, axes, opts, indices = args
    return evaluate_chunk(recipe, axes, opts, indices)


def _pool_init(recipe: Recipe) -> None:
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's: it keeps what is done
    _model_for(recipe)  # build once per worker process


def _pool_chunk(args):
    recipe, axes, opts, indices = args
    return evaluate_chunk(recipe, axes, opts, indices)


# --- driver -------------------------------------------------------------------------------
def chunks_of(total: int, workers: int, chunk: int | None = None) -> list[list[int]]:
    size = chunk or max(1, min(2000, math.ceil(total / max(1, 8 * workers))))
    return [list(range(s, min(total, s + size))) for s in range(0, total, size)]


def run_sweep(
    recipe: Recipe | None,
    overs: list[str],
    opts: SweepOptions | None = None,
    workers: int = 1,
    scheduler: str | None = None,
    progress: Callable[[int, int], None] | None = None,
    chunk: int | None = None,
    model=None,
    chunk_timeout: float = CHUNK_TIMEOUT_S,
) -> SweepResult:
    """Evaluate the grid given by ``overs`` (``--over`` texts).

    ``workers = 1`` runs in this process; ``workers > 1`` uses a local process pool; ``scheduler``
    (``tcp://host:port`` or a ``distributed.Client``) uses Dask.  ``KeyboardInterrupt`` stops the
    run and returns what is done (``interrupted = True``); so does a Dask run in which no chunk
    finishes for ``chunk_timeout`` seconds (a hung worker), with ``stopped`` saying so.  ``model``
    may replace the recipe for in-process runs.
    """
    opts = opts or SweepOptions()
    if isinstance(scheduler, str):
        check_scheduler(scheduler)
    bad = [t for t in opts.techniques if t not in TECHNIQUE_IDS]
    if bad:
        raise InputError("technique", f"unknown technique(s) {', '.join(bad)}", ", ".join(TECHNIQUE_IDS))
    badm = [m for m in opts.metrics if m not in METRICS]
    if badm:
        raise InputError("metric", f"unknown metric(s) {', '.join(badm)}", ", ".join(METRICS))
    if "distance" in opts.metrics and not {"controllability", "observability"} & set(opts.metrics):
        raise InputError("metric", "distance is the distance of a rank test: it needs controllability or observability too",
                         "distance with controllability and/or observability")
    if opts.hold not in ("equilibria", "any"):
        raise InputError("hold", f"{opts.hold!r} is not a policy", "equilibria, any")
    if not (isinstance(chunk_timeout, int | float) and math.isfinite(chunk_timeout) and chunk_timeout > 0):
        raise InputError("chunk-timeout", f"{chunk_timeout!r} is not a number of seconds", "a finite number > 0")
    if not overs:
        raise InputError("over", "a sweep needs at least one axis", "NAME=start:stop:count")
    m0 = _model_for(recipe, model)
    if recipe is not None and model is None:  # the target's own actuation / outputs when not given (one rule, the pipeline's)
        from armrank.core.analysis.pipeline import Arm, choose_io

        _, act0, sens0 = _resolved(recipe)
        own = choose_io(opts.actuated, opts.sensed, Arm.of(m0, act0, sens0))
        opts = replace(opts, actuated=",".join(str(j + 1) for j in own.actuated) or "none", sensed=",".join(own.sensed) or None)
    axes = [parse_over(o, m0) for o in overs]
    names = [a.name for a in axes]
    if len(set(names)) != len(names):
        raise InputError("over", "an axis is given twice", ", ".join(names))
    from armrank.core.model.io import IO, ee_unavailable, parse_actuated, parse_sensed
    from armrank.core.operating.point import parse_at

    io = IO(parse_actuated(opts.actuated, m0.n), parse_sensed(opts.sensed, m0.n, ee_unavailable(m0)))
    parse_at(opts.at, m0, io)  # validate once, here
    total = int(np.prod([len(a.values) for a in axes]))
    if total > MAX_POINTS:
        raise InputError("over", f"the grid has {total} points", f"at most {MAX_POINTS}")
    res = SweepResult(recipe, m0.name, m0.n, axes, opts, io.actuated, io.sensed, [None] * total,
                      workers=workers, scheduler=None if scheduler is None else str(scheduler))
    passive = [j for j in range(m0.n) if j not in io.actuated]
    if passive:
        free = [j + 1 for j in passive if j not in {a.index for a in axes if a.kind == "q"}]
        res.notes.append(
            "under-actuated (passive joint(s) " + ", ".join(str(j + 1) for j in passive) + "): it can be held only on its equilibria; "
            + (f"joint(s) {', '.join(map(str, free))} are solved for X = 0 at every point; " if free and opts.hold == "equilibria" else "")
            + ("points that are not equilibria have no verdicts" if opts.hold == "equilibria"
               else "points that are not equilibria are evaluated anyway (a moving arm)"))
    if m0.ee is None and "lel" in opts.metrics:
        res.notes.append("the model has no end-effector kinematics: no LEL Jacobian")
    parts = chunks_of(total, 1 if scheduler is None and workers <= 1 else workers, chunk)
    done = 0

    def take(chunk_out):
        nonlocal done
        for flat, rec in chunk_out:
            res.points[flat] = rec
        done += len(chunk_out)
        if progress:
            progress(done, total)

    try:
        if scheduler is not None:
            _run_dask(recipe, axes, opts, parts, scheduler, take, chunk_timeout)
        elif workers <= 1 or recipe is None:
            for part in parts:
                take(evaluate_chunk(recipe, axes, opts, part, model=model))
        else:
            _run_pool(recipe, axes, opts, parts, workers, take)
    except KeyboardInterrupt:
        res.interrupted = True
    except ChunkTimeout as e:
        res.interrupted = True
        res.stopped = str(e)
        res.notes.append(f"stopped: {e}")
    return res


def _run_pool(recipe, axes, opts, parts, workers, take) -> None:
    import concurrent.futures as cf
    import multiprocessing as mp
    import os

    ctx = mp.get_context("spawn")  # no fork of a threaded parent; each worker imports and builds once
    # one BLAS thread per worker process (workers x threads <= cores); spawned children read it at import
    saved = {k: os.environ.get(k) for k in BLAS_ENV}
    os.environ.update({k: "1" for k in BLAS_ENV})
    ex = cf.ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_pool_init, initargs=(recipe,))
    caught: list[int] = []
    try:
        with _signals_deferred(caught):
            pending = {ex.submit(_pool_chunk, (recipe, axes, opts, p)) for p in parts}
            while pending:
                if caught:
                    raise KeyboardInterrupt
                done, pending = cf.wait(pending, timeout=0.2, return_when=cf.FIRST_COMPLETED)
                for f in done:
                    take(f.result())
    except KeyboardInterrupt:
        procs = list((getattr(ex, "_processes", None) or {}).values())  # shutdown forgets them
        ex.shutdown(wait=False, cancel_futures=True)
        _stop_workers(procs)  # else the interpreter's exit waits for the running chunks
        if caught:  # the handlers are back in place and no lock is held: deliver the signal now
            _redeliver(caught[0])
        raise
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    ex.shutdown(wait=True)


@contextlib.contextmanager
def _signals_deferred(caught: list[int]):
    """While a process pool runs, SIGINT and SIGTERM only record themselves in ``caught``.

    A Python handler that raises (``KeyboardInterrupt``) can fire inside ``concurrent.futures``
    while it holds a future's lock; the pool's manager thread then blocks on that lock and the
    interpreter's exit waits for it for ever.  The driver polls ``caught`` instead and delivers
    the signal to the previous handler once the pool is stopped (:func:`_redeliver`).  Signals
    whose handler is not a Python function (default, ignored) are left alone; off the main
    thread nothing is installed (``signal.signal`` is the main thread's)."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield caught
        return
    prev = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    for s, h in prev.items():
        if callable(h):
            signal.signal(s, lambda signum, frame: caught.append(signum))
    try:
        yield caught
    finally:
        for s, h in prev.items():
            if callable(h):
                signal.signal(s, h)


def _redeliver(signum: int) -> None:
    """Call the handler now in place for ``signum`` (the CLI's SIGTERM handler records it and raises)."""
    import signal

    h = signal.getsignal(signum)
    if callable(h):
        h(signum, None)


SCHEDULER_SCHEMES = ("tcp", "tls")


class ChunkTimeout(ComputationError):
    """No chunk of a Dask sweep finished within the chunk timeout."""

CONNECT_TIMEOUT_S = 10
"""Seconds to reach a Dask scheduler and hear its handshake; one that accepts and never answers ends here."""


def check_scheduler(text: str) -> str:
    """``tcp://host:port`` (or ``tls://``), refused with the field named before anything is imported or run."""
    from urllib.parse import urlsplit

    allowed = "tcp://HOST:PORT or tls://HOST:PORT"
    try:
        u = urlsplit(text.strip())
        port = u.port
    except ValueError:
        raise InputError("scheduler", f"{text!r} is not a scheduler address", allowed) from None
    if u.scheme not in SCHEDULER_SCHEMES or not u.hostname or port is None or u.path not in ("", "/"):
        raise InputError("scheduler", f"{text!r} is not a scheduler address", allowed)
    return text.strip()


def _connect(Client, address: str):
    """A Dask client of ``address`` within :data:`CONNECT_TIMEOUT_S` of wall-clock time.  Dask's own
    ``timeout`` covers the TCP connect, not a server that accepts and never answers the handshake:
    the client is made in a daemon thread and abandoned when it is late."""
    import threading

    out: dict[str, Any] = {}

    def make() -> None:
        try:
            out["client"] = Client(address, timeout=f"{CONNECT_TIMEOUT_S}s")
        except Exception as e:  # noqa: BLE001 - reported below, in one line
            out["error"] = e

    t = threading.Thread(target=make, name="armrank-dask-connect", daemon=True)
    t.start()
    t.join(CONNECT_TIMEOUT_S + 2)
    if "client" in out:
        return out["client"]
    why = f"{type(out['error']).__name__}: {out['error']}" if "error" in out else f"no answer within {CONNECT_TIMEOUT_S} s"
    raise InputError("scheduler", f"cannot reach the Dask scheduler {address}: {why.splitlines()[0]}", "tcp://host:port")


def _stop_workers(procs: list) -> None:
    """Terminate a process pool's workers (Python 3.11 has no public call for it: the pool's ``_processes``)."""
    for proc in procs:
        with contextlib.suppress(Exception):
            proc.terminate()
    for proc in procs:
        with contextlib.suppress(Exception):
            proc.join(2)
            if proc.is_alive():
                proc.kill()
                proc.join(2)


def _run_dask(recipe, axes, opts, parts, scheduler, take, chunk_timeout: float = CHUNK_TIMEOUT_S) -> None:
    """The chunks on a Dask cluster.  The driver polls the futures (no blocking call into ``distributed``
    that a signal could interrupt while it holds a lock: SIGINT and SIGTERM are recorded, as for the local
    pool, :func:`_signals_deferred`); on a signal, a timeout or a failed chunk the other futures are
    cancelled, then the signal is delivered (``KeyboardInterrupt``) or :class:`ChunkTimeout` raised."""
    import time

    if recipe is None:
        raise InputError("scheduler", "a distributed sweep needs a TARGET the workers can rebuild")
    try:
        from distributed import Client
    except ImportError:
        raise InputError("scheduler", "Dask is not installed: pip install 'armrank[dask]'") from None
    own = not hasattr(scheduler, "submit")
    client = _connect(Client, scheduler) if own else scheduler
    futs: list = []
    caught: list[int] = []
    try:
        with _signals_deferred(caught):
            futs = client.map(_dask_chunk, [(recipe, axes, opts, p) for p in parts], pure=False)
            size = {f.key: len(p) for f, p in zip(futs, parts, strict=True)}
            pending = list(futs)
            last = time.monotonic()
            while pending:
                if caught:
                    raise KeyboardInterrupt
                done = [f for f in pending if f.done()]
                if not done:
                    if time.monotonic() - last > chunk_timeout:
                        running = sum(size[f.key] for f in pending)
                        raise ChunkTimeout(f"no chunk finished on the Dask cluster within {chunk_timeout:g} s: "
                                           f"a worker hangs or is lost; {running} points were not computed")
                    time.sleep(POLL_S)
                    continue
                pending = [f for f in pending if not f.done()]
                for f in done:
                    take(f.result())
                last = time.monotonic()
    except BaseException:
        with contextlib.suppress(Exception):
            client.cancel(futs)
        if caught:  # the handlers are back in place: deliver the signal now, outside distributed
            _redeliver(caught[0])
        raise
    finally:
        if own:
            with contextlib.suppress(Exception):
                client.close(timeout=CONNECT_TIMEOUT_S)


def _bad(where: str, why: str, allowed: str | None = None) -> InputError:
    return InputError(f"target {where}", why, allowed)


def _is_int(v: Any) -> TypeGuard[int]:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_real(v: Any, finite: bool = True) -> TypeGuard[float]:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and (not finite or math.isfinite(v))


def _list_of(v: Any, ok: Callable[[Any], bool], length: int | None = None) -> TypeGuard[list]:
    return isinstance(v, list) and (length is None or len(v) == length) and all(ok(x) for x in v)


def _check_margins(t: dict, prefix: str, n: int, where: str) -> None:
    if f"{prefix}_full" not in t:
        return
    k = f"{where}.{prefix}"
    if not isinstance(t[f"{prefix}_full"], bool):
        raise _bad(f"{k}_full", "is not true/false")
    r = t.get(f"{prefix}_rank")
    if not _is_int(r) or not 0 <= r <= 2 * n:
        raise _bad(f"{k}_rank", f"{r!r} is not a rank of a {2 * n}-state system", f"0..{2 * n}")
    if not isinstance(t.get(f"{prefix}_method"), str):
        raise _bad(f"{k}_method", "is not a text")
    for m in ("sigma_min", "pbh") + tuple(x for x in ("staircase", "tau", "tau_lower") if f"{prefix}_{x}" in t):
        v = t.get(f"{prefix}_{m}")
        if not _is_real(v) or v < 0:
            raise _bad(f"{k}_{m}", f"{v!r} is not a margin", "a finite number >= 0")
    if (f"{prefix}_tau" in t) != (f"{prefix}_tau_lower" in t) or (f"{prefix}_tau" in t and t[f"{prefix}_tau_lower"] > t[f"{prefix}_tau"]):
        raise _bad(f"{k}_tau_lower", f"{t.get(f'{prefix}_tau_lower')!r} is not a lower bound of {k}_tau = {t.get(f'{prefix}_tau')!r}",
                   f"both keys, 0 <= {prefix}_tau_lower <= {prefix}_tau")


def _check_point(p: Any, i: int, shape: tuple[int, ...], n: int, techniques: set[str]) -> None:
    """One point of a sweep file: where it is (its index must be its place in the grid), q and u, its tests."""
    w = f"points[{i}]"
    if p is None:
        return
    if not isinstance(p, dict):
        raise _bad(w, f"is a {type(p).__name__}, not a grid point", "an object, or null for a point not computed")
    want = [int(k) for k in np.unravel_index(i, shape)]
    if p.get("index") != want:
        raise _bad(f"{w}.index", f"{p.get('index')!r} is not the point's place in the grid", str(want))
    for key in ("q", "u"):
        if not _list_of(p.get(key), _is_real, n):
            raise _bad(f"{w}.{key}", f"is not {n} finite numbers")
    for key in ("equilibrium", "solved_passive"):
        if not isinstance(p.get(key, False), bool):
            raise _bad(f"{w}.{key}", "is not true/false")
    lel = p.get("lel_sigma_min")
    if lel is not None and (not _is_real(lel) or lel < 0):
        raise _bad(f"{w}.lel_sigma_min", f"{lel!r} is not a singular value", "a finite number >= 0")
    techs = p.get("techniques")
    if techs is None:
        return
    if not isinstance(techs, dict):
        raise _bad(f"{w}.techniques", "is not an object of techniques")
    for tid, t in techs.items():
        if tid not in techniques:
            raise _bad(f"{w}.techniques", f"{tid!r} is not one of the file's techniques", ", ".join(sorted(techniques)))
        if not isinstance(t, dict) or not isinstance(t.get("applicable"), bool):
            raise _bad(f"{w}.techniques.{tid}", "is not a technique's result (no applicable: true/false)")
        if t["applicable"]:
            for prefix in TEST_PREFIXES:
                _check_margins(t, prefix, n, f"{w}.techniques.{tid}")
        elif not isinstance(t.get("reason"), (str, type(None))):
            raise _bad(f"{w}.techniques.{tid}.reason", "is not a text")


def check_sweep_dict(d: Any) -> None:
    """Validate a sweep file (``armrank.sweep/1``) before use: a hand-edited grid is refused with the
    field named (``InputError`` on ``target <field>``), never reported as computed."""
    if not isinstance(d, dict) or d.get("schema") != SCHEMA:
        raise InputError("target", f"not an armrank sweep (schema {d.get('schema') if isinstance(d, dict) else None!r})", SCHEMA)
    arm = d.get("arm")
    if not isinstance(arm, dict) or not isinstance(arm.get("name"), str) or not _is_int(arm.get("n")) or not 1 <= arm["n"] <= 30:
        raise _bad("arm", "is not {name, n} with n in 1..30")
    n = arm["n"]
    techs = d.get("techniques")
    if not _list_of(techs, lambda t: t in TECHNIQUE_IDS) or not techs or len(set(techs)) != len(techs):
        raise _bad("techniques", f"{techs!r} is not a list of distinct techniques", ", ".join(TECHNIQUE_IDS))
    mets = d.get("metrics")
    if not _list_of(mets, lambda m: m in METRICS) or not mets:
        raise _bad("metrics", f"{mets!r} is not a list of metrics", ", ".join(METRICS))
    if d.get("hold") not in ("equilibria", "any"):
        raise _bad("hold", f"{d.get('hold')!r} is not a policy", "equilibria, any")
    if not isinstance(d.get("at", "origin"), str):
        raise _bad("at", "is not an operating point's text")
    act = d.get("actuated")
    if not _list_of(act, lambda j: _is_int(j) and 1 <= j <= n) or len(set(act)) != len(act):
        raise _bad("actuated", f"{act!r} is not a list of distinct joints", f"1..{n}")
    sensed = d.get("sensed")
    if not _list_of(sensed, lambda x: isinstance(x, str)):
        raise _bad("sensed", f"{sensed!r} is not a list of outputs")
    from armrank.core.model.io import parse_sensed

    try:
        parse_sensed(sensed, n) if sensed else None
    except InputError as e:
        raise _bad("sensed", e.message, e.allowed) from None
    axes = d.get("axes")
    if not isinstance(axes, list) or not axes:
        raise _bad("axes", "is not a non-empty list of axes")
    for k, a in enumerate(axes):
        w = f"axes[{k}]"
        if not isinstance(a, dict) or not isinstance(a.get("name"), str) or a.get("kind") not in ("q", "param"):
            raise _bad(w, "is not {name, kind: q | param, values}")
        m = re.fullmatch(r"q(\d+)", a["name"])
        if a["kind"] == "q" and not (m and 1 <= int(m.group(1)) <= n):
            raise _bad(f"{w}.name", f"{a['name']!r} is not a joint coordinate", f"q1..q{n}")
        vals = a.get("values")
        if not _list_of(vals, _is_real) or not 1 <= len(vals) <= MAX_POINTS:
            raise _bad(f"{w}.values", "is not a list of finite numbers", f"1..{MAX_POINTS} finite numbers")
    shape = tuple(len(a["values"]) for a in axes)
    total = math.prod(shape)
    if total > MAX_POINTS:
        raise _bad("axes", f"the grid has {total} points", f"at most {MAX_POINTS}")
    points = d.get("points")
    if not isinstance(points, list) or len(points) != total:
        raise _bad("points", f"has {len(points) if isinstance(points, list) else 'no'} points for a grid of shape {list(shape)}",
                   f"a list of {total}")
    for i, p in enumerate(points):
        _check_point(p, i, shape, n, set(techs))
    t = d.get("target")
    if t is not None and (not isinstance(t, dict) or not isinstance(t.get("target"), str)
                          or not isinstance(t.get("sets") or {}, dict)):
        raise _bad("target", "is not {target, n, sets, base, tip}")
    if not _list_of(d.get("notes", []), lambda x: isinstance(x, str)):
        raise _bad("notes", "is not a list of texts")


def result_from_dict(d: dict) -> SweepResult:
    """A :class:`SweepResult` back from its canonical JSON (``armrank.sweep/1``), e.g. to report it;
    validated first (:func:`check_sweep_dict`)."""
    check_sweep_dict(d)
    try:
        t = d.get("target")
        recipe = None if t is None else Recipe(t["target"], t.get("n"), tuple(sorted((t.get("sets") or {}).items())),
                                                 t.get("base"), t.get("tip"))
        axes = []
        for a in d["axes"]:
            m = re.fullmatch(r"q(\d+)", a["name"])
            axes.append(Axis(a["name"], a["kind"], np.asarray(a["values"], float), int(m.group(1)) - 1 if a["kind"] == "q" and m else None))
        opts = SweepOptions(at=d["at"], techniques=tuple(d["techniques"]), metrics=tuple(d["metrics"]), hold=d["hold"])
        res = SweepResult(recipe, d["arm"]["name"], int(d["arm"]["n"]), axes, opts, [j - 1 for j in d["actuated"]],
                          list(d["sensed"]), [None if p is None else SweepPoint.from_json(p) for p in d["points"]],
                          interrupted=not d.get("complete", True), notes=list(d.get("notes", [])))
    except (KeyError, TypeError, ValueError) as e:
        raise InputError("target", f"the sweep file is malformed ({type(e).__name__}: {e})", SCHEMA) from None
    if len(res.points) != int(np.prod(res.shape)):
        raise InputError("target", f"the sweep file has {len(res.points)} points for a grid of shape {list(res.shape)}")
    return res
