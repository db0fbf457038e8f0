"""The arm's drawing laid out in the plane: views, 2-D points and marks, shared by the SVG figures and the TUI.

A planar arm is drawn in its own plane (:meth:`Pose.plane`); a spatial one in two orthographic views, from
above (``x-y``) and from the front (``x-z``).  Every point comes from the model's :class:`Pose` at ``q``; the
reference direction of each joint's angle (the arc of ``θi``) is the direction of link ``i`` with ``q_i = 0``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from armrank.core.model.pose import Pose


@dataclass(frozen=True)
class Marks:
    """What is drawn on the joints besides the geometry: the motors (0-based joints) and the sensed outputs."""

    actuated: frozenset[int] = frozenset()
    sensed: tuple[str, ...] = ()

    def sensor_at(self, i: int) -> bool:
        return f"q{i + 1}" in self.sensed or f"dq{i + 1}" in self.sensed

    @property
    def tip_sensed(self) -> bool:
        return "ee" in self.sensed


@dataclass(frozen=True)
class View:
    title: str
    right: np.ndarray  # (3,) unit
    up: np.ndarray  # (3,) unit

    def project(self, P: np.ndarray) -> np.ndarray:
        P = np.atleast_2d(P)
        return np.stack([P @ self.right, P @ self.up], axis=-1)

    @property
    def normal(self) -> np.ndarray:
        return np.cross(self.right, self.up)


@dataclass(frozen=True)
class Panel:
    """One view of the arm in 2-D (``x`` right, ``y`` up, metres)."""

    view: View
    planar: bool
    types: tuple[str, ...]
    variables: tuple[str, ...]
    path: np.ndarray  # (K, 2)
    joints: np.ndarray  # (n, 2)
    axes: np.ndarray  # (n, 2) projected joint axes (the slide of a P joint)
    coms: np.ndarray  # (n, 2), NaN where the model has no mass
    tip: np.ndarray  # (2,)
    links: np.ndarray  # (n, 2) direction of link i (joint i to the next joint or the tip), unit or 0
    zero: np.ndarray  # (n, 2) that direction at q_i = 0
    gravity: np.ndarray | None  # (2,) unit in the view, or None
    gravity_into: int  # +1 gravity into the view, -1 out of it, 0 in the view or none
    ghosts: tuple[np.ndarray, ...] = field(default_factory=tuple)  # (K, 2) paths of displaced poses

    def bounds(self) -> tuple[float, float, float, float]:
        P = np.vstack([self.path, self.joints, self.tip[None], *self.ghosts])
        c = self.coms[~np.isnan(self.coms).any(axis=1)]
        if len(c):
            P = np.vstack([P, c])
        return float(P[:, 0].min()), float(P[:, 0].max()), float(P[:, 1].min()), float(P[:, 1].max())


TOP = View("from above (x–y)", np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]))
FRONT = View("from the front (x–z)", np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0]))


def views(pose: Pose) -> list[View]:
    """The arm's plane, or the two orthographic views of a spatial arm."""
    plane = pose.plane()
    if plane is not None:
        return [View("in its plane", plane[0], plane[1])]
    return [TOP, FRONT]


def _unit2(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.where(n > 1e-12, v / np.where(n > 1e-12, n, 1.0), 0.0)


def _link_dirs(pose: Pose) -> np.ndarray:
    nxt = np.vstack([pose.joints[1:], pose.tip[None]])
    return nxt - pose.joints


def panels(model, q: Sequence[float] | np.ndarray, ghosts: Sequence[Sequence[float]] = ()) -> list[Panel]:
    """The views of ``model`` at ``q`` (``model.pose``), with the paths of the displaced poses ``ghosts``.

    Raises ``ValueError`` when the model has no kinematics to draw."""
    qa = np.asarray(q, float)
    pose = model.pose(qa)
    if pose is None:
        raise ValueError(f"model {model.name!r} has no kinematics to draw")
    zero_dirs = np.empty_like(pose.joints)
    for i in range(pose.n):
        q0 = qa.copy()
        q0[i] = 0.0
        zero_dirs[i] = _link_dirs(model.pose(q0))[i]
    ghost_poses = [model.pose(np.asarray(g, float)) for g in ghosts]
    out = []
    vs = views(pose)
    for v in vs:
        g = None
        into = 0
        if pose.gravity is not None:
            g2 = v.project(pose.gravity)[0]
            if np.linalg.norm(g2) > 1e-9:
                g = g2 / np.linalg.norm(g2)
            else:
                into = 1 if float(pose.gravity @ v.normal) < 0 else -1  # the viewer looks along -normal
        out.append(Panel(
            view=v, planar=len(vs) == 1, types=pose.joint_types, variables=pose.variables,
            path=v.project(pose.path), joints=v.project(pose.joints), axes=_unit2(v.project(pose.axes)),
            coms=v.project(pose.coms), tip=v.project(pose.tip)[0],
            links=_unit2(v.project(_link_dirs(pose))), zero=_unit2(v.project(zero_dirs)),
            gravity=g, gravity_into=into, ghosts=tuple(v.project(gp.path) for gp in ghost_poses if gp is not None),
        ))
    return out


def common_scale(ps: Sequence[Panel], width: float, height: float, margin: float) -> float:
    """Pixels per metre that fit every panel into ``width x height`` (one scale for all views)."""
    s = np.inf
    for p in ps:
        x0, x1, y0, y1 = p.bounds()
        span_x, span_y = max(x1 - x0, 1e-6), max(y1 - y0, 1e-6)
        s = min(s, (width - 2 * margin) / span_x, (height - 2 * margin) / span_y)
    return float(s)
