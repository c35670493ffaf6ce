"""For fixed ``v`` the endpoint map is linear in ``w``: the matrix ``A(v)`` and exact surjectivity witnesses.

``(s_2, ..., s_n) = A(v) w`` (eq. (A.19)).  :func:`surjectivity_witness` finds exact ``v`` (with
``sum v = 0`` and ``sum v = 1``) where ``A(v)`` has full rank ``n - 1``, which with the dilation
``s(l v, w)_k = l^{k-2} s(v, w)_k`` proves that ``s`` is onto; :func:`hermite_multiplicity` is the
count of nodes that decides that rank.  Steering (:mod:`liealg.chained.steering`) solves ``A(v) w = y``.
"""

from __future__ import annotations

import random
from collections.abc import Sequence
from fractions import Fraction
from functools import cache

import flint
from sympy import QQ
from sympy.polys.rings import ring

from ..exact.qq import nonzero_maximal_minor, to_fraction
from .group import endpoint, exp_point, group_product

__all__ = ["w_matrix", "hermite_multiplicity", "hardest_target", "full_rank_v", "surjectivity_witness"]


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
    found: dict = {}
    for key, total in (("sum0", Fraction(0)), ("sum1", Fraction(1))):
        hit = full_rank_v(n, nc, total, rng, tries)
        if hit is None:
            return None
        found[key] = hit
    found["homogeneous"] = _homogeneity_holds(n, nc)
    if not found["homogeneous"]:
        return None
    return found


@cache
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
    names = ["l", "v", "w"] + [f"x{k}" for k in range(1, n + 1)] + [f"y{k}" for k in range(1, n + 1)]
    R, *g = ring(",".join(names), QQ)
    lam, v, w, x, y = g[0], g[1], g[2], g[3 : 3 + n], g[3 + n :]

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
