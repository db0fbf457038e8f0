"""Figures as deterministic SVG (matplotlib): response of the nonlinear model against each
technique's linear model, and the singular values of ``C0`` per technique.

The response figure is a direct look at the "Jacobian approximation error" of the paper's
Remark 1: the simulation of :mod:`armrank.core.nonlinear.simulation` (the nonlinear model against each
technique's linear model under one small excitation), drawn.
"""

from __future__ import annotations

import io
import re

import numpy as np

from armrank.core.linear.info import IDS
from armrank.core.nonlinear.simulation import simulate
from armrank.reports.escape import mathtext

COLORS = dict(zip(IDS, ("#1f77b4", "#2ca02c", "#d62728", "#7f7f7f"), strict=False))  # in the registry's order
STYLES = dict(zip(IDS, ("--", "-.", ":", (0, (1, 1))), strict=False))
MAX_PANELS = 6


def _setup():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams.update({
        "svg.hashsalt": "armrank",
        "svg.fonttype": "none",
        "font.family": "DejaVu Sans",
        "font.size": 8,
        "axes.grid": True,
        "grid.alpha": 0.3,
        "lines.linewidth": 1.3,
    })
    return plt


def _svg(fig, prefix: str) -> str:
    buf = io.StringIO()
    fig.savefig(buf, format="svg", metadata={"Date": None, "Creator": None}, bbox_inches="tight")
    import matplotlib.pyplot as plt

    plt.close(fig)
    s = buf.getvalue()
    s = s[s.index("<svg"):]  # drop the XML declaration and doctype: the SVG goes inline
    s = re.sub(r"<!--.*?-->\n?", "", s, flags=re.S)
    return prefix_ids(s, prefix)


def prefix_ids(svg: str, prefix: str) -> str:
    """Give every id of one inline SVG a prefix so that several SVGs on a page cannot collide."""
    svg = re.sub(r'\bid="([^"]+)"', rf'id="{prefix}-\1"', svg)
    svg = re.sub(r'url\(#([^)]+)\)', rf'url(#{prefix}-\1)', svg)
    return re.sub(r'href="#([^"]+)"', rf'href="#{prefix}-\1"', svg)


def response_svg(a, prefix: str) -> tuple[str, str, str]:
    """Figure 1, what excites it (:attr:`Excitation.caption`) and a note: when the nonlinear model could not be
    integrated within its budget (a stiff arm, :mod:`armrank.core.nonlinear.simulation`) the figure is left out
    (``""``) and the note says why."""
    sim = simulate(a)
    if sim.nonlinear is None and sim.note:
        return "", sim.excitation.caption, f"Figure left out: {sim.note}."
    plt = _setup()
    n = a.model.n
    k = min(n, MAX_PANELS)
    cols = 1 if k == 1 else 2 if k <= 4 else 3
    rows = -(-k // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(6.6, 1.9 * rows + 0.5), squeeze=False, sharex=True)
    labels = a.model.joint_labels or [f"q{i + 1}" for i in range(n)]
    for i in range(rows * cols):
        ax = axes[i // cols][i % cols]
        if i >= k:
            ax.axis("off")
            continue
        nl = sim.nonlinear
        if nl is not None:
            ax.plot(sim.t, nl[:, i], color="black", lw=2.0, label="nonlinear model")
            lo, hi = float(nl[:, i].min()), float(nl[:, i].max())
            pad = max(0.6 * (hi - lo), 1e-9 * max(1.0, abs(hi)))  # the exact response fills the panel
            ax.set_ylim(lo - pad, hi + pad)
        for tid, z in sim.linear.items():
            ax.plot(sim.t, z[:, i], color=COLORS.get(tid, "C0"), ls=STYLES.get(tid, "--"),
                    label=mathtext(a.techniques[tid].title))
        title = f"z1{i + 1}: {mathtext(labels[i])}"  # a label is text, never mathtext ($\frac{$) or a control character
        ax.set_title(title.replace(", ", "\n", 1) if cols > 2 else title, fontsize=8)  # three panels a row: long labels on two lines
        if i // cols == rows - 1 or i + cols >= k:
            ax.set_xlabel("t [s]")
            ax.tick_params(labelbottom=True)  # above an empty panel too, where sharex would hide them
    h, lab = axes[0][0].get_legend_handles_labels()
    fig.legend(h, lab, loc="lower center", ncol=min(len(lab), 3), frameon=False, bbox_to_anchor=(0.5, 1.0))
    fig.tight_layout()
    return _svg(fig, prefix), sim.excitation.caption, ""


def singular_values_svg(a, prefix: str) -> str:
    plt = _setup()
    fig, ax = plt.subplots(figsize=(6.6, 2.6))
    drawn, tols = [], []
    for tid, r in a.techniques.items():
        if not r.applicable or r.controllability is None:
            continue
        s = np.asarray(r.controllability.singular_values, float)
        x = np.arange(1, len(s) + 1)
        pos = s > 0
        drawn += list(s[pos])
        tols.append((tid, r.controllability.tolerance))
        ax.semilogy(x[pos], s[pos], marker="o", ms=3.5, color=COLORS.get(tid, "C0"), ls=STYLES.get(tid, "--"),
                    label=mathtext(f"{r.title} (rank {r.controllability.rank}/{r.controllability.required})"))
    if drawn:
        lo, hi = min(drawn) / 30, max(drawn) * 3
        hidden = []
        for tid, tol in tols:
            if lo < tol < hi:
                ax.axhline(tol, color=COLORS.get(tid, "C0"), lw=0.7, alpha=0.6)
            else:
                hidden.append(tol)
        ax.set_ylim(lo, hi)
        if hidden:
            ax.text(0.01, 0.03, f"rank tolerances {min(hidden):.2g} .. {max(hidden):.2g} lie outside the range shown",
                    transform=ax.transAxes, fontsize=7, color="#555")
    ax.set_title("Singular values of C0 (thin lines: rank tolerance, when in range)", fontsize=8)
    ax.set_ylabel("sigma_i (log scale)")
    if tols:  # no technique evaluated (W singular): no legend, and no warning about an empty one on stderr
        ax.legend(fontsize=7, frameon=False)
    from matplotlib.ticker import MaxNLocator

    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("index i of the singular value of C0")
    fig.tight_layout()
    return _svg(fig, prefix)
