"""An analysis as a python-control ``StateSpace``: ``x' = A0 x + B0 u``, ``y = D0 x`` with named signals.

python-control is an optional extra (``pip install 'armrank[control]'``) and is imported only here, when a
state space is asked for: ``import armrank`` and every analysis stay free of it.
"""

from __future__ import annotations

from typing import Any

from armrank.core.errors import InputError
from armrank.core.linear.registry import IDS
from armrank.core.linear.result import TechniqueResult
from armrank.core.model.io import IO

INSTALL = "pip install 'armrank[control]'"


def signal_names(io: IO, n: int, ee_dim: int) -> tuple[list[str], list[str], list[str]]:
    """The names of the states (``q1..qn, dq1..dqn``), the inputs (``u<j>`` of each actuated joint ``j``, 1-based)
    and the outputs (the sensed names; ``ee`` stands for ``ee1..ee<d>``, one per row of ``J(q0)``)."""
    states = [f"q{i + 1}" for i in range(n)] + [f"dq{i + 1}" for i in range(n)]
    inputs = [f"u{j + 1}" for j in io.actuated]
    outputs: list[str] = []
    for s in io.sensed:
        outputs.extend([f"ee{k + 1}" for k in range(ee_dim)] if s == "ee" else [s])
    return states, inputs, outputs


def to_statespace(techniques: dict[str, TechniqueResult], io: IO, n: int, ee_dim: int, technique: str = "reference") -> Any:
    """``control.StateSpace(A0, B0, D0, 0)`` of ``technique``'s linearization, its signals named (:func:`signal_names`).

    Raises :class:`InputError` (field ``technique``) for an unknown or not applicable technique and ImportError,
    saying what to install, without python-control."""
    if technique not in techniques:
        raise InputError("technique", f"{technique!r} is not a technique of this analysis", ", ".join(t for t in IDS if t in techniques))
    r = techniques[technique]
    if not r.applicable or r.A0 is None or r.B0 is None or r.D0 is None:
        raise InputError("technique", f"{technique!r} is not applicable here ({r.reason}): it has no A0, B0, D0",
                         ", ".join(t for t in IDS if t in techniques and techniques[t].applicable))
    try:
        import control
    except ImportError as e:
        raise ImportError(f"to_statespace needs python-control: {INSTALL}") from e
    import numpy as np

    states, inputs, outputs = signal_names(io, n, ee_dim)
    A0, B0, D0 = r.A0, r.B0, r.D0
    if D0.shape[0] != len(outputs):  # the rows of D0 are the sensed outputs in order: a mismatch is a bug, not input
        raise RuntimeError(f"D0 has {D0.shape[0]} rows for the outputs {outputs}")
    return control.StateSpace(A0, B0, D0, np.zeros((D0.shape[0], B0.shape[1])), states=states, inputs=inputs,
                              outputs=outputs, name=technique)
