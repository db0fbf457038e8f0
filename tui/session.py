"""What the terminal UI asks of the core beside the analysis itself, without any widget: parameter
checks as they are typed, the equilibria to pick from, and export through the report engine.

The analysis is the core's one path (:mod:`armrank.core.analysis.pipeline`): the screens state a
``Request`` and run it in a worker with progress and cancellation; a parameter edit hands back the
built ``Arm`` so that nothing is derived or compiled again.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass


def check_param(name: str, text: str, values: dict[str, float] | None = None, strict: bool = False) -> float:
    """A parameter value typed by the user; raises ``InputError`` naming the parameter.

    The rule is the core's, the one ``--set`` applies (:func:`~armrank.core.arms.targets.check_param_value`):
    ``strict`` for the paper's printed models (every parameter but ``g`` positive), else masses and lengths
    positive, friction, inertia and centre of mass (at most the link length in ``values``) >= 0.
    """
    from armrank.core.arms.targets import check_param_value, parse_float

    return check_param_value(name, parse_float(name, text.strip()), strict=strict, values=values)


def spec_with_params(spec: dict, params: dict[str, float]) -> tuple[dict, set[int]]:
    """The editor's spec dict with the Parameters tab's values at their spec fields (``m2`` ->
    ``links.2.mass``, ``g`` -> ``gravity``), and the 1-based links they touched.

    Each value lands on its own field only, as ``with_params`` set it on the analysed model: a new
    length does not move the centre of mass, a new mass does not change the inertia.  Raises
    ``InputError`` for a name that is no field of the spec.
    """
    from armrank.core.arms.spec import field_path, param_field, set_field
    from armrank.core.errors import InputError

    out, links = copy.deepcopy(spec), set()
    for name, v in params.items():
        path = param_field(name, str(spec.get("kind", "planar")))
        if path is None:
            raise InputError(name, "not a field of the editor's arm", "m, l, lc, I, b with a link number, or g")
        out = set_field(out, path, float(v))
        link, _ = field_path(path)
        if link is not None:
            links.add(link)
    return out, links


@dataclass
class Equilibria:
    points: list[tuple[str, str]]  # (label, at-text)
    message: str


def equilibria(model, actuated: list[int], sensed: list[str]) -> Equilibria:
    """The enumerated equilibria as ``(label, "equilibrium:K")``; a message when there are none.

    ``K`` counts from 0 (the command line's ``--at equilibrium:K``, a contract) while joints count from 1,
    so each label says both: ``equilibrium 0 (--at equilibrium:0): ...``."""
    from armrank.core.model.io import IO

    try:
        from armrank.core.operating.equilibria import find_equilibria
    except ImportError:
        return Equilibria([], "equilibrium enumeration is not available in this build")
    eqs = find_equilibria(model, IO(list(actuated), list(sensed)))
    pts = [(f"equilibrium {k} (--at equilibrium:{k})  {p.label}  q=[{_coords(p)}]", f"equilibrium:{k}")
           for k, p in enumerate(eqs.points)]
    message = getattr(eqs, "message", "") or ("" if pts else "no isolated equilibria")
    if pts:
        message = (message.rstrip(".") + ". " if message else "") + "The list counts from 0, as --at equilibrium:K does; joints count from 1."
    return Equilibria(pts, message)


def export(analyses: list, path: str, progress=None, cancel=None) -> str:
    """Write a report through the report engine; returns the path written.  ``progress(text)``
    hears of each stage (the report engine's); ``cancel`` (a :class:`~armrank.reports.files.Cancellation`)
    stops it before the file is written."""
    import os

    from armrank.core.errors import InputError
    from armrank.reports.render import FORMATS, render_report

    path = os.path.expanduser(path.strip())
    if not path:
        raise InputError("path", "no file name given", "a path ending in " + ", ".join(FORMATS))
    suffix = os.path.splitext(path)[1].lower()
    if suffix not in FORMATS:
        raise InputError("path", f"unknown report format {suffix or '(no suffix)'!r}", ", ".join(FORMATS))
    try:
        out = render_report(analyses, path, progress=progress, cancel=cancel)
    except ValueError as e:
        if isinstance(e, InputError):
            raise
        raise InputError("path", f"unknown report format {suffix!r}", ", ".join(FORMATS)) from None
    return os.path.abspath(str(out))


def path_problem(path: str, formats: tuple[str, ...] | None = None) -> str | None:
    """What is wrong with writing a file at ``path`` (no name, a suffix not in ``formats``, a missing or read-only
    folder: :func:`armrank.reports.files.check_writable`), or None: the export dialog stays open with it."""
    import os

    from armrank.core.errors import InputError
    from armrank.reports.files import check_writable
    from armrank.tui.fields import describe

    path = os.path.expanduser(path.strip())
    try:
        if not path:
            raise InputError("path", "no file name given", "a path ending in " + ", ".join(formats or ()))
        suffix = os.path.splitext(path)[1].lower()
        if formats is not None and suffix not in formats:
            raise InputError("path", f"unknown report format {suffix or '(no suffix)'!r}", ", ".join(formats))
        check_writable(path, "path")
    except InputError as e:
        return describe(e)
    return None


def report_formats() -> tuple[str, ...]:
    from armrank.reports.render import FORMATS

    return tuple(FORMATS)


def sweep_request(request, model):
    """The request a sweep of the results screen runs: for a target, its Parameters tab's values become ``--set``
    texts (``repr`` of the value, exact), so that a grid exported from the TUI records its target as
    ``armrank sweep`` does and the command shown computes the same bytes; an arm that lives only in the editor
    keeps its spec and parameters (it has no file to name).

    ``--set l2=`` on a derived arm also moves its centre of mass with the length, which the tab does not: then
    ``lc2`` is set too, to the value analysed."""
    import re
    from dataclasses import replace

    if request.target is None:
        return request
    names = {str(getattr(s, "name", s)): v for s, v in model.params.items()}
    params = dict(request.params)
    sets = {**dict(request.sets), **{k: repr(float(v)) for k, v in params.items()}}
    for name in params:
        m = re.fullmatch(r"l(\d+)", name)
        if m and f"lc{m[1]}" in names and f"lc{m[1]}" not in sets:
            sets[f"lc{m[1]}"] = repr(float(names[f"lc{m[1]}"]))
    return replace(request, sets=sets, params=())


def sweep_command(request, overs: list[str], opts, output: str) -> str:
    """The ``armrank sweep`` command that computes the same grid as the TUI's sweep (same JSON bytes)."""
    import shlex

    from armrank.core.analysis.request import motors_text, outputs_text

    words = ["armrank", "sweep", request.target]
    if request.n is not None:
        words += ["--n", str(request.n)]
    for k, v in request.sets:
        words += ["--set", f"{k}={v}"]
    if request.base is not None:
        words += ["--base", request.base]
    if request.tip is not None:
        words += ["--tip", request.tip]
    for o in overs:
        words += ["--over", o]
    words += ["--actuated", motors_text(request.actuated) or "all"]
    if request.sensed:
        words += ["--sensed", outputs_text(request.sensed)]
    words += ["--at", str(request.at)]
    for t in opts.techniques:
        words += ["--technique", t]
    if opts.staircase != "unclear":  # the command line's default
        words += ["--staircase", opts.staircase]
    words += ["-o", output]
    return " ".join(shlex.quote(w) for w in words)


SWEEP_FORMATS = (".json", ".html", ".pdf")


def export_sweep(result, path: str, margin: str, progress=None, cancel=None) -> str:
    """Write a sweep: its grid (``.json``, the bytes of ``armrank sweep -o``) or its report (``.html``,
    ``.pdf``, as ``armrank sweep --report``); ``progress`` and ``cancel`` as for :func:`export`."""
    import os

    from armrank.core.errors import InputError
    from armrank.core.linear.info import REFERENCE_ID
    from armrank.reports.sweep import write_sweep, write_sweep_report

    path = os.path.expanduser(path.strip())
    suffix = os.path.splitext(path)[1].lower()
    if suffix not in SWEEP_FORMATS:
        raise InputError("path", f"unknown sweep format {suffix or '(no suffix)'!r}", ", ".join(SWEEP_FORMATS))
    if suffix == ".json":
        if progress:
            progress("writing the grid")
        return os.path.abspath(write_sweep(result, path, cancel))
    tech = REFERENCE_ID if REFERENCE_ID in result.options.techniques else result.options.techniques[0]
    return os.path.abspath(write_sweep_report(result, path, tech, margin, progress=progress, cancel=cancel))


def _coords(p) -> str:
    """An equilibrium's coordinates as listed: exact (``pi``, ``-pi/2``) where it was found in closed form."""
    return ",".join(x.text for x in p.exact) if p.exact is not None else ",".join(f"{v:.3g}" for v in p.q)
