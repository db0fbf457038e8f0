"""Certify where unsure, not by default (issue 25, core/linear/clear.py): a full verdict whose decisive number is
above the input-precision rule's threshold is neither re-decided at 50 digits because the Kalman matrix alone
lost rank, nor has its distance bracket closed by Gu's test at 12 states; what the JSON says stays what ran."""

import numpy as np

from armrank.core.arms.targets import load_model
from armrank.core.linear import clear, distance, rank
from armrank.core.linear.reference import reference
from armrank.core.model.io import IO
from armrank.core.operating.point import operating_point


def _chain6(engine: str = "numeric"):
    m = load_model("planar-chain", 6, engine=engine)
    io = IO.default(6)
    return reference(m, operating_point(m, np.zeros(6), io), io)


def test_a_hanging_chain_is_decided_at_float64():
    """The symbolic chain, which 50 digits could re-decide: they would confirm, so they do not run."""
    r = _chain6("symbolic")
    c = r.controllability
    assert c.full and c.rank == 12
    kal = c.details.kalman_svd
    assert kal is not None and kal.rank < 12  # the power matrix is numerically deficient ...
    assert c.details.decision == "float64 staircase" and c.details.extended is None  # ... and that alone is no doubt
    assert any("Kalman matrix rank" in w and "the verdict follows the staircase" in w for w in c.warnings)
    A, B, _ = r.system()
    assert clear.is_clear(rank.decisive(c), float(np.linalg.norm(np.hstack([A, B]), 2)))


def test_without_extended_precision_the_verdict_stays_undecided():
    """A numeric chain has no 50-digit evaluation: the Kalman rank's disagreement leaves the verdict undecided,
    as before (the clear rule changes no verdict), and Gu's test runs for it."""
    c = _chain6().controllability
    assert c.full and c.details.decision == "undecided" and c.details.extended is not None
    assert c.details.extended.why == ["the Kalman rank disagrees"]


def test_the_bracket_of_a_clear_verdict_says_gu_did_not_run():
    for t in _chain6("symbolic").tests():
        d = t.details.distance
        assert d is not None and d.tests == 0  # Gu's test never ran
        assert d.certified or ("the verdict is clear" in d.reason and "did not run" in d.reason)
        assert d.lower is None or d.lower <= d.upper


def test_unsure_verdicts_still_run_gu():
    """The same pair without ``clear_above`` (an unsure verdict, or a direct call) runs Gu's test as before."""
    A0, _, D0 = _chain6().system()
    A, B = A0.T, D0.T  # observability's dual pair: the short branch and bound does not close its bracket
    full = distance.distance(A, B)
    quick = distance.distance(A, B, clear_above=clear.threshold(float(np.linalg.norm(np.hstack([A, B]), 2))))
    assert full.tests > 0 and quick.tests == 0
    assert not quick.certified and "did not run" in quick.reason
    assert (quick.lower or 0.0) <= full.upper * (1 + 1e-9) and (full.lower or 0.0) <= quick.upper * (1 + 1e-9)


def test_a_cheap_gu_test_runs_anyway():
    """Up to GU_CHEAP (4 states: order 32) Gu's test costs milliseconds: the bracket is certified as before."""
    A = np.array([[0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0], [-20.0, 5.0, -0.1, 0.0], [10.0, -30.0, 0.0, -0.1]])
    B = np.array([[0.0], [0.0], [1.0], [0.3]])
    at = clear.threshold(float(np.linalg.norm(np.hstack([A, B]), 2)))
    assert distance.distance(A, B, clear_above=at) == distance.distance(A, B)
