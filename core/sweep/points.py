"""A sweep's points held as columns: typed arrays per field, one record object made only when a point is read.

The batched path (:mod:`~armrank.core.sweep.batch`) computes every margin of a chunk as stacked arrays; making
three frozen records per point from them (a :class:`SweepPoint`, a
:class:`~armrank.core.sweep.margins.TechniquePoint` per technique, a
:class:`~armrank.core.sweep.margins.TestMargins` per rank test) cost about as much as the margins themselves (6-10
us a point of the 2R sweep's 30).  A :class:`PointColumns` keeps a chunk's batched points as those arrays;
:class:`GridPoints` is the grid's sequence of points (``SweepResult.points``): columns where the batched path made
the point, the record object where the pointwise path did (or a caller set one), ``None`` where not computed.
Reading ``points[i]`` makes the point's records from its columns, field for field what the batched path made
before (the same Python floats, bools and ints, so the JSON and ``.npz`` bytes are the same); the sweep itself
makes none.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any, overload

import numpy as np

from armrank.core.sweep.margins import TechniquePoint, TestMargins


@dataclass(frozen=True, slots=True)  # slots: 10^6 of them in a large sweep (1.7 GB with a dict each)
class SweepPoint:
    """One evaluated grid point: where (``index`` into the axes, ``q``, the holding ``u``), whether it is
    an equilibrium, and per technique its tests (``techniques`` None: not evaluated, not an equilibrium)."""

    index: list[int]
    q: np.ndarray
    u: np.ndarray
    equilibrium: bool
    solved_passive: bool
    lel_sigma_min: float | None = None  # smallest singular value of the end-effector Jacobian
    techniques: dict[str, TechniquePoint] | None = None


    @classmethod
    def from_json(cls, d: dict) -> SweepPoint:
        techs = d.get("techniques")
        return cls([int(i) for i in d["index"]], np.asarray(d["q"], float), np.asarray(d["u"], float),
                   bool(d["equilibrium"]), bool(d.get("solved_passive", False)), d.get("lel_sigma_min"),
                   None if techs is None else {k: TechniquePoint.from_json(t) for k, t in techs.items()})

    def metric(self, key: str, technique: str | None = None) -> float | None:
        """``key`` of the point itself (``equilibrium``, ``lel_sigma_min``) or of one technique."""
        if technique is None:
            v = {"equilibrium": self.equilibrium, "solved_passive": self.solved_passive,
                 "lel_sigma_min": self.lel_sigma_min}.get(key)
            return None if v is None else float(v)
        t = (self.techniques or {}).get(technique)
        return None if t is None else t.metric(key)


@dataclass
class TestColumns:
    """One rank test of one technique at the chunk's points (rows where the point was not evaluated: unused)."""

    rank: np.ndarray  # (k,) int: the staircase's controllable dimension, or 2n where the Kalman bound made it clear
    ran: np.ndarray  # (k,) bool: the staircase ran (method DECIDER), else the Kalman bound decided (KALMAN_BOUND)
    sigma_min: np.ndarray  # (k,) float64
    pbh: np.ndarray  # (k,) float64
    staircase: np.ndarray  # (k,) float64, read only where ``ran``
    tau: list | None = None  # (k,) the distance bracket (metric "distance"), as computed per point
    tau_lower: list | None = None


@dataclass
class PointColumns:
    """Batched grid points of one chunk: where (``flat``, ``index``, ``q``, the held ``u``), whether each is an
    equilibrium and had its passive joints solved, ``lel`` (None: not recorded), ``evaluated`` (the point has
    verdicts) and per technique (all applicable here) the columns of its rank tests (None: not asked for)."""

    flat: np.ndarray  # (k,) int64 flat grid indices
    index: np.ndarray  # (k, axes) int64
    q: np.ndarray  # (k, n)
    u: np.ndarray  # (k, n)
    equilibrium: np.ndarray  # (k,) bool
    solved: np.ndarray  # (k,) bool
    lel: np.ndarray | None  # (k,) float64
    evaluated: np.ndarray  # (k,) bool
    full_rank: int  # 2n: a rank at least this is full
    tests: dict[str, tuple[TestColumns | None, TestColumns | None]]  # technique -> (controllability, observability)
    methods: tuple[str, str] = ("", "")  # (staircase ran, Kalman bound decided)

    def __len__(self) -> int:
        return len(self.flat)

    def lists(self) -> _Lists:
        """The columns as Python lists (one conversion per column: what reading many points costs)."""
        return _Lists(self)

    def point(self, row: int, lists: _Lists | None = None):
        """The :class:`SweepPoint` of row ``row``, made from its columns."""
        L = lists or _Lists(self, row)
        r = row if lists is not None else 0
        techs: dict[str, TechniquePoint] | None = None
        if L.evaluated[r]:
            techs = {tid: _technique_point(True, None, _margins(c, r, self), _margins(o, r, self)) for tid, (c, o) in L.tests.items()}
        return _sweep_point(L.index[r], self.q[row], self.u[row], L.equilibrium[r], L.solved[r], L.lel[r], techs)


def maker(cls):
    """A fast constructor of the frozen, slotted dataclass ``cls``: its fields' values in order, each set through its
    slot (what the generated ``__init__`` does through ``object.__setattr__``, at a third of the cost; the body is
    unrolled, one slot setter call per field)."""
    names = [f.name for f in dataclasses.fields(cls)]
    env = {"new": object.__new__, "cls": cls} | {f"set_{k}": getattr(cls, k).__set__ for k in names}
    body = "".join(f"    set_{k}(o, {k})\n" for k in names)
    exec(f"def make({', '.join(names)}):\n    o = new(cls)\n{body}    return o\n", env)  # the field names only, from the dataclass
    return env["make"]


_test_margins = maker(TestMargins)
_sweep_point = maker(SweepPoint)
_technique_point = maker(TechniquePoint)


def column_metric(c: PointColumns, key: str, technique: str | None = None) -> tuple[np.ndarray, np.ndarray]:
    """``SweepPoint.metric(key, technique)`` at every row of ``c`` as floats (NaN where it is None), with ``c.flat``."""
    k = len(c)
    out = np.full(k, np.nan)
    if technique is None:
        if key == "equilibrium":
            out[:] = c.equilibrium
        elif key == "solved_passive":
            out[:] = c.solved
        elif key == "lel_sigma_min" and c.lel is not None:
            out[:] = c.lel
        return c.flat, out
    prefix, _, name = key.partition("_")
    pair = c.tests.get(technique)
    if pair is None or prefix not in ("ctrb", "obsv"):
        return c.flat, out
    t = pair[0] if prefix == "ctrb" else pair[1]
    if t is None:
        return c.flat, out
    ev = c.evaluated
    if name in ("sigma_min", "pbh", "rank"):
        out[ev] = getattr(t, name)[ev]
    elif name == "full":
        out[ev] = t.rank[ev] >= c.full_rank
    elif name == "staircase":
        at = ev & t.ran
        out[at] = t.staircase[at]
    elif name in ("tau", "tau_lower") and getattr(t, name) is not None:
        v = np.array([np.nan if x is None else x for x in getattr(t, name)], dtype=float)
        out[ev] = v[ev]
    elif name == "method":  # as SweepPoint.metric: float() of the method's text
        for r in np.flatnonzero(ev).tolist():
            out[r] = float(c.methods[0] if t.ran[r] else c.methods[1])
    return c.flat, out


class _Lists:
    """The columns of a :class:`PointColumns` as Python lists, all rows or one (``row``)."""

    def __init__(self, c: PointColumns, row: int | None = None) -> None:
        s = slice(None) if row is None else slice(row, row + 1)
        self.index = c.index[s].tolist()
        self.equilibrium, self.solved, self.evaluated = c.equilibrium[s].tolist(), c.solved[s].tolist(), c.evaluated[s].tolist()
        k = len(self.evaluated)
        self.lel = [None] * k if c.lel is None else c.lel[s].tolist()
        self.tests = {tid: tuple(None if t is None else _TestLists(t, s, c) for t in pair) for tid, pair in c.tests.items()}


class _TestLists:
    def __init__(self, t: TestColumns, s: slice, c: PointColumns) -> None:
        self.rank, ran = t.rank[s].tolist(), t.ran[s].tolist()
        self.method = [c.methods[0] if x else c.methods[1] for x in ran]
        self.sigma_min, self.pbh = t.sigma_min[s].tolist(), t.pbh[s].tolist()
        self.staircase = [v if x else None for v, x in zip(t.staircase[s].tolist(), ran, strict=True)]
        k = len(ran)
        self.tau = [None] * k if t.tau is None else t.tau[s]
        self.tau_lower = [None] * k if t.tau_lower is None else t.tau_lower[s]


def _margins(t: _TestLists | None, r: int, c: PointColumns) -> TestMargins | None:
    if t is None:
        return None
    k = t.rank[r]
    return _test_margins(k >= c.full_rank, k, t.method[r], t.sigma_min[r], t.pbh[r], t.staircase[r], t.tau[r], t.tau_lower[r])


@dataclass
class Chunk:
    """What a chunk's evaluation hands back: its batched points as columns and the other points as records."""

    columns: list[PointColumns] = field(default_factory=list)
    objects: list[tuple[int, Any]] = field(default_factory=list)  # (flat, SweepPoint)

    def __len__(self) -> int:
        return sum(len(c) for c in self.columns) + len(self.objects)

    def pairs(self) -> list[tuple[int, Any]]:
        """Every point as ``(flat, SweepPoint)``, in flat order."""
        out = list(self.objects)
        for c in self.columns:
            L = c.lists()
            out += [(f, c.point(r, L)) for r, f in enumerate(c.flat.tolist())]
        out.sort(key=lambda fr: fr[0])
        return out


class GridPoints(Sequence):
    """The points of a grid in C order over its axes (``None``: not computed), held as columns and records."""

    def __init__(self, total: int, points: Iterable[Any] | None = None) -> None:
        self._obj: list[Any] = [None] * total if points is None else list(points)
        if len(self._obj) != total:
            raise ValueError(f"{len(self._obj)} points for a grid of {total}")
        self._block = np.full(total, -1, dtype=np.int32)  # which of _columns holds the point (-1: none)
        self._row = np.zeros(total, dtype=np.int32)
        self._columns: list[PointColumns] = []
        self._cached: tuple[int, _Lists] | None = None

    def __len__(self) -> int:
        return len(self._obj)

    def count(self, value: Any = None) -> int:
        """``count(None)``: the points not computed; else as a list's count."""
        if value is None:
            return self._obj.count(None) - int(np.count_nonzero(self._block >= 0))
        return sum(p == value for p in self)

    @property
    def done(self) -> int:
        """The points computed."""
        return len(self._obj) - self.count(None)

    def put(self, chunk: Chunk) -> None:
        """A chunk's points into their places."""
        for c in chunk.columns:
            if len(c):
                self._block[c.flat] = len(self._columns)
                self._row[c.flat] = np.arange(len(c), dtype=np.int32)
                self._columns.append(c)
                for f in c.flat.tolist():
                    self._obj[f] = None
        for f, p in chunk.objects:
            self[f] = p

    def columns(self) -> list[PointColumns]:
        """The column blocks (each point of a block is read from it unless a record was set over it)."""
        return self._columns

    def rows_of(self, c: PointColumns) -> np.ndarray:
        """The rows of block ``c`` that hold their points still."""
        b = next(k for k, x in enumerate(self._columns) if x is c)
        return np.flatnonzero(self._block[c.flat] == b)

    def records(self) -> Iterator[tuple[int, Any]]:
        """``(flat, SweepPoint)`` of the points held as records."""
        return ((i, p) for i, p in enumerate(self._obj) if p is not None)

    def _get(self, i: int) -> Any:
        p = self._obj[i]
        if p is not None:
            return p
        b = int(self._block[i])
        if b < 0:
            return None
        c, r = self._columns[b], int(self._row[i])
        if self._cached is None or self._cached[0] != b:  # the block's lists kept for the next reads (in order, mostly)
            self._cached = (b, c.lists())
        return c.point(r, self._cached[1])

    @overload
    def __getitem__(self, i: int) -> Any: ...
    @overload
    def __getitem__(self, i: slice) -> list[Any]: ...

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self._get(k) for k in range(*i.indices(len(self)))]
        k = int(i)
        if k < 0:
            k += len(self)
        if not 0 <= k < len(self):
            raise IndexError("grid point index out of range")
        return self._get(k)

    def __setitem__(self, i: int, p: Any) -> None:
        k = int(i)
        if k < 0:
            k += len(self)
        self._obj[k] = p
        self._block[k] = -1

    def __iter__(self) -> Iterator[Any]:
        lists: dict[int, _Lists] = {}  # each block's lists made once while iterating
        blocks, rows = self._block.tolist(), self._row.tolist()
        for i, p in enumerate(self._obj):
            b = blocks[i]
            if p is not None or b < 0:
                yield p
                continue
            L = lists.get(b)
            if L is None:
                L = lists[b] = self._columns[b].lists()
            yield self._columns[b].point(rows[i], L)

    def __eq__(self, other: object) -> bool:
        if isinstance(other, (GridPoints, list)):
            return len(self) == len(other) and all(_same(a, b) for a, b in zip(self, other, strict=True))
        return NotImplemented

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return f"GridPoints({self.done} of {len(self)} computed)"


def _same(a: Any, b: Any) -> bool:
    if a is None or b is None:
        return a is b
    return (a.index == b.index and np.array_equal(a.q, b.q) and np.array_equal(a.u, b.u) and a.equilibrium == b.equilibrium
            and a.solved_passive == b.solved_passive and a.lel_sigma_min == b.lel_sigma_min and a.techniques == b.techniques)
