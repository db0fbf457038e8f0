"""The request: what to analyse, read once at the door.

Every front end (the command line, the TUI, the Python API, sweeps, placement, the golden files) states what it
wants as one frozen :class:`Request`.  Text in the command line's grammar (``at="q=pi/2,0"``, ``actuated="1,3"``,
``sensed="q1,dq2"``, ``sets=["m2=0.5"]``) is parsed when the request is made, by the parsers of the layers that
own each grammar (:func:`~armrank.core.operating.point.parse_point`, :func:`~armrank.core.model.io.parse_motors`,
:func:`~armrank.core.model.io.parse_outputs`, :func:`parse_sets`), so a request holds typed values only and a
bad one fails before anything is derived; what needs the arm (a joint that exists, the number of coordinates)
is checked when the arm is built (:mod:`~armrank.core.analysis.pipeline`).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

from armrank.core.arms.spec import ArmSpec
from armrank.core.errors import InputError
from armrank.core.model.io import Motors, parse_motors, parse_outputs
from armrank.core.operating.point import At, Origin, parse_point

Sets = tuple[tuple[str, str], ...]  # spec field paths or parameter names, and the value as typed (a TOML value)
Params = tuple[tuple[str, float], ...]


def parse_sets(items: Mapping[str, str] | Iterable[str] | Iterable[tuple[str, str]] | None) -> Sets:
    """``--set path=value`` overrides: texts ``"m2=0.5"``, ``(path, value)`` pairs or a mapping; a later value for
    the same path wins; the value stays text (the spec's field decides its type)."""
    if not items:
        return ()
    pairs = items.items() if isinstance(items, Mapping) else items
    out: dict[str, str] = {}
    for it in pairs:
        if isinstance(it, str):
            if "=" not in it:
                raise InputError("set", f"{it!r} is not of the form path=value", "path=value, e.g. m2=0.5")
            k, v = it.split("=", 1)
        else:
            k, v = it
        if not isinstance(k, str) or not isinstance(v, str):
            raise InputError("set", f"{(k, v)!r} is not a path and a value as text", "path=value, e.g. m2=0.5")
        k = k.strip()
        if not k:
            raise InputError("set", f"{it!r} has an empty path", "path=value")
        out.pop(k, None)
        out[k] = v.strip()
    return tuple(out.items())


def _params(items: Mapping[str, float] | Iterable[tuple[str, float]] | None) -> Params:
    pairs = items.items() if isinstance(items, Mapping) else (items or ())
    out: dict[str, float] = {}
    for k, v in pairs:
        if not isinstance(k, str) or isinstance(v, bool) or not isinstance(v, int | float):
            raise InputError("params", f"{k!r}: {v!r} is not a parameter name and a number", "name: number, e.g. m2: 0.5")
        out[k] = float(v)
    return tuple(sorted(out.items()))


@dataclass(frozen=True)
class Request:
    """What to analyse and how: a ``target`` (preset name, ``.toml`` spec or ``.urdf`` path) or an in-memory
    ``spec``, and the options every front end shares, typed.

    ``sets`` override spec fields (``links.2.mass``) or parameters (``m2``) before the model is built;
    ``params`` are values set on the built model (nothing re-derived: the TUI's Parameters tab).
    ``actuated``: 0-based joints with a motor, ``"all"``, or ``None`` for the arm's own (its spec's or
    preset's, else all); ``sensed``: output names (``q1``, ``dq2``, ``ee``) or ``None`` for the arm's own (else
    every joint position); ``at``: :class:`~armrank.core.operating.point.Origin`, ``Configuration`` or
    ``Equilibrium``.  Text in the command line's grammar is accepted for each and parsed here.
    """

    target: str | None = None
    spec: ArmSpec | None = None
    n: int | None = None
    sets: Sets = ()
    params: Params = ()
    base: str | None = None
    tip: str | None = None
    engine: str = "auto"
    actuated: Motors | None = None
    sensed: tuple[str, ...] | None = None
    at: At = Origin()

    def __post_init__(self) -> None:
        if (self.target is None) == (self.spec is None):
            raise InputError("target", "give either a target or a spec", "a preset name, a .toml or .urdf path, or a spec")
        if self.target is not None and not isinstance(self.target, str):
            raise InputError("target", f"{self.target!r} is not a name or a path", "a preset name, a .toml or .urdf path")
        if self.spec is not None and self.n is not None:
            raise InputError("n", "a spec fixes its number of links", "omit n, or add or remove links in the spec")
        if self.spec is not None and (self.base is not None or self.tip is not None):
            raise InputError("base" if self.base is not None else "tip", "only a URDF target has links to choose", "a path ending in .urdf")
        if self.n is not None and (isinstance(self.n, bool) or not isinstance(self.n, int)):
            raise InputError("n", f"{self.n!r} is not a number of links", "a whole number")
        # text given straight to the constructor (tests, a notebook) is parsed too: the parsed forms replace the
        # given ones once, here (each parser takes its own output unchanged)
        set_ = object.__setattr__
        set_(self, "sets", parse_sets(self.sets))
        set_(self, "params", _params(self.params))
        if self.actuated is not None:
            set_(self, "actuated", parse_motors(self.actuated))
        if self.sensed is not None:
            set_(self, "sensed", parse_outputs(self.sensed))
        set_(self, "at", parse_point(self.at if self.at is not None else "origin"))

    @classmethod
    def parse(cls, target: str | None = None, *, spec: ArmSpec | None = None, n: int | None = None,
              sets: Mapping[str, str] | Iterable[str] | Iterable[tuple[str, str]] | None = None,
              params: Mapping[str, float] | None = None, base: str | None = None, tip: str | None = None,
              engine: str = "auto", actuated: str | Sequence[int] | None = None, sensed: str | Sequence[str] | None = None,
              at: str | At = "origin") -> Request:
        """The request of options in the command line's grammar (``at="q=pi/2,0"``, ``actuated="1,3"``,
        ``sensed="q1,ee"``, ``sets=["m2=0.5"]``): the one parser of the command line, the TUI and the Python API."""
        return cls(target, spec, n, parse_sets(sets), _params(params), base, tip, engine,
                   None if actuated is None else parse_motors(actuated), None if sensed is None else parse_outputs(sensed),
                   parse_point(at))

    # --- the forms other requests and files need -------------------------------------------------
    def arm(self) -> Request:
        """The part of the request that builds the model (target or spec, n, sets, base, tip, engine): what a sweep's
        worker builds once, and the key of its per-process cache."""
        return Request(self.target, self.spec, self.n, self.sets, (), self.base, self.tip, self.engine)

    def key(self) -> tuple[Any, ...]:
        """A hashable identity of :meth:`arm` (a spec by its text)."""
        return (self.target, repr(self.spec) if self.spec is not None else None, self.n, self.sets, self.base, self.tip, self.engine)

    def with_choice(self, *, actuated: str | Sequence[int] | None = None, sensed: str | Sequence[str] | None = None,
                    at: At | str | None = None) -> Request:
        """This request with other motors, outputs or operating point (each ``None``: unchanged; text parsed)."""
        changes: dict[str, Any] = {}
        if actuated is not None:
            changes["actuated"] = parse_motors(actuated)
        if sensed is not None:
            changes["sensed"] = parse_outputs(sensed)
        if at is not None:
            changes["at"] = parse_point(at)
        return replace(self, **changes)


    def with_params(self, params: Mapping[str, float]) -> Request:
        """This request with the model's parameter values ``params`` (the TUI's Parameters tab)."""
        return replace(self, params=_params(params))


def motors_text(motors: Motors | None) -> str | None:
    """The command line's form of a choice of motors (``1,3``, ``all``, ``none``), ``None`` for the arm's own."""
    if motors is None:
        return None
    if isinstance(motors, str):  # ALL
        return "all"
    return ",".join(str(j + 1) for j in motors) or "none"


def outputs_text(outputs: tuple[str, ...] | None) -> str | None:
    """The command line's form of a choice of outputs (``q1,dq2``), ``None`` for the arm's own."""
    return None if outputs is None else ",".join(outputs)
