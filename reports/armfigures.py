"""The drawings of one analysed arm for the reports: the arm at its operating point (as the paper's Figures 1-3),
the arm at each listed equilibrium when it is under-actuated, and the arm displaced along each uncontrollable or
unobservable mode a technique or the reference finds (core/linear/motion.py), each with its caption."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from armrank.core.linear.info import IDS, REFERENCE_ID
from armrank.core.linear.motion import position_part, uncontrollable_motion, unobservable_motion
from armrank.core.text import number
from armrank.reports.armdraw import Marks
from armrank.reports.armsvg import arm_svg

MAX_EQUILIBRIA = 8  # small multiples drawn (Lee's three-link arm has eight)
MAX_MODES = 6  # displaced poses drawn per arm
SWING = 0.6  # rad: the largest joint angle of a displaced pose; a slide moves SWING x the arm's reach / 2


@dataclass(frozen=True)
class Drawing:
    svg: str
    caption: str
    wide: bool = False  # two views side by side


@dataclass
class ArmDrawings:
    arm: Drawing | None = None
    equilibria: list[Drawing] = field(default_factory=list)
    equilibria_note: str = ""
    modes: list[Drawing] = field(default_factory=list)
    modes_note: str = ""
    note: str = ""  # why there is no drawing, or what geometry is drawn (the paper's printed models)


def _vec(q) -> str:
    return "[" + ", ".join(number(float(x), 4) for x in q) + "]"


def _marks(a) -> Marks:
    return Marks(frozenset(a.io.actuated), tuple(a.io.sensed))


def _joints(idx) -> str:
    return ", ".join(str(i + 1) for i in idx) if idx else "none"


def arm_drawings(a) -> ArmDrawings:
    """Every drawing of analysis ``a`` (an empty :class:`ArmDrawings` with a note when the model has no kinematics)."""
    m, q0 = a.model, np.asarray(a.point.q, float)
    pose = m.pose(q0)
    if pose is None:
        return ArmDrawings(note=f"{m.name} has no kinematics to draw.")
    out = ArmDrawings(note=pose.note)
    marks = _marks(a)
    spatial = pose.plane() is None
    w = 560 if spatial else 340
    out.arm = Drawing(arm_svg(m, q0, marks, width=w, height=250),
                      f"The {m.name} arm at the operating point {a.point.label}, q0 = {_vec(q0)}; motors at joints "
                      f"{_joints(a.io.actuated)}; sensed {', '.join(a.io.sensed) or 'nothing'}.", spatial)
    if len(a.io.actuated) < m.n:
        out.equilibria, out.equilibria_note = _equilibria(a, marks, spatial)
    out.modes, out.modes_note = _modes(a, marks, spatial, pose)
    return out


def _equilibria(a, marks: Marks, spatial: bool) -> tuple[list[Drawing], str]:
    from armrank.core.operating.equilibria import find_equilibria

    try:
        eq = find_equilibria(a.model, a.io)
    except Exception as e:  # noqa: BLE001 - a numeric chain or an X that does not separate: said in the note
        return [], f"Equilibria not drawn: {e}"
    if not eq.isolated:  # a family (or every q, in a horizontal plane): nothing to draw one by one
        return [], eq.message
    pts = eq.points[:MAX_EQUILIBRIA]
    note = eq.message if not pts else (f"the first {len(pts)} of {eq.count}" if eq.count and eq.count > len(pts) else "")
    return [Drawing(arm_svg(a.model, p.q, marks, width=300 if spatial else 170, height=150, small=True, legend=False),
                    f"equilibrium:{k} ({p.label}), q = {_vec(p.q)}", spatial) for k, p in enumerate(pts)], note


def _reach(pose) -> float:
    P = pose.points() - pose.path[0]
    return float(np.linalg.norm(P, axis=1).max(initial=0.0)) or 1.0


@dataclass
class LostMode:
    """A mode no input reaches (no output sees), the joint displacement drawn for it, and who finds it."""

    mode: str  # "uncontrollable mode s = 0"
    dq: np.ndarray  # the displacement drawn (SWING rad at the largest angle)
    by: list[str]  # the titles of the techniques (and the reference) that find it
    share: float  # the share of the state direction in the joint coordinates


def lost_modes(a) -> tuple[list[LostMode], list[str]]:
    """Every distinct (kind, eigenvalue, motion) lost by a technique or the reference, the reference's first, and
    the notes on modes that move the velocities only."""
    m, n = a.model, a.model.n
    found: list[LostMode] = []
    velocity_only: list[str] = []
    for tid in sorted(IDS, key=lambda t: t != REFERENCE_ID):
        r = a.techniques.get(tid)
        if r is None or not r.applicable or r.A0 is None:
            continue
        for kind, test, motion, M in (("uncontrollable", r.controllability, uncontrollable_motion, r.B0),
                                      ("unobservable", r.observability, unobservable_motion, r.D0)):
            if test is None or test.full:
                continue
            for mm in test.details.modes_moved or []:
                lam = complex(*mm.eigenvalue)
                w = motion(r.A0, M, test.rank, lam)
                if w is None:
                    continue
                dq, share = position_part(w, n)
                mode = f"{kind} mode s = {_lam(lam)}"
                if share < 1e-6:
                    velocity_only.append(f"{mode} ({r.title}) moves the velocities only")
                    continue
                hit = next((f for f in found if f.mode == mode and np.abs(np.abs(f.dq) - np.abs(dq)).max() < 1e-6), None)
                if hit:
                    hit.by.append(r.title)
                else:
                    found.append(LostMode(mode, dq, [r.title], share))
    pose = m.pose(np.asarray(a.point.q, float))
    reach = _reach(pose) if pose is not None else 1.0
    scale = np.array([SWING if t == "R" else SWING * reach / 2 for t in m.joint_types])
    for f in found:
        f.dq = scale * f.dq
    return found, velocity_only


def _modes(a, marks: Marks, spatial: bool, pose) -> tuple[list[Drawing], str]:
    """One drawing per lost mode (:func:`lost_modes`), the techniques that find it named together."""
    q0 = np.asarray(a.point.q, float)
    found, velocity_only = lost_modes(a)
    drawings = []
    for f in found[:MAX_MODES]:
        drawings.append(Drawing(
            arm_svg(a.model, q0, marks, ghosts=[q0 + f.dq], width=560 if spatial else 340, height=230),
            f"The {f.mode} found by {_and(f.by)}: the arm (solid) displaced along the mode's motion "
            f"(dashed), dq = {_vec(f.dq)}" + ("" if f.share > 0.999 else f"; its position part ({number(f.share, 2)} of the "
                                              "state direction; the rest is in the velocities)") + ".", spatial))
    notes = velocity_only + ([f"{len(found) - MAX_MODES} more modes not drawn"] if len(found) > MAX_MODES else [])
    return drawings, "; ".join(notes)


def _and(names: list[str]) -> str:
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]


def _lam(z: complex) -> str:
    re, im = number(z.real, 4), number(abs(z.imag), 4)
    if abs(z.imag) < 1e-12:
        return re
    return f"{re} ± {im}i"
