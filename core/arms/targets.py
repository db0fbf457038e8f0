"""Resolve a TARGET (preset name or spec file) and the shared options into an analysis."""

from __future__ import annotations

import os

from armrank.core.arms.robot_files import is_mjcf
from armrank.core.arms.robot_files import is_robot_file as is_robot_file  # where the front ends ask it
from armrank.core.errors import InputError
from armrank.core.model.protocol import ArmDynamics
from armrank.core.numbers import MAX_PHYSICAL, number


def parse_float(field: str, text: str) -> float:
    """A finite real number typed by the user (:mod:`armrank.core.numbers`); ``InputError`` naming ``field`` otherwise."""
    return number(text, field)


def resolve(target: str, n: int | None = None, sets: dict[str, str] | None = None,
            base: str | None = None, tip: str | None = None, engine: str | None = "auto"):
    """``(model, default_actuated, default_sensed)`` for a preset name, a TOML spec path or a URDF file.

    ``engine`` (``auto | symbolic | numeric``, :mod:`armrank.core.arms.engine`) chooses who builds a spec or derived
    preset: auto takes the numeric chain for planar chains of more than ``AUTO_NUMERIC_ABOVE``
    links.  The paper's verbatim presets are symbolic only, URDF files numeric only; the model's
    ``engine`` and ``engine_reason`` say which engine built it and why.

    A path ending in ``.urdf`` gives the numeric chain ``base -> tip`` of that file (core/urdf.py), its default
    motors the joints its ``<transmission>`` elements drive (every joint when it has none); one ending in ``.xml``
    or ``.mjcf`` the chain of a MuJoCo model (core/arms/mjcf.py, bodies as links), its motors its ``<actuator>``s.

    Spec files and derived presets go through :func:`spec.apply_sets` (``--set links.2.friction=0.1``,
    ``plane=horizontal``, or a parameter name such as ``m2``), then are derived; paper presets
    take ``--set`` on their parameter symbols.  The defaults (0-based joints, output names) come
    from the spec (per-link ``actuated``, top-level ``sensed``) or the preset, or are ``None`` (all joints /
    all positions).
    """
    from armrank.core.arms.engine import check_engine

    eng = check_engine(engine)
    sets = dict(sets or {})
    if target.lower().endswith(".urdf"):
        if n is not None:
            raise InputError("n", "a URDF file fixes the number of joints", "omit --n (choose the chain with --base/--tip)")
        if eng == "symbolic":
            raise InputError("engine", "a URDF file is analysed by the numeric engine only (no symbolic derivation)", "auto, numeric")
        from armrank.core.arms.urdf import read_urdf

        urdf = read_urdf(target, base=base, tip=tip)
        model = _apply_params(urdf.model, sets, target)
        model.engine_reason = "URDF: numeric chain" if eng == "auto" else "requested (--engine numeric)"
        return model, urdf.actuated, None
    if is_mjcf(target):
        if n is not None:
            raise InputError("n", "an MJCF file fixes the number of joints", "omit --n (choose the chain with --base/--tip)")
        if eng == "symbolic":
            raise InputError("engine", "an MJCF file is analysed by the numeric engine only (no symbolic derivation)", "auto, numeric")
        from armrank.core.arms.mjcf import read_mjcf

        mj = read_mjcf(target, base=base, tip=tip)
        model = _apply_params(mj.model, sets, target)
        model.engine_reason = "MJCF (MuJoCo's compiled model): numeric chain" if eng == "auto" else "requested (--engine numeric)"
        return model, mj.actuated, None
    if base is not None or tip is not None:
        raise InputError("base" if base is not None else "tip", "only a URDF or MJCF target has links or bodies to choose",
                         "a path ending in .urdf, .xml or .mjcf")
    if is_path(target):
        if not os.path.exists(target):
            raise InputError("target", f"spec file {target!r} not found")
        from armrank.core.arms.spec import load_spec

        if n is not None:
            raise InputError("n", "a spec file fixes its number of links", "omit --n, or edit [[links]] in the file")
        return resolve_spec(load_spec(target), sets, eng)
    from armrank.core.arms.presets import build_preset, check_n, get_preset

    p = get_preset(target)
    if p.spec is not None:
        nn = check_n(n, p)
        return resolve_spec(p.spec(nn) if p.takes_n else p.spec(), sets, eng)
    if eng == "numeric":
        raise InputError("engine", f"{target!r} is the paper's printed model (verbatim), built symbolically only; "
                         "a numeric chain from geometry would be a different model", "auto, symbolic")
    model = build_preset(target, n)
    model = _apply_params(model, sets, target, strict=True)
    model.engine_reason = "the paper's printed model: symbolic" + (" (requested)" if eng == "symbolic" else "")
    act = [j - 1 for j in p.default_actuated] if p.default_actuated is not None else None
    return model, act, None


def is_path(target: str) -> bool:
    """Whether TARGET names a file rather than a preset: a preset name wins over a same-named file or directory
    in the working directory unless it is written as a path (``./pendubot``, ``arms/pendubot``, ``pendubot.toml``)."""
    if target.endswith(".toml") or os.sep in target or (os.altsep and os.altsep in target):
        return True
    from armrank.core.arms.presets import all_presets

    return target not in {p.name for p in all_presets()} and os.path.exists(target)


def check_param_value(name: str, x: float, *, strict: bool, values: dict[str, float] | None = None) -> float:
    """The one rule for a parameter value set on a built model (``--set``, the TUI's parameter fields, a
    ``Request``'s params); ``InputError(name)`` otherwise.

    Every value within :data:`MAX_PHYSICAL`; gravity ``g`` any such number.  ``strict`` (the paper's printed
    models, whose equations divide by their parameters): every other parameter positive.  Otherwise masses
    and lengths positive, friction ``b``, inertias ``I``/``J`` and the centre of mass ``lc`` >= 0, ``lc_i`` at
    most ``l_i`` when ``values`` has it."""
    import re

    if abs(x) > MAX_PHYSICAL:
        raise InputError(name, f"{x:g} is out of range", f"|x| <= {MAX_PHYSICAL:g} (SI units)")
    if name == "g":
        return x
    if strict:
        if x <= 0:
            raise InputError(name, f"{x:g} must be positive", "> 0 (the paper's printed model divides by it)")
        return x
    if x < 0:
        raise InputError(name, f"{x:g} is negative", ">= 0")
    if x == 0 and not re.fullmatch(r"(b|I|J|lc)\d*", name) and name.startswith(("m", "l")):
        raise InputError(name, f"{x:g} must be positive", "> 0")
    lk = re.fullmatch(r"lc(\d+)", name)
    if lk and values and f"l{lk.group(1)}" in values and x > values[f"l{lk.group(1)}"]:
        length = values[f"l{lk.group(1)}"]
        raise InputError(name, f"centre of mass at {x:g} m is beyond the link (length {length:g} m)", f"0 <= {name} <= {length:g}")
    return x


def resolve_spec(spec, sets: dict[str, str] | None = None, engine: str | None = "auto"):
    """``(model, default_actuated, default_sensed)`` for an in-memory spec (a file's, a derived preset's, the
    editor's): ``sets`` applied by :func:`spec.apply_sets`, the model built by the chosen engine (from the
    geometry cache when it was built before), the defaults from the spec's own motors and sensors."""
    from armrank.core.arms.engine import check_engine, model_for_spec
    from armrank.core.arms.spec import apply_sets

    spec = apply_sets(spec, dict(sets or {}))
    return model_for_spec(spec, check_engine(engine)), _spec_actuated(spec), spec.sensed


def _spec_actuated(spec) -> list[int] | None:
    act = spec.actuated
    return None if len(act) == spec.n else act


def load_model(target: str, n: int | None = None, sets: dict[str, str] | None = None,
               base: str | None = None, tip: str | None = None, engine: str | None = "auto"):
    """The model for a preset name, a TOML spec path or a URDF file, with ``--set`` overrides."""
    return resolve(target, n, sets, base=base, tip=tip, engine=engine)[0]


def _apply_params(model: ArmDynamics, sets: dict[str, str], target: str, strict: bool = False) -> ArmDynamics:
    """``--set name=value`` on a model's parameters (the paper's presets, numeric chains), with a
    did-you-mean for unknown names.  ``strict`` (the paper's presets): every parameter but ``g`` must
    be positive; otherwise masses and lengths positive, the rest (friction, offsets) non-negative."""
    if not sets:
        return model
    names = set(model.param_values())
    vals = {}
    for k, v in sets.items():
        if k not in names:
            import difflib

            near = difflib.get_close_matches(k, sorted(names), n=1)
            hint = f"; did you mean {near[0]!r}?" if near else ""
            raise InputError(f"set {k}", f"unknown parameter of {target!r}{hint}", ", ".join(sorted(names)))
        x = parse_float(f"set {k}", v)
        try:
            vals[k] = check_param_value(k, x, strict=strict)
        except InputError as e:
            raise e.renamed(f"set {k}") from None
    return model.with_params(vals)
