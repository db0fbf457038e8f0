"""armrank against its peers, on the same arms, in one process; prints a Markdown table with ratios.

    make bench                      # everything (a few minutes)
    python bench/run.py --quick     # smaller sizes

Arms: planar n-link chains of identical uniform rods (m = 0.3 kg, l = 0.3 m), vertical plane,
relative angles, linearized at hanging-down.  Peers (dev-only): sympy.physics.mechanics
KanesMethod / LagrangesMethod, python-control ctrb/obsv + numpy.linalg.matrix_rank, Pinocchio
(computeABADerivatives) when installed, WeasyPrint alone for the paper PDF.
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import peers  # noqa: E402

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _clear_sympy_cache() -> None:
    from sympy.core.cache import clear_cache

    clear_cache()


def armrank_symbolic(n: int) -> dict:
    """armrank's symbolic path: derive the planar chain, all techniques + reference at hanging-down."""
    from armrank.core.analysis import analyze
    from armrank.core.targets import load_model

    t0 = time.perf_counter()
    m = load_model("planar-chain", n)
    a = analyze(m)
    t1 = time.perf_counter()
    ref = a.techniques["reference"]
    return {"A": ref.A0, "B": ref.B0, "total_s": t1 - t0, "model": m}


def reanalysis_ms(model, repeats: int = 5) -> float:
    from armrank.core.analysis import analyze

    best = float("inf")
    for k in range(repeats):
        name = sorted(s.name for s in model.params if s.name.startswith("m"))[0]
        m2 = model.with_params({name: 0.3 + 0.01 * (k + 1)})
        t0 = time.perf_counter()
        analyze(m2)
        best = min(best, time.perf_counter() - t0)
    return best * 1e3


def symbolic_table(ns, lagrange_max: int) -> list[str]:
    rows = ["| n | armrank total [s] | Kane derive+linearize [s] | Kane / armrank | Lagrange [s] | Lagrange / armrank | max abs diff A, B vs Kane | re-analysis [ms] |",
            "|---|---|---|---|---|---|---|---|"]
    for n in ns:
        _clear_sympy_cache()
        ar = armrank_symbolic(n)
        _clear_sympy_cache()
        k = peers.kane(n)
        lag = None
        if n <= lagrange_max:
            _clear_sympy_cache()
            lag = peers.lagrange(n)
        dA = float(np.abs(ar["A"] - k["A"]).max())
        dB = float(np.abs(ar["B"] - k["B"]).max())
        ok = "ok" if max(dA, dB) <= 1e-9 else "DIFFER"
        rows.append(
            f"| {n} | {ar['total_s']:.3f} | {k['total_s']:.3f} | {k['total_s'] / ar['total_s']:.1f}x | "
            f"{lag['total_s']:.3f} | {lag['total_s'] / ar['total_s']:.1f}x | " if lag else
            f"| {n} | {ar['total_s']:.3f} | {k['total_s']:.3f} | {k['total_s'] / ar['total_s']:.1f}x | — | — | "
        )
        rows[-1] += f"{max(dA, dB):.1e} ({ok}) | {reanalysis_ms(ar['model']):.1f} |"
        print(rows[-1], flush=True)
    return rows


def numeric_table(ns) -> list[str]:
    from armrank.core.analysis import analyze
    from armrank.core.numeric import planar_chain
    from armrank.core.oppoint import IO, operating_point

    try:
        import pinocchio  # noqa: F401

        have_pin = True
    except ImportError:
        have_pin = False
    rows = ["| n | armrank full analysis [ms] | armrank verdict full / joint 1 | ctrb+matrix_rank full / joint 1 | truth (exact rational) | armrank right | ctrb+rank [ms] |"
            + (" Pinocchio ABA derivatives [ms] | max abs diff A, B vs Pinocchio |" if have_pin else ""),
            "|---|---|---|---|---|---|---|" + ("---|---|" if have_pin else "")]
    for n in ns:
        m = planar_chain(n)
        io_full = IO.default(m.n)
        op = operating_point(m, np.zeros(n), io_full)
        analyze(m, op, io_full)  # warm-up
        t0 = time.perf_counter()
        a = analyze(m, op, io_full)
        t_full = time.perf_counter() - t0
        io1 = IO([0], [f"q{i + 1}" for i in range(n)])
        a1 = analyze(m, operating_point(m, np.zeros(n), io1), io1)
        ref, ref1 = a.techniques["reference"], a1.techniques["reference"]
        pc = peers.ctrb_matrix_rank(ref.A0, ref.B0, ref.D0)
        pc1 = peers.ctrb_matrix_rank(ref1.A0, ref1.B0, ref1.D0)
        N = 2 * n

        def v(ok: bool) -> str:
            return "C" if ok else "**U**"

        truth = (peers.exact_chain_controllable(n, False), peers.exact_chain_controllable(n, True))
        robust = f"{v(ref.controllability.full)} / {v(ref1.controllability.full)}"
        right = (ref.controllability.full, ref1.controllability.full) == truth
        kal = f"{v(pc['ctrb_rank'] == N)} / {v(pc1['ctrb_rank'] == N)}"
        row = f"| {n} | {t_full * 1e3:.1f} | {robust} | {kal} (ranks {pc['ctrb_rank']}, {pc1['ctrb_rank']} of {N}) | {v(truth[0])} / {v(truth[1])} | {"yes" if right else "**NO**"} | {pc['time_s'] * 1e3:.2f} |"
        if have_pin:
            pr = pinocchio_linearization(m, n)
            row += f" {pr['time_ms']:.3f} | {max(np.abs(pr['A'] - ref.A0).max(), np.abs(pr['B'] - ref.B0).max()):.1e} |"
        rows.append(row)
        print(row, flush=True)
    return rows


def pinocchio_linearization(m, n: int) -> dict:
    """Pinocchio's ABA derivatives on the same chain built in pinocchio directly."""
    import pinocchio as pin

    model = pin.Model()
    parent = 0
    for i, j in enumerate(m.joints):
        placement = pin.SE3(np.eye(3), np.array(j.xyz, float))
        jid = model.addJoint(parent, pin.JointModelRY(), placement, f"j{i + 1}")
        I = np.asarray(j.inertia, float).reshape(3, 3)
        model.appendBodyToJoint(jid, pin.Inertia(j.mass, np.array(j.com, float), I), pin.SE3.Identity())
        parent = jid
    model.gravity.linear = np.array(m.gravity, float)
    data = model.createData()
    q = np.zeros(n)
    v = np.zeros(n)
    tau = pin.rnea(model, data, q, v, np.zeros(n))
    t0 = time.perf_counter()
    reps = 200
    for _ in range(reps):
        pin.computeABADerivatives(model, data, q, v, tau)
    t = (time.perf_counter() - t0) / reps
    A = np.block([[np.zeros((n, n)), np.eye(n)], [data.ddq_dq, data.ddq_dv]])
    B = np.vstack([np.zeros((n, n)), data.Minv if np.any(data.Minv) else np.linalg.inv(pin.crba(model, data, q))])
    Minv = np.triu(data.Minv) + np.triu(data.Minv, 1).T
    B = np.vstack([np.zeros((n, n)), Minv])
    return {"A": A, "B": B, "time_ms": t * 1e3}


def _run(cmd: list[str], env=None) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True, env=env)
    return time.perf_counter() - t0


def report_table() -> list[str]:
    exe = os.path.join(os.path.dirname(sys.executable), "armrank")
    with tempfile.TemporaryDirectory() as d:
        html = os.path.join(d, "paper.html")
        pdf = os.path.join(d, "paper.pdf")
        env = dict(os.environ, SOURCE_DATE_EPOCH="0")
        _run([exe, "report", "scara", "two-link", "-o", html], env)
        t_arm = min(_run([exe, "report", "scara", "two-link", "-o", pdf], env) for _ in range(3))
        code = f"import weasyprint; weasyprint.HTML(filename={html!r}).write_pdf({pdf + '.2'!r})"
        t_wp = min(_run([sys.executable, "-c", code], env) for _ in range(3))
    return ["| whole process | seconds |", "|---|---|",
            f"| `armrank report scara two-link -o paper.pdf` | {t_arm:.2f} |",
            f"| WeasyPrint alone on the same HTML | {t_wp:.2f} |",
            f"| ratio | {t_arm / t_wp:.2f}x |"]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--only", choices=["symbolic", "numeric", "report"], default=None)
    args = ap.parse_args()
    out = [f"Machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, {platform.platform()}", ""]
    if args.only in (None, "symbolic"):
        out += ["### Symbolic path (planar chain, hanging-down)", ""]
        out += symbolic_table([2, 3, 4] if args.quick else [2, 3, 4, 5, 6, 7, 8], lagrange_max=3 if args.quick else 5) + [""]
    if args.only in (None, "numeric"):
        out += ["### Numeric path and rank verdicts (C controllable, U uncontrollable)", ""]
        out += numeric_table([2, 6, 10] if args.quick else [2, 4, 6, 8, 10, 12, 16, 20, 25, 30]) + [""]
    if args.only in (None, "report"):
        try:
            out += ["### Paper report", ""] + report_table() + [""]
        except Exception as e:  # the PDF engine may be absent
            out += [f"(report benchmark skipped: {e})", ""]
    text = "\n".join(out)
    print(text)
    os.makedirs(os.path.join(REPO, "bench", "results"), exist_ok=True)
    with open(os.path.join(REPO, "bench", "results", "latest.md"), "w") as f:
        f.write(text + "\n")


if __name__ == "__main__":
    main()
