"""Determinants of matrices of trigonometric polynomials, without ``Matrix.det`` (for the minors of ``J = dh/dq``).

An entry of ``J`` for a revolute chain is a sum of ``c * 1``, ``c * cos(k . q)``, ``c * sin(k . q)`` with integer
vectors ``k`` and coefficients ``c`` polynomial in the parameters (and the slides of prismatic joints).  Two
exact computations of a minor ``det J[:, cols]`` by the Leibniz formula (``sum_sigma sign(sigma) prod_i
J[i, sigma(i)]``) replace ``sympy.expand(Matrix.det())`` (whose ``dotprodsimp`` and ``expand`` take seconds) and the
``fu.TR8`` that followed it:

- :func:`expanded_term_count`: the number of terms of ``expand(det)`` with the trigonometric functions kept as
  atoms, computed in the polynomial ring ``QQ[parameters, trig atoms]`` (sympy.polys.rings), so the cap on the
  minors' size is checked without building the expression;
- :func:`trig_det`: the determinant as a sum over ``1, cos(k . q), sin(k . q)`` (``k`` up to sign), products
  turned into sums as they are formed (``sin x cos y = (sin(x + y) + sin(x - y)) / 2`` ...), the coefficients in
  ``QQ[parameters]``: the same function as ``TR8(expand(det))``, which is a sum over the same basis.

Both return ``None`` when an entry is not of that form (a float, an irrational number, an argument with a constant
or a non-integer coefficient): the caller then takes sympy's own path.
"""

from __future__ import annotations

from functools import reduce
from itertools import permutations
from math import lcm as ilcm
from typing import Any

Key = tuple[str, tuple[int, ...]]  # ("c", k) for cos(k . q) (k = 0: the constant 1), ("s", k) for sin(k . q)


def _sign(perm: tuple[int, ...]) -> int:
    """The sign of a permutation (by counting inversions)."""
    inv = sum(1 for i in range(len(perm)) for j in range(i + 1, len(perm)) if perm[i] > perm[j])
    return -1 if inv % 2 else 1


def _canonical(kind: str, k: tuple[int, ...]) -> tuple[int, Key | None]:
    """``(sign, key)`` with ``trig(k . q) = sign * trig(key)``, ``k`` made to start positive (``cos`` even,
    ``sin`` odd); ``sin(0) = 0`` gives sign 0."""
    first = next((x for x in k if x != 0), 0)
    if first == 0:
        return (1, ("c", k)) if kind == "c" else (0, None)
    if first > 0:
        return 1, (kind, k)
    return (1 if kind == "c" else -1), (kind, tuple(-x for x in k))


def _argument(arg: Any, q: list) -> tuple[int, ...] | None:
    """The integer vector ``k`` of ``arg = k . q``, or ``None`` (a constant, a non-integer coefficient)."""
    import sympy as sp

    coeffs = sp.Add.make_args(arg)
    k = [0] * len(q)
    index = {s: i for i, s in enumerate(q)}
    for t in coeffs:
        c, s = t.as_coeff_Mul()
        if s not in index or not c.is_Integer:
            return None
        k[index[s]] += int(c)
    return tuple(k)


def _terms(entry: Any, q: list, ring: Any) -> dict[Key, Any] | None:
    """An entry as ``{key: coefficient in the ring}``, or ``None`` when it is not a trigonometric polynomial
    with integer frequencies and coefficients in ``ring`` (``QQ[parameters]``)."""
    import sympy as sp

    out: dict[Key, Any] = {}
    zero = tuple(0 for _ in q)
    for t in sp.Add.make_args(sp.expand(entry)):
        if t == 0:
            continue
        coeff, trig = t.as_independent(sp.sin, sp.cos, as_Add=False)
        key: Key | None
        if trig == 1:
            sign, key = 1, ("c", zero)
        elif isinstance(trig, (sp.sin, sp.cos)):
            k = _argument(trig.args[0], q)
            if k is None:
                return None
            sign, key = _canonical("c" if isinstance(trig, sp.cos) else "s", k)
        else:
            return None
        try:
            c = ring.from_expr(coeff)
        except ValueError:
            return None
        if sign and key is not None:
            out[key] = out.get(key, ring.zero) + sign * c
    return out


def _times(x: dict[Key, Any], y: dict[Key, Any], ring: Any) -> dict[Key, Any]:
    """The product of two trigonometric polynomials by the product-to-sum formulas."""
    half = ring.domain(1, 2)
    out: dict[Key, Any] = {}

    def add(kind: str, k: tuple[int, ...], c: Any) -> None:
        sign, key = _canonical(kind, k)
        if sign and key is not None:
            out[key] = out.get(key, ring.zero) + (c if sign > 0 else -c)

    for (f1, k1), c1 in x.items():
        for (f2, k2), c2 in y.items():
            c = c1 * c2 * half
            plus = tuple(a + b for a, b in zip(k1, k2, strict=True))
            minus = tuple(a - b for a, b in zip(k1, k2, strict=True))
            if f1 == "c" and f2 == "c":  # cos x cos y = (cos(x - y) + cos(x + y)) / 2
                add("c", minus, c)
                add("c", plus, c)
            elif f1 == "s" and f2 == "s":  # sin x sin y = (cos(x - y) - cos(x + y)) / 2
                add("c", minus, c)
                add("c", plus, -c)
            elif f1 == "s":  # sin x cos y = (sin(x + y) + sin(x - y)) / 2
                add("s", plus, c)
                add("s", minus, c)
            else:  # cos x sin y = (sin(x + y) - sin(x - y)) / 2
                add("s", plus, c)
                add("s", minus, -c)
    return {key: c for key, c in out.items() if c}


def _symbols(M: Any) -> list:
    """The free symbols of ``M`` (parameters and joint variables: a slide enters polynomially), in a fixed order."""
    import sympy as sp

    return sorted(M.free_symbols, key=sp.default_sort_key)


def _exact(M: Any) -> bool:
    """No floats in ``M`` (the ring over QQ would turn them into fractions)."""
    import sympy as sp

    return not M.has(sp.Float)


def trig_det(M: Any, q: list) -> Any | None:
    """``det M`` as ``sum_key c_key trig(key)`` (a sympy expression, the trigonometric polynomial reduced to the
    basis ``1, cos(k . q), sin(k . q)``), or ``None`` when an entry is not a trigonometric polynomial in the joint
    variables ``q`` with coefficients polynomial over QQ in the free symbols."""
    import sympy as sp
    from sympy.polys.domains import QQ
    from sympy.polys.rings import ring as poly_ring

    if not _exact(M):
        return None
    ring = poly_ring(_symbols(M) or [sp.Dummy()], QQ)[0]
    m = M.shape[0]
    entries = [[_terms(M[i, j], q, ring) for j in range(m)] for i in range(m)]
    if any(e is None for row in entries for e in row):
        return None
    total: dict[Key, Any] = {}
    for perm in permutations(range(m)):
        prod: dict[Key, Any] = entries[0][perm[0]]  # type: ignore[assignment]  # None excluded above
        for i in range(1, m):
            prod = _times(prod, entries[i][perm[i]], ring)  # type: ignore[arg-type]
        s = _sign(perm)
        for key, c in prod.items():
            total[key] = total.get(key, ring.zero) + (c if s > 0 else -c)
    out = []
    for (kind, k), c in total.items():
        if not c:
            continue
        arg = sp.Add(*(ki * qi for ki, qi in zip(k, q, strict=True)))
        trig = sp.S.One if not any(k) else (sp.cos(arg) if kind == "c" else sp.sin(arg))
        out.append(c.as_expr() * trig)
    return sp.Add(*out)


def expanded_term_count(M: Any, q: list) -> int | None:
    """The number of terms of ``sympy.expand(M.det())`` (``sin``/``cos`` atoms kept, as ``expand`` does; 1 for a
    zero determinant, ``Add.make_args(0)``), by the Leibniz formula in ``QQ[symbols, atoms]``; ``None`` when an
    entry is not a polynomial with rational coefficients in its symbols and trigonometric atoms.  Each row is scaled
    to integer coefficients first (Python integers are faster than sympy's fractions without gmpy2)."""
    import sympy as sp
    from sympy.polys.domains import QQ, ZZ
    from sympy.polys.rings import ring as poly_ring

    if not _exact(M):
        return None
    atoms = sorted(M.atoms(sp.sin, sp.cos), key=sp.default_sort_key)
    ring = poly_ring(_symbols(M) + atoms, QQ)[0]
    integers = ring.clone(domain=ZZ)
    m = M.shape[0]
    try:
        rows = [[ring.from_expr(M[i, j]) for j in range(m)] for i in range(m)]
    except ValueError:
        return None
    P = []  # each row times the lcm of its denominators (det times a nonzero constant: the same terms), over ZZ
    for row in rows:
        scale = reduce(ilcm, (p.clear_denoms()[0] for p in row), 1)
        P.append([(p * scale).set_ring(integers) for p in row])
    det = integers.zero
    for perm in permutations(range(m)):
        prod = integers.one
        for i in range(m):
            prod = prod * P[i][perm[i]]
        det = det + prod if _sign(perm) > 0 else det - prod
    return max(len(det), 1)


def minors_2xn(J: Any, q: list) -> list | None:
    """Every ``2 x 2`` minor of the ``2 x n`` matrix ``J`` (columns in ``itertools.combinations`` order), each as
    ``exact_linearization._minor_2x2`` gives it: ``factor_terms`` of the sum of ``factor_terms(coefficient) * trig``
    over the trigonometric factors (sympy's canonical ``sin``/``cos``, sorted), the same expressions by ``srepr``
    (tests/test_trigpoly.py), computed here in polynomial rings: each entry parsed once (:func:`_terms`), each
    product by :func:`_times`.  When every coefficient is one term (a revolute chain's minors), the outer
    ``factor_terms`` is :func:`lagrange.factored` of the minor as a polynomial in the parameters and one symbol per
    trigonometric factor (``factor_terms`` treats a factor as a base, whatever it is), the factors put back after;
    otherwise sympy's own.  A minor with a zero entry is ``None`` in the list (``_minor_2x2`` declines it too: the
    caller's general path prints it); the list is ``None`` when an entry is not a trigonometric polynomial with
    integer frequencies and coefficients over QQ (the caller takes the minor by minor path)."""
    from itertools import combinations

    import sympy as sp
    from sympy.polys.domains import QQ
    from sympy.polys.rings import PolyRing

    from armrank.core.arms.lagrange import factored

    if J.shape[0] != 2 or not _exact(J):
        return None
    syms = _symbols(J) or [sp.Dummy()]
    ring = PolyRing(syms, QQ)
    n = J.shape[1]
    entries = [[_terms(J[i, j], q, ring) for j in range(n)] for i in range(2)]
    if any(e is None for row in entries for e in row):
        return None
    trig_of: dict[Key, tuple[int, Any]] = {}

    def trig(key: Key) -> tuple[int, Any]:  # sympy's canonical factor of trig(key): sign and atom
        if key not in trig_of:
            kind, k = key
            if not any(k):
                trig_of[key] = (1, sp.S.One)
            else:
                v = (sp.cos if kind == "c" else sp.sin)(sp.Add(*(ki * qi for ki, qi in zip(k, q, strict=True))))
                cf, atom = v.as_independent(sp.sin, sp.cos, as_Add=False)
                trig_of[key] = (int(cf), atom)
        return trig_of[key]

    zero = [[sp.expand(J[i, j]) == 0 for j in range(n)] for i in range(2)]
    minors: list[dict | None] = []
    for a, b in combinations(range(n), 2):
        if zero[0][a] or zero[0][b] or zero[1][a] or zero[1][b]:
            minors.append(None)
            continue
        det = _times(entries[0][a], entries[1][b], ring)  # type: ignore[arg-type]  # None excluded above
        for key, c in _times(entries[0][b], entries[1][a], ring).items():  # type: ignore[arg-type]
            det[key] = det.get(key, ring.zero) - c
        groups: dict = {}
        for key, c in det.items():
            if c:
                sign, atom = trig(key)
                groups[atom] = groups.get(atom, ring.zero) + (c if sign > 0 else -c)
        minors.append({atom: c for atom, c in groups.items() if c})
    atoms = sorted({atom for g in minors if g is not None for atom in g if atom != 1}, key=sp.default_sort_key)
    dummies = {atom: sp.Dummy() for atom in atoms}
    flat_ring = PolyRing(syms + list(dummies.values()), QQ)
    back = {d: atom for atom, d in dummies.items()}
    pad = tuple(0 for _ in atoms)
    out: list = []
    for g in minors:
        if g is None:
            out.append(None)
            continue
        if not all(len(c) == 1 for c in g.values()):
            out.append(sp.factor_terms(sp.Add(*(factored(g[atom]) * atom for atom in sorted(g, key=sp.default_sort_key)))))
            continue
        flat = flat_ring.zero
        for atom, c in g.items():
            p = flat_ring.from_dict({m + pad: v for m, v in c.items()})
            flat += p if atom == 1 else p * flat_ring.from_expr(dummies[atom])
        out.append(factored(flat).xreplace(back) if flat else sp.S.Zero)
    return out
