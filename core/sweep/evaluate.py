"""Evaluation of a chunk of grid points: the operating point and every technique's margins at each.

The points of one model (same parameter values) are evaluated together, on stacked arrays
(:mod:`~armrank.core.sweep.batch`), or one by one through each technique's full analysis (the
reference the batched path is tested against).  With ``hold="equilibria"`` the passive joints that
are not on a grid axis are first solved for an equilibrium on the branch through the ``--at`` point
(:func:`~armrank.core.operating.continuation.follow_branch`).  A point depends only on its own
coordinates: results do not depend on the chunking.
"""

from __future__ import annotations

import contextlib
import gc
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from armrank.core.analysis.pipeline import Arm, choose_io, choose_point
from armrank.core.analysis.request import Request
from armrank.core.linear.options import SWEEP
from armrank.core.linear.registry import TechniqueFn
from armrank.core.model.io import IO
from armrank.core.model.protocol import ArmDynamics
from armrank.core.operating.continuation import follow_branch
from armrank.core.operating.point import OperatingPoint
from armrank.core.sweep.grid import Axis, SweepOptions, SweepPoint
from armrank.core.sweep.margins import TechniquePoint, TestMargins, distance_bracket, lel_sigma_min, margins_of
from armrank.core.sweep.models import model_for
from armrank.core.sweep.points import Chunk, PointColumns, TestColumns, maker


def _wrap(q: np.ndarray, types: Sequence[str]) -> np.ndarray:
    """``q`` with its revolute coordinates wrapped to [-pi, pi] (and -0.0 made 0.0)."""
    out = q.copy()
    for i, t in enumerate(types):
        if t == "R":
            out[i] = math.remainder(out[i], 2 * math.pi)
    return out + 0.0


def evaluate_chunk(request: Request, axes: list[Axis], opts: SweepOptions, indices: list[int],
                   model: ArmDynamics | None = None, batched: bool = True) -> list[tuple[int, SweepPoint]]:
    """:func:`evaluate_chunk_columns`' points as ``(flat, SweepPoint)`` records, in flat order."""
    with paused_gc():
        return evaluate_chunk_columns(request, axes, opts, indices, model, batched).pairs()


def evaluate_chunk_columns(request: Request, axes: list[Axis], opts: SweepOptions, indices: list[int],
                           model: ArmDynamics | None = None, batched: bool = True, columns: bool = True) -> Chunk:
    """Evaluate the grid points with flat ``indices`` of ``request``'s arm, motors, outputs and point (those
    :func:`~armrank.core.sweep.run.run_sweep` fixed); the model is built once per process.

    ``batched`` evaluates the points of one model together on stacked arrays (:mod:`~armrank.core.sweep.batch`);
    ``False`` runs each technique's full analysis point by point (the reference the batched path is tested
    against).  A sweep is a map of float64 verdicts and margins: no rank test goes to extended precision here,
    nor computes the distance to uncontrollability within the rank test (the opt-in metric ``distance``
    computes it once per recorded test, :func:`~armrank.core.sweep.margins.distance_bracket`): every technique
    runs with ``options=SWEEP`` (:mod:`~armrank.core.linear.options`).  The batched points come back as columns
    (:class:`~armrank.core.sweep.points.PointColumns`); ``columns=False`` makes their records instead, one object
    per point (the old path, which the tests compare the columns with)."""
    with paused_gc():
        return _evaluate_chunk(request, axes, opts, indices, model, batched, columns)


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


def _evaluate_chunk(request: Request, axes: list[Axis], opts: SweepOptions, indices: list[int],
                    model: ArmDynamics | None, batched: bool = True, columns: bool = True) -> Chunk:
    base_model = model_for(request, model)
    io = choose_io(request, Arm(base_model, None, None))
    q_base = choose_point(request, base_model, io).q
    shape = tuple(len(a.values) for a in axes)
    q_axes = {a.index for a in axes if a.kind == "q"}
    passive = [j for j in range(base_model.n) if j not in io.actuated]
    free = [j for j in passive if j not in q_axes]
    groups: dict[tuple, Group | list[tuple[int, tuple, np.ndarray, bool]]] = {}  # parameter values -> the points
    models: dict[tuple, ArmDynamics] = {}
    flat_idx = np.asarray(indices, dtype=np.int64)
    idx_cols = np.unravel_index(flat_idx, shape) if len(indices) else tuple(np.zeros(0, np.int64) for _ in shape)
    Q = np.broadcast_to(q_base, (len(indices), base_model.n)).copy()
    for a, col in zip(axes, idx_cols, strict=True):
        if a.kind == "q":
            Q[:, a.index] = a.values[col]
    idx_arr = np.stack(idx_cols, axis=1) if len(indices) else np.zeros((0, len(shape)), np.int64)
    p_axes = [(k, a) for k, a in enumerate(axes) if a.kind == "param"]
    solve = bool(passive and free and opts.hold == "equilibria")
    if not p_axes and not solve:  # one model, no equilibria to solve: the points as they are, as arrays
        groups[()] = Group(flat_idx, idx_arr, Q, np.zeros(len(indices), dtype=bool))
        models[()] = base_model
    idx_rows = idx_arr.tolist() if p_axes or solve else []
    for r, flat in enumerate(flat_idx.tolist() if p_axes or solve else ()):
        idx = tuple(idx_rows[r])
        key = tuple(sorted((a.name, float(a.values[idx[k]])) for k, a in p_axes))
        m = models.get(key)
        if m is None:
            m = models[key] = base_model.with_params(dict(key)) if key else base_model
        q = Q[r]
        solved = False
        if solve:
            qs, ok = follow_branch(m, q_base, q, free)
            if ok:
                qs = _wrap(qs, base_model.joint_types)
                solved = bool(np.abs(qs - q).max() > 1e-12)
                q = qs
        listed = groups.setdefault(key, [])
        assert isinstance(listed, list)
        listed.append((flat, idx, q, solved))
    out = Chunk()
    for key, pts in groups.items():
        g = pts if isinstance(pts, Group) else Group.of(pts, base_model.n, len(shape))
        if batched:
            c = _points_batched(models[key], g, io, opts, columns)
            out.columns += c.columns
            out.objects += c.objects
        else:
            out.objects += _points_pointwise(models[key], g, io, opts)
    return out


@dataclass
class Group:
    """Grid points of one model: their flat indices, their indices on the axes, their coordinates and whether the
    passive joints were solved there."""

    flat: np.ndarray  # (k,) int64
    index: np.ndarray  # (k, axes) int64
    Q: np.ndarray  # (k, n)
    solved: np.ndarray  # (k,) bool

    @classmethod
    def of(cls, pts: list[tuple[int, tuple, np.ndarray, bool]], n: int, d: int) -> Group:
        return cls(np.array([p[0] for p in pts], dtype=np.int64), np.array([p[1] for p in pts], dtype=np.int64).reshape(len(pts), d),
                   np.array([p[2] for p in pts], dtype=float).reshape(len(pts), n), np.array([p[3] for p in pts], dtype=bool))

    def __len__(self) -> int:
        return len(self.flat)

    def point(self, r: int) -> tuple[int, tuple, np.ndarray, bool]:
        """Row ``r`` as ``(flat, index, q, solved)``."""
        return int(self.flat[r]), tuple(self.index[r].tolist()), self.Q[r], bool(self.solved[r])


def _points_pointwise(m: ArmDynamics, g: Group, io: IO, opts: SweepOptions) -> list[tuple[int, SweepPoint]]:
    """Each point on its own: the operating point, the LEL Jacobian, each technique's full analysis."""
    from armrank.core.linear.common import end_effector_jacobian
    from armrank.core.linear.registry import REGISTRY
    from armrank.core.operating.point import operating_point

    technique_fn = {t.id: t.run for t in REGISTRY}
    out = []
    for flat, idx, q, solved in map(g.point, range(len(g))):
        pt = operating_point(m, q, io, "sweep point")
        lel = None
        if m.ee is not None and "lel" in opts.metrics:
            lel = lel_sigma_min(end_effector_jacobian(m, q))
        techs: dict[str, TechniquePoint] | None = None
        if pt.equilibrium or opts.hold != "equilibria":
            techs = {tid: _technique_point(technique_fn[tid], m, pt, io, opts.metrics) for tid in opts.techniques}
        out.append((flat, SweepPoint(list(idx), q, pt.u, bool(pt.equilibrium), bool(solved), lel, techs)))
    return out


def _points_batched(m: ArmDynamics, g: Group, io: IO, opts: SweepOptions, columns: bool = True) -> Chunk:
    """All points of one model at once (:mod:`~armrank.core.sweep.batch`), as columns (:mod:`~armrank.core.sweep.points`);
    the points the stacked path leaves out run pointwise, as records."""
    from armrank.core.errors import ComputationError
    from armrank.core.linear.rank import DECIDER
    from armrank.core.linear.registry import REGISTRY
    from armrank.core.operating.point import held_inputs, operating_point
    from armrank.core.sweep import batch
    from armrank.core.sweep.escalate import KALMAN_BOUND

    Q, k = g.Q, len(g)
    st = m.eval_batch(Q)
    U, held = held_inputs(m, st.X, io)
    run = held | (opts.hold != "equilibria")
    lel = None
    if m.ee is not None and "lel" in opts.metrics:
        J = st.J
        assert J is not None
        if J.shape[1] <= J.shape[2]:
            from armrank.core.sweep.roundoff import lel_error, to_quanta

            svJ = np.linalg.svd(J, compute_uv=False)
            lel = to_quanta(svJ.min(axis=1), lel_error(svJ.max(axis=1), J.shape[1:]))
        else:
            lel = np.zeros(k)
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
            tests = tuple(t for t in ("controllability", "observability") if t in opts.metrics)
            for tid in opts.techniques:
                if batch.batchable(tid, m):
                    stacked[tid] = batch.stacked_technique(tid, m, sub, U[sel], D0, io, usable, tests,
                                                           escalate=opts.staircase == "unclear")
    row_of = np.full(k, -1, dtype=np.int64)
    row_of[sel] = np.arange(sel.size)
    technique_fn = {t.id: t.run for t in REGISTRY}
    dist = "distance" in opts.metrics
    N2 = 2 * m.n
    # a point goes to the columns when every technique asked for was stacked there (or it has no verdicts)
    pointwise_row = np.zeros(sel.size, dtype=bool)
    for tid in opts.techniques:
        pointwise_row |= stacked[tid].pointwise if tid in stacked else True
    slow = np.zeros(k, dtype=bool) if columns else np.ones(k, dtype=bool)
    slow[sel] |= pointwise_row
    fast = np.flatnonzero(~slow)
    cols: list[PointColumns] = []
    if fast.size:
        frow = np.maximum(row_of[fast], 0)  # stacked rows (0 where not evaluated: unused)
        ev = run[fast]
        tcols = {tid: (_test_columns(s.ctrb, frow, ev, dist, s.A0, s.B0, False),
                       _test_columns(s.obsv, frow, ev, dist, s.A0, s.D0, True)) for tid, s in stacked.items()}
        cols.append(PointColumns(
            flat=g.flat[fast], index=g.index[fast], q=Q[fast], u=U[fast], equilibrium=held[fast], solved=g.solved[fast],
            lel=None if lel is None else np.asarray(lel, dtype=float)[fast], evaluated=ev, full_rank=N2,
            tests={tid: tcols.get(tid, (None, None)) for tid in opts.techniques}, methods=(DECIDER, KALMAN_BOUND)))
    slow_rows = np.flatnonzero(slow)  # points with verdicts of which some technique runs pointwise (or all, as records)
    made: dict[str, dict[int, TechniquePoint | None]] = {}  # per technique, at their stacked rows: its point (None: pointwise)
    srows = row_of[slow_rows[run[slow_rows]]].tolist()
    for tid, s in stacked.items():
        pws = s.pointwise[srows].tolist()
        c, o = _test_margins(s.ctrb, N2, dist, s.A0, s.B0, False, srows, pws), _test_margins(s.obsv, N2, dist, s.A0, s.D0, True, srows, pws)
        made[tid] = {r: None if pw else _technique_point_of(True, None, ci, oi) for r, pw, ci, oi in zip(srows, pws, c, o, strict=True)}
    lel_list = [None] * k if lel is None else [float(x) for x in lel]
    held_list, rows, run_list = held.tolist(), row_of.tolist(), run.tolist()
    out = []
    for p in slow_rows.tolist():
        flat, idx, q, solved = g.point(p)
        if not run_list[p]:
            out.append((flat, _sweep_point_of(list(idx), q, U[p], held_list[p], solved, lel_list[p], None)))
            continue
        techs: dict[str, TechniquePoint] = {}
        pt = None
        r = rows[p]
        for tid in opts.techniques:
            tp = made[tid][r] if tid in made else None
            if tp is None:
                pt = pt or operating_point(m, q, io, "sweep point")
                tp = _technique_point(technique_fn[tid], m, pt, io, opts.metrics)
            techs[tid] = tp
        out.append((flat, _sweep_point_of(list(idx), q, U[p], held_list[p], solved, lel_list[p], techs)))
    return Chunk(cols, out)


def _test_columns(t, frow: np.ndarray, ev: np.ndarray, dist: bool, A0: np.ndarray, M: np.ndarray,
                  observe: bool) -> TestColumns | None:
    """A stacked test's columns at the chunk's batched points (``frow``: their stacked rows, ``ev``: evaluated), with
    the distance bracket of each evaluated one with ``dist`` (None when the test was not asked for)."""
    if t is None:
        return None
    tau = low = None
    if dist:
        b = [distance_bracket(None, A0[r], M[r], observe) if e else {"tau": None, "tau_lower": None}
             for r, e in zip(frow.tolist(), ev.tolist(), strict=True)]
        tau, low = [x["tau"] for x in b], [x["tau_lower"] for x in b]
    return TestColumns(t.rank[frow], t.ran[frow], t.sigma_min[frow], t.pbh[frow], t.staircase[frow], tau, low)


def _test_margins(t, N2: int, dist: bool, A0: np.ndarray, M: np.ndarray, observe: bool, rows: list[int],
                  pointwise: list[bool]) -> list[TestMargins | None]:
    """A stacked test's :class:`TestMargins` at the stacked ``rows`` (all None when the test was not asked for), made
    from Python lists (one conversion per chunk, not a numpy scalar per point); with ``dist`` the distance bracket
    of each row's pair (``M`` is ``B0``, or ``D0`` for observability) but the rows left to the pointwise path."""
    from armrank.core.linear.rank import DECIDER
    from armrank.core.sweep.escalate import KALMAN_BOUND

    if t is None:
        return [None] * len(rows)
    ranks, ran = t.rank[rows].tolist(), t.ran[rows].tolist()
    stair = [float(x) if r else None for x, r in zip(t.staircase[rows].tolist(), ran, strict=True)]
    out: list[TestMargins | None] = []
    for j, (k, sig, pbh) in enumerate(zip(ranks, t.sigma_min[rows].tolist(), t.pbh[rows].tolist(), strict=True)):
        tau = tau_lower = None
        if dist and not pointwise[j]:
            b = distance_bracket(None, A0[rows[j]], M[rows[j]], observe)
            tau, tau_lower = b["tau"], b["tau_lower"]
        out.append(_test_margins_of(k >= N2, k, DECIDER if ran[j] else KALMAN_BOUND, sig, pbh, stair[j], tau, tau_lower))
    return out


_test_margins_of = maker(TestMargins)
_technique_point_of = maker(TechniquePoint)
_sweep_point_of = maker(SweepPoint)


def _select(st, rows: np.ndarray):
    """The stacked dynamics at some of its points."""
    from armrank.core.model.stacked import StackedDynamics

    return StackedDynamics(st.Q[rows], st.W[rows], st.X[rows], lambda: st.dX[rows], st.Vlin[rows], st.F[rows],
                           lambda: st.dW[rows], lambda: None if st.J is None else st.J[rows])


def _technique_point(fn: TechniqueFn, m: ArmDynamics, pt: OperatingPoint, io: IO, metrics: tuple[str, ...]) -> TechniquePoint:
    """One technique at one point: its margins for the requested metrics, or why it does not apply."""
    from armrank.core.errors import ComputationError

    try:
        r = fn(m, pt, io, options=SWEEP)  # a map of float64 verdicts and margins: no mpmath, no distance in the test
    except ComputationError as e:
        return TechniquePoint(False, str(e))
    if not r.applicable:
        return TechniquePoint(False, r.reason)
    (A0, B0, D0), (ctr, obs) = r.system(), r.tests()
    dist = "distance" in metrics
    return TechniquePoint(
        True, None,
        margins_of(ctr, A0, B0, False, dist) if "controllability" in metrics else None,
        margins_of(obs, A0, D0, True, dist) if "observability" in metrics else None,
    )
