"""Typed contracts: mypy on core, and both model kinds through every technique via the protocol."""

from __future__ import annotations

import importlib.util
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from armrank.core.arms.targets import resolve
from armrank.core.linear.info import IDS, IN_ORDER
from armrank.core.linear.registry import REGISTRY
from armrank.core.model.io import IO
from armrank.core.model.protocol import ArmDynamics
from armrank.core.operating.point import operating_point

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.skipif(importlib.util.find_spec("mypy") is None, reason="mypy is not installed (pip install -e '.[test]')")
@pytest.mark.skipif(not (ROOT / "pyproject.toml").exists() or not (ROOT / "core").is_dir(), reason="needs the source tree")
@pytest.mark.slow  # 30 s; make lint runs the same mypy
def test_mypy_on_core_is_clean():
    """``[tool.mypy]`` checks the packages by their installed names, from the tree (armrank/core -> core/)."""
    r = subprocess.run([sys.executable, "-m", "mypy", "--no-incremental"], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    checked = re.search(r"no issues found in (\d+) source files", r.stdout)
    assert checked and int(checked.group(1)) >= 30, r.stdout  # the whole of core, not an empty selection


def test_registry_is_the_papers_order_with_the_reference_last():
    assert IDS == ("linearization", "linear", "modified_linear", "reference")
    assert [t.info for t in REGISTRY] == list(IN_ORDER)
    assert [i.reference for i in IN_ORDER] == [False, False, False, True]
    assert [i.equations for i in IN_ORDER[:3]] == ["eqs. (4)-(7)", "eqs. (8)-(17)", "eqs. (18)-(28)"]


def _models() -> tuple[ArmDynamics, ArmDynamics]:
    sym: ArmDynamics = resolve("planar-chain", 3, engine="symbolic")[0]
    num: ArmDynamics = resolve("planar-chain", 3, engine="numeric")[0]
    return sym, num


def _fd_reference(m: ArmDynamics, q0: np.ndarray, u0: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """``A0`` of ``z' = [z2; accel(z1, z2, u0)]`` by central differences (independent of ``eval``)."""
    n = m.n
    cols = []
    for k in range(2 * n):
        e = np.zeros(2 * n)
        e[k] = h
        zp, zm = np.concatenate([q0, np.zeros(n)]) + e, np.concatenate([q0, np.zeros(n)]) - e
        fp = np.concatenate([zp[n:], m.accel(zp[:n], zp[n:], u0)])
        fm = np.concatenate([zm[n:], m.accel(zm[:n], zm[n:], u0)])
        cols.append((fp - fm) / (2 * h))
    return np.array(cols).T


def test_symbolic_and_numeric_models_pass_every_technique_through_the_protocol():
    sym, num = _models()
    assert (sym.symbolic, num.symbolic) == (True, False)
    assert (sym.engine, num.engine) == ("symbolic", "numeric")
    assert sym.n == num.n == 3 and sym.ee_dim == num.ee_dim == 2
    io = IO([0, 2], ["q2", "dq3", "ee"])  # joint 2 passive, the tip among the outputs
    q = np.array([0.4, -0.7, 1.1])  # not an equilibrium: the dW terms of the techniques are used
    results = {}
    for m in (sym, num):
        pt = operating_point(m, q, io, "probe")
        assert not pt.equilibrium
        results[m.engine] = {t.id: t.run(m, pt, io) for t in REGISTRY}
        ref = results[m.engine]["reference"]
        np.testing.assert_allclose(ref.A0, _fd_reference(m, q, pt.u), atol=1e-6)
    for tid in IDS:
        a, b = results["symbolic"][tid], results["numeric"][tid]
        assert (a.id, a.title, a.applicable) == (b.id, b.title, b.applicable) == (tid, a.title, True)
        for x, y in zip(a.system(), b.system(), strict=True):
            np.testing.assert_allclose(x, y, rtol=1e-9, atol=1e-9)
        assert [(t.rank, t.full) for t in a.tests()] == [(t.rank, t.full) for t in b.tests()]
    # the end-effector rows of D0 are [J(q) 0]: J from each model's own kinematics agrees
    np.testing.assert_allclose(sym.ee_jacobian(q), num.ee_jacobian(q), atol=1e-12)
    np.testing.assert_allclose(sym.ee_position(q), num.ee_position(q), atol=1e-12)
    dq = np.array([0.3, -0.2, 0.5])
    np.testing.assert_allclose(sym.mass_matrix(q), num.mass_matrix(q), atol=1e-12)
    np.testing.assert_allclose(sym.bias(q, dq), num.bias(q, dq), atol=1e-10)


def test_protocol_attributes_replace_the_duck_tests():
    sym, num = _models()
    for m in (sym, num):
        vals = m.param_values()
        assert list(vals) == sorted(vals) and vals
        assert m.with_params({next(iter(vals)): 1.5}).param_values()[next(iter(vals))] == 1.5
        ev = m.eval(np.zeros(3))
        np.testing.assert_allclose(ev.dW_diag, np.stack([ev.dW[i, i, :] for i in range(3)]))
    assert sym.ee_outputs()[0].startswith("l1*") and num.ee_outputs() == ["tip x (numeric forward kinematics)",
                                                                          "tip z (numeric forward kinematics)"]
