"""The arm as an SVG figure, like the paper's Figures 1-3: links as segments, R joints as circles, P joints as
sliders, the joint variables (θ1, θ2, d3) with the arc of each angle from its zero direction, the centres of mass,
motors and sensors, gravity and the end effector; displaced poses (a mode's motion) as dashed ghosts.

Hand-written SVG, numbers to 0.1 px and no ids, dates or random names: the same bytes on every run.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from html import escape

import numpy as np

from armrank.reports.armdraw import Marks, Panel, common_scale, panels
from armrank.reports.escape import visible

MOTOR = "#c0392b"
SENSOR = "#1f6fb4"
LINK = "#3a3a3a"
GHOST = "#8a8a8a"
FONT = "DejaVu Sans, Arial, sans-serif"


def _f(x: float) -> str:
    s = f"{x:.1f}"
    return "0.0" if s == "-0.0" else s


class _Canvas:
    """One panel's pixel frame: metres to pixels (``y`` down), and the SVG elements drawn so far."""

    def __init__(self, panel: Panel, scale: float, x0: float, y0: float, w: float, h: float) -> None:
        bx0, bx1, by0, by1 = panel.bounds()
        self.s = scale
        self.ox = x0 + (w - scale * (bx1 - bx0)) / 2 - scale * bx0
        self.oy = y0 + (h - scale * (by1 - by0)) / 2 + scale * by1
        self.out: list[str] = []

    def px(self, p) -> tuple[float, float]:
        return self.ox + self.s * float(p[0]), self.oy - self.s * float(p[1])

    def add(self, s: str) -> None:
        self.out.append(s)


def _pts(c: _Canvas, P: np.ndarray) -> str:
    return " ".join(f"{_f(x)},{_f(y)}" for x, y in (c.px(p) for p in P))


def _text(x: float, y: float, s: str, size: float = 11, anchor: str = "middle", fill: str = "#000", italic: bool = False) -> str:
    style = ' font-style="italic"' if italic else ""
    return (f'<text x="{_f(x)}" y="{_f(y)}" font-family="{FONT}" font-size="{_f(size)}" text-anchor="{anchor}" '
            f'fill="{fill}"{style}>{escape(visible(s))}</text>')  # a control character would make the SVG invalid XML


def _ghost(c: _Canvas, path: np.ndarray) -> None:
    c.add(f'<polyline points="{_pts(c, path)}" fill="none" stroke="{GHOST}" stroke-width="3" stroke-dasharray="5,3" '
          'stroke-linecap="round" stroke-linejoin="round" opacity="0.8"/>')
    for p in path[1:]:
        x, y = c.px(p)
        c.add(f'<circle cx="{_f(x)}" cy="{_f(y)}" r="2.5" fill="#fff" stroke="{GHOST}" stroke-width="1"/>')


def _base(c: _Canvas, path: np.ndarray) -> None:
    """A hatched mount at the base, on the side away from the first link."""
    x, y = c.px(path[0])
    d = np.zeros(2)
    for p in path[1:]:
        d = np.asarray(p, float) - np.asarray(path[0], float)
        if np.linalg.norm(d) > 1e-9:
            break
    d = d / np.linalg.norm(d) if np.linalg.norm(d) > 1e-9 else np.array([0.0, 1.0])
    ux, uy = 1.0, 0.0  # a level mount (pixels, y down), hatched on the side away from the first link
    nx, ny = 0.0, (1.0 if d[1] >= 0 else -1.0)
    L = 14.0
    c.add(f'<line x1="{_f(x - L * ux)}" y1="{_f(y - L * uy)}" x2="{_f(x + L * ux)}" y2="{_f(y + L * uy)}" stroke="#000" stroke-width="1.5"/>')
    for k in range(-3, 4):
        sx, sy = x + 4.5 * k * ux, y + 4.5 * k * uy
        c.add(f'<line x1="{_f(sx)}" y1="{_f(sy)}" x2="{_f(sx + 5 * nx - 3 * ux)}" y2="{_f(sy + 5 * ny - 3 * uy)}" stroke="#000" stroke-width="0.8"/>')


def _slider(c: _Canvas, p, axis: np.ndarray, motor: bool, length: float) -> None:
    """A sleeve along the slide of a P joint, starting at its origin."""
    x, y = c.px(p)
    ax, ay = float(axis[0]), -float(axis[1])
    if math.hypot(ax, ay) < 1e-9:  # the slide points at the viewer: a square
        c.add(f'<rect x="{_f(x - 6)}" y="{_f(y - 6)}" width="12" height="12" fill="{MOTOR if motor else "#fff"}" stroke="#000" stroke-width="1.5"/>')
        return
    nx, ny = -ay, ax
    w = 6.0
    corners = [(x - w * nx, y - w * ny), (x + length * ax - w * nx, y + length * ay - w * ny),
               (x + length * ax + w * nx, y + length * ay + w * ny), (x + w * nx, y + w * ny)]
    pts = " ".join(f"{_f(a)},{_f(b)}" for a, b in corners)
    c.add(f'<polygon points="{pts}" fill="{MOTOR if motor else "#fff"}" fill-opacity="{0.85 if motor else 0.6}" stroke="#000" stroke-width="1.5"/>')


def _com(c: _Canvas, p) -> None:
    """The centre-of-mass symbol: a circle with two opposite quarters filled."""
    x, y = c.px(p)
    r = 4.0
    c.add(f'<circle cx="{_f(x)}" cy="{_f(y)}" r="{_f(r)}" fill="#fff" stroke="#000" stroke-width="1"/>')
    c.add(f'<path d="M{_f(x)},{_f(y)} L{_f(x + r)},{_f(y)} A{_f(r)},{_f(r)} 0 0 0 {_f(x)},{_f(y - r)} Z '
          f'M{_f(x)},{_f(y)} L{_f(x - r)},{_f(y)} A{_f(r)},{_f(r)} 0 0 0 {_f(x)},{_f(y + r)} Z" fill="#000"/>')


def _diamond(c: _Canvas, x: float, y: float) -> None:
    r = 4.0
    pts = f"{_f(x)},{_f(y - r)} {_f(x + r)},{_f(y)} {_f(x)},{_f(y + r)} {_f(x - r)},{_f(y)}"
    c.add(f'<polygon points="{pts}" fill="{SENSOR}" stroke="#000" stroke-width="0.6"/>')


def _angle(c: _Canvas, p, zero: np.ndarray, link: np.ndarray, label: str, small: bool) -> None:
    """The arc of a joint angle from its zero direction (dashed ray) to the link, and its label."""
    x, y = c.px(p)
    a0 = math.atan2(float(zero[1]), float(zero[0]))
    a1 = math.atan2(float(link[1]), float(link[0]))
    d = math.remainder(a1 - a0, 2 * math.pi)
    r = 14.0 if small else 20.0
    ray = r + 10
    c.add(f'<line x1="{_f(x)}" y1="{_f(y)}" x2="{_f(x + ray * math.cos(a0))}" y2="{_f(y - ray * math.sin(a0))}" stroke="#555" '
          'stroke-width="0.8" stroke-dasharray="3,2"/>')
    if abs(d) > 0.02:
        ex, ey = x + r * math.cos(a0 + d), y - r * math.sin(a0 + d)
        sweep = 0 if d > 0 else 1
        big = 1 if abs(d) > math.pi else 0
        c.add(f'<path d="M{_f(x + r * math.cos(a0))},{_f(y - r * math.sin(a0))} A{_f(r)},{_f(r)} 0 {big} {sweep} {_f(ex)},{_f(ey)}" '
              'fill="none" stroke="#555" stroke-width="0.9"/>')
    mid = a0 + d / 2 if abs(d) > 0.35 else a0 - (0.45 if d >= 0 else -0.45)
    lr = r + (8 if small else 11)
    c.add(_text(x + lr * math.cos(mid), y - lr * math.sin(mid) + 4, label, 9 if small else 11, italic=True))


def _gravity(c: _Canvas, panel: Panel, x: float, y: float) -> None:
    if panel.gravity is not None:
        gx, gy = float(panel.gravity[0]), -float(panel.gravity[1])
        L = 24.0
        x0, y0 = x - gx * L / 2, y - gy * L / 2
        x1, y1 = x + gx * L / 2, y + gy * L / 2
        nx, ny = -gy, gx
        c.add(f'<line x1="{_f(x0)}" y1="{_f(y0)}" x2="{_f(x1 - 5 * gx)}" y2="{_f(y1 - 5 * gy)}" stroke="#000" stroke-width="1.4"/>')
        c.add(f'<polygon points="{_f(x1)},{_f(y1)} {_f(x1 - 7 * gx + 3.5 * nx)},{_f(y1 - 7 * gy + 3.5 * ny)} '
              f'{_f(x1 - 7 * gx - 3.5 * nx)},{_f(y1 - 7 * gy - 3.5 * ny)}" fill="#000"/>')
        c.add(_text(x + 10 * abs(gy) + 4, y + 4, "g", 11, "start", italic=True))
    elif panel.gravity_into:
        r = 6.0
        c.add(f'<circle cx="{_f(x)}" cy="{_f(y)}" r="{_f(r)}" fill="#fff" stroke="#000" stroke-width="1.2"/>')
        if panel.gravity_into > 0:
            k = r * 0.7
            cross = f"M{_f(x - k)},{_f(y - k)} L{_f(x + k)},{_f(y + k)} M{_f(x - k)},{_f(y + k)} L{_f(x + k)},{_f(y - k)}"
            c.add(f'<path d="{cross}" stroke="#000" stroke-width="1.2"/>')
        else:
            c.add(f'<circle cx="{_f(x)}" cy="{_f(y)}" r="1.8" fill="#000"/>')
        c.add(_text(x + 10, y + 4, "g", 11, "start", italic=True))


def _panel(c: _Canvas, panel: Panel, marks: Marks, small: bool, sleeve: float) -> None:
    for g in panel.ghosts:
        _ghost(c, g)
    _base(c, panel.path)
    c.add(f'<polyline points="{_pts(c, panel.path)}" fill="none" stroke="{LINK}" stroke-width="{4 if small else 5}" '
          'stroke-linecap="round" stroke-linejoin="round"/>')
    for i, t in enumerate(panel.types):
        if t == "P":
            _slider(c, panel.joints[i], panel.axes[i], i in marks.actuated, sleeve)
    for i in range(len(panel.types)):
        if not np.isnan(panel.coms[i]).any():
            _com(c, panel.coms[i])
    tx, ty = c.px(panel.tip)
    c.add(f'<circle cx="{_f(tx)}" cy="{_f(ty)}" r="3" fill="#000"/>')
    if marks.tip_sensed:
        _diamond(c, tx + 8, ty - 8)
    for i, t in enumerate(panel.types):
        x, y = c.px(panel.joints[i])
        motor = i in marks.actuated
        if t == "R":
            r = 6.5 if motor else 5.5
            c.add(f'<circle cx="{_f(x)}" cy="{_f(y)}" r="{_f(r)}" fill="{MOTOR if motor else "#fff"}" stroke="#000" stroke-width="1.5"/>')
            if panel.planar:
                _angle(c, panel.joints[i], panel.zero[i], panel.links[i], panel.variables[i], small)
            elif i == _first_at(panel, i):
                same = [panel.variables[k] for k in range(len(panel.types)) if panel.types[k] == "R" and _first_at(panel, k) == i]
                c.add(_text(x - 9, y - 9, ", ".join(same), 9 if small else 11, "end", italic=True))
        else:
            a = panel.axes[i]
            lx, ly = x + sleeve * float(a[0]) / 2 + 12 * float(a[1]), y - sleeve * float(a[1]) / 2 + 12 * float(a[0])
            c.add(_text(lx, ly + 4, panel.variables[i], 9 if small else 11, "middle", italic=True))
        if marks.sensor_at(i):
            _diamond(c, x + 9, y + 9)


def _first_at(panel: Panel, i: int) -> int:
    """The first R joint drawn at the same place as joint ``i`` in this view (their labels are written together)."""
    for k in range(i + 1):
        if panel.types[k] == "R" and np.linalg.norm(panel.joints[k] - panel.joints[i]) < 1e-9:
            return k
    return i


def arm_svg(model, q: Sequence[float] | np.ndarray, marks: Marks | None = None, ghosts: Sequence[Sequence[float]] = (),
            width: float = 340, height: float = 250, small: bool = False, legend: bool = True) -> str:
    """The SVG of ``model`` at ``q`` (planar: one view; spatial: from above and from the front, side by side)."""
    marks = marks or Marks()
    ps = panels(model, q, ghosts)
    k = len(ps)
    title_h = 0 if k == 1 else 16
    legend_h = 18 if legend else 0
    pw = width if k == 1 else width / k
    ph = height - title_h - legend_h
    margin = 26.0 if small else 34.0
    scale = common_scale(ps, pw, ph, margin)
    x0_all, x1_all = min(p.bounds()[0] for p in ps), max(p.bounds()[1] for p in ps)
    sleeve = min(28.0, 0.25 * scale * max(x1_all - x0_all, 1e-6)) if not small else 14.0
    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{_f(width)}" height="{_f(height)}" viewBox="0 0 {_f(width)} {_f(height)}">',
             f'<rect x="0" y="0" width="{_f(width)}" height="{_f(height)}" fill="#fff"/>']
    for j, p in enumerate(ps):
        c = _Canvas(p, scale, j * pw, title_h, pw, ph)
        _panel(c, p, marks, small, sleeve)
        if title_h:
            parts.append(_text(j * pw + pw / 2, 12, p.view.title, 10, fill="#333"))
        if j:
            parts.append(f'<line x1="{_f(j * pw)}" y1="{_f(title_h)}" x2="{_f(j * pw)}" y2="{_f(title_h + ph)}" stroke="#ccc" stroke-width="1"/>')
        _gravity(c, p, j * pw + pw - 22, title_h + 20)
        parts += c.out
    if legend:
        parts.append(_legend(height - 6, width, bool(ghosts)))
    parts.append("</svg>")
    return "\n".join(parts) + "\n"


def _legend(y: float, width: float, ghost: bool) -> str:
    items = [f'<circle cx="10" cy="{_f(y - 4)}" r="5" fill="{MOTOR}" stroke="#000" stroke-width="1"/>', _text(19, y, "motor", 9, "start"),
             f'<circle cx="62" cy="{_f(y - 4)}" r="5" fill="#fff" stroke="#000" stroke-width="1"/>', _text(71, y, "passive joint", 9, "start"),
             f'<polygon points="138,{_f(y - 8)} 142,{_f(y - 4)} 138,{_f(y)} 134,{_f(y - 4)}" fill="{SENSOR}"/>', _text(146, y, "sensed", 9, "start"),
             f'<circle cx="192" cy="{_f(y - 4)}" r="4" fill="#fff" stroke="#000" stroke-width="1"/>'
             f'<path d="M192,{_f(y - 4)} L196,{_f(y - 4)} A4,4 0 0 0 192,{_f(y - 8)} Z '
             f'M192,{_f(y - 4)} L188,{_f(y - 4)} A4,4 0 0 0 192,{_f(y)} Z" fill="#000"/>',
             _text(200, y, "centre of mass", 9, "start")]
    if ghost and width >= 330:
        items += [f'<line x1="272" y1="{_f(y - 4)}" x2="288" y2="{_f(y - 4)}" stroke="{GHOST}" stroke-width="3" stroke-dasharray="5,3"/>',
                  _text(292, y, "displaced", 9, "start")]
    return "\n".join(items)
