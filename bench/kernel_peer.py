"""A peer at the hardware's limit: a hand-vectorized numpy kernel of the 2R arm beside armrank's sweep.

The kernel is what one would write for this one arm and this one number, with nothing else: the closed-form
``W(q)`` and ``dX/dq`` of the planar 2R chain (relative angles from hanging down, vertical plane; the
parameters of armrank's ``planar-chain --n 2`` preset, read from its model), the exact linearization at the
input that holds each point (eq. 19: ``A21 = -W^-1 dX/dq``, ``A22 = -W^-1 F``, ``B2 = W^-1``; the held input
makes the acceleration, hence the ``dW`` term, zero), the Kalman matrix ``[B AB A^2B A^3B]`` and its smallest
singular value, all on stacked arrays.  armrank: ``run_sweep`` of ``planar-chain --n 2`` over the same grid
with ``--technique reference --metric controllability`` (which also decides each verdict by the staircase and
records the PBH and staircase margins), one worker, in this process, after a 2-point sweep has built the model
(points/s past start-up).  Alternating runs, the median of ``--repeat``; ``--load`` runs one ``nice -n 10``
busy loop per core beside.  The whole ``armrank sweep ... -o grid.json`` process is timed too.

    python bench/kernel_peer.py [--grid 181] [--repeat 3] [--load] [--md bench/results/kernel_peer.md]
"""

from __future__ import annotations

import argparse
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


def _grid(k: int) -> np.ndarray:
    v = np.linspace(-np.pi, np.pi, k)
    return np.stack(np.meshgrid(v, v, indexing="ij"), axis=-1).reshape(-1, 2)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grid", type=int, default=181)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--load", action="store_true", help="one nice -n 10 busy loop per core beside the run")
    ap.add_argument("--whole", action="store_true", help="also time the whole armrank sweep process (writes the JSON)")
    ap.add_argument("--md", default=None)
    a = ap.parse_args(argv)

    from armrank.core.analysis.request import Request
    from armrank.core.sweep.grid import SweepOptions
    from armrank.core.sweep.models import model_for
    from armrank.core.sweep.run import run_sweep

    req = Request("planar-chain", n=2)
    model = model_for(req)
    params = {str(k): float(v) for k, v in model.param_values().items()}
    opts = SweepOptions(techniques=("reference",), metrics=("controllability",))
    overs = [f"q1=-pi:pi:{a.grid}", f"q2=-pi:pi:{a.grid}"]
    total = a.grid * a.grid
    Q = _grid(a.grid)
    run_sweep(req, ["q1=0,1"], opts, model=model)  # start-up: the model's batched kernels compiled
    kernel(Q[:10], params)
    lines = [f"machine: {platform.machine()}, {os.cpu_count()} cores (shared), Python {platform.python_version()}, numpy "
             f"{np.__version__}, OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}; grid {a.grid} x {a.grid} = "
             f"{total} points; median of {a.repeat} alternating runs", ""]
    with busy(None if a.load else 0) as loops:
        tk, ta = [], []
        for _ in range(a.repeat):
            t = time.perf_counter()
            sig = kernel(Q, params)
            tk.append(time.perf_counter() - t)
            t = time.perf_counter()
            res = run_sweep(req, overs, opts, model=model)
            ta.append(time.perf_counter() - t)
        assert res.done == total
        mine = np.array([p.techniques["reference"].controllability.sigma_min for p in res.points])  # type: ignore[union-attr]
        whole = None
        if a.whole:
            exe = os.path.join(os.path.dirname(sys.executable), "armrank")
            with tempfile.TemporaryDirectory() as d:
                cmd = [exe, "sweep", "planar-chain", "--n", "2", *(x for o in overs for x in ("--over", o)),
                       "--technique", "reference", "--metric", "controllability", "-o", os.path.join(d, "grid.json")]
                ws = []
                for _ in range(a.repeat):
                    t = time.perf_counter()
                    subprocess.run(cmd, check=True, capture_output=True)
                    ws.append(time.perf_counter() - t)
                whole = statistics.median(ws), os.path.getsize(os.path.join(d, "grid.json"))
        load = describe(loops)
    k_rate, a_rate = total / statistics.median(tk), total / statistics.median(ta)
    rel = float(np.max(np.abs(mine - sig) / np.abs(sig)))
    ratio = a_rate / k_rate
    lines += ["| what | median (s) | points/s | / kernel |", "|---|---|---|---|",
              f"| numpy kernel (closed-form W, dX/dq; A, B; Kalman sigma_min; batched) | {statistics.median(tk):.3f} | "
              f"{k_rate:,.0f} | 1 |",
              f"| armrank `run_sweep` (reference, controllability: staircase verdict, Kalman sigma_min, PBH and "
              f"staircase margins), past start-up | {statistics.median(ta):.3f} | {a_rate:,.0f} | {ratio:.3f} |"]
    if whole is not None:
        lines.append(f"| whole `armrank sweep planar-chain --n 2 ... -o grid.json` process ({whole[1] / 1e6:.1f} MB JSON) | "
                     f"{whole[0]:.2f} | {total / whole[0]:,.0f} | {total / whole[0] / k_rate:.3f} |")
    lines += ["", f"Kalman sigma_min, armrank against the kernel: largest relative difference {rel:.1e}",
              f"armrank / kernel points/s: **{ratio:.3f}** (target >= {TARGET:.2f}: "
              f"{'met' if ratio >= TARGET else f'missed by {TARGET / ratio:.1f}x'})", "", load]
    text = "\n".join(lines) + "\n"
    print(text)
    if a.md:
        with open(a.md, "w") as f:
            f.write(text)


if __name__ == "__main__":
    main()
