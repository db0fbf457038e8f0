"""A peer at the hardware's limit: a hand-vectorized numpy kernel of the 2R arm beside armrank's sweep.

The kernel is what one would write for this one arm and this one number, with nothing else: the closed-form
``W(q)`` and ``dX/dq`` of the planar 2R chain (relative angles from hanging down, vertical plane; the
parameters of armrank's ``planar-chain --n 2`` preset, read from its model), the exact linearization at the
input that holds each point (eq. 19: ``A21 = -W^-1 dX/dq``, ``A22 = -W^-1 F``, ``B2 = W^-1``; the held input
makes the acceleration, hence the ``dW`` term, zero), the Kalman matrix ``[B AB A^2B A^3B]`` and its smallest
singular value, all on stacked arrays.  armrank: ``run_sweep`` of ``planar-chain --n 2`` over the same grid
with ``--technique reference --metric controllability`` (which also decides each verdict and records the PBH
margin), one worker, in this process, after a 2-point sweep has built the model
(points/s past start-up), as ``armrank sweep`` runs it (verdicts decided in batch where the Kalman bound makes
them clear, the staircase elsewhere: :mod:`armrank.core.sweep.escalate`) and with a staircase at every point.
Alternating runs, the median of ``--repeat``; ``--load`` runs one ``nice -n 10`` busy loop per core beside.
``--whole`` times the whole ``armrank sweep ... -o grid.json`` and ``-o grid.npz`` processes (and their sizes),
``--million`` the whole process of a 1000 x 1000 grid written as ``.npz``.  ``--shortcuts`` measures numerical
shortcuts of the PBH margin (armrank takes them where they are safe: ``armrank.core.sweep.batch.pbh_margins``): their
time on the grid's ``(A0, B0)`` and how many of its PBH margins they write differently (the grid file's digits).

    python bench/kernel_peer.py [--grid 181] [--repeat 3] [--load] [--whole] [--million] [--shortcuts] [--md FILE.md]
"""

from __future__ import annotations

import argparse
import gc
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from load import busy, describe

TARGET = 1 / 5  # armrank's points/s at least this fraction of the kernel's (issue 25)


def kernel(Q: np.ndarray, p: dict[str, float]) -> np.ndarray:
    """The Kalman matrix's smallest singular value of the 2R arm's exact linearization at every row of ``Q``."""
    q1, q2 = Q[:, 0], Q[:, 1]
    m1, m2, l1, lc1, lc2, I1, I2, g = (p[k] for k in ("m1", "m2", "l1", "lc1", "lc2", "I1", "I2", "g"))
    c2, c1, c12 = np.cos(q2), np.cos(q1), np.cos(q1 + q2)
    P = len(Q)
    W = np.empty((P, 2, 2))
    W[:, 0, 0] = I1 + I2 + m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * c2)
    W[:, 0, 1] = W[:, 1, 0] = I2 + m2 * (lc2**2 + l1 * lc2 * c2)
    W[:, 1, 1] = I2 + m2 * lc2**2
    dX = np.empty((P, 2, 2))
    dX[:, 0, 0] = (m1 * lc1 + m2 * l1) * g * c1 + m2 * g * lc2 * c12
    dX[:, 0, 1] = dX[:, 1, 0] = dX[:, 1, 1] = m2 * g * lc2 * c12
    det = W[:, 0, 0] * W[:, 1, 1] - W[:, 0, 1] ** 2  # the inverse of a 2 x 2 in closed form
    Wi = np.empty_like(W)
    Wi[:, 0, 0], Wi[:, 1, 1] = W[:, 1, 1] / det, W[:, 0, 0] / det
    Wi[:, 0, 1] = Wi[:, 1, 0] = -W[:, 0, 1] / det
    A = np.zeros((P, 4, 4))
    A[:, 0, 2] = A[:, 1, 3] = 1.0
    A[:, 2:, :2] = -Wi @ dX
    F = np.diag([p.get("b1", 0.0), p.get("b2", 0.0)])
    A[:, 2:, 2:] = -Wi @ F
    B = np.zeros((P, 4, 2))
    B[:, 2:, :] = Wi
    blocks = [B]
    for _ in range(3):
        blocks.append(A @ blocks[-1])
    C = np.concatenate(blocks, axis=2)  # (P, 4, 8)
    return np.linalg.svd(C, compute_uv=False)[:, 3]


def pbh_variant(A: np.ndarray, B: np.ndarray, closed_eig: bool = False, real_svd: bool = False, pair: bool = False) -> np.ndarray:
    """armrank's PBH margin (``armrank.core.sweep.batch.pbh_margins``, copied) with numerical shortcuts, each valid for the
    reference technique at rest without friction (``A0 = [[0, I], [A21, 0]]``, ``B0 = [0; Bq]``):
    ``closed_eig``: the eigenvalues as +-sqrt of those of ``A21`` (2 x 2 closed form) instead of a 4 x 4 ``eigvals``;
    ``real_svd``: a real SVD where the shift is real; ``pair``: of a real pair +-lambda only +lambda (``[lambda I - A, B]``
    and ``[-lambda I - A, B]`` have the same singular values when ``A22 = 0``: ``diag(I, -I)`` on either side)."""
    from armrank.core.linear.rank import EPS, cluster_means

    P, N, m = B.shape
    if closed_eig:
        a, b, c, d = A[:, 2, 0], A[:, 2, 1], A[:, 3, 0], A[:, 3, 1]
        tr, det = a + d, a * d - b * c
        disc = np.sqrt((tr * tr / 4 - det).astype(complex))
        s = np.sqrt(np.stack([tr / 2 + disc, tr / 2 - disc], axis=1))
        ev = np.concatenate([s, -s], axis=1)
    else:
        ev = np.linalg.eigvals(A)
    ev = np.sort(ev, axis=1)
    norm2 = np.sqrt(np.maximum(np.linalg.eigvalsh(np.swapaxes(A, 1, 2) @ A)[:, -1], 0.0))
    radius = (np.sqrt(EPS) * np.maximum(1.0, norm2))[:, None]
    gap = np.abs(ev[:, :, None] - ev[:, None, :]) + np.diag(np.full(N, np.inf))[None]
    mu = np.where(np.abs(ev.imag) <= radius, ev.real + 0j, ev)
    mu = np.where(np.abs(mu.real) <= radius, 1j * mu.imag, mu)
    tested = mu.imag >= 0
    for p in np.flatnonzero((gap <= radius[:, :, None]).any(axis=(1, 2))):
        lams = cluster_means(ev[p].tolist(), float(radius[p, 0]))
        mu[p] = lams + [lams[0]] * (N - len(lams))
        tested[p] = True
    if pair:
        tested &= ~((mu.imag == 0) & (mu.real < 0))
    r, k = np.nonzero(tested)
    sv = np.empty((len(r), N))
    real = (mu[r, k].imag == 0) if real_svd else np.zeros(len(r), bool)
    for sel, kind in ((real, float), (~real, complex)):
        if sel.any():
            lam = mu[r[sel], k[sel]].real if kind is float else mu[r[sel], k[sel]]
            M = np.concatenate([lam[:, None, None] * np.eye(N) - A[r[sel]], B[r[sel]].astype(kind)], axis=2)
            sv[sel] = np.linalg.svd(M, compute_uv=False)
    tol = max(N, N + m) * EPS * np.maximum(sv.max(axis=1), EPS)
    ratio, smin = np.full(mu.shape, np.inf), np.zeros(mu.shape)
    ratio[r, k], smin[r, k] = sv[:, N - 1] / tol, sv[:, N - 1]
    return smin[np.arange(P), np.argmin(ratio, axis=1)]


def shortcuts(model, Q: np.ndarray, repeat: int, sweep_s: float, total: int, k_rate: float) -> list[str]:
    """The table of ``--shortcuts``: each variant's time against armrank's PBH margin on the grid's ``(A0, B0)``, the
    printed digits it changes, and the sweep's ratio to the kernel if it took the shortcut (its time minus the saving)."""
    from armrank.core.analysis.pipeline import Arm, choose_io
    from armrank.core.analysis.request import Request
    from armrank.core.operating.point import held_inputs
    from armrank.core.sweep import batch
    from armrank.reports.sweep import rounded

    io = choose_io(Request("planar-chain", n=2), Arm(model, None, None))
    st = model.eval_batch(Q)
    U, _ = held_inputs(model, st.X, io)
    A, B = batch.assemble_stack(*batch.reference_blocks(st, U, io.input_map(model)))
    assert not A[:, 2:, 2:].any(), "the shortcuts need A22 = 0"

    def best(f):
        ts = []
        for _ in range(repeat):
            t = time.perf_counter()
            out = f()
            ts.append(time.perf_counter() - t)
        return out, min(ts)

    from armrank.core.sweep.roundoff import pbh_error, to_quanta

    u = pbh_error(A, B, False)
    base, tb = best(lambda: batch.pbh_margins(A, B, shortcuts=False))
    assert np.array_equal(base, pbh_variant(A, B)), "the copy of pbh_margins drifted"
    now, tn = best(lambda: batch.pbh_margins(A, B))
    rb = rounded(to_quanta(base, u))  # the grid file's digits (the absolute rule, then 12 significant digits)

    def row(name, out, t):
        moved = int(np.count_nonzero(rounded(to_quanta(out, u)) != rb))
        rel = float(np.max(np.abs(out - base) / np.where(base > 0, base, 1.0)))
        return f"| {name} | {t / total * 1e6:.2f} | {moved} of {total} | {rel:.1e} | {total / (sweep_s - tn + t) / k_rate:.3f} |"

    rows = ["| PBH margin computed | us / point (best of repeat) | written margins changed | largest relative change | "
            "sweep / kernel with it |", "|---|---|---|---|---|",
            row("general path (4 x 4 `eigvals`, complex SVD at every tested eigenvalue; `shortcuts=False`)", base, tb),
            row("as armrank now does (`pbh_margins`: the three below where `A22 = 0` and the eigenvalues are apart)", now, tn)]
    for name, kw in (("eigenvalues +-sqrt(eig(A21)), 2 x 2 closed form", {"closed_eig": True}),
                     ("a real SVD where the shift is real", {"real_svd": True}),
                     ("one SVD per real pair +-lambda", {"pair": True}),
                     ("all three, at every point", {"closed_eig": True, "real_svd": True, "pair": True})):
        out, t = best(lambda kw=kw: pbh_variant(A, B, **kw))
        rows.append(row(name, out, t))
    return rows


def _grid(k: int) -> np.ndarray:
    v = np.linspace(-np.pi, np.pi, k)
    return np.stack(np.meshgrid(v, v, indexing="ij"), axis=-1).reshape(-1, 2)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grid", type=int, default=181)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--load", action="store_true", help="one nice -n 10 busy loop per core beside the run")
    ap.add_argument("--whole", action="store_true", help="also time the whole armrank sweep process (-o .json and .npz)")
    ap.add_argument("--million", action="store_true", help="also time the whole process of a 1000 x 1000 grid (-o .npz)")
    ap.add_argument("--shortcuts", action="store_true", help="also measure the PBH shortcuts against the general path")
    ap.add_argument("--md", default=None)
    a = ap.parse_args(argv)

    from armrank.core.analysis.request import Request
    from armrank.core.sweep.grid import SweepOptions
    from armrank.core.sweep.models import model_for
    from armrank.core.sweep.run import run_sweep

    req = Request("planar-chain", n=2)
    model = model_for(req)
    params = {str(k): float(v) for k, v in model.param_values().items()}
    opts = SweepOptions(techniques=("reference",), metrics=("controllability",), staircase="unclear")  # as `armrank sweep`
    every = SweepOptions(techniques=("reference",), metrics=("controllability",), staircase="every")  # a staircase per point
    overs = [f"q1=-pi:pi:{a.grid}", f"q2=-pi:pi:{a.grid}"]
    total = a.grid * a.grid
    Q = _grid(a.grid)
    run_sweep(req, ["q1=0,1"], opts, model=model)  # start-up: the model's batched kernels compiled
    kernel(Q[:10], params)
    lines = [f"machine: {platform.machine()}, {os.cpu_count()} cores (shared), Python {platform.python_version()}, numpy "
             f"{np.__version__}, OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}; grid {a.grid} x {a.grid} = "
             f"{total} points; median of {a.repeat} alternating runs", ""]
    exe = os.path.join(os.path.dirname(sys.executable), "armrank")

    def whole_run(k: int, out: str) -> tuple[float, int, float]:
        """The whole `armrank sweep` process over a k x k grid writing ``out``: its median wall time, the file's size
        and the median CPU time (user + system) of the process, which a shared machine's load changes far less."""
        import resource

        with tempfile.TemporaryDirectory() as d:
            cmd = [exe, "sweep", "planar-chain", "--n", "2", "--over", f"q1=-pi:pi:{k}", "--over", f"q2=-pi:pi:{k}",
                   "--technique", "reference", "--metric", "controllability", "-o", os.path.join(d, out)]
            ws, cs = [], []
            for _ in range(a.repeat if k <= 400 else 1):
                r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
                t = time.perf_counter()
                subprocess.run(cmd, check=True, capture_output=True)
                ws.append(time.perf_counter() - t)
                r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
                cs.append(r1.ru_utime - r0.ru_utime + r1.ru_stime - r0.ru_stime)
            return statistics.median(ws), os.path.getsize(os.path.join(d, out)), statistics.median(cs)

    with busy(None if a.load else 0) as loops:
        tk, ta, te = [], [], []
        res = None
        for _ in range(a.repeat):
            t = time.perf_counter()
            sig = kernel(Q, params)
            tk.append(time.perf_counter() - t)
            for o, times in ((every, te), (opts, ta)):
                res = None  # the previous run's points freed first, as in one `armrank sweep` process
                gc.collect()
                t = time.perf_counter()
                res = run_sweep(req, overs, opts if o is opts else every, model=model)
                times.append(time.perf_counter() - t)
        assert res is not None
        assert res.done == total
        mine = np.array([p.techniques["reference"].controllability.sigma_min for p in res.points])  # type: ignore[union-attr]
        methods = sorted({p.techniques["reference"].controllability.method for p in res.points})  # type: ignore[union-attr]
        wholes = [(out, whole_run(a.grid, out)) for out in ("grid.json", "grid.npz")] if a.whole else []
        million = whole_run(1000, "grid.npz") if a.million else None
        load = describe(loops)
    k_rate, a_rate, e_rate = total / statistics.median(tk), total / statistics.median(ta), total / statistics.median(te)
    rel = float(np.max(np.abs(mine - sig) / np.abs(sig)))
    ratio = a_rate / k_rate
    lines += ["| what | median (s) | points/s | / kernel |", "|---|---|---|---|",
              f"| numpy kernel (closed-form W, dX/dq; A, B; Kalman sigma_min; batched) | {statistics.median(tk):.3f} | "
              f"{k_rate:,.0f} | 1 |",
              f"| armrank `run_sweep`, a staircase at every point (`staircase=\"every\"`, the old path), past start-up | "
              f"{statistics.median(te):.3f} | {e_rate:,.0f} | {e_rate / k_rate:.3f} |",
              f"| armrank `run_sweep` as `armrank sweep` runs it (decided in batch: Kalman sigma_min, PBH margin, verdict by "
              f"the Kalman bound, staircase where unclear), past start-up | {statistics.median(ta):.3f} | {a_rate:,.0f} | "
              f"{ratio:.3f} |"]
    for out, (w, size, c) in wholes:
        lines.append(f"| whole `armrank sweep planar-chain --n 2 ... -o {out}` process ({size / 1e6:.2f} MB; CPU {c:.2f} s) | "
                     f"{w:.2f} | {total / w:,.0f} | {total / w / k_rate:.3f} |")
    if million is not None:
        lines.append(f"| whole `armrank sweep ... --over q1=-pi:pi:1000 --over q2=-pi:pi:1000 -o grid.npz` process, "
                     f"10^6 points ({million[1] / 1e6:.1f} MB; CPU {million[2]:.1f} s) | {million[0]:.1f} | "
                     f"{1e6 / million[0]:,.0f} | {1e6 / million[0] / k_rate:.3f} |")
    lines += ["", f"Kalman sigma_min, armrank against the kernel: largest relative difference {rel:.1e}; how the verdicts "
              f"were decided: {', '.join(methods)}",
              f"armrank / kernel points/s: **{ratio:.3f}** (target >= {TARGET:.2f}: "
              f"{'met' if ratio >= TARGET else f'missed by {TARGET / ratio:.1f}x'})", "", load]
    if a.shortcuts:
        with busy(None if a.load else 0):
            lines += ["", *shortcuts(model, Q, a.repeat, statistics.median(ta), total, k_rate)]
    text = "\n".join(lines) + "\n"
    print(text)
    if a.md:
        with open(a.md, "w") as f:
            f.write(text)


if __name__ == "__main__":
    main()
