"""MATLAB report (``.mat``, schema ``armrank.mat/1``): every technique's ``A0, B0, D0``, ranks and verdicts, for
``load`` in MATLAB or Octave and ``scipy.io.loadmat`` in Python.

The file holds three variables (docs/reports.md lists every field):

- ``schema``: ``'armrank.mat/1'``; ``version``: armrank's version;
- ``analyses``: a 1 x N struct array, one element per analysis in the report's order (``armrank report a b -o
  x.mat``: ``analyses(1)`` is ``a``, ``analyses(2)`` is ``b``).  A struct array rather than one variable per arm
  name: two analyses of one arm (two targets at different points) and names that are not MATLAB identifiers
  (``lee-3link``, ``planar_chain (n=8)``) need no renaming.

Each element: ``arm`` (name), ``n``, ``actuated`` (1-based joints, a row), ``sensed`` (a cell row of output
names), ``point`` (``label``, ``equilibrium``), ``q`` and ``u0`` (columns), and one struct per technique under
its id (``linearization``, ``linear``, ``modified_linear``, ``reference``) with ``title``, ``applicable``,
``reason``, ``A0``, ``B0``, ``D0`` (``[]`` when not applicable), ``verdict`` (``'controllable, observable'``...),
and ``controllability`` / ``observability`` structs: ``rank``, ``required``, ``full`` and ``decided`` (logical),
``word`` (``'uncontrollable'``...) and ``decision`` (``'float64 staircase'``, ``'confirmed at 50 digits'``...).
Matrices are the analysis's float64 arrays, bit for bit; integers are doubles (MATLAB's arithmetic type).
"""

from __future__ import annotations

import io
import re
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from armrank.reports.files import Cancellation, write_atomic

if TYPE_CHECKING:
    import numpy as np

SCHEMA = "armrank.mat/1"
TECHNIQUES = ("linearization", "linear", "modified_linear", "reference")
"""The techniques' struct fields, in the paper's order (a later technique of the core gets its own field too)."""
_IDENT = re.compile(r"[A-Za-z][A-Za-z0-9_]{0,62}")


def _matrix(M) -> np.ndarray:
    """A float64 matrix, or MATLAB's ``[]`` (0 x 0) for a technique that has none."""
    import numpy as np

    return np.zeros((0, 0)) if M is None else np.asarray(M, dtype=np.float64)


def _column(v) -> np.ndarray:
    import numpy as np

    return np.asarray(v, dtype=np.float64).reshape(-1, 1)


def _cell_row(items) -> np.ndarray:
    import numpy as np

    out = np.empty((1, len(items)), dtype=object)
    for k, s in enumerate(items):
        out[0, k] = str(s)
    return out


def _test(rt) -> dict:
    import numpy as np

    return {"rank": float(rt.rank), "required": float(rt.required), "full": np.bool_(rt.full), "decided": np.bool_(rt.decided),
            "word": rt.word, "decision": str(rt.details.decision or "float64 staircase"), "method": str(rt.method)}


def _no_test() -> dict:
    """The test of a technique that does not apply: empty numbers, ``full`` and ``decided`` false."""
    import numpy as np

    return {"rank": np.zeros((0, 0)), "required": np.zeros((0, 0)), "full": np.bool_(False), "decided": np.bool_(False),
            "word": "not applicable", "decision": "", "method": ""}


def technique_struct(r) -> dict:
    """One :class:`~armrank.core.linear.result.TechniqueResult` as a MATLAB struct (a dict for scipy.io)."""
    import numpy as np

    ok = bool(r.applicable) and r.controllability is not None and r.observability is not None
    return {
        "title": str(r.title), "applicable": np.bool_(r.applicable), "reason": str(r.reason or ""), "verdict": r.verdict,
        "A0": _matrix(r.A0), "B0": _matrix(r.B0), "D0": _matrix(r.D0),
        "controllability": _test(r.controllability) if ok else _no_test(),
        "observability": _test(r.observability) if ok else _no_test(),
    }


def analysis_struct(a) -> dict:
    """One :class:`~armrank.core.analysis.analyze.Analysis` as a MATLAB struct."""
    import numpy as np

    m, p = a.model, a.point
    out: dict = {"arm": str(m.name), "n": float(m.n), "actuated": np.asarray([[j + 1 for j in a.io.actuated]], dtype=np.float64).reshape(1, -1),
                 "sensed": _cell_row(a.io.sensed), "point": {"label": str(p.label), "equilibrium": np.bool_(p.equilibrium)},
                 "q": _column(p.q), "u0": _column(p.u)}
    for tid, r in a.techniques.items():
        if not _IDENT.fullmatch(tid) or tid in out:
            raise ValueError(f"technique id {tid!r} is not a MATLAB field name")
        out[tid] = technique_struct(r)
    return out


def mat_bytes(analyses: list) -> bytes:
    """The ``.mat`` file (MATLAB 5 format, compressed) of ``analyses``."""
    import numpy as np
    from scipy.io import savemat

    from armrank.reports.versions import versions

    structs = [analysis_struct(a) for a in analyses]
    fields = list(structs[0]) if structs else ["arm"]
    for s in structs[1:]:  # a struct array's elements share one set of fields (every analysis has every technique)
        fields += [f for f in s if f not in fields]
    arr = np.empty((1, len(structs)), dtype=[(f, object) for f in fields])
    for k, s in enumerate(structs):
        for f in fields:
            arr[0, k][f] = s.get(f, np.zeros((0, 0)))
    buf = io.BytesIO()
    savemat(buf, {"schema": SCHEMA, "version": versions()["armrank"], "analyses": arr}, do_compression=True, oned_as="row")
    return buf.getvalue()


class MatReporter:
    """The ``.mat`` format of :data:`armrank.reports.render.REPORTERS` (placements are not part of it)."""

    suffix = ".mat"
    name = "MAT"

    def write(self, analyses: list, output: str, *, placements: list | None, progress: Callable[[str], None],
              cancel: Cancellation, timestamp: bool) -> Path:
        progress(f"rendering {self.name}")
        data = mat_bytes(analyses)
        cancel.check()
        return write_atomic(output, data, cancel)
