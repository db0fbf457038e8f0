"""The view model of an analysis: what every format says of each technique, computed once from the typed
:class:`~armrank.core.analysis.analyze.Analysis`.

The terminal table, the terminal UI and the HTML / Markdown / LaTeX reports all read these records, so
"controllable", "undecided", how a rank was decided, the distance to losing it (rounded outward to the
digits its bracket fixes, as the canonical JSON writes it: reports/precision.py), the lost modes, whether a
technique agrees with the reference and the warnings are each worded in one place.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from armrank.core.linear.info import BY_ID, IDS

if TYPE_CHECKING:
    from armrank.core.linear.distance import Distance

AT_INPUT = "deficient at the input's precision"


@dataclass(frozen=True)
class TestView:
    """One rank test (eq. 6 or 7) as the views show it."""

    kind: str  # "controllability" | "observability"
    rank: int
    required: int
    full: bool
    verdict: bool | None  # None: undecided
    word: str  # "controllable" / "uncontrollable" / "controllability undecided"
    method: str  # the test that decided the rank (the staircase)
    decision: str  # "float64 staircase", "confirmed at 50 digits", ..., "deficient at the input's precision"
    tolerance: float
    gap: float | None
    distance: str | None  # the bracket in a few characters (None: not computed)
    distance_certified: bool | None
    modes: str  # "s = 0: moves dq1, dq2", or "none" (:func:`modes_words`)
    warnings: tuple[str, ...]
    singular_values: tuple[float, ...] = ()  # of C0 (O0), those at round-off written as the JSON writes them

    @property
    def decided_by(self) -> str:
        """The method, or the decision where extended precision or the input's precision took part."""
        if self.decision in ("", "float64 staircase"):
            return self.method
        return "input precision" if self.decision == AT_INPUT else self.decision

    @property
    def decided_by_short(self) -> str:
        """:attr:`decided_by` for a small screen: ``confirmed at 50 digits`` as ``50 digits``."""
        return self.decided_by.replace("confirmed at ", "")

    @property
    def how(self) -> str:
        """The method and, beside it, the decision when it is not float64's (a report's rank sentence)."""
        return self.method if self.decision in ("", "float64 staircase") else f"{self.method}, {self.decision}"


@dataclass(frozen=True)
class TechniqueSummary:
    """One technique (or the reference) as every view summarises it."""

    id: str
    title: str
    short: str
    equations: str
    is_reference: bool
    applicable: bool
    reason: str
    verdict: str  # "controllable, observable", "not applicable", ...
    controllability: TestView | None
    observability: TestView | None
    compared: bool  # whether it was compared with the reference (both applicable)
    max_abs_diff_A0: float | None
    max_abs_diff_B0: float | None
    agrees: bool | str | None  # True, False, "undecided"; None for the reference or when not compared
    dropped: tuple[str, ...]  # the blocks of A0, B0 that differ from the reference's, in words
    warnings: tuple[str, ...]  # the technique's own (its rank tests' are in theirs)

    def tests(self) -> tuple[TestView, TestView]:
        if self.controllability is None or self.observability is None:
            raise ValueError(f"{self.id} is not applicable ({self.reason})")
        return self.controllability, self.observability


def agreement(same_c: bool | None, same_o: bool | None) -> bool | str:
    """Whether a technique agrees with the reference: False when a decided verdict differs, ``"undecided"``
    when none differs but one is undecided, True otherwise."""
    if same_c is False or same_o is False:
        return False
    return "undecided" if same_c is None or same_o is None else True


def short(tid: str) -> str:
    """The technique's short name from the registry (an unknown id with its underscores as spaces)."""
    i = BY_ID.get(tid)
    return i.short if i else tid.replace("_", " ")


def title(tid: str) -> str:
    """The technique's title from the registry (an unknown id with its underscores as spaces)."""
    i = BY_ID.get(tid)
    return i.title if i else tid.replace("_", " ")


def order(analysis) -> list[str]:
    """The techniques in the paper's order, then any later columns the core adds."""
    return [t for t in IDS if t in analysis.techniques] + [t for t in analysis.techniques if t not in IDS]


def distance_text(d: Distance | None) -> tuple[str | None, bool | None]:
    """A rank test's distance bracket as the views print it: its bounds rounded outward as the canonical JSON
    writes them (an upper bound up, a lower bound down), then to 3 digits."""
    from armrank.core.linear.distance import bracket_text
    from armrank.reports.precision import lower_bound, upper_bound

    if d is None:
        return None, None
    acc, scale = d.accuracy, float(d.scale or 1.0)
    up = upper_bound(d.upper, acc, scale)
    lo = None if d.lower is None else lower_bound(d.lower, acc, scale)
    return bracket_text(up, lo, bool(d.certified)), bool(d.certified)


def modes_words(modes, n: int) -> str:
    """A rank test's ``modes_moved`` (each an eigenvalue ``[re, im]`` and the 0-based states its PBH vector lives in,
    ``z = (q, dq)``) as the views write them: ``s = 0: moves dq1, dq2; s = ±7.004j: moves q1, q2, dq1, dq2``;
    ``none`` when there is no such mode."""
    from armrank.core.linear.modes import eigenvalue_text

    if not modes:
        return "none"
    names = [", ".join(f"q{i + 1}" if i < n else f"dq{i - n + 1}" for i in m.states) for m in modes]
    return "; ".join(f"s = {eigenvalue_text(*m.eigenvalue)}: moves {w}" for m, w in zip(modes, names, strict=True))


CORE_UNITS = "in the units of the state: rad, rad/s, m, m/s"  # the distance sentence of core/linear/distance.py


def state_units(joint_types) -> str:
    """The units of the state ``z = (q, dq)`` of an arm with these joints (``R`` revolute, ``P`` prismatic):
    ``rad, rad/s`` for revolute joints only, ``m, m/s`` for prismatic only, both for a mix."""
    prismatic, revolute = "P" in joint_types, any(t != "P" for t in joint_types)
    return ", ".join((["rad, rad/s"] if revolute else []) + (["m, m/s"] if prismatic else []))


def arm_words(text: str, joint_types) -> str:
    """A core sentence as the arm reads it: the distance's "units of the state" names only the units of the
    arm's joints (the core writes all four; the canonical JSON keeps the core's text)."""
    if CORE_UNITS not in text or not joint_types:
        return text
    return text.replace(CORE_UNITS, "in the units of the state: " + state_units(joint_types))


def test_view(rt, joint_types=()) -> TestView:
    """One rank test as the views show it; ``joint_types`` (the arm's) word its warnings' units (:func:`arm_words`)."""
    det = rt.details
    dist, certified = distance_text(det.distance)
    from armrank.reports.precision import to_quantum

    tol = float(rt.tolerance)
    sv = tuple(to_quantum(float(x), tol) if tol > 0 else float(x) for x in rt.singular_values)
    return TestView(rt.kind, rt.rank, rt.required, rt.full, rt.verdict, rt.word, rt.method, det.decision or "",
                    rt.tolerance, rt.gap, dist, certified, modes_words(det.modes_moved, rt.required // 2),
                    tuple(arm_words(w, joint_types) for w in rt.warnings), sv)


def _difference(x: float | None, M) -> float | None:
    """``max |M - M_ref|`` to the digits it is determined to, as the canonical JSON writes it (reports/precision.py:
    a difference of two float64 matrices is known to 64 eps times their largest entry)."""
    import numpy as np

    from armrank.reports.precision import EPS, to_quantum

    if x is None or M is None or not np.size(M):
        return x
    u = 64 * EPS * float(np.abs(M).max())
    return to_quantum(float(x), u) if u > 0 else float(x)


def summaries(a) -> list[TechniqueSummary]:
    """Every technique of ``a`` in :func:`order`, the reference last."""
    comps = {c.technique: c for c in a.comparisons}
    joints = tuple(a.model.joint_types)
    out = []
    for tid in order(a):
        r = a.techniques[tid]
        cp = comps.get(tid)
        compared = cp is not None and cp.max_abs_diff_A0 is not None
        ctr = test_view(r.controllability, joints) if r.applicable and r.controllability is not None else None
        obs = test_view(r.observability, joints) if r.applicable and r.observability is not None else None
        out.append(TechniqueSummary(
            tid, r.title, short(tid), r.equations, cp is None, r.applicable, r.reason, r.verdict, ctr, obs, compared,
            _difference(cp.max_abs_diff_A0 if cp else None, r.A0), _difference(cp.max_abs_diff_B0 if cp else None, r.B0),
            agreement(cp.same_controllability, cp.same_observability) if compared and cp is not None else None,
            tuple(cp.dropped) if cp else (), tuple(arm_words(w, joints) for w in r.warnings)))
    return out


@dataclass(frozen=True)
class Warning_:
    """One warning and where it comes from: the analysis (``source`` empty), a technique, or one of its tests."""

    text: str
    source: str = ""  # the technique's title
    source_short: str = ""  # its short name
    kind: str = ""  # "controllability" | "observability" for a rank test's

    def tagged(self) -> str:
        """``[short] text`` (the terminal and the terminal UI)."""
        return f"[{self.source_short}] {self.text}" if self.source else self.text

    def titled(self) -> str:
        """``Title, kind: text`` (the reports); a rank test's text that already starts with its kind
        (``observability: the nearest ...``) is not prefixed twice."""
        if not self.source:
            return self.text
        if self.kind and self.text.startswith(self.kind + ": "):
            return f"{self.source}, {self.text}"
        return f"{self.source}{', ' + self.kind if self.kind else ''}: {self.text}"


def warnings(a) -> list[Warning_]:
    """The analysis's warnings, then each technique's and its rank tests'."""
    out = [Warning_(arm_words(w, tuple(a.model.joint_types))) for w in a.warnings]
    for s in summaries(a):
        out += [Warning_(w, s.title, s.short) for w in s.warnings]
        if s.applicable and s.controllability is not None and s.observability is not None:
            for t in (s.controllability, s.observability):
                out += [Warning_(w, s.title, s.short, t.kind) for w in t.warnings]
    return out


@dataclass(frozen=True)
class ArmInfo:
    name: str
    kind: str  # "verbatim" | "derived"
    source: str
    n: int
    joint_types: tuple[str, ...]
    notes: tuple[str, ...]


@dataclass(frozen=True)
class PointInfo:
    label: str
    q: tuple[float, ...]
    u: tuple[float, ...]
    equilibrium: bool


@dataclass(frozen=True)
class AuditView:
    """A row of the reproduction audit: a matrix as the paper prints it against armrank's."""

    equation: str
    technique: str
    matrix: str
    max_abs_diff: float | None
    matches: bool
    note: str


@dataclass(frozen=True)
class Facts:
    """What a report says of the arm and the point before the techniques: the analysis's own facts."""

    arm: ArmInfo
    operating_point: PointInfo
    actuated: tuple[int, ...]  # 1-based
    sensed: tuple[str, ...]
    audit: tuple[AuditView, ...]


def facts(a) -> Facts:
    m, p = a.model, a.point
    arm = ArmInfo(m.name, m.kind, m.source, m.n, tuple(m.joint_types), tuple(m.notes))
    point = PointInfo(p.label, tuple(float(x) for x in p.q), tuple(float(x) for x in p.u), bool(p.equilibrium))
    audit = tuple(AuditView(r.equation, r.technique, r.matrix, _difference(r.max_abs_diff, r.computed), bool(r.matches), r.note)
                  for r in a.audit)
    return Facts(arm, point, tuple(j + 1 for j in a.io.actuated), tuple(a.io.sensed), audit)
