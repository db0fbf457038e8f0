"""The techniques in the paper's order (linearization, linear, modified linear), the reference last.

Every list of techniques (the analysis, sweeps, reports, the command line and the TUI) reads
:data:`REGISTRY`; each entry pairs a :class:`~armrank.core.linear.info.TechniqueInfo` with its
function ``technique(model, point, io, *, options=DEFAULT) -> TechniqueResult`` (``options``: what the rank
tests compute, :class:`~armrank.core.linear.options.RankOptions`; sweeps and the input-precision probe pass theirs).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from armrank.core.linear.info import IN_ORDER, LINEAR, LINEARIZATION, MODIFIED_LINEAR, REFERENCE, REFERENCE_ID, TechniqueInfo
from armrank.core.linear.linear import linear
from armrank.core.linear.linearization import linearization
from armrank.core.linear.modified_linear import modified_linear
from armrank.core.linear.options import DEFAULT, RankOptions
from armrank.core.linear.reference import reference
from armrank.core.linear.result import TechniqueResult
from armrank.core.model.io import IO
from armrank.core.model.protocol import ArmDynamics
from armrank.core.operating.point import OperatingPoint


class TechniqueFn(Protocol):
    def __call__(self, model: ArmDynamics, point: OperatingPoint, io: IO, *, options: RankOptions = DEFAULT) -> TechniqueResult: ...


@dataclass(frozen=True)
class Technique:
    info: TechniqueInfo
    run: TechniqueFn

    @property
    def id(self) -> str:
        return self.info.id


REGISTRY: tuple[Technique, ...] = (
    Technique(LINEARIZATION, linearization),
    Technique(LINEAR, linear),
    Technique(MODIFIED_LINEAR, modified_linear),
    Technique(REFERENCE, reference),
)
IDS: tuple[str, ...] = tuple(t.id for t in REGISTRY)  # the paper's order, the reference last
assert tuple(t.info for t in REGISTRY) == IN_ORDER, "the registry lists the techniques of info.IN_ORDER, in that order"
COMPARED: tuple[str, ...] = tuple(t.id for t in REGISTRY if not t.info.reference)  # against the reference
INFO: dict[str, TechniqueInfo] = {t.id: t.info for t in REGISTRY}

__all__ = ["COMPARED", "IDS", "INFO", "REFERENCE_ID", "REGISTRY", "Technique", "TechniqueFn"]
