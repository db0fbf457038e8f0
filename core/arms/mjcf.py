"""MuJoCo (MJCF) serial chains -> :class:`~armrank.core.model.numeric.NumericChainModel`, through the ``mujoco``
package (``pip install 'armrank[mjcf]'``).

MuJoCo compiles the file (defaults, ``<compiler angle>``, inertias from geoms, ``fromto``); armrank reads the
compiled ``MjModel``: the body tree, each body's pose in its parent (``body_pos``, ``body_quat``), mass,
centre of mass and principal inertia (``body_ipos``, ``body_iquat``, ``body_inertia``), each joint's type,
anchor and axis in its body (``jnt_pos``, ``jnt_axis``), damping (``dof_damping``, the viscous friction
``F``), range and reference (``qpos0``), and the gravity (``opt.gravity``).  The chain runs from ``base``
(default: the world body) to ``tip`` (default: down the only kinematic branch, then the only body: asked for when
there are several), as for a URDF: bodies
hanging off the chain are locked at their reference pose and merged into the body they ride on, bodies
welded to the base are dropped.  A body with several joints becomes several chain joints (massless links
between them).  armrank's ``q_i`` is MuJoCo's ``qpos_i - qpos0_i`` (zero at the pose the file draws, which
``ref`` moves).

Hinge and slide joints only.  Refused, naming the element: free and ball joints, tendons, equality
constraints, joint springs (``stiffness``), rotor inertia (``armature``: MuJoCo adds it to the mass matrix,
armrank's chain does not model it), gravity compensation, actuators that drive anything but a joint, and
several kinematic branches without ``--tip``.

The file is read with the size cap of a URDF (:mod:`armrank.core.readcap`) and MuJoCo never opens another
file: the text is checked first (expat, no external entities) and refused when it has an ``<include>``,
an ``<extension>`` (plugins, which load libraries) or any ``file=`` attribute (meshes, textures, height
fields, skins, models); then MuJoCo compiles it from the string with no assets.  A mesh geom therefore
cannot be used: give the body's ``<inertial>`` (or primitive geoms) instead.

The motors are the ``<actuator>``s' joints (the default of ``--actuated``; a file without actuators: every
joint); gear, gains and actuator dynamics are not applied: ``u`` is the joint torque or force.  Contacts,
joint limits and Coulomb friction (``frictionloss``) do not enter the analysis (the notes say so).
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from typing import Any

import numpy as np

from armrank.core.arms.urdf import MAX_JOINTS, Body, UrdfArm, drop_still_axes, mat_to_xyz_rpy
from armrank.core.arms.urdf_xml import Inertial
from armrank.core.errors import InputError
from armrank.core.model.numeric import ChainJoint, EndEffector, NumericChainModel, vec3

INSTALL = "pip install 'armrank[mjcf]'"
# mjtJoint, mjtTrn, mjtDisableBit values (stable across MuJoCo 2 and 3)
FREE, BALL, SLIDE, HINGE = 0, 1, 2, 3
TRN_JOINT = 0
DISABLE_GRAVITY = 1 << 6


def import_mujoco() -> Any:
    """The ``mujoco`` module, or ``InputError`` saying how to install it."""
    try:
        import mujoco
    except ImportError as e:
        raise InputError("target", f"reading an MJCF model needs the mujoco package ({e})", INSTALL) from None
    return mujoco


def check_text(data: bytes, fname: str) -> ET.Element:
    """The parsed document, refused unless it is a self-contained ``<mujoco>`` model (nothing MuJoCo would read
    from another file or load as a library)."""
    try:
        root = ET.fromstring(data)
    except ET.ParseError as e:
        line, col = e.position
        raise InputError("target", f"cannot parse MJCF {fname!r}: {str(e).rsplit(':', 1)[0]} at line {line}, column {col + 1}") from None
    if root.tag == "robot":
        raise InputError("target", f"{fname!r} is a URDF (its root element is <robot>), not an MJCF model", "name the file .urdf")
    if root.tag != "mujoco":
        raise InputError("target", f"cannot read MJCF {fname!r}: the root element is <{root.tag}>, not <mujoco>")
    for el in root.iter():
        if el.tag == "include":
            raise InputError(f"{fname}: <include file={el.get('file')!r}>", "armrank does not let MuJoCo read other files",
                             "one self-contained MJCF file (paste the included model in)")
        if el.tag == "extension":
            raise InputError(f"{fname}: <extension>", "plugins load libraries; armrank does not load them", "a model without <extension>")
        if "file" in el.attrib or any(k.startswith("file") for k in el.attrib):
            key = next(k for k in el.attrib if k.startswith("file"))
            raise InputError(f"{fname}: <{el.tag} {key}={el.get(key)!r}>", "armrank does not let MuJoCo read other files (meshes, textures, models)",
                             "primitive geoms or an explicit <inertial> per body")
    return root


def compile_model(path: str):
    """``(mujoco, MjModel, root element)`` of the MJCF file at ``path``, compiled from its text with no assets."""
    from armrank.core.readcap import URDF_MAX_BYTES, read_capped

    data = read_capped(path, "target", URDF_MAX_BYTES, "MJCF file")
    fname = os.path.basename(path)
    root = check_text(data, fname)
    mujoco = import_mujoco()
    try:
        model = mujoco.MjModel.from_xml_string(data.decode("utf-8"), {})
    except UnicodeDecodeError as e:
        raise InputError("target", f"cannot read MJCF {fname!r}: not UTF-8 text (byte {e.start})") from None
    except (ValueError, mujoco.FatalError) as e:
        why = " ".join(str(e).split())
        raise InputError("target", f"MuJoCo cannot compile {fname!r}: {why}") from None
    return mujoco, model, root


def _quat_matrix(q) -> np.ndarray:
    w, x, y, z = (float(v) for v in q)
    nrm = w * w + x * x + y * y + z * z
    s = 2.0 / nrm if nrm else 0.0
    return np.array([[1 - s * (y * y + z * z), s * (x * y - z * w), s * (x * z + y * w)],
                     [s * (x * y + z * w), 1 - s * (x * x + z * z), s * (y * z - x * w)],
                     [s * (x * z - y * w), s * (y * z + x * w), 1 - s * (x * x + y * y)]])


def _pose(pos, quat) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = _quat_matrix(quat)
    T[:3, 3] = np.asarray(pos, float)
    return T


def _shift(p) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = np.asarray(p, float)
    return T


def read_mjcf(path: str, base: str | None = None, tip: str | None = None, name: str | None = None) -> UrdfArm:
    """The serial chain ``base -> tip`` of the MJCF file at ``path`` and the joints its actuators drive."""
    mujoco, m, root = compile_model(path)
    fname = os.path.basename(path)

    def nm(kind, i: int) -> str:
        return mujoco.mj_id2name(m, kind, i) or f"#{i}"

    OBJ = mujoco.mjtObj
    body_name = [nm(OBJ.mjOBJ_BODY, b) for b in range(m.nbody)]
    body_name[0] = mujoco.mj_id2name(m, OBJ.mjOBJ_BODY, 0) or "world"
    jname = [nm(OBJ.mjOBJ_JOINT, j) for j in range(m.njnt)]

    for j in range(m.njnt):
        t = int(m.jnt_type[j])
        where = f"{fname}: joint {jname[j]!r} (body {body_name[int(m.jnt_bodyid[j])]!r})"
        if t in (FREE, BALL):
            raise InputError(where, f"is a {'free' if t == FREE else 'ball'} joint, which a serial arm model does not support", "hinge, slide")
        if float(m.jnt_stiffness[j]) != 0:
            raise InputError(where, f"has a spring (stiffness {float(m.jnt_stiffness[j]):g}), which armrank's chain does not model", "stiffness 0")
        d = int(m.jnt_dofadr[j])
        if float(m.dof_armature[d]) != 0:
            raise InputError(where, f"has armature {float(m.dof_armature[d]):g} (rotor inertia, added to MuJoCo's mass matrix), "
                             "which armrank's chain does not model", "armature 0")
    if m.ntendon:
        raise InputError(f"{fname}: tendon {nm(OBJ.mjOBJ_TENDON, 0)!r}", "tendons couple joints; a serial arm model has none",
                         "a model without <tendon>")
    if m.neq:
        raise InputError(f"{fname}: equality constraint {nm(OBJ.mjOBJ_EQUALITY, 0)!r}", "constrains the chain; a serial arm model has none",
                         "a model without <equality>")
    gc = getattr(m, "body_gravcomp", None)
    if gc is not None and np.any(np.asarray(gc) != 0):
        b = int(np.flatnonzero(np.asarray(gc))[0])
        raise InputError(f"{fname}: body {body_name[b]!r}", "has gravity compensation (gravcomp), which armrank's chain does not model", "gravcomp 0")

    parent = [int(p) for p in m.body_parentid]
    children: dict[int, list[int]] = {}
    for b in range(1, m.nbody):
        children.setdefault(parent[b], []).append(b)
    joints_of = {b: [j for j in range(m.njnt) if int(m.jnt_bodyid[j]) == b] for b in range(m.nbody)}
    by_name = {n: b for b, n in enumerate(body_name)}
    allowed = ", ".join(body_name)
    b0 = 0 if base is None else by_name.get(base, -1)
    if b0 < 0:
        raise InputError("base", f"no body {base!r} in {fname}", allowed)

    def below(b: int) -> list[int]:
        out, stack = [], [b]
        while stack:
            x = stack.pop()
            out.append(x)
            stack += children.get(x, [])
        return out

    def has_joint(b: int) -> bool:  # a joint in b's subtree
        return any(joints_of[x] for x in below(b))

    def default_tip() -> int:
        """Down the only kinematic branch, then down the only body; several of either: ask for --tip."""
        b = b0
        while True:
            kids = children.get(b, [])
            branches = [c for c in kids if has_joint(c)]
            if len(branches) > 1:
                ends = [body_name[x] for c in branches for x in below(c) if not children.get(x)]
                raise InputError("tip", f"the tree below body {body_name[b]!r} has {len(branches)} kinematic branches; say which body ends the chain",
                                 ", ".join(ends))
            if branches or len(kids) == 1:
                b = (branches or kids)[0]
                continue
            if kids:
                raise InputError("tip", f"body {body_name[b]!r} carries {len(kids)} bodies; say which one ends the chain",
                                 ", ".join(body_name[c] for c in [b, *kids]))
            return b

    if tip is None:
        t0 = default_tip()
    else:
        t0 = by_name.get(tip, -1)
        if t0 < 0:
            raise InputError("tip", f"no body {tip!r} in {fname}", allowed)
    path_bodies = []
    at = t0
    while at != b0:
        if at == 0:
            raise InputError("tip", f"body {body_name[t0]!r} is not below the base body {body_name[b0]!r}",
                             ", ".join(body_name[b] for b in below(b0)))
        path_bodies.append(at)
        at = parent[at]
    path_bodies.reverse()
    moving = [j for b in path_bodies for j in joints_of[b]]
    if not moving:
        raise InputError("tip", f"the chain {body_name[b0]} -> {body_name[t0]} has no joint")
    if len(moving) > MAX_JOINTS:
        raise InputError("tip", f"the chain {body_name[b0]} -> {body_name[t0]} has {len(moving)} joints, more than armrank analyses",
                         f"1..{MAX_JOINTS} joints, as for spec files")
    on_chain = {b0, *path_bodies}

    def inertial(b: int) -> Inertial:
        return Inertial(_pose(m.body_ipos[b], m.body_iquat[b]), float(m.body_mass[b]), np.diag(np.asarray(m.body_inertia[b], float)))

    locked: list[str] = []

    def merge(b: int, T: np.ndarray, into: Body) -> None:
        """Body ``b`` and its subtree, every joint at its reference, into ``into`` (``T``: ``b``'s frame there)."""
        into.add(inertial(b), T)
        locked.extend(jname[j] for j in joints_of[b])
        for c in children.get(b, []):
            merge(c, T @ _pose(m.body_pos[c], m.body_quat[c]), into)

    bodies: list[Body] = []
    origins: list[np.ndarray] = []
    T = np.eye(4)  # the current body's frame in the last moving link's frame (in the base's before the first joint)
    for b in path_bodies:
        T = T @ _pose(m.body_pos[b], m.body_quat[b])
        for j in joints_of[b]:
            origins.append(T @ _shift(m.jnt_pos[j]))
            bodies.append(Body())
            T = _shift(-np.asarray(m.jnt_pos[j], float))
        if bodies:  # bodies welded to the base do not move: dropped
            bodies[-1].add(inertial(b), T)
            for c in children.get(b, []):
                if c not in on_chain:
                    merge(c, T @ _pose(m.body_pos[c], m.body_quat[c]), bodies[-1])

    # gravity in the base body's frame, the base at the model's reference pose
    data = mujoco.MjData(m)
    mujoco.mj_kinematics(m, data)
    R_base = np.asarray(data.xmat[b0], float).reshape(3, 3)
    g_world = np.zeros(3) if int(m.opt.disableflags) & DISABLE_GRAVITY else np.asarray(m.opt.gravity, float)
    gravity = vec3(R_base.T @ g_world)

    chain_joints, labels = [], []
    notes = [f"Imported from {fname} (MJCF, compiled by MuJoCo {mujoco.__version__}), chain {body_name[b0]} -> {body_name[t0]}; "
             "numeric dynamics (CRBA, RNEA, complex-step derivatives).",
             f"Gravity ({', '.join(f'{v:g}' for v in gravity)}) m/s^2 in the base frame (MuJoCo's opt.gravity); joint damping is the "
             "viscous friction; contacts, joint limits and frictionloss are not part of the analysis."]
    for j, To, body in zip(moving, origins, bodies, strict=True):
        xyz, rpy = mat_to_xyz_rpy(To)
        com, inertia = body.com_inertia()
        kind = "R" if int(m.jnt_type[j]) == HINGE else "P"
        ref = float(m.qpos0[int(m.jnt_qposadr[j])])
        lower = upper = None
        if bool(m.jnt_limited[j]):
            lower, upper = float(m.jnt_range[j][0]) - ref, float(m.jnt_range[j][1]) - ref
        b = int(m.jnt_bodyid[j])
        child = body_name[b] if j == joints_of[b][-1] else f"{body_name[b]}:{jname[j]}"
        chain_joints.append(ChainJoint(jname[j], kind, xyz, rpy, vec3(np.asarray(m.jnt_axis[j], float)), body.m, com, inertia,
                                       float(m.dof_damping[int(m.jnt_dofadr[j])]), lower, upper, child))
        unit = "rad" if kind == "R" else "m"
        labels.append(f"{jname[j]} [{unit}]" + (f", limits {lower:g}..{upper:g}" if lower is not None and upper is not None else ""))
        if ref:
            notes.append(f"{jname[j]}: q = MuJoCo's qpos - {ref:g} (its ref): q = 0 is the pose the file draws.")
    if locked:
        notes.append("Off-chain joints locked at their reference and merged into the chain: " + ", ".join(locked))
    massless = [cj.name for cj in chain_joints if cj.mass == 0]
    if massless:
        notes.append("Massless moving bodies (W may be singular): " + ", ".join(massless))
    actuated = _motors(fname, m, nm, OBJ, jname, moving, notes)
    model = NumericChainModel(
        name=name or root.get("model") or os.path.splitext(fname)[0],
        joints=chain_joints,
        gravity=gravity,
        end_effector=EndEffector(offset=vec3(T[:3, 3]), axes=(0, 1, 2)),
        source=f"MJCF {os.path.abspath(path)} ({body_name[b0]} -> {body_name[t0]})",
        notes=notes,
        joint_labels=labels,
    )
    return UrdfArm(drop_still_axes(model), actuated)


def _motors(fname: str, m, nm, OBJ, jname: list[str], moving: list[int], notes: list[str]) -> list[int] | None:
    """The 0-based chain joints the model's actuators drive (None: every joint, when it has none on the chain)."""
    if not m.nu:
        return None
    driven: list[int] = []
    for a in range(m.nu):
        if int(m.actuator_trntype[a]) != TRN_JOINT:
            raise InputError(f"{fname}: actuator {nm(OBJ.mjOBJ_ACTUATOR, a)!r}", "drives something other than a joint (a tendon, a site, a body)",
                             "actuators with joint=\"JOINT\"")
        driven.append(int(m.actuator_trnid[a][0]))
    on_chain = [i for i, j in enumerate(moving) if j in driven]
    off = sorted({jname[j] for j in driven} - {jname[j] for j in moving})
    tail = f" (actuators of joints off the chain: {', '.join(off)})" if off else ""
    if not on_chain:
        notes.append(f"Motors: the model's actuators drive none of the chain's joints{tail}; every joint has a motor.")
        return None
    notes.append("Motors: the model's actuators drive " + ", ".join(jname[moving[i]] for i in on_chain)
                 + f" (the default --actuated; --actuated all puts a motor on every joint; gear and gains not applied){tail}.")
    return None if len(on_chain) == len(moving) else on_chain


def mujoco_dynamics(path: str, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """MuJoCo's own ``(M(q), qfrc_bias(q))`` at zero velocity (the oracle of the tests); ``q`` in armrank's coordinates."""
    mujoco, m, _ = compile_model(path)
    d = mujoco.MjData(m)
    d.qpos[:] = np.asarray(m.qpos0, float) + np.asarray(q, float)
    d.qvel[:] = 0
    mujoco.mj_forward(m, d)
    M = np.zeros((m.nv, m.nv))
    if hasattr(d, "qM"):  # MuJoCo 3: mj_fullM(m, dst, qM)
        mujoco.mj_fullM(m, M, d.qM)
    else:  # MuJoCo 4: mj_fullM(m, d, dst)
        mujoco.mj_fullM(m, d, M)
    return M, np.array(d.qfrc_bias)
