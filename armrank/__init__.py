"""armrank: is a robotic arm controllable and observable, and why do the techniques disagree?

The public Python API, one function per task; every one goes through the same path as the command line
(:mod:`armrank.core.analysis.pipeline`), so a notebook, a script and ``armrank analyze`` give the same
answer.  Nothing heavy is imported until a function is called (``import armrank`` stays cheap: the
command line starts through this package).

```pycon
>>> import armrank
>>> a = armrank.analyze("pendubot", at="q=pi/2,0")
>>> ref = a.techniques["reference"]
>>> ref.controllability.rank, ref.controllability.full
(2, False)
>>> ref.controllability.details.decision
'confirmed at 50 digits'
>>> armrank.analyze("pendubot", at="q=1.5707963267948966,0").techniques["reference"].controllability.details.decision
"deficient at the input's precision"

```
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from pathlib import Path

    from armrank.core.analysis.analyze import Analysis
    from armrank.core.analysis.placement import Placement
    from armrank.core.analysis.request import Request
    from armrank.core.model.protocol import ArmDynamics
    from armrank.core.sweep.grid import SweepResult

__all__ = ["Request", "analyze", "load", "placement", "report", "sweep", "__version__"]


def __getattr__(name: str) -> Any:
    if name == "__version__":
        from importlib.metadata import version

        return version("armrank")
    if name == "Request":  # the typed request every front end builds (lazy: importing it costs nothing here)
        from armrank.core.analysis.request import Request

        return Request
    raise AttributeError(f"module 'armrank' has no attribute {name!r}")


def _html(kind: str) -> Any:
    """The ``text/html`` formatter of ``kind`` (``analysis``, ``sweep``, ``placement``): reports/notebook.py, imported
    the first time a cell shows one."""

    def show(obj: object) -> str:
        from armrank.reports import notebook

        return str(getattr(notebook, f"{kind}_html")(obj))

    return show


def _display_in_notebooks() -> None:
    """In IPython / Jupyter, an analysis, a sweep and a placement display as the HTML report's compact view.

    The core's dataclasses cannot have a ``_repr_html_`` that calls the reports (the "core is headless" import
    contract forbids armrank.core importing armrank.reports even inside a function), so the display is registered
    here, by class name (no import of the class or of the reports until a cell shows one), when IPython runs."""
    import sys

    ipython = sys.modules.get("IPython")
    ip = ipython.get_ipython() if ipython is not None and hasattr(ipython, "get_ipython") else None
    formatters = getattr(getattr(ip, "display_formatter", None), "formatters", None)
    if not formatters or "text/html" not in formatters:
        return
    html = formatters["text/html"]
    for module, name, kind in (("armrank.core.analysis.analyze", "Analysis", "analysis"),
                               ("armrank.core.sweep.grid", "SweepResult", "sweep"),
                               ("armrank.core.analysis.placement", "Placement", "placement")):
        html.for_type_by_name(module, name, _html(kind))


_display_in_notebooks()


def analyze(target: str | Request, *, at: str = "origin", actuated: str | Sequence[int] | None = None,
            sensed: str | Sequence[str] | None = None, n: int | None = None, sets: Mapping[str, str] | None = None,
            engine: str = "auto", base: str | None = None, tip: str | None = None) -> Analysis:
    """The three techniques of Rubio et al. (2022) and the exact reference at one operating point.

    ``target`` is a preset name (``armrank presets``), a ``.toml`` spec or a ``.urdf`` path; the options are
    those of ``armrank analyze`` in the same grammar (``at="q=pi/2,0"`` or ``"equilibrium:3"``, ``actuated="1"``,
    ``sensed="q1,dq2"``, ``sets={"m2": "0.05"}``).  Bad input raises :class:`armrank.core.errors.InputError`
    naming the field.

    ```pycon
    >>> import armrank
    >>> a = armrank.analyze("pendubot", at="equilibrium:3")
    >>> [x.text for x in a.point.exact]
    ['pi', '0']
    >>> a.techniques["modified_linear"].verdict
    'uncontrollable, observable'

    ```

    A :class:`armrank.Request` (the typed form every front end builds; text is parsed when it is made) may be
    given instead of a target, with no options:

    ```pycon
    >>> r = armrank.Request.parse("pendubot", at="q=pi, 0", actuated="1")
    >>> r.at, r.actuated
    (Configuration(q=(Number(text='pi', value=3.141592653589793), Number(text='0', value=0.0))), (0,))
    >>> str(r.at), armrank.analyze(r).techniques["reference"].verdict
    ('q=pi,0', 'controllable, observable')

    ```
    """
    from armrank.core.analysis.pipeline import analyze_request
    from armrank.core.analysis.request import Request

    if isinstance(target, Request):
        return analyze_request(target)
    return analyze_request(Request.parse(target, n=n, sets=sets or (), base=base, tip=tip, engine=engine,
                                   actuated=actuated, sensed=sensed, at=at))


def load(target: str, *, n: int | None = None, sets: Mapping[str, str] | None = None, engine: str = "auto",
         base: str | None = None, tip: str | None = None) -> ArmDynamics:
    """The model of ``target``: ``W(q)``, ``V``, ``X(q)`` (symbolic, or a numeric chain for a URDF).

    ```pycon
    >>> import armrank
    >>> m = armrank.load("two-link")
    >>> m.n, m.joint_types
    (2, ['R', 'R'])

    ```
    """
    from armrank.core.analysis.pipeline import build
    from armrank.core.analysis.request import Request

    return build(Request.parse(target, n=n, sets=sets or (), base=base, tip=tip, engine=engine)).model


def sweep(target: str, over: str | Sequence[str], *, at: str = "origin", actuated: str | Sequence[int] | None = None,
          sensed: str | Sequence[str] | None = None, n: int | None = None, sets: Mapping[str, str] | None = None,
          engine: str = "auto", base: str | None = None, tip: str | None = None,
          techniques: Sequence[str] | None = None, metrics: Sequence[str] | None = None, hold: str = "equilibria",
          workers: int = 1, staircase: str = "unclear") -> SweepResult:
    """The verdicts and margins over a grid (``armrank sweep``): ``over`` is one or more ``NAME=a:b:N`` axes.
    ``staircase="unclear"`` (as the command line) runs SLICOT's staircase only where the batch leaves a verdict
    unclear; ``"every"`` runs it at every point and records its margin everywhere (``--margin staircase``).

    ```pycon
    >>> import armrank
    >>> g = armrank.sweep("two-link", "q2=-pi/2:pi/2:3")
    >>> len(g.points)
    3

    ```
    """
    from armrank.core.analysis.request import Request
    from armrank.core.sweep.grid import DEFAULT_METRICS, TECHNIQUE_IDS, SweepOptions
    from armrank.core.sweep.run import run_sweep

    overs = [over] if isinstance(over, str) else list(over)
    request = Request.parse(target, n=n, sets=sets or (), base=base, tip=tip, engine=engine, actuated=actuated, sensed=sensed, at=at)
    opts = SweepOptions(techniques=tuple(techniques or TECHNIQUE_IDS), metrics=tuple(metrics or DEFAULT_METRICS), hold=hold,
                        staircase=staircase)
    return run_sweep(request, overs, opts, workers=workers)


def placement(target: str, *, at: str = "origin", sensors: str = "q", n: int | None = None,
              sets: Mapping[str, str] | None = None, actuated: str | Sequence[int] | None = None) -> Placement:
    """Which motor sets and which sensor sets make the arm controllable and observable (``armrank placement``).

    ```pycon
    >>> import armrank
    >>> p = armrank.placement("pendubot")
    >>> [list(m) for m in p.motors.minimal]
    [['1'], ['2']]

    ```
    """
    from armrank.core.analysis.placement import placement as place

    return place(target, at, sensors, n=n, sets=dict(sets or {}), actuated=actuated)


def report(analyses: Analysis | Sequence[Analysis], path: str, *, placements: Sequence[Placement] | None = None) -> Path:
    """Write a report (``armrank report``): the format from the suffix, ``.json`` (canonical), ``.html``, ``.pdf``,
    ``.md`` or ``.tex``; the file is written whole or not at all.

    ```pycon
    >>> import armrank, json, tempfile, os
    >>> out = armrank.report(armrank.analyze("two-link"), os.path.join(tempfile.mkdtemp(), "t.json"))
    >>> json.loads(out.read_text())["schema"]
    'armrank.analysis/1'

    ```
    """
    from armrank.core.errors import InputError
    from armrank.reports.files import check_writable
    from armrank.reports.render import FORMATS, render_report

    items = [analyses] if not isinstance(analyses, Sequence) else list(analyses)
    if not str(path).lower().endswith(FORMATS):
        raise InputError("path", f"{path!r} has no report suffix", ", ".join(FORMATS))
    check_writable(path, "path")
    return render_report(items, str(path), placements=list(placements) if placements else None)
