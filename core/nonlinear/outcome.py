"""A nonlinear test that could not be computed, and why (the JSON ``{"computed": false, "reason"}``)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal


@dataclass(frozen=True)
class NotComputed:
    """The test did not run (no end effector, a failure inside it); the linear verdicts stand alone."""

    reason: str
    computed: Literal[False] = False

