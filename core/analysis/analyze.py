"""An :class:`Analysis`: every technique and the reference at one operating point, compared."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from armrank.core.analysis.audit import audit
from armrank.core.errors import ComputationError
from armrank.core.linear.registry import COMPARED, IDS, INFO, REFERENCE_ID, REGISTRY, TechniqueFn
from armrank.core.linear.result import TechniqueResult
from armrank.core.model.io import IO
from armrank.core.model.protocol import ArmDynamics
from armrank.core.nonlinear.accessibility import DEFAULT_DEPTH, AccessibilityResult, accessibility
from armrank.core.nonlinear.exact_linearization import LELResult, exact_linearization
from armrank.core.nonlinear.outcome import NotComputed
from armrank.core.numbers import parse_number
from armrank.core.operating.point import OperatingPoint, exact_hint, operating_point

ORDER = IDS  # the paper's order, the reference last


@dataclass
class Comparison:
    """How a technique's ``A0, B0`` and verdicts differ from the reference's."""

    technique: str
    max_abs_diff_A0: float | None
    max_abs_diff_B0: float | None
    same_controllability: bool | None
    same_observability: bool | None
    dropped: list[str] = field(default_factory=list)  # the blocks of A0, B0 that differ, in words (why.py)


@dataclass(frozen=True)
class Analysis:
    """Every technique and the reference at one operating point, their comparison, the nonlinear tests and the
    reproduction audit: built whole by :func:`analyze`, never filled in afterwards."""

    model: ArmDynamics
    point: OperatingPoint
    io: IO
    techniques: dict[str, TechniqueResult]
    comparisons: list[Comparison]
    warnings: list[str] = field(default_factory=list)
    audit: list = field(default_factory=list)
    accessibility: AccessibilityResult | NotComputed | None = None  # the Lie rank conditions (nonlinear_tests)
    exact_linearization: LELResult | NotComputed | None = None  # theorem LEL for the end effector

    def to_statespace(self, technique: str = "reference") -> Any:
        """``technique``'s ``x' = A0 x + B0 u, y = D0 x`` as a python-control ``StateSpace`` (the ``control`` extra:
        ``pip install 'armrank[control]'``), its states ``q1..qn, dq1..dqn``, its inputs ``u<j>`` of the actuated
        joints and its outputs the sensed names (``ee`` as ``ee1..ee<d>``).

        ```pycon
        >>> import armrank, control, numpy as np
        >>> a = armrank.analyze("pendubot", at="equilibrium:3", sensed="q1")
        >>> sys = a.to_statespace("reference")
        >>> sys.state_labels, sys.input_labels, sys.output_labels
        (['q1', 'q2', 'dq1', 'dq2'], ['u1'], ['q1'])
        >>> int(np.linalg.matrix_rank(control.ctrb(sys.A, sys.B))), a.techniques["reference"].controllability.rank
        (4, 4)

        ```
        """
        from armrank.core.analysis.statespace import to_statespace

        return to_statespace(self.techniques, self.io, self.model.n, self.model.ee_dim if "ee" in self.io.sensed else 0, technique)


def _ranks(r: TechniqueResult) -> str:
    c, o = r.tests()
    return f"rank C0 {c.rank}/{c.required}, rank O0 {o.rank}/{o.required}"


_NONLINEAR_FAILURES = (ComputationError, np.linalg.LinAlgError, ValueError, ZeroDivisionError)


@dataclass(frozen=True)
class NonlinearTests:
    """The tests beside the linear ones: accessibility (Lie algebra and observability rank conditions) and
    theorem LEL for the end effector, each a result or :class:`NotComputed`, and the warnings they raised."""

    accessibility: AccessibilityResult | NotComputed | None
    exact_linearization: LELResult | NotComputed | None
    warnings: tuple[str, ...] = ()


def nonlinear_tests(model: ArmDynamics, point: OperatingPoint, io: IO, ref: TechniqueResult | None,
                    lie_depth: int | None = None, lel_check: bool = True) -> NonlinearTests:
    """Accessibility and observability up to ``lie_depth`` and theorem LEL.

    A failure in either becomes :class:`NotComputed` with the reason and a warning, never an
    exception: the linear verdicts stand on their own.
    """
    depth = DEFAULT_DEPTH if lie_depth is None else lie_depth
    warnings = []
    acc: AccessibilityResult | NotComputed
    lel: LELResult | NotComputed
    try:
        acc = accessibility(model, point, io, depth, ref=ref)
    except _NONLINEAR_FAILURES as e:
        acc = NotComputed(f"{type(e).__name__}: {e}")
        warnings.append(f"accessibility not computed: {e}")
    try:
        lel = exact_linearization(model, point, io, check=lel_check)
    except _NONLINEAR_FAILURES as e:
        lel = NotComputed(f"{type(e).__name__}: {e}")
        warnings.append(f"exact_linearization not computed: {e}")
    return NonlinearTests(acc, lel, tuple(warnings))


def at_input_precision(run: TechniqueFn, model: ArmDynamics, point: OperatingPoint, io: IO, r: TechniqueResult) -> None:
    """Decide ``r``'s full verdicts at the input's precision (:mod:`armrank.core.linear.inputs`): only where one
    is close enough to losing rank for the inputs' 16 digits to matter."""
    at_inputs_precision([(run, r)], model, point, io)


def at_inputs_precision(probed: Sequence[tuple[TechniqueFn, TechniqueResult]], model: ArmDynamics, point: OperatingPoint,
                        io: IO) -> None:
    """:func:`at_input_precision` of several techniques' results at once: the ones that need it are probed
    together (:func:`~armrank.core.linear.inputs.perturbations`: each moved input's model built and evaluated
    once for all of them)."""
    from armrank.core.linear import inputs, rank

    probed = [(run, r) for run, r in probed if inputs.needs_probe(r)]
    if not probed:
        return
    hint = exact_hint(point.q)
    typed = point.exact is not None and all(x.exact for x in point.exact)
    for (_, r), pert in zip(probed, inputs.perturbations(probed, model, point, io), strict=True):
        A, B, D = r.system()
        ctr, obs = r.tests()
        for t, (P, Q), delta, roundoff in ((ctr, (A, B), pert.controllability, pert.roundoff_controllability),
                                           (obs, (A.T, D.T), pert.observability, pert.roundoff_observability)):
            rank.at_input_precision(t, P, Q, delta, pert.inexact, pert.failed, roundoff, hint)
            if not t.decided and not typed and all(parse_number(x, "at").exact for x in hint[2:].split(",")):
                t.warnings.append(f"{t.kind}: undecided at {point.label}; typed exactly, as {hint}, the point itself may be decided")


def _compare(tid: str, r: TechniqueResult, ref: TechniqueResult) -> Comparison:
    """``max |A0 - A0,ref|``, ``max |B0 - B0,ref|`` and whether the verdicts agree (both applicable)."""
    (A0, B0, _), (A0r, B0r, _) = r.system(), ref.system()
    (c, o), (cr, orf) = r.tests(), ref.tests()
    from armrank.core.analysis.why import dropped_terms

    return Comparison(tid, float(np.abs(A0 - A0r).max()), float(np.abs(B0 - B0r).max()) if B0.size else 0.0,
                      _same(c, cr), _same(o, orf), dropped_terms(A0, B0, A0r, B0r))


def _same(t, ref) -> bool | None:
    """Whether two verdicts agree; ``None`` when either is undecided (neither agrees nor disagrees)."""
    return None if t.verdict is None or ref.verdict is None else t.full == ref.full


def analyze(model: ArmDynamics, point: OperatingPoint | None = None, io: IO | None = None,
            lie_depth: int | None = None, lel_check: bool = True, on_stage: Callable[[str], None] | None = None) -> Analysis:
    """Run the three techniques of the paper and the reference at ``point`` (default: origin),
    then the nonlinear tests (:func:`nonlinear_extras`); ``on_stage(text)`` hears of each as it starts."""
    io = io or IO.default(model.n)
    point = point or operating_point(model, np.zeros(model.n), io, "origin")
    results: dict[str, TechniqueResult] = {}
    for t in REGISTRY:
        if on_stage is not None:
            on_stage(t.info.title)
        try:
            results[t.id] = t.run(model, point, io)
        except ComputationError as e:
            results[t.id] = TechniqueResult(t.id, t.id, "", False, f"cannot be evaluated: {e}")
    at_inputs_precision([(t.run, results[t.id]) for t in REGISTRY], model, point, io)  # after all: probed together
    ref = results[REFERENCE_ID]
    comps = []
    for tid in COMPARED:
        r = results[tid]
        if not r.applicable or not ref.applicable:
            comps.append(Comparison(tid, None, None, None, None))
            continue
        comps.append(_compare(tid, r, ref))
    warnings = list(point.warnings)
    for c in comps:
        if c.same_controllability is False or c.same_observability is False:
            r = results[c.technique]
            warnings.append(
                f"{INFO[c.technique].title} disagrees with the reference: it says {r.verdict} ({_ranks(r)}), "
                f"the exact linearization says {ref.verdict} ({_ranks(ref)})"
            )
    if on_stage is not None:
        on_stage("nonlinear tests (Lie brackets, end-effector condition)")
    nl = nonlinear_tests(model, point, io, ref, lie_depth, lel_check)
    warnings += nl.warnings
    acc = nl.accessibility
    ref_ctr = ref.tests()[0] if ref.applicable else None
    if isinstance(acc, AccessibilityResult) and ref_ctr is not None and acc.controllability.full and not ref_ctr.full:
        warnings.append(
            f"the exact linearization is uncontrollable (staircase: controllable dimension {ref_ctr.rank} "
            f"of {ref_ctr.required}) but the Lie algebra rank condition holds at depth "
            f"{acc.controllability.full_at_depth}: the arm is accessible; the linear verdict is a property of the "
            "linearization, not of the arm"
        )
    return Analysis(model, point, io, results, comps, warnings, audit(model, results), nl.accessibility,
                    nl.exact_linearization)


def nonlinear_summary(a: Analysis) -> list[tuple[str, str, bool | None]]:
    """One line per nonlinear test beside the paper's linear ones: ``(test, text, verdict)``.

    ``verdict`` is True/False for a decided test and None when it was not computed or does not apply.
    """
    out: list[tuple[str, str, bool | None]] = []
    acc = a.accessibility
    if isinstance(acc, NotComputed):
        out.append(("accessibility (Lie)", f"not computed: {acc.reason}", None))
    elif acc is not None:
        for p, label in ((acc.controllability, "accessibility (Lie)"), (acc.observability, "observability (Lie)")):
            where = f"at depth {p.full_at_depth}" if p.full else f"up to depth {p.computed_to} (deeper brackets may add rank)"
            out.append((label, f"{p.verdict}: rank {p.rank} / {p.required} {where}", bool(p.full)))
    lel = a.exact_linearization
    if isinstance(lel, NotComputed):
        out.append(("LEL (end effector)", f"not computed: {lel.reason}", None))
    elif lel is not None:
        out.append(("LEL (end effector)", ("holds: " if lel.lel else "does not hold: ") + str(lel.reason), bool(lel.lel)))
    return out
