"""Sweep output: canonical JSON (schema ``armrank.sweep/2``), typed arrays (``.npz``), optional Parquet, and figures.

Figures are matplotlib heatmaps (two axes) or line plots (one axis) of a margin, drawn on a log
scale; points that were not evaluated (not an equilibrium of an under-actuated arm, or an
interrupted run) are left blank and said so in the caption.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from typing import Any

import numpy as np

from armrank.core.linear.info import BY_ID
from armrank.core.sweep.evaluate import paused_gc
from armrank.core.sweep.margins import metric_name
from armrank.reports.canonical import plain, sweep_dict, technique_point_dict
from armrank.reports.files import Cancellation, write_atomic

FLOOR = 1e-16  # margins below this are drawn at the floor of the colour scale
DECADES = 6  # colour range of a map: the largest value and DECADES decades below it


def sweep_json(result) -> str:
    """Canonical JSON: sorted keys, 12 significant digits, compact (the grids are large).  The points held as columns
    (:mod:`~armrank.core.sweep.points`) are written from their arrays, rounded at once (:func:`rounded`, the same
    numbers as each float's rounding), the others from their records: the same text either way."""
    with paused_gc():
        d = sweep_header(result)
        d["points"] = point_dicts(result)
        return json.dumps(d, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False) + "\n"


def point_dicts(result) -> list:
    """Every point of the grid as its JSON-ready object (``None``: not computed)."""
    from armrank.reports.canonical import sweep_point_dict

    out: list = [None] * len(result.points)
    for i, p in result.points.records():
        out[i] = plain(sweep_point_dict(p))
    for c in result.points.columns():
        rows = result.points.rows_of(c)
        made = _column_dicts(c, rows)
        if made is None:  # a number the vectorized rounding does not write as the JSON does (not finite)
            made = [plain(sweep_point_dict(c.point(r))) for r in rows.tolist()]
        for f, d in zip(c.flat[rows].tolist(), made, strict=True):
            out[f] = d
    return out


def _column_dicts(c, rows: np.ndarray) -> list | None:
    """The JSON objects of rows ``rows`` of the column block ``c`` (as ``plain(sweep_point_dict(point))`` makes them), or
    None where a number is not finite (the JSON writes those as text: the records' path does it)."""
    from armrank.reports.canonical import number as _num

    def num(x: np.ndarray) -> list | None:  # x at the rows, rounded, as a list (None: a number is not finite)
        return rounded(x).tolist() if np.isfinite(x).all() else None

    q, u = num(c.q[rows]), num(c.u[rows])
    lel = None if c.lel is None else num(c.lel[rows])
    if q is None or u is None or (c.lel is not None and lel is None):
        return None
    ev = c.evaluated[rows].tolist()
    techs: dict[str, list] = {}
    for tid, pair in c.tests.items():
        per = [{"applicable": True} for _ in ev]
        for prefix, t in zip(("ctrb", "obsv"), pair, strict=True):
            if t is None:
                continue
            ran = t.ran[rows]
            sig, pbh = num(t.sigma_min[rows]), num(t.pbh[rows])
            stair = num(np.where(ran, t.staircase[rows], 0.0))
            if sig is None or pbh is None or stair is None:
                return None
            rank = t.rank[rows].tolist()
            method = [c.methods[0] if x else c.methods[1] for x in ran.tolist()]
            tau = None if t.tau is None else [t.tau[r] for r in rows.tolist()]
            low = None if t.tau_lower is None else [t.tau_lower[r] for r in rows.tolist()]
            for j, d in enumerate(per):
                if not ev[j]:
                    continue
                d[f"{prefix}_full"], d[f"{prefix}_rank"], d[f"{prefix}_method"] = rank[j] >= c.full_rank, rank[j], method[j]
                d[f"{prefix}_sigma_min"], d[f"{prefix}_pbh"] = sig[j], pbh[j]
                if method[j] == c.methods[0]:
                    d[f"{prefix}_staircase"] = stair[j]
                if tau is not None and tau[j] is not None:
                    d[f"{prefix}_tau"] = _num(tau[j])
                if low is not None and low[j] is not None:
                    d[f"{prefix}_tau_lower"] = _num(low[j])
        techs[tid] = per
    idx = c.index[rows].tolist()
    eq, solved = c.equilibrium[rows].tolist(), c.solved[rows].tolist()
    out = []
    for j in range(len(ev)):
        pd: dict[str, Any] = {"index": idx[j], "q": q[j], "u": u[j], "equilibrium": eq[j], "solved_passive": solved[j],
                              "techniques": {tid: techs[tid][j] for tid in techs} if ev[j] else None}
        if lel is not None:
            pd["lel_sigma_min"] = lel[j]
        out.append(pd)
    return out


def sweep_header(result) -> dict:
    """The grid file's object without its points (the ``header`` of the ``.npz``), JSON-ready."""
    from dataclasses import replace

    d = sweep_dict(replace(result, points=[]))
    del d["points"]
    d["done"], d["complete"] = result.done, result.done == len(result.points)
    return plain(d)


def rounded(x: np.ndarray) -> np.ndarray:
    """A float array rounded as the canonical JSON rounds each number (``float(f"{v:.12g}")``,
    :data:`~armrank.reports.canonical.DIGITS` significant digits, ``-0.0`` as ``0.0``; NaN kept: an absent value).

    Vectorized and the same bits: ``v`` scaled by an exact power of ten ``10^k`` (``|k| <= 22``) to 12 integer digits,
    rounded to the integer, scaled back by one correctly rounded division (or product), which is the correctly
    rounded decimal; where that is not certain (the scaled value within 1e-3 of a half, ``v`` within 1e-9 of a
    power of ten, ``|k| > 22``) the string itself decides, as for the JSON.  A million margins: 0.1 s, not 3."""
    from armrank.reports.canonical import DIGITS

    flat = np.array(x, dtype=np.float64).ravel()
    out = flat + 0.0
    fin = np.flatnonzero(np.isfinite(flat) & (flat != 0.0))
    v = flat[fin]
    with np.errstate(all="ignore"):
        lg = np.log10(np.abs(v))
        e = np.floor(lg)
        k = (DIGITS - 1) - e
        ok = (np.abs(lg - np.rint(lg)) > 1e-9) & (np.abs(k) <= 22)
        p = 10.0 ** np.abs(np.where(ok, k, 0.0))  # exact: a power of ten up to 1e22
        y = np.where(k >= 0, v * p, v / p)
        n = np.rint(y)
        ok &= np.abs(np.abs(y - np.floor(y)) - 0.5) > 1e-3
        r = np.where(k >= 0, n / p, n * p)
    res = np.where(ok, r, 0.0)
    fmt = f"{{:.{DIGITS}g}}".format
    for j in np.flatnonzero(~ok).tolist():
        res[j] = float(fmt(float(v[j])))
    out[fin] = res
    return out.reshape(np.shape(x)) + 0.0


def sweep_npz(result) -> bytes:
    """The grid as typed arrays (:mod:`~armrank.core.sweep.gridarrays`), the JSON's numbers, zip-compressed."""
    import io

    from armrank.core.sweep.gridarrays import to_arrays

    with paused_gc():
        arrays = to_arrays(result, sweep_header(result), rounded)
    buf = io.BytesIO()
    np.savez_compressed(buf, allow_pickle=False, **arrays)
    return buf.getvalue()


def write_sweep(result, path: str, cancel: Cancellation | None = None) -> str:
    """Write the grid to ``path`` (``.json``, ``.npz``, or ``.parquet`` with pyarrow installed); nothing after ``cancel``."""
    from armrank.core.errors import InputError

    suffix = os.path.splitext(path)[1].lower()
    if suffix == ".json":
        return str(write_atomic(path, sweep_json(result), cancel))
    if suffix == ".npz":
        return str(write_atomic(path, sweep_npz(result), cancel))
    if suffix == ".parquet":
        try:
            import pyarrow as pa
            import pyarrow.parquet as pq
        except ImportError:
            raise InputError("output", "Parquet output needs pyarrow (pip install pyarrow)", ".json, .parquet") from None
        rows = flat_rows(result)
        table = pa.Table.from_pylist(rows)
        import io

        buf = io.BytesIO()
        pq.write_table(table, buf)
        return str(write_atomic(path, buf.getvalue(), cancel))
    raise InputError("output", f"unknown sweep output format {suffix or '(no suffix)'!r}", ".json, .npz, .parquet")


def flat_rows(result) -> list[dict]:
    """One flat row per evaluated point: axis values, equilibrium, LEL and per-technique margins."""
    rows = []
    for p in result.points:
        if p is None:
            continue
        row = {a.name: float(a.values[i]) for a, i in zip(result.axes, p.index, strict=True)}
        row["equilibrium"] = p.equilibrium
        if p.lel_sigma_min is not None:
            row["lel_sigma_min"] = p.lel_sigma_min
        for tid, t in (p.techniques or {}).items():
            for k, v in technique_point_dict(t).items():
                if k not in ("applicable", "reason"):
                    row[f"{tid}.{k}"] = v
        rows.append(row)
    return rows


def figure_list(result, technique: str = "reference", margin: str = "pbh") -> list[tuple[str, str, str | None]]:
    """``(slug, key, technique)`` of the figures a sweep supports."""
    out: list[tuple[str, str, str | None]] = []
    first = next((p for p in result.points if p is not None), None)
    if first is not None and first.lel_sigma_min is not None:
        out.append(("lel", "lel_sigma_min", None))
    if "observability" in result.options.metrics:
        out.append((f"obsv-{technique}", f"obsv_{margin}", technique))
    if "controllability" in result.options.metrics:
        out.append((f"ctrb-{technique}", f"ctrb_{margin}", technique))
    return out


TITLES = {
    "lel_sigma_min": "smallest singular value of the end-effector Jacobian J(q) (theorem LEL)",
    "obsv_pbh": "observability margin: min over eigenvalues s of sigma_min([A0 - sI; D0])",
    "ctrb_pbh": "controllability margin: min over eigenvalues s of sigma_min([A0 - sI, B0])",
    "obsv_sigma_min": "smallest singular value of O0 (eq. 7)",
    "obsv_staircase": "observability staircase margin (smallest block singular value)",
    "ctrb_staircase": "controllability staircase margin (smallest block singular value)",
    "ctrb_sigma_min": "smallest singular value of C0 (eq. 6)",
    "ctrb_tau": "distance to uncontrollability: min over all complex s of sigma_min([A0 - sI, B0])",
    "obsv_tau": "distance to unobservability: min over all complex s of sigma_min([A0 - sI; D0])",
}


def title_of(tid: str) -> str:
    """A technique's title from the registry (an unknown id as it is)."""
    return BY_ID[tid].title if tid in BY_ID else tid


def figure_bytes(result, key: str, technique: str | None = None, fmt: str = "png") -> bytes:
    """One metric over the grid (first two axes; further axes at their first value), as PNG or SVG bytes,
    drawn from matplotlib's defaults whatever else this process drew before (a TUI session that made an
    analysis report gives the bytes of ``armrank sweep --report``)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with plt.rc_context():
        plt.rcdefaults()
        return _figure_bytes(plt, result, key, technique, fmt)


def _figure_bytes(plt, result, key: str, technique: str | None, fmt: str) -> bytes:
    import matplotlib
    from matplotlib.colors import LogNorm

    G = result.grid(key, technique)
    axes = result.axes
    extra = ""
    while G.ndim > 2:
        G = G[..., 0]
    if len(axes) > 2:
        extra = "; " + ", ".join(f"{a.name} = {a.values[0]:g}" for a in axes[2:])
    missing = int(np.isnan(G).sum())
    title = TITLES.get(key, metric_name(key)) + (f" — {title_of(technique)}" if technique else "")
    sub = f"{result.model_name}, actuated {','.join(map(str, [j + 1 for j in result.actuated])) or 'none'}, sensed {','.join(result.sensed)}{extra}"
    if missing:
        sub += f"; {missing} blank point(s): not an equilibrium or not evaluated"
    plt.rcParams["svg.hashsalt"] = "armrank"
    fig, ax = plt.subplots(figsize=(7.2, 5.6) if G.ndim == 2 else (7.2, 4.2), dpi=110)
    vals = G[np.isfinite(G)]
    positive = vals[vals > 0]
    if G.ndim == 2:
        x, y = axes[1].values, axes[0].values
        vmax = float(positive.max()) if positive.size else 1.0
        # at most DECADES decades below the largest value: a lost rank (0 or round-off) and a margin
        # DECADES decades down share the bottom colour, and the structure above stays visible
        vmin = max(FLOOR, vmax * 10.0 ** -DECADES, float(positive.min()) if positive.size else FLOOR)
        clipped = bool((vals < vmin).any())
        data = np.ma.masked_invalid(np.clip(G, vmin, None))
        cmap = matplotlib.colormaps["viridis"].with_extremes(bad="0.85")
        mesh = ax.pcolormesh(x, y, data, shading="nearest", norm=LogNorm(vmin=vmin, vmax=vmax), cmap=cmap)
        mesh.set_rasterized(True)  # an SVG of a 181 x 181 grid stays small
        fig.colorbar(mesh, ax=ax, extend="min" if clipped else "neither",
                     label=metric_name(key) + " (log scale" + (f"; below {vmin:.0e} at the bottom colour)" if clipped else ")"))
        ax.set_xlabel(axes[1].name)
        ax.set_ylabel(axes[0].name)
    else:
        x = axes[0].values
        ax.semilogy(x, np.clip(G, FLOOR, None), "-", lw=1.4)
        ax.set_xlabel(axes[0].name)
        ax.set_ylabel(metric_name(key))
        ax.grid(True, which="both", alpha=0.3)
    ax.set_title(title, fontsize=9)
    fig.suptitle(sub, fontsize=8, y=0.995)
    fig.tight_layout()
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, metadata={"Software": None} if fmt == "png" else {"Date": None})
    plt.close(fig)
    return buf.getvalue()


def plot_sweep(result, path: str, key: str, technique: str | None = None, field: str = "plot") -> str:
    """Draw one metric over the grid into ``path`` (.png or .svg)."""
    fmt = os.path.splitext(path)[1].lower().lstrip(".") or "png"
    return str(write_atomic(path, figure_bytes(result, key, technique, fmt), field=field))


def write_figures(result, prefix: str, technique: str = "reference", margin: str = "pbh") -> list[str]:
    """``prefix`` like ``out/2r.png`` gives ``out/2r-lel.png``, ``out/2r-obsv-reference.png`` ..."""
    from armrank.core.errors import InputError

    root, suffix = os.path.splitext(prefix)
    if suffix.lower() not in (".png", ".svg"):
        raise InputError("plot", f"unknown figure format {suffix or '(no suffix)'!r}", ".png, .svg")
    return [plot_sweep(result, f"{root}-{slug}{suffix}", key, tech) for slug, key, tech in figure_list(result, technique, margin)]


# --- the HTML / PDF report of a sweep ---------------------------------------------------------
REL_TOL = 1e-9  # a margin below REL_TOL x (its largest value on the grid) counts as a lost rank
MARGIN_TEXT = {
    "pbh": "PBH: min over the eigenvalues s of A0 of the smallest singular value of [A0 - sI, B0] or [A0 - sI; D0]",
    "staircase": "the smallest singular value of the staircase blocks that decided the rank",
    "sigma_min": "the smallest of the 2n singular values of C0 or O0 (eqs. 6-7)",
    "tau": "tau, the distance to uncontrollability (unobservability): min over all complex s of the smallest singular value "
           "of [A0 - sI, B0] (of [A0 - sI; D0]), the norm of the smallest perturbation that loses the rank; its upper bound, "
           "certified to 2% where the lower bound is recorded",
}


def _at(result, flat: int) -> str:
    idx = np.unravel_index(int(flat), result.shape)
    return ", ".join(f"{a.name} = {a.values[i]:.4g}" for a, i in zip(result.axes, idx, strict=True))


def _min_at(result, G: np.ndarray) -> tuple[str, str]:
    if not np.isfinite(G).any():
        return "—", "—"
    flat = int(np.nanargmin(G))
    return f"{float(G.flat[flat]):.3g}", _at(result, flat)


def lost_rank(result, G: np.ndarray, tol: float) -> str:
    """Where ``G < tol``: the number of points that lost rank, with the whole grid lines of a 2-axis map
    (``q2 = 0, 3.142``) or the few points themselves.  Only points with a value count: a point without one
    (not an equilibrium, so no verdict) never makes a line whole, and how many there are is said."""
    fin_all = np.isfinite(G)
    low = fin_all & (tol > G)
    unknown = int(G.size - fin_all.sum())
    note = f" (of the {int(fin_all.sum())} with a verdict; {unknown} without one)" if unknown else ""
    if not low.any():
        return "nowhere on the grid" + note
    axes = result.axes
    G2, low2 = G, low
    while G2.ndim > 2:
        G2, low2 = G2[..., 0], low2[..., 0]
    parts = []
    if G2.ndim == 2:
        fin = np.isfinite(G2)
        for k, _other in ((1, 0), (0, 1)):
            full = [i for i in range(G2.shape[k]) if fin.take(i, axis=k).all() and low2.take(i, axis=k).all()]
            if full:
                vals = ", ".join(f"{axes[k].values[i]:.4g}" for i in full[:12]) + (" ..." if len(full) > 12 else "")
                parts.append(f"along the whole line(s) {axes[k].name} = {vals}")
    elif G2.ndim == 1:
        listed = [f"{axes[0].values[i]:.4g}" for i in np.flatnonzero(low2)]
        parts.append(f"at {axes[0].name} = " + ", ".join(listed[:12]) + (" ..." if len(listed) > 12 else ""))
    n = int(low.sum())
    if not parts and n <= 8:
        parts = ["(" + _at(result, int(f)) + ")" for f in np.flatnonzero(low)]
    return f"at {n} grid point(s){note}" + (": " + "; ".join(parts) if parts else "")


def sweep_view(result, technique: str = "reference", margin: str = "pbh", figures: bool = True) -> dict:
    """What the sweep template shows: the grid, verdict counts, smallest margins, figures (PNG inline; none, and no
    matplotlib, with ``figures=False``: a notebook's summary, reports/notebook.py)."""
    import base64

    d = sweep_dict(result)
    axes = [{"name": a.name, "kind": "joint coordinate" if a.kind == "q" else "parameter", "lo": f"{a.values.min():.6g}",
             "hi": f"{a.values.max():.6g}", "count": len(a.values)} for a in result.axes]
    eq = result.grid("equilibrium")
    verdicts = []
    for tid in result.options.techniques:
        row = {"technique": title_of(tid), "evaluated": int(np.isfinite(result.grid("ctrb_full" if "controllability" in result.options.metrics
                                                                      else "obsv_full", tid)).sum())}
        for prefix, key in (("ctrb", "controllable"), ("obsv", "observable")):
            full = result.grid(f"{prefix}_full", tid)
            row[key] = int(np.nansum(full)) if np.isfinite(full).any() else "—"
            row[f"{prefix}_min"], row[f"{prefix}_at"] = _min_at(result, result.grid(f"{prefix}_{margin}", tid))
        verdicts.append(row)
    lel = None
    L = result.grid("lel_sigma_min")
    if np.isfinite(L).any():
        tol = REL_TOL * max(1.0, float(np.nanmax(L)))
        lo, at = _min_at(result, L)
        lel = {"evaluated": int(np.isfinite(L).sum()), "singular": int((tol > L).sum()), "tol": f"{tol:.0e}",
               "min": lo, "at": at, "max": f"{float(np.nanmax(L)):.3g}"}
    figs = []
    for _slug, key, tech in figure_list(result, technique, margin) if figures else ():
        G = result.grid(key, tech)
        tol = REL_TOL * max(1.0, float(np.nanmax(G))) if np.isfinite(G).any() else 0.0
        png = figure_bytes(result, key, tech, "png")
        title = TITLES.get(key, key) + (f" — {tech}" if tech else "")
        figs.append({"title": title, "uri": "data:image/png;base64," + base64.b64encode(png).decode("ascii"),
                        "caption": f"{title[0].upper() + title[1:]}. Below {tol:.0e} (rank lost): {lost_rank(result, G, tol)}."})
    return {
        "title": f"Sweep of {result.model_name} over " + " × ".join(a.name for a in result.axes),
        "s": {
            "arm": result.model_name, "n": result.n,
            "target": (d["target"] or {}).get("target", result.model_name),
            "actuated": ", ".join(str(j + 1) for j in result.actuated) or "none",
            "sensed": ", ".join(result.sensed) or "none",
            "at": str(result.at), "hold": result.options.hold,
            "techniques": ", ".join(result.options.techniques),
            "done": result.done, "total": len(result.points), "complete": d["complete"],
            "notes": result.notes, "axes": axes,
            "equilibria": int(np.nansum(eq)) if np.isfinite(eq).any() else None,
            "verdicts": verdicts, "lel": lel, "margin_text": MARGIN_TEXT.get(margin, margin), "figures": figs,
        },
    }


def render_sweep_html(result, technique: str = "reference", margin: str = "pbh", created: str | None = None) -> str:
    from armrank.reports.html import html_env, template_text
    from armrank.reports.versions import stamp

    v = sweep_view(result, technique, margin)
    return html_env().get_template("sweep.html.j2").render(**v, css=template_text("report.css"), created=created, stamp=stamp())


def write_sweep_report(result, path: str, technique: str = "reference", margin: str = "pbh", timestamp: bool = False,
                       field: str = "output", progress: Callable[[str], None] | None = None,
                       cancel: Cancellation | None = None) -> str:
    """The sweep as an HTML or PDF report (figures inline); a PDF that cannot be made raises
    :class:`~armrank.reports.pdf.PdfUnavailable` after writing the HTML beside it.  ``progress`` and
    ``cancel`` as for :func:`~armrank.reports.render.render_report`."""
    from armrank.core.errors import InputError
    from armrank.reports.pdf import created_date
    from armrank.reports.render import write_pdf

    suffix = os.path.splitext(path)[1].lower()
    if suffix not in (".html", ".pdf"):
        raise InputError(field, f"unknown sweep report format {suffix or '(no suffix)'!r}", ".html, .pdf")
    progress = progress or (lambda text: None)
    cancel = cancel or Cancellation()
    progress("drawing the figures and rendering HTML")
    created = created_date(timestamp) if suffix == ".pdf" else None
    html = render_sweep_html(result, technique, margin, created)
    if suffix == ".html":
        return str(write_atomic(path, html, cancel, field=field))
    return str(write_pdf(path, html, progress, cancel, field))
