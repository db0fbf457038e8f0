"""``armrank placement``: the answer (minimal motor and sensor sets) first, then every set, as text or JSON."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from rich.console import Console, Group
from rich.table import Table
from rich.text import Text

from armrank.reports.canonical import PLACEMENT_SCHEMA as SCHEMA  # noqa: F401 - the placement JSON is canonical.py's
from armrank.reports.canonical import placement_dict  # noqa: F401
from armrank.reports.escape import rich_text
from armrank.reports.precision import upper_bound
from armrank.reports.terminal import short
from armrank.reports.view import state_units


def _name(kind: str, members) -> str:
    return "{" + ", ".join(("joint " if kind == "motors" else "") + m for m in members) + "}"


def _tau(search, members) -> str:
    rows = [r for r in search.rows if r.members == tuple(members) and r.evaluated and r.distance is not None]
    if not rows:
        return "tau not evaluated"
    worst = min(rows, key=lambda r: r.distance)
    return (f"tau {'<= ' if not worst.certified else ''}{upper_bound(worst.distance):.3g}" + ("" if worst.certified else " (not certified)")
            + (" (smallest over the points)" if len(rows) > 1 else ""))


def answer_lines(p) -> list[str]:
    """The answer: the minimal motor sets and the minimal sensor sets, with their distances."""
    out = []
    for s, what, extra in ((p.motors, "motor sets (exact reference controllable)", ""),
                           (p.sensors, "sensor sets (exact reference observable)",
                            f", with motors on joint(s) {', '.join(map(str, p.actuated_for_sensors)) or 'none'}")):
        sets = "; ".join(f"{_name(s.kind, m)} {_tau(s, m)}" for m in s.minimal) or "none suffices"
        out.append(f"minimal {what}{extra}: {sets}")
    return out


TAU_LEGEND = ("distance: the reference's distance to uncontrollability / unobservability, tau, in the state's "
              "units (rad, rad/s, m, m/s), <= an upper bound not certified to 2%; * implied by a subset, not re-evaluated")


def tau_legend(p) -> str:
    """:data:`TAU_LEGEND` naming only the units of the placement's arm (``rad, rad/s`` on an all-revolute one)."""
    joints = p.joint_types
    return TAU_LEGEND.replace("rad, rad/s, m, m/s", state_units(joints)) if joints else TAU_LEGEND


def _mark(v: bool | None, evaluated: bool) -> str:
    return "—" if v is None else ("yes" if v else "no") + ("*" if not evaluated else "")


def _lie_mark(v: bool | None, evaluated: bool) -> str:
    """The Lie rank condition: a rank short at the last depth computed is "not shown", not a "no"."""
    return "not shown" if v is False else _mark(v, evaluated)


def search_cells(s, name: Callable[[str], str] = short) -> tuple[list[str], list[list[str]]]:
    """The table of one search as text: the headers (``name(technique id)``) and one row per set and point
    (``yes*``: implied by a subset)."""
    techs = next((list(r.techniques) for r in s.rows if r.evaluated), [])
    headers = ["motors" if s.kind == "motors" else "sensors", "point", *[name(t) for t in techs], "reference", "distance", "Lie"]
    rows = []
    for r in s.rows:
        dist = "—" if r.distance is None else ("" if r.certified else "<=") + f"{upper_bound(r.distance):.3g}"
        rows.append([",".join(r.members), r.point,
                     *[_mark(r.techniques.get(t, True if not r.evaluated else None), r.evaluated) for t in techs],
                     _mark(r.reference, r.evaluated), dist, _lie_mark(r.lie, r.evaluated)])
    return headers, rows


@dataclass(frozen=True)
class SearchView:
    title: str
    headers: list[str]
    rows: list[list[str]]
    note: str


@dataclass(frozen=True)
class PlacementView:
    """A placement for a report or a screen: the answer first (:func:`answer_lines`), then each search's table."""

    arm: str
    points: str
    answer: list[str]
    legend: str
    searches: list[SearchView]


def placement_view(p) -> PlacementView:
    searches = [SearchView(title, *search_cells(s), s.note) for s, title in
                ((p.motors, "motor sets: controllability"), (p.sensors, "sensor sets: observability"))]
    return PlacementView(p.arm, ", ".join(p.points), answer_lines(p), tau_legend(p), searches)


_STYLE = {"yes": "green", "no": "red", "not shown": "yellow", "—": "dim"}


def search_table(s, title: str) -> Table:
    headers, rows = search_cells(s)
    tab = Table(title=title)
    for k, h in enumerate(headers):
        tab.add_column(h, no_wrap=k < 2)
    for row in rows:
        tab.add_row(*map(rich_text, row[:2]), *[rich_text(c, style=_STYLE.get(c.rstrip("*"), "")) for c in row[2:-2]], rich_text(row[-2]),
                    rich_text(row[-1], style=_STYLE.get(row[-1].rstrip("*"), "")))
    return tab


def render_placement(p, console: Console) -> None:
    console.print(rich_text(f"{p.arm}: which motors and sensors suffice, at {', '.join(p.points)}", style="bold"))
    for line in answer_lines(p):
        console.print(rich_text(line, style="bold"))
    console.print(Text(tau_legend(p), style="dim"))
    console.print(Group(search_table(p.motors, "motor sets: controllability"), rich_text(p.motors.note, style="dim"),
                        search_table(p.sensors, "sensor sets: observability"), rich_text(p.sensors.note, style="dim")))
