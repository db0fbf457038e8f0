"""What the terminal UI asks of the core, without any widget: build, re-parametrise, analyse.

Everything here runs in a worker thread; ``progress(step, total, text)`` reports the stage.
The symbolic model is derived once per arm; a numeric parameter edit goes through
:func:`reparam`, which shares the compiled kernels (no re-derivation, no re-compilation).
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field
from typing import Any, Callable

Progress = Callable[[int, int, str], None]


def _noop(step: int, total: int, text: str) -> None:
    pass


@dataclass
class Request:
    """An arm to analyse: a preset (``preset`` and ``n``) or a spec dict (``spec``)."""

    preset: str | None = None
    n: int | None = None
    spec: dict | None = None
    at: str = "origin"
    actuated: list[int] | None = None  # 0-based; None: all
    sensed: list[str] | None = None  # None: all joint positions
    values: dict[str, float] = field(default_factory=dict)  # parameter overrides

    @property
    def label(self) -> str:
        if self.preset:
            return self.preset + (f" (n={self.n})" if self.n else "")
        return str((self.spec or {}).get("name") or "arm")


@dataclass
class Outcome:
    analysis: Any
    model: Any  # the base model (before parameter overrides), kept for re-analysis
    derive_s: float
    analyse_s: float
    derived: bool  # whether this run derived (or compiled) the model


_MODELS: dict[str, Any] = {}  # geometry key -> derived model (motors and sensors do not change W, V, X)
_MODELS_MAX = 8


def geometry_key(spec: dict) -> str:
    import json

    d = {k: v for k, v in spec.items() if k != "sensed"}
    d["links"] = [{k: v for k, v in link.items() if k != "actuated"} for link in spec.get("links", [])]
    return json.dumps(d, sort_keys=True, default=str)


def cached_model(req: Request):
    """A model already derived for this geometry, or None."""
    return _MODELS.get(geometry_key(req.spec)) if req.spec is not None else None


def build_model(req: Request):
    """The symbolic model for a request (derivation happens here)."""
    if req.preset:
        from armrank.core.presets import build_preset

        return build_preset(req.preset, req.n)
    from .speccompat import model_from_dict

    key = geometry_key(req.spec or {})
    if key not in _MODELS:
        if len(_MODELS) >= _MODELS_MAX:
            _MODELS.pop(next(iter(_MODELS)))
        _MODELS[key] = model_from_dict(req.spec or {})
    return _MODELS[key]


def reparam(model, values: dict[str, float]):
    """``model`` with some parameter values replaced, sharing its compiled kernels."""
    if not values:
        return model
    try:
        return model.with_params(values)
    except TypeError:  # older core: with_params copies the cached kernels into __init__
        known = {s.name for s in model.params}
        unknown = set(values) - known
        if unknown:
            raise KeyError(f"unknown parameter(s) {sorted(unknown)}") from None
        new = {s: float(values.get(s.name, v)) for s, v in model.params.items()}
        clone = dataclasses.replace(model, params=new)
        clone.__dict__["kernels"] = model.kernels
        return clone


def check_param(name: str, text: str, values: dict[str, float] | None = None) -> float:
    """A parameter value typed by the user; raises ``InputError`` naming the parameter.

    The ranges are the spec's (core/spec.py): friction ``b_i``, inertia ``I_i`` / ``J_i`` and the
    centre of mass ``lc_i`` may be 0 (``lc_i`` at most the link length ``l_i`` from ``values``);
    gravity ``g`` any finite number; every other parameter (masses, lengths) must be positive.
    """
    import math
    import re

    from armrank.core.errors import InputError

    try:
        v = float(text)
    except ValueError:
        raise InputError(name, f"{text.strip()!r} is not a number", "a finite real number") from None
    if not math.isfinite(v):
        raise InputError(name, f"{text.strip()!r} is not finite", "a finite real number")
    if name == "g":
        return v
    if re.fullmatch(r"(b|I|J|lc)\d*", name):
        if v < 0:
            raise InputError(name, f"{v:g} is negative", ">= 0")
        lk = re.fullmatch(r"lc(\d+)", name)
        if lk and values and f"l{lk.group(1)}" in values and v > values[f"l{lk.group(1)}"]:
            length = values[f"l{lk.group(1)}"]
            raise InputError(name, f"centre of mass at {v:g} m is beyond the link (length {length:g} m)", f"0 <= {name} <= {length:g}")
        return v
    if v <= 0:
        raise InputError(name, f"{v:g} must be positive", "> 0")
    return v


def run(req: Request, model=None, progress: Progress = _noop, cancelled: Callable[[], bool] = lambda: False) -> Outcome | None:
    """Build (unless ``model`` is given), then analyse.  Returns None when cancelled between stages."""
    from armrank.core.analysis import analyze
    from armrank.core.oppoint import IO, parse_at

    total = 4
    t0 = time.perf_counter()
    derived = model is None
    if model is None:
        progress(0, total, f"deriving the model of {req.label}")
        model = build_model(req)
    if cancelled():
        return None
    progress(1, total, "compiling the numeric kernels" if "kernels" not in model.__dict__ else "kernels ready")
    derived = derived or "kernels" not in model.__dict__
    model.kernels  # noqa: B018 - compile once, outside the analysis timing
    t1 = time.perf_counter()
    if cancelled():
        return None
    m = reparam(model, req.values)
    progress(2, total, f"operating point {req.at}")
    io = IO(sorted(req.actuated) if req.actuated is not None else list(range(m.n)),
            list(req.sensed) if req.sensed is not None else [f"q{i + 1}" for i in range(m.n)])
    point = parse_at(req.at or "origin", m, io)
    if cancelled():
        return None
    progress(3, total, "running the techniques and the reference")
    a = analyze(m, point, io)
    t2 = time.perf_counter()
    progress(4, total, "done")
    return Outcome(a, model, t1 - t0, t2 - t1, derived)


@dataclass
class Equilibria:
    points: list[tuple[str, str]]  # (label, at-text)
    message: str


def equilibria(model, actuated: list[int], sensed: list[str]) -> Equilibria:
    """The enumerated equilibria as ``(label, "equilibrium:K")``; a message when there are none."""
    from armrank.core.oppoint import IO

    try:
        from armrank.core.equilibria import find_equilibria
    except ImportError:
        return Equilibria([], "equilibrium enumeration is not available in this build")
    eqs = find_equilibria(model, IO(list(actuated), list(sensed)))
    pts = [(f"{p.label}  q = [{', '.join(f'{v:.4g}' for v in p.q)}]", f"equilibrium:{k}") for k, p in enumerate(eqs.points)]
    return Equilibria(pts, getattr(eqs, "message", "") or ("" if pts else "no isolated equilibria"))


def export(analyses: list, path: str) -> str:
    """Write a report through the report engine; returns the path written."""
    import os

    from armrank.core.errors import InputError
    from armrank.reports.render import FORMATS, render_report

    path = os.path.expanduser(path.strip())
    if not path:
        raise InputError("path", "no file name given", "a path ending in " + ", ".join(FORMATS))
    suffix = os.path.splitext(path)[1].lower()
    if suffix not in FORMATS:
        raise InputError("path", f"unknown report format {suffix or '(no suffix)'!r}", ", ".join(FORMATS))
    try:
        out = render_report(analyses, path)
    except ValueError as e:
        if isinstance(e, InputError):
            raise
        raise InputError("path", f"unknown report format {suffix!r}", ", ".join(FORMATS)) from None
    return os.path.abspath(str(out))


def report_formats() -> tuple[str, ...]:
    from armrank.reports.render import FORMATS

    return tuple(FORMATS)
