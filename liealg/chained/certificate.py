"""The node-polynomial certificate ``s_n = sum_{k<n} c_k s_k`` for ``Nc <= n-1`` (Proposition 1, necessity).

Why it holds.  Write ``S_j = v_1 + ... + v_j``, ``X = S_Nc = s_1`` and ``Y_j = X - S_j`` (so
``Y_0 = s_1``, ``Y_Nc = 0``, ``v_j = Y_{j-1} - Y_j``: a linear change of variables, invertible, so an
identity in ``Q[Y, w]`` is one in ``Q[v, w]``).  The moment form of the endpoint map
(:func:`liealg.chained.unreachability.moment_identity_holds`) reads, for ``k = 2..n``,

    s_k = 1/(k-1)! sum_j w_j h_{k-2}(Y_{j-1}, Y_j),        h_m(a, b) = sum_{i=0}^m a^i b^{m-i},

i.e. ``mu(t^m) = m! s_{m+1}`` (``m >= 1``) and ``mu(1) = 0`` for the functional
``mu(g) = sum_j w_j g[Y_{j-1}, Y_j]`` (divided differences in ``t = X - x``).  The node polynomial

    g(t) = (Y_0 - t)^{n-1-Nc} prod_{i=0}^{Nc-1} (Y_i - t) = sum_m g_m t^m      (degree n-1, g_{n-1} = (-1)^{n-1})

vanishes at the nodes ``Y_0..Y_{Nc-1}``, so ``mu(g) = w_Nc g[Y_{Nc-1}, 0] = -w_Nc g(0)/Y_{Nc-1}
= -s_1 w_Nc H`` with ``H = Y_0^{n-1-Nc} prod_{i=1}^{Nc-2} Y_i`` (``H = Y_0^{n-3}`` for ``Nc = 1``),
divisible by ``s_1 = Y_0`` because ``Nc <= n-1``.  Expanding ``mu(g)`` gives the identity with the
closed-form cofactors

    c_{m+1} = (-1)^n m! g_m / (n-1)!  (m = 1..n-2),      c_1 = (-1)^n w_Nc H / (n-1)!

(from ``mu(g) = sum_{m>=1} m! g_m s_{m+1} = -s_1 w_Nc H`` and ``g_{n-1} = (-1)^{n-1}``; see :func:`node_cofactors`).  At
a preimage of ``e_n`` the right side is 0 and the left side 1: ``e_n`` is unreachable, with no case distinction (``1 =
sum c_k s_k - (s_n - 1)`` is a Nullstellensatz certificate).  Every ``c_k`` (``k >= 2``) depends on ``v`` only; ``c_1``
is a product.

How it is checked (:func:`check_certificate`) -- never by the derivation above, always against ``s``
recomputed from the group law (:func:`liealg.chained.group.endpoint`):

``exact``
    the identity expanded in python-flint ``fmpq_mpoly`` over ``Q[Y_0..Y_{Nc-1}, w_1..w_Nc]``.  In these
    variables ``s_k`` has at most ``Nc (k-1)`` terms (against ``C(n+Nc-3, Nc-1) Nc`` in ``v, w``), and
    the work is the sum of the term products ``|c_k| |s_k|`` (:func:`expansion_terms`);
``probabilistic``
    the identity at ``K`` exact random integer points ``(v, w)`` (``s`` by the group law in exact
    rationals, python-flint ``fmpq``, the cofactors at the point): the difference ``P = sum c_k s_k - s_n`` has total
    degree ``<= n-1`` in ``(v, w)`` (``deg c_k = n-k``, ``deg s_k = k-1``, ``deg c_1 = n-2``), so a nonzero
    ``P`` vanishes at all ``K`` independent uniform points of ``{-B..B}^{2 Nc}`` with probability at
    most ``((n-1)/(2B+1))^K`` (Schwartz-Zippel).  Exact rationals throughout: no modular reduction.

A third, independent route for small sizes is the sympy derivation by exact division
(:func:`liealg.chained.unreachability.nullstellensatz_certificate`), and the Groebner basis ``{1}``
(:func:`liealg.chained.unreachability.groebner_certificate`) a fourth.

Examples
--------
>>> check_certificate(5, 3, route="exact")["holds"]
True
>>> import random
>>> r = check_certificate(9, 8, route="points", rng=random.Random(0))
>>> r["holds"], r["strength"]
(True, 'probabilistic')
"""

from __future__ import annotations

import random
import time
from collections.abc import Callable, Sequence
from fractions import Fraction
from functools import lru_cache
from math import comb, factorial

from .group import endpoint

__all__ = [
    "node_polynomial",
    "node_cofactors",
    "partial_sum_ring",
    "endpoint_flint",
    "expansion_terms",
    "EXACT_TERM_LIMIT",
    "SECONDS_PER_TERM",
    "POINTS",
    "BOUND",
    "check_exact",
    "check_points",
    "check_certificate",
    "estimate_seconds",
    "FORMULA",
]

#: Largest number of term products ``sum_k |c_k| |s_k|`` expanded exactly by default (about 3 s).
EXACT_TERM_LIMIT = 4_000_000
#: Measured cost of one term product in flint, with the group law and the cofactors (2 cores, noisy).
SECONDS_PER_TERM = 1.0e-6
#: Random points of the probabilistic route.
POINTS = 3
#: Coordinates of the random points are integers in ``[-BOUND, BOUND]``.
BOUND = 2**31

#: The certificate in one line (JSON and reports).
FORMULA = (
    "s_n = sum_{k<n} c_k s_k with, in Y_j = s_1 - (v_1+...+v_j): g(t) = (Y_0 - t)^(n-1-Nc) prod_{i<Nc} (Y_i - t) "
    "= sum g_m t^m, c_(m+1) = (-1)^n m! g_m/(n-1)! (m = 1..n-2), c_1 = (-1)^n w_Nc Y_0^(n-1-Nc) prod_{0<i<Nc-1} "
    "Y_i/(n-1)! "
    "(Y_0^(n-3) for Nc = 1)"
)


def _check_sizes(n: int, nc: int) -> None:
    if n < 3 or not 1 <= nc <= n - 1:
        raise ValueError(f"no node-polynomial certificate for n = {n}, Nc = {nc} (needs n >= 3 and 1 <= Nc <= n-1)")


def node_polynomial(n: int, nc: int, Y: Sequence, one) -> list:
    """Coefficients ``g_0..g_{n-1}`` (low to high) of ``g(t) = (Y_0 - t)^{n-1-Nc} prod_{i<Nc} (Y_i - t)``.

    ``Y`` holds ``Y_0..Y_{Nc-1}`` (more entries are ignored) in any commutative ring; ``one`` is its one.

    Examples
    --------
    >>> node_polynomial(3, 2, [2, 1], 1)
    [2, -3, 1]
    """
    _check_sizes(n, nc)
    roots = [Y[0]] * (n - 1 - nc) + [Y[i] for i in range(nc)]
    coeffs = [one]
    for r in roots:
        new = [one * 0 for _ in range(len(coeffs) + 1)]
        for d, c in enumerate(coeffs):
            new[d] = new[d] + r * c
            new[d + 1] = new[d + 1] - c
        coeffs = new
    return coeffs


def node_cofactors(n: int, nc: int, Y: Sequence, w_last, one, scalar: Callable = lambda q: q) -> list:
    """The cofactors ``[c_1, ..., c_{n-1}]`` of ``s_n = sum_k c_k s_k``, closed form, in any ring.

    ``Y = [Y_0, ..., Y_{Nc-1}]`` (``Y_j = s_1 - S_j``), ``w_last = w_Nc``; ``scalar`` turns a
    :class:`~fractions.Fraction` into a ring scalar (e.g. ``flint.fmpq``).

    Examples
    --------
    >>> [str(c) for c in node_cofactors(3, 1, [Fraction(2)], Fraction(5), Fraction(1))]
    ['-5/2', '2']
    """
    g = node_polynomial(n, nc, Y, one)
    lead = scalar(Fraction((-1) ** n, factorial(n - 1)))
    cof = [None] * (n - 1)
    for m in range(1, n - 1):
        cof[m] = g[m] * scalar(Fraction(factorial(m))) * lead
    H = one
    for _ in range(n - 3 if nc == 1 else n - 1 - nc):
        H = H * Y[0]
    for i in range(1, nc - 1):
        H = H * Y[i]
    cof[0] = w_last * H * lead
    return cof


# ----------------------------------------------------------------------------------- flint


def partial_sum_ring(nc: int):
    """``Q[Y_0..Y_{Nc-1}, w_1..w_Nc]`` in flint: ``(ctx, Y, w, v)`` with ``Y[Nc] = 0``, ``v_j = Y_{j-1} - Y_j``.

    Examples
    --------
    >>> ctx, Y, w, v = partial_sum_ring(2)
    >>> [str(x) for x in v]
    ['Y0 - Y1', 'Y1']
    """
    import flint

    names = tuple(f"Y{i}" for i in range(nc)) + tuple(f"w{j}" for j in range(1, nc + 1))
    ctx = flint.fmpq_mpoly_ctx.get(names, "deglex")
    gens = ctx.gens()
    Y = list(gens[:nc]) + [ctx.from_dict({})]
    w = list(gens[nc:])
    v = [Y[j - 1] - Y[j] for j in range(1, nc + 1)]
    return ctx, Y, w, v


@lru_cache(maxsize=32)
def endpoint_flint(n: int, nc: int):
    """The endpoint map ``s`` from the group law (A.16)-(A.18), in :func:`partial_sum_ring` variables.

    Cached (the polynomials are not mutated by their users).

    Examples
    --------
    >>> ctx, Y, w, s = endpoint_flint(3, 2)
    >>> str(s[0]), str(s[2])
    ('Y0', '1/2*Y0*w1 + 1/2*Y1*w1 + 1/2*Y1*w2')
    """
    ctx, Y, w, v = partial_sum_ring(nc)
    s = endpoint(v, w, n=n)
    return ctx, tuple(Y), tuple(w), tuple(s)


def _terms_c(n: int, nc: int, m: int) -> int:
    """Terms of ``g_m``: elementary symmetric of degree ``n-1-m`` in ``n-Nc`` copies of ``Y_0`` and
    ``Y_1..Y_{Nc-1}``."""
    e = n - 1 - m
    return sum(comb(nc - 1, e - a) for a in range(0, min(n - nc, e) + 1) if 0 <= e - a <= nc - 1)


def expansion_terms(n: int, nc: int) -> int:
    """Term products ``sum_k |c_k| |s_k|`` of the exact check (its cost; ``|s_k| <= Nc (k-1)`` here).

    Examples
    --------
    >>> expansion_terms(16, 15)
    3473197
    """
    _check_sizes(n, nc)
    total = 1 * 1  # c_1 s_1: one term times one
    for k in range(2, n):
        s_terms = (nc - 1) * (k - 1) + 1
        total += _terms_c(n, nc, k - 1) * s_terms
    return total


def estimate_seconds(n: int, nc: int, route: str | None = None) -> float:
    """A conservative wall-time estimate of :func:`check_certificate` (2-core machine, measured).

    Examples
    --------
    >>> estimate_seconds(16, 15, "exact") > estimate_seconds(16, 15, "points")
    True
    """
    route = route or ("exact" if expansion_terms(n, nc) <= EXACT_TERM_LIMIT else "points")
    if route == "exact":
        return 0.01 + SECONDS_PER_TERM * expansion_terms(n, nc) + 2e-5 * nc * n * n
    return 0.01 + POINTS * 3e-6 * nc * n * n * max(1, n // 8)


def _default_cofactors(n, nc, Y, w, one, scalar):
    return node_cofactors(n, nc, Y, w[nc - 1], one, scalar)


def check_exact(n: int, nc: int, cofactors: Callable | None = None) -> dict:
    """Expand ``sum_k c_k s_k - s_n`` in flint (``s`` from the group law) and test it is zero.

    ``cofactors(n, nc, Y, w, one, scalar)`` gives the cofactors (default: :func:`node_cofactors`);
    a test passes a wrong one to see it rejected.

    Examples
    --------
    >>> check_exact(6, 5)["holds"]
    True
    """
    import flint

    _check_sizes(n, nc)
    start = time.perf_counter()
    ctx, Y, w, s = endpoint_flint(n, nc)
    one = ctx.from_dict({(0,) * (2 * nc): 1})
    cof = (cofactors or _default_cofactors)(n, nc, Y[:nc], w, one, lambda q: flint.fmpq(q.numerator, q.denominator))
    total = -s[n - 1]
    products = 0
    for k in range(n - 1):
        products += len(cof[k]) * len(s[k])
        total = total + cof[k] * s[k]
    return {
        "route": "exact",
        "strength": "exact",
        "holds": total.is_zero(),
        "term_products": products,
        "ring": f"Q[Y_0..Y_{nc - 1}, w_1..w_{nc}] (python-flint fmpq_mpoly), Y_j = s_1 - (v_1+...+v_j)",
        "seconds": round(time.perf_counter() - start, 4),
    }


def check_points(
    n: int,
    nc: int,
    rng: random.Random,
    points: int = POINTS,
    bound: int = BOUND,
    cofactors: Callable | None = None,
    seed=None,
) -> dict:
    """The identity at ``points`` exact random integer points, with the Schwartz-Zippel bound.

    Examples
    --------
    >>> check_points(5, 4, random.Random(1), bound=9)["holds"]
    True
    """
    import flint

    _check_sizes(n, nc)
    start = time.perf_counter()
    holds = True
    shown: list = []
    zero, one = flint.fmpq(0), flint.fmpq(1)
    for _ in range(points):
        vi = [rng.randint(-bound, bound) for _ in range(nc)]
        wi = [rng.randint(-bound, bound) for _ in range(nc)]
        vs, ws = [flint.fmpq(x) for x in vi], [flint.fmpq(x) for x in wi]  # exact rationals (flint, fast)
        s = endpoint(vs, ws, n=n)
        X = sum(vs, zero)
        Y, acc = [], zero
        for j in range(nc):
            Y.append(X - acc)
            acc += vs[j]
        cof = (cofactors or _default_cofactors)(n, nc, Y, ws, one, lambda q: flint.fmpq(q.numerator, q.denominator))
        holds &= sum((c * sk for c, sk in zip(cof, s)), zero) == s[n - 1]
        if len(shown) < 1:
            shown.append({"v": [str(x) for x in vi], "w": [str(x) for x in wi]})
    values = 2 * bound + 1
    return {
        "route": "points",
        "strength": "probabilistic",
        "holds": holds,
        "points": points,
        "coordinates": f"integers uniform in [-{bound}, {bound}] for v_1..v_Nc, w_1..w_Nc",
        "seed": seed,
        "replay": "liealg.chained.certificate.check_points(n, nc, random.Random(seed))" if seed is not None else None,
        "first_point": shown[0] if shown else None,
        "schwartz_zippel": f"P = sum c_k s_k - s_n has total degree <= {n - 1}; a nonzero P vanishes at {points} "
        f"independent points with probability <= ({n - 1}/{values})^{points} "
        f"= {float(Fraction(n - 1, values) ** points):.1e}",
        "error_bound": float(Fraction(n - 1, values) ** points),
        "degree": n - 1,
        "values": values,
        "seconds": round(time.perf_counter() - start, 4),
    }


def check_certificate(
    n: int,
    nc: int,
    route: str = "auto",
    rng: random.Random | None = None,
    term_limit: int = EXACT_TERM_LIMIT,
    cofactors: Callable | None = None,
    seed=None,
) -> dict:
    """Check the node-polynomial certificate by the route that fits: ``"exact"``, ``"points"`` or ``"auto"``.

    ``auto`` expands exactly when :func:`expansion_terms` ``<= term_limit``, else uses points.
    Returns a dict with ``route``, ``strength`` (``exact`` / ``probabilistic``), ``holds`` and the
    route's evidence, plus ``formula``.
    """
    _check_sizes(n, nc)
    if route == "auto":
        route = "exact" if expansion_terms(n, nc) <= term_limit else "points"
    if route == "exact":
        out = check_exact(n, nc, cofactors)
    elif route == "points":
        out = check_points(n, nc, rng or random.Random(f"certificate:{n}:{nc}"), cofactors=cofactors, seed=seed)
    else:
        raise ValueError(f"unknown route {route!r}; expected 'exact', 'points' or 'auto'")
    out["formula"] = FORMULA
    out["expansion_terms"] = expansion_terms(n, nc)
    return out
