"""A sweep file (``armrank.sweep/2``, or ``/1`` of earlier armranks) read back: validated field by field, then a
:class:`SweepResult`.  The two schemas have the same fields; ``/2`` may record a rank test's ``method`` as
``kalman bound`` and leave out its ``staircase`` margin where no staircase ran (:mod:`~armrank.core.sweep.escalate`).

The inverse of :meth:`~armrank.core.sweep.grid.SweepResult.as_dict` on the parsed JSON (the command line
reads the file): a hand-edited grid is refused with the field named (``InputError`` on ``target <field>``),
never reported as computed.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from typing import Any, TypeGuard

import numpy as np

from armrank.core.analysis.request import Request
from armrank.core.errors import InputError
from armrank.core.operating.point import parse_point
from armrank.core.sweep.grid import MAX_POINTS, METRICS, READ_SCHEMAS, SCHEMA, TECHNIQUE_IDS, Axis, SweepOptions, SweepPoint, SweepResult
from armrank.core.sweep.margins import TEST_PREFIXES
from armrank.core.sweep.points import GridPoints


def _bad(where: str, why: str, allowed: str | None = None) -> InputError:
    return InputError(f"target {where}", why, allowed)


def _is_int(v: Any) -> TypeGuard[int]:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_real(v: Any, finite: bool = True) -> TypeGuard[float]:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and (not finite or math.isfinite(v))


def _list_of(v: Any, ok: Callable[[Any], bool], length: int | None = None) -> TypeGuard[list]:
    return isinstance(v, list) and (length is None or len(v) == length) and all(ok(x) for x in v)


def _check_margins(t: dict, prefix: str, n: int, where: str) -> None:
    """One rank test's keys (``ctrb_full``, ``ctrb_rank`` ...) of a technique at a point, when it has them."""
    if f"{prefix}_full" not in t:
        return
    k = f"{where}.{prefix}"
    if not isinstance(t[f"{prefix}_full"], bool):
        raise _bad(f"{k}_full", "is not true/false")
    r = t.get(f"{prefix}_rank")
    if not _is_int(r) or not 0 <= r <= 2 * n:
        raise _bad(f"{k}_rank", f"{r!r} is not a rank of a {2 * n}-state system", f"0..{2 * n}")
    if not isinstance(t.get(f"{prefix}_method"), str):
        raise _bad(f"{k}_method", "is not a text")
    for m in ("sigma_min", "pbh") + tuple(x for x in ("staircase", "tau", "tau_lower") if f"{prefix}_{x}" in t):
        v = t.get(f"{prefix}_{m}")
        if not _is_real(v) or v < 0:
            raise _bad(f"{k}_{m}", f"{v!r} is not a margin", "a finite number >= 0")
    if (f"{prefix}_tau" in t) != (f"{prefix}_tau_lower" in t) or (f"{prefix}_tau" in t and t[f"{prefix}_tau_lower"] > t[f"{prefix}_tau"]):
        raise _bad(f"{k}_tau_lower", f"{t.get(f'{prefix}_tau_lower')!r} is not a lower bound of {k}_tau = {t.get(f'{prefix}_tau')!r}",
                   f"both keys, 0 <= {prefix}_tau_lower <= {prefix}_tau")


def _check_point(p: Any, i: int, shape: tuple[int, ...], n: int, techniques: set[str]) -> None:
    """One point of a sweep file: where it is (its index must be its place in the grid), q and u, its tests."""
    w = f"points[{i}]"
    if p is None:
        return
    if not isinstance(p, dict):
        raise _bad(w, f"is a {type(p).__name__}, not a grid point", "an object, or null for a point not computed")
    want = [int(k) for k in np.unravel_index(i, shape)]
    if p.get("index") != want:
        raise _bad(f"{w}.index", f"{p.get('index')!r} is not the point's place in the grid", str(want))
    for key in ("q", "u"):
        if not _list_of(p.get(key), _is_real, n):
            raise _bad(f"{w}.{key}", f"is not {n} finite numbers")
    for key in ("equilibrium", "solved_passive"):
        if not isinstance(p.get(key, False), bool):
            raise _bad(f"{w}.{key}", "is not true/false")
    lel = p.get("lel_sigma_min")
    if lel is not None and (not _is_real(lel) or lel < 0):
        raise _bad(f"{w}.lel_sigma_min", f"{lel!r} is not a singular value", "a finite number >= 0")
    techs = p.get("techniques")
    if techs is None:
        return
    if not isinstance(techs, dict):
        raise _bad(f"{w}.techniques", "is not an object of techniques")
    for tid, t in techs.items():
        if tid not in techniques:
            raise _bad(f"{w}.techniques", f"{tid!r} is not one of the file's techniques", ", ".join(sorted(techniques)))
        if not isinstance(t, dict) or not isinstance(t.get("applicable"), bool):
            raise _bad(f"{w}.techniques.{tid}", "is not a technique's result (no applicable: true/false)")
        if t["applicable"]:
            for prefix in TEST_PREFIXES:
                _check_margins(t, prefix, n, f"{w}.techniques.{tid}")
        elif not isinstance(t.get("reason"), (str, type(None))):
            raise _bad(f"{w}.techniques.{tid}.reason", "is not a text")


def check_sweep_dict(d: Any) -> None:
    """Validate a sweep file (``armrank.sweep/2`` or ``/1``) before use: a hand-edited grid is refused with the
    field named (``InputError`` on ``target <field>``), never reported as computed."""
    if not isinstance(d, dict) or d.get("schema") not in READ_SCHEMAS:
        raise InputError("target", f"not an armrank sweep (schema {d.get('schema') if isinstance(d, dict) else None!r})",
                         ", ".join(READ_SCHEMAS))
    arm = d.get("arm")
    if not isinstance(arm, dict) or not isinstance(arm.get("name"), str) or not _is_int(arm.get("n")) or not 1 <= arm["n"] <= 30:
        raise _bad("arm", "is not {name, n} with n in 1..30")
    n = arm["n"]
    techs = d.get("techniques")
    if not _list_of(techs, lambda t: t in TECHNIQUE_IDS) or not techs or len(set(techs)) != len(techs):
        raise _bad("techniques", f"{techs!r} is not a list of distinct techniques", ", ".join(TECHNIQUE_IDS))
    mets = d.get("metrics")
    if not _list_of(mets, lambda m: m in METRICS) or not mets:
        raise _bad("metrics", f"{mets!r} is not a list of metrics", ", ".join(METRICS))
    if d.get("hold") not in ("equilibria", "any"):
        raise _bad("hold", f"{d.get('hold')!r} is not a policy", "equilibria, any")
    if not isinstance(d.get("at", "origin"), str):
        raise _bad("at", "is not an operating point's text")
    act = d.get("actuated")
    if not _list_of(act, lambda j: _is_int(j) and 1 <= j <= n) or len(set(act)) != len(act):
        raise _bad("actuated", f"{act!r} is not a list of distinct joints", f"1..{n}")
    sensed = d.get("sensed")
    if not _list_of(sensed, lambda x: isinstance(x, str)):
        raise _bad("sensed", f"{sensed!r} is not a list of outputs")
    from armrank.core.model.io import parse_sensed

    try:
        parse_sensed(sensed, n) if sensed else None
    except InputError as e:
        raise _bad("sensed", e.message, e.allowed) from None
    axes = d.get("axes")
    if not isinstance(axes, list) or not axes:
        raise _bad("axes", "is not a non-empty list of axes")
    for k, a in enumerate(axes):
        w = f"axes[{k}]"
        if not isinstance(a, dict) or not isinstance(a.get("name"), str) or a.get("kind") not in ("q", "param"):
            raise _bad(w, "is not {name, kind: q | param, values}")
        m = re.fullmatch(r"q(\d+)", a["name"])
        if a["kind"] == "q" and not (m and 1 <= int(m.group(1)) <= n):
            raise _bad(f"{w}.name", f"{a['name']!r} is not a joint coordinate", f"q1..q{n}")
        vals = a.get("values")
        if not _list_of(vals, _is_real) or not 1 <= len(vals) <= MAX_POINTS:
            raise _bad(f"{w}.values", "is not a list of finite numbers", f"1..{MAX_POINTS} finite numbers")
    shape = tuple(len(a["values"]) for a in axes)
    total = math.prod(shape)
    if total > MAX_POINTS:
        raise _bad("axes", f"the grid has {total} points", f"at most {MAX_POINTS}")
    points = d.get("points")
    if not isinstance(points, list) or len(points) != total:
        raise _bad("points", f"has {len(points) if isinstance(points, list) else 'no'} points for a grid of shape {list(shape)}",
                   f"a list of {total}")
    for i, p in enumerate(points):
        _check_point(p, i, shape, n, set(techs))
    t = d.get("target")
    if t is not None and (not isinstance(t, dict) or not isinstance(t.get("target"), str)
                          or not isinstance(t.get("sets") or {}, dict)):
        raise _bad("target", "is not {target, n, sets, base, tip}")
    if not _list_of(d.get("notes", []), lambda x: isinstance(x, str)):
        raise _bad("notes", "is not a list of texts")


def result_from_dict(d: dict) -> SweepResult:
    """A :class:`SweepResult` back from its canonical JSON (``armrank.sweep/2`` or ``/1``), e.g. to report it;
    validated first (:func:`check_sweep_dict`)."""
    check_sweep_dict(d)
    try:
        t = d.get("target")
        request = None if t is None else Request.parse(t["target"], n=t.get("n"), sets=t.get("sets") or {}, base=t.get("base"), tip=t.get("tip"),
                                                 actuated=[j - 1 for j in d["actuated"]], sensed=d["sensed"], at=d["at"])
        axes = []
        for a in d["axes"]:
            m = re.fullmatch(r"q(\d+)", a["name"])
            axes.append(Axis(a["name"], a["kind"], np.asarray(a["values"], float), int(m.group(1)) - 1 if a["kind"] == "q" and m else None))
        opts = SweepOptions(techniques=tuple(d["techniques"]), metrics=tuple(d["metrics"]), hold=d["hold"])
        res = SweepResult(request, d["arm"]["name"], int(d["arm"]["n"]), axes, opts, parse_point(d["at"]), [j - 1 for j in d["actuated"]],
                          list(d["sensed"]), GridPoints(len(d["points"]), [None if p is None else SweepPoint.from_json(p) for p in d["points"]]),
                          interrupted=not d.get("complete", True), notes=list(d.get("notes", [])))
    except (KeyError, TypeError, ValueError) as e:
        raise InputError("target", f"the sweep file is malformed ({type(e).__name__}: {e})", SCHEMA) from None
    if len(res.points) != int(np.prod(res.shape)):
        raise InputError("target", f"the sweep file has {len(res.points)} points for a grid of shape {list(res.shape)}")
    return res
