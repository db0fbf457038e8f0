"""Sweep output: canonical JSON (schema ``armrank.sweep/1``), optional Parquet, and figures.

Figures are matplotlib heatmaps (two axes) or line plots (one axis) of a margin, drawn on a log
scale; points that were not evaluated (not an equilibrium of an under-actuated arm, or an
interrupted run) are left blank and said so in the caption.
"""

from __future__ import annotations

import json
import os

import numpy as np

from .canonical import plain
from .files import write_atomic

FLOOR = 1e-16  # margins below this are drawn at the floor of the colour scale


def sweep_json(result) -> str:
    """Canonical JSON: sorted keys, 12 significant digits, compact (the grids are large)."""
    return json.dumps(plain(result.as_dict()), sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False) + "\n"


def write_sweep(result, path: str) -> str:
    """Write the grid to ``path`` (``.json``, or ``.parquet`` with pyarrow installed)."""
    from armrank.core.errors import InputError

    suffix = os.path.splitext(path)[1].lower()
    if suffix == ".json":
        return str(write_atomic(path, sweep_json(result)))
    if suffix == ".parquet":
        try:
            import pyarrow as pa
            import pyarrow.parquet as pq
        except ImportError:
            raise InputError("-o", "Parquet output needs pyarrow (pip install pyarrow)", ".json, .parquet") from None
        rows = flat_rows(result)
        table = pa.Table.from_pylist(rows)
        import io

        buf = io.BytesIO()
        pq.write_table(table, buf)
        return str(write_atomic(path, buf.getvalue()))
    raise InputError("-o", f"unknown sweep output format {suffix or '(no suffix)'!r}", ".json, .parquet")


def flat_rows(result) -> list[dict]:
    """One flat row per evaluated point: axis values, equilibrium, LEL and per-technique margins."""
    rows = []
    for p in result.points:
        if p is None:
            continue
        row = {a.name: float(a.values[i]) for a, i in zip(result.axes, p["index"])}
        row["equilibrium"] = p["equilibrium"]
        if "lel_sigma_min" in p:
            row["lel_sigma_min"] = p["lel_sigma_min"]
        for tid, t in (p.get("techniques") or {}).items():
            for k, v in t.items():
                if k not in ("applicable", "reason"):
                    row[f"{tid}.{k}"] = v
        rows.append(row)
    return rows


def figure_list(result, technique: str = "reference", margin: str = "pbh") -> list[tuple[str, str, str | None]]:
    """``(slug, key, technique)`` of the figures a sweep supports."""
    out = []
    if "lel_sigma_min" in (next((p for p in result.points if p), {}) or {}):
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
}


def plot_sweep(result, path: str, key: str, technique: str | None = None) -> str:
    """Draw one metric over the grid (first two axes; further axes at their first value)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm

    G = result.grid(key, technique)
    axes = result.axes
    extra = ""
    while G.ndim > 2:
        G = G[..., 0]
    if len(axes) > 2:
        extra = "; " + ", ".join(f"{a.name} = {a.values[0]:g}" for a in axes[2:])
    missing = int(np.isnan(G).sum())
    title = TITLES.get(key, key) + (f" — {technique}" if technique else "")
    sub = f"{result.model_name}, actuated {','.join(map(str, [j + 1 for j in result.actuated]))}, sensed {','.join(result.sensed)}{extra}"
    if missing:
        sub += f"; {missing} blank point(s): not an equilibrium or not evaluated"
    fig, ax = plt.subplots(figsize=(7.2, 5.6) if G.ndim == 2 else (7.2, 4.2), dpi=110)
    vals = G[np.isfinite(G)]
    positive = vals[vals > 0]
    if G.ndim == 2:
        x, y = axes[1].values, axes[0].values
        vmax = float(positive.max()) if positive.size else 1.0
        vmin = max(FLOOR, min(float(positive.min()) if positive.size else FLOOR, vmax * 1e-6))
        data = np.ma.masked_invalid(np.clip(G, vmin, None))
        cmap = matplotlib.colormaps["viridis"].with_extremes(bad="0.85")
        mesh = ax.pcolormesh(x, y, data, shading="nearest", norm=LogNorm(vmin=vmin, vmax=vmax), cmap=cmap)
        fig.colorbar(mesh, ax=ax, label=key + " (log scale)")
        ax.set_xlabel(axes[1].name)
        ax.set_ylabel(axes[0].name)
    else:
        x = axes[0].values
        ax.semilogy(x, np.clip(G, FLOOR, None), "-", lw=1.4)
        ax.set_xlabel(axes[0].name)
        ax.set_ylabel(key)
        ax.grid(True, which="both", alpha=0.3)
    ax.set_title(title, fontsize=9)
    fig.suptitle(sub, fontsize=8, y=0.995)
    fig.tight_layout()
    import io

    buf = io.BytesIO()
    fmt = os.path.splitext(path)[1].lower().lstrip(".") or "png"
    fig.savefig(buf, format=fmt, metadata={"Software": None} if fmt == "png" else {"Date": None})
    plt.close(fig)
    return str(write_atomic(path, buf.getvalue()))


def write_figures(result, prefix: str, technique: str = "reference", margin: str = "pbh") -> list[str]:
    """``prefix`` like ``out/2r.png`` gives ``out/2r-lel.png``, ``out/2r-obsv-reference.png`` ..."""
    from armrank.core.errors import InputError

    root, suffix = os.path.splitext(prefix)
    if suffix.lower() not in (".png", ".svg"):
        raise InputError("--plot", f"unknown figure format {suffix or '(no suffix)'!r}", ".png, .svg")
    return [plot_sweep(result, f"{root}-{slug}{suffix}", key, tech) for slug, key, tech in figure_list(result, technique, margin)]
