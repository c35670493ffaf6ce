"""The objects of the proof of Proposition 1 (Appendix, (A.19)-(A.33)), derived and as printed.

Everything is built twice:

*derived*
    by the engine, from the group product of exact flows (:func:`liealg.chained.group.endpoint` on ring
    elements): the endpoint map ``s`` as polynomials in ``v_1..v_Nc, w_1..w_Nc``; ``B`` as the
    coefficients of ``w`` (A.19); the elimination of ``v_Nc, w_Nc`` from ``s_1 = s_2 = 0`` (A.21);
    the change of variables ``lambda`` (A.23); the partition (A.24); fraction-free elimination
    (Bareiss) for the LU pivots and determinants (A.27)-(A.31);
*as printed*
    from the transcription of the paper (``*_printed`` functions), one function per formula, with
    a ``reading`` argument where the text allows several.

Conventions.  Matrices are lists of rows of ring elements (:mod:`liealg.exact.polyring`).  Row ``r``
(0-based) of ``B``, ``Bbar`` and ``D`` is the paper's row ``i = r + 1`` and gives ``s_{i+2}``;
column ``c`` (0-based) is the paper's column ``j = c + 1``.  ``S_m = v_1 + ... + v_m``.

Derived formulas beyond the paper, proved per size by the checks in
:mod:`paper_checks.appendix`:

- ``P_{Nc,q} = (-1)^q (Nc-1)!/(Nc+q-1)! h_q(S_1, ..., S_{Nc-1})`` (:func:`P_closed_form`), with
  ``h_q`` the complete homogeneous symmetric polynomial;
- ``det F_{Nc+q} = c_F v_{Nc-1} prod_{0<=a<b<=Nc-1, 2<=b-a<=Nc-2} (S_b - S_a) P_{Nc,q}``
  (:func:`det_F_factored`);
- ``det E = c_E prod_{1<=a<b<=Nc-2, b-a>=2} (S_b - S_a) Q_Nc`` with ``Q_Nc`` the sum of (A.31)
  (:func:`det_E_factored`).
"""

from __future__ import annotations

from collections.abc import Sequence
from fractions import Fraction
from itertools import combinations_with_replacement
from math import comb, factorial

import sympy

from ..exact.polyring import Controls, bareiss, control_ring, det_ring
from .group import endpoint

__all__ = [
    "endpoint_polys",
    "B_derived",
    "B_printed",
    "eliminate_s1_s2",
    "Bbar_derived",
    "Bbar_printed",
    "lambda_change",
    "D_derived",
    "partition",
    "F_matrix",
    "E_matrix",
    "leading_minors",
    "U_printed",
    "P_printed",
    "P_closed_form_poly",
    "P_closed_form",
    "P_derived",
    "det_F_printed",
    "det_E_printed",
    "Q_sum",
    "s_A32_printed",
    "det_F_factored",
    "det_E_factored",
    "genericity_factors",
    "complete_homogeneous",
    "B_at",
    "endpoint_at",
    "close_chain",
    "Bbar_at",
    "D_at",
    "lambdas",
    "constraint_kernel",
    "constraint_point",
    "top_direction_reachable",
    "step4_conditions",
    "schur_numerator",
]


# --------------------------------------------------------------------------- derived objects


def _pw(x, e: int, C: Controls):
    """``x**e`` with ``0**0 = 1`` (sympy's ring refuses ``0**0``)."""
    return C.one if e == 0 else x**e


def endpoint_polys(n: int, Nc: int, C: Controls | None = None) -> tuple[Controls, list]:
    """The endpoint map ``s`` (A.17) as polynomials: the group product of the exact flows.

    Examples
    --------
    >>> C, s = endpoint_polys(3, 2)
    >>> s[2]
    1/2*v1*w1 + v2*w1 + 1/2*v2*w2
    """
    C = C or control_ring(Nc)
    return C, endpoint(list(C.v), list(C.w), n=n)


def B_derived(n: int, Nc: int, C: Controls | None = None) -> tuple[Controls, list]:
    """``B`` of (A.19): the coefficient of ``w_j`` in ``s_{i+2}``, ``(n-2) x Nc``.

    Examples
    --------
    >>> C, B = B_derived(4, 2)
    >>> B[0]
    [1/2*v1 + v2, 1/2*v2]
    """
    C, s = endpoint_polys(n, Nc, C)
    return C, [[s[i + 2].diff(C.w[j]) for j in range(Nc)] for i in range(n - 2)]


def B_printed(n: int, Nc: int, C: Controls) -> list:
    """``B`` as printed in (A.20).

    ``b_{i,Nc} = v_Nc^i/(i+1)!`` and ``b_{i,j} = sum_{r=0}^{i} (sum_{q=j+1}^{Nc} v_q)^{i-r}
    v_j^r / ((i-r)! (r+1)!)`` for ``j <= Nc-1``, ``i = 1..n-2``.
    """
    v = C.v
    rows = []
    for i in range(1, n - 1):
        row = []
        for j in range(1, Nc + 1):
            if j == Nc:
                row.append(v[Nc - 1] ** i * Fraction(1, factorial(i + 1)))
                continue
            tail = C.run(j + 1, Nc)
            row.append(
                sum(
                    (
                        tail ** (i - r) * v[j - 1] ** r * Fraction(1, factorial(i - r) * factorial(r + 1))
                        for r in range(i + 1)
                    ),
                    C.zero,
                )
            )
        rows.append(row)
    return rows


def eliminate_s1_s2(p, C: Controls):
    """Substitute ``v_Nc = -S_{Nc-1}``, ``w_Nc = -(w_1 + ... + w_{Nc-1})`` (``s_1 = s_2 = 0``, (A.21))."""
    wsum = sum(C.w[:-1], C.zero)
    return p.compose([(C.v[-1], -C.S(C.Nc - 1)), (C.w[-1], -wsum)])


def Bbar_derived(n: int, Nc: int, C: Controls | None = None) -> tuple[Controls, list, list]:
    """``Bbar`` of (A.21): coefficients of ``w_1..w_{Nc-1}`` in ``s_3..s_n`` after the elimination.

    Returns ``(C, Bbar, sbar)`` with ``sbar`` the whole eliminated endpoint map.

    Examples
    --------
    >>> C, Bb, sb = Bbar_derived(3, 3)
    >>> Bb[0], sb[:2]
    ([1/2*v2, -1/2*v1], [0, 0])
    """
    C, s = endpoint_polys(n, Nc, C)
    sbar = [eliminate_s1_s2(p, C) for p in s]
    return C, [[sbar[i + 2].diff(C.w[j]) for j in range(Nc - 1)] for i in range(n - 2)], sbar


def Bbar_printed(n: int, Nc: int, C: Controls, sign: int = -1) -> list:
    """``Bbar`` as printed in (A.22); ``sign`` is the garbled sign between the two terms.

    ``bbar_{i,j} = (-1)^{i+1}/(i+1)! [S_{Nc-1}^i + sign * sum_{q=0}^{i} C(i+1,q) v_j^{i-q} S_{j-1}^q]``
    for ``i = 1..n-2``, ``j = 1..Nc-1``.
    """
    if sign not in (-1, 1):
        raise ValueError("sign must be -1 or +1")
    v = C.v
    SN = C.S(Nc - 1)
    rows = []
    for i in range(1, n - 1):
        row = []
        for j in range(1, Nc):
            inner = sum((comb(i + 1, q) * v[j - 1] ** (i - q) * _pw(C.S(j - 1), q, C) for q in range(i + 1)), C.zero)
            row.append((SN**i + inner * sign) * Fraction((-1) ** (i + 1), factorial(i + 1)))
        rows.append(row)
    return rows


def lambda_change(sbar: Sequence, C: Controls) -> tuple[list, list]:
    """The change of variables (A.23) ``w_j = lambda_j + v_j w_{Nc-1}/v_{Nc-1}``, done by the engine.

    To stay in the polynomial ring, ``v_{Nc-1} s`` is computed with ``w_j -> v_{Nc-1} lambda_j +
    v_j w_{Nc-1}`` (``j <= Nc-2``) and ``w_{Nc-1} -> v_{Nc-1} w_{Nc-1}``.  Returns ``(D, residual)``:
    ``D[r][c]`` the coefficient of ``lambda_{c+1}`` in ``s_{r+3}`` and ``residual[r]`` the
    coefficient of ``w_{Nc-1}/v_{Nc-1}`` (zero when ``sum_j v_j bbar_{i,j} = 0``).
    """
    Nc = C.Nc
    p = C.v[Nc - 2]
    t = C.w[Nc - 2]
    subs = [(C.w[j], p * C.lam[j] + C.v[j] * t) for j in range(Nc - 2)] + [(t, p * t)]
    D, residual = [], []
    for si in sbar[2:]:
        scaled = si.compose(subs)
        row = []
        for j in range(Nc - 2):
            q, r = scaled.diff(C.lam[j]).div(p)
            if r:
                raise ArithmeticError("the lambda change left a term not divisible by v_{Nc-1}")
            row.append(q)
        D.append(row)
        residual.append(scaled.diff(t))
    return D, residual


def D_derived(n: int, Nc: int, C: Controls | None = None) -> tuple[Controls, list, list]:
    """``D`` of (A.23), derived by eliminating ``v_Nc, w_Nc`` and then changing to ``lambda``.

    Returns ``(C, D, residual)``; see :func:`lambda_change`.

    Examples
    --------
    >>> C, D, res = D_derived(4, 3)
    >>> D, res
    ([[1/2*v2], [-1/3*v1*v2 - 1/6*v2**2]], [0, 0])
    """
    C, _, sbar = Bbar_derived(n, Nc, C)
    D, residual = lambda_change(sbar, C)
    return C, D, residual


def partition(D: Sequence, Nc: int, k: int, reading: str = "s-index"):
    """Blocks of (A.24): ``(C, E, bbar_{k,1}, R_k)`` for the row that gives ``s_k``.

    ``reading="s-index"``: the subscript names ``s_k`` (row ``k - 2`` of (A.22), 0-based
    ``k - 3``); ``reading="row-index"``: the subscript is the row index of (A.22) (0-based
    ``k - 1``, the row that gives ``s_{k+2}``).  The rows of ``[C E]`` are those giving
    ``s_3..s_{Nc-1}`` under the first reading and rows ``3..Nc-1`` of (A.22) under the second.
    Returns ``None`` for the row when ``D`` has no such row.
    """
    if reading not in ("s-index", "row-index"):
        raise ValueError(f"unknown reading {reading!r}")
    shift = 3 if reading == "s-index" else 1
    top = [D[r - shift] for r in range(3, Nc)] if all(0 <= r - shift < len(D) for r in range(3, Nc)) else None
    Cb = [row[0] for row in top] if top is not None else None
    Eb = [row[1:] for row in top] if top is not None else None
    r = k - shift
    if 0 <= r < len(D):
        return Cb, Eb, D[r][0], D[r][1:]
    return Cb, Eb, None, None


def F_matrix(D: Sequence, Nc: int, q: int) -> list:
    """``F_{Nc+q}`` of (A.26): the rows of ``D`` giving ``s_3..s_{Nc-1}`` and ``s_{Nc+q}``."""
    return [list(D[r]) for r in range(Nc - 3)] + [list(D[Nc + q - 3])]


def E_matrix(D: Sequence, Nc: int) -> list:
    """``E`` of (A.24): rows giving ``s_3..s_{Nc-1}``, columns ``2..Nc-2`` of ``D``."""
    return [list(D[r][1:]) for r in range(Nc - 3)]


def leading_minors(M: Sequence) -> list:
    """Leading principal minors of ``M`` by fraction-free elimination (see :func:`liealg.exact.polyring.bareiss`)."""
    return bareiss(M)


# --------------------------------------------------------------------------- printed formulas


def P_printed(Nc: int, q: int, C: Controls):
    """``P_{Nc,q}`` as printed in (A.29).

    ``(-1)^q (Nc-1)!/(Nc+q-1)! sum_{|I|=q} prod_{k=1}^{Nc-2} binom(Nc+q-1-k-I_1-..-I_{k-1}, I_k)
    v_1^{I_1} ... v_{Nc-1}^{I_{Nc-1}}``, the sum over ``I`` in ``N^{Nc-1}``.

    Examples
    --------
    >>> C = control_ring(3)
    >>> P_printed(3, 1, C)
    -2/3*v1 - 1/3*v2
    """
    total = C.zero
    m = Nc - 1
    for I in _compositions(q, m):
        coeff = 1
        used = 0
        for k in range(1, Nc - 1):  # k = 1..Nc-2
            coeff *= comb(Nc + q - 1 - k - used, I[k - 1])
            used += I[k - 1]
        mono = C.one
        for j, e in enumerate(I):
            if e:
                mono *= C.v[j] ** e
        total += mono * coeff
    return total * Fraction((-1) ** q * factorial(Nc - 1), factorial(Nc + q - 1))


def _compositions(q: int, m: int):
    """All ``I`` in ``N^m`` with ``|I| = q``."""
    if m == 0:
        if q == 0:
            yield ()
        return
    if m == 1:
        yield (q,)
        return
    for first in range(q + 1):
        for rest in _compositions(q - first, m - 1):
            yield (first,) + rest


def complete_homogeneous(q: int, xs: Sequence, one):
    """``h_q(x_1, ..., x_m)``: the sum of all monomials of degree ``q`` in the ``xs``."""
    total = one * 0
    for combo in combinations_with_replacement(range(len(xs)), q):
        term = one
        for idx in combo:
            term = term * xs[idx]
        total = total + term
    return total


def P_closed_form_poly(Nc: int, q: int, C: Controls):
    """``(-1)^q (Nc-1)!/(Nc+q-1)! h_q(S_1, ..., S_{Nc-1})`` as a ring element (derived closed form)."""
    S = [C.S(m) for m in range(1, Nc)]
    return complete_homogeneous(q, S, C.one) * Fraction((-1) ** q * factorial(Nc - 1), factorial(Nc + q - 1))


def P_closed_form(Nc: int, q: int) -> sympy.Expr:
    """The closed form of ``P_{Nc,q}`` (A.29) found by this package, as a sympy expression.

    ``P_{Nc,q} = (-1)^q (Nc-1)!/(Nc+q-1)! h_q(S_1, ..., S_{Nc-1})``, ``S_m = v_1 + ... + v_m``;
    ``h_q`` is written out as a sum over multisets of the ``S_m`` (symbols ``S_1..S_{Nc-1}``).
    It is the ratio ``s_{Nc+q}/s_{Nc}`` on ``s_1 = ... = s_{Nc-1} = 0``: there
    ``s_k = (-1)^k/(k-1)! mu(x^{k-1})`` with the functional ``mu(G) = sum_j w_j G[S_{j-1}, S_j]``
    (first divided differences on the closed chain of nodes ``0, S_1, ..., S_{Nc-1}, S_Nc = 0``);
    it kills the polynomials of degree ``<= Nc-2``, so it is a multiple of the divided difference on
    the ``Nc`` nodes, and ``[0, S_1, ..., S_{Nc-1}] x^{Nc-1+q} = h_q(S_1, ..., S_{Nc-1})``.
    Checked equal to the printed (A.29) and to ``det F_{Nc+q}/det F_{Nc}`` by the claim
    ``P-closed-form``.

    Parameters
    ----------
    Nc : int
        Control horizon, ``Nc >= 2``.
    q : int
        Shift, ``q >= 0`` (``P_{Nc,0} = 1``).

    Returns
    -------
    sympy.Expr
        A polynomial in the symbols ``S_1, ..., S_{Nc-1}``.

    Examples
    --------
    >>> P_closed_form(3, 1)
    -S_1/3 - S_2/3
    """
    S = sympy.symbols(f"S_1:{Nc}")
    h = sympy.Add(*[sympy.Mul(*[S[i] for i in combo]) for combo in combinations_with_replacement(range(Nc - 1), q)])
    return sympy.Rational((-1) ** q * factorial(Nc - 1), factorial(Nc + q - 1)) * h


def P_derived(Nc: int, q: int, D: Sequence):
    """``P_{Nc,q}`` derived: ``det F_{Nc+q} / det F_{Nc}`` as an exact quotient in the ring.

    Raises :class:`ArithmeticError` if the division is not exact (then ``P`` is no polynomial).
    """
    top = det_ring(F_matrix(D, Nc, q))
    bottom = det_ring(F_matrix(D, Nc, 0))
    quo, rem = top.div(bottom)
    if rem:
        raise ArithmeticError("det F_{Nc+q} is not a polynomial multiple of det F_{Nc}")
    return quo


def U_printed(Nc: int, q: int, C: Controls, P=None) -> list:
    """The diagonal of ``U`` as printed in (A.28), ``U_{1,1} .. U_{Nc-2,Nc-2}``.

    ``U_{i,i} = (-1)^{i+1}/(i+1)! (sum_{j=i+1}^{Nc-1} v_j) prod_{j=1}^{i-1} sum_{r=j}^{i} v_r``
    for ``i <= Nc-3``; ``U_{Nc-2,Nc-2} = (-1)^{Nc-1}/(Nc-1)! v_{Nc-1}
    prod_{j=1}^{Nc-3} (sum_{r=j}^{Nc-2} v_r) P_{Nc,q}`` (``P`` defaults to :func:`P_printed`).
    """
    P = P_printed(Nc, q, C) if P is None else P
    out = []
    for i in range(1, Nc - 2):
        prod = C.one
        for j in range(1, i):
            prod *= C.run(j, i)
        out.append(C.run(i + 1, Nc - 1) * prod * Fraction((-1) ** (i + 1), factorial(i + 1)))
    prod = C.one
    for j in range(1, Nc - 2):
        prod *= C.run(j, Nc - 2)
    out.append(C.v[Nc - 2] * prod * P * Fraction((-1) ** (Nc - 1), factorial(Nc - 1)))
    return out


def _fact_prod(m: int) -> int:
    out = 1
    for i in range(1, m + 1):
        out *= factorial(i)
    return out


def det_F_printed(Nc: int, q: int, C: Controls, P=None):
    """``det F_{Nc+q}`` as printed in (A.30).

    ``(-1)^{Nc(Nc-1)/2-1} v_{Nc-1} / prod_{i=1}^{Nc-1} i! * prod_{i=2}^{Nc-2} prod_{j=1}^{Nc-i}
    (sum_{r=j}^{j+i-1} v_r) * P_{Nc,q}``.
    """
    P = P_printed(Nc, q, C) if P is None else P
    prod = C.one
    for i in range(2, Nc - 1):
        for j in range(1, Nc - i + 1):
            prod *= C.run(j, j + i - 1)
    return C.v[Nc - 2] * prod * P * Fraction((-1) ** (Nc * (Nc - 1) // 2 - 1), _fact_prod(Nc - 1))


def Q_sum(Nc: int, C: Controls):
    """The sum ``sum_{i=0}^{Nc-3} prod_{j=1}^{i} S_j prod_{j=1}^{Nc-3-i} (-T_j)`` of (A.31)-(A.32)."""
    total = C.zero
    for i in range(Nc - 2):
        term = C.one
        for j in range(1, i + 1):
            term *= C.S(j)
        for j in range(1, Nc - 3 - i + 1):
            term *= -C.T(j)
        total += term
    return total


def det_E_printed(Nc: int, C: Controls):
    """``det E`` as printed in (A.31).

    ``(-1)^{Nc(Nc-1)/2+1} / prod_{i=1}^{Nc-2} i! * prod_{i=2}^{Nc-3} prod_{j=2}^{Nc-1-i}
    (sum_{r=j}^{j+i-1} v_r) * Q`` with ``Q`` = :func:`Q_sum`.
    """
    prod = C.one
    for i in range(2, Nc - 2):
        for j in range(2, Nc - i):
            prod *= C.run(j, j + i - 1)
    return prod * Q_sum(Nc, C) * Fraction((-1) ** (Nc * (Nc - 1) // 2 + 1), _fact_prod(Nc - 2))


def s_A32_printed(Nc: int, q: int, C: Controls, reading: str = "sums", P=None):
    """(A.32) as printed: ``(numerator, denominator)`` of ``s_{Nc+q}`` (numerator includes ``lambda_1``).

    ``reading="sums"``: ``prod_{i=2}^{Nc-2} (S_i T_i)``; ``reading="products"``:
    ``prod_{i=2}^{Nc-2} S_i prod_{j=1}^{i} v_{Nc-j}`` (the second reading of the transcription).
    """
    P = P_printed(Nc, q, C) if P is None else P
    prod = C.one
    for i in range(2, Nc - 1):
        if reading == "sums":
            prod *= C.S(i) * C.T(i)
        elif reading == "products":
            prod *= C.S(i)
            for j in range(1, i + 1):
                prod *= C.v[Nc - j - 1]
        else:
            raise ValueError(f"unknown reading {reading!r}")
    num = C.v[Nc - 2] * prod * P * C.lam[0] * ((-1) ** (Nc - 1))
    den = Q_sum(Nc, C) * factorial(Nc - 1)
    return num, den


# --------------------------------------------------------------------------- factored forms


def genericity_factors(Nc: int) -> list:
    """The sums of successive controls that divide ``det F_{Nc+q}`` besides ``v_{Nc-1}`` and ``P``.

    Pairs ``(a, b)`` (1-based, ``v_a + ... + v_b = S_b - S_{a-1}``) with ``1 <= a``,
    ``b <= Nc-1`` and length ``2 <= b-a+1 <= Nc-2``: the pairs of nodes ``S_{a-1}, S_b`` that are
    not neighbours on the closed chain ``0 = S_0, S_1, ..., S_{Nc-1}, S_Nc = 0``.  When one of them
    vanishes two nodes coincide, the functional ``mu`` of :func:`P_closed_form` must vanish, and
    the top direction is lost (Step 4; see :func:`top_direction_reachable`).

    Examples
    --------
    >>> genericity_factors(4)
    [(1, 2), (2, 3)]
    """
    return [(j, j + i - 1) for i in range(2, Nc - 1) for j in range(1, Nc - i + 1)]


def _vsum(a: int, b: int):
    return sympy.Add(*sympy.symbols(f"v{a}:{b + 1}")) if b > a else sympy.Symbol(f"v{a}")


def det_F_factored(Nc: int, q: int | None = 0) -> sympy.Expr:
    """``det F_{Nc+q}`` (A.30) in factored form, as an unevaluated sympy product.

    ``(-1)^{Nc(Nc-1)/2-1} / prod_{i=1}^{Nc-1} i! * v_{Nc-1} * prod (v_a + ... + v_b) * P_{Nc,q}``
    over :func:`genericity_factors`: every sum of 2..Nc-2 successive controls among
    ``v_1..v_{Nc-1}``, i.e. every difference ``S_b - S_a`` of two nodes of the closed chain
    ``0, S_1, ..., S_{Nc-1}`` that are not neighbours.  For ``q = 0`` this is the complete
    factorisation over ``QQ`` (claim ``detF-factored``).

    Parameters
    ----------
    Nc : int
        Control horizon, ``Nc >= 3``.
    q : int or None, optional
        Shift; ``None`` leaves ``P`` as the symbol ``P_{Nc,q}``, an integer puts in
        :func:`P_closed_form` (in the ``S_m``; ``P_{Nc,0} = 1``).  Default 0.

    Returns
    -------
    sympy.Expr
        An unevaluated product (``sympy.Mul(..., evaluate=False)``).

    Examples
    --------
    >>> det_F_factored(4, None)
    -P_{4,q}*v3*(v1 + v2)*(v2 + v3)/12
    """
    const = sympy.Rational((-1) ** (Nc * (Nc - 1) // 2 - 1), _fact_prod(Nc - 1))
    P = sympy.Symbol(f"P_{{{Nc},q}}") if q is None else P_closed_form(Nc, q)
    factors = [sympy.Symbol(f"v{Nc - 1}")] + [_vsum(a, b) for a, b in genericity_factors(Nc)]
    if P != 1:
        factors.append(P)
    return sympy.Mul(const, *factors, evaluate=False)


def det_E_factored(Nc: int) -> sympy.Expr:
    """``det E`` (A.31) in factored form, as an unevaluated sympy product.

    ``(-1)^{Nc(Nc-1)/2+1} / prod_{i=1}^{Nc-2} i! * prod (v_a + ... + v_b) * Q_Nc``, the product over
    the sums of ``2..Nc-3`` successive controls inside ``v_2..v_{Nc-2}`` and ``Q_Nc`` the sum of
    (A.31) in ``S_j`` and ``T_j`` (``T_j = v_{Nc-1} + ... + v_{Nc-j}``); ``Q_Nc`` is irreducible for
    the sizes checked by ``paper_checks`` (claim ``detE-factored``).  The printed (A.31) is this
    product: the check confirms it and adds the factorisation.  ``Q_Nc = 0`` makes ``E`` singular
    but does not obstruct the motion (an artefact of the proof's choice of pivot).

    Parameters
    ----------
    Nc : int
        Control horizon, ``Nc >= 4`` (``E`` is empty for ``Nc = 3``).

    Returns
    -------
    sympy.Expr
        An unevaluated product in ``v_j``, ``S_j`` and ``T_j``.

    Examples
    --------
    >>> det_E_factored(4)
    -(S_1 - T_1)/2
    """
    const = sympy.Rational((-1) ** (Nc * (Nc - 1) // 2 + 1), _fact_prod(Nc - 2))
    S = sympy.symbols(f"S_1:{max(Nc - 1, 2)}")
    T = sympy.symbols(f"T_1:{max(Nc - 1, 2)}")
    Q = sympy.Add(*[sympy.Mul(*[S[j] for j in range(i)], *[-T[j] for j in range(Nc - 3 - i)]) for i in range(Nc - 2)])
    factors = [_vsum(j, j + i - 1) for i in range(2, Nc - 2) for j in range(2, Nc - i)]
    return sympy.Mul(const, *factors, Q, evaluate=False)


# --------------------------------------------------------------------------- the same objects at a point


def _unit(Nc: int, j: int, minus_last: bool = False) -> list:
    e = [Fraction(0)] * Nc
    e[j] += 1
    if minus_last:
        e[Nc - 1] -= 1
    return e


def _endpoints_at(n: int, vs: Sequence, ws_list: Sequence) -> list:
    """``endpoint(vs, ws, n)`` for each ``ws`` of ``ws_list``, computed in python-flint ``fmpq`` (7x faster
    than Fractions, the same group law), returned as Fractions."""
    import flint

    def q(x):
        x = Fraction(x)
        return flint.fmpq(x.numerator, x.denominator)

    fv = [q(x) for x in vs]
    out = []
    for ws in ws_list:
        s = endpoint(fv, [q(x) for x in ws], n=n)
        out.append([Fraction(int(c.p), int(c.q)) for c in (flint.fmpq(c) for c in s)])
    return out


def endpoint_at(n: int, vs: Sequence, ws: Sequence) -> list:
    """The endpoint map at a rational point, as Fractions (the group law in flint ``fmpq``)."""
    return _endpoints_at(n, vs, [ws])[0]


def B_at(n: int, vs: Sequence) -> list:
    """``B`` of (A.19) at a rational point, derived by the engine: column ``j`` is ``s(v, e_j)``.

    Examples
    --------
    >>> from fractions import Fraction as Q
    >>> B_at(4, [Q(1), Q(2)])
    [[Fraction(5, 2), Fraction(1, 1)], [Fraction(19, 6), Fraction(2, 3)]]
    """
    Nc = len(vs)
    cols = [s[2:] for s in _endpoints_at(n, vs, [_unit(Nc, j) for j in range(Nc)])]
    return [[cols[j][i] for j in range(Nc)] for i in range(n - 2)]


def close_chain(vbar: Sequence) -> list:
    """``v_1..v_{Nc-1}`` completed by ``v_Nc = -S_{Nc-1}`` (``s_1 = 0``)."""
    vbar = [Fraction(x) for x in vbar]
    return vbar + [-sum(vbar, Fraction(0))]


def Bbar_at(n: int, vbar: Sequence) -> list:
    """``Bbar`` of (A.21) at a point: ``v_Nc = -S_{Nc-1}``, column ``j`` is ``s(v, e_j - e_Nc)``.

    Raises :class:`ArithmeticError` if ``s_1`` or ``s_2`` does not vanish there.
    """
    vs = close_chain(vbar)
    Nc = len(vs)
    cols = []
    for s in _endpoints_at(n, vs, [_unit(Nc, j, minus_last=True) for j in range(Nc - 1)]):
        if s[0] != 0 or s[1] != 0:
            raise ArithmeticError("s_1 = s_2 = 0 fails after the elimination")
        cols.append(s[2:])
    return [[cols[j][i] for j in range(Nc - 1)] for i in range(n - 2)]


def D_at(n: int, vbar: Sequence) -> list:
    """``D`` of (A.23) at a point: the first ``Nc-2`` columns of :func:`Bbar_at`."""
    return [row[:-1] for row in Bbar_at(n, vbar)]


def lambdas(vs: Sequence, ws: Sequence) -> list:
    """``lambda_j = w_j - v_j w_{Nc-1}/v_{Nc-1}``, ``j = 1..Nc-2`` (A.23)."""
    Nc = len(vs)
    return [ws[j] - vs[j] * ws[Nc - 2] / vs[Nc - 2] for j in range(Nc - 2)]


def constraint_kernel(vbar: Sequence, r: Sequence | None = None) -> list:
    """A kernel vector, polynomial in ``v``, of the equations ``s_2 = ... = s_{Nc-1} = 0`` in ``w``.

    With ``v_Nc = -S_{Nc-1}`` the equations are linear in ``w``: an ``(Nc-2) x Nc`` matrix ``M``
    (rows ``s_2..s_{Nc-1}``).  The vector of signed maximal minors of ``[M; r]`` (``r`` a fixed
    row, default ``(1, 2, ..., Nc)``) lies in the kernel and is a polynomial in ``v``; together
    with ``w = v`` (which is always in the kernel) it spans it for generic ``v``.
    """
    from ..exact.polyring import det_fraction

    vs = close_chain(vbar)
    Nc = len(vs)
    B = B_at(max(Nc - 1, 2), vs)  # rows s_3..s_{Nc-1}
    M = [[Fraction(1)] * Nc] + [row for row in B[: Nc - 3]]
    r = [Fraction(j + 1) for j in range(Nc)] if r is None else [Fraction(x) for x in r]
    N = M + [r]
    return [(-1) ** j * det_fraction([row[:j] + row[j + 1 :] for row in N]) for j in range(Nc)]


def constraint_point(vbar: Sequence, alpha, beta, r: Sequence | None = None) -> tuple[list, list]:
    """A point ``(v, w)`` of ``s_1 = ... = s_{Nc-1} = 0``: ``w = alpha v + beta K(v)``.

    ``K`` is :func:`constraint_kernel`.  Returns ``(v, w)`` (``v`` closed by :func:`close_chain`).

    Examples
    --------
    >>> from fractions import Fraction as Q
    >>> v, w = constraint_point([Q(1), Q(2), Q(3)], 1, 1)
    >>> [str(c) for c in endpoint(v, w, n=4)[:3]]
    ['0', '0', '0']
    """
    vs = close_chain(vbar)
    K = constraint_kernel(vbar, r)
    return vs, [Fraction(alpha) * a + Fraction(beta) * b for a, b in zip(vs, K)]


def top_direction_reachable(vbar: Sequence, n: int) -> bool:
    """Whether ``s = (0, ..., 0, c)``, ``c != 0``, is reached with these ``v`` for some ``w``.

    ``v_Nc = -S_{Nc-1}`` (``s_1 = 0``); ``s`` is linear in ``w``, so the answer is an exact rank
    test: the row giving ``s_n`` is not in the span of the rows giving ``s_2..s_{n-1}``.  This is
    the question of Step 4 of the proof (``Nc = n``: which ``v`` make the construction work).
    """
    from ..exact.polyring import rank_fraction

    vs = close_chain(vbar)
    Nc = len(vs)
    B = B_at(n, vs)
    M = [[Fraction(1)] * Nc] + B[: n - 3]
    return rank_fraction(M + [B[n - 3]]) > rank_fraction(M)


def step4_conditions(Nc: int) -> dict:
    """The genericity conditions of Step 4 as sympy expressions that must not vanish.

    Returns a dict with

    ``"paper"``
        the printed condition: ``v_{Nc-1}`` and every sum of strictly less than ``Nc-2``
        successive controls among ``v_1..v_{Nc-1}``;
    ``"numerator"``
        the factors of the numerator of (A.32): ``v_{Nc-1}``, ``S_i`` and ``T_i`` for
        ``2 <= i <= Nc-2`` (claim ``A.32-numerator``);
    ``"denominator"``
        the factors of ``det E`` (interior sums and ``Q_Nc``, see :func:`det_E_factored`): where
        one vanishes the proof's elimination breaks down although the motion need not;
    ``"motion"``
        the sums of 2..Nc-2 successive controls among ``v_1..v_{Nc-1}``
        (:func:`genericity_factors`): where one vanishes the top direction is lost
        (checked by exact rank tests at points, :func:`top_direction_reachable`).

    Examples
    --------
    >>> step4_conditions(4)["motion"]
    [v1 + v2, v2 + v3]
    >>> step4_conditions(4)["paper"]
    [v3, v1, v2]
    """
    v = sympy.symbols(f"v1:{Nc}")

    def run(a, b):
        return sympy.Add(*v[a - 1 : b])

    paper = []
    for e in [v[Nc - 2]] + [run(a, a + length - 1) for length in range(1, Nc - 2) for a in range(1, Nc - length + 1)]:
        if e not in paper:
            paper.append(e)
    numerator = [v[Nc - 2]] + [run(1, i) for i in range(2, Nc - 1)] + [run(Nc - i, Nc - 1) for i in range(2, Nc - 1)]
    S = [run(1, j) for j in range(1, Nc - 2)]
    T = [run(Nc - j, Nc - 1) for j in range(1, Nc - 2)]
    Q = (
        sympy.expand(sympy.Add(*[sympy.Mul(*S[:i], *[-t for t in T[: Nc - 3 - i]]) for i in range(Nc - 2)]))
        if Nc > 3
        else sympy.Integer(1)
    )
    interior = [run(j, j + i - 1) for i in range(2, Nc - 2) for j in range(2, Nc - i)]
    return {
        "paper": paper,
        "numerator": numerator,
        "denominator": interior + ([Q] if Nc > 3 else []),
        "motion": [run(a, b) for a, b in genericity_factors(Nc)],
    }


def schur_numerator(D: Sequence, Nc: int, q: int, one):
    """``det E * bbar_{Nc+q,1} - R_{Nc+q} adj(E) C``: the Schur complement of (A.25) times ``det E``.

    Computed with the adjugate (cofactors by :func:`liealg.exact.polyring.det_ring`), independently of
    ``det F``; the Schur determinant identity behind (A.27) says it equals
    ``(-1)^{Nc-3} det F_{Nc+q}``.

    Examples
    --------
    >>> C, D, _ = D_derived(5, 4)
    >>> schur_numerator(D, 4, 1, C.one) == -det_ring(F_matrix(D, 4, 1))
    True
    """
    Cb, Eb, b, Rk = partition(D, Nc, Nc + q)
    m = len(Eb)
    dE = det_ring(Eb, one=one) if m else one
    total = dE * b
    for i in range(m):
        for j in range(m):
            # adj(E)[i][j] = (-1)^{i+j} det(E without row j and column i)
            minor = [[Eb[r][c] for c in range(m) if c != i] for r in range(m) if r != j]
            cof = det_ring(minor, one=one) if minor else one
            total = total - Rk[i] * cof * Cb[j] * (-1) ** (i + j)
    return total
