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
from fractions import Fraction
from math import factorial
from typing import Sequence

from sympy import QQ
from sympy.polys.rings import ring

from .group import endpoint
from .polyring import det_fraction as _det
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
    "moment_identity_holds",
    "generating_function_holds",
    "HorizonRow",
    "horizon_row",
    "horizon_table",
    "estimate_seconds",
    "RANK_EXPLANATION",
]

#: What a rank count does and does not prove (printed by ``verify horizon``).
RANK_EXPLANATION = (
    "The generic rank of ds/dnu is min(n, 2 Nc) (certified by the rank at one exact rational point, "
    "which is a lower bound, and the size, which is an upper bound). A rank < n (Nc < n/2) proves that "
    "s is not onto (its image has measure zero, Sard). A rank = n proves nothing about the hardest target "
    "e_n: for n/2 <= Nc <= n-1 the rank is n, the image has interior points (it even contains every "
    "target with s_1 != 0 when Nc = n-1), and yet e_n is unreachable; conversely full rank at Nc = n "
    "alone would not show that every target is reached. Hence each row carries a certificate: a Groebner "
    "basis {1} plus an expanded Nullstellensatz identity (unreachable), or exact witnesses and a full-rank "
    "linear system in w (reachable, onto)."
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


def exact_rank(matrix: Sequence[Sequence]) -> int:
    """Rank of a matrix of exact rationals.

    Examples
    --------
    >>> exact_rank([[1, 2], [2, 4]])
    1
    """
    rows = [[to_fraction(x) for x in r] for r in matrix]
    return len(_row_echelon(rows)[1])


def nonzero_maximal_minor(matrix: Sequence[Sequence]) -> tuple[list[int], Fraction] | None:
    """Columns of a nonzero maximal (rows x rows) minor and its determinant, or ``None``.

    A replayable certificate that a wide matrix has full row rank.

    Examples
    --------
    >>> nonzero_maximal_minor([[1, 1, 1], [0, 1, 2]])
    ([0, 1], Fraction(1, 1))
    """
    rows = [[to_fraction(x) for x in r] for r in matrix]
    _, pivots = _row_echelon(rows)  # pivot columns of the echelon form are independent columns
    if len(pivots) < len(rows):
        return None
    return pivots, _det([[r[c] for c in pivots] for r in rows])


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


def jacobian_rank_at(n: int, vs: Sequence, ws: Sequence) -> int:
    """Exact rank of ``ds/d(v, w)`` (an ``n x 2 Nc`` matrix) at a rational point.

    Examples
    --------
    >>> jacobian_rank_at(4, [1, 2], [3, 5])
    4
    """
    nc = len(vs)
    R, gv, gw, s = endpoint_polys(n, nc)
    gens = list(gv) + list(gw)
    point = [QQ(to_fraction(x).numerator, to_fraction(x).denominator) for x in list(vs) + list(ws)]
    J = [[to_fraction(sk.diff(g)(*point)) for g in gens] for sk in s]
    return exact_rank(J)


def generic_jacobian_rank(n: int, nc: int, rng: random.Random | None = None, tries: int = 3) -> dict:
    """Generic rank of ``ds/dnu``, certified when a point reaches the bound ``min(n, 2 Nc)``.

    The rank at any point is at most the generic rank, which is at most ``min(n, 2 Nc)``; so one
    exact point of rank ``min(n, 2 Nc)`` certifies the generic rank.  Returns a dict with
    ``rank``, ``upper_bound``, ``certified`` and the ``point`` (``"p/q"`` strings).

    Examples
    --------
    >>> generic_jacobian_rank(5, 2, random.Random(0))["rank"]
    4
    """
    rng = rng or random.Random(0)
    upper = min(n, 2 * nc)
    best = -1
    best_point: list = []
    for _ in range(tries):
        point = [Fraction(rng.randint(-60, 60), rng.randint(1, 9)) for _ in range(2 * nc)]
        r = jacobian_rank_at(n, point[:nc], point[nc:])
        if r > best:
            best, best_point = r, point
        if best == upper:
            break
    return {
        "rank": best,
        "upper_bound": upper,
        "certified": best == upper,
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
    vs = [to_fraction(v) for v in vs]
    nc = len(vs)
    cols = []
    for j in range(nc):
        e = [Fraction(0)] * nc
        e[j] = Fraction(1)
        cols.append([to_fraction(x) for x in endpoint(vs, e, n=n)[1:]])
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


def _homogeneity_holds(n: int, nc: int) -> bool:
    """Every monomial of ``s_k`` (k >= 2) has degree ``k-2`` in ``v`` and 1 in ``w``; ``s_1 = sum v``."""
    R, vs, ws, s = endpoint_polys(n, nc)
    if s[0] != sum(vs, R.zero):
        return False
    for k in range(1, n):  # 0-based k is s_{k+1}: v-degree k-1
        for monom in s[k].monoms():
            if sum(monom[:nc]) != k - 1 or sum(monom[nc:]) != 1:
                return False
    return True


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


def _node_polynomial(R, vs, nc: int):
    """Coefficients (low to high) of ``omega(x) = prod_{i=0}^{Nc-1} (x - S_i)`` with ``S_0 = 0``.

    For ``Nc = 1`` the only move is zero on ``s_1 = 0``, and ``omega = x^2`` is used instead.
    """
    if nc == 1:
        return [R.zero, R.zero, R.one]
    coeffs = [R.one]  # polynomial in x with coefficients in R
    partial = R.zero
    for i in range(nc):
        root = partial  # S_i
        new = [R.zero] * (len(coeffs) + 1)
        for d, c in enumerate(coeffs):
            new[d + 1] += c
            new[d] -= root * c
        coeffs = new
        partial = partial + vs[i]
    return coeffs


def nullstellensatz_certificate(n: int, nc: int):
    """Cofactors ``c_1..c_{n-1}`` in ``Q[v, w]`` with ``s_n = sum_k c_k s_k`` (Nc <= n-1, n >= 3).

    Hence ``1 = sum_k c_k s_k - (s_n - 1)``: a Nullstellensatz certificate that
    ``s_1 = ... = s_{n-1} = 0, s_n = 1`` has no solution.  The cofactors come from the general
    argument: on ``s_1 = 0``, ``s_k = (-1)^k/(k-1)! mu(x^{k-1})`` with
    ``mu(G) = sum_j w_j G[S_{j-1}, S_j]``, and ``mu(x^{n-1-Nc} omega) = 0`` for the node
    polynomial ``omega`` (it vanishes at every node), which expresses ``s_n`` through
    ``s_2..s_{n-1}``; the remainder is divisible by ``s_1``, giving ``c_1``.  The identity is
    *checked* by :func:`check_nullstellensatz` (expansion), independently of this derivation.

    Returns ``(R, cofactors)``; raises ``ValueError`` when the sizes are outside the argument
    (``Nc >= n``, or ``n = 2``) or a division is not exact.

    Examples
    --------
    >>> R, c = nullstellensatz_certificate(4, 3)
    >>> check_nullstellensatz(4, 3, c, R)
    True
    """
    deg = 2 if nc == 1 else nc
    if n < 3 or deg > n - 1:
        raise ValueError(f"no node-polynomial certificate for n = {n}, Nc = {nc} (needs n >= 3 and Nc <= n-1)")
    R, vs, ws, s = endpoint_polys(n, nc)
    omega = _node_polynomial(R, vs, nc)
    shift = n - 1 - deg  # multiply omega by x^shift: degree n-1
    # mu(x^m) = (-1)^(m+1) m! s_{m+1} on s_1 = 0 (m >= 1); mu(1) = 0.
    lead = Fraction((-1) ** n * factorial(n - 1))  # coefficient of s_n (omega is monic)
    cof = [R.zero] * n  # cof[k] multiplies s_{k+1}
    for i, om in enumerate(omega[:-1]):
        m = shift + i
        if m == 0 or not om:
            continue
        cof[m] += om * ((-1) ** (m + 1) * factorial(m))
    # r = lead*s_n + sum cof[k] s_{k+1} vanishes on s_1 = 0, so r = q * s_1
    r = s[n - 1] * QQ(lead.numerator, lead.denominator) + sum((cof[k] * s[k] for k in range(n - 1)), R.zero)
    q, rem = r.div([s[0]])
    if rem:
        raise ValueError("the remainder is not divisible by s_1: the derivation does not apply")
    cof[0] -= q[0]
    # now lead*s_n + sum cof[k] s_{k+1} = 0, i.e. s_n = sum (-cof[k]/lead) s_{k+1}
    inv = QQ(-1, 1) / QQ(lead.numerator, lead.denominator)
    return R, [c * inv for c in cof[: n - 1]]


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


def _pow(p, e: int, R):
    """``p**e`` in a sympy ring, with ``0**0 = 1`` (the ring raises on it)."""
    return R.one if e == 0 else p**e


def moment_identity_holds(n: int, nc: int) -> bool:
    """The moment form of the endpoint map, as an identity in ``Q[v, w]``.

    ``s_k = -1/(k-1)! sum_j w_j ((X - S_j)^{k-1} - (X - S_{j-1})^{k-1}) / v_j`` for ``k = 2..n``,
    with ``S_j = v_1 + ... + v_j`` and ``X = S_Nc = s_1``; the quotient is the polynomial
    ``-sum_{i<k-1} a^i b^{k-2-i}`` with ``a = X - S_j``, ``b = X - S_{j-1}`` (so ``v_j = 0`` is
    included: it is ``G'(S_j)``).  Equivalently ``s_k = int w(t) (X - x_1(t))^{k-2}/(k-2)! dt``.

    Examples
    --------
    >>> moment_identity_holds(5, 3)
    True
    """
    R, vs, ws, s = endpoint_polys(n, nc)
    S = [R.zero]
    for v in vs:
        S.append(S[-1] + v)
    X = S[-1]
    for k in range(2, n + 1):
        total = R.zero
        for j in range(1, nc + 1):
            a, b = X - S[j], X - S[j - 1]
            quotient = -sum((_pow(a, i, R) * _pow(b, k - 2 - i, R) for i in range(k - 1)), R.zero)  # (a^{k-1}-b^{k-1})/(a-b), a-b = -v_j
            total += ws[j - 1] * quotient
        if s[k - 1] != total * QQ(-1, factorial(k - 1)):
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
    """``{"kind": ..., ...}``: ``"groebner+nullstellensatz"``, ``"full-rank-in-w"``, or ``"none"``."""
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


def estimate_seconds(n: int, nc_max: int | None = None) -> float:
    """A rough wall-time estimate of :func:`horizon_table` on a 2-core machine (for budgets).

    Measured: the Groebner rows dominate, the row ``Nc = n-1`` most (about 0.2 s at n = 6,
    1.3 s at n = 7, 18 s at n = 8, both algorithms), each row below it about 4x cheaper; growth
    is about 12x per ``n`` beyond 8 (extrapolated, not measured).
    """
    nc_max = n + 1 if nc_max is None else nc_max
    top = {2: 0.05, 3: 0.05, 4: 0.05, 5: 0.15, 6: 0.3, 7: 1.5, 8: 20.0}
    top_cost = top.get(n, top[8] * 12.0 ** (n - 8))
    total = 0.0
    for nc in range(1, nc_max + 1):
        if nc <= n - 1:
            total += top_cost / 4.0 ** (n - 1 - nc)
        else:
            total += 0.02 * n * n
    return total + 0.1


def horizon_row(n: int, nc: int, rng: random.Random | None = None, second_method: bool = True) -> HorizonRow:
    """Decide reachability of ``e_n`` and surjectivity for one horizon, with a certificate.

    Order of work (the verdict is computed, not assumed): first look for exact surjectivity
    witnesses (:func:`surjectivity_witness`); if none is found, compute the Groebner basis of
    ``(s_1..s_{n-1}, s_n - 1)``, recompute it with the second algorithm, and add the expanded
    Nullstellensatz identity; if the basis is not ``{1}`` the row stays undecided.
    """
    import time

    from .steering import steer

    rng = rng or random.Random(f"horizon:{n}:{nc}")
    start = time.perf_counter()
    jac = generic_jacobian_rank(n, nc, rng)
    notes = []
    if jac["rank"] < n:
        notes.append("rank < n: the image has measure zero, so s is not onto (Sard)")
    wit = surjectivity_witness(n, nc, rng)
    if wit is not None:
        vs, ws = steer([0] * n, hardest_target(n), nc=nc)
        reached = endpoint(vs, ws, n=n) == hardest_target(n)
        row = HorizonRow(
            nc=nc,
            jacobian_rank=jac["rank"],
            jacobian=jac,
            hardest_reachable=reached,
            surjective=True,
            certificate={
                "kind": "full-rank-in-w",
                "argument": "for fixed v, (s_2..s_n) = A(v) w; A(v0) (sum v0 = 0) and A(v1) (sum v1 = 1) have "
                "rank n-1 (nonzero maximal minors below); s_k is homogeneous of degree k-2 in v, so "
                "A(l v1) = diag(l^(k-2)) A(v1) keeps rank n-1 for l != 0: every target (y_1 = 0 with v0, "
                "y_1 != 0 with v = y_1 v1) is reached",
                **wit,
            },
            witness={"v": [str(x) for x in vs], "w": [str(x) for x in ws], "replayed": reached},
            notes=notes,
        )
    else:
        basis = groebner_certificate(n, nc, "buchberger")
        if basis == ["1"]:
            cert = {"kind": "groebner+nullstellensatz", "ideal": "(s_1, ..., s_{n-1}, s_n - 1) in Q[v, w]",
                    "eliminated": "v_Nc = -(v_1+...+v_{Nc-1}), w_Nc = -(w_1+...+w_{Nc-1}) (from s_1, s_2)",
                    "groebner_basis": basis, "method": "buchberger"}
            if second_method:
                cert["groebner_basis_f5b"] = groebner_certificate(n, nc, "f5b")
            try:
                R, cof = nullstellensatz_certificate(n, nc)
                cert["nullstellensatz"] = {
                    "identity": "s_n = sum_{k<n} c_k s_k in Q[v_1..v_Nc, w_1..w_Nc], so 1 = sum c_k s_k - (s_n - 1)",
                    "cofactors": [str(c) for c in cof],
                    "expanded_to_zero": check_nullstellensatz(n, nc, cof, R),
                }
            except ValueError as exc:
                cert["nullstellensatz"] = {"error": str(exc)}
            unreachable = basis == ["1"] and (not second_method or cert["groebner_basis_f5b"] == ["1"])
            row = HorizonRow(nc=nc, jacobian_rank=jac["rank"], jacobian=jac,
                             hardest_reachable=False if unreachable else None,
                             surjective=False if unreachable else None, certificate=cert, notes=notes)
            if jac["rank"] == n:
                notes.append("rank = n although e_n is unreachable: a rank count proves nothing here")
            off = full_rank_v(n, nc, 1, rng)
            if off is not None:
                cert["onto_off_s1_zero"] = {
                    "statement": "every target with s_1 != 0 is reached (A(v) has rank n-1 at this v with sum v = 1; "
                    "dilation v -> s_1 v)",
                    **off,
                }
                notes.append("reaches every target with s_1 != 0: the image misses only part of the hyperplane s_1 = 0")
        else:
            row = HorizonRow(nc=nc, jacobian_rank=jac["rank"], jacobian=jac, hardest_reachable=None,
                             surjective=None, certificate={"kind": "none", "groebner_basis": basis[:5]},
                             notes=notes + ["no witness found and the Groebner basis is not {1}: undecided"])
    row.seconds = time.perf_counter() - start
    return row


def horizon_table(n: int, nc_max: int | None = None, rng: random.Random | None = None, progress=None) -> list[HorizonRow]:
    """:func:`horizon_row` for ``Nc = 1 .. nc_max`` (default ``n + 1``)."""
    nc_max = n + 1 if nc_max is None else nc_max
    rows = []
    for nc in range(1, nc_max + 1):
        if progress is not None:
            progress(f"n = {n}, Nc = {nc}")
        rows.append(horizon_row(n, nc, rng))
    return rows
