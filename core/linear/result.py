"""Result records shared by all techniques: a technique's ``TechniqueResult`` and its two ``RankTest``s."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from armrank.core.linear.details import RankDetails, TechniqueExtras


@dataclass
class RankTest:
    """The rank test of a controllability (eq. 6) or observability (eq. 7) matrix.

    ``rank`` and ``full`` are the verdict; ``method`` names the test that decided it.  The
    singular values and the tolerance are always reported so that a reader can judge the gap.
    """

    kind: str  # "controllability" | "observability"
    matrix: np.ndarray
    rank: int
    required: int
    full: bool
    singular_values: np.ndarray
    tolerance: float
    method: str
    gap: float | None  # sigma_r / sigma_{r+1}; None when r is 0 or the full dimension
    details: RankDetails = field(default_factory=RankDetails)
    warnings: list[str] = field(default_factory=list)

    @property
    def decided(self) -> bool:
        """False when neither float64 nor extended precision could decide the rank (``decision: undecided``):
        ``rank`` and ``full`` are then float64's guess, and every view shows the verdict as undecided."""
        return self.details.decision != "undecided"

    @property
    def verdict(self) -> bool | None:
        """``full`` when decided, ``None`` when undecided."""
        return self.full if self.decided else None

    @property
    def word(self) -> str:
        """``controllable`` / ``uncontrollable`` / ``controllability undecided`` (and the same for observability)."""
        if not self.decided:
            return f"{self.kind} undecided"
        yes = "controllable" if self.kind == "controllability" else "observable"
        return yes if self.full else "un" + yes


@dataclass
class Step:
    """One step of a technique, tied to the paper's equation number, for reports: ``text`` in plain words and
    ASCII (the JSON, the terminal), ``latex`` the same step with its mathematics between ``$...$`` (the
    typeset reports)."""

    equation: str
    text: str
    latex: str | None = None


def rank_step(equations: str) -> Step:
    """The last step of every paper technique: the ranks of ``C0`` and ``O0`` (eqs. 6-7) against ``2n``."""
    return Step(equations, "rank of C0 and O0 against 2n", "rank of $C_0$ and $O_0$ against $2n$")


@dataclass
class TechniqueResult:
    id: str
    title: str
    equations: str
    applicable: bool
    reason: str
    A0: np.ndarray | None = None
    B0: np.ndarray | None = None
    D0: np.ndarray | None = None
    controllability: RankTest | None = None
    observability: RankTest | None = None
    warnings: list[str] = field(default_factory=list)
    steps: list[Step] = field(default_factory=list)
    extras: TechniqueExtras = field(default_factory=TechniqueExtras)

    def tests(self) -> tuple[RankTest, RankTest]:
        """The controllability (eq. 6) and observability (eq. 7) tests of an applicable result."""
        if self.controllability is None or self.observability is None:
            raise ValueError(f"{self.id} is not applicable ({self.reason}): it has no rank tests")
        return self.controllability, self.observability

    def system(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(A0, B0, D0)`` of an applicable result."""
        if self.A0 is None or self.B0 is None or self.D0 is None:
            raise ValueError(f"{self.id} is not applicable ({self.reason}): it has no A0, B0, D0")
        return self.A0, self.B0, self.D0

    @property
    def verdict(self) -> str:
        if not self.applicable:
            return "not applicable"
        ctr, obs = self.tests()
        return f"{ctr.word}, {obs.word}"
