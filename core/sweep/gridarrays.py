"""A sweep as typed arrays (the ``.npz`` grid file) and back, validated array by array.

The canonical JSON (:mod:`~armrank.core.sweep.gridfile`) is one object per point: right for small grids, 300 bytes a
point.  For large grids the same content is a set of arrays, one per field, one row per grid point in the grid's
C order (``docs/sweeps.md`` has the layout):

- ``header``: a 0-d text array, the JSON object of the grid file without its ``points`` (schema, target, arm, axes,
  shape, motors, outputs, point, techniques, metrics, done, complete, notes);
- ``computed`` (bool), ``q``, ``u`` (float64, ``(P, n)``), ``equilibrium``, ``solved_passive``, ``evaluated`` (bool:
  the point has verdicts), ``lel_sigma_min`` (float64, NaN: not recorded);
- per technique ``T``: ``T.applicable`` (bool), ``T.reason`` (int32 into ``T.reasons``, -1: none), and per rank test
  ``C`` (``ctrb``, ``obsv``) recorded: ``T.C`` (bool: recorded at the point), ``T.C_full`` (bool), ``T.C_rank``
  (int16), ``T.C_method`` (int8 into ``methods``), ``T.C_sigma_min``, ``T.C_pbh``, ``T.C_staircase``, ``T.C_tau``,
  ``T.C_tau_lower`` (float64, NaN: not computed at the point).

The writer passes its floats through the JSON's own rounding (12 significant digits, ``-0.0`` as ``0.0``), so a
``.json`` and an ``.npz`` of one sweep hold the same numbers and give the same report: a report's "smallest margin
and where" picks the first of two margins equal in the JSON, which full float64 precision would tell apart.  Reading is reading an untrusted file:
the caller has loaded the arrays with ``allow_pickle=False`` under size caps (:func:`load_npz`); every array's
dtype and shape is checked here, and every value as the JSON's, with the field named (``InputError`` on
``target <field>``).
"""

from __future__ import annotations

import io
import json
import math
import operator
import zipfile
from collections.abc import Callable
from typing import Any

import numpy as np

from armrank.core.errors import InputError
from armrank.core.sweep.grid import MAX_POINTS, SweepPoint, SweepResult
from armrank.core.sweep.margins import TEST_PREFIXES, TechniquePoint, TestMargins

NPZ_MAX_BYTES = 512 << 20
"""An ``.npz`` grid file armrank reads (a 10^6-point 2R grid of one technique and test takes about 40 MB)."""
NPZ_MAX_MEMBER_BYTES = 256 << 20
"""One array of it, uncompressed (2 * 10^6 points of 16 float64 columns), checked before it is inflated."""
NPZ_MAX_TOTAL_BYTES = 1 << 30
"""All its arrays together, uncompressed."""
HEADER_MAX_CHARS = 1 << 24
FLOATS = ("sigma_min", "pbh", "staircase", "tau", "tau_lower")
_FIELDS = operator.attrgetter("full", "rank", "method", *FLOATS)  # a TestMargins as the columns of its arrays


def _bad(where: str, why: str, allowed: str | None = None) -> InputError:
    return InputError(f"target {where}" if where else "target", why, allowed)


def to_arrays(res: SweepResult, header: dict, rounded: Callable[[np.ndarray], np.ndarray]) -> dict[str, np.ndarray]:
    """The arrays of ``res`` (module docstring); ``header`` is its grid file's object without ``points``, ``rounded``
    the JSON's rounding of a float array (the arrays hold the numbers the JSON holds).  The points held as columns
    (:mod:`~armrank.core.sweep.points`) are copied column by column, those held as records field by field; the
    texts' codes (``methods``, ``T.reasons``) are numbered in the order they first occur in the grid, as before."""
    P, n = len(res.points), res.n
    techs = list(res.options.techniques)
    tests = [c for c, kind in TEST_PREFIXES.items() if kind in res.options.metrics]
    recs = list(res.points.records())
    blocks = [(c, c.flat[rows], rows) for c in res.points.columns() if (rows := res.points.rows_of(c)).size]
    done = [i for i, _ in recs]
    pts = [p for _, p in recs]
    out: dict[str, Any] = {"computed": np.zeros(P, bool), "q": np.zeros((P, n)), "u": np.zeros((P, n)),
                           "equilibrium": np.zeros(P, bool), "solved_passive": np.zeros(P, bool),
                           "evaluated": np.zeros(P, bool), "lel_sigma_min": np.full(P, np.nan)}
    if done:
        rows = np.array(done)
        out["computed"][rows] = True
        out["q"][rows] = np.array([p.q for p in pts], dtype=np.float64).reshape(len(done), n)
        out["u"][rows] = np.array([p.u for p in pts], dtype=np.float64).reshape(len(done), n)
        out["equilibrium"][rows] = [p.equilibrium for p in pts]
        out["solved_passive"][rows] = [p.solved_passive for p in pts]
        out["lel_sigma_min"][rows] = [math.nan if (v := p.lel_sigma_min) is None else v for p in pts]
    for blk, at, rows in blocks:
        out["computed"][at] = True
        out["q"][at], out["u"][at] = blk.q[rows], blk.u[rows]
        out["equilibrium"][at], out["solved_passive"][at] = blk.equilibrium[rows], blk.solved[rows]
        if blk.lel is not None:
            out["lel_sigma_min"][at] = blk.lel[rows]
        out["evaluated"][at] = blk.evaluated[rows]
    ev_recs = [(i, p) for i, p in recs if p.techniques is not None]
    ev = [i for i, _ in ev_recs]
    out["evaluated"][np.array(ev, dtype=np.int64)] = True
    methods: dict[str, int] = {}
    for t in techs:
        tps = [p.techniques.get(t) for _, p in ev_recs]
        rows = np.array(ev, dtype=np.int64)
        app = np.zeros(P, bool)
        app[rows] = [tp is not None and tp.applicable for tp in tps]
        for blk, bat, br in blocks:  # a technique held in columns applies wherever the point has verdicts
            if t in blk.tests:
                app[bat[blk.evaluated[br]]] = True
        reasons: dict[str, int] = {}
        reason = np.full(P, -1, dtype=np.int32)
        reason[rows] = [-1 if tp is None or tp.applicable or tp.reason is None else reasons.setdefault(tp.reason, len(reasons))
                        for tp in tps]
        out[f"{t}.applicable"], out[f"{t}.reason"], out[f"{t}.reasons"] = app, reason, np.array(list(reasons), dtype=str)
        for c in tests:
            kind = TEST_PREFIXES[c]
            ms = [None if tp is None or not tp.applicable else getattr(tp, kind) for tp in tps]
            have = [r for r, m in zip(ev, ms, strict=True) if m is not None]
            at = np.array(have, dtype=np.int64)
            cols = list(zip(*map(_FIELDS, (m for m in ms if m is not None)), strict=True)) or [()] * (3 + len(FLOATS))
            k = f"{t}.{c}"
            rec, full, rank = np.zeros(P, bool), np.zeros(P, bool), np.zeros(P, np.int16)
            meth = np.full(P, None, dtype=object)
            rec[at], full[at], rank[at], meth[at] = True, cols[0], cols[1], list(cols[2])
            floats = {f: np.full(P, np.nan) for f in FLOATS}
            for f, col in zip(FLOATS, cols[3:], strict=True):
                floats[f][at] = [math.nan if v is None else v for v in col]
            for blk, bat, br in blocks:
                tc = blk.tests.get(t, (None, None))[0 if c == "ctrb" else 1]
                if tc is None:
                    continue
                e = blk.evaluated[br]
                here, r = bat[e], br[e]
                rec[here], rank[here], full[here] = True, tc.rank[r], tc.rank[r] >= blk.full_rank
                meth[here] = np.where(tc.ran[r], blk.methods[0], blk.methods[1])
                floats["sigma_min"][here], floats["pbh"][here] = tc.sigma_min[r], tc.pbh[r]
                floats["staircase"][here] = np.where(tc.ran[r], tc.staircase[r], np.nan)
                for f, tcol in (("tau", tc.tau), ("tau_lower", tc.tau_lower)):
                    if tcol is not None:
                        floats[f][here] = [math.nan if tcol[x] is None else tcol[x] for x in r.tolist()]
            where = np.flatnonzero(rec)
            texts = meth[where].astype(str)
            uniq, first = np.unique(texts, return_index=True)
            for x in uniq[np.argsort(first)].tolist():  # numbered in the order of first occurrence, as one pass would
                methods.setdefault(x, len(methods))
            code = np.zeros(P, np.int8)
            code[where] = np.array([methods[x] for x in uniq.tolist()], dtype=np.int8)[np.searchsorted(uniq, texts)] if where.size else []
            out[k], out[f"{k}_full"], out[f"{k}_rank"], out[f"{k}_method"] = rec, full, rank, code
            for f in FLOATS:
                out[f"{k}_{f}"] = floats[f]
    for k, v in out.items():
        if v.dtype == np.float64:
            out[k] = rounded(v)
    out["methods"] = np.array(list(methods), dtype=str)
    out["header"] = np.array(json.dumps(header, sort_keys=True, ensure_ascii=False, allow_nan=False))
    return out


def load_npz(data: bytes) -> dict[str, np.ndarray]:
    """The arrays of an ``.npz`` file's bytes (already read under :data:`NPZ_MAX_BYTES`): a zip of ``.npy`` members,
    each at most :data:`NPZ_MAX_MEMBER_BYTES` and all at most :data:`NPZ_MAX_TOTAL_BYTES` uncompressed (checked
    before anything is inflated), loaded with ``allow_pickle=False`` (an object array is refused)."""
    try:
        with zipfile.ZipFile(io.BytesIO(data)) as z:
            infos = z.infolist()
    except (zipfile.BadZipFile, ValueError, OSError) as e:
        raise _bad("", f"is not an .npz file (a zip of .npy arrays): {e}", "an armrank sweep .npz") from None
    if len(infos) > 4096:
        raise _bad("", f"has {len(infos)} arrays", "at most 4096")
    total = 0
    for info in infos:
        if not info.filename.endswith(".npy"):
            raise _bad(info.filename, "is not an .npy array", "an armrank sweep .npz")
        if info.file_size > NPZ_MAX_MEMBER_BYTES:
            raise _bad(info.filename[:-4], f"inflates to {info.file_size} bytes", f"at most {NPZ_MAX_MEMBER_BYTES}")
        total += info.file_size
    if total > NPZ_MAX_TOTAL_BYTES:
        raise _bad("", f"inflates to {total} bytes", f"at most {NPZ_MAX_TOTAL_BYTES}")
    out: dict[str, np.ndarray] = {}
    try:
        with np.load(io.BytesIO(data), allow_pickle=False) as z:
            for k in z.files:
                try:
                    out[k] = z[k]
                except ValueError as e:  # an object array: allow_pickle=False refuses it
                    raise _bad(k, f"is not a plain typed array ({e})", "numbers, booleans or text") from None
    except InputError:
        raise
    except (ValueError, OSError, zipfile.BadZipFile, EOFError) as e:
        raise _bad("", f"is not a readable .npz file: {e}", "an armrank sweep .npz") from None
    return out


def _array(a: dict[str, np.ndarray], key: str, kinds: str, shape: tuple[int, ...]) -> np.ndarray:
    """``a[key]``, checked: present, dtype kind in ``kinds`` (``b`` bool, ``i`` int, ``f`` float, ``U`` text), shape."""
    if key not in a:
        raise _bad(key, "is missing", "the arrays of docs/sweeps.md")
    x = a[key]
    if x.dtype.kind not in kinds:
        raise _bad(key, f"has dtype {x.dtype}", {"b": "bool", "i": "an integer type", "f": "float64", "U": "text"}.get(kinds, kinds))
    if x.shape != shape:
        raise _bad(key, f"has shape {list(x.shape)}", str(list(shape)))
    return x


def _margin(x: np.ndarray, where: np.ndarray, key: str, required: bool) -> None:
    """Margins: finite and >= 0 where recorded (``required``: at every recorded point; else NaN or one)."""
    v = x[where]
    bad = ~np.isnan(v) & ~(np.isfinite(v) & (v >= 0)) if not required else ~(np.isfinite(v) & (v >= 0))
    if bad.any():
        i = int(np.flatnonzero(where)[np.flatnonzero(bad)[0]])
        raise _bad(f"{key}[{i}]", f"{float(v[bad][0])!r} is not a margin", "a finite number >= 0")


def from_arrays(a: dict[str, np.ndarray]) -> SweepResult:
    """A :class:`SweepResult` back from its arrays (:func:`to_arrays`), every array checked (module docstring)."""
    from armrank.core.sweep.gridfile import result_from_dict

    h = _array(a, "header", "U", ())
    text = str(h[()])
    if len(text) > HEADER_MAX_CHARS:
        raise _bad("header", f"is {len(text)} characters", f"at most {HEADER_MAX_CHARS}")
    try:
        header = json.loads(text)
    except (ValueError, RecursionError) as e:
        raise _bad("header", f"is not JSON: {e}") from None
    if not isinstance(header, dict) or "points" in header:
        raise _bad("header", "is not the grid file's object without its points")
    shape = header.get("shape")
    if not (isinstance(shape, list) and shape and all(isinstance(k, int) and not isinstance(k, bool) and k >= 1 for k in shape)
            and math.prod(shape) <= MAX_POINTS):
        raise _bad("header.shape", f"{shape!r} is not a grid's shape", f"positive sizes, at most {MAX_POINTS} points")
    P = math.prod(shape)
    res = result_from_dict({**header, "points": [None] * P})  # every header field checked as the JSON's
    if res.shape != tuple(shape):
        raise _bad("header.shape", f"{shape!r} is not the shape of the axes", str(list(res.shape)))
    n, techs = res.n, list(res.options.techniques)
    tests = [c for c, kind in TEST_PREFIXES.items() if kind in res.options.metrics]
    known = {"header", "computed", "q", "u", "equilibrium", "solved_passive", "evaluated", "lel_sigma_min", "methods"}
    for t in techs:
        known |= {f"{t}.applicable", f"{t}.reason", f"{t}.reasons"}
        for c in tests:
            known |= {f"{t}.{c}", f"{t}.{c}_full", f"{t}.{c}_rank", f"{t}.{c}_method"} | {f"{t}.{c}_{f}" for f in FLOATS}
    extra = sorted(set(a) - known)
    if extra:
        raise _bad(extra[0], "is not an array of this grid file", "the arrays of docs/sweeps.md")
    computed = _array(a, "computed", "b", (P,))
    q, u = _array(a, "q", "f", (P, n)), _array(a, "u", "f", (P, n))
    for k, x in (("q", q), ("u", u)):
        if not np.isfinite(x[computed]).all():
            raise _bad(k, "has a number that is not finite at a computed point", "finite numbers")
    eq, solved = _array(a, "equilibrium", "b", (P,)), _array(a, "solved_passive", "b", (P,))
    evaluated = _array(a, "evaluated", "b", (P,)) & computed
    lel = _array(a, "lel_sigma_min", "f", (P,))
    _margin(lel, computed, "lel_sigma_min", False)
    methods = _array(a, "methods", "U", a["methods"].shape if "methods" in a else (0,))
    if methods.ndim != 1:
        raise _bad("methods", f"has shape {list(methods.shape)}", "a list of texts")
    cols: dict[str, list] = {}
    for t in techs:
        app = _array(a, f"{t}.applicable", "b", (P,))
        reasons = _array(a, f"{t}.reasons", "U", a[f"{t}.reasons"].shape if f"{t}.reasons" in a else (0,))
        if reasons.ndim != 1:
            raise _bad(f"{t}.reasons", f"has shape {list(reasons.shape)}", "a list of texts")
        reason = _array(a, f"{t}.reason", "i", (P,))
        if ((reason < -1) | (reason >= len(reasons))).any():
            raise _bad(f"{t}.reason", "has an index that is not one of its reasons", f"-1..{len(reasons) - 1}")
        cols[f"{t}.applicable"], cols[f"{t}.reason"] = app.tolist(), [None if k < 0 else str(reasons[k]) for k in reason.tolist()]
        for c in tests:
            k = f"{t}.{c}"
            rec = _array(a, k, "b", (P,)) & app & evaluated
            rank = _array(a, f"{k}_rank", "i", (P,))
            if ((rank[rec] < 0) | (rank[rec] > 2 * n)).any():
                raise _bad(f"{k}_rank", f"has a rank that is not one of a {2 * n}-state system", f"0..{2 * n}")
            meth = _array(a, f"{k}_method", "i", (P,))
            if ((meth[rec] < 0) | (meth[rec] >= len(methods))).any():
                raise _bad(f"{k}_method", "has an index that is not one of the methods", f"0..{len(methods) - 1}")
            floats = {f: _array(a, f"{k}_{f}", "f", (P,)) for f in FLOATS}
            for f, x in floats.items():
                _margin(x, rec, f"{k}_{f}", f in ("sigma_min", "pbh"))
            tau, low = floats["tau"][rec], floats["tau_lower"][rec]
            if (np.isnan(tau) != np.isnan(low)).any() or (low > tau).any():
                raise _bad(f"{k}_tau_lower", f"is not a lower bound of {k}_tau", f"both, 0 <= {c}_tau_lower <= {c}_tau")
            cols[k], cols[f"{k}_full"], cols[f"{k}_rank"] = rec.tolist(), _array(a, f"{k}_full", "b", (P,)).tolist(), rank.tolist()
            cols[f"{k}_method"] = [str(methods[j]) if r else "" for j, r in zip(meth.tolist(), cols[k], strict=True)]
            for f, x in floats.items():
                cols[f"{k}_{f}"] = [None if math.isnan(v) else v for v in x.tolist()]
    idx = np.stack(np.unravel_index(np.arange(P), tuple(shape)), axis=1).tolist()
    comp, ev, eql, sol = computed.tolist(), evaluated.tolist(), eq.tolist(), solved.tolist()
    lels = [None if math.isnan(v) else v for v in lel.tolist()]
    for i in range(P):
        if not comp[i]:
            continue
        techniques: dict[str, TechniquePoint] | None = None
        if ev[i]:
            techniques = {}
            for t in techs:
                if not cols[f"{t}.applicable"][i]:
                    techniques[t] = TechniquePoint(False, cols[f"{t}.reason"][i])
                    continue
                tm = {}
                for c in tests:
                    k = f"{t}.{c}"
                    tm[TEST_PREFIXES[c]] = TestMargins(
                        cols[f"{k}_full"][i], cols[f"{k}_rank"][i], cols[f"{k}_method"][i], cols[f"{k}_sigma_min"][i],
                        cols[f"{k}_pbh"][i], cols[f"{k}_staircase"][i], cols[f"{k}_tau"][i], cols[f"{k}_tau_lower"][i]) \
                        if cols[k][i] else None
                techniques[t] = TechniquePoint(True, None, **tm)
        res.points[i] = SweepPoint(idx[i], q[i].copy(), u[i].copy(), eql[i], sol[i], lels[i], techniques)
    return res
