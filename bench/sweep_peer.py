"""Sweep throughput against the peer a user would write, and whole-process start-up ratios.

The peer: a Python loop over the grid with Pinocchio's ``computeABADerivatives`` (A0 = [[0, I],
[ddq/dq, ddq/dv]], B0 = [0; M^-1] at the input that holds the point), the tip frame's Jacobian for
D0 = [J 0], and numpy SVD ranks and margins: the Kalman sigma_min of C0 and O0 (eqs. 6-7), the PBH
margin at each eigenvalue of A0, and sigma_min(J) (theorem LEL).  armrank: ``run_sweep`` of the
reference technique with the same metrics, one worker, in the same process.  Both are timed in the
same process, alternately, best of ``--repeat``: the machine is shared, so read the ratios.

    python bench/sweep_peer.py [--grid 41] [--chain6 21] [--panda 21] [--repeat 2] [--startup] [--md out.md]
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import sys
import tempfile
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np


def peer_sweep(path: str, Q: np.ndarray, tip_frame: str = "tip", rows: tuple[int, ...] = (0, 2), lock: tuple[str, ...] = (),
               friction: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """The user's loop: Pinocchio linearization and numpy margins, point by point (``lock``: joints held at 0,
    as armrank locks the joints off the chain; ``friction``: the URDF damping, which ABA leaves out)."""
    import pinocchio as pin

    model = pin.buildModelFromUrdf(path)
    if lock:
        model = pin.buildReducedModel(model, [model.getJointId(j) for j in lock], pin.neutral(model))
    data = model.createData()
    tip = model.getFrameId(tip_frame)
    n = model.nv
    F = np.zeros((n, n)) if friction is None else friction
    N = 2 * n
    out = {k: np.empty(len(Q)) for k in ("ctrb_sigma_min", "ctrb_pbh", "obsv_sigma_min", "obsv_pbh", "obsv_pbh_min", "lel_sigma_min")}
    ranks = {k: np.empty(len(Q), dtype=int) for k in ("ctrb_rank", "obsv_rank")}
    v0 = np.zeros(n)
    for p, q in enumerate(Q):
        tau = pin.rnea(model, data, q, v0, v0)  # the input that holds the arm at q
        pin.computeABADerivatives(model, data, q, v0, tau)
        Minv = np.triu(data.Minv) + np.triu(data.Minv, 1).T
        A = np.block([[np.zeros((n, n)), np.eye(n)], [data.ddq_dq, data.ddq_dv - Minv @ F]])
        B = np.vstack([np.zeros((n, n)), Minv])
        J = pin.computeFrameJacobian(model, data, q, tip, pin.LOCAL_WORLD_ALIGNED)[list(rows), :n]
        D = np.hstack([J, np.zeros_like(J)])
        C = np.hstack([np.linalg.matrix_power(A, k) @ B for k in range(N)])
        O = np.vstack([D @ np.linalg.matrix_power(A, k) for k in range(N)])
        sc, so = np.linalg.svd(C, compute_uv=False), np.linalg.svd(O, compute_uv=False)
        out["ctrb_sigma_min"][p], out["obsv_sigma_min"][p] = sc[N - 1], so[N - 1]
        ranks["ctrb_rank"][p], ranks["obsv_rank"][p] = np.linalg.matrix_rank(C), np.linalg.matrix_rank(O)
        lam = np.linalg.eigvals(A)
        out["ctrb_pbh"][p] = pbh_margin([np.hstack([A - s * np.eye(N), B]) for s in lam], N)
        out["obsv_pbh"][p] = pbh_margin([np.vstack([A - s * np.eye(N), D]) for s in lam], N)
        out["obsv_pbh_min"][p] = min(np.linalg.svd(np.vstack([A - s * np.eye(N), D]), compute_uv=False)[N - 1] for s in lam)
        out["lel_sigma_min"][p] = np.linalg.svd(J, compute_uv=False).min()
    return {**out, **ranks}


def pbh_margin(mats: list[np.ndarray], N: int) -> float:
    """sigma_min of ``[s I - A, B]`` at the eigenvalue where it is smallest against its tolerance
    ``max(shape) eps |.|_2`` (the PBH margin armrank reports; the plain minimum is recorded beside it)."""
    eps = np.finfo(float).eps
    best, ratio = 0.0, np.inf
    for M in mats:
        sv = np.linalg.svd(M, compute_uv=False)
        tol = max(M.shape) * eps * max(sv.max(), eps)
        if sv[N - 1] / tol < ratio:
            best, ratio = sv[N - 1], sv[N - 1] / tol
    return float(best)


def armrank_sweep(path: str, overs: list[str], tip: str | None = None, at: str = "origin") -> dict[str, np.ndarray]:
    from armrank.core.analysis.request import Request
    from armrank.core.sweep.grid import SweepOptions
    from armrank.core.sweep.run import run_sweep

    res = run_sweep(Request(path, tip=tip, sensed="ee", at=at), overs, SweepOptions(techniques=("reference",)), workers=1)
    g = {k: res.grid(k, "reference").ravel() for k in ("ctrb_sigma_min", "ctrb_pbh", "obsv_sigma_min", "obsv_pbh",
                                                        "ctrb_rank", "obsv_rank")}
    g["lel_sigma_min"] = res.grid("lel_sigma_min").ravel()
    return g


def grid_points(n: int, axes: dict[int, int]) -> tuple[list[str], np.ndarray]:
    """``--over`` texts and the C-order grid of configurations (other joints at 0)."""
    overs = [f"q{j + 1}=-pi:pi:{k}" for j, k in axes.items()]
    vals = [np.linspace(-np.pi, np.pi, k) for k in axes.values()]
    mesh = np.meshgrid(*vals, indexing="ij")
    Q = np.zeros((mesh[0].size, n))
    for (j, _), m in zip(axes.items(), mesh, strict=True):
        Q[:, j] = m.ravel()
    return overs, Q


def agreement(a: dict, b: dict, key: str) -> str:
    """Largest relative difference where the margin is above 1e-8 of its largest value, and how many points that is."""
    x, y = a[key], b[key]
    big = np.abs(x) > 1e-8 * np.abs(x).max()
    rel = np.abs(x[big] - y[big]) / np.abs(x[big])
    return f"{rel.max():.1e} ({big.sum()} pts)"


def compare(label: str, n: int, axes: dict[int, int], repeat: int, lines: list[str]) -> None:
    from armrank.core.arms.urdf import planar_chain_urdf

    path = os.path.join(tempfile.mkdtemp(prefix="armrank-bench-"), f"chain{n}.urdf")
    with open(path, "w") as f:
        f.write(planar_chain_urdf(n, joint_type="revolute"))  # revolute: nq = nv in Pinocchio (continuous joints are cos, sin)
    overs, Q = grid_points(n, axes)
    armrank_sweep(path, ["q1=0,1"])  # import, model build: once per process, not timed
    peer_sweep(path, Q[:2])
    t_a, t_p = [], []
    for _ in range(repeat):
        t = time.perf_counter()
        ours = armrank_sweep(path, overs)
        t_a.append(time.perf_counter() - t)
        t = time.perf_counter()
        theirs = peer_sweep(path, Q)
        t_p.append(time.perf_counter() - t)
    _row(label, " x ".join(map(str, axes.values())), ours, theirs, t_a, t_p, lines)


def compare_panda(k: int, repeat: int, lines: list[str]) -> None:
    """The Panda of example-robot-data, tip panda_hand_tcp, fingers locked; grid q2 x q4 over their limits, the
    other joints at a working pose."""
    from armrank.core.arms.urdf import example_urdf, load_urdf

    path = example_urdf("panda_description/urdf/panda.urdf")
    if path is None:
        lines.append("| Panda (example-robot-data) | not run: example-robot-data is not installed | | | | | | | | | | |")
        return
    pose = np.array([0.1, -0.5, 0.2, -2.0, 0.1, 1.5, 0.7])
    q2, q4 = np.linspace(-1.7, 1.7, k), np.linspace(-3.0, -0.1, k)
    overs = [f"q2={','.join(repr(float(v)) for v in q2)}", f"q4={','.join(repr(float(v)) for v in q4)}"]
    at = "q=" + ",".join(repr(float(v)) for v in pose)
    mesh = np.meshgrid(q2, q4, indexing="ij")
    Q = np.tile(pose, (k * k, 1))
    Q[:, 1], Q[:, 3] = mesh[0].ravel(), mesh[1].ravel()
    m = load_urdf(path, tip="panda_hand_tcp")
    F = np.diag([j.friction for j in m.joints])
    lock = ("panda_finger_joint1", "panda_finger_joint2")
    args = dict(tip_frame="panda_hand_tcp", rows=(0, 1, 2), lock=lock, friction=F)
    armrank_sweep(path, ["q1=0,1"], tip="panda_hand_tcp", at=at)
    peer_sweep(path, Q[:2], **args)
    t_a, t_p = [], []
    for _ in range(repeat):
        t = time.perf_counter()
        ours = armrank_sweep(path, overs, tip="panda_hand_tcp", at=at)
        t_a.append(time.perf_counter() - t)
        t = time.perf_counter()
        theirs = peer_sweep(path, Q, **args)
        t_p.append(time.perf_counter() - t)
    _row("Panda (example-robot-data), hand TCP measured, q2 x q4", f"{k} x {k}", ours, theirs, t_a, t_p, lines)


def _row(label: str, grid: str, ours: dict, theirs: dict, t_a: list[float], t_p: list[float], lines: list[str]) -> None:
    P = len(ours["ctrb_pbh"])
    ra, rp = P / min(t_a), P / min(t_p)
    keys = ("ctrb_pbh", "obsv_pbh", "ctrb_sigma_min", "obsv_sigma_min", "lel_sigma_min")
    same_rank = {k: int(np.sum(ours[k] == theirs[k])) for k in ("ctrb_rank", "obsv_rank")}
    lines.append(f"| {label} | {grid} = {P} | {ra:.0f} | {rp:.0f} | {ra / rp:.1f}x | "
                 + " | ".join(agreement(ours, theirs, k) for k in keys)
                 + f" | {same_rank['ctrb_rank']}, {same_rank['obsv_rank']} of {P} | "
                 + f"{agreement(ours, {'obsv_pbh': theirs['obsv_pbh_min']}, 'obsv_pbh')} |")


def whole_process(cmd: list[str], repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True)
        best = min(best, time.perf_counter() - t)
    return best


def startup(repeat: int, lines: list[str]) -> None:
    bindir = os.path.dirname(sys.executable)
    arm, py = os.path.join(bindir, "armrank"), sys.executable
    out = tempfile.mkdtemp(prefix="armrank-bench-")
    a = whole_process([arm, "analyze", "scara"], repeat)
    b = whole_process([py, "-c", "import numpy, sympy"], repeat)
    lines.append(f"| `armrank analyze scara` vs `python -c 'import numpy, sympy'` | {a:.2f} s vs {b:.2f} s | {a / b:.2f}x | <= 1.5x |")
    pdf = whole_process([arm, "report", "scara", "two-link", "-o", os.path.join(out, "paper.pdf")], repeat)
    five = whole_process([arm, "report", "scara", "two-link"] + [a for f in ("json", "html", "md", "tex", "pdf")
                                                                  for a in ("-o", os.path.join(out, f"paper.{f}"))], repeat)
    lines.append(f"| `make report`'s one call (five formats) vs `armrank report scara two-link -o paper.pdf` | "
                 f"{five:.2f} s vs {pdf:.2f} s | {five / pdf:.2f}x | <= 1.3x |")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grid", type=int, default=41, help="points per axis of the 2R grid (q1 x q2)")
    ap.add_argument("--chain6", type=int, default=21, help="points per axis of the 6-link grid (q2 x q4); 0 skips it")
    ap.add_argument("--panda", type=int, default=21, help="points per axis of the Panda grid (q2 x q4); 0 skips it")
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--startup", action="store_true", help="also the whole-process ratios (analyze, report)")
    ap.add_argument("--md", default=None, help="write the tables to this markdown file")
    a = ap.parse_args(argv)
    import pinocchio

    lines = [f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, Pinocchio "
             f"{pinocchio.__version__}, load average {os.getloadavg()[0]:.2f} at the start; best of {a.repeat}, alternating", "",
             "| arm | grid | armrank points/s | Pinocchio loop points/s | ratio | ctrb PBH | obsv PBH | ctrb sigma_min | "
             "obsv sigma_min | LEL sigma_min | same Kalman ranks (ctrb, obsv) | obsv PBH vs the plain minimum over eigenvalues |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    compare("planar 2R (URDF), tip measured", 2, {0: a.grid, 1: a.grid}, a.repeat, lines)
    if a.chain6:
        compare("planar 6-link chain (URDF), tip measured", 6, {1: a.chain6, 3: a.chain6}, a.repeat, lines)
    if a.panda:
        compare_panda(a.panda, a.repeat, lines)
    if a.startup:
        lines += ["", "| whole process | best times | ratio | target |", "|---|---|---|---|"]
        startup(a.repeat + 1, lines)
    lines.append(f"\nload average {os.getloadavg()[0]:.2f} at the end")
    text = "\n".join(lines) + "\n"
    print(text)
    if a.md:
        with open(a.md, "w") as f:
            f.write(text)


if __name__ == "__main__":
    sys.exit(main())
