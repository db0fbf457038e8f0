"""Benchmark of the numeric path (issue 7): planar n-link chains, n = 2..30.

For each n: the numeric chain's full analysis (three techniques, reference, robust ranks) inside the
process; one exact linearization (``eval`` with dW/dq, dX/dq and the reference A0, B0); Pinocchio's
``computeABADerivatives`` on the same chain read from URDF (time and agreement of A and B, when
``pin`` is installed); and python-control ``ctrb`` + ``numpy.linalg.matrix_rank`` (is its verdict
right? both arms are controllable: fully actuated, and driven at joint 1 only in a vertical plane).

    python bench/numeric.py [--n 2,4,6,8,10,15,20,25,30] [--repeat 5] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import tempfile
import time

# One BLAS thread unless told otherwise: on this 2-core machine shared with other jobs, OpenBLAS's
# threads made the n = 30 analysis 10x slower (0.9 s -> 11 s), all of it in the PBH SVDs.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402


def _median_time(f, repeat: int) -> float:
    ts = []
    for _ in range(repeat):
        t = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t)
    return statistics.median(ts)


def run(ns: list[int], repeat: int) -> list[dict]:
    from armrank.core.analysis import analyze
    from armrank.core.numeric import planar_chain
    from armrank.core.oppoint import IO, operating_point
    from armrank.core.techniques import reference
    from armrank.core.urdf import load_urdf, planar_chain_urdf

    try:
        import pinocchio as pin
    except ImportError:
        pin = None
    import control

    rows = []
    tmp = tempfile.mkdtemp(prefix="armrank-bench-")
    for n in ns:
        m = planar_chain(n)
        full = IO(list(range(n)), [f"q{i + 1}" for i in range(n)])
        one = IO([0], [f"q{i + 1}" for i in range(n)])
        q0 = np.zeros(n)
        p_full, p_one = operating_point(m, q0, full), operating_point(m, q0, one)
        analyze(m, p_full, full)  # warm up
        t_full = _median_time(lambda: analyze(m, p_full, full), repeat)

        S = one.selection(n)

        def lin():  # W, dW/dq, dX/dq by CRBA/RNEA + complex step, then A0, B0 of the reference (eq. 19)
            m.__dict__.pop("_eval_cache", None)
            ev = m.eval(q0)
            a0 = np.linalg.solve(ev.W, p_one.u - ev.X)
            A21 = np.linalg.solve(ev.W, -ev.dX - np.einsum("ijk,j->ik", ev.dW, a0))
            A22 = -np.linalg.solve(ev.W, ev.Vlin + ev.F)
            return np.block([[np.zeros((n, n)), np.eye(n)], [A21, A22]]), np.vstack([np.zeros((n, 1)), np.linalg.solve(ev.W, S)])

        t_lin = _median_time(lin, max(repeat, 20))
        a_full = analyze(m, p_full, full)
        a_one = analyze(m, p_one, one)
        ref = a_one.techniques["reference"]
        row = {
            "n": n,
            "analysis_s": t_full,
            "linearization_s": t_lin,
            "verdicts_full": {k: r.verdict for k, r in a_full.techniques.items()},
            "reference_controllable_full": a_full.techniques["reference"].controllability.full,
            "reference_controllable_joint1": ref.controllability.full,
        }
        for label, res in (("full", a_full.techniques["reference"]), ("joint1", ref)):
            C = control.ctrb(res.A0, res.B0)
            row[f"ctrb_matrix_rank_{label}"] = int(np.linalg.matrix_rank(C))
            row[f"ctrb_matrix_rank_right_{label}"] = row[f"ctrb_matrix_rank_{label}"] == 2 * n
        if pin is not None:
            path = os.path.join(tmp, f"chain{n}.urdf")
            with open(path, "w") as f:
                f.write(planar_chain_urdf(n, joint_type="revolute"))
            um = load_urdf(path)
            pm = pin.buildModelFromUrdf(path)
            pd = pm.createData()
            qv, v0, u0 = np.zeros(n), np.zeros(n), p_one.u

            def aba():
                pin.computeABADerivatives(pm, pd, qv, v0, u0)

            t_pin = _median_time(aba, max(repeat, 200))
            aba()
            Minv = np.triu(pd.Minv) + np.triu(pd.Minv, 1).T
            A = np.block([[np.zeros((n, n)), np.eye(n)], [pd.ddq_dq, pd.ddq_dv]])
            B = np.vstack([np.zeros((n, 1)), Minv[:, :1]])
            uref = reference(um, operating_point(um, qv, one), one)
            row["pinocchio_aba_derivatives_s"] = t_pin
            row["max_abs_diff_A_vs_pinocchio"] = float(np.abs(uref.A0 - A).max())
            row["max_abs_diff_B_vs_pinocchio"] = float(np.abs(uref.B0 - B).max())
            row["rel_diff_A_vs_pinocchio"] = row["max_abs_diff_A_vs_pinocchio"] / float(np.abs(A).max())
            row["rel_diff_B_vs_pinocchio"] = row["max_abs_diff_B_vs_pinocchio"] / float(np.abs(B).max())
            row["cond_W"] = float(np.linalg.cond(m.eval(q0).W))
        rows.append(row)
        print(_line(row), flush=True)
    return rows


HEADER = ("| n | full analysis (ms) | one exact linearization, no rank test (ms) | Pinocchio ABA derivatives (ms) | "
          "A, B vs Pinocchio (max abs diff / max abs entry) | verdicts (all techniques) | ctrb+matrix_rank right (full / joint 1) |\n"
          "|---|---|---|---|---|---|---|")


def _line(r: dict) -> str:
    pin_t = f"{r['pinocchio_aba_derivatives_s'] * 1e3:.3f}" if "pinocchio_aba_derivatives_s" in r else "-"
    pin_d = (f"{r['rel_diff_A_vs_pinocchio']:.1e}, {r['rel_diff_B_vs_pinocchio']:.1e} (cond W {r['cond_W']:.1e})"
             if "max_abs_diff_A_vs_pinocchio" in r else "-")
    ok = "all controllable" if all(v.startswith("controllable") for v in r["verdicts_full"].values()) else \
        ", ".join(f"{k}: {v}" for k, v in r["verdicts_full"].items())
    right = f"{'yes' if r['ctrb_matrix_rank_right_full'] else 'no'} / {'yes' if r['ctrb_matrix_rank_right_joint1'] else 'no'}"
    return (f"| {r['n']} | {r['analysis_s'] * 1e3:.1f} | {r['linearization_s'] * 1e3:.2f} | {pin_t} | {pin_d} | {ok} | {right} |")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", default="2,4,6,8,10,15,20,25,30")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--json", default=None)
    a = ap.parse_args(argv)
    ns = [int(x) for x in a.n.split(",")]
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
          f"load average {os.getloadavg()[0]:.2f}, OPENBLAS_NUM_THREADS={os.environ['OPENBLAS_NUM_THREADS']}")
    print(HEADER)
    rows = run(ns, a.repeat)
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"machine": platform.platform(), "rows": rows}, f, indent=2, sort_keys=True, default=str)


if __name__ == "__main__":
    sys.exit(main())
