"""Exact zero tests and generic ranks for rational and trigonometric expressions in the coordinates.

Every expression is mapped into the fraction field ``QQ(z, t)``, each angle through its half-angle
tangent ``t``: the exact arithmetic behind the flags (:mod:`liealg.flags`), the transformations to
chained form (:mod:`liealg.chained_transform`) and the test itself (:mod:`liealg.chained_form`).
"""
from __future__ import annotations

import random
from typing import Sequence

import sympy as sp
from sympy import QQ
from sympy.polys.matrices import DomainMatrix

from .feedback import half_angle_rational
from .fields import bracket
from .filtration import _evaluate

__all__ = ["ExactFunctions"]


class _Fallback(Exception):
    """An expression the direct evaluator does not take (handed to sympy's ``cancel``)."""


_TRIG_FUNCS = (sp.sin, sp.cos, sp.tan, sp.cot, sp.sec, sp.csc)


class ExactFunctions:
    """Exact zero tests and generic ranks for expressions in the coordinates.

    Every expression is mapped into the fraction field ``K = QQ(z, t)``, each angle ``a`` also
    through ``t_a = tan(a/2)`` (``cos a = (1 - t²)/(1 + t²)``, ``sin a = 2t/(1 + t²)``); an angle
    that also appears outside trigonometric functions is kept as its own variable, which is exact
    since ``a`` is transcendental over ``QQ(t_a)``.  Sums, products, integer powers and sines and
    cosines of integer combinations of angles are evaluated directly in ``K`` (fast); anything
    else goes through :func:`~liealg.feedback.half_angle_rational`.
    """

    def __init__(self, coords: Sequence[sp.Symbol], angles: Sequence[sp.Symbol], seed: int = 0):
        self.coords = tuple(coords)
        self.angles = sorted(angles, key=str)
        self.tsyms = tuple(sp.Symbol(f"t_{a.name}") for a in self.angles)
        self.gens = self.coords + self.tsyms
        self._t_of = dict(zip(self.angles, self.tsyms))
        self.K = QQ.frac_field(*self.gens)
        self._sym = {g: self.K.from_sympy(g) for g in self.gens}
        one = self.K.one
        self._cs_angle = {}
        for a, t in zip(self.angles, self.tsyms):
            T = self._sym[t]
            self._cs_angle[a] = ((one - T**2) / (one + T**2), (2 * T) / (one + T**2))
        self.rng = random.Random(seed)
        self._cache: dict = {}
        self._point = None

    # expressions -> K
    def elem(self, e):
        """``e`` as an element of ``K`` (exact)."""
        e = sp.sympify(e)
        if e not in self._cache:
            try:
                value = self._eval(e)
            except (_Fallback, ZeroDivisionError):
                try:
                    value = self.K.from_sympy(half_angle_rational(e, self.angles))
                except Exception as exc:
                    raise ValueError(f"{e} is not a rational or trigonometric expression over QQ ({exc})") from None
            self._cache[e] = value
        return self._cache[e]

    def _eval(self, e):
        K = self.K
        if e.is_Rational:
            return K.from_sympy(e)
        if e.is_Symbol:
            if e in self._sym:
                return self._sym[e]
            raise _Fallback
        if e.is_Add:
            out = K.zero
            for a in e.args:
                out += self._eval(a)
            return out
        if e.is_Mul:
            out = K.one
            for a in e.args:
                out *= self._eval(a)
            return out
        if e.is_Pow and e.exp.is_Integer:
            b = self._eval(e.base)
            k = int(e.exp)
            return b**k if k >= 0 else K.one / b ** (-k)
        if isinstance(e, _TRIG_FUNCS):
            c, s = self._cs(e.args[0])
            return {sp.sin: lambda: s, sp.cos: lambda: c, sp.tan: lambda: s / c, sp.cot: lambda: c / s,
                    sp.sec: lambda: K.one / c, sp.csc: lambda: K.one / s}[e.func]()
        raise _Fallback

    def _cs(self, arg):
        """``(cos arg, sin arg)`` in ``K`` for ``arg`` an integer combination of angles."""
        c, s = self.K.one, self.K.zero
        for term in sp.Add.make_args(sp.expand(arg)):
            k, a = term.as_coeff_Mul()
            if a not in self._cs_angle or not k.is_Integer:
                raise _Fallback
            ca, sa = self._cs_angle[a]
            ck, sk = self.K.one, self.K.zero
            for _ in range(abs(int(k))):
                ck, sk = ck * ca - sk * sa, sk * ca + ck * sa
            if k < 0:
                sk = -sk
            c, s = c * ck - s * sk, s * ck + c * sk
        return c, s

    def is_zero(self, e) -> bool:
        return not self.elem(e)

    def d(self, f, c):
        """``df/dc`` for ``f`` in ``K`` and a coordinate ``c`` (through ``t_c`` for an angle)."""
        if not f:
            return self.K.zero
        out = f.diff(self._sym[c])
        if c in self._t_of:
            t = self._sym[self._t_of[c]]
            out += f.diff(t) * (self.K.one + t**2) / 2
        return out

    # ranks
    def _values(self, rows):
        for _ in range(20):
            if self._point is None:
                self._point = tuple(QQ(self.rng.randint(-97, 97), self.rng.randint(1, 31)) for _ in self.gens)
            vals = [[_evaluate(x, self._point) if x else QQ(0) for x in row] for row in rows]
            if all(v is not None for row in vals for v in row):
                return vals
            self._point = None
        raise RuntimeError("no exact random point avoids the poles")

    def rank(self, vectors) -> int:
        """Generic rank (over the field of functions) of a list of column vectors, exactly.

        The rank at an exact random point is a lower bound; if it is below the number of vectors
        the rank is decided by elimination over ``K``.
        """
        return self.rank_rows([[self.elem(e) for e in v] for v in vectors])

    def rank_rows(self, rows) -> int:
        """:meth:`rank` of vectors already in ``K``."""
        rows = [list(r) for r in rows if any(r)]
        if not rows:
            return 0
        low = DomainMatrix(self._values(rows), (len(rows), len(rows[0])), QQ).rank()
        if low == min(len(rows), len(rows[0])):
            return low
        return DomainMatrix(rows, (len(rows), len(rows[0])), self.K).rank()


def _tidy(e: sp.Expr) -> sp.Expr:
    """A cheap normal form for brackets' entries (no trigonometric identities used)."""
    e = sp.sympify(e)
    return sp.cancel(e) if e.free_symbols else e


def _tidy_vector(v) -> sp.Matrix:
    return sp.Matrix([_tidy(e) for e in v])


def _bracket(X, Y, coords):
    return _tidy_vector(bracket(X, Y, coords))


def _simple(e: sp.Expr) -> sp.Expr:
    """A readable form for reports (trigonometric simplification)."""
    e = sp.sympify(e)
    if not e.free_symbols:
        return e
    s = sp.trigsimp(sp.cancel(e))
    return min((s, sp.factor(s), e), key=sp.count_ops)
