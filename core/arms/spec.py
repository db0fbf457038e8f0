"""Arm specifications: plain validated data, read from TOML (:mod:`lagrange` derives their models).

One validator (:func:`spec_from_dict`) serves the TOML loader, ``--set`` and the TUI.  Every
error is an :class:`InputError` naming the field path (``links.2.mass``, 1-based link index)
and what would be accepted.  This module imports neither sympy nor numpy.

Units: mass [kg], length and com [m], inertia [kg m^2] about the centre of mass, friction
[N m s/rad] for a rotational joint and [N s/m] for a prismatic one, gravity [m/s^2], angles [rad].
"""

from __future__ import annotations

import copy
import difflib
import math
import os
from dataclasses import asdict, dataclass, field
from typing import Any

from armrank.core.errors import InputError
from armrank.core.model.io import parse_sensed
from armrank.core.numbers import MAX_PHYSICAL, looks_like_number, number
from armrank.core.text import file_name

KINDS = ("planar", "dh")
PLANES = ("vertical", "horizontal")
ANGLES = ("relative", "absolute")
ZEROS = ("horizontal", "down", "up")
FRICTION_MODELS = ("relative", "absolute")
TORQUES = ("joint", "link")  # joint: motor i acts between links i-1 and i; link: Lee's eq. (29) torques on absolute angles
JOINTS = ("R", "P")

TOP_KEYS = ("name", "description", "kind", "plane", "gravity", "angles", "zero", "friction_model", "torques", "sensed", "links")
PLANAR_LINK_KEYS = ("joint", "mass", "length", "com", "inertia", "friction", "actuated", "offset", "label")
DH_LINK_KEYS = ("joint", "mass", "a", "alpha", "d", "theta", "com", "inertia", "friction", "actuated", "label")


@dataclass
class LinkSpec:
    """One link and the joint that drives it (joint i moves link i).

    Planar: ``length`` [m], ``com`` [m] is the distance of the centre of mass from the joint
    along the link (0..length), ``inertia`` [kg m^2] about the centre of mass, perpendicular to
    the plane, ``offset`` [rad] a fixed angle added to the link's direction.
    DH (standard convention): ``a, alpha, d, theta``; the joint variable adds to ``theta`` (R)
    or ``d`` (P); ``com`` is a 3-vector in link frame i; ``inertia`` the principal moments
    ``[Ixx, Iyy, Izz]`` or a 3x3 matrix about the centre of mass, in frame i.
    """

    joint: str
    mass: float
    length: float | None = None
    com: float | list[float] | None = None
    inertia: float | list[float] | list[list[float]] | None = None
    friction: float = 0.0
    actuated: bool = True
    offset: float = 0.0
    a: float = 0.0
    alpha: float = 0.0
    d: float = 0.0
    theta: float = 0.0
    label: str | None = None


@dataclass
class ArmSpec:
    """A whole arm: its links and the conventions that turn them into ``W, V, X, F``."""

    name: str
    kind: str
    links: list[LinkSpec]
    plane: str = "vertical"
    gravity: float = 9.81
    angles: str = "relative"
    zero: str = "horizontal"
    friction_model: str = "relative"
    torques: str = "joint"
    sensed: list[str] | None = None
    description: str = ""

    @property
    def n(self) -> int:
        return len(self.links)

    @property
    def joint_types(self) -> list[str]:
        return [lk.joint for lk in self.links]

    @property
    def actuated(self) -> list[int]:
        """Joints with a motor, 0-based."""
        return [i for i, lk in enumerate(self.links) if lk.actuated]


# ----------------------------------------------------------------------------- validation

def _unknown(path: str, key: str, allowed: tuple[str, ...]) -> InputError:
    near = difflib.get_close_matches(key, allowed, n=1, cutoff=0.6)
    hint = f"; did you mean {near[0]!r}?" if near else ""
    where = f"{path}.{key}" if path else key
    return InputError(where, f"unknown key{hint}", ", ".join(allowed))


def _check_keys(d: dict, path: str, allowed: tuple[str, ...]) -> None:
    for k in d:
        if k not in allowed:
            raise _unknown(path, str(k), allowed)


def _num(v: Any, path: str, unit: str, *, lo: float | None = None, lo_open: bool = False, allowed: str | None = None) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise InputError(path, f"{v!r} is not a number", allowed or f"a real number [{unit}]")
    try:
        x = float(v)
    except OverflowError:  # a 400-digit integer
        raise InputError(path, f"{_short(v)} is out of range", f"|x| <= {MAX_PHYSICAL:g} {unit}") from None
    if not math.isfinite(x):
        raise InputError(path, f"{v!r} is not finite", allowed or f"a finite real number [{unit}]")
    if abs(x) > MAX_PHYSICAL:
        raise InputError(path, f"{x:g} is out of range", f"|x| <= {MAX_PHYSICAL:g} {unit}")
    if lo is not None and (x <= lo if lo_open else x < lo):
        what = ("negative" if x < 0 else "not positive") if lo == 0 else f"below {lo:g}"
        raise InputError(path, f"{x:g} is {what}", allowed or f"{'>' if lo_open else '>='} {lo:g} {unit}")
    return x


def _short(v: Any) -> str:
    t = repr(v)
    return t if len(t) <= 24 else f"{t[:10]}...({len(t)} characters)"


def _angle(v: Any, path: str) -> float:
    """An angle in rad: a number or an expression such as ``"pi/2"``, ``"-pi"`` (:mod:`armrank.core.numbers`)."""
    if isinstance(v, str):
        v = number(v, path)
    return _num(v, path, "rad", allowed="a number in rad or an expression such as \"pi/2\"")


def _choice(v: Any, path: str, choices: tuple[str, ...]) -> str:
    if not isinstance(v, str) or v not in choices:
        near = difflib.get_close_matches(str(v), choices, n=1, cutoff=0.5) if isinstance(v, str) else []
        hint = f"; did you mean {near[0]!r}?" if near else ""
        raise InputError(path, f"{v!r} is not allowed{hint}", ", ".join(choices))
    return v


def _bool(v: Any, path: str) -> bool:
    if not isinstance(v, bool):
        raise InputError(path, f"{v!r} is not a boolean", "true, false")
    return v


def _link(d: Any, i: int, kind: str) -> LinkSpec:
    path = f"links.{i + 1}"
    if not isinstance(d, dict):
        raise InputError(path, f"a link must be a table, got {type(d).__name__}", "a [[links]] table")
    keys = PLANAR_LINK_KEYS if kind == "planar" else DH_LINK_KEYS
    _check_keys(d, path, keys)
    required = ("joint", "mass", "length") if kind == "planar" else ("joint", "mass")
    for k in required:
        if k not in d:
            raise InputError(f"{path}.{k}", "missing field", _describe(k, kind))
    joint = _choice(d["joint"], f"{path}.joint", JOINTS)
    mass = _num(d["mass"], f"{path}.mass", "kg", lo=0.0, lo_open=True)  # a massless link makes W singular
    lk = LinkSpec(joint=joint, mass=mass)
    lk.friction = _num(d.get("friction", 0.0), f"{path}.friction", "N m s/rad" if joint == "R" else "N s/m", lo=0.0)
    lk.actuated = _bool(d.get("actuated", True), f"{path}.actuated")
    if "label" in d:
        if not isinstance(d["label"], str):
            raise InputError(f"{path}.label", f"{d['label']!r} is not a string", "a string")
        lk.label = d["label"]
    if kind == "planar":
        length = _num(d["length"], f"{path}.length", "m", lo=0.0, lo_open=True)
        lk.length = length
        com = _num(d.get("com", length / 2), f"{path}.com", "m", lo=0.0)
        if com > length:
            raise InputError(f"{path}.com", f"centre of mass at {com:g} m is beyond the link (length {length:g} m)",
                             f"0 <= com <= {length:g} m, the distance from the joint along the link")
        lk.com = com
        lk.inertia = _num(d.get("inertia", mass * length**2 / 12), f"{path}.inertia", "kg m^2", lo=0.0)
        lk.offset = _angle(d.get("offset", 0.0), f"{path}.offset")
    else:
        for k in ("a", "d"):
            setattr(lk, k, _num(d.get(k, 0.0), f"{path}.{k}", "m"))
        for k in ("alpha", "theta"):
            setattr(lk, k, _angle(d.get(k, 0.0), f"{path}.{k}"))
        com = d.get("com", [0.0, 0.0, 0.0])
        if not isinstance(com, list) or len(com) != 3:
            raise InputError(f"{path}.com", f"{com!r} is not a 3-vector", "[x, y, z] in m, in link frame i")
        lk.com = [_num(c, f"{path}.com.{j + 1}", "m") for j, c in enumerate(com)]
        lk.inertia = _inertia3(d.get("inertia", [0.0, 0.0, 0.0]), f"{path}.inertia")
    return lk


def _inertia3(v: Any, path: str) -> list[list[float]]:
    allowed = "[Ixx, Iyy, Izz] (principal, >= 0) or a symmetric positive semi-definite 3x3 matrix, kg m^2 about the COM in frame i"
    if isinstance(v, list) and len(v) == 3 and all(not isinstance(x, list) for x in v):
        p = [_num(x, f"{path}.{j + 1}", "kg m^2", lo=0.0, allowed=allowed) for j, x in enumerate(v)]
        return [[p[0], 0.0, 0.0], [0.0, p[1], 0.0], [0.0, 0.0, p[2]]]
    if isinstance(v, list) and len(v) == 3 and all(isinstance(r, list) and len(r) == 3 for r in v):
        M = [[_num(x, f"{path}.{r + 1}.{c + 1}", "kg m^2", allowed=allowed) for c, x in enumerate(row)] for r, row in enumerate(v)]
        if any(abs(M[r][c] - M[c][r]) > 1e-12 * (1 + abs(M[r][c])) for r in range(3) for c in range(3)):
            raise InputError(path, "inertia matrix is not symmetric", allowed)
        m1 = M[0][0]
        m2 = M[0][0] * M[1][1] - M[0][1] ** 2
        m3 = (M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) - M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0])
              + M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]))
        diag = [M[0][0], M[1][1], M[2][2]]
        if min(diag) < 0 or m1 < 0 or m2 < -1e-12 or m3 < -1e-12:
            raise InputError(path, "inertia matrix is not positive semi-definite", allowed)
        return M
    raise InputError(path, f"{v!r} is not an inertia", allowed)


def _describe(key: str, kind: str) -> str:
    return {
        "joint": "R (rotational) or P (prismatic)",
        "mass": "mass in kg, > 0",
        "length": "link length in m, > 0",
        "kind": ", ".join(KINDS),
        "links": "an array of [[links]] tables, at least one",
    }.get(key, key)


def spec_from_dict(d: dict, name: str | None = None) -> ArmSpec:
    """Validate a plain dict (as read from TOML) into an :class:`ArmSpec`; raise :class:`InputError`."""
    if not isinstance(d, dict):
        raise InputError("spec", f"expected a table, got {type(d).__name__}")
    _check_keys(d, "", TOP_KEYS)
    for k in ("kind", "links"):
        if k not in d:
            raise InputError(k, "missing field", _describe(k, ""))
    kind = _choice(d["kind"], "kind", KINDS)
    links = d["links"]
    if not isinstance(links, list) or not links:
        raise InputError("links", "needs at least one link", _describe("links", kind))
    if len(links) > 30:
        raise InputError("links", f"{len(links)} links is too many", "1..30 links")
    nm = d.get("name", name or "arm")
    if not isinstance(nm, str) or not nm:
        raise InputError("name", f"{nm!r} is not a name", "a non-empty string")
    spec = ArmSpec(name=nm, kind=kind, links=[_link(lk, i, kind) for i, lk in enumerate(links)])
    desc = d.get("description", "")
    if not isinstance(desc, str):
        raise InputError("description", f"{desc!r} is not a string", "a string")
    spec.description = desc
    spec.gravity = _num(d.get("gravity", 9.81), "gravity", "m/s^2", lo=0.0)
    spec.friction_model = _choice(d.get("friction_model", "relative"), "friction_model", FRICTION_MODELS)
    if kind == "planar":
        spec.plane = _choice(d.get("plane", "vertical"), "plane", PLANES)
        spec.angles = _choice(d.get("angles", "relative"), "angles", ANGLES)
        spec.zero = _choice(d.get("zero", "horizontal"), "zero", ZEROS)
        spec.torques = _choice(d.get("torques", "joint"), "torques", TORQUES)
    else:
        for k, default, why in (("plane", "vertical", "gravity acts along -z0 of the base frame"),
                                ("angles", "relative", "DH joint variables are relative"),
                                ("zero", "horizontal", "the DH theta offsets set the zero"),
                                ("torques", "joint", "DH joint variables are relative, so link and joint torques coincide")):
            if k in d and d[k] != default:
                raise InputError(k, f"{d[k]!r} does not apply to a DH arm ({why})", f"omit it, or {default!r}")
        if spec.friction_model != "relative":
            raise InputError("friction_model", "absolute friction is defined for planar arms only", "relative")
    if "sensed" in d:
        s = d["sensed"]
        if not isinstance(s, list) or not all(isinstance(x, str) for x in s):
            raise InputError("sensed", f"{s!r} is not a list of outputs", f"a list of q1..q{spec.n}, dq1..dq{spec.n}, ee")
        spec.sensed = parse_sensed(s, spec.n) if s else []
    return spec


# ----------------------------------------------------------------------------- files

def load_spec(path: str) -> ArmSpec:
    """Read and validate a TOML spec file (errors name the file, the field and, for syntax, line and column)."""
    import tomllib

    from armrank.core.readcap import SPEC_MAX_BYTES, check_toml_keys, read_capped_text

    base = file_name(path)
    if os.path.isdir(path):
        raise InputError("target", f"{path!r} is a directory, not a spec file")
    text = read_capped_text(path, base, SPEC_MAX_BYTES, "spec file")
    check_toml_keys(text, base)  # before tomllib, which is quadratic in a dotted key's parts
    try:
        d = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise InputError(base, f"TOML syntax error: {e}", "TOML, see docs/spec.md") from None
    except RecursionError:
        raise InputError(base, "TOML nested too deeply", "TOML, see docs/spec.md") from None
    try:
        return spec_from_dict(d, name=os.path.splitext(base)[0])
    except InputError as e:
        raise e.renamed(f"{base}: {e.field}") from None


def spec_to_dict(spec: ArmSpec) -> dict:
    """The spec as a plain dict that :func:`spec_from_dict` reads back to an equal spec."""
    d: dict[str, Any] = {"name": spec.name, "kind": spec.kind}
    if spec.description:
        d["description"] = spec.description
    d["gravity"] = spec.gravity
    d["friction_model"] = spec.friction_model
    if spec.kind == "planar":
        d.update(plane=spec.plane, angles=spec.angles, zero=spec.zero)
        if spec.torques != "joint":
            d["torques"] = spec.torques
    if spec.sensed is not None:
        d["sensed"] = list(spec.sensed)
    keys = PLANAR_LINK_KEYS if spec.kind == "planar" else DH_LINK_KEYS
    links = []
    for lk in spec.links:
        ld = {k: v for k, v in asdict(lk).items() if k in keys and v is not None}
        links.append(ld)
    d["links"] = links
    return d


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(float(v))
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(v)


def spec_to_toml(spec: ArmSpec) -> str:
    """TOML text of the spec; ``spec_from_dict(tomllib.loads(spec_to_toml(s))) == s``."""
    d = spec_to_dict(spec)
    out = []
    for k, v in d.items():
        if k != "links":
            out.append(f"{k} = {_toml_value(v)}")
    for lk in d["links"]:
        out.append("")
        out.append("[[links]]")
        for k, v in lk.items():
            out.append(f"{k} = {_toml_value(v)}")
    return "\n".join(out) + "\n"


# ----------------------------------------------------------------------------- one field

def field_path(path: str) -> tuple[int | None, str]:
    """``(link, key)`` of a field path: ``links.K.key`` (K 1-based) gives ``(K, key)``, a top-level key ``(None, key)``."""
    parts = path.split(".")
    if parts[0] == "links" and len(parts) == 3 and parts[1].isdigit() and int(parts[1]) >= 1:
        return int(parts[1]), parts[2]
    if len(parts) == 1 and parts[0] and parts[0] != "links":
        return None, parts[0]
    raise InputError(path, "not a field path", "a top-level key such as gravity, or links.K.<field> with K the 1-based link number")


def set_field(d: dict, path: str, value: Any) -> dict:
    """A copy of the spec dict ``d`` with ``value`` at ``path`` (:func:`field_path`)."""
    link, key = field_path(path)
    out = copy.deepcopy(d)
    if link is None:
        out[key] = value
        return out
    links = out.get("links")
    if not isinstance(links, list) or not 1 <= link <= len(links):
        raise InputError(path, f"link {link} does not exist", f"1..{len(links) if isinstance(links, list) else 0}")
    links[link - 1][key] = value
    return out


def check_field(d: dict, path: str, value: Any) -> ArmSpec | None:
    """Validate the spec dict ``d`` with ``value`` at ``path`` by :func:`spec_from_dict`; raise its
    :class:`InputError` when the error is about this field (or one of its components).  Returns the spec,
    or ``None`` when only another field is wrong: a value is judged on its own, not on its neighbours'."""
    try:
        return spec_from_dict(set_field(d, path, value))
    except InputError as e:
        if e.field == path or e.field.startswith(path + "."):
            raise
        return None


# ----------------------------------------------------------------------------- --set

LINK_PARAM = {"m": "mass", "l": "length", "lc": "com", "I": "inertia", "b": "friction"}


def apply_sets(spec: ArmSpec, sets: dict[str, str] | None) -> ArmSpec:
    """Override spec fields: ``links.2.friction=0.1`` (1-based link), ``gravity=0``, ``plane=horizontal``.

    A value is read as a TOML value (``true``, ``[0, 0, 0.1]``, ``0.5``), or taken as a bare
    string when it is not one (``plane=horizontal``).  Parameter names of the derived model
    are accepted too: ``m2`` = ``links.2.mass``, ``l2``, ``lc2`` (com), ``I2``, ``b2`` (friction), ``g``.
    The result is validated as a whole, so errors name the path.
    """
    if not sets:
        return spec
    d = spec_to_dict(spec)
    d = copy.deepcopy(d)
    for raw_path, text in sets.items():
        path = _alias(raw_path.strip(), spec)
        field_name = f"set {raw_path}"
        value = _parse_value(text, field_name)
        parts = path.split(".")
        if parts[0] == "links":
            if len(parts) not in (3, 4) or not parts[1].isdigit():
                raise InputError(field_name, "a link field is links.K.field with K the 1-based link number",
                                 f"links.1..{spec.n}.<{'|'.join(PLANAR_LINK_KEYS if spec.kind == 'planar' else DH_LINK_KEYS)}>")
            k = int(parts[1])
            if not 1 <= k <= spec.n:
                raise InputError(field_name, f"link {k} does not exist", f"1..{spec.n}")
            keys = PLANAR_LINK_KEYS if spec.kind == "planar" else DH_LINK_KEYS
            if parts[2] not in keys:
                raise _unknown(f"set links.{k}", parts[2], keys)
            target = d["links"][k - 1]
            if len(parts) == 4:  # one component of a vector field, links.1.com.3
                vec = target.get(parts[2])
                if not isinstance(vec, list) or not parts[3].isdigit() or not 1 <= int(parts[3]) <= len(vec):
                    raise InputError(field_name, f"{parts[2]} has no component {parts[3]}", "1..3")
                vec = list(vec)
                vec[int(parts[3]) - 1] = value
                value, parts = vec, parts[:3]
            if parts[2] == "length" and spec.kind == "planar" and "com" in target and "com" not in _set_keys(sets, k, spec):
                # keep the centre of mass at the same fraction of the link when only the length changes
                old = target["length"]
                if isinstance(value, (int, float)) and not isinstance(value, bool) and old:
                    target["com"] = target["com"] * float(value) / old
            target[parts[2]] = value
        else:
            if len(parts) != 1 or parts[0] not in TOP_KEYS or parts[0] == "links":
                allowed = tuple(k for k in TOP_KEYS if k != "links")
                near = difflib.get_close_matches(parts[0], allowed, n=1, cutoff=0.6)
                hint = f"; did you mean {near[0]!r}?" if near else ""
                raise InputError(field_name, f"unknown spec field{hint}",
                                 ", ".join(allowed) + ", links.K.<field>, or a parameter such as m2, l2, lc2, I2, b2, g")
            d[parts[0]] = value
    try:
        return spec_from_dict(d)
    except InputError as e:
        raise e.renamed(f"set {e.field}") from None


def _set_keys(sets: dict[str, str], k: int, spec: ArmSpec) -> set[str]:
    out = set()
    for p in sets:
        parts = _alias(p.strip(), spec).split(".")
        if parts[0] == "links" and len(parts) >= 3 and parts[1] == str(k):
            out.add(parts[2])
    return out


def param_field(name: str, kind: str = "planar") -> str | None:
    """The spec field a derived model's parameter stands for: ``m2`` -> ``links.2.mass``, ``lc2`` ->
    ``links.2.com``, ``g`` -> ``gravity`` (``l``, ``lc``, ``I`` of planar chains only); None for a name
    that is no spec field."""
    import re

    if name == "g":
        return "gravity"
    m = re.fullmatch(r"(lc|m|l|I|b)(\d+)", name)
    if m and (kind == "planar" or m.group(1) in ("m", "b")):
        return f"links.{m.group(2)}.{LINK_PARAM[m.group(1)]}"
    return None


def _alias(path: str, spec: ArmSpec) -> str:
    return param_field(path, spec.kind) or path


def _parse_value(text: str, field_name: str) -> Any:
    """A ``--set`` value: a number or number expression (``0.5``, ``pi/2``), else a TOML value
    (``true``, ``[0, 0, 0.1]``), else the bare string (``horizontal``)."""
    import tomllib

    if looks_like_number(text):
        return number(text, field_name)
    from armrank.core.readcap import check_toml_keys

    check_toml_keys(text, field_name)
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text.strip()


__all__ = ["ArmSpec", "LinkSpec", "spec_from_dict", "load_spec", "spec_to_toml", "spec_to_dict", "apply_sets", "field",
           "field_path", "set_field", "check_field"]
