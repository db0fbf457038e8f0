"""Canonical JSON of an analysis (schema ``armrank.analysis/1``): sorted keys, fixed float format.

Floats are written with 12 significant digits at most, ``-0`` as ``0``, non-finite values as the strings
``"inf"``, ``"-inf"``, ``"nan"``; no timestamps.  The same input gives the same bytes, on every machine:
each number is written only to the digits its method determines, by the table of field paths in
:mod:`armrank.reports.precision` (a minimiser's location left out, a bracket's bounds rounded outward to
about 3 digits, round-off residuals to their absolute error); every other float keeps 12 digits.
"""

from __future__ import annotations

import json
import math
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from armrank.core.linear.details import RankDetails
    from armrank.core.nonlinear.accessibility import AccessibilityResult, RankCondition
    from armrank.core.nonlinear.exact_linearization import ClosedLoopCheck, ClosedLoopSkipped, LELResult, SingularConfigurations
    from armrank.core.nonlinear.outcome import NotComputed
    from armrank.core.sweep.grid import SweepPoint, SweepResult
    from armrank.core.sweep.margins import TechniquePoint, TestMargins

SCHEMA = "armrank.analysis/1"
DIGITS = 12


def number(x: float) -> Any:
    """A float as the canonical JSON writes it: 12 significant digits, 0.0 for zero, "nan"/"inf"/"-inf" as text."""
    x = float(x)
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    if x == 0:
        return 0.0
    return float(f"{x:.{DIGITS}g}")


def _exact(x: float) -> Any:
    return x + 0.0  # a built-in float, unrounded (the precision table rounds it before :func:`plain` does)


def plain(obj: Any, num=number) -> Any:
    """Recursively turn numpy arrays, numbers and dataclasses into JSON-ready values (floats through ``num``:
    12 significant digits by default)."""
    t = type(obj)  # exact built-in types first: a sweep's JSON is a million of them
    if t is float:
        return num(obj)
    if t is dict:
        return {str(k): plain(v, num) for k, v in obj.items()}
    if t is list:
        return [plain(v, num) for v in obj]
    if t is str or t is bool or t is int or obj is None:
        return obj
    if isinstance(obj, dict):
        return {str(k): plain(v, num) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [plain(v, num) for v in obj]
    if isinstance(obj, np.ndarray):
        return plain(obj.tolist(), num)
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return num(float(obj))
    return obj


def determined(obj: Any, prefix: tuple[str, ...] = ()) -> Any:
    """``obj`` made plain with each float rounded to the digits its method determines (the table of
    :mod:`armrank.reports.precision`; ``prefix`` is ``obj``'s path within an analysis), then to 12 digits."""
    from armrank.reports.precision import apply

    return plain(apply(plain(obj, _exact), prefix))


def details_dict(d: RankDetails, kind: str) -> dict:
    """A rank test's :class:`~armrank.core.linear.details.RankDetails` under its JSON keys: the dimension and modes
    named for ``kind`` (``controllable_dim``, ``uncontrollable_modes``; ``observable_dim``, ``unobservable_modes``);
    an absent record (``None``) is left out."""
    subspace = "controllable" if kind == "controllability" else "observable"
    modes = "uncontrollable_modes" if kind == "controllability" else "unobservable_modes"
    out: dict[str, Any] = {}
    if d.decided_by is not None:
        out["decided_by"] = d.decided_by
    if d.decision is not None:
        out["decision"] = d.decision
    if (st := d.staircase) is not None:
        out["staircase"] = {"routine": st.routine, f"{subspace}_dim": st.dim, "blocks": st.blocks, modes: st.modes,
                            "tolerance": st.tolerance, "margin": st.margin, "neglected": st.neglected,
                            "rounded_away": st.rounded_away, "full": st.full}
    if (pb := d.pbh) is not None:
        out["pbh"] = {"full": pb.full,
                      modes: [{"eigenvalue": f.eigenvalue, "rank": f.rank, "deficiency": f.deficiency} for f in pb.modes],
                      "margin": pb.margin, "tolerance": pb.tolerance, "eigenvalues_tested": pb.eigenvalues_tested}
    if (k := d.kalman_svd) is not None:
        out["kalman_svd"] = {"rank": k.rank, "full": k.full, "tolerance": k.tolerance, "gap": k.gap}
    if (tau := d.distance) is not None:  # its evaluations and Gu tests are a cost, not a result: not written
        out["distance"] = {"upper": tau.upper, "lower": tau.lower, "s": list(tau.s), "relative": tau.relative,
                           "scale": tau.scale, "certified": tau.certified, "accuracy": tau.accuracy,
                           "method": tau.method, "reason": tau.reason}
    if d.modes_moved is not None:
        out["modes_moved"] = [{"eigenvalue": m.eigenvalue, "states": m.states} for m in d.modes_moved]
    if (ext := d.extended) is not None:
        e: dict[str, Any] = {"why": ext.why, "float64_dim": ext.float64_dim, "note": ext.note}
        if ext.runs is not None:
            e["point"] = ext.point
            e["runs"] = [{"digits": r.digits, f"{subspace}_dim": r.dim, "blocks": r.blocks, "margin": r.margin,
                          "neglected": r.neglected, "scale": r.scale} for r in ext.runs]
            e[modes] = ext.modes
        out["extended"] = e
    if (ip := d.input_precision) is not None:
        p: dict[str, Any] = {"inexact": list(ip.inexact), "failed": list(ip.failed), "roundoff": ip.roundoff,
                             "perturbation": ip.perturbation, "decisive": ip.decisive, "holds": ip.holds, "proved": ip.proved}
        if ip.before is not None:
            p["before"] = {"rank": ip.before.rank, "decision": ip.before.decision}
            p[f"{subspace}_dim"] = ip.dim
            p[modes] = ip.modes
        out["input_precision"] = p
    return out


def rank_dict(t) -> dict | None:
    if t is None:
        return None
    return {
        "rank": t.rank,
        "required": t.required,
        "full": t.full,
        "singular_values": t.singular_values,
        "tolerance": t.tolerance,
        "gap": t.gap,
        "method": t.method,
        "details": details_dict(t.details, t.kind),
        "warnings": t.warnings,
    }


def technique_dict(r, comparison=None) -> dict:
    d = {
        "title": r.title,
        "equations": r.equations,
        "applicable": r.applicable,
        "reason": r.reason,
        "verdict": r.verdict,
        "A0": r.A0,
        "B0": r.B0,
        "D0": r.D0,
        "controllability": rank_dict(r.controllability),
        "observability": rank_dict(r.observability),
        "warnings": r.warnings,
        "steps": [{"equation": s.equation, "text": s.text} for s in r.steps],
    }
    if comparison is not None:
        d["versus_reference"] = {
            "max_abs_diff_A0": comparison.max_abs_diff_A0,
            "max_abs_diff_B0": comparison.max_abs_diff_B0,
            "same_controllability": comparison.same_controllability,
            "same_observability": comparison.same_observability,
            "dropped": list(comparison.dropped),
        }
    return d


def analysis_dict(a) -> dict:
    m = a.model
    comps = {c.technique: c for c in a.comparisons}
    from armrank.core.analysis.audit import AuditRow  # noqa: F401  (type only)

    out = {
        "schema": SCHEMA,
        "arm": {
            "name": m.name,
            "kind": m.kind,
            "source": m.source,
            "n": m.n,
            "joint_types": m.joint_types,
            "joint_labels": m.joint_labels,
            "parameters": m.param_values(),
            "notes": m.notes,
            "engine": {"name": m.engine, "reason": m.engine_reason},
        },
        "operating_point": {
            "label": a.point.label,
            "q": a.point.q,
            "u": a.point.u,
            "X": a.point.X,
            "equilibrium": a.point.equilibrium,
            "free_equilibrium": a.point.free_equilibrium,
        },
        "actuated": [j + 1 for j in a.io.actuated],
        "sensed": a.io.sensed,
        "techniques": {tid: technique_dict(r, comps.get(tid)) for tid, r in a.techniques.items()},
        "warnings": a.warnings,
        "audit": [
            {
                "equation": r.equation,
                "technique": r.technique,
                "matrix": r.matrix,
                "printed": r.printed,
                "computed": r.computed,
                "max_abs_diff": r.max_abs_diff,
                "matches": r.matches,
                "note": r.note,
            }
            for r in a.audit
        ],
        "accessibility": None if a.accessibility is None else nonlinear_dict(a.accessibility),
        "exact_linearization": None if a.exact_linearization is None else nonlinear_dict(a.exact_linearization),
    }
    return determined(out)


# --- the nonlinear tests (core/nonlinear): the rank conditions and theorem LEL ---------------------------------
def _condition_dict(c: RankCondition) -> dict:
    return {"method": c.method, "rank": c.rank, "required": c.required, "full": c.full, "full_at_depth": c.full_at_depth,
            "computed_to": c.computed_to, "not_computed": c.not_computed, "stopped": c.stopped, "verdict": c.verdict,
            "rank_per_depth": [{"depth": d.depth, "rank": d.rank, "vectors": d.vectors, "gap": d.gap, "how": d.how}
                               for d in c.rank_per_depth]}


def _singular_dict(s: SingularConfigurations) -> dict:
    out = {"condition": s.condition, "equations": s.equations, "solutions": s.solutions, "listed": s.listed, "reason": s.reason}
    if s.solutions_note is not None:
        out["solutions_note"] = s.solutions_note
    return out


def _closed_loop_dict(c: ClosedLoopCheck | ClosedLoopSkipped) -> dict:
    from armrank.core.nonlinear.exact_linearization import ClosedLoopSkipped

    if isinstance(c, ClosedLoopSkipped):
        return {"ran": False, "reason": c.reason}
    return {"ran": True, "integrator": c.integrator, "input": c.input, "a": c.a, "w": c.w, "t_final": c.t_final,
            "stopped_near_singularity": c.stopped_near_singularity, "initial_q": c.initial_q, "initial_dq": c.initial_dq,
            "samples": c.samples, "max_abs_error_y": c.max_abs_error_y, "max_abs_error_dy": c.max_abs_error_dy,
            "max_abs_residual_y_ddot_minus_u": c.max_abs_residual_y_ddot_minus_u,
            "min_jacobian_singular_value": c.min_jacobian_singular_value, "ok": c.ok}


def nonlinear_dict(r: AccessibilityResult | LELResult | NotComputed) -> dict:
    """The JSON of a nonlinear test: the accessibility / observability rank conditions, theorem LEL, or why it did
    not run (``{"computed": false, "reason"}``)."""
    from armrank.core.nonlinear.accessibility import AccessibilityResult
    from armrank.core.nonlinear.outcome import NotComputed

    if isinstance(r, NotComputed):
        return {"computed": False, "reason": r.reason}
    if isinstance(r, AccessibilityResult):
        return {"computed": True, "state_dim": r.state_dim, "depth": r.depth, "drift": r.drift, "inputs": r.inputs,
                "outputs": r.outputs, "controllability": _condition_dict(r.controllability),
                "observability": _condition_dict(r.observability),
                "jet_check": None if r.jet_check is None else {"max_abs_diff_depth_1_2": r.jet_check}}
    return {"computed": True, "output": r.output, "output_expr": r.output_expr, "output_dim": r.output_dim, "n": r.n,
            "jacobian": r.jacobian, "jacobian_singular_values": r.jacobian_singular_values,
            "jacobian_tolerance": r.jacobian_tolerance, "jacobian_rank": r.jacobian_rank, "rank_condition": r.rank_condition,
            "theorem_applies": r.theorem_applies, "lel": r.lel, "reason": r.reason,
            "feedback": {"tau": r.feedback_tau, "xi": r.feedback_xi}, "method": r.method,
            "singular_configurations": _singular_dict(r.singular_configurations),
            "closed_loop_check": None if r.closed_loop_check is None else _closed_loop_dict(r.closed_loop_check)}


# --- sweeps (core/sweep): the grid file armrank.sweep/2 ---------------------------------------------------------
def margins_dict(m: TestMargins, prefix: str) -> dict:
    """One rank test at a grid point as the flat keys of the sweep JSON: ``ctrb_full``, ``ctrb_rank`` ... (``prefix``
    ctrb | obsv); the staircase margin and the distance only where they were computed."""
    out: dict = {f"{prefix}_full": m.full, f"{prefix}_rank": m.rank, f"{prefix}_method": m.method,
                 f"{prefix}_sigma_min": m.sigma_min, f"{prefix}_pbh": m.pbh}
    for key, v in (("staircase", m.staircase), ("tau", m.tau), ("tau_lower", m.tau_lower)):
        if v is not None:
            out[f"{prefix}_{key}"] = v
    return out


def technique_point_dict(t: TechniquePoint) -> dict:
    if not t.applicable:
        return {"applicable": False, "reason": t.reason}
    out: dict = {"applicable": True}
    if t.controllability is not None:
        out.update(margins_dict(t.controllability, "ctrb"))
    if t.observability is not None:
        out.update(margins_dict(t.observability, "obsv"))
    return out


def sweep_point_dict(p: SweepPoint) -> dict:
    out: dict = {"index": p.index, "q": p.q, "u": p.u, "equilibrium": p.equilibrium, "solved_passive": p.solved_passive}
    if p.lel_sigma_min is not None:
        out["lel_sigma_min"] = p.lel_sigma_min
    out["techniques"] = None if p.techniques is None else {k: technique_point_dict(t) for k, t in p.techniques.items()}
    return out


def sweep_dict(res: SweepResult) -> dict:
    """The grid file (``armrank.sweep/2``, read back by :mod:`armrank.core.sweep.gridfile`): the target as the command
    line builds it (none for an arm that lives only in the editor, or with parameter values set on the model), the
    axes, motors, outputs and point, and every point in grid order (``null``: not computed)."""
    from armrank.core.sweep.grid import SCHEMA

    r = res.request
    return {
        "schema": SCHEMA,
        "target": None if r is None or r.target is None or r.params else {
            "target": r.target, "n": r.n, "sets": dict(r.sets), "base": r.base, "tip": r.tip},
        "arm": {"name": res.model_name, "n": res.n},
        "axes": [{"name": a.name, "kind": a.kind, "values": a.values} for a in res.axes],
        "shape": list(res.shape),
        "actuated": [j + 1 for j in res.actuated],
        "sensed": res.sensed,
        "at": str(res.at),
        "hold": res.options.hold,
        "techniques": list(res.options.techniques),
        "metrics": list(res.options.metrics),
        "points": [None if p is None else sweep_point_dict(p) for p in res.points],
        "done": res.done,
        "complete": res.done == len(res.points),
        "notes": res.notes,
    }


def dumps(obj: Any) -> str:
    return _written(plain(obj))


def _written(tree: Any) -> str:
    """The canonical text of a tree that is plain already (:func:`plain`'s output: built-in types, floats rounded)."""
    return json.dumps(tree, sort_keys=True, indent=2, ensure_ascii=False, allow_nan=False) + "\n"


def analysis_json(a) -> str:
    return _written(analysis_dict(a))  # analysis_dict's tree is determined(...)'s, plain (a second pass is a no-op)


def report_json(analyses: list, placements: list | None = None) -> str:
    """One analysis as the object itself; several as ``{"schema", "analyses": [...]}``.  With ``placements``
    (``armrank report --placement``) each analysis carries its placement under ``placement``
    (schema ``armrank.placement/1``); without, the JSON is unchanged."""
    ds = [analysis_dict(a) for a in analyses]
    if placements:
        for d, p in zip(ds, placements, strict=True):
            d["placement"] = placement_dict(p)
    if len(ds) == 1:
        return dumps(ds[0])
    return dumps({"schema": SCHEMA, "analyses": ds})


PLACEMENT_SCHEMA = "armrank.placement/1"


def _search_dict(s) -> dict:
    return {
        "kind": s.kind, "candidates": list(s.candidates), "exhaustive": s.exhaustive, "note": s.note,
        "minimal": [list(m) for m in s.minimal],
        "rows": [{"members": list(r.members), "point": r.point, "evaluated": r.evaluated, "reference": r.reference,
                  "techniques": r.techniques, "distance": r.distance, "certified": r.certified, "lie": r.lie,
                  "free_equilibrium": r.free_equilibrium} for r in s.rows],
    }


def placement_dict(p) -> dict:
    """The canonical JSON of a placement (schema :data:`SCHEMA`), its numbers to their determined digits
    (reports/precision.py: a distance is an upper bound, rounded up to about 3 digits)."""

    return determined({"schema": PLACEMENT_SCHEMA, "arm": p.arm, "n": p.n, "points": list(p.points),
                       "actuated_for_sensors": list(p.actuated_for_sensors),
                       "motors": _search_dict(p.motors), "sensors": _search_dict(p.sensors)}, ("placement",))
