"""A sweep's margins written to the digits their method determines (core/sweep/roundoff.py).

The vectorized rounding against the analysis JSON's scalar one (one definition, reports/precision.py imports it), a
margin at a rank-lost point written as 0 whichever path computed it (batched or pointwise), and a grid file's margins
as the analysis JSON writes the same fields.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from armrank.core.analysis.request import Request
from armrank.core.sweep.evaluate import evaluate_chunk
from armrank.core.sweep.grid import SweepOptions, parse_over
from armrank.core.sweep.models import model_for
from armrank.core.sweep.roundoff import pbh_error, quantum, to_quanta, to_quantum
from armrank.core.sweep.run import run_sweep
from armrank.reports import precision
from armrank.reports.sweep import sweep_json


def test_precision_uses_the_one_definition():
    assert precision.to_quantum is to_quantum and precision.quantum is quantum


def test_vectorized_rounding_equals_the_scalar_one():
    rng = np.random.default_rng(25)
    x = np.concatenate([10.0 ** rng.uniform(-18, 3, 4000), [0.0, 4.4e-16, 2.9e-16, 8.2e-17, 1.3e-15, 1.0, 1e-3, 1e-14,
                                                           5e-15, 1.5e-14, 2.5e-14, 0.123456789012345, np.nan, np.inf]])
    u = np.concatenate([10.0 ** rng.uniform(-16, -12, 4000), [1e-15] * 14])
    # ties and powers of ten: x a half-multiple of its quantum, u at a decade's edge
    q = np.array([quantum(v) for v in u[:200]])
    x[:200] = (np.round(x[:200] / q) + 0.5) * q
    u[200:300] = 0.5 * 10.0 ** np.round(np.log10(u[200:300]))
    got = to_quanta(x, u)
    want = np.array([to_quantum(float(a), float(b)) for a, b in zip(x, u, strict=True)])
    assert np.array_equal(got, want, equal_nan=True)
    assert np.array_equal(np.signbit(got), np.signbit(want))
    assert to_quanta(np.array([3e-16, 0.2]), 0.0).tolist() == [3e-16, 0.2]  # no error bound: kept
    assert to_quanta(np.array([4.4e-16, 2.9e-16, 0.5]), 1e-15).tolist() == [0.0, 0.0, 0.5]  # round-off is 0


def test_pbh_error_bounds_the_pbh_tolerance_at_every_eigenvalue():
    rng = np.random.default_rng(3)
    for _ in range(50):
        A, B = rng.normal(size=(4, 4)) * 10.0 ** rng.uniform(-2, 3), rng.normal(size=(4, 1))
        u = float(pbh_error(A, B, False))
        for s in np.linalg.eigvals(A):
            P = np.concatenate([s * np.eye(4) - A, B.astype(complex)], axis=1)
            assert 5 * 2.220446049250313e-16 * np.linalg.svd(P, compute_uv=False).max() <= u


def _both(recipe: Request, overs: list[str], opts: SweepOptions):
    m = model_for(recipe)
    axes = [parse_over(o, m) for o in overs]
    idx = list(range(math.prod(len(a.values) for a in axes)))
    return evaluate_chunk(recipe, axes, opts, idx, batched=False), evaluate_chunk(recipe, axes, opts, idx, batched=True)


def test_a_rank_lost_margin_is_written_as_zero_on_either_path():
    """The Pendubot's family of equilibria: the controllability rank is lost where a link is horizontal; there the PBH
    margin is round-off (its printed digits moved between kernels and paths before this rule) and both paths write 0;
    the Kalman ``sigma_min`` there, the same multiple of its quantum on both."""
    pointwise, batched = _both(Request.parse("pendubot", actuated="1"), ["q1=-pi:pi:13"],
                               SweepOptions(techniques=("reference", "linear"), staircase="unclear"))
    lost = 0
    for (f1, p), (f2, b) in zip(pointwise, batched, strict=True):
        assert f1 == f2
        for tid, t in (p.techniques or {}).items():
            tb = b.techniques[tid]
            for name in ("controllability", "observability"):
                mp, mb = getattr(t, name), getattr(tb, name)
                if mp is None or not t.applicable:
                    continue
                assert mp.full == mb.full and mp.rank == mb.rank
                if not mp.full:
                    lost += 1
                    assert mp.pbh == mb.pbh == 0.0, (tid, name, mp.pbh, mb.pbh)
                    assert mp.sigma_min == mb.sigma_min
    assert lost >= 4  # the grid does lose the rank


def test_grid_file_margins_at_lost_rank_are_zero():
    """The horizontal 2R with its end effector sensed loses observability on its singular lines (q2 = 0, pi); the
    written margin there is 0, and a full-rank point keeps its digits."""
    res = run_sweep(Request("planar-chain", n=2, sets={"g": "0"}, sensed="ee"), ["q1=-pi:pi:5", "q2=0,0.7,pi"],
                    SweepOptions(staircase="unclear"))
    doc = json.loads(sweep_json(res))
    seen_lost = seen_full = False
    for p in doc["points"]:
        t = p["techniques"]["reference"]
        if not t["obsv_full"]:
            seen_lost = True
            assert t["obsv_pbh"] == 0.0
        else:
            seen_full = True
            assert t["obsv_pbh"] > 0.0
        assert t["ctrb_full"] and t["ctrb_pbh"] > 0.1  # fully actuated: far from losing the rank, kept
    assert seen_lost and seen_full


# --- the PBH shortcuts (core/sweep/batch.py, _pbh_symmetric) against the general path ------------------------------

SHORTCUT_GRIDS = {
    "2R at rest, no friction (A22 = 0: the shortcuts)": (Request("planar-chain", n=2), ["q1=-pi:pi:25", "q2=-pi:pi:25"]),
    "2R with friction (A22 != 0: no shortcut)": (Request("planar-chain", n=2, sets={"links.1.friction": "0.3", "links.2.friction": "0.1"}),
                                                 ["q1=-pi:pi:9", "q2=-pi:pi:9"]),
    "acrobot moving (defective zeros: handed back)": (Request("acrobot"), ["q1=-pi:pi:9", "q2=-pi:pi:9"]),
}


@pytest.mark.parametrize("case", list(SHORTCUT_GRIDS))
def test_the_shortcuts_write_the_bytes_of_the_general_path(case, monkeypatch):
    from armrank.core.sweep import batch
    from armrank.reports.sweep import sweep_npz

    recipe, overs = SHORTCUT_GRIDS[case]
    opts = SweepOptions(staircase="unclear", hold="any")
    monkeypatch.setattr(batch, "SHORTCUTS", False)
    ref = run_sweep(recipe, overs, opts)
    monkeypatch.setattr(batch, "SHORTCUTS", True)
    seen = []
    symmetric = batch._pbh_symmetric
    monkeypatch.setattr(batch, "_pbh_symmetric", lambda A, B: seen.append(len(A)) or symmetric(A, B))
    fast = run_sweep(recipe, overs, opts)
    assert bool(seen) == ("no shortcut" not in case)  # the shortcuts ran where A22 = 0, and only there
    assert sweep_json(fast) == sweep_json(ref) and sweep_npz(fast) == sweep_npz(ref)
    assert ref.points.columns() and fast.points.columns()  # the batched path made them (where the shortcuts live)


def test_the_shortcuts_apply_only_with_zero_diagonal_blocks():
    from armrank.core.sweep import batch

    rng = np.random.default_rng(7)
    A21 = rng.normal(size=(40, 2, 2)) * 10
    A = np.zeros((40, 4, 4))
    A[:, :2, 2:], A[:, 2:, :2] = np.eye(2), A21
    B = np.zeros((40, 4, 1))
    B[:, 2:, 0] = rng.normal(size=(40, 2))
    general, fast = batch.pbh_margins(A, B, shortcuts=False), batch.pbh_margins(A, B, shortcuts=True)
    assert not np.array_equal(general, fast)  # the shortcuts ran: last bits differ
    np.testing.assert_allclose(fast, general, rtol=1e-11, atol=1e-13)
    A[:, 2:, 2:] = -0.1 * np.eye(2)  # friction: A22 != 0, the general path at every point, bit for bit
    assert np.array_equal(batch.pbh_margins(A, B, shortcuts=True), batch.pbh_margins(A, B, shortcuts=False))
    A[:, 2:, 2:] = 0.0
    B[:, 0, 0] = 1.0  # B with both block rows: T B != +-B, no shortcut
    assert np.array_equal(batch.pbh_margins(A, B, shortcuts=True), batch.pbh_margins(A, B, shortcuts=False))
