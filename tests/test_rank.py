"""Robust rank tests: staircase (SLICOT AB01ND), PBH, and the Kalman SVD they replace as the verdict."""

import numpy as np
import pytest
from conftest import hao_model

from armrank.core.analysis.analyze import analyze
from armrank.core.linear import rank
from armrank.core.model.io import IO
from armrank.core.operating.point import operating_point


def test_staircase_and_pbh_find_the_uncontrollable_mode():
    A = np.diag([1.0, 2.0, 3.0])
    B = np.array([[1.0], [1.0], [0.0]])
    st = rank.staircase(A, B)
    assert st.dim == 2 and st.blocks == [1, 1]
    np.testing.assert_allclose(st.uncontrollable_modes, [[3.0, 0.0]], atol=1e-12)
    pb = rank.pbh(A, B)
    assert not pb.full
    assert len(pb.modes) == 1
    np.testing.assert_allclose(pb.modes[0].eigenvalue, [3.0, 0.0], atol=1e-12)


def test_pbh_merges_a_defective_eigenvalue():
    # double integrator pair, only one input: A nilpotent (Jordan blocks), uncontrollable at 0
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [np.zeros((2, 2)), np.zeros((2, 2))]])
    B = np.array([[0.0], [0.0], [2.0], [-1.0]])
    assert rank.distinct_eigenvalues(A) == [0j]
    pb = rank.pbh(A, B)
    assert not pb.full and pb.modes[0].deficiency == 1
    c, o = rank.rank_tests(A, B, np.array([[1.0, 0, 0, 0]]))
    assert (c.rank, c.full, c.method) == (2, False, "staircase")
    assert c.details.staircase.dim == 2
    assert (o.rank, o.full) == (2, False)
    assert o.details.staircase.dim == 2 and not o.details.pbh.full
    assert o.matrix.shape == (4, 4)


def test_no_inputs_and_no_outputs():
    A = np.array([[0.0, 1.0], [-1.0, 0.0]])
    c, o = rank.rank_tests(A, np.zeros((2, 0)), np.zeros((0, 2)))
    assert (c.rank, c.full, o.rank, o.full) == (0, False, 0, False)
    assert c.details.pbh.full is False


def chain(n):
    m = hao_model(n, g=-9.81)  # eq. (9) with g < 0: the origin is the hanging-down equilibrium
    io = IO.default(n)
    return analyze(m, operating_point(m, np.zeros(n), io), io)


@pytest.mark.parametrize("n", [2, 4, 8, 12, pytest.param(20, marks=pytest.mark.slow)])
def test_fully_actuated_hanging_chain_is_controllable_by_every_technique(n):
    a = chain(n)
    ref = a.techniques["reference"]
    # the truth, by hand: B0 = [0; W^-1] and A0 B0 = [W^-1; 0], so [B0 A0B0] alone has rank 2n
    B, A = ref.B0, ref.A0
    sv2 = np.linalg.svd(np.hstack([B, A @ B]), compute_uv=False)
    assert sv2.min() > 1e-8 * sv2.max()  # cond(W) ~ 2e3 at n = 20: far from singular, far above roundoff
    for tid in ("linearization", "linear", "modified_linear", "reference"):
        r = a.techniques[tid]
        assert r.verdict == "controllable, observable", tid
        c = r.controllability
        assert (c.rank, c.required, c.method) == (2 * n, 2 * n, "staircase")
        assert c.details.decided_by == "staircase" and c.details.pbh.full
        assert c.details.staircase.blocks == [n, n]


def test_plain_kalman_rank_is_wrong_for_long_chains():
    """numpy.linalg.matrix_rank on ctrb/obsv (default tolerance) calls the 8- and 12-link chains uncontrollable."""
    import control

    wrong = {}
    for n in (2, 4, 8, 12):
        ref = chain(n).techniques["reference"]
        kc = np.linalg.matrix_rank(control.ctrb(ref.A0, ref.B0))
        ko = np.linalg.matrix_rank(control.obsv(ref.A0, ref.D0))
        assert ref.controllability.details.kalman_svd.rank == kc
        assert ref.observability.details.kalman_svd.rank == ko
        if kc < 2 * n or ko < 2 * n:
            wrong[n] = (kc, ko)
            assert any("Kalman matrix rank with numpy's default tolerance is" in w for w in ref.controllability.warnings)
        assert ref.controllability.full and ref.observability.full
    assert set(wrong) == {8, 12}
    assert wrong[8][0] < 16 and wrong[12][0] < 24


def test_paper_scara_verdict_names_its_method(paper):
    for tid in ("linearization", "modified_linear", "reference"):
        c = paper["scara"].techniques[tid].controllability
        assert c.method == "staircase" and c.details.kalman_svd.rank == 6 and c.details.pbh.full


def test_kalman_matrices_equal_python_control():
    """armrank.core.linear.rank builds C0, O0 with numpy (no python-control import); same blocks as control.ctrb/obsv."""
    import control

    from armrank.core.linear.rank import controllability_matrix, observability_matrix

    rng = np.random.default_rng(3)
    for n, m, p in ((1, 1, 1), (4, 2, 3), (7, 1, 2)):
        A, B, C = rng.normal(size=(n, n)), rng.normal(size=(n, m)), rng.normal(size=(p, n))
        np.testing.assert_allclose(controllability_matrix(A, B), control.ctrb(A, B), rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(observability_matrix(A, C), control.obsv(A, C), rtol=1e-13, atol=1e-13)
