"""The grid of a sweep: its axes, what is evaluated at each point, and the points evaluated.

A grid is the product of :class:`Axis` values: joint coordinates (``q2=-pi:pi:181``) and model
parameters (``m3=0.1:1:10``), each parsed from one ``--over`` text (:func:`parse_over`).  A
:class:`SweepResult` holds one :class:`SweepPoint` per grid point, in C order over the axes, and is
written as canonical JSON (schema ``armrank.sweep/1``, :meth:`SweepResult.as_dict`).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np

from armrank.core.analysis.request import Request
from armrank.core.errors import InputError
from armrank.core.linear.registry import IDS
from armrank.core.model.protocol import ArmDynamics
from armrank.core.numbers import number
from armrank.core.operating.point import At
from armrank.core.sweep.points import GridPoints, SweepPoint, column_metric

__all__ = ["Axis", "GridPoints", "SweepOptions", "SweepPoint", "SweepResult", "chunks_of", "parse_over"]

SCHEMA = "armrank.sweep/2"
READ_SCHEMAS = ("armrank.sweep/1", SCHEMA)  # /1: a staircase at every point, no "kalman bound" method
TECHNIQUE_IDS = IDS
METRICS = ("controllability", "observability", "lel", "distance")
DEFAULT_METRICS = ("controllability", "observability", "lel")  # "distance" is opt-in: a Gu test per rank test and point
MAX_POINTS = 2_000_000


@dataclass
class Axis:
    """One axis of the grid: a joint coordinate (``kind`` "q", joint ``index``) or a model parameter."""

    name: str
    kind: str  # "q" (joint coordinate, index) | "param"
    values: np.ndarray
    index: int | None = None  # joint index for kind "q"


def parse_over(text: str, model: ArmDynamics) -> Axis:
    """``NAME=start:stop:count`` (inclusive, evenly spaced) or ``NAME=v1,v2,...``; NAME is ``qK`` or
    a parameter of the model."""
    field_name = "over"
    if "=" not in text:
        raise InputError(field_name, f"{text!r} is not NAME=start:stop:count", "q2=-pi:pi:181, m3=0.1:1:10, l1=0.2,0.3")
    name, spec = (s.strip() for s in text.split("=", 1))
    params = list(model.param_values())
    m = re.fullmatch(r"q(\d+)", name)
    if m:
        k = int(m.group(1))
        if not 1 <= k <= model.n:
            raise InputError(field_name, f"{name!r}: the arm has joints 1..{model.n}", f"q1..q{model.n}")
        kind, index = "q", k - 1
    elif name in params:
        kind, index = "param", None
    else:
        raise InputError(field_name, f"{name!r} is neither a joint coordinate nor a parameter of {model.name!r}",
                         f"q1..q{model.n}, " + ", ".join(params))
    f = f"over {name}"
    if ":" in spec:
        parts = spec.split(":")
        if len(parts) != 3:
            raise InputError(f, f"{spec!r} is not start:stop:count", "e.g. -pi:pi:181")
        a, b = number(parts[0], f), number(parts[1], f)
        try:
            cnt = int(parts[2]) if len(parts[2].strip()) <= 12 else MAX_POINTS + 1
        except ValueError:
            raise InputError(f, f"count {parts[2]!r} is not an integer", "an integer >= 1") from None
        if not 1 <= cnt <= MAX_POINTS:  # before anything is allocated
            raise InputError(f, f"count {parts[2].strip()} is out of range", f"1..{MAX_POINTS}, the grid's cap")
        values = np.linspace(a, b, cnt)
    else:
        if not spec.strip():
            raise InputError(f, "no values given", "start:stop:count or v1,v2,...")
        items = spec.split(",")
        if len(items) > MAX_POINTS:
            raise InputError(f, f"{len(items)} values", f"at most {MAX_POINTS} (the grid's cap)")
        values = np.array([number(p, f) for p in items])
    if kind == "param" and np.any(values < 0):
        raise InputError(f, "parameter values must be >= 0")
    return Axis(name, kind, values, index)


@dataclass(frozen=True)
class SweepOptions:
    """What each point records: the techniques and metrics, and ``hold``: ``"equilibria"`` solves the passive
    joints off the axes for an equilibrium and gives a point that is not one no verdicts; ``"any"`` evaluates it
    anyway (the linearization of a moving arm).  ``staircase``: ``"every"`` runs SLICOT's staircase at every
    point (each verdict decided as the pointwise rank test decides it, its margin recorded everywhere);
    ``"unclear"`` decides in batch where the Kalman bound makes full rank clear and runs it only at the other
    points (:mod:`~armrank.core.sweep.escalate`; ``ctrb_method`` says which decided, ``ctrb_staircase`` is
    recorded only where it ran).  The motors, outputs and ``--at`` point are the request's."""

    techniques: tuple[str, ...] = TECHNIQUE_IDS
    metrics: tuple[str, ...] = DEFAULT_METRICS
    hold: str = "equilibria"  # "equilibria" | "any"
    staircase: str = "every"  # "every" point, or only where the full rank is "unclear" (core/sweep/escalate.py)

    def __post_init__(self) -> None:
        if self.staircase not in STAIRCASE:
            raise InputError("staircase", f"unknown staircase rule {self.staircase!r}", ", ".join(STAIRCASE))


STAIRCASE = ("every", "unclear")


@dataclass
class SweepResult:
    """A sweep: its request (``None`` for a grid read from a file that names no target), axes, options and point
    ``at`` (the coordinates off the axes), and its points in grid order (None where not computed)."""

    request: Request | None
    model_name: str
    n: int
    axes: list[Axis]
    options: SweepOptions
    at: At
    actuated: list[int]
    sensed: list[str]
    points: GridPoints  # grid order (C order over the axes); None = not computed (a list given is wrapped)
    interrupted: bool = False
    workers: int = 1
    scheduler: str | None = None
    notes: list[str] = field(default_factory=list)
    stopped: str = ""  # why the run ended short of the grid other than by an interrupt (a chunk that timed out)

    def __post_init__(self) -> None:
        if not isinstance(self.points, GridPoints):
            self.points = GridPoints(len(self.points), self.points)

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(a.values) for a in self.axes)

    @property
    def done(self) -> int:
        return self.points.done

    def grid(self, key: str, technique: str | None = None) -> np.ndarray:
        """A float grid of one metric (NaN where not computed): ``key`` like ``ctrb_pbh``,
        ``obsv_sigma_min``, ``controllable``, ``lel_sigma_min``, ``equilibrium``."""
        out = np.full(len(self.points), np.nan)
        for i, p in self.points.records():
            v = p.metric(key, technique)
            if v is not None:
                out[i] = v
        for c in self.points.columns():
            rows = self.points.rows_of(c)
            if rows.size:
                flat, v = column_metric(c, key, technique)
                out[c.flat[rows]] = v[rows]
        return out.reshape(self.shape)


def chunks_of(total: int, workers: int, chunk: int | None = None) -> list[list[int]]:
    """The flat grid indices cut into chunks (``chunk`` points each, else about 8 chunks per worker, at most 2000 points)."""
    size = chunk or max(1, min(2000, math.ceil(total / max(1, 8 * workers))))
    return [list(range(s, min(total, s + size))) for s in range(0, total, size)]
