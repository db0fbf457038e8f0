"""One path from a target (preset name, spec file, URDF file, or an in-memory spec) to an :class:`Analysis`.

Every front end (the command line, the TUI, the golden files, the tests) states what it wants as a
:class:`Request` and calls :func:`run` (or :func:`analyze_request`).  The path has four stages, each a
small function: build the model (:func:`build`), compile its numeric kernels (:func:`compile_kernels`),
choose the inputs, outputs and operating point (:func:`choose_io`, :func:`choose_point`), and run the
three techniques of the paper and the exact reference (``analyze``).  A caller may report progress
between the stages and cancel there, and may hand back the :class:`Arm` of an earlier run so that a
parameter edit re-uses the derived model and its compiled kernels (``with_params``).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from armrank.core.arms.spec import ArmSpec
from armrank.core.arms.targets import check_param_value, resolve, resolve_spec
from armrank.core.errors import Cancelled, InputError

if TYPE_CHECKING:  # the stages import sympy and numpy when they run: stating a Request (the TUI's start) costs nothing
    from armrank.core.analysis.analyze import Analysis
    from armrank.core.model.io import IO
    from armrank.core.model.protocol import ArmDynamics
    from armrank.core.operating.point import OperatingPoint

Progress = Callable[[int, int, str], None]
STAGES = 4  # build, compile, operating point, techniques: the steps ``progress`` counts


@dataclass(frozen=True)
class Request:
    """What to analyse and how: a ``target`` (preset name, ``.toml`` spec or ``.urdf`` path) or an in-memory
    ``spec``, and the options every front end shares.

    ``sets`` are overrides applied before the model is built (spec field paths such as ``links.2.mass``,
    or a parameter name such as ``m2``; text as typed).  ``params`` are parameter values set on the built
    model by ``with_params`` (nothing re-derived).  ``actuated`` and ``sensed`` are text in the grammar of
    :mod:`armrank.core.model.io` (``"1,3"``, ``"all"``, ``"q1,ee"``) or the chosen joints (0-based) and
    outputs; ``None`` takes the arm's own (its spec's or preset's), else every joint and every position.
    """

    target: str | None = None
    spec: ArmSpec | None = None
    n: int | None = None
    sets: Mapping[str, str] = field(default_factory=dict)
    params: Mapping[str, float] = field(default_factory=dict)
    base: str | None = None
    tip: str | None = None
    engine: str = "auto"
    actuated: str | Sequence[int] | None = None
    sensed: str | Sequence[str] | None = None
    at: str = "origin"

    def __post_init__(self) -> None:
        if (self.target is None) == (self.spec is None):
            raise InputError("target", "give either a target or a spec", "a preset name, a .toml or .urdf path, or a spec")
        if self.spec is not None and self.n is not None:
            raise InputError("n", "a spec fixes its number of links", "omit n, or add or remove links in the spec")
        if self.spec is not None and (self.base is not None or self.tip is not None):
            raise InputError("base" if self.base is not None else "tip", "only a URDF target has links to choose", "a path ending in .urdf")
        if self.actuated is not None and not isinstance(self.actuated, str):
            object.__setattr__(self, "actuated", tuple(self.actuated))
        if self.sensed is not None and not isinstance(self.sensed, str):
            object.__setattr__(self, "sensed", tuple(self.sensed))


@dataclass(frozen=True)
class Arm:
    """A built model (before ``params``) and the arm's own motors (0-based) and sensors, ``None`` for
    all joints / all positions: the defaults of a request that does not choose them."""

    model: ArmDynamics
    actuated: tuple[int, ...] | None
    sensed: tuple[str, ...] | None

    @classmethod
    def of(cls, model: ArmDynamics, actuated: Sequence[int] | None, sensed: Sequence[str] | None) -> Arm:
        """An arm from :func:`~armrank.core.arms.targets.resolve`'s triple.  A spec's empty ``sensed`` list
        is no choice (all positions); an empty ``actuated`` set is one (no motors)."""
        return cls(model, tuple(actuated) if actuated is not None else None, tuple(sensed) if sensed else None)


@dataclass(frozen=True)
class Run:
    """The analysis of a request, the arm it was built from (hand it back to re-use it), and timings."""

    analysis: Analysis
    arm: Arm
    build_s: float  # building (or re-using) and compiling the model
    analyse_s: float  # operating point and techniques
    built: bool  # whether this run built the model (False: the given arm was re-used)
    compiled: bool  # whether this run compiled the model's kernels


def build(request: Request) -> Arm:
    """The model of a request and its own defaults (core/arms/targets.resolve: the one place they come from)."""
    if request.spec is not None:
        model, act, sens = resolve_spec(request.spec, dict(request.sets), request.engine)
    else:
        assert request.target is not None  # a Request holds a target or a spec (__post_init__)
        model, act, sens = resolve(request.target, request.n, dict(request.sets), base=request.base, tip=request.tip,
                                   engine=request.engine)
    return Arm.of(model, act, sens)


def is_symbolic(model: ArmDynamics) -> bool:
    """Whether ``model`` is symbolic (it has kernels to compile; a numeric chain has none)."""
    return model.symbolic


def needs_compiling(model: ArmDynamics) -> bool:
    """Whether a symbolic model's kernels are still to be compiled."""
    return model.symbolic and "kernels" not in model.__dict__


def compile_kernels(model: ArmDynamics) -> None:
    """Compile what every analysis evaluates, once per derived model (its ``with_params`` copies share them)."""
    from armrank.core.model.protocol import has_expressions

    if has_expressions(model):
        model.kernels.compile_analysis()


def with_params(model, params: Mapping[str, float]):
    """``model`` with some parameter values replaced, sharing its compiled kernels."""
    if not params:
        return model
    names = sorted(str(getattr(s, "name", s)) for s in model.params)
    unknown = sorted(set(params) - set(names))
    if unknown:
        raise InputError(unknown[0], f"not a parameter of {model.name!r}", ", ".join(names))
    merged = {**{str(getattr(s, "name", s)): v for s, v in model.params.items()}, **params}
    for k, v in params.items():  # the rule --set applies, whichever front end set it
        check_param_value(k, float(v), strict=model.kind == "verbatim", values=merged)
    return model.with_params(dict(params))


def choose_io(actuated: str | Sequence[int] | None, sensed: str | Sequence[str] | None, arm: Arm) -> IO:
    """The inputs and outputs: the chosen ones (a :class:`Request`'s forms), checked by the one grammar, else
    the arm's own, else all joints actuated and all joint positions sensed."""
    from armrank.core.model.io import IO, ee_unavailable, parse_actuated, parse_sensed

    model = arm.model
    act = actuated if actuated is not None else arm.actuated
    if act is None or isinstance(act, str):
        chosen_act = parse_actuated(act, model.n)
    else:
        chosen_act = parse_actuated(",".join(str(j + 1) for j in act), model.n) if act else []
    sens = sensed if sensed is not None else arm.sensed
    if sens is None or isinstance(sens, str):
        chosen_sens = parse_sensed(sens, model.n, ee_unavailable(model))
    else:
        chosen_sens = parse_sensed(list(sens), model.n, ee_unavailable(model)) if sens else []
    return IO(chosen_act, chosen_sens)


def choose_point(request: Request, model, io: IO) -> OperatingPoint:
    """The operating point ``request.at`` (``origin``, ``q=...``, ``equilibrium:K``)."""
    from armrank.core.operating.point import parse_at

    return parse_at(request.at or "origin", model, io)


def _never() -> bool:
    return False


def _silent(step: int, total: int, text: str) -> None:
    """The progress callback when nobody listens."""


def run(request: Request, *, arm: Arm | None = None, progress: Progress | None = None,
        cancelled: Callable[[], bool] | None = None) -> Run:
    """Analyse a request through the four stages; ``arm`` (from an earlier :class:`Run` of the same target)
    skips the build.  Raises :class:`Cancelled` when ``cancelled()`` turns true between stages."""
    from armrank.core.analysis.analyze import analyze

    progress = progress or _silent
    cancelled = cancelled or _never

    def step(k: int, text: str) -> None:
        if cancelled():
            raise Cancelled()
        progress(k, STAGES, text)

    t0 = time.perf_counter()
    built = arm is None
    if arm is None:
        step(0, f"deriving the model of {label(request)}")
        arm = build(request)
    compiling = needs_compiling(arm.model)
    step(1, "compiling the numeric kernels" if compiling else "kernels ready" if is_symbolic(arm.model) else "numeric model ready")
    compile_kernels(arm.model)
    t1 = time.perf_counter()
    model = with_params(arm.model, request.params)
    step(2, f"operating point {request.at}")
    io = choose_io(request.actuated, request.sensed, arm)
    point = choose_point(request, model, io)
    step(3, "running the techniques and the reference")
    analysis = analyze(model, point, io, on_stage=lambda text: step(3, text))
    t2 = time.perf_counter()
    progress(4, STAGES, "done")
    return Run(analysis, arm, t1 - t0, t2 - t1, built, compiling)


def analyze_request(request: Request, *, arm: Arm | None = None, progress: Progress | None = None,
                    cancelled: Callable[[], bool] | None = None) -> Analysis:
    """The :class:`Analysis` of a request (:func:`run` without the timings)."""
    return run(request, arm=arm, progress=progress, cancelled=cancelled).analysis


def build_analysis(target: str, **options) -> Analysis:
    """``analyze_request(Request(target, **options))``: a target name or path and the request's options."""
    return analyze_request(Request(target, **options))


def label(request: Request) -> str:
    """A short name of what a request analyses (``planar-chain (n=4)``, ``robot.urdf (base -> tool)``)."""
    import os

    if request.spec is not None:
        return request.spec.name
    target = str(request.target)
    if target.lower().endswith((".urdf", ".toml")):
        return os.path.basename(target) + (f" ({request.base or 'root'} -> {request.tip})" if request.tip else "")
    return target + (f" (n={request.n})" if request.n else "")
