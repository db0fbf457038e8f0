"""Resolve a TARGET (preset name or spec file) and the shared options into an analysis."""

from __future__ import annotations

import os

from .errors import InputError


def parse_sets(items: tuple[str, ...] | list[str]) -> dict[str, str]:
    out: dict[str, str] = {}
    for it in items:
        if "=" not in it:
            raise InputError("--set", f"{it!r} is not of the form path=value", "path=value, e.g. m2=0.5")
        k, v = it.split("=", 1)
        k = k.strip()
        if not k:
            raise InputError("--set", f"{it!r} has an empty path", "path=value")
        out[k] = v.strip()
    return out


def _float(field: str, text: str) -> float:
    import math

    try:
        v = float(text)
    except ValueError:
        raise InputError(field, f"{text!r} is not a number", "a finite real number") from None
    if not math.isfinite(v):
        raise InputError(field, f"{text!r} is not finite", "a finite real number")
    return v


def load_model(target: str, n: int | None = None, sets: dict[str, str] | None = None,
               base: str | None = None, tip: str | None = None):
    """The :class:`ArmModel` for a preset name or a TOML spec path, with ``--set`` overrides.

    A path ending in ``.urdf`` gives the numeric chain ``base -> tip`` of that file (core/urdf.py).
    """
    sets = dict(sets or {})
    if target.lower().endswith(".urdf"):
        if n is not None:
            raise InputError("--n", "a URDF file fixes the number of joints", "omit --n (choose the chain with --base/--tip)")
        from .urdf import load_urdf

        return _apply_params(load_urdf(target, base=base, tip=tip), sets, target)
    if base is not None or tip is not None:
        raise InputError("--base" if base is not None else "--tip", "only a URDF target has links to choose", "a path ending in .urdf")
    if target.endswith(".toml") or os.sep in target or os.path.exists(target):
        if not os.path.exists(target):
            raise InputError("TARGET", f"spec file {target!r} not found")
        try:
            from .spec import model_from_file
        except ImportError:
            raise InputError("TARGET", "spec files are not supported by this build", "a preset name (armrank presets)") from None
        return model_from_file(target, n=n, sets=sets)
    from .presets import build_preset, get_preset

    p = get_preset(target)
    if p.kind == "derived" and hasattr(p, "spec"):
        pass
    model = build_preset(target, n)
    if sets:
        names = {s.name for s in model.params}
        vals = {}
        for k, v in sets.items():
            if k not in names:
                import difflib

                near = difflib.get_close_matches(k, sorted(names), n=1)
                hint = f"; did you mean {near[0]!r}?" if near else ""
                raise InputError(f"--set {k}", f"unknown parameter of {target!r}{hint}", ", ".join(sorted(names)))
            x = _float(f"--set {k}", v)
            if k != "g" and x <= 0:
                raise InputError(f"--set {k}", f"{x:g} must be positive", "> 0")
            vals[k] = x
        model = model.with_params(vals)
    return model


def _apply_params(model, sets: dict[str, str], target: str):
    """``--set name=value`` on a model whose parameters have plain names (numeric chains)."""
    if not sets:
        return model
    names = {str(getattr(s, "name", s)) for s in model.params}
    vals = {}
    for k, v in sets.items():
        if k not in names:
            import difflib

            near = difflib.get_close_matches(k, sorted(names), n=1)
            hint = f"; did you mean {near[0]!r}?" if near else ""
            raise InputError(f"--set {k}", f"unknown parameter of {target!r}{hint}", ", ".join(sorted(names)))
        x = _float(f"--set {k}", v)
        if x < 0 or (x == 0 and k.startswith(("m", "l"))):
            raise InputError(f"--set {k}", f"{x:g} is out of range", "> 0 for masses and lengths, >= 0 otherwise")
        vals[k] = x
    return model.with_params(vals)


def build_analysis(target: str, n=None, actuated=None, sensed=None, at="origin", sets=None, base=None, tip=None):
    from .analysis import analyze, parse_actuated, parse_sensed
    from .oppoint import IO, parse_at

    model = load_model(target, n, sets, base=base, tip=tip)
    io = IO(parse_actuated(actuated, model.n), parse_sensed(sensed, model))
    point = parse_at(at or "origin", model, io)
    return analyze(model, point, io)
