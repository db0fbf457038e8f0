"""The rank decision in extended precision: a staircase in mpmath at two precisions.

When the double-precision tests disagree or decide close to their tolerance, ``A0, B0`` (or the
dual pair ``A0^T, D0^T``) are evaluated again at ``DIGITS[0]`` and ``DIGITS[1]`` significant digits
and reduced by the orthogonal controllability staircase (the one of SLICOT AB01ND, eqs. 6-7 in
subspace form): at each step the SVD of the current coupling block (``B``, then ``A21``, ``A32``,
...) splits its singular values at ``scale * 10^(-d/2)`` into kept and dropped.

A dimension is **certified** when both precisions give the same dimension, the smallest kept
singular value is the same number at both (within ``10^-(d0/2)`` relative: a true nonzero does not
move with precision) and larger than ``scale * 10^-(d0/2)``, and every dropped one shrinks with
precision like ``10^-d`` (it is below ``scale * 10^-(d - SLACK)`` at each precision ``d``): round-off
shrinks as digits are added, a real coupling does not.  This certifies the pair *as evaluated* (the point
as typed, decimals as the decimals they are); whether the dimension holds for every arm within the
precision of inputs known to 16 digits is decided afterwards, by :mod:`armrank.core.linear.inputs`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # imported where used: a float64 verdict (every numeric chain) never loads mpmath
    import mpmath

DIGITS = (50, 80)  # the two precisions of the re-decision
AGREE = 1e-9  # the float64 and mpmath matrices of one technique must agree to this (relative)
SLACK = 15  # digits a dropped singular value may lose to conditioning and still count as round-off


@dataclass(frozen=True)
class MpStaircase:
    """The staircase of ``(A, B)`` at one precision: controllable dimension, block sizes, the
    smallest kept and largest dropped singular value (``None`` when there is none), the scale
    ``max(|A|_F, |B|_F)`` and the uncontrollable block (rounded to float64: its eigenvalues, the
    uncontrollable modes, are well conditioned there and far cheaper than mpmath's QR)."""

    digits: int
    dim: int
    blocks: tuple[int, ...]
    margin: float | None
    neglected: float | None
    scale: float
    trailing: tuple[tuple[float, ...], ...] = ()

    @property
    def modes(self) -> tuple[complex, ...]:
        import numpy as np

        if not self.trailing:
            return ()
        ev = np.linalg.eigvals(np.array(self.trailing, dtype=float))
        return tuple(sorted((complex(z) for z in ev), key=lambda z: (round(z.real, 12), round(z.imag, 12))))


@dataclass(frozen=True)
class Certificate:
    """The two staircases and whether they certify one dimension (see the module docstring)."""

    runs: tuple[MpStaircase, ...]
    certified: bool
    reason: str
    point: str  # "exact as typed" | "float64 value of q"
    seconds: float = 0.0

    @property
    def dim(self) -> int:
        return self.runs[0].dim

    @property
    def modes(self) -> tuple[complex, ...]:
        return self.runs[-1].modes


def mp_staircase(A: mpmath.matrix, B: mpmath.matrix, digits: int) -> MpStaircase:
    """Orthogonal staircase of ``(A, B)`` at the current mpmath precision (``digits``)."""
    import mpmath
    N, m = A.rows, B.cols
    scale = max(mpmath.mnorm(A, "f"), mpmath.mnorm(B, "f") if m else 0, mpmath.mpf(1) * 10 ** (-digits))
    tol = scale * mpmath.mpf(10) ** (-digits // 2)
    A, B = A.copy(), B.copy()
    kept: list = []
    dropped: list = []
    blocks: list[int] = []
    start, offset = 0, 0
    coupling = B if m else None
    while coupling is not None and offset < N:
        U, S, _ = mpmath.svd_r(coupling, full_matrices=True, compute_uv=True)
        sv = [S[i] for i in range(len(S))]
        r = sum(1 for s in sv if s > tol)
        kept += sv[:r]
        dropped += sv[r:]
        if r == 0:
            break
        T = mpmath.eye(N)
        for i in range(U.rows):
            for j in range(U.cols):
                T[offset + i, offset + j] = U[i, j]
        A = T.T * A * T
        B = T.T * B
        blocks.append(r)
        start, offset = offset, offset + r
        coupling = _block(A, offset, N, start, offset) if offset < N else None
    if m == 0:
        dropped.append(mpmath.mpf(0))
    trailing = tuple(tuple(float(A[i, j]) for j in range(offset, N)) for i in range(offset, N))
    return MpStaircase(digits, offset, tuple(blocks), float(min(kept)) if kept else None,
                       float(max(dropped)) if dropped else None, float(scale), trailing)


def certify(pair_at, point: str, expected=None) -> Certificate:
    """Run the staircase of ``pair_at(d) -> (A, B)`` (mpmath matrices at precision ``d``) at both
    :data:`DIGITS` and judge the split (module docstring).  ``expected``, the float64 pair, guards
    against evaluating a different system: the mpmath pair rounded must match it to ``AGREE``."""
    import time

    import mpmath

    t0 = time.perf_counter()
    runs = []
    mismatch = 0.0
    for d in DIGITS:
        with mpmath.workdps(d):
            A, B = pair_at(d)
            if expected is not None and d == DIGITS[0]:
                mismatch = max(_mismatch(A, expected[0]), _mismatch(B, expected[1]))
            runs.append(mp_staircase(A, B, d))
    ok, reason = judge(runs)
    if mismatch > AGREE:
        ok, reason = False, f"the extended-precision matrices differ from float64's by {mismatch:.3e} (relative)"
    return Certificate(tuple(runs), ok, reason, point, time.perf_counter() - t0)


def judge(runs: list[MpStaircase]) -> tuple[bool, str]:
    """Whether the staircases at increasing precision certify one dimension of the pair as evaluated, and why
    not.  Whether the inputs' own precision (a point typed as a decimal) leaves that dimension standing is
    decided afterwards, by :mod:`armrank.core.linear.inputs`."""
    lo, hi = runs[0], runs[-1]
    if lo.dim != hi.dim:
        return False, f"the dimension moves with precision ({lo.dim} at {lo.digits} digits, {hi.dim} at {hi.digits})"
    for run in runs:
        if run.neglected and run.neglected > run.scale * 10.0 ** (-(run.digits - SLACK)):
            return False, (f"a dropped singular value {run.neglected:.3e} at {run.digits} digits does not shrink like "
                           f"10^-{run.digits} (scale {run.scale:.3e})")
    if lo.margin is not None and hi.margin is not None:
        floor = lo.scale * 10.0 ** (-(lo.digits // 2))
        if lo.margin <= floor or abs(lo.margin - hi.margin) > 10.0 ** (-(lo.digits // 2)) * lo.margin:
            return False, (f"the smallest kept singular value moves with precision ({lo.margin:.3e} at {lo.digits} digits, "
                           f"{hi.margin:.3e} at {hi.digits})")
    return True, ""


def _mismatch(M: mpmath.matrix, F) -> float:
    """Largest entry difference of an mpmath matrix and a float array, relative to max(1, |F|)."""
    import numpy as np

    F = np.asarray(F, dtype=float)
    if F.shape != (M.rows, M.cols):
        return float("inf")
    D = np.array([[float(M[i, j]) for j in range(M.cols)] for i in range(M.rows)]).reshape(F.shape) if F.size else F
    return float(np.abs(D - F).max() / max(1.0, float(np.abs(F).max()))) if F.size else 0.0


def _block(M: mpmath.matrix, r0: int, r1: int, c0: int, c1: int) -> mpmath.matrix:
    import mpmath

    out = mpmath.matrix(r1 - r0, c1 - c0)
    for i in range(r1 - r0):
        for j in range(c1 - c0):
            out[i, j] = M[r0 + i, c0 + j]
    return out
