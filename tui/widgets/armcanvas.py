"""The arm drawn in the terminal with braille dots (2 x 4 per cell, so a dot is about square).

The layout is the reports' (reports/armdraw.py: the model's pose, its plane or two views); links are solid dot
lines, a displaced pose (a lost mode's motion) a dotted ghost, and the joints, centres of mass and tip are
characters over the dots: ``●`` a joint with a motor and ``○`` one without (``■`` / ``□`` for a slide), ``+`` a
centre of mass, ``◆`` the tip, ``θ1``/``d3`` the joint variables (``◇`` after a sensed one), ``g`` with an arrow
for gravity (``g⊗`` into the page).  Glyphs, not colours, carry the meaning, so it reads the same with NO_COLOR.
Rendered line by line through Textual's Strip API, re-laid out when the widget is resized.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from rich.segment import Segment
from rich.style import Style
from textual.strip import Strip
from textual.widget import Widget

from armrank.reports.armdraw import Marks, Panel, panels

BITS = ((0x01, 0x08), (0x02, 0x10), (0x04, 0x20), (0x40, 0x80))  # [dot row][dot column]
ARROWS = "→↗↑↖←↙↓↘"
SOLID, GHOST_STYLE = Style(bold=True), Style(dim=True)
MOTOR_STYLE, TEXT_STYLE = Style(bold=True, color="red"), Style(italic=True)


class Raster:
    """A grid of braille cells (solid and ghost dots) with characters laid over it."""

    def __init__(self, cols: int, rows: int) -> None:
        self.cols, self.rows = cols, rows
        self.solid = np.zeros((rows * 4, cols * 2), dtype=bool)
        self.ghost = np.zeros((rows * 4, cols * 2), dtype=bool)
        self.over: dict[tuple[int, int], tuple[str, Style]] = {}

    def line(self, a: tuple[float, float], b: tuple[float, float], ghost: bool = False) -> None:
        """Dots from ``a`` to ``b`` (dot coordinates, ``y`` down); a ghost sets every other dot."""
        n = int(max(abs(b[0] - a[0]), abs(b[1] - a[1]))) + 1
        grid = self.ghost if ghost else self.solid
        for k in range(n + 1):
            if ghost and k % 2:
                continue
            t = k / n
            x, y = round(a[0] + (b[0] - a[0]) * t), round(a[1] + (b[1] - a[1]) * t)
            if 0 <= y < grid.shape[0] and 0 <= x < grid.shape[1]:
                grid[y, x] = True

    def put(self, col: int, row: int, text: str, style: Style, keep: bool = False) -> None:
        for k, ch in enumerate(text):
            c = col + k
            if 0 <= c < self.cols and 0 <= row < self.rows and not (keep and (c, row) in self.over):
                self.over[(c, row)] = (ch, style)

    def free(self, col: int, row: int, width: int) -> bool:
        return all(0 <= col + k < self.cols and 0 <= row < self.rows and (col + k, row) not in self.over for k in range(width))

    def strips(self) -> list[Strip]:
        out = []
        for r in range(self.rows):
            segs: list[Segment] = []
            for c in range(self.cols):
                if (c, r) in self.over:
                    ch, st = self.over[(c, r)]
                else:
                    bits, ghost_only = 0, True
                    for dy in range(4):
                        for dx in range(2):
                            y, x = r * 4 + dy, c * 2 + dx
                            if self.solid[y, x]:
                                bits |= BITS[dy][dx]
                                ghost_only = False
                            elif self.ghost[y, x]:
                                bits |= BITS[dy][dx]
                    ch = chr(0x2800 + bits) if bits else " "
                    st = GHOST_STYLE if bits and ghost_only else SOLID if bits else Style()
                if segs and segs[-1].style == st:
                    segs[-1] = Segment(segs[-1].text + ch, st)
                else:
                    segs.append(Segment(ch, st))
            out.append(Strip(segs, self.cols))
        return out


def _arrow(v: np.ndarray) -> str:
    k = round(math.atan2(float(v[1]), float(v[0])) / (math.pi / 4)) % 8
    return ARROWS[k]


def draw_panel(r: Raster, p: Panel, marks: Marks, col0: int, row0: int, cols: int, rows: int) -> None:
    """Panel ``p`` into the cells ``col0 .. col0+cols``, ``row0 .. row0+rows`` of ``r``."""
    x0, x1, y0, y1 = p.bounds()
    pad = 2.0
    w_dots, h_dots = cols * 2 - 2 * pad - 4, rows * 4 - 2 * pad - 4  # room for labels around the arm
    s = min(w_dots / max(x1 - x0, 1e-6), h_dots / max(y1 - y0, 1e-6))
    ox = col0 * 2 + (cols * 2 - s * (x1 - x0)) / 2 - s * x0
    oy = row0 * 4 + (rows * 4 - s * (y1 - y0)) / 2 + s * y1

    def dot(pt) -> tuple[float, float]:
        return ox + s * float(pt[0]), oy - s * float(pt[1])

    def cell(pt) -> tuple[int, int]:
        x, y = dot(pt)
        return int(x // 2), int(y // 4)

    for g in p.ghosts:
        for a, b in zip(g[:-1], g[1:], strict=True):
            r.line(dot(a), dot(b), ghost=True)
    for a, b in zip(p.path[:-1], p.path[1:], strict=True):
        r.line(dot(a), dot(b))
    for i in range(len(p.types)):
        if not np.isnan(p.coms[i]).any():
            c, w = cell(p.coms[i])
            r.put(c, w, "+", SOLID)
    c, w = cell(p.tip)
    r.put(c, w, "◆", SOLID)
    if marks.tip_sensed:
        r.put(c + 1, w, "◇", SOLID, keep=True)
    for i, t in enumerate(p.types):
        c, w = cell(p.joints[i])
        motor = i in marks.actuated
        glyph = ("●" if motor else "○") if t == "R" else ("■" if motor else "□")
        r.put(c, w, glyph, MOTOR_STYLE if motor else SOLID)
    placed: dict[tuple[int, int], list[str]] = {}
    for i in range(len(p.types)):  # joints drawn in one cell (a view along an axis) share one label
        placed.setdefault(cell(p.joints[i]), []).append(p.variables[i] + ("◇" if marks.sensor_at(i) else ""))
    for (c, w), names in placed.items():
        text = ",".join(names)
        for dc, dw in ((1, 0), (-len(text), 0), (1, -1), (1, 1), (-len(text), -1), (-len(text), 1)):
            if r.free(c + dc, w + dw, len(text)):
                r.put(c + dc, w + dw, text, TEXT_STYLE)
                break
    if p.gravity is not None:
        gravity = f"g{_arrow(p.gravity)}"
    elif p.gravity_into:
        gravity = "g⊗" if p.gravity_into > 0 else "g⊙"
    else:
        gravity = ""
    if gravity:
        r.put(col0 + cols - 3, row0, gravity, SOLID)


def render_arm(model, q: Sequence[float], marks: Marks, cols: int, rows: int, ghosts: Sequence[Sequence[float]] = ()) -> list[Strip]:
    """The arm at ``q`` in ``cols x rows`` cells (a spatial arm: from above on the left, from the front on the right)."""
    ps = panels(model, q, ghosts)
    r = Raster(cols, rows)
    if len(ps) == 1:
        draw_panel(r, ps[0], marks, 0, 0, cols, rows)
    else:
        half = cols // 2
        for k, (p, title) in enumerate(zip(ps, ("above", "front"), strict=True)):
            draw_panel(r, p, marks, k * half, 1, half, rows - 1)
            r.put(k * half, 0, title, Style(dim=True))
    return r.strips()


class ArmCanvas(Widget):
    """The drawing of one arm at one configuration, re-laid out to the widget's size."""

    DEFAULT_CSS = "ArmCanvas { width: 1fr; height: 1fr; min-height: 5; }"

    def __init__(self, *args, **kw) -> None:
        super().__init__(*args, **kw)
        self._arm: tuple | None = None
        self._message = ""
        self._cache: tuple[tuple[int, int], list[Strip]] | None = None

    def show_arm(self, model, q: Sequence[float], marks: Marks | None = None, ghosts: Sequence[Sequence[float]] = ()) -> None:
        self._arm = (model, np.asarray(q, float), marks or Marks(), [np.asarray(g, float) for g in ghosts])
        self._message = ""
        self._cache = None
        self.refresh()

    def show_message(self, text: str) -> None:
        self._arm, self._message, self._cache = None, text, None
        self.refresh()

    def _strips(self) -> list[Strip]:
        size = (self.size.width, self.size.height)
        if self._cache is not None and self._cache[0] == size:
            return self._cache[1]
        cols, rows = size
        strips: list[Strip] = []
        if self._arm is not None and cols >= 8 and rows >= 3:
            model, q, marks, ghosts = self._arm
            try:
                strips = render_arm(model, q, marks, cols, rows, ghosts)
            except ValueError as e:  # no kinematics
                self._message = str(e)
        if not strips and self._message:
            strips = [Strip([Segment(self._message[k:k + cols], Style(dim=True))]) for k in range(0, len(self._message), max(cols, 1))][:rows]
        self._cache = (size, strips)
        return strips

    def render_line(self, y: int) -> Strip:
        strips = self._strips()
        base = self.rich_style  # the widget's own colours under the dots (and a style on every segment: NO_COLOR's filter needs one)
        return strips[y].apply_style(base) if y < len(strips) else Strip.blank(self.size.width, base)
