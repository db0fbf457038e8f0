"""Nonlinear accessibility and observability rank conditions at an operating point.

(Over 500 lines, one concept: the Lie brackets on Taylor jets, their rank per depth and the jet check
are one computation.)

The arm ``W z2' + V z2 + F z2 + X = S u`` (Rubio et al., eqs. 1 and 19) is the affine system
``z' = f(z) + sum_j g_j(z) v_j`` with the holding input ``u0`` in the drift:

    f(z)   = [z2; W^-1 (u0 - V z2 - F z2 - X)],      g_j(z) = [0; W^-1 S e_j].

**Accessibility** (Lie algebra rank condition, Sussmann-Jurdjevic): the rank at ``z0 = (q0, 0)`` of
the brackets of ``{f, g_1..g_m}`` of length ``<= k`` (right-normed, ``[X, Y] = DY X - DX Y``),
reported for ``k = 1..depth``; ``full`` when it reaches ``2n``.  At an equilibrium depth ``k``
contains the Kalman blocks ``B0 .. A0^(k-1) B0`` (eq. 6), so accessibility is never weaker than the
linear test, and it can reach ``2n`` where every linearization is uncontrollable.

**Observability** (Hermann-Krener): the rank at ``z0`` of the gradients of the outputs ``h``
(``qi``, ``dqi``, end effector) and of their Lie derivatives along ``f, g_j`` of order ``<= k-1``,
for ``k = 1..depth`` (depth ``k`` contains ``D0 .. D0 A0^(k-1)``, eq. 7).

How it is computed, exactly (no finite differences):

- depths 1-2 for any ``n`` (and any model, numeric URDF chains too) from derivatives at ``z0`` alone: ``[f, g_j](z0) = -A0 g_j(z0)`` (the
  exact Jacobian ``A0`` of the reference) and ``[g_i, g_j] = 0``; ``dL_f h = dh A0``;
- deeper levels by **truncated Taylor jets**: the Taylor coefficients of ``W``, ``V z2 + F z2 + X``
  and ``h`` at ``z0`` come from symbolic derivatives of the model (cheap: no inverse), ``W^-1`` is the
  truncated Neumann series ``sum_k (-W0^-1 dW)^k W0^-1``, and brackets and Lie derivatives are
  products and derivatives of polynomials.  A bracket of length ``k`` needs the fields to degree
  ``depth - 1``, so the values at ``z0`` are exact up to round-off.  The symbolic ``W^-1`` is never
  formed: its size, and the cost of brackets built on it, grow steeply with ``n``.

The jet of degree ``K`` in ``2n`` variables has ``C(2n + K, K)`` coefficients; a depth whose jets
would exceed ``MAX_MONOMIALS`` coefficients, or whose level would exceed ``MAX_FIELDS`` brackets,
is reported as "not computed" with the reason, so the command never runs unbounded.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations_with_replacement
from math import comb, factorial
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from armrank.core.linear.result import TechniqueResult
from armrank.core.model.io import IO
from armrank.core.model.protocol import ArmDynamics, has_expressions
from armrank.core.operating.point import OperatingPoint

if TYPE_CHECKING:  # annotations only: the numeric engine never imports sympy
    from armrank.core.model.symbolic import ArmModel

DEFAULT_DEPTH = 4
MAX_DEPTH = 12
MAX_MONOMIALS = 2000
MAX_FIELDS = 200


# ----------------------------------------------------------------------------------- jets
class JetSpace:
    """Polynomials of total degree ``<= K`` in ``N`` variables: coefficient arrays of length ``M``."""

    def __init__(self, N: int, K: int):
        from scipy import sparse

        self.N, self.K = N, K
        mons: list[tuple[int, ...]] = []
        for d in range(K + 1):
            for c in combinations_with_replacement(range(N), d):
                powers = [0] * N
                for v in c:
                    powers[v] += 1
                mons.append(tuple(powers))
        self.mons = mons
        self.index = {e: i for i, e in enumerate(mons)}
        self.deg = np.array([sum(e) for e in mons])
        self.M = len(mons)
        upto = [int(np.sum(self.deg <= d)) for d in range(K + 1)]  # mons are sorted by degree
        I, J, T = [], [], []
        for i, a in enumerate(mons):
            for j in range(upto[K - self.deg[i]]):
                I.append(i)
                J.append(j)
                T.append(self.index[tuple(x + y for x, y in zip(a, mons[j], strict=True))])
        self.I, self.J = np.array(I), np.array(J)
        self.S = sparse.csr_matrix((np.ones(len(T)), (np.arange(len(T)), np.array(T))), shape=(len(T), self.M))
        # d/dz_v: coefficient of e (e_v >= 1) moves to e - e_v times e_v
        self.dsrc, self.ddst, self.dfac = [], [], []
        for v in range(N):
            src, dst, fac = [], [], []
            for i, e in enumerate(mons):
                if e[v] > 0:
                    lower = list(e)
                    lower[v] -= 1
                    src.append(i)
                    dst.append(self.index[tuple(lower)])
                    fac.append(float(e[v]))
            self.dsrc.append(np.array(src, dtype=int))
            self.ddst.append(np.array(dst, dtype=int))
            self.dfac.append(np.array(fac))

    def mul(self, a: np.ndarray, b: np.ndarray, spec: str) -> np.ndarray:
        """Jet product contracted by an einsum ``spec`` over the leading axes (last axis: coefficients)."""
        p = np.einsum(spec, a[..., self.I], b[..., self.J])
        shape = p.shape[:-1]
        return np.asarray(self.S.T.dot(p.reshape(-1, p.shape[-1]).T).T).reshape(*shape, self.M)

    def diff(self, a: np.ndarray, v: int) -> np.ndarray:
        out = np.zeros_like(a)
        out[..., self.ddst[v]] = a[..., self.dsrc[v]] * self.dfac[v]
        return out

    def grad(self, a: np.ndarray) -> np.ndarray:
        """``a[..., M] -> [..., N, M]``: the jets of the partial derivatives."""
        return np.stack([self.diff(a, v) for v in range(self.N)], axis=-2)

    def var(self, v: int) -> np.ndarray:
        out = np.zeros(self.M)
        out[self.index[tuple(1 if i == v else 0 for i in range(self.N))]] = 1.0
        return out


def taylor_jet(expr, z: list, z0: dict, space: JetSpace) -> np.ndarray:
    """Taylor coefficients of a sympy expression at ``z0``, by evaluating its tree in jet arithmetic.

    ``Add``, ``Mul``, ``Pow`` (any real exponent, nonzero base), ``sin``, ``cos``, ``exp`` and numbers
    are evaluated on jets (``sin(c + d) = sin c cos d + cos c sin d`` with ``d`` free of a constant
    term, the series truncated at degree ``K``); anything else falls back to repeated symbolic
    derivatives.
    """
    import sympy as sp

    index = {s: i for i, s in enumerate(z)}
    cache: dict = {}
    try:
        return _jev(sp.sympify(expr), index, z0, space, cache)
    except _Unsupported:
        return _taylor_term(sp.sympify(expr), z, z0, space)


class _Unsupported(Exception):
    pass


def _scalar_series(space: JetSpace, d: np.ndarray, coeffs: list[float]) -> np.ndarray:
    """``sum_k coeffs[k] d^k`` for a jet ``d`` without constant term (so ``d^k`` vanishes for k > K)."""
    out = coeffs[0] * _const(space)
    p = _const(space)
    for k in range(1, min(len(coeffs), space.K + 1)):
        p = space.mul(p, d, "p,p->p")
        out = out + coeffs[k] * p
    return out


def _jev(e, index: dict, z0: dict, space: JetSpace, cache: dict) -> np.ndarray:
    import sympy as sp

    if e in cache:
        return cache[e]
    if e.is_Number or (not e.free_symbols and e.is_real is not False):
        r = float(e) * _const(space)
    elif e.is_Symbol:
        if e not in index:
            raise _Unsupported(e)
        r = float(z0[e]) * _const(space) + space.var(index[e])
    elif e.is_Add:
        r = sum((_jev(a, index, z0, space, cache) for a in e.args), np.zeros(space.M))
    elif e.is_Mul:
        r = _const(space)
        for a in e.args:
            r = space.mul(r, _jev(a, index, z0, space, cache), "p,p->p")
    elif e.is_Pow and e.exp.is_Number:
        b = _jev(e.base, index, z0, space, cache)
        c, pw = b[0], float(e.exp)
        if e.exp.is_Integer and int(e.exp) >= 0:
            r = _const(space)
            for _ in range(int(e.exp)):
                r = space.mul(r, b, "p,p->p")
        else:
            if c == 0:
                raise _Unsupported(e)
            d = b / c
            d[0] = 0.0
            coeffs, cur = [], 1.0
            for k in range(space.K + 1):
                coeffs.append(cur)
                cur *= (pw - k) / (k + 1)
            r = c**pw * _scalar_series(space, d, coeffs)
    elif isinstance(e, (sp.sin, sp.cos, sp.exp)):
        a = _jev(e.args[0], index, z0, space, cache)
        c = a[0]
        d = a.copy()
        d[0] = 0.0
        K = space.K
        cs = [((-1) ** (k // 2) / factorial(k)) if k % 2 == 0 else 0.0 for k in range(K + 1)]  # cos d
        sn = [((-1) ** (k // 2) / factorial(k)) if k % 2 == 1 else 0.0 for k in range(K + 1)]  # sin d
        if isinstance(e, sp.exp):
            r = np.exp(c) * _scalar_series(space, d, [1.0 / factorial(k) for k in range(K + 1)])
        elif isinstance(e, sp.sin):
            r = np.sin(c) * _scalar_series(space, d, cs) + np.cos(c) * _scalar_series(space, d, sn)
        else:
            r = np.cos(c) * _scalar_series(space, d, cs) - np.sin(c) * _scalar_series(space, d, sn)
    else:
        raise _Unsupported(e)
    cache[e] = r
    return r


def _taylor_term(e0, z: list, z0: dict, space: JetSpace) -> np.ndarray:
    """Taylor coefficients ``d^a e(z0) / a!`` by repeated symbolic derivatives (the fallback)."""
    import sympy as sp

    out = np.zeros(space.M)
    used = [v for v in range(space.N) if z[v] in e0.free_symbols]
    derivs: dict[tuple[int, ...], Any] = {(): e0}  # sympy expressions
    frontier: list[tuple[int, ...]] = [()]
    out[0] = float(e0.xreplace(z0))
    for _d in range(space.K):
        nxt = []
        for c in frontier:
            p = derivs[c]
            start = c[-1] if c else used[0] if used else 0
            for v in used:
                if v < start or z[v] not in p.free_symbols:
                    continue
                d = sp.diff(p, z[v])
                if d == 0:
                    continue
                key = c + (v,)
                derivs[key] = d
                nxt.append(key)
                e = [0] * space.N
                for k in key:
                    e[k] += 1
                out[space.index[tuple(e)]] = float(d.xreplace(z0)) / float(np.prod([factorial(k) for k in e]))
        frontier = nxt
    return out


def _jet_fields(model: ArmModel, point: OperatingPoint, io: IO, space: JetSpace):
    """Jets of ``f``, ``g_j`` (shape (N, M)) at ``z0``."""
    import sympy as sp

    n = model.n
    z = list(model.q) + list(model.dq)
    z0 = {s: sp.Float(float(v)) for s, v in zip(z, list(point.q) + [0.0] * n, strict=True)}
    W = model.numeric(model.W)
    dqv = sp.Matrix(model.dq)
    h = model.numeric(model.V * dqv + model.friction_matrix * dqv + model.X)
    Wj = np.array([[taylor_jet(W[i, j], z, z0, space) for j in range(n)] for i in range(n)])
    hj = np.array([taylor_jet(h[i], z, z0, space) for i in range(n)]) - np.outer(point.u, _const(space))
    W0inv = np.linalg.inv(Wj[:, :, 0])
    dW = Wj.copy()
    dW[:, :, 0] = 0.0
    T = -np.einsum("ij,jkm->ikm", W0inv, dW)  # -W0^-1 dW, no constant term
    term = np.einsum("ij,m->ijm", W0inv, _const(space))
    Winv = term.copy()
    for _ in range(space.K):  # (sum_k T^k) W0^-1, truncated: T^k has degree >= k
        term = space.mul(T, term, "ijp,jkp->ikp")
        Winv = Winv + term
    acc = -space.mul(Winv, hj, "ijp,jp->ip")
    top = np.array([space.var(n + i) for i in range(n)])
    f = np.vstack([top, acc])
    S = io.input_map(model)  # the generalized forces of the actuated motors
    gs = [np.vstack([np.zeros((n, space.M)), np.einsum("ikp,k->ip", Winv, S[:, c])]) for c in range(S.shape[1])]
    return f, gs, z, z0


def _const(space: JetSpace) -> np.ndarray:
    c = np.zeros(space.M)
    c[0] = 1.0
    return c


def _bracket(space: JetSpace, X: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """``[X, Y] = DY X - DX Y`` on jets of vector fields (N, M)."""
    return space.mul(space.grad(Y), X, "ivp,vp->ip") - space.mul(space.grad(X), Y, "ivp,vp->ip")


def _lie(space: JetSpace, phi: np.ndarray, X: np.ndarray) -> np.ndarray:
    """``L_X phi = d phi . X`` on a scalar jet."""
    return space.mul(space.grad(phi), X, "vp,vp->p")


# ------------------------------------------------------------------------------- results
@dataclass(frozen=True)
class DepthRank:
    """The rank reached with the vectors of depth ``<= depth``, and how they were computed."""

    depth: int
    rank: int
    vectors: int
    gap: float | None  # sigma_r / sigma_(r+1) of the stacked vectors
    how: str


@dataclass(frozen=True)
class RankCondition:
    """The Lie algebra rank condition (accessibility) or the observability rank condition, depth by depth."""

    method: str
    rank_per_depth: list[DepthRank]
    rank: int
    required: int
    full: bool
    full_at_depth: int | None
    computed_to: int
    not_computed: str | None  # why requested depths were skipped
    stopped: str | None  # why deeper depths were not needed
    verdict: str


@dataclass(frozen=True)
class AccessibilityResult:
    """Both rank conditions at ``z0 = (q0, 0)``; ``jet_check`` is the largest difference between the jet
    values and the exact depth-1/2 values (None when no jets were built)."""

    state_dim: int
    depth: int
    drift: str
    inputs: list[str]
    outputs: list[str]
    controllability: RankCondition
    observability: RankCondition
    jet_check: float | None
    computed: Literal[True] = True


# ------------------------------------------------------------------------- rank tracking
def _rank(rows: list[np.ndarray], N: int) -> tuple[int, float | None]:
    """Numerical rank of the stacked vectors (SVD, tolerance ``max(shape) eps sigma_max``) and its gap."""
    if not rows:
        return 0, None
    M = np.array(rows, dtype=float).reshape(len(rows), N)
    sv = np.linalg.svd(M, compute_uv=False)
    if sv.size == 0 or sv.max() == 0:
        return 0, None
    tol = max(M.shape) * np.finfo(float).eps * sv.max()
    r = int(np.sum(sv > tol))
    gap = float(sv[r - 1] / sv[r]) if 0 < r < sv.size and sv[r] > 0 else None
    return r, gap


class _Tracker:
    def __init__(self, kind: str, N: int):
        self.kind = kind
        self.N = N
        self.rows: list[np.ndarray] = []
        self.per_depth: list[DepthRank] = []
        self.full_at: int | None = None
        self.computed_to = 0
        self.not_computed: str | None = None
        self.stopped: str | None = None

    @property
    def full(self) -> bool:
        return self.full_at is not None

    def add(self, k: int, vectors, how: str) -> None:
        self.rows += [np.asarray(v, float).reshape(self.N) for v in vectors]
        r, gap = _rank(self.rows, self.N)
        self.per_depth.append(DepthRank(k, r, len(self.rows), gap, how))
        self.computed_to = k
        if r >= self.N and self.full_at is None:
            self.full_at = k

    def finish(self, depth: int, reason: str | None) -> None:
        if self.full and self.computed_to < depth:
            self.stopped = f"full rank {self.N} reached at depth {self.full_at}; deeper levels cannot add rank"
        elif not self.full and self.computed_to < depth:
            self.not_computed = f"depths {self.computed_to + 1}..{depth} not computed: {reason}"

    def result(self) -> RankCondition:
        acc = self.kind == "accessibility"
        return RankCondition(
            method="Lie algebra rank condition (brackets of f, g_j)" if acc
            else "observability rank condition (Lie derivatives of the outputs)",
            rank_per_depth=list(self.per_depth),
            rank=self.per_depth[-1].rank if self.per_depth else 0,
            required=self.N,
            full=self.full,
            full_at_depth=self.full_at,
            computed_to=self.computed_to,
            not_computed=self.not_computed,
            stopped=self.stopped,
            verdict=("accessible" if self.full else "not shown accessible") if acc
            else ("locally observable" if self.full else "not shown observable"),
        )


# ------------------------------------------------------------------------------ analysis
def _numeric_levels(model: ArmDynamics, point: OperatingPoint, io: IO, ref: TechniqueResult | None = None):
    """Exact values at z0 of the depth-1 and depth-2 brackets and of the order-0/1 output gradients
    (``ref``: the reference result at the same point, when the caller has it)."""
    from armrank.core.linear.common import output_matrix
    from armrank.core.linear.reference import reference

    n = model.n
    if ref is None or not ref.applicable:
        ref = reference(model, point, io)
    A0, B0, _ = ref.system()
    a0 = ref.extras.acceleration_at_point
    assert a0 is not None, "the reference records its acceleration at the point"
    f0 = np.concatenate([np.zeros(n), a0])
    level1 = [f0] + [B0[:, j] for j in range(B0.shape[1])]
    level2 = [-A0 @ B0[:, j] for j in range(B0.shape[1])]
    D0 = output_matrix(model, point, io)
    ev = model.eval(point.q)
    Winv = np.linalg.inv(ev.W)
    S = io.input_map(model)
    obs0 = [D0[i] for i in range(D0.shape[0])]
    obs1 = [D0[i] @ A0 for i in range(D0.shape[0])]
    for s in io.sensed:  # L_gj (dq_i) = (W^-1 S)_ij(q): gradient [d/dq (W^-1 S)_ij, 0]
        if s.startswith("dq"):
            i = int(s[2:]) - 1
            for j in range(S.shape[1]):
                dG = np.array([-(Winv @ ev.dW[:, :, k] @ Winv @ S)[i, j] for k in range(n)])
                obs1.append(np.concatenate([dG, np.zeros(n)]))
    return [level1, level2], [obs0, obs1]


def _outputs(model: ArmModel, io: IO) -> list:
    out = []
    for s in io.sensed:
        if s == "ee":
            out += list(model.numeric(model.ee))
        elif s.startswith("dq"):
            out.append(model.dq[int(s[2:]) - 1])
        else:
            out.append(model.q[int(s[1:]) - 1])
    return out


def _affordable_degree(N: int, K: int) -> int:
    while K > 0 and comb(N + K, K) > MAX_MONOMIALS:
        K -= 1
    return K


def accessibility(model: ArmDynamics, point: OperatingPoint, io: IO, depth: int = DEFAULT_DEPTH,
                  ref: TechniqueResult | None = None) -> AccessibilityResult:
    """Lie algebra rank condition and observability rank condition at ``point`` up to ``depth``
    (``ref``: the reference result at the same point, when the caller has it)."""
    n = model.n
    N = 2 * n
    depth = int(depth)
    num_acc, num_obs = _numeric_levels(model, point, io, ref)
    acc = _Tracker("accessibility", N)
    obs = _Tracker("observability", N)
    for k in range(min(depth, 2)):
        acc.add(k + 1, num_acc[k], "exact derivatives at z0")
        obs.add(k + 1, num_obs[k], "exact derivatives at z0")
    check: float | None = None
    reason: str | None = None
    if depth > 2 and (not acc.full or not obs.full):
        if has_expressions(model):
            check, reason = _jet_levels(model, point, io, depth, acc, obs, num_acc, num_obs)
        else:  # a numeric chain has values and first derivatives, not the Taylor jets of depth >= 3
            reason = ("numeric model (URDF) or numeric engine: depths above 2 need the Taylor jets of the symbolic "
                      "W, X and h(q) (--engine symbolic gives them for planar chains)")
    acc.finish(depth, reason)
    obs.finish(depth, reason)
    return AccessibilityResult(
        state_dim=N,
        depth=depth,
        drift="f(z) = [z2; W^-1 (u0 - V z2 - F z2 - X)], u0 = the holding input of the operating point",
        inputs=[f"g{j + 1} = [0; W^-1 S{a + 1}] (motor {a + 1})" if model.actuation is not None
                else f"g{j + 1} = [0; W^-1 e{a + 1}] (joint {a + 1})" for j, a in enumerate(io.actuated)],
        outputs=list(io.sensed),
        controllability=acc.result(),
        observability=obs.result(),
        jet_check=check,
    )


def _jet_levels(model: ArmModel, point: OperatingPoint, io: IO, depth: int, acc: _Tracker, obs: _Tracker,
                num_acc: list, num_obs: list) -> tuple[float | None, str | None]:
    """Depths 3.. by truncated Taylor jets; returns (largest jet-vs-exact difference at depths 1-2, reason a depth was skipped)."""
    N = 2 * model.n
    reason = None
    # brackets of length <= depth need the fields to degree depth - 1; the gradient of a Lie
    # derivative of order depth - 1 needs the outputs to degree depth
    want = (depth - 1 if not acc.full else 0, depth if not obs.full else 0)
    K = _affordable_degree(N, max(want))
    if max(want) > K:
        reason = (f"jets of degree {K + 1} in {N} variables would have {comb(N + K + 1, K + 1)} coefficients "
                  f"(cap {MAX_MONOMIALS})")
    useful = (not acc.full and K >= 2) or (not obs.full and K >= 3)
    if not useful:
        return None, reason
    space = JetSpace(N, K)
    f, gs, z, z0 = _jet_fields(model, point, io, space)
    gens = [f] + gs
    m = len(gs)
    worst = [0.0]

    def dif(a, b):
        worst[0] = max(worst[0], float(np.abs(a - b).max()))

    for a, b in zip(gens, num_acc[0], strict=True):
        dif(a[:, 0], b)
    lvl = [_bracket(space, gens[0], g) for g in gs]  # [f, g_j]; [g_i, g_j] = 0 is checked below
    for a, b in zip(lvl, num_acc[1], strict=True):
        dif(a[:, 0], b)
    for i in range(m):
        for j in range(i + 1, m):
            dif(_bracket(space, gs[i], gs[j])[:, 0], np.zeros(N))
    # accessibility: bracket level k (length k) is exact to degree K - k + 1 >= 0 for k <= K + 1
    k_acc_max = min(depth, K + 1)
    for k in range(3, k_acc_max + 1):
        if acc.full:
            break
        new = [_bracket(space, X, Y) for X in gens for Y in lvl]
        new = [v for v in new if np.abs(v).max() > 0]
        if len(new) > MAX_FIELDS:
            reason = f"level {k} has {len(new)} brackets (cap {MAX_FIELDS})"
            break
        acc.add(k, [v[:, 0] for v in new], f"Taylor jets of degree {K} at z0")
        lvl = new
    if not acc.full and k_acc_max < depth and reason is None:
        reason = f"jets capped at degree {K} ({space.M} coefficients, cap {MAX_MONOMIALS})"
    # observability: Lie derivatives of order k-1 (depth k) need the gradient: exact while K - (k-1) >= 1
    phis = [taylor_jet(h, z, z0, space) for h in _outputs(model, io)]
    for ph, row in zip(phis, num_obs[0], strict=True):
        dif(_grad_at(space, ph), row)
    k_obs_max = min(depth, K)
    for k in range(2, k_obs_max + 1):
        phis = [_lie(space, ph, X) for X in gens for ph in phis]
        phis = [p for p in phis if np.abs(p).max() > 0]
        if len(phis) > MAX_FIELDS:
            reason = reason or f"order {k - 1} has {len(phis)} Lie derivatives (cap {MAX_FIELDS})"
            break
        if k == 2:
            continue  # numeric level 2 already counted (it omits derivatives that vanish identically)
        if obs.full:
            break
        obs.add(k, [_grad_at(space, p) for p in phis], f"Taylor jets of degree {K} at z0")
    if not obs.full and k_obs_max < depth and reason is None:
        reason = f"jets capped at degree {K} ({space.M} coefficients, cap {MAX_MONOMIALS})"
    return worst[0], reason


def _grad_at(space: JetSpace, phi: np.ndarray) -> np.ndarray:
    """Gradient at z0 of a scalar jet: its degree-1 coefficients."""
    return np.array([phi[space.index[tuple(1 if i == v else 0 for i in range(space.N))]] for v in range(space.N)])


# ------------------------------------------------------------------------------- oracle
def symbolic_brackets_at(model: ArmModel, point: OperatingPoint, io: IO, depth: int) -> list[list[np.ndarray]]:
    """Independent oracle (slow, small n only): right-normed brackets with the symbolic ``W^-1``,
    evaluated at z0; level ``k`` as in :func:`accessibility` (level 2: ``[f, g_j]`` only)."""
    import sympy as sp

    n = model.n
    W = model.numeric(model.W)
    dq = sp.Matrix(model.dq)
    h = model.numeric(model.V * dq + model.friction_matrix * dq + model.X)
    u0 = sp.Matrix([sp.Float(float(v)) for v in point.u])
    Winv = W.inv(method="LU")
    f = sp.Matrix.vstack(dq, Winv * (u0 - h))
    S = io.input_map(model)
    gs = [sp.Matrix.vstack(sp.zeros(n, 1), Winv * sp.Matrix([int(round(x)) for x in S[:, c]])) for c in range(S.shape[1])]
    z = sp.Matrix(list(model.q) + list(model.dq))
    at = {s: sp.Float(float(v)) for s, v in zip(z, list(point.q) + [0.0] * n, strict=True)}

    def val(M) -> np.ndarray:
        return np.array([float(sp.N(e.xreplace(at))) for e in M], dtype=float)

    def br(X, Y):
        return Y.jacobian(z) * X - X.jacobian(z) * Y

    gens = [f] + gs
    levels = [gens, [br(f, g) for g in gs]]
    for _ in range(3, depth + 1):
        levels.append([br(X, Y) for X in gens for Y in levels[-1]])
    return [[val(v) for v in lvl] for lvl in levels[:depth]]


def jet_brackets_at(model: ArmModel, point: OperatingPoint, io: IO, depth: int) -> list[list[np.ndarray]]:
    """The bracket values at z0 from the jets, level by level in the order of :func:`symbolic_brackets_at`."""
    space = JetSpace(2 * model.n, max(depth - 1, 1))
    f, gs, _z, _z0 = _jet_fields(model, point, io, space)
    gens = [f] + gs
    levels = [gens, [_bracket(space, f, g) for g in gs]]
    for _ in range(3, depth + 1):
        levels.append([_bracket(space, X, Y) for X in gens for Y in levels[-1]])
    return [[v[:, 0] for v in lvl] for lvl in levels[:depth]]
