"""Rational functions over a fixed basis of denominator factors: exact arithmetic without gcds.

Brackets of rational vector fields only ever have denominators made of the irreducible factors
``f_1, ..., f_r`` of the generators' denominators.  Writing every entry as ``N / Π f_i^{e_i}`` with
known exponents makes sums, products and derivatives pure polynomial arithmetic (the common
denominator of a sum is the componentwise maximum of exponents); a numerator is divided by an
``f_i`` only when the division is exact.  This avoids the polynomial gcds that dominate sympy's
fraction-field arithmetic (heuristic gcd in pure Python) while staying exact: the value is the
same rational function, only not always in lowest terms.
"""

from __future__ import annotations

from sympy import QQ

__all__ = ["DenominatorBasis", "Frac", "poly_diff"]


def poly_diff(p, k):
    """``dp/dz_k`` of a sympy ring element, directly on its terms.

    ``PolyElement.diff`` looks the generator up by equality, which dominates brackets' cost.
    """
    out = {}
    for monom, coeff in p.terms():
        e = monom[k]
        if e:
            m = list(monom)
            m[k] = e - 1
            out[tuple(m)] = coeff * e
    return p.ring.from_dict(out) if out else p.ring.zero


class DenominatorBasis:
    """The irreducible factors ``f_i`` shared by all fractions of a computation."""

    def __init__(self, ring, factors=()):
        self.ring = ring
        self.factors = []
        self.derivs = []
        self._powers = {}
        for f in factors:
            self.add_factor(f)

    def add_factor(self, f) -> int:
        f = f.monic() if f.LC != 1 else f
        for i, g in enumerate(self.factors):
            if g == f:
                return i
        self.factors.append(f)
        self.derivs.append([poly_diff(f, k) for k in range(self.ring.ngens)])
        return len(self.factors) - 1

    def power(self, i, e):
        key = (i, e)
        if key not in self._powers:
            self._powers[key] = self.factors[i] ** e
        return self._powers[key]

    def from_field(self, element) -> Frac:
        """A fraction-field element ``p/q`` as a :class:`Frac` over this basis (factors ``q``)."""
        num, den = element.numer, element.denom
        coeff, parts = den.factor_list()
        exps: dict = {}
        for f, k in parts:
            lc = f.LC
            i = self.add_factor(f)
            exps[i] = exps.get(i, 0) + k
            coeff = coeff * lc**k
        num = self.ring(num) * (1 / QQ.convert(coeff))
        return Frac(self, num, exps)


class Frac:
    """``num / Π f_i^{exps[i]}`` over a :class:`DenominatorBasis`."""

    __slots__ = ("basis", "num", "exps")

    def __init__(self, basis, num, exps=None):
        self.basis = basis
        self.num = num
        self.exps = {i: e for i, e in (exps or {}).items() if e} if num else {}

    def __bool__(self) -> bool:
        return bool(self.num)

    def _lift(self, exps):
        num = self.num
        for i, e in exps.items():
            d = e - self.exps.get(i, 0)
            if d:
                num = num * self.basis.power(i, d)
        return num

    def __add__(self, other):
        if not other.num:
            return self
        if not self.num:
            return other
        exps = {i: max(self.exps.get(i, 0), other.exps.get(i, 0)) for i in set(self.exps) | set(other.exps)}
        return Frac(self.basis, self._lift(exps) + other._lift(exps), exps)

    def __neg__(self):
        return Frac(self.basis, -self.num, self.exps)

    def __sub__(self, other):
        return self + (-other)

    def __mul__(self, other):
        if not self.num or not other.num:
            return Frac(self.basis, self.basis.ring.zero)
        exps = dict(self.exps)
        for i, e in other.exps.items():
            exps[i] = exps.get(i, 0) + e
        return Frac(self.basis, self.num * other.num, exps)

    def diff(self, k):
        """``d/dz_k`` by the quotient rule over the known factors."""
        if not self.num:
            return self
        basis = self.basis
        active = [i for i, e in self.exps.items() if basis.derivs[i][k]]
        dnum = poly_diff(self.num, k)
        if not active:
            return Frac(basis, dnum, self.exps)
        prod_all = basis.ring.one
        for i in active:
            prod_all = prod_all * basis.factors[i]
        num = dnum * prod_all
        for i in active:
            others = basis.ring.one
            for j in active:
                if j != i:
                    others = others * basis.factors[j]
            num = num - self.num * basis.derivs[i][k] * others * self.exps[i]
        exps = dict(self.exps)
        for i in active:
            exps[i] += 1
        return Frac(basis, num, exps).reduced()

    def reduced(self):
        """Divide out the known factors that divide the numerator exactly."""
        num, exps = self.num, dict(self.exps)
        if not num:
            return self
        for i in list(exps):
            f = self.basis.factors[i]
            while exps[i]:
                q, r = num.div(f)
                if r:
                    break
                num, exps[i] = q, exps[i] - 1
        return Frac(self.basis, num, exps)

    @property
    def numer(self):
        return self.num

    @property
    def denom(self):
        den = self.basis.ring.one
        for i, e in self.exps.items():
            den = den * self.basis.power(i, e)
        return den

    def to_field(self, K):
        """The same rational function as an element of the fraction field ``K`` (in lowest terms)."""
        return K.field.new(self.num, self.denom) if self.num else K.zero
