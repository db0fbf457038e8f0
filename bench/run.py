"""armrank against its peers, on the same arms, in one process; prints a Markdown table with ratios.

    make bench                      # everything (KanesMethod at n = 7, 8 dominates the run)
    python bench/run.py --quick     # smaller sizes
    python bench/run.py --only symbolic|numeric|report [--kane-max 7] [--lagrange-max 5]

Limits: KanesMethod runs up to n = KANE_MAX = 8 and LagrangesMethod up to n = LAGRANGE_MAX = 5
(their cost beyond is in results/design-measurements.md); the armrank columns always cover n = 2..8.

Arms: planar n-link chains of identical uniform rods (m = 0.3 kg, l = 0.3 m), vertical plane,
relative angles, linearized at hanging-down.  Peers (dev-only): sympy.physics.mechanics
KanesMethod / LagrangesMethod, python-control ctrb/obsv + numpy.linalg.matrix_rank, Pinocchio
(computeABADerivatives) when installed, WeasyPrint alone for the paper PDF.
"""

from __future__ import annotations

import argparse
import functools
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time

# One BLAS thread: on a small shared machine OpenBLAS's threads slow the small matrices of an analysis
# down (results/design-measurements.md); set it before numpy is imported.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import peers

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


KANE_MAX = 8  # KanesMethod derive + linearize up to n = 8; --kane-max to change
LAGRANGE_MAX = 5  # LagrangesMethod is far slower than Kane's, so its column stops at n = 5
TOL = 1e-9


def _clear_caches() -> None:
    """sympy's cache and armrank's own (armrank.core.cache: models, derived structures, LEL parts): every run derives afresh."""
    from sympy.core.cache import clear_cache

    from armrank.core import cache
    from armrank.core.arms import engine, lagrange  # noqa: F401 - loaded, so their caches are registered
    from armrank.core.nonlinear import exact_linearization  # noqa: F401

    clear_cache()
    cache.clear_caches()


def armrank_symbolic(n: int) -> dict:
    """armrank's symbolic path: derive the planar chain, all techniques + reference + robust ranks + the
    nonlinear tests (accessibility, theorem LEL with its singular configurations) at hanging-down."""
    from armrank.core.analysis.analyze import analyze
    from armrank.core.arms.targets import load_model

    t0 = time.perf_counter()
    m = load_model("planar-chain", n, engine="symbolic")
    a = analyze(m)
    t1 = time.perf_counter()
    ref = a.techniques["reference"]
    return {"A": ref.A0, "B": ref.B0, "total_s": t1 - t0, "model": m}


def reanalysis_ms(model, repeats: int = 5) -> float:
    """Best of ``repeats``: a mass edit (``with_params``: no re-derivation, kernels shared) and a full analysis."""
    from armrank.core.analysis.analyze import analyze

    best = float("inf")
    for k in range(repeats):
        m2 = model.with_params({"m1": 0.3 + 0.01 * (k + 1)})
        t0 = time.perf_counter()
        analyze(m2)
        best = min(best, time.perf_counter() - t0)
    return best * 1e3


def _diff(a: dict, b: dict) -> float:
    return max(float(np.abs(a["A"] - b["A"]).max()), float(np.abs(a["B"] - b["B"]).max()))


def _warm_up() -> None:
    """Import everything both sides use (sympy.physics.mechanics, scipy, slycot ...) before timing."""
    _clear_caches()
    armrank_symbolic(1)
    peers.kane(1)
    peers.lagrange(1)


def symbolic_table(ns, kane_max: int, lagrange_max: int, results: dict) -> list[str]:
    _warm_up()
    rows = ["| n | armrank total [s] | Kane derive+linearize [s] | Kane / armrank | Lagrange derive+linearize [s] | "
            "Lagrange / armrank | max abs diff A, B vs Kane / vs Lagrange | re-analysis after a mass edit [ms] |",
            "|---|---|---|---|---|---|---|---|"]
    for n in ns:
        _clear_caches()
        ar = armrank_symbolic(n)
        re_ms = reanalysis_ms(ar["model"])
        k = lag = None
        if n <= kane_max:
            _clear_caches()
            k = peers.kane(n)
        if n <= lagrange_max:
            _clear_caches()
            lag = peers.lagrange(n)
        dk = _diff(ar, k) if k else None
        dl = _diff(ar, lag) if lag else None
        ok = all(d is None or d <= TOL for d in (dk, dl))
        cell = lambda d: "—" if d is None else f"{d:.1e}"  # noqa: E731
        kane_cells = f"{k['total_s']:.2f} | {k['total_s'] / ar['total_s']:.1f}x | " if k else "— | — | "
        row = (f"| {n} | {ar['total_s']:.2f} | " + kane_cells
               + (f"{lag['total_s']:.2f} | {lag['total_s'] / ar['total_s']:.1f}x | " if lag else "— | — | ")
               + f"{cell(dk)} / {cell(dl)} ({'ok' if ok else f'DIFFER > {TOL:g}'}) | {re_ms:.1f} |")
        results.setdefault("symbolic", {})[n] = {"armrank_s": ar["total_s"], "kane_s": k and k["total_s"],
                                                 "lagrange_s": lag and lag["total_s"], "agree": ok, "reanalysis_ms": re_ms}
        rows.append(row)
        print(row, flush=True)
    return rows


def relative_diff(a: np.ndarray, b: np.ndarray) -> float:
    """Largest entry of |a - b| over the largest entry of |b|."""
    return float(np.abs(a - b).max() / np.abs(b).max())


def _median(f, repeat: int) -> float:
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts)


def numeric_table(ns, results: dict) -> list[str]:
    from armrank.core.analysis.analyze import analyze
    from armrank.core.arms.targets import load_model
    from armrank.core.model.io import IO
    from armrank.core.operating.point import operating_point
    try:
        import pinocchio  # noqa: F401

        have_pin = True
    except ImportError:
        have_pin = False
    rows = ["| n | armrank full analysis [ms] | armrank one linearization A, B, no rank test [ms] | "
            + ("Pinocchio ABA derivatives [ms] | max abs diff A, B vs Pinocchio | " if have_pin else "")
            + "robust verdict full / joint 1 | ctrb+matrix_rank full / joint 1 | ctrb+matrix_rank [ms] | "
            + "truth (exact rational) | robust right | ctrb+matrix_rank right |",
            "|---|---|---|" + ("---|---|" if have_pin else "") + "---|---|---|---|---|---|"]
    for n in ns:
        m = load_model("planar-chain", n, engine="numeric")
        io_full = IO.default(m.n)
        q0 = np.zeros(n)
        op = operating_point(m, q0, io_full)
        analyze(m, op, io_full)  # warm-up
        t_full = _median(functools.partial(analyze, m, op, io_full), 3)

        def lin(m=m, op=op, q0=q0, n=n):
            """W, dW/dq, dX/dq (CRBA/RNEA + complex step), then the reference's A0, B0; no rank test."""
            m.__dict__.pop("_eval_cache", None)
            ev = m.eval(q0)
            a0 = np.linalg.solve(ev.W, op.u - ev.X)
            A21 = np.linalg.solve(ev.W, -ev.dX - np.einsum("ijk,j->ik", ev.dW, a0))
            A22 = -np.linalg.solve(ev.W, ev.Vlin + ev.F)
            return np.block([[np.zeros((n, n)), np.eye(n)], [A21, A22]]), np.vstack([np.zeros((n, n)), np.linalg.inv(ev.W)])

        t_lin = _median(lin, 20)
        a = analyze(m, op, io_full)
        A_l, B_l = lin()
        ref_full = a.techniques["reference"]
        assert relative_diff(A_l, ref_full.A0) < 1e-9 and relative_diff(B_l, ref_full.B0) < 1e-9
        io1 = IO([0], [f"q{i + 1}" for i in range(n)])
        a1 = analyze(m, operating_point(m, q0, io1), io1)
        ref, ref1 = a.techniques["reference"], a1.techniques["reference"]
        pc = peers.ctrb_matrix_rank(ref.A0, ref.B0, ref.D0)
        pc1 = peers.ctrb_matrix_rank(ref1.A0, ref1.B0, ref1.D0)
        N = 2 * n

        def v(ok: bool) -> str:
            return "C" if ok else "**U**"

        truth = (peers.exact_chain_controllable(n, False), peers.exact_chain_controllable(n, True))
        robust = (ref.controllability.full, ref1.controllability.full)
        kal = (pc["ctrb_rank"] == N, pc1["ctrb_rank"] == N)
        row = f"| {n} | {t_full * 1e3:.1f} | {t_lin * 1e3:.2f} | "
        entry = {"analysis_s": t_full, "linearization_s": t_lin,
                 "robust_right": robust == truth, "ctrb_right": kal == truth}
        if have_pin:
            pr = pinocchio_linearization(m, n)
            d = max(float(np.abs(pr["A"] - ref.A0).max()), float(np.abs(pr["B"] - ref.B0).max()))
            rel = max(relative_diff(pr["A"], ref.A0), relative_diff(pr["B"], ref.B0))
            row += f"{pr['time_ms']:.3f} | {d:.1e} ({rel:.1e} of the largest entry) | "
            entry.update(pinocchio_s=pr["time_ms"] / 1e3, diff_pinocchio=d)
        row += (f"{v(robust[0])} / {v(robust[1])} | "
                f"{v(kal[0])} / {v(kal[1])} (ranks {pc['ctrb_rank']}, {pc1['ctrb_rank']} of {N}) | "
                f"{pc['time_s'] * 1e3:.2f} | {v(truth[0])} / {v(truth[1])} | {'yes' if robust == truth else '**NO**'} | "
                f"{'yes' if kal == truth else '**NO**'} |")
        results.setdefault("numeric", {})[n] = entry
        rows.append(row)
        print(row, flush=True)
    return rows


def pinocchio_linearization(m, n: int) -> dict:
    """Pinocchio's ABA derivatives on the same chain (same joint origins, axes, inertials, gravity)."""
    import pinocchio as pin

    from armrank.core.model.numeric import rpy_matrix

    model = pin.Model()
    parent = 0
    Rb, pb = rpy_matrix(m.base_rpy), np.asarray(m.base_xyz, float)
    for i, j in enumerate(m.joints):
        R, p = rpy_matrix(j.rpy), np.asarray(j.xyz, float)
        if i == 0:
            R, p = Rb @ R, pb + Rb @ p
        axis = np.asarray(j.axis, float)
        jm = pin.JointModelRevoluteUnaligned(axis) if j.type == "R" else pin.JointModelPrismaticUnaligned(axis)
        jid = model.addJoint(parent, jm, pin.SE3(R, p), f"j{i + 1}")
        I = np.asarray(j.inertia, float).reshape(3, 3)
        model.appendBodyToJoint(jid, pin.Inertia(j.mass, np.array(j.com, float), I), pin.SE3.Identity())
        parent = jid
    model.gravity.linear = np.array(m.gravity, float)
    data = model.createData()
    q = np.zeros(n)
    v = np.zeros(n)
    tau = pin.rnea(model, data, q, v, np.zeros(n))
    reps = 200
    t0 = time.perf_counter()
    for _ in range(reps):
        pin.computeABADerivatives(model, data, q, v, tau)
    t = (time.perf_counter() - t0) / reps
    A = np.block([[np.zeros((n, n)), np.eye(n)], [data.ddq_dq, data.ddq_dv]])
    Minv = np.triu(data.Minv) + np.triu(data.Minv, 1).T
    B = np.vstack([np.zeros((n, n)), Minv])
    return {"A": A, "B": B, "time_ms": t * 1e3}


def _run(cmd: list[str], env=None) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True, env=env)
    return time.perf_counter() - t0


def report_table(results: dict) -> list[str]:
    """Whole processes, best of 3: armrank's PDF with an empty equation cache (cold: every equation
    typeset) and with the cache of a previous run (warm), against WeasyPrint alone on the same HTML."""
    exe = os.path.join(os.path.dirname(sys.executable), "armrank")
    with tempfile.TemporaryDirectory() as d:
        html = os.path.join(d, "paper.html")
        pdf = os.path.join(d, "paper.pdf")
        env = dict(os.environ, SOURCE_DATE_EPOCH="0", ARMRANK_CACHE_DIR=os.path.join(d, "warm"))
        _run([exe, "report", "scara", "two-link", "-o", html], env)  # fills the warm cache
        code = f"import weasyprint; weasyprint.HTML(filename={html!r}).write_pdf({pdf + '.2'!r})"
        cold, warm, wp = [], [], []
        for k in range(3):  # interleaved, so a change of the machine's load hits all three alike
            wp.append(_run([sys.executable, "-c", code], env))
            cold_env = dict(env, ARMRANK_CACHE_DIR=os.path.join(d, f"cold{k}"))
            cold.append(_run([exe, "report", "scara", "two-link", "-o", pdf], cold_env))
            warm.append(_run([exe, "report", "scara", "two-link", "-o", pdf], env))
        t_cold, t_warm, t_wp = min(cold), min(warm), min(wp)
    results["report"] = {"armrank_s": t_cold, "armrank_warm_s": t_warm, "weasyprint_s": t_wp}
    return ["| whole process, best of 3 | seconds | / WeasyPrint |", "|---|---|---|",
            f"| `armrank report scara two-link -o paper.pdf`, empty equation cache (cold) | {t_cold:.2f} | "
            f"{t_cold / t_wp:.2f}x |",
            f"| the same, equations cached by a previous run (warm) | {t_warm:.2f} | {t_warm / t_wp:.2f}x |",
            f"| WeasyPrint alone on the same HTML (`python -c 'weasyprint.HTML(...).write_pdf(...)'`) | "
            f"{t_wp:.2f} | 1x |"]


def targets(results: dict) -> list[str]:
    """The performance targets, met or missed, from this run's numbers."""
    out = ["| target | this run | met |", "|---|---|---|"]
    sym = results.get("symbolic", {})
    if 6 in sym and sym[6]["kane_s"]:
        r = sym[6]["kane_s"] / sym[6]["armrank_s"]
        out.append(f"| symbolic n = 6: armrank total <= 1/5 of Kane derive + linearize | {sym[6]['armrank_s']:.2f} s vs "
                   f"{sym[6]['kane_s']:.2f} s = 1/{r:.1f} | {'yes' if r >= 5 else f'no (by {5 / r:.2f}x)'} |")
    if sym:
        worst = max(v["reanalysis_ms"] for k, v in sym.items() if k <= 6)
        out.append(f"| re-analysis after a parameter edit <= 100 ms for n <= 6 | worst {worst:.1f} ms | "
                   f"{'yes' if worst <= 100 else 'no'} |")
        agree = all(v["agree"] for v in sym.values())
        out.append(f"| A, B agree with Kane / Lagrange to {TOL:g} | {'all n' if agree else 'NOT all'} | "
                   f"{'yes' if agree else 'no'} |")
    num = results.get("numeric", {})
    if 30 in num:
        t = num[30]["analysis_s"]
        out.append(f"| numeric n = 30 full analysis <= 1 s in process | {t * 1e3:.0f} ms | "
                   f"{'yes' if t <= 1 else f'no (by {t:.2f}x)'} |")
    if num:
        wrong = [n for n, v in num.items() if not v["ctrb_right"]]
        ok = all(num[n]["robust_right"] for n in num)
        out.append(f"| robust verdicts right where ctrb + matrix_rank is wrong | "
                   f"ctrb wrong at n = {', '.join(map(str, wrong)) or 'none'}; "
                   f"robust right at {'every' if ok else 'NOT every'} n | {'yes' if ok else 'no'} |")
    rep = results.get("report")
    if rep:
        for label, key in (("cold", "armrank_s"), ("warm", "armrank_warm_s")):
            r = rep[key] / rep["weasyprint_s"]
            out.append(f"| paper PDF <= 2x WeasyPrint alone ({label} equation cache) | {r:.2f}x | "
                       f"{'yes' if r <= 2 else f'no (by {r / 2:.2f}x)'} |")
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--only", choices=["symbolic", "numeric", "report"], default=None)
    ap.add_argument("--kane-max", type=int, default=KANE_MAX, help=f"largest n for KanesMethod (default {KANE_MAX})")
    ap.add_argument("--lagrange-max", type=int, default=LAGRANGE_MAX,
                    help=f"largest n for LagrangesMethod (default {LAGRANGE_MAX})")
    args = ap.parse_args()
    import sympy

    out = [f"Machine: {platform.machine()}, {os.cpu_count()} cores (shared), Python {platform.python_version()}, "
           f"sympy {sympy.__version__}, numpy {np.__version__}, load average {os.getloadavg()[0]:.2f} at start, "
           f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}", ""]
    print(out[0], flush=True)
    results: dict = {}
    if args.only in (None, "symbolic"):
        out += ["### Symbolic path (planar chain, hanging-down)", ""]
        out += symbolic_table([2, 3, 4] if args.quick else [2, 3, 4, 5, 6, 7, 8],
                              min(args.kane_max, 4 if args.quick else 99),
                              min(args.lagrange_max, 3 if args.quick else 99), results) + [""]
    if args.only in (None, "numeric"):
        out += ["### Numeric path and rank verdicts (C controllable, U uncontrollable)", ""]
        out += numeric_table([2, 6, 10] if args.quick else [2, 4, 6, 8, 10, 12, 16, 20, 25, 30], results) + [""]
    if args.only in (None, "report"):
        try:
            out += ["### Paper report", ""] + report_table(results) + [""]
        except (ImportError, OSError, subprocess.CalledProcessError) as e:  # the PDF engine or its libraries may be absent
            out += [f"(report benchmark skipped: {e})", ""]
    out += ["### Targets", ""] + targets(results) + [""]
    text = "\n".join(out)
    print(text)
    os.makedirs(os.path.join(REPO, "bench", "results"), exist_ok=True)
    with open(os.path.join(REPO, "bench", "results", "latest.md"), "w") as f:
        f.write(text + "\n")


if __name__ == "__main__":
    main()
