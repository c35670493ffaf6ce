"""Exact rational functions over QQ on python-flint: the field ``QQ(y_1, ..., y_k)``.

An element is a reduced fraction ``num / den`` of ``fmpq_mpoly`` polynomials (``gcd(num, den) = 1``,
``den`` monic), so equality and the zero test are exact and cheap, and sums, products and
derivatives stay small.  FLINT's multivariate gcd is compiled; the sympy ``FracField`` it replaces
spends most of its time in a pure-Python heuristic gcd (the chained-form test of a two-trailer
system spent 326 of 420 s there).

The field knows nothing of what its variables mean; :mod:`liealg.lie.function_field` maps a system's
coordinates (and half-angle tangents of its angles) onto them.
"""

from __future__ import annotations

from collections.abc import Sequence
from fractions import Fraction

import flint

__all__ = ["RationalFunctionField", "RF"]


class RationalFunctionField:
    """``QQ(y_1..y_k)``: a FLINT polynomial context and the elements built on it.

    Parameters
    ----------
    nvars : int
        Number of variables ``k`` (internal names ``y0, y1, ...``: only FLINT sees them).

    Examples
    --------
    >>> K = RationalFunctionField(2)
    >>> a, b = K.gens
    >>> f = (a**2 - b**2) / (a - b)
    >>> f == a + b, f.derivative(0) == K.one
    (True, True)
    """

    def __init__(self, nvars: int):
        self.nvars = int(nvars)
        self.ctx = flint.fmpq_mpoly_ctx.get(tuple(f"y{i}" for i in range(max(self.nvars, 1))), "degrevlex")
        self.zero = RF(self, self.ctx.from_dict({}), self.ctx.from_dict({(0,) * self.ctx.nvars(): 1}), reduced=True)
        self.one = self.constant(1)
        self.gens = tuple(RF(self, g, self.one.den, reduced=True) for g in self.ctx.gens()[: self.nvars])

    def constant(self, value) -> RF:
        """A rational number as an element (``int``, ``Fraction``, ``fmpq``)."""
        if isinstance(value, Fraction):
            value = flint.fmpq(value.numerator, value.denominator)
        one = self.ctx.from_dict({(0,) * self.ctx.nvars(): 1})
        return RF(self, one * value, one, reduced=True)

    def poly(self, p) -> RF:
        """A polynomial of this context as an element."""
        return RF(self, p, self.ctx.from_dict({(0,) * self.ctx.nvars(): 1}), reduced=True)

    def from_terms(self, terms: dict) -> RF:
        """The polynomial ``{exponent tuple: rational}`` as an element."""
        return self.poly(self.ctx.from_dict({m: _fmpq(c) for m, c in terms.items()}))


def _fmpq(c):
    if isinstance(c, Fraction):
        return flint.fmpq(c.numerator, c.denominator)
    return c


class RF:
    """One element ``num / den`` of a :class:`RationalFunctionField` (reduced, ``den`` monic)."""

    __slots__ = ("K", "num", "den")
    K: RationalFunctionField
    num: flint.fmpq_mpoly
    den: flint.fmpq_mpoly

    def __init__(self, K: RationalFunctionField, num, den, reduced: bool = False):
        if not reduced:
            if den.is_zero():
                raise ZeroDivisionError("division by zero in a rational function")
            if num.is_zero():
                num, den = num, K.one.den if hasattr(K, "one") else den
            else:
                g = num.gcd(den)
                if not g.is_one():
                    num, den = num // g, den // g
                lc = den.leading_coefficient()
                if lc != 1:
                    num, den = num / lc, den / lc
        self.K, self.num, self.den = K, num, den

    # arithmetic ------------------------------------------------------------------------------
    def _lift(self, other) -> RF:
        if isinstance(other, RF):
            return other
        if isinstance(other, (int, Fraction)) or type(other).__name__ == "fmpq":
            return self.K.constant(other)
        return NotImplemented

    def __add__(self, other):
        other = self._lift(other)
        if other is NotImplemented:
            return other
        if self.num.is_zero():
            return other
        if other.num.is_zero():
            return self
        if self.den == other.den:
            return (
                RF(self.K, self.num + other.num, self.den)
                if not self.den.is_one()
                else RF(self.K, self.num + other.num, self.den, reduced=True)
            )
        # Henrici: work with g = gcd(b, d) so that only small gcds are needed
        g = self.den.gcd(other.den)
        if g.is_one():
            return RF(self.K, self.num * other.den + other.num * self.den, self.den * other.den, reduced=True)
        b, d = self.den // g, other.den // g
        num = self.num * d + other.num * b
        if num.is_zero():
            return self.K.zero
        g2 = num.gcd(g)
        if not g2.is_one():
            num, g = num // g2, g // g2
        return RF(self.K, num, b * d * g, reduced=True)._monic()

    __radd__ = __add__

    def __neg__(self):
        return RF(self.K, -self.num, self.den, reduced=True)

    def __sub__(self, other):
        other = self._lift(other)
        if other is NotImplemented:
            return other
        return self + (-other)

    def __rsub__(self, other):
        return (-self) + other

    def __mul__(self, other):
        other = self._lift(other)
        if other is NotImplemented:
            return other
        if self.num.is_zero() or other.num.is_zero():
            return self.K.zero
        if self.den.is_one() and other.den.is_one():
            return RF(self.K, self.num * other.num, self.den, reduced=True)
        g1 = self.num.gcd(other.den)
        g2 = other.num.gcd(self.den)
        a = self.num if g1.is_one() else self.num // g1
        d = other.den if g1.is_one() else other.den // g1
        c = other.num if g2.is_one() else other.num // g2
        b = self.den if g2.is_one() else self.den // g2
        return RF(self.K, a * c, b * d, reduced=True)._monic()

    __rmul__ = __mul__

    def inverse(self) -> RF:
        if self.num.is_zero():
            raise ZeroDivisionError("division by zero in a rational function")
        return RF(self.K, self.den, self.num, reduced=True)._monic()

    def __truediv__(self, other):
        other = self._lift(other)
        if other is NotImplemented:
            return other
        return self * other.inverse()

    def __rtruediv__(self, other):
        return self.inverse() * other

    def __pow__(self, k: int):
        k = int(k)
        if k < 0:
            return self.inverse() ** (-k)
        return RF(self.K, self.num**k, self.den**k, reduced=True)

    def _monic(self) -> RF:
        lc = self.den.leading_coefficient()
        if lc != 1:
            self.num, self.den = self.num / lc, self.den / lc
        return self

    # comparisons ------------------------------------------------------------------------------
    def __bool__(self) -> bool:
        return not self.num.is_zero()

    def __eq__(self, other) -> bool:
        other = self._lift(other)
        if other is NotImplemented:
            return False
        return self.num == other.num and self.den == other.den

    def __hash__(self) -> int:
        return hash((str(self.num), str(self.den)))

    def __repr__(self) -> str:
        if self.den.is_one():
            return f"RF({self.num})"
        return f"RF(({self.num})/({self.den}))"

    # calculus and evaluation ------------------------------------------------------------------
    def derivative(self, i: int) -> RF:
        """``d/dy_i``, reduced without a gcd of the large numerator with the whole denominator.

        With ``g = gcd(d, d')`` and ``r = d/g``, ``(n/d)' = (n' r - n (d'/g)) / (d r)``.  A prime of ``d``
        that depends on ``y_i`` divides ``r`` once, and does not divide ``n (d'/g)`` (it divides neither),
        so it does not divide the numerator; only the primes of ``g`` that do not depend on ``y_i`` can
        cancel, and they are removed by gcds with ``g`` alone.
        """
        dn = self.num.derivative(i)
        if self.den.is_constant():
            return RF(self.K, dn, self.den, reduced=True)
        dd = self.den.derivative(i)
        if dd.is_zero():
            return RF(self.K, dn, self.den) if not dn.is_zero() else self.K.zero
        g = self.den.gcd(dd)
        if g.is_one():
            num = dn * self.den - self.num * dd
            return RF(self.K, num, self.den * self.den, reduced=True)._monic() if num else self.K.zero
        rad, ddg = self.den // g, dd // g
        num = dn * rad - self.num * ddg
        if num.is_zero():
            return self.K.zero
        den = self.den * rad
        while not g.is_constant():
            h = num.gcd(g)
            if h.is_one():
                break
            num, den, g = num // h, den // h, g // h
        return RF(self.K, num, den, reduced=True)._monic()

    def evaluate(self, point: Sequence):
        """Value at an exact point (``fmpq`` per variable of the field), or ``None`` at a pole."""
        if self.K.nvars == 0:
            point = (0,)
        den = self.den(*point)
        if den == 0:
            return None
        return self.num(*point) / den

    def is_polynomial(self) -> bool:
        return self.den.is_constant()

    def degrees(self) -> tuple:
        """Largest exponent of each variable in the numerator and the denominator."""
        a, b = self.num.degrees(), self.den.degrees()
        return tuple(max(x, y) for x, y in zip(a, b))

    def size(self) -> int:
        """Number of terms of numerator and denominator (a measure of how large it is)."""
        return len(self.num) + len(self.den)
