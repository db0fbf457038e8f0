"""Which engine builds the model of a spec: symbolic (Lagrange, sympy) or numeric (CRBA/RNEA), and a
cache of built models keyed by the spec's geometry.

``--engine auto`` (the default) takes the numeric engine for an arm the numeric chain represents
exactly (:func:`numeric_supported`: planar chains with relative angles and joint-rate friction, DH
chains) when it has more than ``AUTO_NUMERIC_ABOVE`` links, or when it is a DH chain with a twist
that is not a multiple of pi (the symbolic derivation of ``pi/2`` twists, and its minors, take seconds),
and the symbolic engine otherwise.

Why the symbolic engine is kept where it is affordable: both give
the same ``A0, B0, D0`` and verdicts to round-off (tests/test_engine.py), but only the symbolic
model prints ``W, V, X`` in the reports, lists the singular configurations of the end effector from
the minors of ``J(q)``, and carries the Taylor jets that take the accessibility and observability
rank conditions past depth 2.  Above the threshold the first symbolic analysis (mostly the
derivation) grows by about half per link while the numeric one stays in tens of milliseconds
(bench/results/); ``--engine symbolic`` still forces it.

The paper's printed models ('hao', 'scara', 'two-link') are always symbolic: they are typed in as
printed (eq. 9, 35, 52, errors kept) and a numeric chain built from geometry would be a different,
corrected model, not the paper's; URDF files are always numeric (no symbolic derivation exists).
"""

from __future__ import annotations

import json
import math
from typing import Any

from armrank.core.cache import LRU
from armrank.core.errors import InputError

ENGINES = ("auto", "symbolic", "numeric")
AUTO_NUMERIC_ABOVE = 6  # auto: numeric for n > 6, where the first symbolic analysis passes a second
CACHE_MAX = 16

_MODELS: LRU[str, Any] = LRU("armrank.core.arms.engine.models", CACHE_MAX)  # geometry_key -> the built model, never handed out


def check_engine(engine: str | None) -> str:
    e = (engine or "auto").strip().lower()
    if e not in ENGINES:
        raise InputError("engine", f"{engine!r} is not an engine", ", ".join(ENGINES))
    return e


def numeric_supported(spec) -> str | None:
    """``None`` when the numeric chain represents ``spec`` exactly, else the reason it does not."""
    if spec.kind == "dh":
        return None  # any DH chain: dh_chain_from_spec
    if spec.kind != "planar":
        return f"kind {spec.kind!r}: the numeric engine builds planar and DH chains only"
    if spec.angles != "relative" and spec.n > 1:
        return "absolute joint angles: the numeric chain uses relative joint coordinates"
    if spec.friction_model != "relative" and any(lk.friction != 0 for lk in spec.links):
        # with every friction zero both friction models give F = 0
        return "absolute-rate friction couples the joints (F is not diagonal); the numeric chain has joint friction"
    return None


def geometry_key(spec, engine: str) -> str:
    """What fixes the derived ``W, V, X, F`` and end effector up to parameter values: the spec without
    its motors (``actuated``), sensors (``sensed``) and numeric values (a DH value counts only as zero
    or not, like the derivation's own structure key), plus the engine."""
    from armrank.core.arms.spec import spec_to_dict

    d = spec_to_dict(spec)
    d.pop("sensed", None)
    d.pop("description", None)
    planar = spec.kind == "planar"
    d["gravity"] = d["gravity"] != 0 if not planar else None
    links = []
    for lk in d["links"]:
        lk = {k: v for k, v in lk.items() if k != "actuated"}
        for k in ("mass", "length", "com", "inertia", "friction", "a", "d"):
            if k in lk:
                v = lk[k]
                lk[k] = None if planar else _nonzero(v)
        links.append(lk)
    d["links"] = links
    d["engine"] = engine
    return json.dumps(d, sort_keys=True, default=str)


def _nonzero(v):
    if isinstance(v, list):
        return [_nonzero(x) for x in v]
    return v != 0


def spec_values(spec) -> dict[str, float]:
    """The parameter values of a spec under the model's names (planar: ``m1, l1, lc1, I1, b1, g``)."""
    if spec.kind == "planar":
        return chain_values(spec)
    from armrank.core.arms.lagrange import dh_values

    return dh_values(spec)


def choose(spec, engine: str = "auto") -> tuple[str, str]:
    """``(engine, reason)`` for a spec and a requested engine."""
    engine = check_engine(engine)
    why_not = numeric_supported(spec)
    if engine == "numeric":
        if why_not:
            raise InputError("engine", f"numeric cannot build {spec.name!r}: {why_not}", "auto, symbolic")
        return "numeric", "requested (--engine numeric)"
    if engine == "symbolic":
        return "symbolic", "requested (--engine symbolic)"
    if why_not:
        return "symbolic", f"auto: {why_not}"
    if spec.kind == "dh":
        twisted = [i + 1 for i, lk in enumerate(spec.links) if abs(math.remainder(float(lk.alpha), math.pi)) > 1e-12]
        if twisted:
            return "numeric", (f"auto: DH twist alpha not a multiple of pi at link(s) {', '.join(map(str, twisted))}, where the "
                               "symbolic derivation takes seconds (bench/results/speed.md; --engine symbolic adds the singular "
                               "configurations); the numeric chain gives the same A0, B0, D0")
        if spec.n > AUTO_NUMERIC_ABOVE:
            return "numeric", f"auto: n = {spec.n} > {AUTO_NUMERIC_ABOVE} links"
        return "symbolic", "auto: a DH chain with parallel or anti-parallel joint axes (symbolic model: printed W, V, X)"
    if spec.n > AUTO_NUMERIC_ABOVE:
        return "numeric", f"auto: n = {spec.n} > {AUTO_NUMERIC_ABOVE} links, a planar chain the numeric engine represents exactly"
    return "symbolic", (f"auto: n = {spec.n} <= {AUTO_NUMERIC_ABOVE} links (symbolic model: printed W, V, X, singular configurations, "
                        "deeper Lie brackets)")


def model_for_spec(spec, engine: str = "auto", cache: bool = True):
    """The model of ``spec`` built by the chosen engine; from the cache when this geometry was built before.

    The cache is keyed by :func:`geometry_key`: a hit is the cached model with this spec's parameter
    values set by ``with_params`` (compiled kernels shared, nothing re-derived); tests check that it
    equals a fresh derivation.  ``engine_reason`` on the model says why this engine was used.
    """
    if cache:
        hit = cached(spec, engine)
        if hit is not None:
            return hit
    used, reason = choose(spec, engine)
    model = _build(spec, used)
    if not cache:
        model.engine_reason = reason
        return model
    _MODELS.put(geometry_key(spec, used), model)
    hit = cached(spec, engine)  # a miss hands out a copy too: no caller holds (or labels) the cached instance
    assert hit is not None
    return hit


def cached(spec, engine: str = "auto"):
    """The cached model for ``spec`` (its parameter values set), or ``None`` when its geometry was not built."""
    used, reason = choose(spec, engine)
    base = _MODELS.get(geometry_key(spec, used))
    if base is None:
        return None
    names = set(base.param_values())
    model = base.with_params({k: v for k, v in spec_values(spec).items() if k in names})
    model.engine_reason = reason
    return model


def clear_cache() -> None:
    """Forget every cached model (:func:`armrank.core.cache.clear_caches` empties this cache and the others)."""
    _MODELS.clear()


def _build(spec, engine: str):
    if engine == "numeric":
        return dh_chain_from_spec(spec) if spec.kind == "dh" else chain_from_spec(spec)
    from armrank.core.arms.lagrange import derive

    return derive(spec)


# ----------------------------------------------------------------------------- spec -> numeric chain

def chain_values(spec) -> dict[str, float]:
    """The parameters of a planar spec under the names of the symbolic model (``m1, l1, lc1, I1, b1, g``)."""
    v: dict[str, float] = {}
    for i, lk in enumerate(spec.links):
        k = i + 1
        v[f"m{k}"], v[f"l{k}"], v[f"lc{k}"] = float(lk.mass), float(lk.length), float(lk.com)
        v[f"I{k}"], v[f"b{k}"] = float(lk.inertia), float(lk.friction)
    if spec.plane == "vertical":
        v["g"] = float(spec.gravity)
    return v


def chain_from_spec(spec):
    """A :class:`~armrank.core.model.numeric.NumericChainModel` equal to the symbolic derivation of a planar spec.

    The plane is the base x-z plane (z up), joints turn about -y so a positive angle turns the link
    the way the symbolic model does (``phi`` from its zero reference towards ``+x``/up); each link
    lies along its frame's -z axis; a prismatic joint slides the link along it; ``offset`` is a
    fixed turn in the joint origin; the zero reference turns the base.  The parameters carry the
    symbolic model's names, so ``--set m2=0.5`` and the TUI edit the same values.
    """
    why_not = numeric_supported(spec)
    if why_not:
        raise InputError("engine", f"numeric cannot build {spec.name!r}: {why_not}", "auto, symbolic")
    info = {"g": "gravity acceleration [m/s^2]"} if spec.plane == "vertical" else {}
    for i, lk in enumerate(spec.links):
        k, unit = i + 1, ("N m s/rad" if lk.joint == "R" else "N s/m")
        info[f"m{k}"] = f"mass of link {k} [kg]"
        info[f"l{k}"] = f"length of link {k} [m]"
        info[f"lc{k}"] = f"joint {k} to the centre of mass of link {k} [m]"
        info[f"I{k}"] = f"moment of inertia of link {k} about its centre of mass [kg m^2]"
        info[f"b{k}"] = f"viscous friction of joint {k} [{unit}] (relative rate, Lee eq. 31)"
    structure = (tuple(lk.joint for lk in spec.links), tuple(float(lk.offset) for lk in spec.links), spec.zero,
                 spec.plane, spec.name, tuple(info.items()), tuple(lk.label for lk in spec.links))
    return _chain(structure, chain_values(spec))


def _chain(structure: tuple, vals: dict[str, float]):
    import functools
    import math

    from armrank.core.model.numeric import ChainJoint, EndEffector, NumericChainModel

    joints, offsets, zero, plane, name, info, labels = structure
    z0 = {"horizontal": 0.0, "down": -math.pi / 2, "up": math.pi / 2}[zero]
    out = []
    for i, (jt, off) in enumerate(zip(joints, offsets, strict=True)):
        k = i + 1
        prev = vals[f"l{i}"] if i else 0.0
        I = vals[f"I{k}"]
        out.append(ChainJoint(
            name=f"joint{k}", type=jt, xyz=(0.0, 0.0, -prev), rpy=(0.0, -off, 0.0),
            axis=(0.0, -1.0, 0.0) if jt == "R" else (0.0, 0.0, -1.0),
            mass=vals[f"m{k}"], com=(0.0, 0.0, -vals[f"lc{k}"]), inertia=((I, 0.0, 0.0), (0.0, I, 0.0), (0.0, 0.0, 0.0)),
            friction=vals[f"b{k}"], child=f"link{k}",
        ))
    n = len(joints)
    g = vals.get("g", 0.0) if plane == "vertical" else 0.0
    return NumericChainModel(
        name=name,
        joints=out,
        gravity=(0.0, 0.0, -g),
        base_rpy=(0.0, -(z0 + math.pi / 2), 0.0),
        end_effector=EndEffector(offset=(0.0, 0.0, -vals[f"l{n}"]), axes=(0, 2)),
        source=f"numeric planar chain {''.join(joints)} ({plane} plane, relative angles from {zero}): CRBA, RNEA, complex-step derivatives",
        notes=["Numeric engine: W by the composite-rigid-body algorithm, X by recursive Newton-Euler, V from the "
               "Christoffel symbols of W, dW/dq and dX/dq by complex step (exact to round-off); no symbolic W, V, X."],
        joint_labels=[labels[i] or (f"theta{i + 1} [rad], relative" if jt == "R" else f"d{i + 1} [m], slide of link {i + 1}")
                      for i, jt in enumerate(joints)],
        param_info=dict(info),
        factory=functools.partial(_chain, structure),
        factory_params=dict(vals),
    )


# ----------------------------------------------------------------------------- DH spec -> numeric chain

def dh_chain_from_spec(spec):
    """A :class:`~armrank.core.model.numeric.NumericChainModel` of a DH spec (standard convention,
    ``A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``, the joint variable adding to ``theta`` (R) or ``d`` (P),
    gravity along ``-z0``), the same arm as :func:`~armrank.core.arms.lagrange.derive` gives symbolically.

    Joint ``i`` turns (slides) about ``z_(i-1)`` after its fixed ``Rz(theta_i)``; the rest of ``A_i``,
    ``E_i = Tz(d_i) Tx(a_i) Rx(alpha_i)``, carries link ``i``'s inertial (given in frame ``i``) into the joint
    frame and is the origin of joint ``i + 1`` (with its ``Rz(theta_(i+1))``); the end effector is the origin
    of frame ``n``.  The parameters carry the symbolic model's names (``a1, d1, m1, b1, cx1, Ixx1, g``)."""
    from armrank.core.arms.lagrange import dh_values

    structure = (tuple(lk.joint for lk in spec.links), tuple(float(lk.alpha) for lk in spec.links),
                 tuple(float(lk.theta) for lk in spec.links), spec.name, tuple(lk.label for lk in spec.links))
    return _dh_chain(structure, dh_values(spec))


def _rot_x(a: float):
    import numpy as np

    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _rot_z(a: float):
    import numpy as np

    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rpy_of(R) -> tuple[float, float, float]:
    """URDF roll-pitch-yaw of a rotation matrix (``R = Rz(yaw) Ry(pitch) Rx(roll)``), gimbal lock included."""
    import numpy as np

    from armrank.core.model.numeric import rpy_matrix

    pitch = math.atan2(-R[2, 0], math.hypot(R[0, 0], R[1, 0]))
    if math.hypot(R[0, 0], R[1, 0]) > 1e-9:
        rpy = (math.atan2(R[2, 1], R[2, 2]), pitch, math.atan2(R[1, 0], R[0, 0]))
    else:  # pitch = +-pi/2: only roll -+ yaw is defined; yaw = 0
        rpy = (math.atan2(R[0, 1], R[1, 1]) if R[2, 0] < 0 else math.atan2(-R[0, 1], R[1, 1]), pitch, 0.0)
    assert np.abs(rpy_matrix(rpy) - R).max() < 1e-12
    return rpy


def _dh_chain(structure: tuple, vals: dict[str, float]):
    import functools

    import numpy as np

    from armrank.core.model.numeric import ChainJoint, EndEffector, NumericChainModel

    joints, alphas, thetas, name, labels = structure
    out = []
    pos, rot = np.zeros(3), np.eye(3)  # the fixed part before joint k: E_(k-1), the identity at the base
    for i, jt in enumerate(joints):
        k = i + 1
        R0 = rot @ _rot_z(thetas[i])
        RE = _rot_x(alphas[i])
        pE = np.array([vals[f"a{k}"], 0.0, vals[f"d{k}"]])
        com = pE + RE @ np.array([vals[f"c{ax}{k}"] for ax in "xyz"])
        I = np.array([[vals["I" + "xyz"[r] + "xyz"[c] + str(k)] for c in range(3)] for r in range(3)])
        Ij = RE @ (0.5 * (I + I.T)) @ RE.T
        out.append(ChainJoint(
            name=f"joint{k}", type=jt, xyz=(float(pos[0]), float(pos[1]), float(pos[2])), rpy=rpy_of(R0), axis=(0.0, 0.0, 1.0),
            mass=vals[f"m{k}"], com=(float(com[0]), float(com[1]), float(com[2])),
            inertia=tuple(tuple(float(x) for x in row) for row in Ij), friction=vals[f"b{k}"], child=f"link{k}",
        ))
        pos, rot = pE, RE
    info = {"g": "gravity acceleration along -z0 [m/s^2]"}
    for i, jt in enumerate(joints):
        k = i + 1
        info.update({f"a{k}": f"DH a of link {k} [m]", f"d{k}": f"DH d of link {k} [m]", f"m{k}": f"mass of link {k} [kg]",
                     f"b{k}": f"viscous friction of joint {k} [{'N m s/rad' if jt == 'R' else 'N s/m'}]"})
    return NumericChainModel(
        name=name,
        joints=out,
        gravity=(0.0, 0.0, -vals["g"]),
        end_effector=EndEffector(offset=(float(pos[0]), float(pos[1]), float(pos[2])), axes=(0, 1, 2)),
        source=f"numeric DH chain {''.join(joints)} (standard DH, gravity along -z0): CRBA, RNEA, complex-step derivatives",
        notes=["Numeric engine: W by the composite-rigid-body algorithm, X by recursive Newton-Euler, V from the "
               "Christoffel symbols of W, dW/dq and dX/dq by complex step (exact to round-off); no symbolic W, V, X."],
        joint_labels=[labels[i] or (f"theta{i + 1} [rad]" if jt == "R" else f"d{i + 1} [m]") for i, jt in enumerate(joints)],
        param_info=info,
        factory=functools.partial(_dh_chain, structure),
        factory_params=dict(vals),
    )
