"""The Model tab's text: the symbolic W, V, X (and F) of eq. 1, or a numeric chain's W and X at the operating point.

Each comes in two parts (:func:`model_parts`): the heading, prose that wraps to the screen, and the matrices,
drawn unwrapped (a matrix row is never broken) in a pane that scrolls sideways with the keys of :data:`SCROLL_KEYS`."""

from __future__ import annotations

from typing import Any

from rich.text import Text

SCROLL_KEYS = "tab, then arrows scroll; ctrl+pageup / ctrl+pagedown a page sideways"  # the pane's keys


def model_text(a: Any, digits: int) -> Text:
    """The model of the analysis ``a`` in one text: the heading, then the matrices (:func:`model_parts`)."""
    head, body, notes = model_parts(a, digits)
    return Text("\n").join([head, body, notes])


def model_parts(a: Any, digits: int) -> tuple[Text, Text, Text]:
    """The heading (the model's source, eq. 1, the joints), the matrices and the notes of the analysis ``a``,
    a numeric chain's numbers to ``digits`` significant digits: the heading and the notes are prose that wraps,
    the matrices are never wrapped."""
    m = a.model
    if not m.symbolic:
        return numeric_model_parts(a, digits)
    import sympy as sp

    head = Text()
    head.append(f"{m.name}: {m.source}\n", style="bold")
    head.append("W(z1) z2' + V(z1, z2) z2 + X(z1) = u   (eq. 1)   joints: " +
                ", ".join(f"z1_{i + 1} = {lab}" for i, lab in enumerate(m.joint_labels or [f"q{i + 1}" for i in range(m.n)])) + "\n")
    head.append(SCROLL_KEYS, style="dim")
    t = Text()
    for name, M in (("W", m.W), ("V", m.V), ("X", m.X)):
        t.append(f"{name} =\n", style="bold")
        try:
            t.append(sp.pretty(M, use_unicode=True, wrap_line=False) + "\n\n")
        except Exception:  # noqa: BLE001 - pretty printing is cosmetic; fall back to str
            t.append(str(M) + "\n\n")
    if m.friction is not None:
        t.append("F =\n", style="bold")
        t.append(sp.pretty(m.friction, use_unicode=True, wrap_line=False) + "\n\n")
    return head, t, _notes(m.notes)


def numeric_model_parts(a: Any, digits: int) -> tuple[Text, Text, Text]:
    """A numeric chain (URDF) has no symbolic W, V, X: its joints, and W, X at the operating point."""
    from armrank.reports.terminal import matrix_text

    m, ev = a.model, a.model.eval(a.point.q)
    head = Text()
    head.append(f"{m.name}: {m.source}\n", style="bold")
    head.append("numeric model (no symbolic terms): W and X at the operating point, where z2 = 0\n")
    head.append(SCROLL_KEYS, style="dim")
    t = Text()
    for i, lab in enumerate(m.joint_labels or []):
        t.append(f"  z1_{i + 1} = {lab}\n")
    t.append("\nW(q0) =\n", style="bold")
    t.append_text(matrix_text(ev.W, digits))
    t.append("\n\nX(q0) =\n", style="bold")
    t.append_text(matrix_text(ev.X.reshape(-1, 1), digits))
    t.append("\n")
    return head, t, _notes(m.notes)


def _notes(notes: list[str] | None) -> Text:
    t = Text()
    if notes:
        t.append("notes\n", style="bold")
        for n in notes:
            t.append("• " + n + "\n")
    return t
