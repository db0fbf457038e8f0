"""Symbolic derivatives of the derivation's sums, built as ``sympy.diff`` builds them, without its machinery.

``sympy.diff`` goes through ``Derivative`` and a dispatch per node; the entries of ``W``, ``X`` and the tip are sums
of products of numbers, symbols, polynomial sums and ``sin``/``cos`` of linear arguments, whose derivative is the
sum rule (``Add._eval_derivative``: the ``Add`` of the terms' derivatives) over the product rule
(``Mul._eval_derivative_n_times``, Leibniz's rule: for each factor holding the variable, the ``Mul`` of the factors
with that one differentiated; the ``Add`` of those), with ``d sin(a) = cos(a) a'`` and ``d cos(a) = -sin(a) a'`` for a linear
``a``.  :func:`derivative` follows those rules to the same expression (srepr; tests/test_geometry.py) and hands any
other factor to sympy's ``diff``.
"""

from __future__ import annotations

import sympy as sp


def trig_linear(t: sp.Expr, x: sp.Symbol) -> sp.Expr | None:
    """``d t / d x`` for ``t = sin(a)`` or ``cos(a)`` with ``a`` a sum of numbers times symbols and constants: the
    chain rule's ``cos(a) a'`` or ``-sin(a) a'`` with ``a'`` read off the sum, the expression ``sympy.diff`` builds;
    ``None`` for any other ``t`` (the caller differentiates)."""
    if not isinstance(t, (sp.sin, sp.cos)):
        return None
    slope = sp.S.Zero
    for term in sp.Add.make_args(t.args[0]):
        c, s = term.as_coeff_Mul()
        if s == x:
            slope += c
        elif x in s.free_symbols:
            return None
    if slope == 0:
        return sp.S.Zero
    return slope * sp.cos(t.args[0]) if isinstance(t, sp.sin) else -slope * sp.sin(t.args[0])


def _factor(f: sp.Expr, x: sp.Symbol) -> sp.Expr:
    if f == x:
        return sp.S.One
    if x not in f.free_symbols:
        return sp.S.Zero
    d = trig_linear(f, x)
    return sp.diff(f, x) if d is None else d


def _term(t: sp.Expr, x: sp.Symbol) -> sp.Expr:
    if not isinstance(t, sp.Mul):
        return _factor(t, x)
    args = t.args
    terms = []
    for i, f in enumerate(args):
        d = _factor(f, x)
        if d:
            terms.append(sp.Mul(*args[:i], d, *args[i + 1:]))
    return sp.Add(*terms)


def derivative(e: sp.Expr, x: sp.Symbol) -> sp.Expr:
    """``sympy.diff(e, x)``, the same expression, by the sum and product rules (module docstring)."""
    if x not in e.free_symbols:
        return sp.S.Zero
    if isinstance(e, sp.Add):
        return sp.Add(*[_term(t, x) for t in e.args])
    return _term(e, x)


def jacobian(M: sp.Matrix, q: list[sp.Symbol]) -> sp.Matrix:
    """``M.jacobian(q)`` for a column (or row) ``M``, entry by entry with :func:`derivative`."""
    entries = list(M)
    return sp.Matrix(len(entries), len(q), lambda i, j: derivative(entries[i], q[j]))
