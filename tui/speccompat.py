"""The arm editor's view of a spec: a plain dict in the spec schema (core/spec.py, issue 3).

The editor edits a dict; this module checks one field as it is typed (``check_field``), the
whole dict before analysis (``check_spec``), reads and writes TOML, and turns the dict into a
model.  When ``armrank.core.spec`` is present its validator and derivation are used; the local
checks below only mirror the schema so the editor works without it.
"""

from __future__ import annotations

import copy
import json
import math
import tomllib

from armrank.core.errors import InputError

CHOICES = {
    "kind": ("planar", "dh"),
    "plane": ("vertical", "horizontal"),
    "angles": ("relative", "absolute"),
    "zero": ("horizontal", "down", "up"),
}
LINK_FIELDS = ("mass", "length", "com", "inertia", "friction")
UNITS = {"mass": "kg", "length": "m", "com": "m", "inertia": "kg m^2", "friction": "N m s/rad"}
ALLOWED = {"mass": "> 0", "length": "> 0", "com": "0 .. length", "inertia": ">= 0", "friction": ">= 0",
           "gravity": ">= 0", "name": "a non-empty name"}
DEFAULT_LINK = {"joint": "R", "mass": 1.0, "length": 0.5, "com": 0.25, "inertia": 0.02, "friction": 0.0, "actuated": True}


def default_spec(n: int = 1) -> dict:
    return {"name": "my-arm", "kind": "planar", "plane": "vertical", "gravity": 9.81, "angles": "relative",
            "zero": "horizontal", "sensed": [f"q{i + 1}" for i in range(n)],
            "links": [dict(DEFAULT_LINK) for _ in range(n)]}


def outputs(spec: dict) -> list[str]:
    n = len(spec.get("links", []))
    return [f"q{i + 1}" for i in range(n)] + [f"dq{i + 1}" for i in range(n)] + ["ee"]


def _number(path: str, text, allowed: str) -> float:
    try:
        v = float(text)
    except (TypeError, ValueError):
        raise InputError(path, f"{str(text).strip()!r} is not a number", allowed) from None
    if not math.isfinite(v):
        raise InputError(path, f"{str(text).strip()!r} is not finite", allowed)
    return v


def check_field(spec: dict, path: str, text) -> object:
    """The value of one field typed as ``text``; raises ``InputError(path, message, allowed)``.

    ``path`` is ``name``, ``gravity`` or ``links[i].<field>`` (0-based i, as in the TOML array).
    """
    if path == "name":
        s = str(text).strip()
        if not s:
            raise InputError(path, "is empty", ALLOWED["name"])
        return s
    if path == "gravity":
        v = _number(path, text, ALLOWED["gravity"])
        if v < 0:
            raise InputError(path, f"{v:g} is negative", ALLOWED["gravity"])
        return v
    if path.startswith("links["):
        i = int(path[6:path.index("]")])
        field = path.split(".", 1)[1]
        link = spec["links"][i]
        allowed = f"{ALLOWED[field]} [{UNITS[field]}]"
        if field == "com":
            allowed = f"0 .. {link.get('length', 0):g} (the link's length) [m]"
        v = _number(path, text, allowed)
        if field in ("mass", "length") and v <= 0:
            raise InputError(path, f"{v:g} must be positive", allowed)
        if field in ("inertia", "friction") and v < 0:
            raise InputError(path, f"{v:g} is negative", allowed)
        if field == "com" and not 0 <= v <= float(link.get("length", 0)):
            raise InputError(path, f"{v:g} is not within the link", allowed)
        return v
    raise InputError(path, "is not a field of the spec", "name, gravity, links[i].<mass|length|com|inertia|friction>")


def check_spec(spec: dict) -> None:
    """Check the whole spec (the shared validator when present); raises the first ``InputError``."""
    if spec.get("kind") != "planar":
        raise InputError("kind", f"{spec.get('kind')!r} arms cannot be built here: the editor's link fields (length, com) "
                         "are those of planar chains; write a DH arm as a TOML file and run `armrank analyze FILE`", "planar")
    shared = _shared()
    if shared is not None:
        shared.spec_from_dict(copy.deepcopy(spec))
        return
    if not spec.get("links"):
        raise InputError("links", "the arm has no link", "at least one link")
    for key, allowed in CHOICES.items():
        if spec.get(key) not in allowed:
            raise InputError(key, f"{spec.get(key)!r} is not allowed", " | ".join(allowed))
    check_field(spec, "name", spec.get("name", ""))
    check_field(spec, "gravity", spec.get("gravity", ""))
    for i, link in enumerate(spec["links"]):
        if link.get("joint") not in ("R", "P"):
            raise InputError(f"links[{i}].joint", f"{link.get('joint')!r} is not a joint type", "R | P")
        for f in LINK_FIELDS:
            check_field(spec, f"links[{i}].{f}", link.get(f))
    outs = outputs(spec)
    for s in spec.get("sensed", []):
        if s not in outs:
            raise InputError("sensed", f"{s!r} is not an output of this arm", ", ".join(outs))


def _shared():
    try:
        from armrank.core import spec as shared
    except ImportError:
        return None
    return shared if hasattr(shared, "spec_from_dict") else None


def model_from_dict(spec: dict):
    """Derive the model of a spec dict (needs ``armrank.core.spec``)."""
    shared = _shared()
    if shared is None:
        raise InputError("spec", "deriving an arm from a spec is not available in this build (armrank.core.spec is missing)",
                         "a preset")
    return shared.model_from_spec(shared.spec_from_dict(copy.deepcopy(spec)))


def to_toml(spec: dict) -> str:
    """TOML text of a spec (the shared writer when present)."""
    shared = _shared()
    if shared is not None and hasattr(shared, "spec_to_toml"):
        return shared.spec_to_toml(shared.spec_from_dict(copy.deepcopy(spec)))

    def val(v) -> str:
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, (int, float)):
            return repr(float(v))
        if isinstance(v, list):
            return "[" + ", ".join(val(x) for x in v) + "]"
        return json.dumps(str(v))

    lines = [f"{k} = {val(v)}" for k, v in spec.items() if k != "links"]
    for link in spec.get("links", []):
        lines += ["", "[[links]]"] + [f"{k} = {val(v)}" for k, v in link.items()]
    return "\n".join(lines) + "\n"


def from_toml(path: str) -> dict:
    """Read a spec file into the editor's dict; raises ``InputError`` naming the problem.

    The file is validated as written (errors name its fields), then must be a planar arm: the
    editor's link fields are those of planar links.
    """
    import os

    shared = _shared()
    if shared is not None and hasattr(shared, "load_spec"):
        if os.path.isdir(path):
            raise InputError("path", f"{path!r} is a directory")
        try:
            arm = shared.load_spec(path)
        except InputError as e:
            if e.field == "TARGET":  # the loader's own name for the file (command line)
                raise InputError("path", f"{path!r} not found") from None
            raise
        d = shared.spec_to_dict(arm)
    else:
        try:
            with open(path, "rb") as f:
                d = tomllib.load(f)
        except FileNotFoundError:
            raise InputError("path", f"{path!r} not found") from None
        except IsADirectoryError:
            raise InputError("path", f"{path!r} is a directory") from None
        except tomllib.TOMLDecodeError as e:
            raise InputError("path", f"{path!r} is not valid TOML: {e}") from None
        except UnicodeDecodeError:
            raise InputError("path", f"{path!r} is not a UTF-8 text file") from None
        except OSError as e:
            raise InputError("path", f"cannot read {path!r}: {e.strerror}") from None
    if d.get("kind", "planar") != "planar":
        raise InputError(f"{os.path.basename(path)}: kind", f"{d.get('kind')!r} arms cannot be edited here: the editor "
                         "builds planar chains; analyse the file with `armrank analyze FILE`", "planar")
    spec = default_spec(0)
    spec.update(d)
    spec["links"] = [{**DEFAULT_LINK, **link} for link in d.get("links", [])]
    if d.get("sensed") is None:
        spec["sensed"] = [f"q{i + 1}" for i in range(len(spec["links"]))]
    check_spec(spec)
    return spec
