"""Certificates that ``e_n`` is unreachable with ``Nc <= n-1`` moves, and the identities they rest on.

- :func:`groebner_certificate` — the reduced Groebner basis of ``(s_1, ..., s_{n-1}, s_n - 1)``;
  ``{1}`` means no complex (hence no real) control sequence reaches ``e_n``;
- :func:`nullstellensatz_certificate` / :func:`check_nullstellensatz` — an explicit identity
  ``s_n = sum_{k<n} c_k s_k`` in ``Q[v, w]`` (so ``1 = sum c_k s_k - (s_n - 1)``), whose cofactors
  come from the node polynomial ``prod_i (x - S_i)`` of the partial sums (the general argument)
  and which is checked by plain expansion;
- :func:`moment_identity_holds` / :func:`generating_function_holds` — the moment form of ``s``
  that the general argument rests on, and the group-law facts behind it.

The closed-form node-polynomial route, checked in flint or at points, is :mod:`liealg.chained.certificate`.
"""

from __future__ import annotations

from collections.abc import Sequence
from math import comb, factorial

import flint
from sympy import QQ
from sympy.polys.groebnertools import groebner
from sympy.polys.rings import ring

from .certificate import endpoint_flint, node_polynomial
from .endpoint_jacobian import endpoint_polys
from .group import exp_point, group_product

__all__ = [
    "groebner_certificate",
    "nullstellensatz_certificate",
    "check_nullstellensatz",
    "sympy_route_terms",
    "moment_identity_holds",
    "generating_function_holds",
]


def groebner_certificate(n: int, nc: int, method: str = "buchberger", eliminate: bool = True) -> list:
    """Reduced Groebner basis (grevlex) of ``(s_1, ..., s_{n-1}, s_n - 1)``, as sympy expressions.

    ``[1]`` proves that no complex, hence no real, control sequence of ``Nc`` moves reaches
    ``e_n``, with no case distinction (zero moves, vanishing partial sums, ``v_{Nc-1} = 0`` are
    all points of the variety that is shown empty).  With ``eliminate`` the linear equations
    ``s_1 = sum v``, ``s_2 = sum w`` are solved first (see :func:`~liealg.chained.endpoint_jacobian.controls_ring`; for
    ``n = 2`` nothing is eliminated, as ``s_2 = 1`` is the target equation).  ``method`` is
    sympy's ``"buchberger"`` or ``"f5b"``.

    Examples
    --------
    >>> groebner_certificate(4, 3)
    [1]
    """
    if n < 3:  # s_2 - 1 is then the last generator: w_Nc may not be eliminated from s_2 = 0
        eliminate = False
    R, vs, ws, s = endpoint_polys(n, nc, eliminate=eliminate)
    gens = [p for p in s[: n - 1] if p] + [s[n - 1] - 1]
    basis = groebner(gens, R, method=method)
    return [g.as_expr() for g in basis]


def nullstellensatz_certificate(n: int, nc: int):
    """Cofactors ``c_1..c_{n-1}`` in ``Q[v, w]`` with ``s_n = sum_k c_k s_k`` (Nc <= n-1, n >= 3), by sympy.

    Hence ``1 = sum_k c_k s_k - (s_n - 1)``: a Nullstellensatz certificate that
    ``s_1 = ... = s_{n-1} = 0, s_n = 1`` has no solution.  This is the *derivation* route, in the
    ring of :func:`~liealg.chained.endpoint_jacobian.endpoint_polys` (variables ``v, w``): ``c_2..c_{n-1}`` are the
    Taylor coefficients of the node polynomial ``g(t) = (Y_0 - t)^{n-1-Nc} prod_{i<Nc} (Y_i - t)``,
    ``Y_i = s_1 - S_i`` (:func:`liealg.chained.certificate.node_polynomial`, computed here in sympy), and
    ``c_1`` is obtained by exact division of ``s_n - sum_{k>=2} c_k s_k`` by ``s_1`` (it must
    divide: the general argument).  :mod:`liealg.chained.certificate` gives ``c_1`` in closed form instead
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

    ``cofactors`` are elements of the ring of :func:`~liealg.chained.endpoint_jacobian.endpoint_polys` ``(n, nc)`` (or
    of ``R``, a ring with the same generators); ``s`` is recomputed from the group law here.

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
    ctx, Y, w, s = endpoint_flint(n, nc)
    if s[0] != Y[0]:
        return False
    for k in range(2, n + 1):
        total = ctx.from_dict({})
        for j in range(1, nc + 1):
            a, b = Y[j - 1], Y[j]
            h = sum((a**i * b ** (k - 2 - i) for i in range(k - 1)), ctx.from_dict({}))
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
    names = [f"x{k}" for k in range(1, n + 1)] + [f"y{k}" for k in range(1, n + 1)] + ["v", "w"]
    R, *gens = ring(",".join(names), QQ)
    x, y, v, w = gens[:n], gens[n : 2 * n], gens[2 * n], gens[2 * n + 1]
    prod = group_product(list(x), list(y))
    for k in range(2, n + 1):  # coefficient of t^{k-2} of e^{y1 t} G_x + G_y
        series = (
            sum((_pow(y[0], m, R) * QQ(1, factorial(m)) * x[k - 1 - m] for m in range(0, k - 1)), R.zero) + y[k - 1]
        )
        if prod[k - 1] != series:
            return False
    point = exp_point(v, w, n)
    if point[0] != v:
        return False
    return all(point[k - 1] == w * _pow(v, k - 2, R) * QQ(1, factorial(k - 1)) for k in range(2, n + 1))
