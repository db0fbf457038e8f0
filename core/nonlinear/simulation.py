"""The motion behind Figure 1: the nonlinear model against each technique's linear model (the paper's Remark 1).

The nonlinear model ``z' = f(z, u0 + S du)`` (eq. 19, integrated with scipy's ``solve_ivp``) is set against
``dz' = A0 dz + B0 du`` of each applicable technique, from the operating point under the same small excitation
(:func:`excitation`): a step ``du`` of the inputs when the arm has any (it moves an arm that an offset leaves at
rest, the SCARA's horizontal joints, and it shows ``B0``), else an initial velocity.  The reports draw it
(reports/figures.py).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from armrank.core.linear.info import REFERENCE_ID
from armrank.core.text import number

OFFSET = 0.05  # rad or m: about how far the excitation moves the quickest joint over the horizon
HORIZON = 1.0  # s
SAMPLES = 201
STIFF = 100.0
"""Above this ``max |eig(A0)| * horizon`` of the reference (a heavy friction on a light link) the nonlinear model is
integrated with an implicit method (Radau), which an explicit one would take millions of steps for."""
BUDGET_S = 5.0
"""Wall-clock seconds the nonlinear integration may take; past them Figure 1 is left out, with a note."""
MAX_EVALS = 200_000
"""Evaluations of the nonlinear model's right-hand side the integration may take (the same, in work)."""


class _Spent(Exception):
    """The integration's budget (:data:`BUDGET_S`, :data:`MAX_EVALS`) is spent."""


@dataclass(frozen=True)
class Excitation:
    """What sets the arm moving in Figure 1: a step ``du`` of the m actuated inputs from t = 0, or initial joint
    velocities ``dv`` (the n joints), from the operating point ``(q0, 0)`` with ``u0`` held."""

    du: np.ndarray
    dv: np.ndarray
    horizon: float  # s

    @property
    def caption(self) -> str:
        """What the figure's caption says of it."""
        if self.du.size and np.any(self.du):
            return (f"a step of {number(float(self.du[0]), 3)} (N m, or N on a prismatic joint) on every actuated input from t = 0, "
                    f"the size that would move the quickest joint by {number(OFFSET, 3)} (rad or m) in {number(self.horizon, 3)} s "
                    "from rest with nothing else acting")
        return (f"an initial velocity of {number(float(self.dv[0]), 3)} (rad/s or m/s) on every joint "
                f"({number(OFFSET, 3)} rad or m in {number(self.horizon, 3)} s), the arm having no input")


def excitation(a, offset: float = OFFSET, horizon: float = HORIZON) -> Excitation:
    """The excitation chosen from the model: equal steps on every actuated input, sized so that the exact
    linearization's acceleration of the quickest joint, ``max |W^-1 S du|``, would move it by ``offset`` over the
    horizon; an arm without inputs (or whose inputs cancel) gets an initial velocity ``offset / horizon``.  An arm
    unstable at the point (an eigenvalue of the reference ``A0`` with real part ``lam > 0``) is shown over at
    most ``2 / lam``, so that the small motion grows at most about e^2 times in the figure."""
    n, m = a.model.n, len(a.io.actuated)
    ref = a.techniques.get(REFERENCE_ID)
    usable = ref is not None and ref.applicable and ref.A0 is not None and ref.B0 is not None
    if usable:
        lam = float(np.linalg.eigvals(ref.A0).real.max(initial=0.0))
        horizon = min(horizon, 2.0 / lam) if lam > 0 else horizon
    if m and usable:
        accel = float(np.abs(ref.B0[n:] @ np.ones(m)).max())
        if accel > 0:
            return Excitation(np.full(m, 2.0 * offset / horizon**2 / accel), np.zeros(n), horizon)
    return Excitation(np.zeros(m), np.full(n, offset / horizon), horizon)


@dataclass(frozen=True)
class Response:
    """The joint coordinates over ``t`` (rows: samples, columns: joints): the nonlinear model's (``None`` when
    the integration failed) and each applicable technique's linear model's, keyed by technique id."""

    t: np.ndarray
    excitation: Excitation
    nonlinear: np.ndarray | None
    linear: dict[str, np.ndarray] = field(default_factory=dict)
    note: str = ""  # why there is no nonlinear response (the integration's budget was spent, or it failed)


def simulate(a, offset: float = OFFSET, horizon: float = HORIZON, samples: int = SAMPLES, budget_s: float = BUDGET_S,
             max_evals: int = MAX_EVALS) -> Response:
    """Trajectories of the joint coordinates under :func:`excitation`: the nonlinear model (explicit DOP853, or Radau
    on a stiff arm, :data:`STIFF`, within ``budget_s`` seconds and ``max_evals`` evaluations, else ``None`` with a
    note) and each technique's ``dz' = A0 dz + B0 du``, by the exact discretisation of the linear model (one
    ``expm`` of the augmented matrix)."""
    import time

    from scipy.integrate import solve_ivp
    from scipy.linalg import expm

    m, p = a.model, a.point
    n = m.n
    ex = excitation(a, offset, horizon)
    horizon = ex.horizon
    t = np.linspace(0.0, horizon, samples)
    u = p.u + a.io.input_map(m) @ ex.du
    z0 = np.concatenate([p.q, ex.dv])

    ref = a.techniques.get(REFERENCE_ID)
    rate = float(np.abs(np.linalg.eigvals(ref.A0)).max(initial=0.0)) if ref is not None and ref.A0 is not None else 0.0
    method = "Radau" if np.isfinite(rate) and rate * horizon > STIFF else "DOP853"
    deadline, evals = time.monotonic() + budget_s, [0]

    def f(_t, z):
        evals[0] += 1
        if evals[0] > max_evals or (evals[0] % 64 == 0 and time.monotonic() > deadline):
            raise _Spent
        return np.concatenate([z[n:], m.accel(z[:n], z[n:], u)])

    try:
        sol = solve_ivp(f, (0.0, horizon), z0, t_eval=t, rtol=1e-9, atol=1e-12, method=method)
        ok, note = sol.success, "" if sol.success else f"the nonlinear model's integration failed ({sol.message})"
    except np.linalg.LinAlgError:  # W(q) singular on the way (or at the point: the analysis says so, as analyze does)
        ok, note = False, "the nonlinear model cannot be integrated: W(q) is singular, W^-1 does not exist"
    except _Spent:
        ok, note = False, (f"the nonlinear model's integration ({method}) was stopped after {number(budget_s, 3)} s or "
                           f"{max_evals:,} evaluations (a stiff arm)")
    out = Response(t, ex, sol.y[:n].T if ok else None, note=note)
    dz0 = np.concatenate([np.zeros(n), ex.dv])
    for tid, r in a.techniques.items():
        if not r.applicable or r.A0 is None or r.B0 is None:
            continue
        # [dz; 1]' = [[A0, B0 du], [0, 0]] [dz; 1]: one step of the augmented system advances the forced response
        aug = np.zeros((2 * n + 1, 2 * n + 1))
        aug[:2 * n, :2 * n], aug[:2 * n, 2 * n] = r.A0, r.B0 @ ex.du
        step = expm(aug * (t[1] - t[0]))
        zs = [np.append(dz0, 1.0)]
        for _ in t[1:]:
            zs.append(step @ zs[-1])
        out.linear[tid] = np.array(zs)[:, :n] + p.q
    return out
