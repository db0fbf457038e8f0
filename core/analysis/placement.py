"""Which motors and which sensors suffice: every motor set (and sensor set) through the one pipeline.

Each candidate set is analysed by :func:`~armrank.core.analysis.pipeline.run` (the model built
once and re-used), at the requested operating point or at every isolated (free) equilibrium.  A set
*suffices* where the exact reference says controllable (observable) at every point evaluated;
the answer is the inclusion-minimal sufficient sets, by count, then by the distance to
uncontrollability (unobservability) of the reference, the larger first.

Supersets of a set that every technique, the reference and the Lie rank condition found full at a
point are not re-evaluated there, where that is sound:

- sensors, at any point: the actuation and the point are fixed, so ``A0`` is the same and ``D0``
  only gains rows; ``rank [A0 - sI; D0]`` cannot drop, nor can the rank of the observability codistribution;
- motors, at a free equilibrium (``X(q0) = 0``, so ``u0 = 0`` for every actuation): ``A0`` of every
  technique does not depend on the actuation there and ``B0 = [0; W0^-1 S]`` (row-wise: ``diag(W0)^-1 S``)
  only gains columns; away from one, a different motor set holds the point with a different ``u0``
  (or cannot hold it), so every set is evaluated and the note says so.

Above :data:`EXHAUSTIVE` candidates a greedy search replaces the enumeration: from the empty set,
add the candidate that most raises the reference's rank (then its distance) until full.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace

from armrank.core.analysis.pipeline import Arm, Cancelled, run
from armrank.core.analysis.request import Request
from armrank.core.errors import InputError
from armrank.core.operating.point import Origin

EXHAUSTIVE = 10  # candidates up to which every subset is evaluated (2^10 - 1 sets)
SENSOR_POOLS = ("q", "dq", "ee", "all")

Progress = Callable[[int, int, str], None]  # (sets done, sets in all, what is being evaluated)


class _Counter:
    """Counts the sets evaluated across both searches for ``progress``; raises :class:`Cancelled` between sets."""

    def __init__(self, total: int, progress: Progress | None, cancelled: Callable[[], bool] | None):
        self.done, self.total = 0, total
        self.progress, self.cancelled = progress, cancelled

    def next(self, text: str) -> None:
        if self.cancelled is not None and self.cancelled():
            raise Cancelled()
        if self.progress is not None:
            self.progress(self.done, self.total, text)
        self.done += 1


def _count(k: int, points: int) -> int:
    """Sets a search may evaluate: every subset at every point, or the greedy path's at most k(k+1)/2 per point."""
    return ((2 ** k - 1) if k <= EXHAUSTIVE else k * (k + 1) // 2) * points


@dataclass(frozen=True)
class SetVerdict:
    """One candidate set at one point.  ``techniques`` maps a technique id to its verdict (``None``:
    not applicable); ``distance`` is the reference's ``tau`` (upper bound) and ``certified`` its bracket's;
    ``lie`` the Lie rank condition (``None``: not computed); ``evaluated`` is false for a superset
    skipped as sound (its verdicts are then implied ``True`` and its distance unknown, ``None``)."""

    members: tuple[str, ...]
    point: str
    evaluated: bool
    reference: bool
    techniques: dict[str, bool | None]
    distance: float | None
    certified: bool | None
    lie: bool | None
    free_equilibrium: bool


@dataclass(frozen=True)
class SetSearch:
    """Motor sets (controllability) or sensor sets (observability): every row, the minimal sets, how."""

    kind: str  # "motors" | "sensors"
    candidates: tuple[str, ...]
    rows: list[SetVerdict]
    minimal: list[tuple[str, ...]]
    exhaustive: bool
    note: str


@dataclass(frozen=True)
class Placement:
    arm: str
    n: int
    points: tuple[str, ...]
    motors: SetSearch
    sensors: SetSearch
    actuated_for_sensors: tuple[int, ...]  # 1-based: the motors the sensor search is done with
    joint_types: tuple[str, ...] = ()  # "R" | "P" per joint (the units the distances are in)


def points_of(request: Request, arm: Arm, every_equilibrium: bool = False) -> tuple[str, ...]:
    """The operating points: the request's, or every listed free equilibrium."""
    if not every_equilibrium:
        return (str(request.at),)
    from armrank.core.operating.equilibria import find_equilibria

    eq = find_equilibria(arm.model)
    if not eq.points:
        raise InputError("at", f"no isolated equilibria listed for {arm.model.name!r}: {eq.message}",
                         "origin | equilibrium:K | q=v1,...,vn")
    return tuple(f"equilibrium:{k}" for k in range(len(eq.points)))


def sensor_candidates(pool: str, n: int) -> tuple[str, ...]:
    """The candidate outputs of ``--sensors``: positions, velocities, the end effector, or all of them."""
    if pool not in SENSOR_POOLS:
        raise InputError("sensors", f"unknown sensor pool {pool!r}", " | ".join(SENSOR_POOLS))
    q = tuple(f"q{i + 1}" for i in range(n))
    dq = tuple(f"dq{i + 1}" for i in range(n))
    return {"q": q, "dq": dq, "ee": ("ee",), "all": q + dq + ("ee",)}[pool]


def _verdict(a, kind: str, members: tuple[str, ...], point: str) -> SetVerdict:
    from armrank.core.linear.info import REFERENCE_ID
    from armrank.core.nonlinear.accessibility import AccessibilityResult

    def test(r):
        return r.controllability if kind == "motors" else r.observability

    techs = {tid: (test(r).full if r.applicable else None) for tid, r in a.techniques.items() if tid != REFERENCE_ID}
    ref = a.techniques[REFERENCE_ID]
    rt = test(ref)
    d = rt.details.distance
    acc = a.accessibility
    lie = None
    if isinstance(acc, AccessibilityResult):
        lie = bool((acc.controllability if kind == "motors" else acc.observability).full)
    return SetVerdict(members, point, True, bool(rt.full), techs, None if d is None else d.upper,
                      None if d is None else d.certified, lie,
                      bool(a.point.free_equilibrium))


def _all_full(v: SetVerdict) -> bool:
    return v.reference and all(t is not False for t in v.techniques.values()) and v.lie is not False


def _request(base: Request, kind: str, members: tuple[str, ...], point: str, actuated) -> Request:
    if kind == "motors":
        return replace(base.with_choice(at=point), actuated=tuple(int(m) - 1 for m in members))
    return replace(base.with_choice(at=point), sensed=tuple(members), actuated=actuated)


def _search(base: Request, arm: Arm, kind: str, candidates: tuple[str, ...], points: tuple[str, ...],
            actuated=None, counter: _Counter | None = None) -> SetSearch:
    """Every subset of ``candidates`` (or the greedy path past :data:`EXHAUSTIVE`) at every point."""
    rows: list[SetVerdict] = []
    exhaustive = len(candidates) <= EXHAUSTIVE
    pruned_somewhere = False
    unsound = False
    from armrank.core.linear.info import REFERENCE_ID

    counter = counter or _Counter(0, None, None)
    what = "motors" if kind == "motors" else "sensors"
    if exhaustive:
        sets = [c for k in range(1, len(candidates) + 1) for c in itertools.combinations(candidates, k)]
        for p in points:
            full_here: list[frozenset] = []
            for s in sets:
                sub = next((f for f in full_here if f <= frozenset(s)), None)
                if sub is not None:
                    rows.append(SetVerdict(s, p, False, True, {}, None, None, True, True))
                    pruned_somewhere = True
                    counter.next(f"{what} {','.join(s)} at {p}: implied by {','.join(sorted(sub))}")
                    continue
                counter.next(f"{what} {','.join(s)} at {p}")
                v = _verdict(run(_request(base, kind, s, p, actuated), arm=arm).analysis, kind, s, p)
                rows.append(v)
                sound = kind == "sensors" or v.free_equilibrium
                if not sound:
                    unsound = True
                if _all_full(v) and sound:
                    full_here.append(frozenset(s))
    else:
        for p in points:
            chosen: tuple[str, ...] = ()
            while len(chosen) < len(candidates):
                tried = []
                for c in candidates:
                    if c in chosen:
                        continue
                    s = tuple(x for x in candidates if x in chosen or x == c)
                    counter.next(f"{what} {','.join(s)} at {p} (greedy)")
                    a = run(_request(base, kind, s, p, actuated), arm=arm).analysis
                    v = _verdict(a, kind, s, p)
                    rows.append(v)
                    ctr, obs = a.techniques[REFERENCE_ID].tests()
                    rk = (ctr if kind == "motors" else obs).rank
                    tried.append((rk, v.distance or 0.0, s, v))
                rk, _, s, v = max(tried, key=lambda t: (t[0], t[1]))
                chosen = s
                if v.reference:
                    break
    minimal = _minimal(rows, points)
    what = "controllable" if kind == "motors" else "observable"
    notes = [f"a set suffices where the exact reference is {what} at every point evaluated ({len(points)})"]
    if not exhaustive:
        notes.append(f"{len(candidates)} candidates (more than {EXHAUSTIVE}): a greedy search, not every subset; "
                     "the sets found are sufficient but not shown minimal")
    if pruned_somewhere:
        notes.append("supersets of a set found full by every technique, the reference and the Lie condition were not "
                     "re-evaluated (sound: " + ("more outputs only add rows to D0)" if kind == "sensors"
                                                 else "at a free equilibrium A0 does not depend on the motors, B0 only gains columns)"))
    if unsound:
        notes.append("the point is not a free equilibrium: each motor set holds it with its own u0 (or cannot hold it), "
                     "the equilibria change with the actuation, so every set was evaluated")
    return SetSearch(kind, candidates, rows, minimal, exhaustive, "; ".join(notes))


def _minimal(rows: list[SetVerdict], points: tuple[str, ...]) -> list[tuple[str, ...]]:
    """Inclusion-minimal sets that the reference finds full at every point (a skipped row counts as
    full: a subset was); by count, then the smallest distance over the points, the larger first."""
    by_set: dict[tuple[str, ...], list[SetVerdict]] = {}
    for r in rows:
        by_set.setdefault(r.members, []).append(r)
    good = {}
    for s, rs in by_set.items():
        if len({r.point for r in rs}) == len(points) and all(r.reference for r in rs):
            good[s] = min((r.distance for r in rs if r.distance is not None), default=float("inf"))
    minimal = [s for s in good if not any(set(t) < set(s) for t in good)]
    return sorted(minimal, key=lambda s: (len(s), -good[s]))


def placement(target: str, at: str = "origin", sensors: str = "q", *, n: int | None = None,
              sets: Mapping[str, str] | Sequence[str] | None = None, actuated: str | Sequence[int] | None = None) -> Placement:
    """Every motor set and every sensor set of ``target`` (module docstring) at ``at`` (``equilibria``: at every
    isolated free equilibrium); ``actuated`` the motors of the sensor search (default: the arm's own)."""
    every = isinstance(at, str) and at.strip() == "equilibria"
    request = Request.parse(target, n=n, sets=sets or (), actuated=actuated, at="origin" if every else at)
    return placement_of(request, sensors, every_equilibrium=every)


def placement_of(request: Request, sensors: str = "q", *, every_equilibrium: bool = False, arm: Arm | None = None,
                 progress: Progress | None = None, cancelled: Callable[[], bool] | None = None) -> Placement:
    """:func:`placement` of a :class:`Request`: at its point (or at every isolated free equilibrium), its spec,
    parameters and engine kept, its actuation and outputs replaced set by set (its ``actuated``, else the arm's
    own, are the motors of the sensor search); re-using ``arm`` when given.  ``progress(done, total, text)``
    hears of each set, and ``cancelled()`` turning true stops between sets with :class:`Cancelled`."""
    base = replace(request, at=Origin() if every_equilibrium else request.at, actuated=None, sensed=None)
    first = run(base, arm=arm, cancelled=cancelled)
    arm, model = first.arm, first.analysis.model
    pts = points_of(base, arm, every_equilibrium)
    motor_candidates = tuple(str(j + 1) for j in range(model.n))
    sensor_cands = sensor_candidates(sensors, model.n)
    counter = _Counter(_count(len(motor_candidates), len(pts)) + _count(len(sensor_cands), len(pts)), progress, cancelled)
    motors = _search(base, arm, "motors", motor_candidates, pts, counter=counter)
    io_act = first.analysis.io.actuated if request.actuated is None else run(replace(base, actuated=request.actuated), arm=arm).analysis.io.actuated
    sens = _search(base, arm, "sensors", sensor_cands, pts, actuated=tuple(io_act), counter=counter)
    if progress is not None:
        progress(counter.total, counter.total, "done")
    return Placement(model.name, model.n, pts, motors, sens, tuple(j + 1 for j in io_act), tuple(model.joint_types))
