"""URDF serial chains -> :class:`~armrank.core.model.numeric.NumericChainModel` (read by :mod:`~armrank.core.arms.urdf_xml`).

The chain runs from ``base`` (default: the root link) to ``tip`` (default: the only leaf; asked for
when the tree has several).  Revolute and continuous joints become R joints, prismatic joints P
joints; fixed joints are folded into the neighbouring transforms and their links' inertials are
merged into the moving body they ride on (parallel-axis theorem).  Links hanging off the chain
(grippers' fingers, sensors) are locked at their zero position and merged the same way; links
rigidly attached to the base do not move and are dropped.  Joint ``<limit>`` values are kept in
the joints, the joint labels and the notes; ``<dynamics damping>`` is the viscous friction
``F``.  Gravity is ``(0, 0, -9.81)`` in the base frame (URDF does not carry it; ``--set g=``).

Files as Drake, Gazebo and ROS write them: a joint whose parent is ``world``, a link the file never declares,
attaches the robot to the fixed world frame (an implicit root link; a fixed joint to it welds the base), and
the notes say so.  The file's ``<transmission>`` elements are the arm's own motors (:class:`UrdfArm`'s
``actuated``, the default of ``--actuated``, as a spec's ``actuated`` flags are); a file without any keeps
a motor on every joint.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from armrank.core.arms.urdf_xml import Link, parse_urdf
from armrank.core.errors import InputError
from armrank.core.model.numeric import ChainJoint, EndEffector, NumericChainModel, vec3

MOVING = {"revolute": "R", "continuous": "R", "prismatic": "P"}
MAX_JOINTS = 30
"""Moving joints in one chain, the spec files' 30 links."""
WORLD = "world"
"""The link Drake, Gazebo and ROS files name as a joint's parent without declaring it: the fixed world frame."""


@dataclass
class UrdfArm:
    """A URDF chain and its own motors: ``actuated`` the 0-based chain joints the file's transmissions drive, or
    ``None`` (every joint) when the file has no transmission on the chain."""

    model: NumericChainModel
    actuated: list[int] | None


def mat_to_xyz_rpy(T: np.ndarray) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """Inverse of URDF's ``Rz(y) Ry(p) Rx(r)`` (exact at the pitch singularity too)."""
    R = T[:3, :3]
    p = float(np.arctan2(-R[2, 0], np.hypot(R[0, 0], R[1, 0])))
    if abs(np.cos(p)) > 1e-12:
        r = float(np.arctan2(R[2, 1], R[2, 2]))
        y = float(np.arctan2(R[1, 0], R[0, 0]))
    else:  # gimbal lock: put everything in yaw
        r = 0.0
        y = float(np.arctan2(-R[0, 1], R[1, 1]))
    return vec3(T[:3, 3]), (r, p, y)


class Body:
    """Mass properties accumulated in one moving link's frame (the URDF and MJCF readers')."""

    def __init__(self) -> None:
        self.m = 0.0
        self.mc = np.zeros(3)
        self.I_o = np.zeros((3, 3))  # inertia about the frame origin

    def add(self, inertial, T: np.ndarray) -> None:
        """Add a URDF ``<inertial>`` whose link frame sits at ``T`` in this body's frame."""
        if inertial is None or not inertial.mass:
            return
        m = float(inertial.mass)
        To = T @ (inertial.origin if inertial.origin is not None else np.eye(4))
        R, c = To[:3, :3], To[:3, 3]
        Ic = R @ np.asarray(inertial.inertia if inertial.inertia is not None else np.zeros((3, 3)), float) @ R.T
        self.m += m
        self.mc += m * c
        self.I_o += Ic + m * (float(c @ c) * np.eye(3) - np.outer(c, c))

    def com_inertia(self) -> tuple[tuple[float, float, float], tuple[tuple[float, ...], ...]]:
        if self.m == 0:
            return (0.0, 0.0, 0.0), ((0.0,) * 3,) * 3
        c = self.mc / self.m
        Ic = self.I_o - self.m * (float(c @ c) * np.eye(3) - np.outer(c, c))
        return vec3(c), tuple(tuple(float(v) for v in row) for row in Ic)


def load_urdf(path: str, base: str | None = None, tip: str | None = None, name: str | None = None) -> NumericChainModel:
    """The serial chain ``base -> tip`` of the URDF file at ``path``."""
    return read_urdf(path, base, tip, name).model


def read_urdf(path: str, base: str | None = None, tip: str | None = None, name: str | None = None) -> UrdfArm:
    """The serial chain ``base -> tip`` of the URDF file at ``path`` and the joints its transmissions drive."""
    from armrank.core.readcap import URDF_MAX_BYTES, read_capped

    data = read_capped(path, "target", URDF_MAX_BYTES, "URDF file")
    robot = parse_urdf(data, os.path.basename(path))
    fname = os.path.basename(path)
    links = {lk.name: lk for lk in robot.links}
    joints = list(robot.joints)
    to_world = [j for j in joints if j.parent == WORLD] if WORLD not in links else []
    if to_world:  # Drake's, Gazebo's and many ROS files' implicit root
        links = {WORLD: Link(WORLD, None), **links}
    child_of, children, roots = _tree(fname, links, joints)
    for lk in links.values():
        _check_inertial(fname, lk)
    for j in joints:
        _check_joint(fname, j)
    allowed = ", ".join(sorted(links))
    base = base or roots[0]
    if base not in links:
        raise InputError("base", f"no link {base!r} in {os.path.basename(path)}", allowed)
    if tip is None:
        leaves = sorted(_leaves(base, children))
        if len(leaves) != 1:
            raise InputError("tip", f"the tree below {base!r} has {len(leaves)} leaves; say which one ends the chain", ", ".join(leaves))
        tip = leaves[0]
    if tip not in links:
        raise InputError("tip", f"no link {tip!r} in {os.path.basename(path)}", allowed)
    path_joints = []
    at = tip
    while at != base:
        up = child_of.get(at)
        if up is None:
            raise InputError("tip", f"link {tip!r} is not below the base link {base!r}", ", ".join(sorted(_below(base, children))))
        path_joints.append(up)
        at = up.parent
    path_joints.reverse()
    for j in path_joints:
        if j.type not in MOVING and j.type != "fixed":
            raise InputError("target", f"joint {j.name!r} is of type {j.type!r}, which a serial arm model does not support",
                             "revolute, continuous, prismatic, fixed")
        if j.mimic is not None:
            raise InputError("target", f"joint {j.name!r} mimics {j.mimic.joint!r}; mimic joints are not supported in a chain")
    moving = [j for j in path_joints if j.type in MOVING]
    if not moving:
        raise InputError("tip", f"the chain {base} -> {tip} has no moving joint")
    if len(moving) > MAX_JOINTS:
        raise InputError("tip", f"the chain {base} -> {tip} has {len(moving)} moving joints, more than armrank analyses",
                         f"1..{MAX_JOINTS} moving joints, as for spec files")
    on_chain = {base} | {j.child for j in path_joints}
    locked: list[str] = []

    # walk the chain: T = transform accumulated since the last moving joint's frame
    bodies: list[Body] = []
    origins: list[np.ndarray] = []
    T = np.eye(4)
    for j in path_joints:
        Tj = T @ (j.origin if j.origin is not None else np.eye(4))
        if j.type in MOVING:
            origins.append(Tj)
            bodies.append(Body())
            T = np.eye(4)
        else:
            T = Tj
        if bodies:  # links fixed to the base do not move: dropped
            bodies[-1].add(links[j.child].inertial, T)
            for side in children.get(j.child, []):
                if side.child not in on_chain:
                    locked += _merge_subtree(side, T, bodies[-1], links, children)
    T_tip = T  # tip link frame in the last moving link's frame
    chain_joints = []
    notes = [f"Imported from {os.path.basename(path)} (robot {robot.name!r}), chain {base} -> {tip}; numeric dynamics "
             "(CRBA, RNEA, complex-step derivatives).",
             "Gravity (0, 0, -9.81) m/s^2 in the base frame; URDF <dynamics damping> is the viscous friction, Coulomb friction is ignored."]
    labels = []
    for j, To, b in zip(moving, origins, bodies, strict=True):
        xyz, rpy = mat_to_xyz_rpy(To)
        com, inertia = b.com_inertia()
        lim = j.limit
        lower = float(lim.lower) if lim is not None and lim.lower is not None and j.type != "continuous" else None
        upper = float(lim.upper) if lim is not None and lim.upper is not None and j.type != "continuous" else None
        damping = float(j.dynamics.damping) if j.dynamics is not None and j.dynamics.damping else 0.0
        axis = vec3(_unit_axis(j))
        chain_joints.append(ChainJoint(j.name, MOVING[j.type], xyz, rpy, axis, b.m, com, inertia, damping, lower, upper, j.child))
        unit = "rad" if MOVING[j.type] == "R" else "m"
        rng = f", limits {lower:g}..{upper:g}" if lower is not None and upper is not None else (", continuous" if j.type == "continuous" else "")
        labels.append(f"{j.name} [{unit}]{rng}")
        if lim is not None and lower is not None and upper is not None:
            notes.append(f"{j.name}: position limits [{lower:g}, {upper:g}] {unit}"
                         + (f", effort {lim.effort:g}" if lim.effort is not None else "")
                         + (f", velocity {lim.velocity:g}" if lim.velocity is not None else ""))
    if to_world and base == WORLD:
        welds = [j for j in to_world if j.type == "fixed"]
        notes.append(f"The file attaches {', '.join(repr(j.child) for j in to_world)} to link {WORLD!r}, which it does not declare "
                     "(as Drake, Gazebo and ROS files do): taken as the fixed world frame"
                     + (f"; the fixed joint {', '.join(repr(j.name) for j in welds)} welds the base to it." if welds else "."))
    actuated = _motors(fname, robot, joints, moving, notes)
    if locked:
        notes.append("Off-chain joints locked at 0 and merged into the chain: " + ", ".join(locked))
    massless = [j.name for j in chain_joints if j.mass == 0]
    if massless:
        notes.append("Massless moving bodies (W may be singular): " + ", ".join(massless))
    model = NumericChainModel(
        name=name or robot.name or os.path.splitext(os.path.basename(path))[0],
        joints=chain_joints,
        gravity=(0.0, 0.0, -9.81),
        end_effector=EndEffector(offset=vec3(T_tip[:3, 3]), axes=(0, 1, 2)),
        source=f"URDF {os.path.abspath(path)} ({base} -> {tip})",
        notes=notes,
        joint_labels=labels,
    )
    return UrdfArm(drop_still_axes(model), actuated)


def _motors(fname: str, robot, joints: list, moving: list, notes: list[str]) -> list[int] | None:
    """The 0-based chain joints the file's ``<transmission>`` elements drive (None: every joint, when the file has
    none on the chain), with a note saying which; a transmission naming a joint the file lacks is refused."""
    if not robot.transmissions:
        return None
    names = {j.name for j in joints}
    driven: set[str] = set()
    for t in robot.transmissions:
        for jn in t.joints:
            if jn not in names:
                raise InputError(f"{fname}: transmission {t.name!r}", f"drives joint {jn!r}, which the file does not declare",
                                 ", ".join(sorted(names)) or "no joints declared")
            driven.add(jn)
    on_chain = [i for i, j in enumerate(moving) if j.name in driven]
    off = sorted(driven - {j.name for j in moving})
    tail = f" (transmissions of joints off the chain or fixed: {', '.join(off)})" if off else ""
    if not on_chain:
        notes.append(f"Motors: the file's transmissions drive none of the chain's joints{tail}; every joint has a motor.")
        return None
    notes.append("Motors: the file's transmissions drive " + ", ".join(moving[i].name for i in on_chain)
                 + f" (the default --actuated; --actuated all puts a motor on every joint){tail}.")
    return None if len(on_chain) == len(moving) else on_chain


def _tree(fname: str, links: dict, joints: list) -> tuple[dict, dict[str, list], list[str]]:
    """``(child_of, children, roots)`` of a URDF's kinematic tree, refused unless it is one tree: every joint
    joins two declared links, every link has at most one parent, and every link is below the one root
    (which rules out loops such as base -> l1 -> l2 -> l1)."""
    child_of: dict = {}
    children: dict[str, list] = {}
    for j in joints:
        for end in (j.parent, j.child):
            if end not in links:
                raise InputError(f"{fname}: joint {j.name!r}", f"names link {end!r}, which the file does not declare",
                                 ", ".join(sorted(links)) or "no links declared")
        if j.child in child_of:
            raise InputError(f"{fname}: link {j.child!r}", f"has several parents (joints {child_of[j.child].name!r} and {j.name!r})",
                             "one parent joint per link: a tree, no loops")
        child_of[j.child] = j
        children.setdefault(j.parent, []).append(j)
    roots = [lk for lk in links if lk not in child_of]
    if len(roots) != 1:
        raise InputError("target", f"URDF {fname!r} has {len(roots)} root links ({', '.join(roots)}); a robot is one tree")
    stray = sorted(set(links) - set(_below(roots[0], children)))
    if stray:
        raise InputError(f"{fname}: link {stray[0]!r}", f"is not below the root link {roots[0]!r}: links {', '.join(stray)} form a loop",
                         "one tree, no loops")
    return child_of, children, roots


def _finite(values) -> bool:
    return bool(np.all(np.isfinite(np.asarray(values, float))))


def _check_inertial(fname: str, link) -> None:
    """Mass finite and non-negative; inertia finite, symmetric, positive semi-definite and obeying the triangle
    inequality of principal moments (a thin rod, as :func:`planar_chain_urdf` writes, has one moment 0)."""
    inertial = link.inertial
    if inertial is None:
        return
    field = f"{fname}: link {link.name!r}"
    m = inertial.mass
    if m is not None and (not np.isfinite(float(m)) or float(m) < 0):
        raise InputError(f"{field} mass", f"{m!r} is not a mass", "a finite number >= 0, in kg")
    if inertial.origin is not None and not _finite(inertial.origin):
        raise InputError(f"{field} inertial origin", "is not finite", "finite xyz and rpy")
    if inertial.inertia is None:
        return
    Ic = np.asarray(inertial.inertia, float)
    if not _finite(Ic):
        raise InputError(f"{field} inertia", "has a non-finite entry", "finite ixx..izz")
    ev = np.linalg.eigvalsh((Ic + Ic.T) / 2)
    tol = 1e-9 * float(np.abs(ev).max())  # CAD-exported moments are rounded
    if ev[0] < -tol or ev[2] > ev[0] + ev[1] + tol:
        raise InputError(f"{field} inertia", f"principal moments {', '.join(f'{v:.6g}' for v in ev)} are not those of a body",
                         "positive semi-definite, each moment at most the sum of the other two")


def _check_joint(fname: str, j) -> None:
    """The joint's origin finite; a moving joint's axis finite and non-zero."""
    if j.origin is not None and not _finite(j.origin):
        raise InputError(f"{fname}: joint {j.name!r} origin", "is not finite", "finite xyz and rpy")
    if j.type in MOVING:
        _unit_axis(j, fname)


def _unit_axis(j, fname: str = "URDF") -> tuple[float, float, float]:
    """The joint's axis normalized (URDF's default x when absent); a zero or non-finite axis is refused."""
    a = np.asarray(j.axis if j.axis is not None else (1.0, 0.0, 0.0), float)
    norm = float(np.linalg.norm(a)) if _finite(a) else float("nan")
    if not np.isfinite(norm) or norm < 1e-12:
        raise InputError(f"{fname}: joint {j.name!r} axis", f"{' '.join(f'{v:g}' for v in a)} is not a direction", "a finite non-zero xyz")
    return vec3(a / norm)


def drop_still_axes(model: NumericChainModel) -> NumericChainModel:
    """Keep only the base-frame axes along which the tip can move (a planar arm's tip has two)."""
    from dataclasses import replace

    rng = np.random.default_rng(0)
    J = np.hstack([model.ee_jacobian(rng.uniform(-np.pi, np.pi, model.n)) for _ in range(4)])
    moving = tuple(a for a in range(3) if np.abs(J[a]).max() > 1e-12 * max(1.0, float(np.abs(J).max())))
    if moving == (0, 1, 2) or not moving or model.end_effector is None:
        return model
    ee = replace(model.end_effector, axes=moving)
    still = ", ".join("xyz"[a] for a in range(3) if a not in moving)
    notes = model.notes + [f"End effector: the tip never moves along {still}; the output y = h(q) is its "
                           + ", ".join("xyz"[a] for a in moving) + " position."]
    return replace(model, end_effector=ee, notes=notes)


def _merge_subtree(j, T_parent: np.ndarray, body: Body, links, children) -> list[str]:
    """Merge the subtree under joint ``j`` (locked at 0) into ``body``; returns the locked joint names, depth first
    in the file's order.  Iterative: a branch of 3,000 links off the chain is no RecursionError."""
    names: list[str] = []
    stack = [(j, T_parent)]
    while stack:
        jj, Tp = stack.pop()
        T = Tp @ (jj.origin if jj.origin is not None else np.eye(4))
        body.add(links[jj.child].inertial, T)
        if jj.type != "fixed":
            names.append(jj.name)
        stack += [(c, T) for c in reversed(children.get(jj.child, []))]
    return names


def _leaves(base: str, children) -> list[str]:
    below = _below(base, children)
    return [lk for lk in below if not children.get(lk)]


def _below(base: str, children) -> list[str]:
    out, stack = [], [base]
    while stack:
        lk = stack.pop()
        out.append(lk)
        stack += [j.child for j in children.get(lk, [])]
    return out


def example_urdf(relpath: str) -> str | None:
    """Path of a URDF shipped by the ``example-robot-data`` package, or None when not installed."""
    try:
        from importlib.metadata import PackageNotFoundError, distribution

        d = distribution("example-robot-data")
    except PackageNotFoundError:
        return None
    p = d.locate_file(os.path.join("cmeel.prefix", "share", "example-robot-data", "robots", relpath))
    return str(p) if os.path.isfile(str(p)) else None


def planar_chain_urdf(n: int, m: float = 0.3, l: float = 0.3, damping: float = 0.0, name: str = "planar_chain",
                      joint_type: str = "continuous") -> str:
    """URDF text of :func:`~armrank.core.model.numeric.planar_chain`: uniform rods in the x-z plane, joints
    about y, hanging down at q = 0, a fixed ``tip`` link at the end of the last rod."""
    J = m * l * l / 12
    parts = ['<?xml version="1.0"?>', f'<robot name="{name}">', '  <link name="base"/>']
    for i in range(1, n + 1):
        parts.append(
            f'  <link name="link{i}"><inertial><origin xyz="0 0 {-l / 2!r}" rpy="0 0 0"/><mass value="{m!r}"/>'
            f'<inertia ixx="{J!r}" ixy="0" ixz="0" iyy="{J!r}" iyz="0" izz="0"/></inertial></link>')
        parent = "base" if i == 1 else f"link{i - 1}"
        z = 0.0 if i == 1 else -l
        limit = '<limit lower="-6.3" upper="6.3" effort="100" velocity="10"/>' if joint_type == "revolute" else ""
        parts.append(
            f'  <joint name="joint{i}" type="{joint_type}"><parent link="{parent}"/><child link="link{i}"/>'
            f'<origin xyz="0 0 {z!r}" rpy="0 0 0"/><axis xyz="0 1 0"/>{limit}<dynamics damping="{damping!r}"/></joint>')
    parts.append('  <link name="tip"/>')
    parts.append(f'  <joint name="tip_joint" type="fixed"><parent link="link{n}"/><child link="tip"/>'
                 f'<origin xyz="0 0 {-l!r}" rpy="0 0 0"/></joint>')
    parts.append("</robot>")
    return "\n".join(parts) + "\n"
