"""Which control horizons reach what: Jacobian rank and reachability certificates (Proposition 1).

The endpoint map (10)/(A.17) of ``Nc`` held moves ``(v_j, w_j)`` of the (2,n) chained system,
started at the identity, is a polynomial map ``s : Q^{2 Nc} -> Q^n``.  This module computes, for
given ``n`` and ``Nc``, the objects that decide Proposition 1 exactly:

- :func:`endpoint_polys` — ``s`` as polynomials of a sympy ring over ``QQ`` (built with the group
  law of :mod:`liealg.group`, nothing re-implemented);
- :func:`jacobian_rank_at` / :func:`generic_jacobian_rank` — the rank of ``ds/dnu`` at an exact
  point, and the generic rank it certifies (point rank <= generic rank <= ``min(n, 2 Nc)``);
- :func:`w_matrix` — for fixed ``v``, ``s`` is affine in ``w``: ``(s_2..s_n) = A(v) w``;
  :func:`surjectivity_witness` finds exact ``v`` (with ``sum v = 0`` and ``sum v = 1``) where
  ``A(v)`` has full rank ``n - 1``, which with the dilation ``s(l v, w)_k = l^{k-2} s(v, w)_k``
  proves that ``s`` is onto;
- :func:`groebner_certificate` — the reduced Groebner basis of ``(s_1, ..., s_{n-1}, s_n - 1)``;
  ``{1}`` means no complex (hence no real) control sequence reaches ``e_n``;
- :func:`nullstellensatz_certificate` / :func:`check_nullstellensatz` — an explicit identity
  ``s_n = sum_{k<n} c_k s_k`` in ``Q[v, w]`` (so ``1 = sum c_k s_k - (s_n - 1)``), whose cofactors
  come from the node polynomial ``prod_i (x - S_i)`` of the partial sums (the general argument)
  and which is checked by plain expansion;
- :func:`moment_identity_holds` — the moment form of ``s`` that the general argument rests on.

Exact linear algebra over :class:`fractions.Fraction` is done here by small Gauss-Jordan
routines (:func:`exact_rank`, :func:`solve_min_norm`); tests cross-check them with sympy's
``DomainMatrix``.  Indices are 0-based in code (``s[0]`` is the paper's ``s_1``).
"""
from __future__ import annotations

import random
from dataclasses import dataclass, field
from functools import lru_cache
from fractions import Fraction
from math import factorial
from typing import Sequence

from sympy import QQ
from sympy.polys.rings import ring

from .group import endpoint
from .polyring import row_echelon_fraction as _row_echelon

__all__ = [
    "to_fraction",
    "exact_rank",
    "solve_min_norm",
    "solve_exact",
    "nonzero_maximal_minor",
    "controls_ring",
    "endpoint_polys",
    "jacobian_rank_at",
    "generic_jacobian_rank",
    "w_matrix",
    "hardest_target",
    "hermite_multiplicity",
    "full_rank_v",
    "surjectivity_witness",
    "groebner_certificate",
    "nullstellensatz_certificate",
    "check_nullstellensatz",
    "sympy_route_terms",
    "jacobian_at",
    "jacobian_rank_mod_p",
    "moment_identity_holds",
    "generating_function_holds",
    "HorizonRow",
    "horizon_row",
    "horizon_table",
    "estimate_seconds",
    "row_estimate_seconds",
    "GROEBNER_MAX_N",
    "SYMPY_TERM_LIMIT",
    "RANK_EXPLANATION",
]

#: What a rank count does and does not prove (printed by ``verify horizon``).
RANK_EXPLANATION = (
    "The generic rank of ds/dnu is min(n, 2 Nc) (certified by the rank at one exact integer point, "
    "taken modulo a large prime, which is a lower bound, and the size, which is an upper bound). A rank < n (Nc < n/2) proves that "
    "s is not onto (its image has measure zero, Sard). A rank = n proves nothing about the hardest target "
    "e_n: for n/2 <= Nc <= n-1 the rank is n, the image has interior points (it even contains every "
    "target with s_1 != 0 when Nc = n-1), and yet e_n is unreachable; conversely full rank at Nc = n "
    "alone would not show that every target is reached. Hence each row carries a certificate: a "
    "Nullstellensatz identity s_n = sum c_k s_k from the node polynomial, expanded exactly (or, when too large, "
    "checked at exact random points with its Schwartz-Zippel bound), with a Groebner basis {1} as a second route "
    "where it fits (unreachable); or exact witnesses and a full-rank linear system in w (reachable, onto)."
)


# ---------------------------------------------------------------------------------------------
# exact linear algebra over Fractions
# ---------------------------------------------------------------------------------------------


def to_fraction(value) -> Fraction:
    """An exact rational (int, Fraction, sympy/gmpy rational, ``"p/q"`` string) as a Fraction.

    Examples
    --------
    >>> to_fraction("-3/4"), to_fraction(2)
    (Fraction(-3, 4), Fraction(2, 1))
    """
    if isinstance(value, Fraction):
        return value
    if isinstance(value, (int, str)):
        return Fraction(value)
    if isinstance(value, float):
        raise TypeError("a float is not an exact rational; pass a Fraction, int or 'p/q' string")
    try:
        return Fraction(int(value.numerator), int(value.denominator))
    except AttributeError:
        raise TypeError(f"cannot read {value!r} as an exact rational") from None


def _fmpq_mat(rows):
    import flint

    rows = [[to_fraction(x) for x in r] for r in rows]
    ncols = len(rows[0]) if rows else 0
    return flint.fmpq_mat(len(rows), ncols, [flint.fmpq(x.numerator, x.denominator) for r in rows for x in r])


def exact_rank(matrix: Sequence[Sequence]) -> int:
    """Rank of a matrix of exact rationals (python-flint ``fmpq_mat``).

    Examples
    --------
    >>> exact_rank([[1, 2], [2, 4]])
    1
    """
    if not matrix or not len(matrix[0]):
        return 0
    return _fmpq_mat(matrix).rank()


def _pivot_columns(matrix) -> list[int]:
    """Pivot columns of the reduced row echelon form (independent columns), by flint."""
    R, rank = _fmpq_mat(matrix).rref()
    cols = []
    for i in range(rank):
        cols.append(next(j for j in range(R.ncols()) if R[i, j] != 0))
    return cols


def nonzero_maximal_minor(matrix: Sequence[Sequence]) -> tuple[list[int], Fraction] | None:
    """Columns of a nonzero maximal (rows x rows) minor and its determinant, or ``None``.

    A replayable certificate that a wide matrix has full row rank (pivots and determinant by
    python-flint ``fmpq_mat``).

    Examples
    --------
    >>> nonzero_maximal_minor([[1, 1, 1], [0, 1, 2]])
    ([0, 1], Fraction(1, 1))
    """
    rows = [[to_fraction(x) for x in r] for r in matrix]
    pivots = _pivot_columns(rows)
    if len(pivots) < len(rows):
        return None
    d = _fmpq_mat([[r[c] for c in pivots] for r in rows]).det()
    return pivots, Fraction(int(d.p), int(d.q))


def solve_min_norm(matrix: Sequence[Sequence], rhs: Sequence) -> list[Fraction]:
    """The least-norm exact solution of ``A x = b`` for ``A`` of full row rank.

    ``x = A^T (A A^T)^{-1} b``; raises ``ValueError`` when ``A`` is rank deficient.

    Examples
    --------
    >>> solve_min_norm([[1, 1]], [2])
    [Fraction(1, 1), Fraction(1, 1)]
    """
    A = [[to_fraction(x) for x in r] for r in matrix]
    b = [to_fraction(x) for x in rhs]
    rows = len(A)
    gram = [[sum(a * c for a, c in zip(A[i], A[j])) for j in range(rows)] for i in range(rows)]
    aug = [gram[i] + [b[i]] for i in range(rows)]
    red, pivots = _row_echelon(aug)
    if pivots != list(range(rows)):
        raise ValueError("the matrix does not have full row rank")
    y = [red[i][rows] for i in range(rows)]
    cols = len(A[0]) if A else 0
    return [sum(A[i][j] * y[i] for i in range(rows)) for j in range(cols)]


def solve_exact(matrix: Sequence[Sequence], rhs: Sequence) -> list[Fraction] | None:
    """One exact solution of ``A x = b`` (free variables set to 0), or ``None`` if inconsistent.

    Examples
    --------
    >>> solve_exact([[1, 1], [2, 2]], [1, 2]), solve_exact([[1, 1], [2, 2]], [1, 3])
    ([Fraction(1, 1), Fraction(0, 1)], None)
    """
    A = [[to_fraction(x) for x in r] for r in matrix]
    b = [to_fraction(x) for x in rhs]
    cols = len(A[0]) if A else 0
    red, pivots = _row_echelon([A[i] + [b[i]] for i in range(len(A))])
    if cols in pivots:
        return None
    x = [Fraction(0)] * cols
    for r, c in enumerate(pivots):
        x[c] = red[r][cols]
    return x


# ---------------------------------------------------------------------------------------------
# the endpoint map as exact polynomials
# ---------------------------------------------------------------------------------------------


def controls_ring(nc: int, eliminate: bool = False):
    """The ring ``Q[v_1..v_Nc, w_1..w_Nc]`` and the control lists ``(vs, ws)`` in it.

    With ``eliminate=True`` the ring is ``Q[v_1..v_{Nc-1}, w_1..w_{Nc-1}]`` and
    ``v_Nc = -(v_1+...+v_{Nc-1})``, ``w_Nc = -(w_1+...+w_{Nc-1})``: the quotient of the full
    ring by ``(s_1, s_2)``, a ring isomorphism (so a Groebner basis ``{1}`` transfers).

    Examples
    --------
    >>> R, vs, ws = controls_ring(2, eliminate=True)
    >>> vs, ws
    ([v1, -v1], [w1, -w1])
    """
    if nc < 1:
        raise ValueError(f"Nc must be >= 1, got {nc}")
    free = nc - 1 if eliminate else nc
    names = [f"v{j}" for j in range(1, free + 1)] + [f"w{j}" for j in range(1, free + 1)]
    if not names:  # Nc = 1 eliminated: v_1 = w_1 = 0, use a dummy ring
        R, _ = ring("t", QQ)
        return R, [R.zero], [R.zero]
    R, *gens = ring(",".join(names), QQ)
    vs, ws = list(gens[:free]), list(gens[free:])
    if eliminate:
        vs.append(-sum(vs, R.zero))
        ws.append(-sum(ws, R.zero))
    return R, vs, ws


def endpoint_polys(n: int, nc: int, eliminate: bool = False):
    """The endpoint map from the identity, ``s = e^{Y_1}(0) ... e^{Y_Nc}(0)``, as ring elements.

    Returns ``(R, vs, ws, s)`` with ``s`` a list of ``n`` elements of ``R`` (see
    :func:`controls_ring` for ``eliminate``).

    Examples
    --------
    >>> R, vs, ws, s = endpoint_polys(3, 1)
    >>> s
    [v1, w1, 1/2*v1*w1]
    """
    R, vs, ws = controls_ring(nc, eliminate)
    return R, vs, ws, endpoint(vs, ws, n=n)


class _Jet:
    """A first-order jet ``value + sum_i grad_i d_i`` over Fractions (forward differentiation)."""

    __slots__ = ("val", "grad")

    def __init__(self, val, grad):
        self.val, self.grad = val, grad

    @staticmethod
    def _lift(x):
        return x if isinstance(x, _Jet) else _Jet(x, None)

    def __add__(self, o):
        o = self._lift(o)
        if o.grad is None:
            return _Jet(self.val + o.val, self.grad)
        if self.grad is None:
            return _Jet(self.val + o.val, o.grad)
        return _Jet(self.val + o.val, [a + b for a, b in zip(self.grad, o.grad)])

    __radd__ = __add__

    def __neg__(self):
        return _Jet(-self.val, None if self.grad is None else [-a for a in self.grad])

    def __sub__(self, o):
        return self + (-self._lift(o))

    def __rsub__(self, o):
        return (-self) + o

    def __mul__(self, o):
        o = self._lift(o)
        if o.grad is None:
            return _Jet(self.val * o.val, None if self.grad is None else [a * o.val for a in self.grad])
        if self.grad is None:
            return _Jet(self.val * o.val, [self.val * b for b in o.grad])
        return _Jet(self.val * o.val, [self.val * b + o.val * a for a, b in zip(self.grad, o.grad)])

    __rmul__ = __mul__


def jacobian_at(n: int, vs: Sequence, ws: Sequence) -> list[list[Fraction]]:
    """The exact ``n x 2 Nc`` Jacobian ``ds/d(v, w)`` at a rational point (forward jets through the group law).

    Examples
    --------
    >>> [[str(x) for x in row] for row in jacobian_at(3, [1], [2])]
    [['1', '0'], ['0', '1'], ['1', '1/2']]
    """
    point = [to_fraction(x) for x in list(vs) + list(ws)]
    size = len(point)
    jets = []
    for i, x in enumerate(point):
        grad = [Fraction(0)] * size
        grad[i] = Fraction(1)
        jets.append(_Jet(x, grad))
    nc = len(vs)
    s = endpoint(jets[:nc], jets[nc:], n=n)
    return [list(c.grad) if isinstance(c, _Jet) and c.grad is not None else [Fraction(0)] * size for c in s]


def jacobian_rank_at(n: int, vs: Sequence, ws: Sequence) -> int:
    """Exact rank of ``ds/d(v, w)`` (an ``n x 2 Nc`` matrix) at a rational point.

    The Jacobian comes from forward jets through the group law (:func:`jacobian_at`), its rank
    from python-flint ``fmpq_mat``.

    Examples
    --------
    >>> jacobian_rank_at(4, [1, 2], [3, 5])
    4
    """
    return exact_rank(jacobian_at(n, vs, ws))


#: The prime of :func:`jacobian_rank_mod_p` (a Mersenne prime, larger than every factorial denominator met).
JACOBIAN_PRIME = 2 ** 61 - 1


class _ModJet:
    """A first-order jet over ``Z/p`` (Fractions are mapped by their inverse denominators mod p)."""

    __slots__ = ("val", "grad")
    p = JACOBIAN_PRIME

    def __init__(self, val, grad):
        self.val, self.grad = val, grad

    @classmethod
    def _lift(cls, x):
        if isinstance(x, _ModJet):
            return x
        x = to_fraction(x) if not isinstance(x, int) else x
        if isinstance(x, Fraction):
            x = x.numerator * pow(x.denominator, -1, cls.p)
        return _ModJet(x % cls.p, None)

    def __add__(self, o):
        o, p = self._lift(o), self.p
        if o.grad is None or self.grad is None:
            return _ModJet((self.val + o.val) % p, self.grad if o.grad is None else o.grad)
        return _ModJet((self.val + o.val) % p, [(a + b) % p for a, b in zip(self.grad, o.grad)])

    __radd__ = __add__

    def __neg__(self):
        return _ModJet(-self.val % self.p, None if self.grad is None else [-a % self.p for a in self.grad])

    def __sub__(self, o):
        return self + (-self._lift(o))

    def __rsub__(self, o):
        return (-self) + o

    def __mul__(self, o):
        o, p = self._lift(o), self.p
        if o.grad is None:
            return _ModJet(self.val * o.val % p, None if self.grad is None else [a * o.val % p for a in self.grad])
        if self.grad is None:
            return _ModJet(self.val * o.val % p, [self.val * b % p for b in o.grad])
        return _ModJet(self.val * o.val % p, [(self.val * b + o.val * a) % p for a, b in zip(self.grad, o.grad)])

    __rmul__ = __mul__


def jacobian_rank_mod_p(n: int, vs: Sequence[int], ws: Sequence[int]) -> int:
    """Rank modulo :data:`JACOBIAN_PRIME` of ``ds/d(v, w)`` at an integer point: a lower bound of the exact rank.

    At an integer point every entry is a rational whose denominator divides a product of
    factorials ``k!`` with ``k < n < p``, so it reduces mod ``p``; a minor nonzero mod ``p`` is a
    nonzero rational, hence rank over ``Q`` >= rank mod ``p``.  About 30x faster than Fractions.

    Examples
    --------
    >>> jacobian_rank_mod_p(4, [1, 2], [3, 5])
    4
    """
    import flint

    if not all(isinstance(x, int) or to_fraction(x).denominator == 1 for x in list(vs) + list(ws)):
        raise ValueError("the modular rank needs an integer point")
    point = [int(to_fraction(x)) for x in list(vs) + list(ws)]
    size = len(point)
    jets = [_ModJet(x % JACOBIAN_PRIME, [1 if j == i else 0 for j in range(size)]) for i, x in enumerate(point)]
    nc = len(vs)
    s = endpoint(jets[:nc], jets[nc:], n=n)
    rows = [c.grad if isinstance(c, _ModJet) and c.grad is not None else [0] * size for c in s]
    return flint.nmod_mat(n, size, [x for r in rows for x in r], JACOBIAN_PRIME).rank()


def generic_jacobian_rank(n: int, nc: int, rng: random.Random | None = None, tries: int = 3) -> dict:
    """Generic rank of ``ds/dnu``, certified when a point reaches the bound ``min(n, 2 Nc)``.

    The rank at any point is at most the generic rank, which is at most ``min(n, 2 Nc)``; so one
    exact point of rank ``min(n, 2 Nc)`` certifies the generic rank.  The points are integers in
    ``[-60, 60]``; the rank is first taken modulo a large prime (:func:`jacobian_rank_mod_p`, a
    lower bound of the rank over ``Q``), and over ``Q`` (:func:`jacobian_rank_at`) when that falls
    short.  Returns a dict with ``rank``, ``upper_bound``, ``certified``, ``method`` and the
    ``point`` (``"p/q"`` strings).

    Examples
    --------
    >>> generic_jacobian_rank(5, 2, random.Random(0))["rank"]
    4
    """
    rng = rng or random.Random(0)
    upper = min(n, 2 * nc)
    best = -1
    best_point: list = []
    method = ""
    for _ in range(tries):
        point = [rng.randint(-60, 60) for _ in range(2 * nc)]
        r = jacobian_rank_mod_p(n, point[:nc], point[nc:])
        how = f"rank mod {JACOBIAN_PRIME} (a lower bound of the rank over Q) at an integer point"
        if r < upper:
            r = jacobian_rank_at(n, point[:nc], point[nc:])
            how = "exact rank over Q at an integer point"
        if r > best:
            best, best_point, method = r, point, how
        if best == upper:
            break
    return {
        "rank": best,
        "upper_bound": upper,
        "certified": best == upper,
        "method": method,
        "point": {"v": [str(x) for x in best_point[:nc]], "w": [str(x) for x in best_point[nc:]]},
    }


def w_matrix(vs: Sequence, n: int) -> list[list[Fraction]]:
    """``A(v)``, the ``(n-1) x Nc`` matrix with ``(s_2, ..., s_n) = A(v) w`` for fixed ``v``.

    For fixed ``v`` the endpoint from the identity is linear in ``w`` (eq. (A.19)); column ``j``
    is computed as the endpoint of ``(v, e_j)`` with the group law.

    Examples
    --------
    Two moves with ``sum v = 0`` give a rank-1 map in ``w`` for ``n = 3``:

    >>> w_matrix([1, -1], 3)
    [[Fraction(1, 1), Fraction(1, 1)], [Fraction(-1, 2), Fraction(-1, 2)]]
    """
    import flint

    vs = [to_fraction(v) for v in vs]
    nc = len(vs)
    fv = [flint.fmpq(v.numerator, v.denominator) for v in vs]  # flint rationals: ~7x faster than Fraction
    cols = []
    for j in range(nc):
        e = [flint.fmpq(0)] * nc
        e[j] = flint.fmpq(1)
        cols.append([Fraction(int(x.p), int(x.q)) for x in (flint.fmpq(c) for c in endpoint(fv, e, n=n)[1:])])
    return [[cols[j][i] for j in range(nc)] for i in range(n - 1)]


def hermite_multiplicity(vs: Sequence) -> int:
    """``M(v)``: distinct partial sums among ``S_0..S_Nc`` plus the distinct nodes of zero moves.

    The general argument: ``w -> (s_2..s_n)`` has rank ``n - 1`` iff ``M(v) >= n`` (a left kernel
    vector is a polynomial of degree ``<= n-1`` vanishing on the nodes, doubly at zero moves).
    Tested exhaustively for ``v`` in ``{-2..2}^Nc``, ``n <= 5``, ``Nc <= 5`` and by hypothesis.

    Examples
    --------
    >>> hermite_multiplicity([1, 1, -2]), hermite_multiplicity([0, 1, -1])
    (3, 3)
    """
    sums = [Fraction(0)]
    for v in vs:
        sums.append(sums[-1] + to_fraction(v))
    return len(set(sums)) + len({sums[j + 1] for j, v in enumerate(vs) if to_fraction(v) == 0})


def hardest_target(n: int) -> list[Fraction]:
    """``e_n = (0, ..., 0, 1)``, the target along the deepest bracket.

    Examples
    --------
    >>> [int(c) for c in hardest_target(3)]
    [0, 0, 1]
    """
    return [Fraction(0)] * (n - 1) + [Fraction(1)]


def _candidate_vs(nc: int, total: Fraction, rng: random.Random, tries: int):
    """A canonical ``v`` with distinct partial sums and sum ``total``, then random ones."""
    if nc == 1:
        yield [total]
        return
    yield [Fraction(1)] * (nc - 1) + [total - (nc - 1)]
    for _ in range(tries):
        head = [Fraction(rng.randint(-9, 9), rng.randint(1, 5)) for _ in range(nc - 1)]
        yield head + [total - sum(head)]


def full_rank_v(n: int, nc: int, total, rng: random.Random | None = None, tries: int = 4) -> dict | None:
    """An exact ``v`` with ``sum v = total`` where ``A(v)`` has rank ``n - 1``, or ``None``.

    Tries the uniform ``v = total/nc`` (when ``total != 0``), ``(1, ..., 1, total - (nc-1))`` and
    ``tries`` random ones.  Returns ``{"v": [...], "minor": {"columns", "det"}}`` (1-based columns).

    Examples
    --------
    >>> full_rank_v(4, 3, 1)["v"]
    ['1/3', '1/3', '1/3']
    >>> full_rank_v(4, 3, 0) is None
    True
    """
    rng = rng or random.Random(0)
    total = to_fraction(total)
    candidates = ([[total / nc] * nc] if total != 0 else []) + list(_candidate_vs(nc, total, rng, tries))
    for vs in candidates:
        minor = nonzero_maximal_minor(w_matrix(vs, n))
        if minor is not None:
            cols, det = minor
            return {"v": [str(x) for x in vs], "minor": {"columns": [c + 1 for c in cols], "det": str(det)}}
    return None


def surjectivity_witness(n: int, nc: int, rng: random.Random | None = None, tries: int = 4) -> dict | None:
    """Exact ``v`` with ``sum v = 0`` and with ``sum v = 1`` where ``A(v)`` has rank ``n - 1``.

    This proves ``s`` onto: for a target ``y``, if ``y_1 = 0`` solve ``A(v0) w = (y_2..y_n)``; if
    ``y_1 != 0`` take ``v = y_1 v1`` (so ``sum v = y_1``); ``s_k`` is homogeneous of degree ``k-2``
    in ``v`` (checked on the polynomials), so ``A(y_1 v1) = diag(y_1^{k-2}) A(v1)`` keeps full rank,
    and solve for ``w``.  Returns ``None`` when no tried ``v`` gives full rank (which does *not*
    prove anything; the Groebner certificate decides those rows).

    Examples
    --------
    >>> wit = surjectivity_witness(3, 3)
    >>> wit["sum0"]["v"], wit["sum0"]["minor"]["det"]
    (['1', '1', '-2'], '-1')
    """
    rng = rng or random.Random(0)
    found = {}
    for key, total in (("sum0", Fraction(0)), ("sum1", Fraction(1))):
        hit = full_rank_v(n, nc, total, rng, tries)
        if hit is None:
            return None
        found[key] = hit
    found["homogeneous"] = _homogeneity_holds(n, nc)
    if not found["homogeneous"]:
        return None
    return found


@lru_cache(maxsize=None)
def _homogeneity_holds(n: int, nc: int | None = None) -> bool:
    """``s_1 = sum v``; ``s_k`` (k >= 2) is linear in ``w`` and homogeneous of degree ``k-2`` in ``v``.

    Checked once per ``n`` for every ``Nc`` at once, on small identities in ``Q[l, x, y, v, w]``:
    the dilation ``d_l(x) = (l x_1, x_2, l x_3, ..., l^{n-2} x_n)`` is an automorphism of the group
    law (A.16), ``d_l(e^{Y(v, w)}(0)) = e^{Y(l v, w)}(0)``, and ``e^{Y(v, 0)}(0) = (v, 0, ..., 0)``.
    Hence ``s(l v, w) = d_l(s(v, w))`` for any number of moves (a product of images), the degree
    ``k-2`` in ``v``.  Linearity in ``w``: every monomial of components ``2..n`` of ``x . y``
    has degree 1 jointly in ``x_2..x_n, y_2..y_n`` (coefficients in ``y_1``), and those
    of ``e^{Y(v, w)}(0)`` are linear in ``w``, so by induction on the moves ``(s_2..s_n)`` is
    linear in ``(w_1..w_Nc)``; and ``s_1 = sum v`` since the first component adds.  ``nc`` is
    accepted for compatibility and ignored.
    """
    from .group import exp_point, group_product

    names = ["l", "v", "w"] + [f"x{k}" for k in range(1, n + 1)] + [f"y{k}" for k in range(1, n + 1)]
    R, *g = ring(",".join(names), QQ)
    lam, v, w, x, y = g[0], g[1], g[2], g[3:3 + n], g[3 + n:]

    def dil(p):
        return [lam * p[0]] + [p[k] * (lam ** (k - 1) if k > 1 else 1) for k in range(1, n)]

    if dil(group_product(list(x), list(y))) != group_product(dil(list(x)), dil(list(y))):
        return False
    if dil(exp_point(v, w, n)) != exp_point(lam * v, w, n):
        return False
    if exp_point(v, R.zero, n) != [v] + [R.zero] * (n - 1):
        return False
    prod = group_product(list(x), list(y))
    if prod[0] != x[0] + y[0]:
        return False
    for k in range(1, n):
        for monom in prod[k].monoms():
            if sum(monom[3 + i] for i in range(1, n)) + sum(monom[3 + n + i] for i in range(1, n)) != 1:
                return False
    return all(m[2] == 1 for k in range(1, n) for m in exp_point(v, w, n)[k].monoms())


# ---------------------------------------------------------------------------------------------
# unreachability certificates
# ---------------------------------------------------------------------------------------------


def groebner_certificate(n: int, nc: int, method: str = "buchberger", eliminate: bool = True) -> list[str]:
    """Reduced Groebner basis (grevlex) of ``(s_1, ..., s_{n-1}, s_n - 1)``, as strings.

    ``["1"]`` proves that no complex, hence no real, control sequence of ``Nc`` moves reaches
    ``e_n``, with no case distinction (zero moves, vanishing partial sums, ``v_{Nc-1} = 0`` are
    all points of the variety that is shown empty).  With ``eliminate`` the linear equations
    ``s_1 = sum v``, ``s_2 = sum w`` are solved first (see :func:`controls_ring`; for ``n = 2``
    nothing is eliminated, as ``s_2 = 1`` is the target equation).  ``method`` is
    sympy's ``"buchberger"`` or ``"f5b"``.

    Examples
    --------
    >>> groebner_certificate(4, 3)
    ['1']
    """
    from sympy.polys.groebnertools import groebner

    if n < 3:  # s_2 - 1 is then the last generator: w_Nc may not be eliminated from s_2 = 0
        eliminate = False
    R, vs, ws, s = endpoint_polys(n, nc, eliminate=eliminate)
    gens = [p for p in s[: n - 1] if p] + [s[n - 1] - 1]
    basis = groebner(gens, R, method=method)
    return [str(g.as_expr()) for g in basis]


def nullstellensatz_certificate(n: int, nc: int):
    """Cofactors ``c_1..c_{n-1}`` in ``Q[v, w]`` with ``s_n = sum_k c_k s_k`` (Nc <= n-1, n >= 3), by sympy.

    Hence ``1 = sum_k c_k s_k - (s_n - 1)``: a Nullstellensatz certificate that
    ``s_1 = ... = s_{n-1} = 0, s_n = 1`` has no solution.  This is the *derivation* route, in the
    ring of :func:`endpoint_polys` (variables ``v, w``): ``c_2..c_{n-1}`` are the Taylor
    coefficients of the node polynomial ``g(t) = (Y_0 - t)^{n-1-Nc} prod_{i<Nc} (Y_i - t)``,
    ``Y_i = s_1 - S_i`` (:func:`liealg.certificate.node_polynomial`, computed here in sympy), and
    ``c_1`` is obtained by exact division of ``s_n - sum_{k>=2} c_k s_k`` by ``s_1`` (it must
    divide: the general argument).  :mod:`liealg.certificate` gives ``c_1`` in closed form instead
    and checks the identity in flint or at points; the identity is *checked* by
    :func:`check_nullstellensatz` (expansion), independently of either derivation.

    Returns ``(R, cofactors)``; raises ``ValueError`` when the sizes are outside the argument
    (``Nc >= n``, or ``n = 2``) or the division is not exact.

    Examples
    --------
    >>> R, c = nullstellensatz_certificate(4, 3)
    >>> check_nullstellensatz(4, 3, c, R)
    True
    """
    from .certificate import node_polynomial

    if n < 3 or not 1 <= nc <= n - 1:
        raise ValueError(f"no node-polynomial certificate for n = {n}, Nc = {nc} (needs n >= 3 and Nc <= n-1)")
    R, vs, ws, s = endpoint_polys(n, nc)
    X = s[0]
    Y, acc = [], R.zero
    for j in range(nc):
        Y.append(X - acc)
        acc = acc + vs[j]
    g = node_polynomial(n, nc, Y, R.one)
    lead = QQ((-1) ** n, factorial(n - 1))
    cof = [R.zero] * (n - 1)
    for m in range(1, n - 1):
        cof[m] = g[m] * QQ(factorial(m)) * lead
    r = s[n - 1] - sum((cof[k] * s[k] for k in range(1, n - 1)), R.zero)
    q, rem = r.div([s[0]])
    if rem:
        raise ValueError("the remainder is not divisible by s_1: the derivation does not apply")
    cof[0] = q[0]
    return R, cof


def check_nullstellensatz(n: int, nc: int, cofactors: Sequence, R=None) -> bool:
    """Expand ``sum_k c_k s_k - s_n`` and test it is the zero polynomial.

    ``cofactors`` are elements of the ring of :func:`endpoint_polys` ``(n, nc)`` (or of ``R``,
    a ring with the same generators); ``s`` is recomputed from the group law here.

    Examples
    --------
    >>> R, c = nullstellensatz_certificate(5, 2)
    >>> check_nullstellensatz(5, 2, c, R)
    True
    """
    R0, vs, ws, s = endpoint_polys(n, nc)
    if R is not None and R.symbols != R0.symbols:
        raise ValueError("cofactors live in a ring with other generators")
    if len(cofactors) != n - 1:
        raise ValueError(f"expected {n - 1} cofactors, got {len(cofactors)}")
    total = sum((R0(c) * s[k] for k, c in enumerate(cofactors)), R0.zero) - s[n - 1]
    return total == R0.zero


def sympy_route_terms(n: int, nc: int) -> int:
    """Terms of ``s_n`` in ``Q[v, w]``, ``C(n+Nc-3, Nc-1) Nc``: the size of the sympy route.

    Examples
    --------
    >>> sympy_route_terms(16, 15)
    601749000
    """
    from math import comb

    return comb(n + nc - 3, nc - 1) * nc if n >= 3 else 1


def _pow(p, e: int, R):
    """``p**e`` in a sympy ring, with ``0**0 = 1`` (the ring raises on it)."""
    return R.one if e == 0 else p**e


def moment_identity_holds(n: int, nc: int) -> bool:
    """The moment form of the endpoint map, as an identity in ``Q[v, w]``.

    ``s_k = -1/(k-1)! sum_j w_j ((X - S_j)^{k-1} - (X - S_{j-1})^{k-1}) / v_j`` for ``k = 2..n``,
    with ``S_j = v_1 + ... + v_j`` and ``X = S_Nc = s_1``; the quotient is the polynomial
    ``-sum_{i<k-1} a^i b^{k-2-i}`` with ``a = X - S_j``, ``b = X - S_{j-1}`` (so ``v_j = 0`` is
    included: it is ``G'(S_j)``).  Equivalently ``s_k = int w(t) (X - x_1(t))^{k-2}/(k-2)! dt``.
    Checked in python-flint in the variables ``Y_j = X - S_j`` (``v_j = Y_{j-1} - Y_j``, an
    invertible linear change, so the identity transfers to ``Q[v, w]``), where it reads
    ``s_k = 1/(k-1)! sum_j w_j h_{k-2}(Y_{j-1}, Y_j)``; ``s`` is the group law's.

    Examples
    --------
    >>> moment_identity_holds(5, 3)
    True
    """
    import flint

    from .certificate import endpoint_flint

    ctx, Y, w, s = endpoint_flint(n, nc)
    if s[0] != Y[0]:
        return False
    for k in range(2, n + 1):
        total = ctx.from_dict({})
        for j in range(1, nc + 1):
            a, b = Y[j - 1], Y[j]
            h = sum((a ** i * b ** (k - 2 - i) for i in range(k - 1)), ctx.from_dict({}))
            total = total + w[j - 1] * h
        if s[k - 1] != total * flint.fmpq(1, factorial(k - 1)):
            return False
    return True


def generating_function_holds(n: int) -> bool:
    """The group law (A.16) and the flow (A.18) in generating-function form, for this ``n``.

    With ``G_x(t) = sum_{k=2}^n x_k t^{k-2}`` (mod ``t^{n-1}``): ``G_{x.y} = e^{y_1 t} G_x + G_y``
    and ``G_{e^Y(0)} = w (e^{v t} - 1)/(v t)``.  These two facts, with
    ``e^{v t} e^{(X - S_j) t} = e^{(X + v - S_j) t}``, give by induction on the moves
    ``G_s(t) = sum_j w_j (e^{(X-S_{j-1}) t} - e^{(X-S_j) t})/(v_j t)``, i.e. the moment form of
    :func:`moment_identity_holds`, for every ``n`` at once.  Here both facts are checked
    coefficient by coefficient for symbolic ``x, y, v, w`` (the ``n``-independent step is the
    Cauchy product of two power series).

    Examples
    --------
    >>> generating_function_holds(6)
    True
    """
    from .group import exp_point, group_product

    names = [f"x{k}" for k in range(1, n + 1)] + [f"y{k}" for k in range(1, n + 1)] + ["v", "w"]
    R, *gens = ring(",".join(names), QQ)
    x, y, v, w = gens[:n], gens[n : 2 * n], gens[2 * n], gens[2 * n + 1]
    prod = group_product(list(x), list(y))
    for k in range(2, n + 1):  # coefficient of t^{k-2} of e^{y1 t} G_x + G_y
        series = sum((_pow(y[0], m, R) * QQ(1, factorial(m)) * x[k - 1 - m] for m in range(0, k - 1)), R.zero) + y[k - 1]
        if prod[k - 1] != series:
            return False
    point = exp_point(v, w, n)
    if point[0] != v:
        return False
    return all(point[k - 1] == w * _pow(v, k - 2, R) * QQ(1, factorial(k - 1)) for k in range(2, n + 1))


# ---------------------------------------------------------------------------------------------
# the table of verify horizon
# ---------------------------------------------------------------------------------------------


@dataclass
class HorizonRow:
    """One control horizon ``Nc``: what it reaches and the certificate."""

    nc: int
    """The control horizon (number of held moves)."""
    jacobian_rank: int
    """Generic rank of ``ds/dnu`` (see :data:`RANK_EXPLANATION`)."""
    jacobian: dict
    """The rank certificate of :func:`generic_jacobian_rank`."""
    hardest_reachable: bool | None
    """Whether ``e_n`` is reached (``None``: undecided)."""
    surjective: bool | None
    """Whether every target is reached (``None``: undecided)."""
    certificate: dict
    """``{"kind": ..., "strength": ..., ...}``: kind ``"groebner+nullstellensatz"``, ``"nullstellensatz"``
    (Groebner route skipped), ``"full-rank-in-w"`` or ``"none"``; strength ``"exact"``,
    ``"probabilistic"`` or ``None`` (undecided)."""
    witness: dict | None = None
    """Exact controls reaching ``e_n`` (``"p/q"`` strings), or ``None``."""
    seconds: float = 0.0
    """Wall time of the row."""
    notes: list = field(default_factory=list)
    """Remarks on the row (e.g. what the rank shows)."""

    def to_json(self) -> dict:
        return {
            "nc": self.nc,
            "jacobian_rank": self.jacobian_rank,
            "jacobian": self.jacobian,
            "hardest_reachable": self.hardest_reachable,
            "surjective": self.surjective,
            "certificate": self.certificate,
            "witness": self.witness,
            "seconds": round(self.seconds, 4),
            "notes": self.notes,
        }


#: Largest ``n`` for which the Groebner route (a second, independent certificate) runs by default;
#: beyond it its cost grows about 12x per ``n`` (69 s at n = 9, Nc = 8) and it is reported as skipped.
GROEBNER_MAX_N = 8
#: Largest size (terms of ``s_n`` in ``Q[v, w]``, :func:`sympy_route_terms`) of the sympy derivation route.
SYMPY_TERM_LIMIT = 7000


def _groebner_seconds(n: int, nc: int) -> float:
    """Both Groebner algorithms for one row (measured to n = 8, Nc = 7: about 20 s; 4x cheaper per Nc below)."""
    top = {2: 0.05, 3: 0.05, 4: 0.05, 5: 0.15, 6: 0.3, 7: 1.5, 8: 20.0}
    top_cost = top.get(n, top[8] * 12.0 ** (n - 8))
    return top_cost / 4.0 ** (n - 1 - nc)


def row_estimate_seconds(n: int, nc: int, groebner: bool | None = None) -> float:
    """A conservative wall-time estimate of :func:`horizon_row` (2-core machine, measured, noisy).

    Examples
    --------
    >>> row_estimate_seconds(16, 15) < 10
    True
    """
    from .certificate import estimate_seconds as cert_seconds

    jac = 0.01 + 1e-4 * n * n * nc
    if n < 3 or nc >= n:
        return jac + 0.05 + 2e-5 * n * n * nc * nc
    groebner = n <= GROEBNER_MAX_N if groebner is None else groebner
    total = jac + 1.5 * cert_seconds(n, nc)
    if groebner:
        total += _groebner_seconds(n, nc)
    if sympy_route_terms(n, nc) <= SYMPY_TERM_LIMIT:
        total += 1e-4 * sympy_route_terms(n, nc)
    if nc == n - 1:
        total += 4e-5 * n * n * nc * nc
    return total


def estimate_seconds(n: int, nc_max: int | None = None, groebner: bool | None = None) -> float:
    """A conservative wall-time estimate of :func:`horizon_table` (for budgets): the sum of the rows.

    The node-polynomial certificate (:mod:`liealg.certificate`) costs its term products; the
    Groebner route, where it runs (``n <= GROEBNER_MAX_N``), dominates up to n = 8.

    Examples
    --------
    >>> estimate_seconds(16) < 60
    True
    """
    nc_max = n + 1 if nc_max is None else nc_max
    return 0.1 + sum(row_estimate_seconds(n, nc, groebner) for nc in range(1, nc_max + 1))


def _witness_row(n, nc, jac, notes, rng) -> "HorizonRow | None":
    from .steering import steer

    wit = surjectivity_witness(n, nc, rng)
    if wit is None:
        return None
    vs, ws = steer([0] * n, hardest_target(n), nc=nc)
    reached = endpoint(vs, ws, n=n) == hardest_target(n)
    return HorizonRow(
        nc=nc,
        jacobian_rank=jac["rank"],
        jacobian=jac,
        hardest_reachable=reached,
        surjective=True,
        certificate={
            "kind": "full-rank-in-w",
            "strength": "exact",
            "argument": "for fixed v, (s_2..s_n) = A(v) w; A(v0) (sum v0 = 0) and A(v1) (sum v1 = 1) have "
            "rank n-1 (nonzero maximal minors below); s_k is homogeneous of degree k-2 in v, so "
            "A(l v1) = diag(l^(k-2)) A(v1) keeps rank n-1 for l != 0: every target (y_1 = 0 with v0, "
            "y_1 != 0 with v = y_1 v1) is reached",
            **wit,
        },
        witness={"v": [str(x) for x in vs], "w": [str(x) for x in ws], "replayed": reached},
        notes=notes,
    )


def _unreachable_row(n, nc, jac, notes, rng, groebner, second_method, term_limit) -> "HorizonRow":
    from .certificate import FORMULA, check_certificate

    cert = {"kind": "nullstellensatz", "ideal": "(s_1, ..., s_{n-1}, s_n - 1) in Q[v, w]"}
    # route 1: the node-polynomial identity, expanded in flint or at exact random points
    sub = rng.getrandbits(64)  # a seed of its own: the points replay with check_points(n, nc, random.Random(sub))
    ns = check_certificate(n, nc, "auto", rng=random.Random(sub), term_limit=term_limit, seed=sub)
    null = {"identity": "s_n = sum_{k<n} c_k s_k in Q[v_1..v_Nc, w_1..w_Nc], so 1 = sum c_k s_k - (s_n - 1)",
            "formula": FORMULA, "route": ns["route"], "strength": ns["strength"], "holds": ns["holds"],
            "check": {k: v for k, v in ns.items() if k not in ("formula", "holds", "route", "strength")}}
    if ns["route"] == "exact":
        null["expanded_to_zero"] = ns["holds"]
    strengths = [ns["strength"]] if ns["holds"] else []
    ok = ns["holds"]
    # route 2 (small sizes): the sympy derivation in Q[v, w], c_1 by exact division, expanded
    if sympy_route_terms(n, nc) <= SYMPY_TERM_LIMIT:
        try:
            R, cof = nullstellensatz_certificate(n, nc)
            expanded = check_nullstellensatz(n, nc, cof, R)
            null["sympy_route"] = {"method": "c_2..c_(n-1) from the node polynomial, c_1 by exact division by s_1 "
                                             "in Q[v, w] (sympy), identity expanded", "expanded_to_zero": expanded}
            null["cofactors"] = [str(c) for c in cof]
            if "expanded_to_zero" not in null:
                null["expanded_to_zero"] = expanded
            ok = ok and expanded
            if expanded:
                strengths.append("exact")
        except ValueError as exc:
            null["sympy_route"] = {"error": str(exc)}
            ok = False
    else:
        null["sympy_route"] = {"skipped": f"s_n has {sympy_route_terms(n, nc)} terms in Q[v, w] (> {SYMPY_TERM_LIMIT})"}
    cert["nullstellensatz"] = null
    # route 3 (n <= GROEBNER_MAX_N by default): Groebner bases by two algorithms
    groebner = n <= GROEBNER_MAX_N if groebner is None else groebner
    if groebner:
        basis = groebner_certificate(n, nc, "buchberger")
        cert.update({"kind": "groebner+nullstellensatz",
                     "eliminated": "v_Nc = -(v_1+...+v_{Nc-1}), w_Nc = -(w_1+...+w_{Nc-1}) (from s_1, s_2)",
                     "groebner_basis": basis, "method": "buchberger"})
        gb_ok = basis == ["1"]
        if second_method:
            cert["groebner_basis_f5b"] = groebner_certificate(n, nc, "f5b")
            gb_ok = gb_ok and cert["groebner_basis_f5b"] == ["1"]
        ok = ok and gb_ok
        if gb_ok:
            strengths.append("exact")
    else:
        cert["groebner"] = {"skipped": f"n = {n} > {GROEBNER_MAX_N}: the Groebner route costs about "
                                       f"{_groebner_seconds(n, nc):.0f} s here (12x per n beyond 8)"}
    strength = "exact" if "exact" in strengths else ("probabilistic" if strengths else None)
    cert["strength"] = strength if ok else None
    row = HorizonRow(nc=nc, jacobian_rank=jac["rank"], jacobian=jac, hardest_reachable=False if ok else None,
                     surjective=False if ok else None, certificate=cert, notes=notes)
    if not ok:
        notes.append("a certificate route did not confirm: undecided")
        return row
    if ns["strength"] == "probabilistic" and strength == "probabilistic":
        notes.append(f"the identity is checked at {ns['points']} exact random points (Schwartz-Zippel error <= "
                     f"{ns['error_bound']:.1e}); its full expansion ({ns['expansion_terms']} term products) is over the "
                     f"limit {term_limit}")
    if jac["rank"] == n:
        notes.append("rank = n although e_n is unreachable: a rank count proves nothing here")
    if nc == n - 1:  # for Nc <= n-2, A(v) has Nc < n-1 columns: never rank n-1
        off = full_rank_v(n, nc, 1, rng)
        if off is not None:
            cert["onto_off_s1_zero"] = {
                "statement": "every target with s_1 != 0 is reached (A(v) has rank n-1 at this v with sum v = 1; "
                "dilation v -> s_1 v)",
                **off,
            }
            notes.append("reaches every target with s_1 != 0: the image misses only part of the hyperplane s_1 = 0")
    return row


def horizon_row(n: int, nc: int, rng: random.Random | None = None, second_method: bool = True,
                groebner: bool | None = None, term_limit: int | None = None) -> HorizonRow:
    """Decide reachability of ``e_n`` and surjectivity for one horizon, with a certificate.

    For ``n >= 3`` and ``Nc <= n-1``, the node-polynomial identity ``s_n = sum c_k s_k``
    (:mod:`liealg.certificate`) is checked by the route that fits: expanded in flint (``exact``)
    or at exact random points (``probabilistic``, Schwartz-Zippel bound in the row); for small
    sizes also derived and expanded in sympy (:func:`nullstellensatz_certificate`), and for
    ``n <= GROEBNER_MAX_N`` (or ``groebner=True``) the Groebner basis of ``(s_1..s_{n-1}, s_n - 1)``
    is computed by two algorithms.  Every route that runs must confirm.  Otherwise exact
    surjectivity witnesses are searched (:func:`surjectivity_witness`) and ``e_n`` is reached by
    exact steering, replayed.  ``certificate["strength"]`` is the strongest route that confirmed.

    Parameters
    ----------
    n : int
        Dimension of the (2,n) chained system, ``n >= 2``.
    nc : int
        The control horizon (number of held moves), ``nc >= 1``.
    rng : random.Random, optional
        Source of the exact random points (default: seeded by ``n`` and ``nc``).
    second_method : bool
        Recompute the Groebner basis with a second algorithm (F5B) where it runs.
    groebner : bool, optional
        Force the Groebner route on or off (default: on for ``n <= GROEBNER_MAX_N``).
    term_limit : int, optional
        Largest expansion (term products) of the exact flint route; above it the random-point route.

    Returns
    -------
    HorizonRow
        The row: Jacobian rank, whether ``e_n`` is reached, whether ``s`` is onto, the certificate.
    """
    import time

    from .certificate import EXACT_TERM_LIMIT

    rng = rng or random.Random(f"horizon:{n}:{nc}")
    start = time.perf_counter()
    jac = generic_jacobian_rank(n, nc, rng)
    notes = []
    if jac["rank"] < n:
        notes.append("rank < n: the image has measure zero, so s is not onto (Sard)")
    if n >= 3 and nc <= n - 1:
        row = _unreachable_row(n, nc, jac, notes, rng, groebner, second_method,
                               EXACT_TERM_LIMIT if term_limit is None else term_limit)
    else:
        row = _witness_row(n, nc, jac, notes, rng)
        if row is None:
            row = HorizonRow(nc=nc, jacobian_rank=jac["rank"], jacobian=jac, hardest_reachable=None,
                             surjective=None, certificate={"kind": "none", "strength": None},
                             notes=notes + ["no surjectivity witness found: undecided"])
    row.seconds = time.perf_counter() - start
    return row


def horizon_table(n: int, nc_max: int | None = None, rng: random.Random | None = None, progress=None,
                  groebner: bool | None = None, term_limit: int | None = None) -> list[HorizonRow]:
    """:func:`horizon_row` for ``Nc = 1 .. nc_max`` (default ``n + 1``).

    Parameters
    ----------
    n : int
        Dimension of the (2,n) chained system.
    nc_max : int, optional
        Largest control horizon (default ``n + 1``).
    rng : random.Random, optional
        Source of the exact random points, shared by the rows.
    progress : callable, optional
        Called with a short message before each row.
    groebner, term_limit
        As for :func:`horizon_row`.

    Returns
    -------
    list of HorizonRow
        One row per control horizon, ``Nc = 1 .. nc_max``.
    """
    nc_max = n + 1 if nc_max is None else nc_max
    rows = []
    for nc in range(1, nc_max + 1):
        if progress is not None:
            progress(f"n = {n}, Nc = {nc}")
        rows.append(horizon_row(n, nc, rng, groebner=groebner, term_limit=term_limit))
    return rows
