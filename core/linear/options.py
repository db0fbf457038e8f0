"""What a rank test computes besides its float64 verdict: passed down explicitly, never set from a distance.

Every technique (``technique(model, point, io, *, options=DEFAULT)``, the registry's one signature) hands its
:class:`RankOptions` to the rank tests of eqs. (6)-(7) (:func:`~armrank.core.linear.rank.rank_tests`).  A sweep is
a map of float64 verdicts and margins and passes :data:`SWEEP`; the input-precision probe
(:mod:`~armrank.core.linear.inputs`) re-runs a technique at perturbed inputs with :data:`PROBE`.  Kept apart from
:mod:`~armrank.core.linear.precise` so that a sweep of a numeric chain never imports mpmath or sympy.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class RankOptions:
    """``float64_only``: no rank test is re-decided in extended precision (mpmath) where float64 is unsure (the
    verdict is then ``undecided``); ``distance``: each rank test brackets the distance to uncontrollability
    (unobservability), ``tau = min_s sigma_min([A0 - sI, B0])`` (module :mod:`~armrank.core.linear.distance`);
    ``rank_tests`` false: the technique gives ``A0, B0, D0`` only, without rank tests (its ``controllability``
    and ``observability`` are None): the input-precision probe reads nothing else."""

    float64_only: bool = False
    distance: bool = True
    rank_tests: bool = True


DEFAULT = RankOptions()  # an analysis: extended precision where float64 is unsure, every distance bracketed
SWEEP = RankOptions(float64_only=True, distance=False)  # a sweep's points: float64 verdicts and margins only
# the input-precision probe's perturbed technique runs: only their A0, B0, D0 are read (a 30-link chain's probe
# ran 2 x 150 inputs x 2 rank tests of 60 states per technique: minutes, for matrices it then threw away)
PROBE = RankOptions(float64_only=True, distance=False, rank_tests=False)

__all__ = ["DEFAULT", "PROBE", "SWEEP", "RankOptions"]
