"""A block-character plot of a margin against a swept value (log scale), for the terminal.

Each column is one sample (the samples are resampled to the width by taking the smallest value of
the samples that fall in a column, so a loss of rank is never hidden), drawn as a bar of eighth
blocks from the bottom; the axis reads the decade at the top of the top row, in the middle, and the
floor (``DECADES`` below) at the bottom row.  Values at or below the floor (and exact zeros) are
drawn as ``·`` on the bottom line; missing values (not an equilibrium) as a blank column.
"""

from __future__ import annotations

import math

import numpy as np
from rich.text import Text

BLOCKS = " ▁▂▃▄▅▆▇█"
DECADES = 8  # log range shown below the largest value


def resample_min(y: np.ndarray, width: int) -> np.ndarray:
    """``y`` reduced to ``width`` columns by the smallest value per column (NaN if all are NaN)."""
    y = np.asarray(y, float)
    if y.size <= width:
        return y
    edges = np.linspace(0, y.size, width + 1).astype(int)
    out = np.full(width, np.nan)
    for k in range(width):
        part = y[edges[k]:max(edges[k + 1], edges[k] + 1)]
        if np.isfinite(part).any():
            out[k] = np.nanmin(part)
    return out


def block_plot(x: np.ndarray, y: np.ndarray, width: int = 60, height: int = 8, label: str = "") -> Text:
    """``y(x)`` on a log scale as ``height`` rows of eighth blocks, with the decade axis on the left."""
    x = np.asarray(x, float)
    ys = resample_min(np.asarray(y, float), max(4, width))
    fin = ys[np.isfinite(ys)]
    pos = fin[fin > 0]
    t = Text()
    if label:
        t.append(label + "\n", style="bold")
    if pos.size == 0:
        t.append("(no positive value to draw: every computed margin is zero)\n" if fin.size else "(nothing computed)\n", style="dim")
        return t
    top = math.ceil(math.log10(float(pos.max())) + 1e-12)
    bottom = top - DECADES
    levels = height * 8
    heights: list[int | None] = []
    for v in ys:
        if not np.isfinite(v):
            heights.append(None)
        elif v <= 10.0 ** bottom:
            heights.append(0)
        else:
            heights.append(max(1, min(levels, round((math.log10(v) - bottom) / DECADES * levels))))
    gutter = 8
    mid = (height + 1) // 2
    for r in range(height, 0, -1):  # row r covers eighths (r-1)*8 .. r*8
        dec = top if r == height else bottom if r == 1 else round(bottom + DECADES * r / height)
        t.append(f"1e{dec:+03d} ┤".rjust(gutter) if r in (height, 1, mid) else " " * (gutter - 1) + "│", style="dim")
        for h in heights:
            if h is None:
                t.append(" ")
            elif r == 1 and h == 0:
                t.append("·", style="bold red")
            else:
                fill = h - (r - 1) * 8
                t.append(BLOCKS[max(0, min(8, fill))], style="red" if h <= 8 else "green")
        t.append("\n")
    t.append(" " * (gutter - 1) + "└" + "─" * len(heights) + "\n", style="dim")
    lo, hi = f"{x.min():.4g}", f"{x.max():.4g}"
    t.append(" " * gutter + lo + " " * max(1, len(heights) - len(lo) - len(hi)) + hi + "\n", style="dim")
    return t
