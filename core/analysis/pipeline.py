"""One path from a target (preset name, spec file, URDF file, or an in-memory spec) to an :class:`Analysis`.

Every front end (the command line, the TUI, the golden files, the tests) states what it wants as a
:class:`~armrank.core.analysis.request.Request` and calls :func:`run` (or :func:`analyze_request`).  The path has four stages, each a
small function: build the model (:func:`build`), compile its numeric kernels (:func:`compile_kernels`),
choose the inputs, outputs and operating point (:func:`choose_io`, :func:`choose_point`), and run the
three techniques of the paper and the exact reference (``analyze``).  A caller may report progress
between the stages and cancel there, and may hand back the :class:`Arm` of an earlier run so that a
parameter edit re-uses the derived model and its compiled kernels (``with_params``).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from armrank.core.analysis.request import Request
from armrank.core.arms.targets import check_param_value, is_robot_file, resolve, resolve_spec
from armrank.core.errors import Cancelled, InputError
from armrank.core.text import file_name

if TYPE_CHECKING:  # the stages import sympy and numpy when they run: stating a Request (the TUI's start) costs nothing
    from armrank.core.analysis.analyze import Analysis
    from armrank.core.model.io import IO
    from armrank.core.model.protocol import ArmDynamics
    from armrank.core.operating.point import OperatingPoint

Progress = Callable[[int, int, str], None]
STAGES = 4  # build, compile, operating point, techniques: the steps ``progress`` counts
TECHNIQUES_STEP = 3  # the step at which the techniques run (the libraries are loaded and the model is built by then)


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


def choose_io(request: Request, arm: Arm) -> IO:
    """The inputs and outputs: the request's, checked against the arm, else the arm's own, else all joints
    actuated and all joint positions sensed."""
    from armrank.core.model.io import ALL, IO, check_motors, check_outputs, ee_unavailable

    model = arm.model
    motors = request.actuated if request.actuated is not None else arm.actuated
    outputs = request.sensed if request.sensed is not None else arm.sensed
    return IO(check_motors(ALL if motors is None else motors, model.n),
              [f"q{i + 1}" for i in range(model.n)] if outputs is None else check_outputs(outputs, model.n, ee_unavailable(model)))


def choose_point(request: Request, model, io: IO) -> OperatingPoint:
    """The operating point of the request on the model (its coordinates checked against the arm)."""
    from armrank.core.operating.point import point_at

    return point_at(request.at, model, io)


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
    model = with_params(arm.model, dict(request.params))
    step(2, f"operating point {request.at}")
    io = choose_io(request, arm)
    point = choose_point(request, model, io)
    step(TECHNIQUES_STEP, "running the techniques and the reference")
    analysis = analyze(model, point, io, on_stage=lambda text: step(TECHNIQUES_STEP, text))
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


__all__ = ["STAGES", "TECHNIQUES_STEP", "Arm", "Progress", "Request", "Run", "analyze_request", "build", "build_analysis", "choose_io",
           "choose_point", "compile_kernels", "label", "run", "with_params"]


def label(request: Request) -> str:
    """A short name of what a request analyses (``planar-chain (n=4)``, ``robot.urdf (base -> tool)``)."""

    if request.spec is not None:
        return request.spec.name
    target = str(request.target)
    if is_robot_file(target) or target.lower().endswith(".toml"):
        return file_name(target) + (f" ({request.base or 'root'} -> {request.tip})" if request.tip else "")
    return target + (f" (n={request.n})" if request.n else "")
