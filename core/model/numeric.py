"""A numeric serial-chain model: the dynamics of eq. (1) computed by rigid-body algorithms.

(Over 500 lines: the composite-rigid-body and Newton-Euler passes, their derivatives and the end effector share
the chain's frames and spatial inertias; one class keeps the recursions side by side.)

:class:`NumericChainModel` describes an n-joint serial chain by, for each joint, its origin
transform in the parent link (``xyz``, ``rpy`` as in URDF), its axis and type (R/P), the inertial
of its child link (mass, centre of mass, 3x3 inertia about the centre of mass, in the link frame),
a viscous friction coefficient, and one gravity vector.  It offers the interface of
:class:`~armrank.core.model.symbolic.ArmModel` that the techniques use (``eval``, ``accel``, ``ee`` /
``ee_jacobian``, ``with_params`` ...) without any symbolic derivation:

- ``W(q)`` by the composite-rigid-body algorithm (spatial inertias in the base frame);
- ``X(q)``, the gravity torques, by the recursive Newton-Euler pass with zero velocity and
  acceleration (composite gravity wrenches);
- ``V(q, dq) dq`` from the Christoffel symbols of ``W`` (the Coriolis term of the Lagrangian
  model), so ``Vlin = d(V dq)/d dq`` at ``dq = 0`` is exactly zero;
- ``dW/dq``, ``dX/dq`` and the end-effector Jacobian by complex-step differentiation: every
  operation is complex-analytic, so ``Im f(q + i h e_k) / h`` with ``h = 1e-30`` is the exact
  derivative to round-off (no subtraction error).  All n steps run as one batch.

Parameters are plain names (``m1``, ``f2``, ``g``; ``l1`` for :func:`planar_chain`) so a
parameter edit rebuilds the numbers without re-deriving anything.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from armrank.core.cache import memo
from armrank.core.model.evaluated import Evaluated
from armrank.core.model.pose import Pose, variable_names
from armrank.core.model.stacked import StackedDynamics

H_STEP = 1e-30  # complex step


class ParamName(str):
    """A parameter name usable where the symbolic models have a sympy Symbol (``.name``)."""

    @property
    def name(self) -> str:
        return str(self)


@dataclass(frozen=True)
class ChainJoint:
    """One joint of the chain and the inertial of the link it moves (its child)."""

    name: str
    type: str  # "R" | "P"
    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)  # origin in the parent link frame
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    axis: tuple[float, float, float] = (0.0, 0.0, 1.0)  # in the joint frame
    mass: float = 0.0
    com: tuple[float, float, float] = (0.0, 0.0, 0.0)  # in the child link frame
    inertia: tuple[tuple[float, ...], ...] = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))  # about the com
    friction: float = 0.0  # viscous, N m s / rad or N s / m
    lower: float | None = None
    upper: float | None = None
    child: str = ""


def vec3(v) -> tuple[float, float, float]:
    """Three floats from any 3-sequence (URDF origins, axes, gravity)."""
    x, y, z = (float(a) for a in v)
    return (x, y, z)


def rpy_matrix(rpy: Sequence[float]) -> np.ndarray:
    """URDF fixed-axis roll-pitch-yaw: ``R = Rz(yaw) Ry(pitch) Rx(roll)``."""
    r, p, y = (float(v) for v in rpy)
    cr, sr, cp, sp_, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array([
        [cy * cp, cy * sp_ * sr - sy * cr, cy * sp_ * cr + sy * sr],
        [sy * cp, sy * sp_ * sr + cy * cr, sy * sp_ * cr - cy * sr],
        [-sp_, cp * sr, cp * cr],
    ])


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a x b`` over the last axis (faster than ``np.cross`` for small batches; complex-safe)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], -1)


def _mv(R: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``R @ v`` for a batch of matrices (B, 3, 3) and one vector (3,), or one vector per matrix (B, 3)."""
    return R @ v if v.ndim == 1 else (R @ v[..., None])[..., 0]


def _skew(v: np.ndarray) -> np.ndarray:
    """``[v]x`` for a batch of vectors (..., 3) -> (..., 3, 3)."""
    z = np.zeros_like(v[..., 0])
    return np.stack([
        np.stack([z, -v[..., 2], v[..., 1]], -1),
        np.stack([v[..., 2], z, -v[..., 0]], -1),
        np.stack([-v[..., 1], v[..., 0], z], -1),
    ], -2)


@dataclass
class EndEffector:
    """The tip point: an offset in the last link's frame and which base-frame axes are outputs."""

    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    axes: tuple[int, ...] = (0, 1, 2)  # 0 = x, 1 = y, 2 = z

    @property
    def shape(self) -> tuple[int, int]:  # like the symbolic column h(q)
        return (len(self.axes), 1)

    @property
    def labels(self) -> list[str]:
        return ["xyz"[a] for a in self.axes]


@dataclass
class NumericChainModel:
    """A serial chain evaluated numerically; an :class:`~armrank.core.model.protocol.ArmDynamics` like :class:`ArmModel`."""

    name: str
    joints: list[ChainJoint]
    gravity: tuple[float, float, float] = (0.0, 0.0, -9.81)
    base_xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    base_rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    end_effector: EndEffector | None = None
    source: str = "numeric serial chain"
    notes: list[str] = field(default_factory=list)
    joint_labels: list[str] | None = None
    param_info: dict[str, str] = field(default_factory=dict)
    factory: Callable[[dict[str, float]], NumericChainModel] | None = None  # rebuild for geometric params
    factory_params: dict[str, float] | None = None
    kind: str = "derived"
    engine_reason: str = ""  # why the numeric engine built this model (armrank.core.arms.engine)
    actuation: None = None  # the motors act on the chain's own joint coordinates (S = identity)
    paper_preset: str | None = None  # always None: never one of the paper's printed models (those are symbolic, verbatim)

    engine = "numeric"  # which engine built the model (recorded in the JSON)
    symbolic = False  # values and derivatives only, no sympy expressions

    def __post_init__(self) -> None:
        if not self.joints:
            raise ValueError("a chain needs at least one moving joint")
        for j in self.joints:
            if j.type not in ("R", "P"):
                raise ValueError(f"joint {j.name!r}: type {j.type!r} is not R or P")
        self._pre = _precompute(self)
        if self.joint_labels is None:
            self.joint_labels = [f"{j.name} [{'rad' if j.type == 'R' else 'm'}]" for j in self.joints]
        if not self.param_info:
            self.param_info = self._default_info()

    # --- the ArmModel interface -------------------------------------------------------------
    @property
    def n(self) -> int:
        return len(self.joints)

    @property
    def joint_types(self) -> list[str]:
        return [j.type for j in self.joints]

    @property
    def all_rotational(self) -> bool:
        return all(t == "R" for t in self.joint_types)

    @property
    def ee(self) -> EndEffector | None:
        return self.end_effector

    @property
    def ee_dim(self) -> int:
        """Number of end-effector outputs (0 without an end effector)."""
        return 0 if self.end_effector is None else len(self.end_effector.axes)

    def ee_outputs(self) -> list[str]:
        """The tip coordinates, named by base-frame axis."""
        if self.end_effector is None:
            return []
        return [f"tip {a} (numeric forward kinematics)" for a in self.end_effector.labels]

    def param_values(self) -> dict[str, float]:
        """Parameter values by name, sorted by name."""
        return {str(k): v for k, v in sorted(self.params.items())}

    @property
    def params(self) -> dict[ParamName, float]:
        """Named parameters: ``m{i}`` link masses, ``f{i}`` joint frictions, ``g`` gravity magnitude
        (plus the factory's own, e.g. ``l{i}``)."""
        if self.factory is not None and self.factory_params is not None:
            return {ParamName(k): float(v) for k, v in self.factory_params.items()}
        p = {ParamName(f"m{i + 1}"): float(j.mass) for i, j in enumerate(self.joints)}
        p.update({ParamName(f"f{i + 1}"): float(j.friction) for i, j in enumerate(self.joints)})
        p[ParamName("g")] = float(np.linalg.norm(self.gravity))
        return p

    def _default_info(self) -> dict[str, str]:
        info = {}
        for i, j in enumerate(self.joints):
            info[f"m{i + 1}"] = f"mass of link {j.child or i + 1} [kg] (its inertia scales with it)"
            info[f"f{i + 1}"] = f"viscous friction of joint {j.name} [{'N m s/rad' if j.type == 'R' else 'N s/m'}]"
        info["g"] = "gravity acceleration [m/s^2] (direction kept)"
        return info

    def with_params(self, values: dict[str, float]) -> NumericChainModel:
        """A copy with some parameter values replaced (no derivation to redo)."""
        known = {str(k) for k in self.params}
        unknown = set(values) - known
        if unknown:
            raise KeyError(f"unknown parameter(s) {sorted(unknown)}; known: {sorted(known)}")
        if self.factory is not None and self.factory_params is not None:
            new = self.factory({**self.factory_params, **{k: float(v) for k, v in values.items()}})
            new.engine_reason = self.engine_reason
            return new
        joints = list(self.joints)
        for i, j in enumerate(joints):
            m = values.get(f"m{i + 1}")
            f = values.get(f"f{i + 1}")
            if m is not None:
                s = float(m) / j.mass if j.mass else 0.0
                inertia = tuple(tuple(s * x for x in row) for row in j.inertia)
                j = replace(j, mass=float(m), inertia=inertia)
            if f is not None:
                j = replace(j, friction=float(f))
            joints[i] = j
        grav = self.gravity
        if "g" in values:
            norm = float(np.linalg.norm(self.gravity))
            d = np.asarray(self.gravity) / norm if norm else np.array([0.0, 0.0, -1.0])
            grav = vec3(d * float(values["g"]))
        return replace(self, joints=joints, gravity=grav)

    def eval(self, q0, dq0=None, values: dict[str, float] | None = None) -> LazyEvaluated:
        """``W, dW/dq, X, dX/dq, Vlin = 0, F`` at ``q0`` (velocities zero), exact derivatives.

        The derivatives are computed on first access (one batched complex-step pass); the last
        few configurations are cached, since every technique evaluates the same point.
        """
        if values:
            return self.with_params(values).eval(q0)
        q0 = np.array(q0, dtype=float).reshape(self.n)
        ev = self.__dict__.setdefault("_eval_cache", {}).get(q0.tobytes())
        return self._remember(LazyEvaluated(self, q0)) if ev is None else ev

    def _remember(self, ev: LazyEvaluated) -> LazyEvaluated:
        """Keep ``ev`` as this model's evaluation at ``ev.q`` (the last 8 configurations are kept)."""
        cache = self.__dict__.setdefault("_eval_cache", {})
        if len(cache) >= 8:
            cache.pop(next(iter(cache)))
        cache[ev.q.tobytes()] = ev
        return ev

    def eval_batch(self, Q) -> StackedDynamics:
        """:meth:`eval` at every row of ``Q`` (N, n) at once: one CRBA/RNEA pass over the N points, and one
        complex-step pass over the N x n perturbed points for ``dW/dq``, ``dX/dq`` and the end-effector Jacobian."""
        n = self.n
        Q = np.asarray(Q, dtype=float).reshape(-1, n)
        N = Q.shape[0]
        W, X, _ = self._dynamics(Q)
        scale = np.abs(X).max(axis=1, initial=0.0)
        X = np.where(np.abs(X) <= 1e-14 * scale[:, None], 0.0, X) + 0.0  # as LazyEvaluated: round-off of exact zeros
        d: dict[str, np.ndarray | None] = {}

        def derivs() -> dict:
            if not d:
                Wc, Xc, tip = self._dynamics((Q[:, None, :] + 1j * H_STEP * np.eye(n)[None]).reshape(N * n, n), need_tip=True)
                d["dW"] = np.moveaxis((Wc.imag / H_STEP).reshape(N, n, n, n), 1, -1)
                d["dX"] = np.swapaxes((Xc.imag / H_STEP).reshape(N, n, n), 1, 2)
                d["J"] = None if tip is None or self.end_effector is None else \
                    np.swapaxes((tip.imag / H_STEP).reshape(N, n, 3), 1, 2)[:, list(self.end_effector.axes)]
            return d

        zeros = np.zeros((N, n, n))
        F = np.broadcast_to(np.diag([float(j.friction) for j in self.joints]), (N, n, n))
        return StackedDynamics(Q, W, X, lambda: derivs()["dX"], zeros, F, lambda: derivs()["dW"], lambda: derivs()["J"])

    def mass_matrix(self, q) -> np.ndarray:
        """``W(q)``, from the configuration's cached :meth:`eval` (the pass that ``bias`` and ``ee_jacobian`` at ``q``
        share; the same numbers as a pass of its own)."""
        return self.eval(q).W.copy()

    def gravity_torques(self, q) -> np.ndarray:
        _, X, _ = self._dynamics(np.asarray(q, dtype=float).reshape(1, self.n))
        return X[0]

    def bias(self, q, dq) -> np.ndarray:
        """``V(q, dq) dq + F dq + X(q)`` with ``(V dq)_i = sum_jk (dW_ij/dq_k - dW_jk/dq_i / 2) dq_j dq_k``."""
        ev = self.eval(q)
        dq = np.asarray(dq, dtype=float)
        c = np.einsum("ijk,j,k->i", ev.dW, dq, dq) - 0.5 * np.einsum("jki,j,k->i", ev.dW, dq, dq)
        return c + ev.F @ dq + ev.X

    def accel(self, q, dq, u, values: dict[str, float] | None = None) -> np.ndarray:
        """``z2' = W^-1 (u - V z2 - F z2 - X)`` (eq. 19), full input vector ``u``."""
        m = self.with_params(values) if values else self
        return np.linalg.solve(m.mass_matrix(q), np.asarray(u, dtype=float) - m.bias(q, dq))

    def ee_position(self, q) -> np.ndarray:
        if self.end_effector is None:
            raise ValueError(f"model {self.name!r} has no end effector")
        _, _, tip = self._dynamics(np.asarray(q, dtype=float).reshape(1, self.n), need_tip=True)
        return tip[0].real[list(self.end_effector.axes)]

    def ee_jacobian(self, q) -> np.ndarray:
        """``J(q) = dh/dq`` of the end-effector position (selected axes), exact by complex step
        (computed in the same batched pass as dW/dq and dX/dq, and cached with them)."""
        from armrank.core.errors import ComputationError

        J = self.eval(q).ee_jacobian
        if J is None:
            raise ComputationError(f"model {self.name!r} has no end-effector kinematics")
        return J

    def tip_jacobian(self, q) -> np.ndarray:
        """:meth:`ee_jacobian` bit for bit, from the forward kinematics of the complex-step pass alone (no ``W``,
        ``X``, nothing cached): for the one-off configurations ``q +- e q'`` of the closed loop's ``J' q'``."""
        from armrank.core.errors import ComputationError

        if self.end_effector is None:
            raise ComputationError(f"model {self.name!r} has no end-effector kinematics")
        q0 = np.array(q, dtype=float).reshape(self.n)
        _, Rl, pl = self._frames(q0[None, :] + 1j * H_STEP * np.eye(self.n))
        return (self._tip(Rl, pl).imag / H_STEP).T[list(self.end_effector.axes)]

    def pose(self, q) -> Pose:
        """The chain's forward kinematics at ``q``: each joint's origin and axis in the base frame (a prismatic
        joint's origin before its slide), each link's centre of mass, the tip (the end effector's offset in the
        last link, or the last link's origin)."""
        q = np.asarray(q, dtype=float).reshape(self.n)
        P = self._pre
        R, p = P["Rb"], P["pb"]
        joints, axes, coms = [], [], []
        for i in range(self.n):
            p = p + R @ P["op"][i]
            R = R @ P["oR"][i]
            z = R @ P["axis"][i]
            joints.append(p)
            axes.append(z)
            if P["rot"][i]:
                R = R @ (np.eye(3) + np.sin(q[i]) * P["K"][i] + (1 - np.cos(q[i])) * P["K2"][i])
            else:
                p = p + z * q[i]
            coms.append(p + R @ P["com"][i])
        tip = p + R @ P["tip"]
        g = np.asarray(self.gravity, float)
        norm = float(np.linalg.norm(g))
        return Pose(q=q, joint_types=tuple(self.joint_types), joints=np.array(joints), axes=np.array(axes), coms=np.array(coms),
                    tip=tip, path=np.vstack([P["pb"], *joints, tip]), gravity=g / norm if norm else None,
                    variables=variable_names(self.joint_labels, self.joint_types))

    # --- the algorithms ------------------------------------------------------------------------
    def _frames(self, q: np.ndarray, P: dict | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Batch (B, n) of (possibly complex) configurations -> the joints' motion axes S (B,n,6) (angular, linear
        at the base origin), the links' rotations Rl (B,n,3,3) and origins pl (B,n,3) in the base frame.
        ``P``: the chain's constants (default its own), or one chain's per row (:func:`_stacked`)."""
        P = self._pre if P is None else P
        B, n = q.shape
        dt = np.complex128 if np.iscomplexobj(q) else np.float64
        R = np.broadcast_to(P["Rb"], (B, 3, 3)).astype(dt)
        p = np.broadcast_to(P["pb"], (B, 3)).astype(dt)
        S = np.zeros((B, n, 6), dtype=dt)
        Rl = np.empty((B, n, 3, 3), dtype=dt)
        pl = np.empty((B, n, 3), dtype=dt)
        K, K2, a, o_p, o_R = P["K"], P["K2"], P["axis"], P["op"], P["oR"]
        rot = P["rot"]
        for i in range(n):
            p = p + _mv(R, o_p[..., i, :])
            R = R @ o_R[..., i, :, :]
            z = _mv(R, a[..., i, :])
            qi = q[:, i]
            if rot[i]:
                S[:, i, :3] = z
                S[:, i, 3:] = _cross(p, z)
                Rq = np.eye(3) + np.sin(qi)[:, None, None] * K[..., i, :, :] + (1 - np.cos(qi))[:, None, None] * K2[..., i, :, :]
                R = R @ Rq
            else:
                S[:, i, 3:] = z
                p = p + z * qi[:, None]
            Rl[:, i] = R
            pl[:, i] = p
        return S, Rl, pl

    def _tip(self, Rl: np.ndarray, pl: np.ndarray, P: dict | None = None) -> np.ndarray:
        """The end effector's offset carried by the last link's frame: tip (B,3)."""
        tip = (self._pre if P is None else P)["tip"]
        return pl[:, -1] + np.einsum("bij,j->bi" if tip.ndim == 1 else "bij,bj->bi", Rl[:, -1], tip)

    def _dynamics(self, q: np.ndarray, need_tip: bool = False, P: dict | None = None):
        """Batch (B, n) of (possibly complex) configurations -> W (B,n,n), X (B,n), tip (B,3); ``P`` as in
        :meth:`_frames`."""
        P = self._pre if P is None else P
        B, n = q.shape
        dt = np.complex128 if np.iscomplexobj(q) else np.float64
        S, Rl, pl = self._frames(q, P)
        m = P["m"]  # (n,), or (B, n) stacked
        one = m.ndim == 1
        c = pl + np.einsum("bnij,nj->bni" if one else "bnij,bnj->bni", Rl, P["com"])  # com in the base frame
        Ic = np.einsum("bnij,njk,bnlk->bnil" if one else "bnij,bnjk,bnlk->bnil", Rl, P["I"], Rl)  # about the com
        cx = _skew(c)
        mcx = m[..., None, None] * cx
        I6 = np.empty((B, n, 6, 6), dtype=dt)
        I6[:, :, :3, :3] = Ic + mcx @ np.swapaxes(cx, -1, -2)
        I6[:, :, :3, 3:] = mcx
        I6[:, :, 3:, :3] = np.swapaxes(mcx, -1, -2)
        I6[:, :, 3:, 3:] = m[..., None, None] * np.eye(3)
        Icomp = np.cumsum(I6[:, ::-1], axis=1)[:, ::-1]  # composite inertia of links k..n
        Fm = np.einsum("bkij,bkj->bki", Icomp, S)
        M = np.einsum("bia,bja->bij", S, Fm)  # M[i, j] = S_i . Icomp_j S_j, valid for i <= j
        iu = np.triu(np.ones((n, n), dtype=bool))
        W = np.where(iu, M, np.swapaxes(M, -1, -2))
        g = P["g"]
        fg = np.empty((B, n, 6), dtype=dt)
        fg[:, :, 3:] = m[..., None] * (g if one else g[:, None, :])
        fg[:, :, :3] = _cross(c, fg[:, :, 3:])
        fcomp = np.cumsum(fg[:, ::-1], axis=1)[:, ::-1]
        X = -np.einsum("bia,bia->bi", S, fcomp)
        tip = None
        if need_tip and self.end_effector is not None:
            tip = self._tip(Rl, pl, P)
        return W, X, tip


def _drop_roundoff(v: np.ndarray) -> np.ndarray:
    """Entries below 1e-14 of the largest are round-off of an exact zero (a joint axis along gravity)."""
    scale = float(np.abs(v).max()) if v.size else 0.0
    out = v.copy()
    out[np.abs(out) <= 1e-14 * scale] = 0.0
    return out + 0.0


class LazyEvaluated:
    """:class:`~armrank.core.model.symbolic.Evaluated` of a numeric chain; derivatives computed on demand."""

    def __init__(self, model: NumericChainModel, q0: np.ndarray, passes: tuple | None = None) -> None:
        """``passes``: the real pass at ``q0`` and the complex-step pass, ``((W, X), (Wc, Xc, tip))``, when
        computed already (:func:`evaluate_together`); else the real pass runs here and the other on demand."""
        self._m, self.q = model, q0
        n = model.n
        if passes is None:
            W, X, _ = model._dynamics(q0[None, :])
            W, X = W[0], X[0]
        else:
            W, X = passes[0]
        self.W, self.X = W, _drop_roundoff(X)
        self.Vlin = np.zeros((n, n))
        self.F = np.diag([float(j.friction) for j in model.joints])
        self._d: tuple[np.ndarray, np.ndarray, np.ndarray | None] | None = None if passes is None else self._of(*passes[1])

    def _of(self, W: np.ndarray, X: np.ndarray, tip: np.ndarray | None) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """dW/dq, dX/dq and the tip's Jacobian from the complex-step pass at ``q0 + i h e_k`` (row k)."""
        m = self._m
        J = None if tip is None or m.end_effector is None else (tip.imag / H_STEP).T[list(m.end_effector.axes)]
        return (np.ascontiguousarray(np.moveaxis(W.imag / H_STEP, 0, -1)), (X.imag / H_STEP).T.copy(), J)

    def _derivs(self) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        if self._d is None:
            m = self._m
            self._d = self._of(*m._dynamics(self.q[None, :] + 1j * H_STEP * np.eye(m.n), need_tip=True))
        return self._d

    @property
    def ee_jacobian(self) -> np.ndarray | None:
        return self._derivs()[2]

    @property
    def dW(self) -> np.ndarray:  # dW[i, j, k] = d W_ij / d q_k
        return self._derivs()[0]

    @property
    def dW_diag(self) -> np.ndarray:  # dW_diag[i, k] = d W_ii / d q_k
        d = self.dW
        return np.stack([d[i, i, :] for i in range(d.shape[0])])

    @property
    def dX(self) -> np.ndarray:  # dX[i, k] = d X_i / d q_k
        return self._derivs()[1]

    def evaluated(self) -> Evaluated:
        return Evaluated(self.W, self.dW, self.X, self.dX, self.Vlin, self.F)


ROWS = 1024  # configurations per pass of evaluate_together (memory: about 40 kB per row and link)


def evaluate_together(models: Sequence[NumericChainModel], q0) -> None:
    """Each model's :meth:`~NumericChainModel.eval` at ``q0``, derivatives included, computed in passes over many
    models at once and kept in each model's cache: the same chain with other parameter values (the probes of
    core/linear/inputs.py: 121 moved models of the 30-link chain).  The per-link loop's numpy overhead is paid once
    per pass of :data:`ROWS` rows instead of once per model (0.2 s of ``armrank analyze planar-chain --n 30``'s
    3.2 s); the numbers are each model's own, bit for bit (the same operations, row by row).  Models of other
    joint types or end effectors than the first are left to their own ``eval``."""
    if not models:
        return
    first = models[0]
    n = first.n
    q0 = np.array(q0, dtype=float).reshape(n)
    kinds = [m for m in models if m.joint_types == first.joint_types and (m.end_effector is None) == (first.end_effector is None)]
    step = np.eye(n) * (1j * H_STEP)
    per = max(1, ROWS // n)
    for k in range(0, len(kinds), per):
        group = kinds[k:k + per]
        W, X, _ = first._dynamics(np.tile(q0, (len(group), 1)), P=_stacked(group, 1))
        Wc, Xc, tip = first._dynamics(np.tile(q0[None, :] + step, (len(group), 1)), need_tip=True, P=_stacked(group, n))
        for j, m in enumerate(group):
            rows = slice(j * n, (j + 1) * n)
            m._remember(LazyEvaluated(m, q0, ((W[j], X[j]), (Wc[rows], Xc[rows], None if tip is None else tip[rows]))))


def _stacked(models: Sequence[NumericChainModel], rows: int) -> dict:
    """The chains' constants (:func:`_precompute`), one chain's per row: each chain's repeated ``rows`` times."""
    out: dict = {"rot": models[0]._pre["rot"], "n": models[0]._pre["n"]}
    for key in ("Rb", "pb", "oR", "op", "axis", "K", "K2", "m", "com", "I", "g", "tip"):
        out[key] = np.repeat(np.stack([m._pre[key] for m in models]), rows, axis=0)
    return out


@memo(maxsize=1024)
def _joint_frame(rpy: tuple[float, ...], axis: tuple[float, ...]) -> tuple[np.ndarray, np.ndarray]:
    """A joint's fixed rotation and unit axis (read-only): a parameter probe rebuilds the chain a hundred times
    over with the same joint frames."""
    R, a = rpy_matrix(rpy), np.asarray(axis, float) / np.linalg.norm(axis)
    R.flags.writeable = a.flags.writeable = False
    return R, a


def _precompute(m: NumericChainModel) -> dict:
    n = len(m.joints)
    frames = [_joint_frame(tuple(j.rpy), tuple(j.axis)) for j in m.joints]
    axis = np.array([a for _, a in frames])
    K = _skew(axis)
    return {
        "Rb": rpy_matrix(m.base_rpy), "pb": np.asarray(m.base_xyz, float),
        "oR": np.array([R for R, _ in frames]), "op": np.array([np.asarray(j.xyz, float) for j in m.joints]),
        "axis": axis, "K": K, "K2": K @ K, "rot": [j.type == "R" for j in m.joints],
        "m": np.array([float(j.mass) for j in m.joints]), "com": np.array([np.asarray(j.com, float) for j in m.joints]),
        "I": np.array([np.asarray(j.inertia, float).reshape(3, 3) for j in m.joints]),
        "g": np.asarray(m.gravity, float),
        "tip": np.asarray(m.end_effector.offset if m.end_effector else (0.0, 0.0, 0.0), float),
        "n": n,
    }


def planar_chain(n: int, m: float = 0.3, l: float = 0.3, g: float = 9.81, friction: float = 0.0,
                 values: dict[str, float] | None = None) -> NumericChainModel:
    """Identical uniform rods (``lc = l/2``, ``J = m l^2/12``) in the vertical x-z plane, joints about
    y, relative angles, hanging straight down at ``q = 0``; the tip (x, z) is the end effector.

    ``values`` may set ``m{i}``, ``l{i}``, ``f{i}`` and ``g`` per link (the parameters of the model).
    """
    if n < 1:
        raise ValueError("n must be >= 1")
    vals = {"g": g}
    for i in range(n):
        vals[f"m{i + 1}"] = m
        vals[f"l{i + 1}"] = l
        vals[f"f{i + 1}"] = friction
    vals.update(values or {})
    return _planar_from(n, vals)


def _planar_from(n: int, vals: dict[str, float]) -> NumericChainModel:
    joints = []
    for i in range(n):
        mi, li = vals[f"m{i + 1}"], vals[f"l{i + 1}"]
        prev = vals[f"l{i}"] if i else 0.0
        J = mi * li**2 / 12
        joints.append(ChainJoint(
            name=f"joint{i + 1}", type="R", xyz=(0.0, 0.0, -prev), axis=(0.0, 1.0, 0.0),
            mass=mi, com=(0.0, 0.0, -li / 2), inertia=((J, 0, 0), (0, J, 0), (0, 0, 0)),
            friction=vals[f"f{i + 1}"], child=f"link{i + 1}",
        ))
    info = {"g": "gravity acceleration [m/s^2]"}
    for i in range(n):
        info[f"m{i + 1}"] = f"mass of link {i + 1} [kg]"
        info[f"l{i + 1}"] = f"length of link {i + 1} [m] (uniform rod, lc = l/2, J = m l^2/12)"
        info[f"f{i + 1}"] = f"viscous friction of joint {i + 1} [N m s/rad]"
    import functools

    return NumericChainModel(
        name=f"planar-chain-numeric-{n}",
        joints=joints,
        gravity=(0.0, 0.0, -vals["g"]),
        end_effector=EndEffector(offset=(0.0, 0.0, -vals[f"l{n}"]), axes=(0, 2)),
        source="numeric planar chain: identical uniform rods, vertical plane, relative angles (CRBA/RNEA)",
        notes=["Relative joint angles, q = 0 hangs straight down; numeric dynamics (CRBA, RNEA, complex-step derivatives)."],
        joint_labels=[f"theta{i + 1} [rad], relative" for i in range(n)],
        param_info=info,
        factory=functools.partial(_planar_from, n),
        factory_params=dict(vals),
    )
