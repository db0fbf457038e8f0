"""How many digits of each number in a canonical JSON report are determined: one table, :data:`RULES`.

Canonical JSON (reports/canonical.py) promises the same bytes for the same input on every machine, and
``armrank diff`` compares reports written on different machines.  A number is written only to the digits
its method fixes, so that a change of numerical kernels (another CPU, another OpenBLAS core, another
thread count) cannot change the bytes:

- **digits** (every field not in the table): direct linear algebra and closed forms, 12 significant
  digits (:data:`armrank.reports.canonical.DIGITS`).
- **omit**: not a determined quantity, left out of the canonical file.  ``details.distance.s``, the point
  where a local minimiser (Nelder-Mead) stopped on a flat minimum of ``sigma_min([A - sI, B])``, is only
  a witness of the upper bound: it moved in its 4th-5th digit between OpenBLAS kernels, and any point
  whose ``sigma_min`` is within the bracket serves as well (minimisers may form a curve).
- **up** / **down**: a bound of a bracket ``lower <= tau <= upper`` certified to a relative accuracy
  ``acc`` (the report's ``accuracy``, ``core.linear.distance.REL`` = 2e-2 when absent) is known to
  ``1 + ceil(-log10(acc))`` significant digits (3 for 2e-2); it is rounded outward to them (an upper bound
  up, a lower bound down), so the written bracket still holds.  A bound below ``1e-12 * scale`` (the
  round-off of ``sigma_min``, ``4 (N + m) eps ||[A B]||``, with room) is round-off: written as 0.
- **estimate**: a first-order error estimate (``details.input_precision.perturbation``: eps times central
  differences of the technique, plus a norm-wise round-off bound): rounded up to 2 significant digits,
  never to 0.
- **absolute**: a value whose error is absolute, not relative: a round-off residual (a neglected coupling,
  the singular values of a rank-deficient matrix, a difference of two float64 computations), or an
  eigenvalue of a defective block.  With ``u`` its error bound (from the report itself: the test's
  tolerance, the matrix's size), it is written as the nearest multiple of ``q``, the smallest power of
  ten >= ``2u``: a pure round-off value (``|x| <= u``) is 0 on every machine; a larger one keeps the
  digits above its error.

The same table tells ``armrank diff`` (reports/diff.py) the smallest change of each field that counts
(:func:`resolution`), whatever ``--rtol`` says; the user's ``--rtol``/``--atol`` apply on top of it.
The views (HTML, Markdown, LaTeX) print from the canonical dictionary, so they print the same digits.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable
from dataclasses import dataclass
from decimal import ROUND_CEILING, ROUND_FLOOR, Decimal
from fnmatch import fnmatchcase
from typing import Any

from armrank.core.cache import memo
from armrank.core.linear.distance import REL as DEFAULT_ACCURACY  # a bracket's accuracy when the report does not say
from armrank.core.sweep.roundoff import quantum, to_quanta, to_quantum  # the absolute rule's step, one definition (the sweep's too)

EPS = 2.220446049250313e-16
FLOOR = 1e-12  # a distance bound below FLOOR * scale is round-off (sigma_min's error is 4 (N + m) eps scale)

Ancestors = tuple  # the containers enclosing a value, outermost first (dicts and lists of the plain document)


def _near(anc: Ancestors, key: str, depth: int = 1) -> Any:
    """``key`` of the ``depth``-th enclosing dict (1: the value's own dict)."""
    dicts = [a for a in reversed(anc) if isinstance(a, dict)]
    d = dicts[depth - 1] if len(dicts) >= depth else {}
    return d.get(key)


def _num(x) -> float | None:
    return float(x) if isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) else None


def _max_abs(M) -> float:
    """The largest finite entry of a matrix (a list of rows) in absolute value, once per matrix and :func:`apply`.

    Every entry of a matrix asks for it (:func:`_own_matrix`): recomputed each time, a 60-state Kalman matrix
    (216,000 entries) cost minutes.  Remembering it is exact: the entries :func:`apply` rewrites sit four
    decades or more below the largest (their quantum ``8 eps max`` must reach their 12th digit), which it
    never rewrites, so the largest is the same before and after."""
    memo = getattr(_PASS, "max_abs", None)
    key = id(M)
    if memo is not None and key in memo and memo[key][0] is M:
        return memo[key][1]
    vals = [abs(v) for row in (M or []) for v in (row if isinstance(row, list) else [row]) if _num(v) is not None]
    out = max(vals, default=0.0)
    if memo is not None and isinstance(M, list):
        memo[key] = (M, out)  # the matrix itself is kept, so its id is not reused during the pass
    return out


_PASS = threading.local()  # the memo of one apply() pass in this thread


# --- error bounds u of the absolute fields, from the report itself -------------------------------------------------

def _tolerance(anc: Ancestors) -> float | None:
    """The rank test's own tolerance (staircase, PBH, Kalman: ``c eps ||.||``)."""
    return _num(_near(anc, "tolerance"))


def _defective_eigenvalue(anc: Ancestors) -> float | None:
    """An eigenvalue of the staircase's trailing (uncontrollable / unobservable) block: for an arm usually the
    double zero of a rigid mode (``q'' = 0``), which a backward error ``delta`` splits by ``sqrt(delta S)``.
    ``delta`` is the float64 staircase's tolerance ``c eps S`` (``c >= 1``), so ``S <= tol / eps``:
    ``u = sqrt(tol * tol / eps)``."""
    tol = _num(_near(anc, "tolerance"))
    if tol is None:  # the extended staircase's modes: the float64 staircase beside it
        tol = _num((_near(anc, "staircase", 2) or {}).get("tolerance"))
    if tol is None:
        return None
    split = math.sqrt(tol * tol / EPS)
    # a simple eigenvalue (no other mode of the list within the split radius) is known far better: to its
    # backward error times a condition number, taken as 1e3 (its digits above that are the same on every kernel)
    pair, modes = (anc[-1], anc[-2]) if len(anc) >= 2 and isinstance(anc[-2], list) else (None, None)
    if isinstance(pair, list) and isinstance(modes, list) and len(pair) == 2 and all(_num(v) is not None for v in pair):
        z = complex(pair[0], pair[1])
        others = [complex(m[0], m[1]) for m in modes if m is not pair and isinstance(m, list) and len(m) == 2
                  and all(_num(v) is not None for v in m)]
        if abs(z) > 4 * split and all(abs(z - o) > 4 * split and abs(z - o.conjugate()) > 4 * split for o in others):
            return 1e3 * tol
    return split


def _extended_run(anc: Ancestors) -> float | None:
    """A run of the staircase at ``digits`` decimal digits: round-off ``scale * 10^-digits``."""
    scale, digits = _num(_near(anc, "scale")), _num(_near(anc, "digits"))
    return None if scale is None or digits is None else max(scale, 1.0) * 10.0 ** -digits


def _entries_of(key: str, depth: int) -> Callable[[Ancestors], float | None]:
    """Round-off of a float64 matrix ``key`` (of the ``depth``-th enclosing dict): ``64 eps max|entry|``."""
    def u(anc: Ancestors) -> float | None:
        m = _max_abs(_near(anc, key, depth))
        return 64 * EPS * m if m > 0 else None
    return u


def _own_matrix(anc: Ancestors) -> float | None:
    """An entry of a float64 matrix (the list of rows enclosing it): ``8 eps max|entry|``."""
    rows = anc[-2] if len(anc) >= 2 and isinstance(anc[-2], list) else None
    m = _max_abs(rows)
    return 8 * EPS * m if m > 0 else None


@dataclass(frozen=True)
class Rule:
    """How one field is written: ``kind`` is ``omit``, ``up``, ``down`` or ``absolute`` (see the module);
    ``error`` gives an absolute field's error bound ``u`` from its ancestors (None: 12 digits)."""

    kind: str
    why: str
    error: Callable[[Ancestors], float | None] | None = None


_UP = Rule("up", "upper bound of a bracket certified to its accuracy: rounded up to the digits it fixes")
_DOWN = Rule("down", "lower bound of a bracket certified to its accuracy: rounded down to the digits it fixes")
_ROUNDOFF = Rule("absolute", "round-off residual, known to the test's tolerance", _tolerance)
_MODES = Rule("absolute", "eigenvalue of the trailing block (a defective double eigenvalue): sqrt of the tolerance",
              _defective_eigenvalue)
_RUN = Rule("absolute", "round-off of a staircase run at `digits` digits", _extended_run)
_ESTIMATE = Rule("estimate", "a first-order error estimate (central differences, norms): rounded up to 2 digits, never to 0")
ESTIMATE_DIGITS = 2

# Field paths (dict keys joined by ".", a list index as "#"; "*" matches any run of characters) -> rule.
# The first pattern that matches decides; a field matching none is written to 12 significant digits.
RULES: tuple[tuple[str, Rule], ...] = (
    ("*.details.distance.s", Rule("omit", "where a local minimiser stopped on a flat minimum: a witness, not determined")),
    ("*.details.distance.s.#", Rule("omit", "where a local minimiser stopped on a flat minimum: a witness, not determined")),
    ("*.details.distance.upper", _UP),
    ("*.details.distance.relative", _UP),
    ("*.details.distance.lower", _DOWN),
    ("placement.*.rows.#.distance", _UP),
    ("*.details.staircase.neglected", _ROUNDOFF),
    ("*.details.staircase.rounded_away", _ROUNDOFF),
    ("*.details.staircase.margin", _ROUNDOFF),
    ("*.details.pbh.margin", _ROUNDOFF),
    ("techniques.*.controllability.singular_values.#", _ROUNDOFF),
    ("techniques.*.observability.singular_values.#", _ROUNDOFF),
    ("exact_linearization.jacobian_singular_values.#",
     Rule("absolute", "singular values of the Jacobian, known to its tolerance", lambda anc: _num(_near(anc, "jacobian_tolerance")))),
    ("*.details.staircase.uncontrollable_modes.#.#", _MODES),
    ("*.details.staircase.unobservable_modes.#.#", _MODES),
    ("*.details.extended.uncontrollable_modes.#.#", _MODES),
    ("*.details.extended.unobservable_modes.#.#", _MODES),
    ("*.details.input_precision.perturbation", _ESTIMATE),
    ("*.details.input_precision.roundoff", _ESTIMATE),
    ("*.details.input_precision.decisive", Rule("absolute", "a distance bound of float64 matrices: known to the test's "
                                                "staircase tolerance", lambda anc: _num((_near(anc, "staircase", 2) or {}).get("tolerance")))),
    ("*.details.input_precision.uncontrollable_modes.#.#", _MODES),
    ("*.details.input_precision.unobservable_modes.#.#", _MODES),
    ("*.details.extended.runs.#.neglected", _RUN),
    ("*.details.extended.runs.#.margin", _RUN),
    ("techniques.*.A0.#.#", Rule("absolute", "entry of a float64 matrix: known to eps * its largest entry", _own_matrix)),
    ("techniques.*.B0.#.#", Rule("absolute", "entry of a float64 matrix: known to eps * its largest entry", _own_matrix)),
    ("techniques.*.D0.#.#", Rule("absolute", "entry of a float64 matrix: known to eps * its largest entry", _own_matrix)),
    ("techniques.*.versus_reference.max_abs_diff_A0",
     Rule("absolute", "difference of two float64 matrices: known to eps * their size", _entries_of("A0", 2))),
    ("techniques.*.versus_reference.max_abs_diff_B0",
     Rule("absolute", "difference of two float64 matrices: known to eps * their size", _entries_of("B0", 2))),
    ("audit.#.max_abs_diff",
     Rule("absolute", "difference of a printed and a computed matrix: known to eps * its size", _entries_of("computed", 1))),
    ("accessibility.jet_check.max_abs_diff_depth_1_2",
     Rule("absolute", "difference of two float64 evaluations of the same derivatives: round-off", lambda anc: 5e-11)),
)


@memo(maxsize=4096)
def rule_for(path: str) -> Rule | None:
    """The rule of a field path (``techniques.linear.A0.#.#``), None for the 12-digit default."""
    for pattern, rule in RULES:
        if fnmatchcase(path, pattern):
            return rule
    return None


# --- writing ---------------------------------------------------------------------------------------------------------

def bracket_digits(anc: Ancestors) -> int:
    """Significant digits of a bound certified to relative accuracy ``acc``: ``1 + ceil(-log10 acc)`` (2..12)."""
    acc = _num(_near(anc, "accuracy")) or DEFAULT_ACCURACY
    return min(12, max(2, 1 + math.ceil(-math.log10(acc) - 1e-9)))


def outward(x: float, digits: int, up: bool) -> float:
    """``x`` rounded to ``digits`` significant digits, up (toward +inf) or down, exactly (decimal arithmetic)."""
    if x == 0 or not math.isfinite(x):
        return x
    d = Decimal(x)
    q = Decimal(1).scaleb(d.adjusted() - digits + 1)
    return float(d.quantize(q, rounding=ROUND_CEILING if up else ROUND_FLOOR)) + 0.0


def upper_bound(x: float, accuracy: float | None = None, scale: float = 1.0) -> float:
    """An upper bound of a bracket (certified to ``accuracy``, :data:`DEFAULT_ACCURACY` by default) as the
    canonical file writes it: for views that print a bound from the analysis rather than from its JSON."""
    anc = ({"accuracy": accuracy, "scale": scale},)
    return written(float(x), _UP, anc)


def lower_bound(x: float, accuracy: float | None = None, scale: float = 1.0) -> float:
    """A lower bound of a bracket as the canonical file writes it (rounded down): :func:`upper_bound`'s twin."""
    anc = ({"accuracy": accuracy, "scale": scale},)
    return written(float(x), _DOWN, anc)


def _scale(anc: Ancestors) -> float:
    return _num(_near(anc, "scale")) or 1.0


def written(x: float, rule: Rule, anc: Ancestors) -> float:
    """A float as the canonical file writes it under ``rule`` (before the 12-digit formatting)."""
    if not math.isfinite(x):
        return x
    if rule.kind in ("up", "down"):
        if abs(x) <= FLOOR * _scale(anc):
            return 0.0
        return outward(x, bracket_digits(anc), rule.kind == "up")
    if rule.kind == "absolute":
        u = rule.error(anc) if rule.error else None
        return x if not u or not math.isfinite(u) or u <= 0 else to_quantum(x, u)
    if rule.kind == "estimate":
        return outward(x, ESTIMATE_DIGITS, True)
    return x


def apply(doc: Any, prefix: tuple[str, ...] = ()) -> Any:
    """Rewrite a plain document (dicts, lists, floats) in place to its determined digits; ``omit`` fields go.
    ``prefix`` is the path of ``doc`` within the analysis (``("placement",)`` for a placement)."""
    outer = getattr(_PASS, "max_abs", None)
    _PASS.max_abs = {} if outer is None else outer
    try:
        _apply(doc, ".".join(prefix), (doc,))
    finally:
        _PASS.max_abs = outer
    return doc


def _apply(node: Any, path: str, anc: Ancestors) -> None:
    if isinstance(node, dict):
        for k in list(node):
            p = f"{path}.{k}" if path else str(k)
            v = node[k]
            r = rule_for(p)
            if r is not None and r.kind == "omit":
                del node[k]
            elif isinstance(v, (dict, list)):
                _apply(v, p, anc + (v,))
            elif r is not None and type(v) is float:
                node[k] = written(v, r, anc)
    elif isinstance(node, list):
        p = f"{path}.#"
        r = rule_for(p)
        if r is not None and r.kind == "absolute" and r.error is not None and len(node) > 8 \
                and all(type(v) is float for v in node):  # a row of a matrix: one error bound, the floats rounded at once
            u = r.error(anc)
            if u and math.isfinite(u) and u > 0:
                node[:] = to_quanta(node, u).tolist()
            return
        for i, v in enumerate(node):
            if isinstance(v, (dict, list)):
                _apply(v, p, anc + (v,))
            elif r is not None and type(v) is float:
                node[i] = written(v, r, anc)


# --- comparing (armrank diff) ---------------------------------------------------------------------------------------

def ignored(path: str) -> bool:
    """Whether ``armrank diff`` skips a field (an ``omit`` field: reports from before this table still hold it)."""
    r = rule_for(path)
    return r is not None and r.kind == "omit"


def resolution(path: str, a: float, b: float, anc_a: Ancestors, anc_b: Ancestors) -> float:
    """The smallest change of field ``path`` (values ``a`` old, ``b`` new) that counts as a change: one unit of
    its last determined digit (0 for a 12-digit field: the user's tolerances decide)."""
    r = rule_for(path)
    if r is None or not (math.isfinite(a) and math.isfinite(b)):
        return 0.0
    if r.kind == "estimate":
        top = max(abs(a), abs(b))
        return 0.0 if top == 0 else 10.0 ** (math.floor(math.log10(top)) - ESTIMATE_DIGITS + 1)
    if r.kind in ("up", "down"):
        top = max(abs(a), abs(b))
        floor = FLOOR * max(_scale(anc_a), _scale(anc_b))
        if top <= floor:
            return floor
        digits = min(bracket_digits(anc_a), bracket_digits(anc_b))
        return max(floor, 10.0 ** (math.floor(math.log10(top)) - digits + 1))
    if r.kind == "absolute" and r.error:
        us = [u for u in (r.error(anc_a), r.error(anc_b)) if u and math.isfinite(u) and u > 0]
        return quantum(max(us)) if us else 0.0
    return 0.0
