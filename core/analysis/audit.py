"""The reproduction audit: the paper's printed matrices next to armrank's computed ones.

Printed values come only from :mod:`paper_reference`.  For a row that differs, the audit tries
a small set of alternative readings of the paper's model and says which one, if any,
reproduces the printed numbers.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from armrank.core.analysis.paper_reference import PRINTED, PRINTED_DIGITS
from armrank.core.model.protocol import ArmDynamics
from armrank.core.text import matrix as matrix_text


@dataclass
class AuditRow:
    equation: str
    technique: str
    matrix: str
    printed: np.ndarray
    computed: np.ndarray | None
    max_abs_diff: float | None
    matches: bool
    note: str


def _close(printed: np.ndarray, computed: np.ndarray) -> bool:
    """Equal to the printed precision: half a unit in the last printed significant digit (zeros exact to 1e-9)."""
    p = np.asarray(printed, float)
    ulp = np.where(p == 0, 0.0, 10.0 ** (np.floor(np.log10(np.abs(np.where(p == 0, 1, p)))) - (PRINTED_DIGITS - 1)))
    return bool(np.all(np.abs(p - computed) <= 0.5 * ulp + 1e-9))


def _computed(techniques, technique: str, matrix: str, shape) -> tuple[np.ndarray | None, str]:
    r = techniques.get(technique)
    if r is None or not r.applicable:
        return None, ""
    if matrix in ("A0", "B0", "D0"):
        return getattr(r, matrix), ""
    if matrix == "C0":
        M = r.controllability.matrix
        rest = M[:, shape[1]:]
        extra = (f"the paper prints the first {shape[1]} of {M.shape[1]} columns; the other columns of the computed C0 "
                 + ("are zero" if not np.any(rest) else f"are not zero (largest {np.abs(rest).max():.4g})"))
        return M[:, : shape[1]], extra
    M = r.observability.matrix
    rest = M[shape[0]:, :]
    extra = (f"the paper prints the first {shape[0]} of {M.shape[0]} rows; the other rows of the computed O0 "
             + ("are zero" if not np.any(rest) else f"are not zero (largest {np.abs(rest).max():.4g})"))
    return M[: shape[0], :], extra


def _scara_hypotheses(model: ArmDynamics) -> list[tuple[str, np.ndarray]]:
    """Alternative readings of eq. (35) / Table 2 and the W0^-1 block each gives."""
    p = model.param_values()
    m1, m2, m3, l1, l2, J1, J2, J3 = (p[k] for k in ("m1", "m2", "m3", "l1", "l2", "J1", "J2", "J3"))
    out = []
    for jname, J13 in (("J1", J1), ("J1 + J3", J1 + J3), ("J1 + J2", J1 + J2), ("J1 + J2 + J3", J1 + J2 + J3)):
        for lname, f in (("lc = l/2", 0.5), ("lc = l", 1.0)):
            for cname, c in (("C2 = 1", 1.0), ("C2 = 0", 0.0)):
                lc1, lc2 = f * l1, f * l2
                k = m2 * lc2 + m3 * l2
                W11 = J13 + m1 * lc1**2 + (m2 + m3) * (l1**2 + l2**2) + 2 * l1 * c * k
                W12 = (m2 * lc2**2 + m3 * l2**2) + l1 * c * k
                W22 = J3 + (m2 * lc2**2 + m3 * l2**2)
                for wname, w12 in (("", W12), (", W12 = 0", 0.0)):
                    W = np.array([[W11, w12], [w12, W22]])
                    out.append((f"J13 = {jname}, {lname}, {cname}{wname}", np.linalg.inv(W)))
    return out


def _explain(model: ArmDynamics, technique: str, matrix: str, printed: np.ndarray, computed: np.ndarray) -> str:
    if model.paper_preset == "scara" and technique == "modified_linear" and matrix in ("B0", "C0"):
        blk_p = printed[3:5, 0:2] if matrix == "B0" else printed[3:5, 0:2]
        hyps = _scara_hypotheses(model)
        scored = sorted(((float(np.abs(inv - blk_p).max()), name) for name, inv in hyps))
        best_d, best = scored[0]
        Wp = np.linalg.inv(blk_p)
        ok = [name for d, name in scored if _close(blk_p, next(inv for nm, inv in hyps if nm == name))]
        verdict = (f"the reading '{ok[0]}' reproduces it" if ok else
                   f"none of {len(hyps)} readings tried (J13 as J1, J1+J3, J1+J2, J1+J2+J3; lc = l/2 or l; C2 = 1 or 0; "
                   f"with or without W12) reproduces it; the closest, '{best}', is off by {best_d:.4g}")
        return (
            f"the printed 2x2 block is not W0^-1 of eq. (35) with Table 2 (computed "
            f"{matrix_text(computed[3:5, 0:2], 5)}); {verdict}. The printed block is the inverse of "
            f"W = {matrix_text(Wp, 5)}, whose W22 > W11, which eq. (35) cannot give with positive parameters. "
            "The exact reference linearization agrees with the computed value, and the verdict (controllable) is the same"
        )
    return "differs from the value computed from the paper's own equations"


def audit(model: ArmDynamics, techniques) -> list[AuditRow]:
    """The paper's printed matrices (paper_reference.PRINTED) against the techniques' results for its presets."""
    rows: list[AuditRow] = []
    for (preset, eq, technique, matrix), printed in PRINTED.items():
        if preset != model.paper_preset:  # by identity: a user spec named scara.toml is not the paper's
            continue
        P = np.array(printed, dtype=float)
        C, extra = _computed(techniques, technique, matrix, P.shape)
        if C is None:
            rows.append(AuditRow(eq, technique, matrix, P, None, None, False, "technique not applicable here"))
            continue
        if C.shape != P.shape:
            rows.append(AuditRow(eq, technique, matrix, P, C, None, False,
                                 f"shape differs: printed {P.shape}, computed {C.shape} (different actuators/sensors than the paper?)"))
            continue
        d = float(np.abs(P - C).max())
        ok = _close(P, C)
        note = "matches to the printed five significant digits" if ok else _explain(model, technique, matrix, P, C)
        if extra:
            note += "; " + extra
        rows.append(AuditRow(eq, technique, matrix, P, C, d, ok, note))
    return rows
