"""Inputs and outputs: which joints have a motor and what is measured, and their one grammar.

``actuated``: ``1,3`` (1-based joints), ``all`` or ``none``; ``sensed``: ``q1,dq2,ee`` (joint
positions, joint velocities, the end effector).  Text is read once, at the door (:func:`parse_motors`,
:func:`parse_outputs`: a request's typed choice), and checked against an arm when it is built
(:func:`check_motors`, :func:`check_outputs`); :func:`parse_actuated` and :func:`parse_sensed` do both.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Final, Literal

from armrank.core.errors import InputError
from armrank.core.model.protocol import ArmDynamics

if TYPE_CHECKING:
    import numpy as np


@dataclass
class IO:
    """Which joints have a motor (0-based) and what is measured (``q1``, ``dq2``, ``ee``)."""

    actuated: list[int]
    sensed: list[str]

    @classmethod
    def default(cls, n: int) -> IO:
        return cls(list(range(n)), [f"q{i + 1}" for i in range(n)])

    def selection(self, n: int) -> np.ndarray:
        """The n x m matrix that places the m actuated inputs on their joints."""
        import numpy as np  # here, so that reading a spec (which parses ``sensed``) does not load numpy

        S = np.zeros((n, len(self.actuated)))
        for c, j in enumerate(self.actuated):
            S[j, c] = 1.0
        return S

    def input_map(self, model: ArmDynamics) -> np.ndarray:
        """``S`` restricted to the actuated motors (n x m): the generalized forces of the m motor
        torques, so ``B0 = [0; W^-1 S]``.  The joint selection when the model's motors act on its
        own coordinates (relative angles, numeric chains)."""
        return actuation_matrix(model) @ self.selection(model.n)


def actuation_matrix(model: ArmDynamics) -> np.ndarray:
    """The model's n x n map from motor torques to generalized forces (the identity by default)."""
    import numpy as np

    S = model.actuation
    return np.eye(model.n) if S is None else np.array(S.tolist(), dtype=float)


def motor_torques(model: ArmDynamics, X: np.ndarray) -> np.ndarray:
    """The motor torques ``S^-1 X`` that balance generalized forces ``X`` (``X`` itself for the identity)."""
    import numpy as np

    S = model.actuation
    return np.asarray(X, dtype=float) if S is None else np.linalg.solve(actuation_matrix(model), X)


ALL: Final = "all"  # every joint has a motor
Motors = tuple[int, ...] | Literal["all"]  # 0-based joints, or all of them (a request's choice)
MOTORS_GRAMMAR = "comma-separated joints (1-based), all, none"


def parse_motors(text: str | Sequence[int]) -> Motors:
    """The motors ``text`` names (``1,3``, ``all``, ``none``), 0-based and sorted; a sequence is taken as 0-based
    joints.  Read once, at the door; :func:`check_motors` checks them against an arm."""
    if not isinstance(text, str):
        joints = list(text)
        if any(not isinstance(j, int) or isinstance(j, bool) or j < 0 for j in joints):
            raise InputError("actuated", f"{joints!r} is not a list of joints", "0-based joint indices")
        if len(set(joints)) != len(joints):
            raise InputError("actuated", "a joint is listed twice", "distinct joints")
        return tuple(sorted(joints))
    t = text.strip()
    if t == "all":
        return ALL
    if t == "":  # an empty --actuated '' is a typo, not the default: say what is meant
        raise InputError("actuated", "no joints given", MOTORS_GRAMMAR)
    if t == "none":
        return ()
    out: list[int] = []
    for part in t.split(","):
        part = part.strip()
        if not part.isdigit() or int(part) < 1:
            raise InputError("actuated", f"{part!r} is not a joint number", MOTORS_GRAMMAR)
        j = int(part)
        if j - 1 in out:
            raise InputError("actuated", f"joint {j} listed twice", "distinct joints, " + MOTORS_GRAMMAR)
        out.append(j - 1)
    return tuple(sorted(out))


def check_motors(motors: Motors, n: int) -> list[int]:
    """The motors of an n-joint arm (0-based), each a joint it has."""
    if isinstance(motors, str):  # ALL
        return list(range(n))
    for j in motors:
        if not 0 <= j < n:
            raise InputError("actuated", f"joint {j + 1} does not exist", f"1..{n}")
    return list(motors)


def parse_actuated(text: str | None, n: int) -> list[int]:
    """The motors ``text`` names on an n-joint arm (``None``: all)."""
    return check_motors(ALL if text is None else parse_motors(text), n)


_OUTPUT = re.compile(r"(d?q)([1-9][0-9]*)|ee")
OUTPUTS_GRAMMAR = "qI (joint positions), dqI (joint velocities), ee (the end effector), comma-separated"


def parse_outputs(text: str | Sequence[str]) -> tuple[str, ...]:
    """The outputs ``text`` names (``q1,dq2,ee`` or a sequence of names), read once, at the door;
    :func:`check_outputs` checks them against an arm.  Empty text is refused (it is a typo, not "none")."""
    names = text.split(",") if isinstance(text, str) else list(text)
    if isinstance(text, str) and not text.strip():
        raise InputError("sensed", "no outputs given", OUTPUTS_GRAMMAR)
    out: list[str] = []
    for part in names:
        s = part.strip() if isinstance(part, str) else part
        if not isinstance(s, str) or not _OUTPUT.fullmatch(s):
            raise InputError("sensed", f"{s!r} is not an output", OUTPUTS_GRAMMAR)
        if s in out:
            raise InputError("sensed", f"{s!r} listed twice", OUTPUTS_GRAMMAR)
        out.append(s)
    return tuple(out)


def check_outputs(outputs: Sequence[str], n: int, no_ee: str | None = None) -> list[str]:
    """The outputs of an n-joint arm, each one it has; ``no_ee`` says why ``ee`` is refused (``None``: allowed)."""
    allowed = f"q1..q{n}, dq1..dq{n}, ee (comma-separated)"
    valid = set(sensed_outputs(n))
    for s in outputs:
        if s == "ee" and no_ee is not None:
            raise InputError("sensed", no_ee, f"q1..q{n}, dq1..dq{n}")
        if s not in valid:
            raise InputError("sensed", f"{s!r} is not an output of this {n}-joint arm", allowed)
    return list(outputs)


def sensed_outputs(n: int, ee: bool = True) -> list[str]:
    """Every output of an n-joint arm in its canonical order: ``q1..qn, dq1..dqn`` and ``ee`` if it has one."""
    return [f"q{i + 1}" for i in range(n)] + [f"dq{i + 1}" for i in range(n)] + (["ee"] if ee else [])


def ee_unavailable(model) -> str | None:
    """Why ``model`` cannot measure ``ee`` (it has no end-effector kinematics), or ``None`` when it can."""
    if model.ee is not None:
        return None
    return f"'ee' needs end-effector kinematics, which the {model.kind} model {model.name!r} does not have"


def parse_sensed(text: str | Sequence[str] | None, n: int, no_ee: str | None = None) -> list[str]:
    """The outputs of ``sensed`` (``q1,dq2,ee`` or a list of names) of an n-joint arm; ``None`` or
    empty text: every joint position.  ``no_ee`` says why ``ee`` is refused (``None``: it is allowed)."""
    if text is None or isinstance(text, str) and text.strip() == "":
        return [f"q{i + 1}" for i in range(n)]
    return check_outputs(parse_outputs(text), n, no_ee)
