"""The Model tab's text: the symbolic W, V, X (and F) of eq. 1, or a numeric chain's W and X at the operating point."""

from __future__ import annotations

from typing import Any

from rich.text import Text


def model_text(a: Any, digits: int) -> Text:
    """The model of the analysis ``a``, its numbers (a numeric chain's) to ``digits`` significant digits."""
    m = a.model
    if not m.symbolic:
        return numeric_model_text(a, digits)
    import sympy as sp

    t = Text()
    t.append(f"{m.name}: {m.source}\n", style="bold")
    t.append("W(z1) z2' + V(z1, z2) z2 + X(z1) = u   (eq. 1)   joints: " +
             ", ".join(f"z1_{i + 1} = {lab}" for i, lab in enumerate(m.joint_labels or [f"q{i + 1}" for i in range(m.n)])) + "\n\n")
    for name, M in (("W", m.W), ("V", m.V), ("X", m.X)):
        t.append(f"{name} =\n", style="bold")
        try:
            t.append(sp.pretty(M, use_unicode=True, wrap_line=False) + "\n\n")
        except Exception:  # noqa: BLE001 - pretty printing is cosmetic; fall back to str
            t.append(str(M) + "\n\n")
    if m.friction is not None:
        t.append("F =\n", style="bold")
        t.append(sp.pretty(m.friction, use_unicode=True, wrap_line=False) + "\n\n")
    _notes(t, m.notes)
    return t


def numeric_model_text(a: Any, digits: int) -> Text:
    """A numeric chain (URDF) has no symbolic W, V, X: its joints, and W, X at the operating point."""
    from armrank.reports.terminal import matrix_text

    m, ev = a.model, a.model.eval(a.point.q)
    t = Text()
    t.append(f"{m.name}: {m.source}\n", style="bold")
    t.append("numeric model (no symbolic terms): W and X at the operating point, where z2 = 0\n\n")
    for i, lab in enumerate(m.joint_labels or []):
        t.append(f"  z1_{i + 1} = {lab}\n")
    t.append("\nW(q0) =\n", style="bold")
    t.append_text(matrix_text(ev.W, digits))
    t.append("\n\nX(q0) =\n", style="bold")
    t.append_text(matrix_text(ev.X.reshape(-1, 1), digits))
    t.append("\n\n")
    _notes(t, m.notes)
    return t


def _notes(t: Text, notes: list[str] | None) -> None:
    if notes:
        t.append("notes\n", style="bold")
        for n in notes:
            t.append("• " + n + "\n")
