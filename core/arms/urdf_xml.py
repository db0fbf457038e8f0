"""The parts of a URDF file a serial chain's dynamics needs, read with the standard library's XML parser.

``<robot name>``; each ``<link>``'s ``<inertial>`` (origin, mass, inertia); each ``<joint>``'s type,
parent, child, origin, axis, ``<limit>``, ``<dynamics damping>`` and ``<mimic>``; each ``<transmission>``'s name
and the joints it drives (``<joint name>``, in ROS's form with ``<type>`` and Drake's with ``type=``: the
arm's own motors).  Visuals, collisions, meshes and materials are not read.  A default XML namespace on
the document (Drake's ``<robot xmlns="https://drake.mit.edu">``) is ignored: the elements are URDF's.  The values follow the URDF specification and
yourdfpy's reading of it, which tests/test_urdf.py checks field by field: an origin is
``[R t; 0 1]`` with ``R = Rz(yaw) Ry(pitch) Rx(roll)`` (missing ``xyz``/``rpy`` are zeros), a missing
axis is ``(1, 0, 0)``, a missing ``<mass value>`` is 0 and a missing diagonal moment of inertia is 1.
A document that is not well-formed, a missing name or link, or a number that is not one is refused
with the element named (expat, which refuses entity-expansion bombs, parses the bytes).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

import numpy as np

from armrank.core.errors import InputError


@dataclass(frozen=True)
class Inertial:
    origin: np.ndarray | None  # 4 x 4, the inertial frame in the link's frame
    mass: float | None
    inertia: np.ndarray | None  # 3 x 3, about the centre of mass, in the inertial frame


@dataclass(frozen=True)
class Link:
    name: str
    inertial: Inertial | None


@dataclass(frozen=True)
class Limit:
    lower: float | None
    upper: float | None
    effort: float | None
    velocity: float | None


@dataclass(frozen=True)
class Dynamics:
    damping: float | None
    friction: float | None


@dataclass(frozen=True)
class Mimic:
    joint: str | None


@dataclass(frozen=True)
class Joint:
    name: str
    type: str
    parent: str
    child: str
    origin: np.ndarray | None  # 4 x 4, the joint frame in the parent link's frame
    axis: np.ndarray
    limit: Limit | None
    dynamics: Dynamics | None
    mimic: Mimic | None


@dataclass(frozen=True)
class Transmission:
    name: str
    joints: tuple[str, ...]  # the joints it drives (a differential drives two)


@dataclass(frozen=True)
class Robot:
    name: str
    links: list[Link] = field(default_factory=list)
    joints: list[Joint] = field(default_factory=list)
    transmissions: list[Transmission] = field(default_factory=list)


def parse_urdf(data: bytes, fname: str) -> Robot:
    """The robot described by the URDF document ``data`` (the file ``fname``, named in errors)."""
    try:
        root = ET.fromstring(data)
    except ET.ParseError as e:
        line, col = e.position
        why = str(e).rsplit(":", 1)[0]
        raise InputError("target", f"cannot parse URDF {fname!r}: {why} at line {line}, column {col + 1}") from None
    for el in root.iter():  # namespaced tags ({https://drake.mit.edu}robot) as their local names
        if isinstance(el.tag, str) and el.tag.startswith("{"):
            el.tag = el.tag.split("}", 1)[1]
    if root.tag != "robot":
        raise InputError("target", f"cannot parse URDF {fname!r}: the root element is <{root.tag}>, not <robot>")
    where = f"{fname}: robot"
    links = [Link(_name(lk, fname, "link"), _inertial(lk.find("inertial"), f"{fname}: link {lk.get('name')!r}"))
             for lk in root.findall("link")]
    joints = [_joint(j, fname) for j in root.findall("joint")]
    return Robot(_required(root, "name", where), links, joints, [_transmission(t, fname, k) for k, t in enumerate(root.findall("transmission"))])


def origin_matrix(xyz: tuple[float, ...], rpy: tuple[float, ...]) -> np.ndarray:
    """``[R t; 0 1]`` with ``R = Rz(y) Ry(p) Rx(r)``, written term by term as yourdfpy's (trimesh's) ``sxyz``
    Euler matrix, so that both give the same bits."""
    r, p, y = rpy
    si, sj, sk = np.sin(r), np.sin(p), np.sin(y)
    ci, cj, ck = np.cos(r), np.cos(p), np.cos(y)
    cc, cs, sc, ss = ci * ck, ci * sk, si * ck, si * sk
    M = np.eye(4)
    M[:3, :3] = [[cj * ck, sj * sc - cs, sj * cc + ss],
                 [cj * sk, sj * ss + cc, sj * cs - sc],
                 [-sj, cj * si, cj * ci]]
    M[:3, 3] = xyz
    return M


def _name(el: ET.Element, fname: str, tag: str) -> str:
    return _required(el, "name", f"{fname}: a <{tag}>")


def _required(el: ET.Element, attr: str, where: str) -> str:
    v = el.get(attr)
    if not v:
        raise InputError(where, f"has no {attr!r} attribute", f"<{el.tag} {attr}=\"...\">")
    return v


def _number(text: str, where: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise InputError(where, f"{text!r} is not a number", "a decimal number") from None


def _optional(text: str | None, where: str) -> float | None:
    return None if text is None else _number(text, where)


def _floats(text: str, count: int, where: str) -> tuple[float, ...]:
    parts = text.split()
    if len(parts) != count:
        raise InputError(where, f"{text!r} is not {count} numbers", f"{count} numbers separated by spaces")
    return tuple(_number(p, where) for p in parts)


def _origin(el: ET.Element | None, where: str) -> np.ndarray | None:
    if el is None:
        return None
    return origin_matrix(_floats(el.get("xyz", "0 0 0"), 3, f"{where} origin xyz"),
                         _floats(el.get("rpy", "0 0 0"), 3, f"{where} origin rpy"))


def _inertial(el: ET.Element | None, where: str) -> Inertial | None:
    if el is None:
        return None
    m = el.find("mass")
    mass = None if m is None else _number(m.get("value", "0"), f"{where} mass")
    i = el.find("inertia")
    inertia = None
    if i is not None:
        v = {k: _number(i.get(k, "1" if k in ("ixx", "iyy", "izz") else "0"), f"{where} inertia {k}")
             for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
        inertia = np.array([[v["ixx"], v["ixy"], v["ixz"]], [v["ixy"], v["iyy"], v["iyz"]], [v["ixz"], v["iyz"], v["izz"]]])
    return Inertial(_origin(el.find("origin"), f"{where} inertial"), mass, inertia)


def _link_of(j: ET.Element, tag: str, where: str) -> str:
    el = j.find(tag)
    if el is None or not el.get("link"):
        raise InputError(where, f"has no <{tag} link=\"...\">", f"<{tag} link=\"LINK\"/>")
    return str(el.get("link"))


def _joint(j: ET.Element, fname: str) -> Joint:
    name = _name(j, fname, "joint")
    where = f"{fname}: joint {name!r}"
    ax = j.find("axis")
    axis = np.array(_floats(ax.get("xyz", "1 0 0"), 3, f"{where} axis")) if ax is not None else np.array([1.0, 0.0, 0.0])
    lim = j.find("limit")
    limit = None if lim is None else Limit(*(_optional(lim.get(k), f"{where} limit {k}") for k in ("lower", "upper", "effort", "velocity")))
    dyn = j.find("dynamics")
    dynamics = None if dyn is None else Dynamics(_optional(dyn.get("damping"), f"{where} damping"),
                                                 _optional(dyn.get("friction"), f"{where} friction"))
    mim = j.find("mimic")
    return Joint(name, _required(j, "type", where), _link_of(j, "parent", where), _link_of(j, "child", where),
                 _origin(j.find("origin"), where), axis, limit, dynamics, None if mim is None else Mimic(mim.get("joint")))


def _transmission(t: ET.Element, fname: str, k: int) -> Transmission:
    """A ``<transmission>``: its name (or its position) and the names of the joints it drives."""
    name = t.get("name") or f"#{k + 1}"
    where = f"{fname}: transmission {name!r}"
    joints = tuple(_required(j, "name", f"{where} joint") for j in t.findall("joint"))
    if not joints:
        raise InputError(where, "drives no joint", '<transmission> ... <joint name="JOINT"/> ... </transmission>')
    return Transmission(name, joints)
