"""The field of functions of a system's coordinates, exactly: vector fields, brackets, ranks, readable forms.

Every polynomial, rational or trigonometric expression in the coordinates ``z`` is an element of
the field ``K = QQ(z, t)`` (:mod:`liealg.exact.ratfun`, on python-flint), each angle ``a`` written through
its half-angle tangent ``t_a = tan(a/2)``: ``cos a = (1 - t²)/(1 + t²)``, ``sin a = 2t/(1 + t²)``.
The map is injective on the functions of the angles, so a zero test in ``K`` is a proof that the
expression vanishes identically.  An angle that also appears outside trigonometric functions keeps a
variable of its own (``a`` is transcendental over ``QQ(t_a)``).  The derivative along ``a`` is
``d/da + (1 + t_a²)/2 · d/dt_a``.

This module holds the representation (:class:`FunctionField`), the bracket ``[X, Y] = DY·X - DX·Y``
of fields with entries in ``K``, Lie derivatives, generic ranks (a rank at an exact random point is a
lower bound; every dependence is then certified by solving for its coefficients over ``K`` and
checking every component) and the way back to a readable trigonometric expression
(:meth:`FunctionField.to_trig`).  The chart misses ``a = π`` (``t_a = ∞``); callers that reason about
points there say so (:mod:`liealg.chained_form.singularities` treats ``a = π`` separately).
"""

from __future__ import annotations

import itertools
import random
from collections.abc import Mapping, Sequence

import flint
import sympy as sp

from ..exact.ratfun import RF, RationalFunctionField

__all__ = ["FunctionField", "NotInField", "angle_symbols"]

_TRIG = (sp.sin, sp.cos, sp.tan, sp.cot, sp.sec, sp.csc)


class NotInField(ValueError):
    """An expression that is not rational in the coordinates and the sines and cosines of angles."""


def angle_symbols(exprs: Sequence, coords: Sequence[sp.Symbol]) -> list:
    """Coordinates that appear inside a trigonometric function of one of ``exprs``, in coordinate order."""
    found = set()
    for e in exprs:
        for atom in sp.sympify(e).atoms(*_TRIG):
            found |= atom.args[0].free_symbols
    return [c for c in coords if c in found]


class FunctionField:
    """``K = QQ(z, t)`` for coordinates ``coords`` with ``angles`` among them (and ``extra`` plain symbols).

    Parameters
    ----------
    coords : sequence of sympy symbols
        The coordinates; derivatives and vector fields are along these, in this order.
    angles : sequence of sympy symbols
        Coordinates that appear inside trigonometric functions (written through ``t_a``).
    extra : sequence of sympy symbols
        Further plain variables (for example inputs ``u1, u2`` of a feedback), not coordinates.
    seed : int
        Seed of the exact random points used for ranks.
    outside : sequence of sympy symbols, optional
        Angles that also appear outside trigonometric functions (they keep a variable of their own);
        found from ``exprs`` by :meth:`for_exprs`.

    Examples
    --------
    >>> x, th = sp.symbols("x theta")
    >>> F = FunctionField((x, th), (th,))
    >>> F.is_zero(sp.sin(th)**2 + sp.cos(th)**2 - 1)
    True
    >>> F.to_trig(F.elem(sp.sin(2*th)) / F.elem(sp.cos(th)))
    2*sin(theta)
    """

    def __init__(
        self,
        coords: Sequence[sp.Symbol],
        angles: Sequence[sp.Symbol] = (),
        extra: Sequence = (),
        seed: int = 0,
        outside: Sequence = (),
    ):
        self.coords = tuple(coords)
        self.angles = tuple(c for c in self.coords if c in set(angles))
        self.extra = tuple(extra)
        outside_set = set(outside)
        # chart variables: plain coordinates and angles used outside trig keep their own variable
        names: list = []
        self._var: dict = {}
        for c in self.coords:
            if c not in self.angles or c in outside_set:
                self._var[c] = len(names)
                names.append(c)
        self._tvar: dict = {}
        self.tsyms: dict = {}
        for a in self.angles:
            self._tvar[a] = len(names)
            t = sp.Dummy(f"t_{a.name}")
            self.tsyms[a] = t
            names.append(t)
        for e in self.extra:
            self._var[e] = len(names)
            names.append(e)
        self.chart_symbols = tuple(names)
        self.K = RationalFunctionField(len(names))
        g = self.K.gens
        one = self.K.one
        self._cs: dict = {}
        self._half: dict = {}  # (1 + t²)/2, the chain-rule factor of d/da
        for a in self.angles:
            t = g[self._tvar[a]]
            q = one + t * t
            self._cs[a] = ((one - t * t) / q, (t + t) / q)
            self._half[a] = q / 2
        self.rng = random.Random(seed)
        self._cache: dict = {}
        self._jac: dict = {}
        self._point: tuple | None = None

    @classmethod
    def for_exprs(cls, coords: Sequence[sp.Symbol], exprs: Sequence, extra: Sequence = (), seed: int = 0):
        """The field for expressions ``exprs`` in ``coords``: the angles and the angles used outside trig found."""
        exprs = [sp.sympify(e) for e in exprs]
        angles = angle_symbols(exprs, coords)
        outside = [a for a in angles if any(_outside_trig(e, a) for e in exprs)]
        return cls(coords, angles, extra, seed, outside)

    # expressions -> K ------------------------------------------------------------------------
    def elem(self, e) -> RF:
        """``e`` as an element of ``K`` (exact); :class:`NotInField` if it is not in the field."""
        if isinstance(e, RF):
            return e
        e = sp.sympify(e)
        key = e
        if key not in self._cache:
            self._cache[key] = self._eval(e)
        return self._cache[key]

    def vector(self, exprs) -> tuple:
        """A column of expressions (a vector field's components) as a tuple over ``K``."""
        return tuple(self.elem(e) for e in exprs)

    def is_zero(self, e) -> bool:
        return not self.elem(e)

    def _eval(self, e) -> RF:
        K = self.K
        if e.is_Rational:
            return K.constant(flint.fmpq(int(e.p), int(e.q)))
        if e.is_Symbol:
            if e in self._var:
                return K.gens[self._var[e]]
            if e in self._tvar:
                raise NotInField(f"the angle {e} appears outside trigonometric functions")
            raise NotInField(f"{e} is not a coordinate")
        if e.is_Add:
            out = K.zero
            for a in e.args:
                out = out + self._eval(a)
            return out
        if e.is_Mul:
            out = K.one
            for a in e.args:
                out = out * self._eval(a)
            return out
        if e.is_Pow and e.exp.is_Integer:
            return self._eval(e.base) ** int(e.exp)
        if isinstance(e, _TRIG):
            c, s = self._cos_sin(e.args[0])
            if e.func is sp.sin:
                return s
            if e.func is sp.cos:
                return c
            if e.func is sp.tan:
                return s / c
            if e.func is sp.cot:
                return c / s
            if e.func is sp.sec:
                return c.inverse()
            return s.inverse()
        if e.is_Float:
            raise NotInField(f"{e} is a floating-point number (give an exact rational)")
        raise NotInField(f"{e} is not rational in the coordinates and the sines and cosines of angles")

    def _cos_sin(self, arg):
        """``(cos arg, sin arg)`` in ``K`` for ``arg`` an integer combination of angles (plus a multiple of π/2)."""
        K = self.K
        c, s = K.one, K.zero
        for term in sp.Add.make_args(sp.expand(arg)):
            k, a = term.as_coeff_Mul()
            if a is sp.pi and (2 * k).is_Integer:
                quarter = int(2 * k) % 4  # cos, sin of k pi for k a multiple of 1/2
                ck, sk = [(K.one, K.zero), (K.zero, K.one), (-K.one, K.zero), (K.zero, -K.one)][quarter]
            elif a in self._cs and k.is_Integer:
                ca, sa = self._cs[a]
                ck, sk = K.one, K.zero
                for _ in range(abs(int(k))):
                    ck, sk = ck * ca - sk * sa, sk * ca + ck * sa
                if k < 0:
                    sk = -sk
            else:
                raise NotInField(f"sin/cos of {arg}: not an integer combination of angle coordinates")
            c, s = c * ck - s * sk, s * ck + c * sk
        return c, s

    # calculus --------------------------------------------------------------------------------
    def d(self, f: RF, c) -> RF:
        """``df/dc`` for a coordinate ``c`` (through ``t_c`` for an angle) or an extra symbol."""
        if not f:
            return self.K.zero
        out = self.K.zero
        if c in self._var:
            out = f.derivative(self._var[c])
        if c in self._tvar:
            dt = f.derivative(self._tvar[c])
            if dt:
                out = out + dt * self._half[c]
        return out

    def jacobian(self, X: tuple) -> list:
        """``[[d X_i / d z_j]]`` (cached by value)."""
        key = X
        if key not in self._jac:
            if len(self._jac) > 4096:
                self._jac.clear()
            self._jac[key] = [[self.d(xi, c) if xi else self.K.zero for c in self.coords] for xi in X]
        return self._jac[key]

    def bracket(self, X: tuple, Y: tuple) -> tuple:
        """``[X, Y] = DY·X - DX·Y`` for fields with entries in ``K``."""
        DX, DY = self.jacobian(X), self.jacobian(Y)
        n = len(X)
        out = []
        for i in range(n):
            acc = self.K.zero
            for j in range(n):
                if X[j] and DY[i][j]:
                    acc = acc + DY[i][j] * X[j]
                if Y[j] and DX[i][j]:
                    acc = acc - DX[i][j] * Y[j]
            out.append(acc)
        return tuple(out)

    def lie(self, h, X: tuple) -> RF:
        """``L_X h = Σ X_j dh/dz_j``."""
        h = self.elem(h)
        acc = self.K.zero
        for j, c in enumerate(self.coords):
            if X[j]:
                dh = self.d(h, c)
                if dh:
                    acc = acc + dh * X[j]
        return acc

    # points and ranks ------------------------------------------------------------------------
    def random_point(self) -> tuple:
        """An exact random point of the chart (rationals with small denominators)."""
        return tuple(flint.fmpq(self.rng.randint(-97, 97), self.rng.randint(1, 31)) for _ in self.chart_symbols)

    def _values(self, rows) -> list:
        for _ in range(40):
            if self._point is None:
                self._point = self.random_point()
            vals = [[x.evaluate(self._point) if x else flint.fmpq(0) for x in row] for row in rows]
            if all(v is not None for row in vals for v in row):
                return vals
            self._point = None
        raise RuntimeError("no exact random point avoids the poles")

    def rank(self, vectors) -> int:
        """Generic rank (over ``K``) of vectors given as expressions or tuples over ``K``, certified."""
        return self.rank_rows([tuple(self.elem(e) for e in v) for v in vectors])

    def rank_rows(self, rows) -> int:
        """:meth:`rank` of tuples over ``K`` (exact, by fraction-free elimination)."""
        E = self.echelon()
        for r in rows:
            if any(r):
                E.add(tuple(r))
        return len(E)

    def basis(self, rows: list) -> tuple:
        """A maximal independent subset of ``rows`` over ``K`` and the coefficients of the others.

        Returns ``(chosen, coefficients)``: ``chosen`` the indices of an independent subset that spans
        all rows over ``K``; ``coefficients[i]`` for each other index ``i`` the tuple ``c`` over ``K``
        with ``rows[i] = Σ_k c_k rows[chosen[k]]`` (checked in every component, so the dependence is
        proved).  Independence is proved by a nonzero minor at an exact point.
        """
        rows = [tuple(r) for r in rows]
        chosen: list = []
        coefficients: dict = {}
        nonzero = [i for i, r in enumerate(rows) if any(r)]
        for i in range(len(rows)):
            if i not in nonzero:
                coefficients[i] = tuple(self.K.zero for _ in chosen)
        if not nonzero:
            return chosen, coefficients
        vals = self._values([rows[i] for i in nonzero])
        order = _independent_at_point(vals)
        chosen = [nonzero[k] for k in order]
        for i in nonzero:
            if i in chosen:
                continue
            c = self.coefficients([rows[k] for k in chosen], rows[i])
            if c is None:  # the point was unlucky: a dependence at the point that is not identical
                chosen.append(i)
                continue
            coefficients[i] = c
        # indices added after an unlucky point: recompute their coefficients against the final set
        for i in list(coefficients):
            if len(coefficients[i]) != len(chosen):
                c = self.coefficients([rows[k] for k in chosen], rows[i])
                coefficients[i] = c
        return chosen, coefficients

    def coefficients(self, basis: list, v: tuple):
        """``c`` over ``K`` with ``v = Σ c_k basis[k]`` (every component checked), or ``None`` if there is none.

        ``basis`` must be independent over ``K``.  The coefficients come from a square system on rows
        where ``basis`` has a nonzero minor at an exact point, solved by elimination over ``K``.
        """
        r = len(basis)
        if r == 0:
            return () if not any(v) else None
        n = len(v)
        vals = self._values(basis)
        cols = _pivot_columns(vals)
        if len(cols) < r:
            raise ValueError("the basis is not independent")
        # solve A c = b with A[j][k] = basis[k][cols[j]], b[j] = v[cols[j]]
        A = [[basis[k][col] for k in range(r)] + [v[col]] for col in cols]
        c = _solve(A, self.K)
        if c is None:
            return None
        for i in range(n):
            acc = self.K.zero
            for k in range(r):
                if c[k] and basis[k][i]:
                    acc = acc + c[k] * basis[k][i]
            if acc != v[i]:
                return None
        return tuple(c)

    def echelon(self) -> Echelon:
        """An empty :class:`Echelon` over this field (exact independence tests, no random points)."""
        return Echelon(self)

    # points of the coordinates ---------------------------------------------------------------
    def chart_point(self, point: Mapping):
        """The chart coordinates (``fmpq``) of a point given in the coordinates, or ``None`` if one is not
        rational (an angle whose half-angle tangent is irrational or infinite, e.g. ``π/3`` or ``π``)."""
        out = []
        for s in self.chart_symbols:
            if s in self._var and s in self.coords:
                v = sp.nsimplify(point.get(s, 0))
            elif s in self.extra:
                v = sp.nsimplify(point.get(s, 0))
            else:
                a = next(a for a, t in self.tsyms.items() if t == s)
                v = sp.nsimplify(sp.tan(sp.sympify(point.get(a, 0)) / 2))
                v = sp.simplify(v)
            if not v.is_Rational:
                return None
            out.append(flint.fmpq(int(v.p), int(v.q)))
        return tuple(out)

    def value_at(self, f: RF, point: Mapping):
        """The exact value of ``f`` at a point of the coordinates (sympy number), or ``None`` at a pole.

        Rational chart points are evaluated in FLINT; other points (``a = π``, irrational tangents)
        through the readable form and sympy's exact simplification."""
        cp = self.chart_point(point)
        if cp is not None:
            val = f.evaluate(cp)
            if val is not None:
                return sp.Rational(int(val.p), int(val.q))
            # a pole in the chart may be a removable one in the coordinates: decide from the trig form
        expr = self.to_trig(f)
        num, den = sp.fraction(sp.together(expr))
        d = sp.simplify(den.subs(point))
        if d == 0:
            return None
        return sp.simplify(num.subs(point) / d)

    # back to expressions ---------------------------------------------------------------------
    def to_sympy(self, f: RF) -> sp.Expr:
        """``f`` as a sympy expression in the chart symbols (half-angle tangents are Dummies)."""
        return _poly_to_sympy(f.num, self.chart_symbols) / _poly_to_sympy(f.den, self.chart_symbols)

    def denominator_factors(self, f: RF) -> dict:
        """``{readable factor: exponent}`` of the denominator of ``f`` alone (where it is undefined), without
        converting its numerator: the simple ``cos``/``sin`` factors, then the rest factored on its own
        (``1 + cos a``, the trace of ``a = π`` outside the chart, dropped)."""
        return _TrigForm(self).denominator(f)

    def factors(self, f: RF) -> tuple:
        """``(constant, {numerator factor: exponent}, {denominator factor: exponent})`` of ``f``, readable
        (the factors of :meth:`to_trig`)."""
        return _TrigForm(self).parts(f)

    def to_trig(self, f: RF) -> sp.Expr:
        """``f`` as a readable expression in the coordinates: sines and cosines of the angles.

        Per angle, numerator and denominator are divided by the same power ``(1 + t²)^e`` (``e`` half their
        largest degree in ``t``, rounded up), which turns each into a polynomial in ``cos a, sin a``
        (``t^k/(1 + t²)^e = sin^k (1 + cos)^(e-k) / 2^e`` for ``k <= e``, ``sin^(2e-k) (1 - cos)^(k-e) / 2^e``
        beyond); both are reduced by ``sin² = 1 - cos²``, common polynomial factors cancelled, and factors
        recognised as ``cos``/``sin`` of sums and differences of two angles.
        """
        return _TrigForm(self).expr(f)


class Echelon:
    """An exact row echelon form over ``K``, grown one vector at a time.

    Two tests, both exact.  At an exact random point ``p`` (fixed for the echelon): if ``v(p)`` is not in
    the span of the stored vectors' values at ``p`` (which are independent there), ``v`` is not in their
    span over ``K`` (coefficients over ``K`` would be regular at ``p``, their denominator being a minor
    that does not vanish there).  Otherwise dependence is *certified* by fraction-free (Bareiss)
    elimination: each vector cleared of its denominators (a row scaled by a nonzero function spans the
    same line) and reduced against the stored rows ``R_k`` (pivot columns ``p_k``, pivots ``π_k``) by
    ``v ← (π_k v - v[p_k] R_k) / π_(k-1)``, every division exact (Sylvester's identity), with no gcd;
    the reduced row is zero exactly when ``v`` lies in the span.  The polynomial rows are built only
    when a certification needs them.

    Examples
    --------
    >>> x, y = sp.symbols("x y")
    >>> F = FunctionField((x, y))
    >>> E = F.echelon()
    >>> E.add(F.vector([x, y])), E.add(F.vector([x**2, x*y])), E.add(F.vector([1, 0]))
    (True, False, True)
    """

    def __init__(self, F: FunctionField):
        self.F = F
        self.vectors: list = []
        self._point = None
        self._vals: list = []  # reduced rows of values at the point (rationals), with their pivots
        self._rows: list = []  # Bareiss rows (polynomials) of the first len(self._rows) vectors
        self._pivots: list = []

    def __len__(self) -> int:
        return len(self.vectors)

    # the point -----------------------------------------------------------------------------------
    def _values(self, v):
        """Values of ``v`` at the point (``None`` at a pole: then a new point is drawn for everything)."""
        while True:
            if self._point is None:
                self._point = self.F.random_point()
                self._vals = []
                for w in self.vectors:
                    wv = self._eval(w)
                    if wv is None:
                        break
                    self._reduce_values(wv, insert=True)
                if len(self._vals) < len(self.vectors):  # a pole, or the stored vectors dependent there
                    self._point = None
                    continue
            vals = self._eval(v)
            if vals is not None:
                return vals
            self._point = None

    def _eval(self, v):
        out = []
        for e in v:
            if not e:
                out.append(flint.fmpq(0))
                continue
            x = e.evaluate(self._point)
            if x is None:
                return None
            out.append(x)
        return out

    def _reduce_values(self, vals, insert=False):
        r = list(vals)
        for p, row in self._vals:
            if r[p] != 0:
                f = r[p] / row[p]
                r = [a - f * b for a, b in zip(r, row)]
        piv = next((j for j, a in enumerate(r) if a != 0), None)
        if insert and piv is not None:
            self._vals.append((piv, r))
        return piv

    # the certification ---------------------------------------------------------------------------
    def _cleared(self, v) -> list:
        dens = [e.den for e in v if e]
        if not dens:
            return [e.num for e in v]
        L = dens[0]
        for d in dens[1:]:
            if d != L:
                L = L * (d // L.gcd(d))
        return [e.num * (L // e.den) if e else e.num for e in v]

    def _reduce_poly(self, v) -> list:
        row = self._cleared(v)
        prev = None
        for R, p in zip(self._rows, self._pivots):
            piv, c = R[p], row[p]
            if c.is_zero():
                row = [a * piv for a in row] if prev is None else [(a * piv) // prev for a in row]
            else:
                row = [a * piv - c * b for a, b in zip(row, R)]
                if prev is not None:
                    row = [a // prev for a in row]
            prev = piv
        return row

    def _extend_rows(self) -> None:
        while len(self._rows) < len(self.vectors):
            row = self._reduce_poly(self.vectors[len(self._rows)])
            nonzero = [j for j, a in enumerate(row) if not a.is_zero()]
            if not nonzero:
                raise AssertionError("a stored vector reduced to zero: they are not independent")
            self._pivots.append(min(nonzero, key=lambda j: len(row[j])))
            self._rows.append(row)

    def _in_span_certified(self, v) -> bool:
        self._extend_rows()
        return all(a.is_zero() for a in self._reduce_poly(v))

    # the interface -------------------------------------------------------------------------------
    def contains(self, v) -> bool:
        """Whether ``v`` lies in the span over ``K`` of the stored vectors (exact)."""
        if not any(v):
            return True
        if self._reduce_values(self._values(v)) is not None:
            return False
        return self._in_span_certified(v)

    def add(self, v) -> bool:
        """Add ``v`` if it is independent of the stored vectors (exact); return whether it was."""
        v = tuple(v)
        if not any(v):
            return False
        vals = self._values(v)
        if self._reduce_values(vals) is None and self._in_span_certified(v):
            return False
        self.vectors.append(v)
        if self._reduce_values(vals, insert=True) is None:
            self._point = None  # dependent at this point although independent: draw another one
        return True

    def independent_at_point(self, v) -> bool:
        """Whether ``v`` is independent of the stored vectors at the point (a proof of independence over ``K``
        when ``True``; ``False`` decides nothing)."""
        return self._reduce_values(self._values(tuple(v))) is not None

    def copy(self) -> Echelon:
        E = Echelon(self.F)
        E.vectors, E._point, E._vals = list(self.vectors), self._point, list(self._vals)
        E._rows, E._pivots = list(self._rows), list(self._pivots)
        return E


def _outside_trig(e: sp.Expr, a: sp.Symbol) -> bool:
    """Whether ``a`` occurs in ``e`` outside every trigonometric function."""
    stripped = e.replace(lambda x: isinstance(x, _TRIG), lambda x: sp.Integer(1))
    return a in stripped.free_symbols


def _poly_to_sympy(p, symbols) -> sp.Expr:
    terms = []
    for monom, coeff in p.to_dict().items():
        t = sp.Rational(int(coeff.p), int(coeff.q))
        for s, e in zip(symbols, monom):
            if e:
                t = t * s**e
        terms.append(t)
    return sp.Add(*terms)


def _independent_at_point(vals: list) -> list:
    """Indices of a maximal independent subset of rows of a rational matrix, greedily in order."""
    chosen: list = []
    echelon: list = []  # (pivot column, row) reduced rows
    for i, row in enumerate(vals):
        r = list(row)
        for col, e in echelon:
            if r[col] != 0:
                f = r[col] / e[col]
                r = [a - f * b for a, b in zip(r, e)]
        piv = next((j for j, x in enumerate(r) if x != 0), None)
        if piv is not None:
            echelon.append((piv, r))
            chosen.append(i)
    return chosen


def _pivot_columns(vals: list) -> list:
    """Columns where the rows (independent) have a nonzero maximal minor, by elimination at the point."""
    M = [list(r) for r in vals]
    cols: list = []
    for r in range(len(M)):
        piv = next((j for j in range(len(M[r])) if M[r][j] != 0 and j not in cols), None)
        if piv is None:
            return cols
        cols.append(piv)
        for s in range(r + 1, len(M)):
            if M[s][piv] != 0:
                f = M[s][piv] / M[r][piv]
                M[s] = [a - f * b for a, b in zip(M[s], M[r])]
    return cols


def _solve(A: list, K) -> list | None:
    """Solve the square system ``A[:, :-1] c = A[:, -1]`` over ``K`` (Gaussian elimination), or ``None``."""
    r = len(A)
    M = [list(row) for row in A]
    for k in range(r):
        piv = next((i for i in range(k, r) if M[i][k]), None)
        if piv is None:
            return None
        M[k], M[piv] = M[piv], M[k]
        inv = M[k][k].inverse()
        M[k] = [x * inv if x else x for x in M[k]]
        for i in range(r):
            if i != k and M[i][k]:
                f = M[i][k]
                M[i] = [a - f * b if b else a for a, b in zip(M[i], M[k])]
    return [M[i][r] for i in range(r)]


class _TrigForm:
    """The readable form of elements of a :class:`FunctionField` (see :meth:`FunctionField.to_trig`).

    Works in a FLINT ring with, per angle, ``s_a = sin a`` and ``c_a = cos a`` (lex order with the
    sines first, so that dividing by ``s_a² + c_a² - 1`` leaves degree <= 1 in each sine).
    """

    _FU_TERMS = 8
    """Factors with at most this many terms are passed through sympy's ``fu`` (sums and differences of angles)."""

    def __init__(self, F: FunctionField):
        self.F = F
        self.plain = [s for s in F.chart_symbols if s not in F.tsyms.values()]
        na = len(F.angles)
        names = [f"s{i}" for i in range(na)] + [f"p{i}" for i in range(len(self.plain))] + [f"c{i}" for i in range(na)]
        self.ctx = flint.fmpq_mpoly_ctx.get(tuple(names) or ("z",), "lex")
        g = self.ctx.gens()
        self.S = g[:na]
        self.P = g[na : na + len(self.plain)]
        self.C = g[na + len(self.plain) : na + len(self.plain) + na]
        self.rel = [s * s + c * c - 1 for s, c in zip(self.S, self.C)]
        self.back = [sp.sin(a) for a in F.angles] + list(self.plain) + [sp.cos(a) for a in F.angles]
        # chart variable index -> (kind, index in its group)
        self.where = {}
        for i, sym in enumerate(F.chart_symbols):
            if sym in F.tsyms.values():
                a = next(a for a, t in F.tsyms.items() if t == sym)
                self.where[i] = ("t", F.angles.index(a))
            else:
                self.where[i] = ("p", self.plain.index(sym))
        self._pow: dict = {}

    def _tpow(self, j: int, k: int, E: int):
        """``t_j^k / (1 + t_j²)^E`` times ``2^E`` as a polynomial in ``(s_j, c_j)``."""
        key = (j, k, E)
        if key not in self._pow:
            s, c = self.S[j], self.C[j]
            self._pow[key] = s**k * (1 + c) ** (E - k) if k <= E else s ** (2 * E - k) * (1 - c) ** (k - E)
        return self._pow[key]

    def _homogenised(self, p, E: list):
        """``p`` (a chart polynomial) times ``Π (2/(1 + t_a²))^E_a`` as a polynomial in the plain variables and
        ``(s_a, c_a)``: its terms grouped by their exponents of the ``t_a`` (one FLINT polynomial per group,
        times the group's product of :meth:`_tpow`), then reduced by ``s² + c² = 1``."""
        nv = self.ctx.nvars()
        plain_pos = {i: len(self.S) + j for i, (kind, j) in self.where.items() if kind == "p"}
        t_index = {i: j for i, (kind, j) in self.where.items() if kind == "t"}
        groups: dict = {}
        for monom, coeff in p.to_dict().items():
            m = [0] * nv
            kt = [0] * len(self.S)
            for i, k in enumerate(monom[: len(self.F.chart_symbols)]):
                if k:
                    if i in plain_pos:
                        m[plain_pos[i]] = int(k)
                    else:
                        kt[t_index[i]] = int(k)
            groups.setdefault(tuple(kt), {})[tuple(m)] = coeff
        out = self.ctx.from_dict({})
        for kt, terms in groups.items():
            term = self.ctx.from_dict(terms)
            for j, k in enumerate(kt):
                if E[j]:
                    term = term * self._tpow(j, k, E[j])
            out = out + term
        return self._reduce(out)

    def _reduce(self, p):
        for r in self.rel:
            p = divmod(p, r)[1]
        return p

    def _simple(self) -> list:
        """``(trig expression, its element)`` for ``cos``/``sin`` of each angle and of sums and differences
        of two: factors to recognise before the general conversion (which loses products to the normal form)."""
        if not hasattr(self, "_simple_cache"):
            F, out = self.F, []
            for a, b in itertools.combinations(F.angles, 2):
                for e in (sp.cos(a - b), sp.sin(a - b), sp.cos(a + b), sp.sin(a + b)):
                    out.append((e, F.elem(e)))
            for a in F.angles:
                out += [(sp.cos(a), F.elem(sp.cos(a))), (sp.sin(a), F.elem(sp.sin(a)))]
            self._simple_cache = out
        return self._simple_cache

    def parts(self, f: RF) -> tuple:
        """``(constant, {numerator factor: exponent}, {denominator factor: exponent})``, factors as sympy."""
        simple: dict = {}
        num, den = f.num, f.den
        for e, g in self._simple():
            for _ in range(64 if len(num) <= FACTOR_TERMS else 0):  # a long numerator is shown expanded
                q, r = divmod(num, g.num)
                if not r.is_zero():
                    break
                num = q * g.den  # f = g · f' with f' = (num / g.num) · g.den / den
                simple[e] = simple.get(e, 0) + 1
            for _ in range(64):
                q, r = divmod(den, g.num)
                if not r.is_zero():
                    break
                den = q * g.den  # f = f' / g with f' = num / ((den / g.num) · g.den)
                simple[e] = simple.get(e, 0) - 1
        const, top, bottom = self._general(RF(self.F.K, num, den))
        for e, k in simple.items():
            if k > 0:
                top[e] = top.get(e, 0) + k
            elif k < 0:
                bottom[e] = bottom.get(e, 0) - k
        return const, top, bottom

    def denominator(self, f: RF) -> dict:
        den = f.den
        out: dict = {}
        # 1 + t_a² has no real zero (it is 2 / (1 + cos a)): not a place where f is undefined
        for a in self.F.angles:
            t = self.F.K.gens[self.F._tvar[a]]
            unit = (self.F.K.one + t * t).num
            while not den.is_constant():
                q, r = divmod(den, unit)
                if not r.is_zero():
                    break
                den = q
        for e, g in self._simple():
            for _ in range(64):
                q, r = divmod(den, g.num)
                if not r.is_zero():
                    break
                den = q * g.den
                out[e] = out.get(e, 0) + 1
        if not den.is_constant():
            _, _, rest = self._general(RF(self.F.K, self.F.K.one.num, den))
            for e, k in rest.items():
                if any(sp.expand(e - (1 + sp.cos(a))) == 0 for a in self.F.angles):
                    continue  # the trace of t_a = oo in a factor of odd degree, not a pole: decided below
                out[e] = out.get(e, 0) + k
        # a = pi is outside the chart (t_a = oo): a pole there when the numerator's degree in t_a is larger
        for i, (kind, j) in self.where.items():
            if kind == "t":
                gap = int(f.num.degrees()[i]) - int(f.den.degrees()[i])
                a = self.F.angles[j]
                if gap > 0 and not any(sp.simplify(x.subs(a, sp.pi)) == 0 for x in out if x.has(a)):
                    e = 1 + sp.cos(a)
                    out[e] = out.get(e, 0) + (gap + 1) // 2
        return out

    def _general(self, f: RF) -> tuple:
        F = self.F
        E = [0] * len(F.angles)
        for i, (kind, j) in self.where.items():
            if kind == "t":
                E[j] = max((int(f.num.degrees()[i]) + 1) // 2, (int(f.den.degrees()[i]) + 1) // 2)
        N = self._homogenised(f.num, E)
        D = self._homogenised(f.den, E)
        g = N.gcd(D)
        if not g.is_one():
            N, D = N // g, D // g
        cn, fn = _factor(N)
        cd, fd = _factor(D)
        const = sp.Rational(int(cn.p), int(cn.q)) / sp.Rational(int(cd.p), int(cd.q))
        num: dict = {}
        den: dict = {}
        for target, factors in ((num, fn), (den, fd)):
            for q, k in factors:
                expr = self._readable(q)
                sign, expr = _split_sign(expr)
                const *= sign ** int(k)
                if expr != 1:
                    target[expr] = target.get(expr, 0) + int(k)
        return const, num, den

    def _readable(self, q) -> sp.Expr:
        expr = _poly_to_sympy(q, self.back)
        if len(q) <= self._FU_TERMS and len(self.F.angles) >= 1 and expr.has(sp.sin, sp.cos):
            try:
                short = sp.fu(expr)
                halved = sp.factor(
                    short.replace(
                        lambda x: isinstance(x, (sp.sin, sp.cos)) and _double(x.args[0]) is not None,
                        lambda x: _halve(x),
                    )
                )
                for cand in (short, halved):
                    if sp.count_ops(cand) < sp.count_ops(expr):
                        expr = cand
            except Exception:  # fu is a heuristic; the polynomial form is exact anyway
                pass
        return expr

    def expr(self, f: RF) -> sp.Expr:
        if not f:
            return sp.Integer(0)
        const, num, den = self.parts(f)
        for a in self.F.angles:
            s, co = sp.sin(a), sp.cos(a)
            k = min(num.get(s, 0), den.get(co, 0))
            if k:
                num[s] -= k
                den[co] -= k
                num[sp.tan(a)] = num.get(sp.tan(a), 0) + k
        top = sp.Mul(*(b**k for b, k in num.items() if k))
        bottom = sp.Mul(*(b**k for b, k in den.items() if k))
        return const * top / bottom


#: Polynomials with more terms than this are shown expanded, not factored (factoring them costs more than
#: the whole computation that produced them, and a long expression is read from the JSON anyway).
FACTOR_TERMS = 400


def _factor(p):
    """``(constant, [(factor, exponent)])`` by FLINT, or the polynomial itself as one factor when very long."""
    if len(p) > FACTOR_TERMS:
        c = p.leading_coefficient()
        return c, [(p / c, 1)]
    return p.factor()


def _double(arg):
    """``B`` when ``arg = 2 B`` with integer coefficients in ``B``, else ``None``."""
    terms = sp.Add.make_args(sp.expand(arg))
    coeffs = [t.as_coeff_Mul()[0] for t in terms]
    if all(c.is_Integer and c % 2 == 0 for c in coeffs):
        return sp.expand(arg / 2)
    return None


def _halve(x):
    B = _double(x.args[0])
    return 2 * sp.cos(B) ** 2 - 1 if x.func is sp.cos else 2 * sp.sin(B) * sp.cos(B)


def _split_sign(e: sp.Expr):
    """``(sign, e')`` with ``e = sign · e'`` and ``e'`` not starting with a minus sign."""
    if e.could_extract_minus_sign():
        return -1, -e
    return 1, e
