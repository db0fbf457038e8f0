"""The editor's arm, typed: a frozen :class:`EditorArm` of :class:`LinkRow` rows, read from and written to
the spec schema of :mod:`armrank.core.arms.spec` (its dict and its field paths, ``links.K.mass`` with K 1-based).

An edit makes a new arm (``set``, ``with_link``, ``with_links``), so the editor's reactive ``arm`` changes as
a whole and "unsaved" is an equality.  Keys the editor has no field for (a file's ``description``,
``friction_model``, a link's ``offset`` or ``label``) ride along in ``extra`` and are written back as read.
"""

from __future__ import annotations

import copy
import dataclasses
from dataclasses import dataclass
from typing import Any

from armrank.core.arms.spec import ArmSpec, field_path, load_spec, spec_from_dict, spec_to_dict
from armrank.core.errors import InputError

LINK_FIELDS = ("mass", "length", "com", "inertia", "friction")
DERIVED = ("com", "inertia")  # follow mass and length until the user types them


def derived(mass: float, length: float) -> dict[str, float]:
    """What a spec file gives a link without ``com`` or ``inertia``: the uniform rod, com = l/2 and
    inertia about the centre of mass = m l^2 / 12."""
    return {"com": length / 2, "inertia": mass * length**2 / 12}


def stated(d: dict[str, Any]) -> list[set[str]]:
    """Per link of a spec dict as written, the derived fields it states: those keep the file's values, the
    others follow the link's mass and length as the spec computes them (a file without ``inertia`` means
    the uniform rod's, so its mass typed again moves the inertia)."""
    links = d.get("links", [])
    return [{f for f in DERIVED if isinstance(lk, dict) and f in lk} for lk in (links if isinstance(links, list) else [])]


def stated_in(path: str) -> list[set[str]]:
    """:func:`stated` of a spec file (one :func:`load_editable` has read)."""
    import tomllib

    with open(path, "rb") as f:
        return stated(tomllib.load(f))


@dataclass(frozen=True)
class LinkRow:
    """One row of the links table: the joint, the link's numbers and its motor."""

    joint: str = "R"
    mass: float = 1.0
    length: float = 0.5
    com: float = 0.25
    inertia: float = 1.0 * 0.5**2 / 12
    friction: float = 0.0
    actuated: bool = True
    extra: tuple[tuple[str, Any], ...] = ()

    def value(self, key: str) -> float:
        """A number field (``mass`` .. ``friction``) by its spec key."""
        if key not in LINK_FIELDS:
            raise KeyError(key)
        return float(getattr(self, key))

    def to_dict(self) -> dict[str, Any]:
        d = {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name != "extra"}
        return {**d, **dict(self.extra)}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> LinkRow:
        """A link of a spec dict; a missing ``com`` or ``inertia`` is the uniform rod's."""
        names = {f.name for f in dataclasses.fields(cls)} - {"extra"}
        given = {k: v for k, v in d.items() if k in names}
        base = cls()
        mass, length = given.get("mass", base.mass), given.get("length", base.length)
        rod = derived(float(mass), float(length))
        return cls(**{**rod, **given}, extra=tuple((k, v) for k, v in d.items() if k not in names))


@dataclass(frozen=True)
class EditorArm:
    """A planar arm as the editor holds it (``kind`` may read ``dh`` while chosen: analysing refuses it)."""

    name: str = "my-arm"
    kind: str = "planar"
    plane: str = "vertical"
    gravity: float = 9.81
    angles: str = "relative"
    zero: str = "horizontal"
    sensed: tuple[str, ...] = ()
    links: tuple[LinkRow, ...] = ()
    extra: tuple[tuple[str, Any], ...] = ()

    @classmethod
    def new(cls, n: int = 1) -> EditorArm:
        """``n`` default links, every joint position sensed: the editor's starting point."""
        return cls(sensed=tuple(f"q{i + 1}" for i in range(n)), links=tuple(LinkRow() for _ in range(n)))

    @property
    def outputs(self) -> list[str]:
        """What can be sensed on the arm: joint positions, joint velocities, the end effector."""
        n = len(self.links)
        return [f"q{i + 1}" for i in range(n)] + [f"dq{i + 1}" for i in range(n)] + ["ee"]

    @property
    def actuated(self) -> list[int]:
        """Joints with a motor, 0-based."""
        return [i for i, lk in enumerate(self.links) if lk.actuated]

    def to_dict(self) -> dict[str, Any]:
        """The spec dict (:func:`~armrank.core.arms.spec.spec_from_dict` reads it)."""
        d: dict[str, Any] = {"name": self.name, "kind": self.kind, "plane": self.plane, "gravity": self.gravity,
                             "angles": self.angles, "zero": self.zero, "sensed": list(self.sensed)}
        d.update(dict(self.extra))
        d["links"] = [lk.to_dict() for lk in self.links]
        return d

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> EditorArm:
        """A spec dict's arm; a missing ``sensed`` is every joint position, missing keys the defaults."""
        names = {f.name for f in dataclasses.fields(cls)} - {"extra", "links", "sensed"}
        links = tuple(LinkRow.from_dict(lk) for lk in d.get("links", []))
        sensed = d.get("sensed")
        return cls(**{k: v for k, v in d.items() if k in names}, links=links,
                   sensed=tuple(f"q{i + 1}" for i in range(len(links))) if sensed is None else tuple(sensed),
                   extra=tuple((k, v) for k, v in d.items() if k not in names | {"links", "sensed"}))

    def get(self, path: str) -> Any:
        """The value at a spec path (``gravity``, ``links.2.mass``)."""
        link, key = field_path(path)
        return getattr(self, key) if link is None else getattr(self.links[link - 1], key)

    def set(self, path: str, value: Any) -> EditorArm:
        """The arm with ``value`` at a spec path."""
        link, key = field_path(path)
        return dataclasses.replace(self, **{key: value}) if link is None else self.with_link(link - 1, **{key: value})

    def with_link(self, i: int, **changes: Any) -> EditorArm:
        """The arm with row ``i`` (0-based) changed."""
        links = list(self.links)
        links[i] = dataclasses.replace(links[i], **changes)
        return dataclasses.replace(self, links=tuple(links))

    def with_links(self, links: list[LinkRow] | tuple[LinkRow, ...]) -> EditorArm:
        """The arm with these rows; outputs that no longer exist are no longer sensed."""
        arm = dataclasses.replace(self, links=tuple(links))
        return dataclasses.replace(arm, sensed=tuple(o for o in self.sensed if o in arm.outputs))


def default_spec(n: int = 1) -> dict[str, Any]:
    """A planar arm of ``n`` default links, every joint position sensed, as a spec dict."""
    return EditorArm.new(n).to_dict()


def check_planar(spec: dict[str, Any] | EditorArm) -> ArmSpec:
    """The validated spec of a planar arm; a DH arm is refused with the way to run it (the editor's link
    fields, length and com, are those of planar chains)."""
    d = copy.deepcopy(spec.to_dict() if isinstance(spec, EditorArm) else spec)
    if d.get("kind") != "planar":
        raise InputError("kind", f"{d.get('kind')!r} arms cannot be built here: the editor's link fields (length, com) "
                         "are those of planar chains; write a DH arm as a TOML file and run `armrank analyze FILE`", "planar")
    return spec_from_dict(d)


def load_editable(path: str) -> EditorArm:
    """A spec file as the editor's arm: validated as written (errors name its fields), then a planar arm."""
    import os

    if os.path.isdir(path):
        raise InputError("path", f"{path!r} is a directory")
    if not os.path.exists(path):
        raise InputError("path", f"{path!r} not found")
    d = spec_to_dict(load_spec(path))
    if d.get("kind", "planar") != "planar":
        raise InputError(f"{os.path.basename(path)}: kind", f"{d.get('kind')!r} arms cannot be edited here: the editor "
                         "builds planar chains; analyse the file with `armrank analyze FILE`", "planar")
    arm = EditorArm.from_dict(d)
    check_planar(arm)
    return arm
