"""Equilibria (Lee 2005 eqs. 38-41), `armrank equilibria`, `--at equilibrium:K`, and Lee's cases."""

import json

import numpy as np
import pytest
from conftest import run_cli

from armrank.core.analysis.pipeline import build_analysis
from armrank.core.arms.targets import resolve
from armrank.core.model.io import IO
from armrank.core.operating.equilibria import find_equilibria


def eqs(target, n=None, actuated=None, sets=None):
    m, act, _ = resolve(target, n, sets)
    act = actuated if actuated is not None else (act if act is not None else list(range(m.n)))
    return m, find_equilibria(m, IO(act, []))


def test_lee_eight_equilibria():
    m, e = eqs("lee-3link")
    assert e.count == 8 and e.isolated and len(e.points) == 8
    qs = np.array([p.q for p in e.points])
    assert np.allclose(np.abs(qs), np.pi / 2)  # cos(theta_i) = 0, eq. (41)
    assert len({tuple(np.sign(q)) for q in qs}) == 8
    for p in e.points:
        assert np.abs(m.eval(p.q).X).max() < 1e-12
    assert e.points[0].label == "down-down-down" and np.allclose(e.points[0].q, -np.pi / 2)
    assert e.points[7].label == "up-up-up"
    assert "every configuration q can be held" in e.message


def test_relative_chain_and_hao_equilibria_are_links_straight_up_or_down():
    m, e = eqs("planar-chain", 3)
    assert e.count == 8
    for p in e.points:
        tip_dirs = np.cumsum(p.q)  # relative angles from hanging down: link k points at sum(q[:k])
        assert np.allclose(np.cos(tip_dirs), [1 if w == "down" else -1 for w in p.label.split("-")])
    m, e = eqs("hao", 10)
    assert e.count == 1024 and len(e.points) == 64 and "first 64" in e.message


def test_underactuated_family():
    m, e = eqs("pendubot")
    assert e.family_dim == 1 and "Joint(s) 2 have no motor" in e.message and "X2(q) = 0.44145*sin(q1 + q2)" in e.message
    assert "z1_" not in e.message  # the joints' names, not the model's symbols (issue 27's note)
    m, e = eqs("acrobot")
    assert e.family_dim == 1 and "Joint(s) 1 have no motor" in e.message
    m, e = eqs("lee-3link", actuated=[])
    assert e.family_dim == 0 and "only the free equilibria" in e.message


def test_no_or_infinitely_many_free_equilibria():
    m, e = eqs("scara-dh")
    assert e.count == 0 and not e.points and "never vanishes" in e.message
    m, e = eqs("lee-3link", sets={"plane": "horizontal"})
    assert e.count is None and not e.isolated and "free" in e.message
    m, e = eqs("two-link")  # X depends on q2 only: q1 is free
    assert e.count is None and e.free_coordinates == ["q1"]


def test_cli_equilibria_json_and_table():
    r = run_cli("equilibria", "lee-3link", "--format", "json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["count"] == 8 and [p["index"] for p in d["points"]] == list(range(8))
    assert d["points"][5]["label"] == "up-down-up"
    r = run_cli("equilibria", "pendubot")
    assert r.returncode == 0 and "  3  up-up" in r.stdout
    r = run_cli("analyze", "lee-3link", "--at", "equilibrium:9")
    assert r.returncode == 2 and "0..7" in r.stderr


def test_at_equilibrium_is_recorded_in_json():
    r = run_cli("analyze", "lee-3link", "--actuated", "1", "--at", "equilibrium:7", "--format", "json")
    assert r.returncode == 0, r.stderr
    op = json.loads(r.stdout)["operating_point"]
    assert op["label"] == "equilibrium:7 (up-up-up)" and op["equilibrium"] and op["free_equilibrium"]
    assert op["u"] == [0.0, 0.0, 0.0] and op["q"] == pytest.approx([np.pi / 2] * 3)


def test_point_that_passive_joints_cannot_hold():
    a = build_analysis("pendubot", at="q=0.5,0.2")
    assert not a.point.equilibrium and any("cannot be held" in w for w in a.point.warnings)
    assert a.point.u[1] == 0.0 and a.point.u[0] == pytest.approx(a.point.X[0])
    a = build_analysis("pendubot", at="q=0.5,-0.5")  # on the family X2 = 0
    assert a.point.equilibrium and not a.point.free_equilibrium


# ----------------------------------------------------------------------------- Lee's cases

FULL = "q1,q2,q3,dq1,dq2,dq3"


def ranks(plane, friction, actuated, at):
    sets = {"plane": plane, **{f"links.{i}.friction": friction for i in (1, 2, 3)}}
    a = build_analysis("lee-3link", actuated=actuated, sensed=FULL, at=at, sets=sets)
    return {k: (v.controllability.rank, v.observability.rank) for k, v in a.techniques.items()}


@pytest.mark.slow  # moved to make test-slow (CI runs it) to keep make test well under 10 minutes
@pytest.mark.parametrize("at", ["equilibrium:0", "equilibrium:7"])
def test_lee_vertical_plane(at):
    # Case I, fully actuated: every technique agrees (Lee: controllable)
    assert set(ranks("vertical", "0.1", "1,2,3", at).values()) == {(6, 6)}
    # Case II, only joint 1, with friction: the exact linearization is controllable (Lee: controllable);
    # the modified linear technique drops the gravity stiffness (X(q0) = 0 at a free equilibrium) and loses rank
    r = ranks("vertical", "0.1", "1", at)
    assert r["reference"] == (6, 6) and r["linear"] == (6, 6) and r["linearization"] == (6, 6)
    assert r["modified_linear"][0] == 4
    # Case II without friction: Lee concludes uncontrollable; the exact linearization is controllable through
    # gravity stiffness and inertial coupling, which Lee's velocity-only model (eq. 47) and the row-wise
    # linearization (decoupled rows) both lose
    r = ranks("vertical", "0", "1", at)
    assert r["reference"] == (6, 6) and r["linear"] == (6, 6)
    assert r["linearization"][0] == 2 and r["modified_linear"][0] == 2


def test_lee_horizontal_plane():
    assert set(ranks("horizontal", "0.1", "1,2,3", "origin").values()) == {(6, 6)}
    # one motor, no gravity: the zero eigenvalue of the positions has geometric multiplicity 3 > 1 input
    assert set(ranks("horizontal", "0.1", "1", "origin").values()) == {(4, 6)}
    assert set(ranks("horizontal", "0", "1", "origin").values()) == {(2, 6)}
