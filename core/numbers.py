"""Numbers typed by a user: ``0.5``, ``-3e-2``, ``pi/2``, ``2*pi/3``, ``(1+2)/3``, ``0.3**2``.

One small grammar read with :mod:`ast` (never ``eval``): numeric literals, ``pi``, unary ``+``/``-``,
binary ``+ - * /``, parentheses, and ``**`` with a whole exponent of at most :data:`MAX_EXPONENT`
in magnitude.  The text, the number of syntax nodes and the magnitude of every intermediate
result are bounded, so a hostile input (``9**9**9**9``, a long expression) is refused at once.

A :class:`Number` keeps the text as typed, so the same expression can be evaluated again at any
precision (:meth:`Number.mp`): a typed ``pi/2`` stays exactly pi/2 for an extended-precision
rank decision, where its float64 value is only the nearest double.
"""

from __future__ import annotations

import ast
import math
import operator
import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

from armrank.core.errors import InputError

if TYPE_CHECKING:
    import mpmath

MAX_LENGTH = 200  # characters: room for a 60-digit literal and a few operations
MAX_NODES = 100  # syntax nodes
MAX_EXPONENT = 8  # |k| in x**k
MAX_MAGNITUDE = 1e100  # of the value and of every intermediate result
MAX_PHYSICAL = 1e9
"""|x| of a physical parameter (SI: kg, m, kg m^2, m/s^2, friction) in a spec or ``--set``: beyond it float64
linear algebra overflows (LAPACK warns on stdout, SVDs do not converge) long before an arm is that big."""
_LIMIT = f"{MAX_MAGNITUDE:g}".replace("e+", "e")

ALLOWED = ("a number or an expression of numbers and pi with + - * / ( ) and ** with a whole exponent "
           f"up to {MAX_EXPONENT}, e.g. 0.5, -3e-2, pi/2, 2*pi/3")

_BINARY: dict[type, Callable[[Any, Any], Any]] = {ast.Add: operator.add, ast.Sub: operator.sub,
                                                  ast.Mult: operator.mul, ast.Div: operator.truediv}
_NOT_FINITE = ("inf", "infinity", "nan")


class _Refused(Exception):
    """Why an expression is not a number (becomes an :class:`InputError` naming the field)."""


@dataclass(frozen=True)
class Number:
    """A number as typed (``text``, stripped) and its float64 ``value``."""

    text: str
    value: float

    @property
    def exact(self) -> bool:
        """Whether the text names its value exactly: integers, ``pi`` and their arithmetic (``pi/2``, ``1/3``,
        ``2*pi/3``).  A decimal literal (``0.5``, ``1.5707963267948966``, ``3e-2``) is a measurement or a value
        copied from a float: known to one unit in its 16th digit (the rule of :mod:`armrank.core.linear.inputs`)."""
        try:
            tree = _parse(self.text)
        except _Refused:
            return False
        return all(not isinstance(n, ast.Constant) or isinstance(n.value, int) and not isinstance(n.value, bool)
                   for n in ast.walk(tree))

    def mp(self, dps: int = 50) -> mpmath.mpf:
        """The same expression evaluated with mpmath at ``dps`` significant digits (pi and decimal
        literals such as ``0.1`` correct to that precision, not rounded through float64)."""
        import mpmath

        with mpmath.workdps(dps):
            try:
                return +_evaluate(_parse(self.text).body, self.text, _MpArithmetic(mpmath))
            except _Refused as e:  # a Number built by hand from text outside the grammar
                raise ValueError(str(e)) from None


def parse_number(text: str, field: str) -> Number:
    """Read ``text`` as a :class:`Number`; raises ``InputError(field, why, allowed)`` otherwise."""
    if not isinstance(text, str):
        raise InputError(field, f"{text!r} is not a number", ALLOWED)
    s = text.strip()
    try:
        tree = _parse(s)
        value = float(_evaluate(tree.body, s, _FloatArithmetic()))
    except _Refused as e:
        raise InputError(field, str(e), ALLOWED) from None
    return Number(s, value + 0.0)  # no negative zero


def number(text: str, field: str) -> float:
    """The float64 value of ``text`` (:func:`parse_number`)."""
    return parse_number(text, field).value


def looks_like_number(text: str) -> bool:
    """Whether ``text`` is written only with the grammar's characters (digits, ``. e E _``, operators,
    parentheses, spaces and the name ``pi``): a value a user meant as a number, not a word."""
    return bool(_NUMBER_CHARS.fullmatch(text.strip())) and any(c.isdigit() for c in text.replace("pi", "1"))


_NUMBER_CHARS = re.compile(r"(?:[0-9eE._+\-*/() ]|pi)+")


# --- reading ---------------------------------------------------------------------------------
def _parse(s: str) -> ast.Expression:
    if not s:
        raise _Refused("no value given")
    if len(s) > MAX_LENGTH:
        raise _Refused(f"an expression of {len(s)} characters is too long (at most {MAX_LENGTH})")
    if s.lower().lstrip("+-") in _NOT_FINITE:
        raise _Refused(f"{s!r} is not finite")
    try:
        tree = ast.parse(s, mode="eval")
    except (SyntaxError, ValueError, MemoryError, RecursionError):
        raise _Refused(f"{s!r} is not a number") from None
    nodes = sum(1 for _ in ast.walk(tree))
    if nodes > MAX_NODES:
        raise _Refused(f"{s!r} is too complex ({nodes} syntax nodes, at most {MAX_NODES})")
    return tree


def _evaluate(node: ast.AST, s: str, ar: _Arithmetic):
    """Evaluate the whitelisted tree bottom-up, checking every intermediate magnitude."""
    if isinstance(node, ast.Constant):
        v = node.value
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise _Refused(f"{s!r} is not a number: {ast.get_source_segment(s, node) or v!r} is not a real number")
        if isinstance(v, float) and not math.isfinite(v) or abs(v) > MAX_MAGNITUDE:
            raise _Refused(f"{s!r} is out of range: {ast.get_source_segment(s, node)} exceeds {_LIMIT} in magnitude")
        return ar.literal(v, ast.get_source_segment(s, node) or repr(v))
    if isinstance(node, ast.Name):
        if node.id == "pi":
            return ar.pi()
        if node.id.lower() in _NOT_FINITE:
            raise _Refused(f"{s!r} is not finite")
        raise _Refused(f"{s!r} is not a number: unknown name {node.id!r} (only pi)")
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.UAdd, ast.USub)):
        x = _evaluate(node.operand, s, ar)
        return -x if isinstance(node.op, ast.USub) else x
    if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Pow):
        base = _evaluate(node.left, s, ar)
        k = _evaluate(node.right, s, ar)
        if k != int(k) or abs(k) > MAX_EXPONENT:
            raise _Refused(f"{s!r}: the exponent {ar.show(k)} is out of range (a whole number from -{MAX_EXPONENT} to {MAX_EXPONENT})")
        if base == 0 and k < 0:
            raise _Refused(f"{s!r} divides by zero")
        return _bounded(ar.power(base, int(k)), s, ar)
    if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
        a, b = _evaluate(node.left, s, ar), _evaluate(node.right, s, ar)
        if isinstance(node.op, ast.Div) and b == 0:
            raise _Refused(f"{s!r} divides by zero")
        return _bounded(_BINARY[type(node.op)](a, b), s, ar)
    what = type(node).__name__ if not isinstance(node, (ast.BinOp, ast.UnaryOp)) else type(node.op).__name__
    raise _Refused(f"{s!r} is not a number: {what} is not allowed")


def _bounded(x, s: str, ar: _Arithmetic):
    if not abs(x) <= MAX_MAGNITUDE:  # also catches inf and nan
        raise _Refused(f"{s!r} is out of range: an intermediate result exceeds {_LIMIT} in magnitude")
    return x


class _Arithmetic(Protocol):
    """The numbers one evaluation works in: float64 or mpmath."""

    def literal(self, v: int | float, text: str): ...
    def pi(self): ...
    def power(self, base, k: int): ...
    def show(self, x) -> str: ...


class _FloatArithmetic:
    def literal(self, v, text):
        return float(v)

    def pi(self):
        return math.pi

    def power(self, base, k):
        return base**k

    def show(self, x):
        return f"{x:g}"


class _MpArithmetic:
    def __init__(self, mpmath):
        self.m = mpmath

    def literal(self, v, text):
        # the decimal text, not the double nearest to it; whole numbers exactly
        return self.m.mpf(v) if isinstance(v, int) else self.m.mpf(text.replace("_", ""))

    def pi(self):
        return +self.m.pi

    def power(self, base, k):
        return base**k

    def show(self, x):
        return self.m.nstr(x, 6)
