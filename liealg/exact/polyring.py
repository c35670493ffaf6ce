"""Exact polynomial work for the Appendix: the ring of controls, matrices over it, determinants.

Polynomials are elements of a sympy ``PolyRing`` over ``QQ`` (``sympy.polys.rings``); matrices are
lists of rows.  Determinants come by two independent exact routes:

- :func:`bareiss` -- fraction-free Gaussian elimination (Bareiss) over the sympy ring, which also
  yields every leading principal minor (the pivots of an LU factorisation without pivoting);
- :func:`berkowitz_det_flint` -- Berkowitz's division-free algorithm on python-flint
  ``fmpq_mpoly`` (another library, another algorithm).

At a point the same matrices are rational matrices (:func:`det_fraction`, by :mod:`liealg.exact.qq` on
FLINT's ``fmpq_mat``; :func:`berkowitz_det` over Fractions is the independent second route), which
the checks use for Schwartz-Zippel decisions when full expansion is too large.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction

from sympy import QQ
from sympy.polys.rings import PolyElement, PolyRing, ring

from . import qq

__all__ = [
    "Controls",
    "ControlPoint",
    "control_ring",
    "bareiss",
    "det_ring",
    "berkowitz_det",
    "berkowitz_det_flint",
    "to_flint",
    "det_fraction",
    "solve_fraction",
    "row_echelon_fraction",
    "evaluate",
    "rank_fraction",
]


@dataclass(frozen=True)
class Controls:
    """The polynomial ring ``QQ[v_1..v_Nc, w_1..w_Nc, l_1..l_{Nc-2}]`` of a control sequence."""

    Nc: int
    """Control horizon: the number of held pairs ``(v_j, w_j)``."""
    ring: PolyRing
    """The sympy polynomial ring over ``QQ``."""
    v: tuple
    """Generators ``v_1..v_Nc`` (0-based tuple: ``v[0]`` is the paper's ``v_1``)."""
    w: tuple
    """Generators ``w_1..w_Nc``."""
    lam: tuple
    """Generators ``lambda_1..lambda_{Nc-2}`` of (A.23)."""

    @property
    def one(self):
        """The ring's one."""
        return self.ring.one

    @property
    def zero(self):
        """The ring's zero."""
        return self.ring.zero

    def S(self, m: int) -> PolyElement:
        """Partial sum ``S_m = v_1 + ... + v_m`` (``S_0 = 0``)."""
        return sum(self.v[:m], self.ring.zero)

    def T(self, m: int) -> PolyElement:
        """Sum from the end ``T_m = v_{Nc-1} + ... + v_{Nc-m}`` used in (A.31)-(A.32)."""
        return sum((self.v[self.Nc - 1 - j] for j in range(1, m + 1)), self.ring.zero)

    def run(self, a: int, b: int) -> PolyElement:
        """Sum of the successive controls ``v_a + ... + v_b`` (1-based, inclusive)."""
        return sum(self.v[a - 1 : b], self.ring.zero)


@dataclass(frozen=True)
class ControlPoint:
    """A control sequence at a point (exact rationals), with the same interface as :class:`Controls`.

    The printed formulas of :mod:`liealg.chained.appendix` accept either, so they can be evaluated at a
    point without expanding products of many sums (Schwartz-Zippel checks).
    """

    Nc: int
    """Control horizon."""
    v: tuple
    """``v_1..v_Nc`` as Fractions."""
    w: tuple = ()
    """``w_1..w_Nc`` as Fractions (may be empty)."""
    lam: tuple = ()
    """``lambda_1..lambda_{Nc-2}`` as Fractions (may be empty)."""
    one: Fraction = Fraction(1)
    """The number one."""
    zero: Fraction = Fraction(0)
    """The number zero."""

    def S(self, m: int) -> Fraction:
        """Partial sum ``S_m``."""
        return sum(self.v[:m], Fraction(0))

    def T(self, m: int) -> Fraction:
        """``T_m = v_{Nc-1} + ... + v_{Nc-m}``."""
        return sum((self.v[self.Nc - 1 - j] for j in range(1, m + 1)), Fraction(0))

    def run(self, a: int, b: int) -> Fraction:
        """``v_a + ... + v_b`` (1-based, inclusive)."""
        return sum(self.v[a - 1 : b], Fraction(0))


def control_ring(Nc: int) -> Controls:
    """The ring of controls for horizon ``Nc``.

    Examples
    --------
    >>> C = control_ring(3)
    >>> C.S(2), C.T(1), C.lam
    (v1 + v2, v2, (l1,))
    """
    if Nc < 1:
        raise ValueError(f"the control horizon must be >= 1, got {Nc}")
    names = [f"v{j}" for j in range(1, Nc + 1)] + [f"w{j}" for j in range(1, Nc + 1)]
    names += [f"l{j}" for j in range(1, Nc - 1)]
    R, *gens = ring(",".join(names), QQ)
    return Controls(Nc, R, tuple(gens[:Nc]), tuple(gens[Nc : 2 * Nc]), tuple(gens[2 * Nc :]))


def _exquo(a: PolyElement, b: PolyElement) -> PolyElement:
    q, r = a.div(b)
    if r:
        raise ArithmeticError("inexact division in fraction-free elimination")
    return q


def bareiss(M: Sequence[Sequence[PolyElement]]) -> list:
    """Fraction-free elimination (Bareiss) without pivoting; returns the leading principal minors.

    ``result[k]`` is the determinant of the top-left ``(k+1) x (k+1)`` block, so the last entry
    is ``det M`` and ``result[k] / result[k-1]`` is the ``k``-th pivot ``U_{k,k}`` of ``M = L U``
    with ``L`` unit lower triangular.  Raises :class:`ZeroDivisionError` if a leading minor is the
    zero polynomial (then ``M`` has no LU factorisation without pivoting).

    Examples
    --------
    >>> from sympy import ring, QQ
    >>> R, x, y = ring("x,y", QQ)
    >>> bareiss([[x, 1], [1, y]])
    [x, x*y - 1]
    """
    m = len(M)
    if m == 0:
        return []
    A = [list(row) for row in M]
    if any(len(row) != m for row in A):
        raise ValueError("bareiss needs a square matrix")
    one = A[0][0].ring.one if isinstance(A[0][0], PolyElement) else 1
    prev = one
    minors = []
    for k in range(m):
        if not A[k][k]:
            raise ZeroDivisionError(f"leading principal minor {k + 1} is zero")
        minors.append(A[k][k])
        for i in range(k + 1, m):
            for j in range(k + 1, m):
                num = A[i][j] * A[k][k] - A[i][k] * A[k][j]
                A[i][j] = _exquo(num, prev) if isinstance(num, PolyElement) else num / prev
            A[i][k] = 0 * A[i][k]
        prev = A[k][k]
    return minors


def det_ring(M: Sequence[Sequence[PolyElement]], one=None) -> PolyElement:
    """Determinant over the sympy ring by :func:`bareiss` (with a row-pivot fallback).

    Examples
    --------
    >>> from sympy import ring, QQ
    >>> R, x = ring("x", QQ)
    >>> det_ring([[0, x], [x, 1]], one=R.one)
    -x**2
    """
    m = len(M)
    if m == 0:
        if one is None:
            raise ValueError("the determinant of an empty matrix needs the ring's one")
        return one
    try:
        return bareiss(M)[-1]
    except ZeroDivisionError:
        pass
    # pivoting Bareiss: swap in a row with a nonzero entry
    A = [list(row) for row in M]
    sign = 1
    prev = None
    for k in range(m):
        piv = next((i for i in range(k, m) if A[i][k]), None)
        if piv is None:
            return 0 * A[0][0]
        if piv != k:
            A[k], A[piv] = A[piv], A[k]
            sign = -sign
        for i in range(k + 1, m):
            for j in range(k + 1, m):
                num = A[i][j] * A[k][k] - A[i][k] * A[k][j]
                A[i][j] = num if prev is None else _exquo(num, prev)
            A[i][k] = 0 * A[i][k]
        prev = A[k][k]
    return A[m - 1][m - 1] * sign


def to_flint(p: PolyElement, ctx):
    """Convert a sympy ``PolyElement`` over ``QQ`` into a flint ``fmpq_mpoly`` of context ``ctx``."""
    import flint

    return ctx.from_dict({monom: flint.fmpq(int(c.numerator), int(c.denominator)) for monom, c in p.terms()})


def berkowitz_det(M: Sequence[Sequence], zero, one):
    """Determinant by Berkowitz's division-free algorithm, generic over the entries' type.

    ``zero`` and ``one`` are the entries' zero and one (Fractions, flint polynomials, ...).

    Examples
    --------
    >>> from fractions import Fraction as Q
    >>> berkowitz_det([[Q(1), Q(2)], [Q(3), Q(4)]], Q(0), Q(1))
    Fraction(-2, 1)
    """
    A = [list(row) for row in M]
    m = len(A)
    if m == 0:
        return one
    vec = [one, -A[0][0]]  # characteristic polynomial of the leading 1 x 1 block, highest degree first
    for r in range(1, m):
        # leading (r+1) x (r+1) block [[A_r, c], [d, a]]
        a = A[r][r]
        d = [A[r][j] for j in range(r)]
        X = [A[i][r] for i in range(r)]
        col = [one, -a]  # first column of the Toeplitz matrix: 1, -a, -d c, -d A_r c, ...
        for _ in range(r):
            col.append(-sum((d[i] * X[i] for i in range(r)), zero))
            X = [sum((A[i][j] * X[j] for j in range(r)), zero) for i in range(r)]
        vec = [sum((col[i - j] * vec[j] for j in range(r + 1) if 0 <= i - j < len(col)), zero) for i in range(r + 2)]
    return vec[-1] if m % 2 == 0 else -vec[-1]


def berkowitz_det_flint(M: Sequence[Sequence[PolyElement]]):
    """Determinant by Berkowitz's division-free algorithm on python-flint ``fmpq_mpoly``.

    The second, independent route for the determinants of the Appendix (another library, another
    algorithm than :func:`bareiss`).  Returns a flint polynomial in the generators of the
    entries' ring (same names, same order).

    Examples
    --------
    >>> from sympy import ring, QQ
    >>> R, x, y = ring("x,y", QQ)
    >>> str(berkowitz_det_flint([[x, 1], [1, y]]))
    'x*y - 1'
    """
    import flint

    if not M:
        raise ValueError("empty matrix")
    R = next(e.ring for row in M for e in row if isinstance(e, PolyElement))
    ctx = flint.fmpq_mpoly_ctx.get(tuple(str(g) for g in R.gens), "lex")
    A = [[to_flint(R(e), ctx) for e in row] for row in M]
    return berkowitz_det(A, ctx.from_dict({}), ctx.constant(1))


def evaluate(p, point: dict):
    """Evaluate a ring element at a point ``{generator: Fraction}`` (missing generators -> 0)."""
    R = p.ring
    vals = [point.get(g, 0) for g in R.gens]
    total = Fraction(0)
    for monom, c in p.terms():
        t = Fraction(int(c.numerator), int(c.denominator))
        for e, x in zip(monom, vals):
            if e:
                t *= Fraction(x) ** e
        total += t
    return total


def det_fraction(M: Sequence[Sequence[Fraction]]) -> Fraction:
    """Determinant of a rational matrix (:func:`liealg.exact.qq.det`, FLINT's ``fmpq_mat``).

    Examples
    --------
    >>> from fractions import Fraction as Q
    >>> det_fraction([[Q(1), Q(2)], [Q(3), Q(4)]])
    Fraction(-2, 1)
    """
    return qq.det(M)


def solve_fraction(M: Sequence[Sequence[Fraction]], b: Sequence[Fraction]) -> list:
    """Solve the square rational system ``M x = b`` exactly (raises ``ZeroDivisionError`` if singular)."""
    return qq.solve(M, b)


def row_echelon_fraction(rows: Sequence[Sequence[Fraction]]) -> tuple[list[list[Fraction]], list[int]]:
    """Reduced row echelon form and the pivot columns (:func:`liealg.exact.qq.rref`)."""
    return qq.rref(rows)


def rank_fraction(M: Sequence[Sequence[Fraction]]) -> int:
    """Rank of a rational matrix (:func:`liealg.exact.qq.rank`).

    Examples
    --------
    >>> from fractions import Fraction as Q
    >>> rank_fraction([[Q(1), Q(2)], [Q(2), Q(4)]])
    1
    """
    return qq.rank(M)
