"""The chained group: the Lie group law (A.16) on R^n, exact flows and the endpoint map.

The (2,n) chained system (6) is ``x1' = v, x2' = w, xk' = x_{k-1} v (k >= 3)``.  Its vector
fields are left-invariant for the group law (A.16)

    x . y = exp(A y1) x + y,   A = sum_{i>=2} E_{i+1,i},

so the flow of a held control from ``x`` is ``x . e^{Y}(0)``, and the endpoint map (10)/(A.17)
of a control sequence is a product of exponentials.

Every function here is generic over the number type: it needs ``+``, ``-``, ``*`` and
multiplication by a :class:`fractions.Fraction` (python-flint numbers, ``fmpq`` and
``fmpq_mpoly``, which refuse Fractions, get ``flint.fmpq`` scalars instead).  Fractions give exact points, floats give
numerics, and elements of a sympy polynomial ring (``sympy.polys.rings``) over ``QQ`` give
the endpoint map as exact polynomials in the controls.  Indices are 0-based in code:
``x[0]`` is the paper's ``x_1``.
"""

from __future__ import annotations

from collections.abc import Sequence
from fractions import Fraction
from functools import cache
from math import factorial

__all__ = [
    "identity",
    "group_product",
    "group_inverse",
    "exp_shift",
    "exp_point",
    "flow",
    "endpoint",
    "trajectory",
    "flow_by_integration",
]


def _is_flint(*xs) -> bool:
    return any(type(x).__module__.startswith("flint") for x in xs)


@cache
def _inv_fact(m: int, flint_scalar: bool = False):
    """``1/m!``: a Fraction, or a ``flint.fmpq`` for python-flint numbers (which refuse Fractions)."""
    if flint_scalar:
        import flint

        return flint.fmpq(1, factorial(m))
    return Fraction(1, factorial(m))


def identity(n: int) -> list:
    """Identity element ``0`` of the chained group on R^n.

    Examples
    --------
    >>> identity(3)
    [0, 0, 0]
    """
    return [0] * n


def exp_shift(tau, x: Sequence) -> list:
    """``exp(A tau) x`` for the nilpotent shift ``A`` of (A.16).

    ``A`` has ones at ``(i+1, i)`` for ``i >= 2`` (1-based), so ``(exp(A tau) x)_k =
    sum_{m=0}^{k-2} tau^m/m! x_{k-m}`` for ``k >= 2`` and ``x_1`` is left alone.
    """
    n = len(x)
    out = [x[0]] if n else []
    fl = _is_flint(tau, *x)
    powers = [1]
    for _ in range(1, n):
        powers.append(powers[-1] * tau)
    scaled = [None] + [powers[m] * _inv_fact(m, fl) for m in range(1, n)]
    for k in range(1, n):  # 0-based k is the paper's k+1 >= 2
        acc = x[k]
        for m in range(1, k):  # x_{k-m} must have paper index >= 2, i.e. 0-based >= 1
            acc = acc + scaled[m] * x[k - m]
        out.append(acc)
    return out


def group_product(x: Sequence, y: Sequence) -> list:
    """Group law (A.16): ``x . y = exp(A y_1) x + y``.

    Parameters
    ----------
    x, y : sequence of numbers
        Two points of ``R^n`` (exact numbers stay exact).

    Returns
    -------
    list
        ``x . y``.

    Examples
    --------
    >>> from fractions import Fraction as Q
    >>> group_product([1, 2, 3], [Q(1, 2), 0, 0])
    [Fraction(3, 2), 2, Fraction(4, 1)]
    """
    if len(x) != len(y):
        raise ValueError(f"group elements of different dimensions {len(x)} and {len(y)}")
    shifted = exp_shift(y[0], x)
    return [a + b for a, b in zip(shifted, y)]


def group_inverse(x: Sequence) -> list:
    """Inverse for (A.16): ``x^{-1} = -exp(-A x_1) x``.

    Parameters
    ----------
    x : sequence of numbers
        A point of ``R^n``.

    Returns
    -------
    list
        ``x^{-1}``, with ``x . x^{-1} = 0``.

    Examples
    --------
    >>> x = [1, 2, 3, 4]
    >>> [int(c) for c in group_product(x, group_inverse(x))]
    [0, 0, 0, 0]
    """
    return [-c for c in exp_shift(-x[0], x)]


def exp_point(v, w, n: int, Te=1) -> list:
    """``e^{Te (X1 v + X2 w)}(0)``: the exact flow from the identity, eq. (A.18).

    ``(v T, w T, v w T^2/2!, ..., v^{n-2} w T^{n-1}/(n-1)!)``.

    Examples
    --------
    >>> exp_point(2, 3, 5)
    [2, 3, Fraction(3, 1), Fraction(2, 1), Fraction(1, 1)]
    """
    if n < 2:
        raise ValueError(f"a (2,n) chained system needs n >= 2, got n = {n}")
    out = [v * Te, w * Te]
    vt = v * Te
    term = w * Te
    fl = _is_flint(v, w, Te)
    for k in range(2, n):  # paper index k+1 >= 3: v^{k-1} w T^k / k!
        term = term * vt
        out.append(term * _inv_fact(k, fl))
    return out


def flow(x: Sequence, v, w, Te=1) -> list:
    """State after holding ``(v, w)`` for ``Te`` from ``x`` (left invariance: ``x . e^Y(0)``).

    Parameters
    ----------
    x : sequence of numbers
        The state before the move.
    v, w : number
        The held controls.
    Te : number, optional
        The duration of the move (default 1).

    Returns
    -------
    list
        The state after the move (exact for exact inputs).
    """
    return group_product(x, exp_point(v, w, len(x), Te))


def trajectory(vs: Sequence, ws: Sequence, x0: Sequence | None = None, n: int | None = None, Te=1) -> list:
    """States at the sampling instants ``[x(0), x(Te), ..., x(Nc Te)]`` of a held-control sequence.

    Parameters
    ----------
    vs, ws : sequences of equal length Nc
        The controls ``v_1..v_Nc`` and ``w_1..w_Nc``.
    x0 : sequence, optional
        Initial state (default: the identity ``0``); its length is ``n``.
    n : int, optional
        Dimension when ``x0`` is not given.
    Te : number, optional
        Duration of each move (default 1).

    Returns
    -------
    list of list
        ``Nc + 1`` states, the first ``x0``.
    """
    if len(vs) != len(ws):
        raise ValueError(f"{len(vs)} values of v but {len(ws)} of w")
    if n is not None:
        from ..arguments import integer

        n = integer(n, "n", low=2)
    if x0 is None:
        if n is None:
            raise ValueError("give x0 or n")
        x0 = identity(n)
    elif n is not None and len(x0) != n:
        raise ValueError(f"x0 has {len(x0)} components but n = {n}")
    elif len(x0) < 2:
        raise ValueError(f"x0 must be a state of a (2,n) chained system, n >= 2; got {len(x0)} component(s)")
    states = [list(x0)]
    for v, w in zip(vs, ws):
        states.append(flow(states[-1], v, w, Te))
    return states


def endpoint(vs: Sequence, ws: Sequence, x0: Sequence | None = None, n: int | None = None, Te=1) -> list:
    """Endpoint map ``s`` of (10)/(A.17): ``x0 . e^{Y_1}(0) . ... . e^{Y_Nc}(0)``.

    Parameters
    ----------
    vs, ws : sequences of equal length Nc
        The controls ``v_1..v_Nc`` and ``w_1..w_Nc``.
    x0 : sequence, optional
        Initial state (default: the identity ``0``).
    n : int, optional
        Dimension when ``x0`` is not given.
    Te : number, optional
        Duration of each move (default 1).

    Returns
    -------
    list
        The final state ``s(nu)`` (exact for exact inputs).

    Examples
    --------
    Move along x2, then along x1: the second move turns x2 into x3.

    >>> [int(c) for c in endpoint([0, 1], [1, 0], n=3)]
    [1, 1, 1]
    """
    return trajectory(vs, ws, x0=x0, n=n, Te=Te)[-1]


def flow_by_integration(x: Sequence, v, w, Te=1) -> list:
    """Flow of the chained ODE (6) with held ``(v, w)``, by integrating it term by term.

    Independent of the group law: with constant controls ``x1(t) = x1 + v t``,
    ``x2(t) = x2 + w t`` and ``xk(t) = xk + v int_0^t x_{k-1}``, so each coordinate is a
    polynomial in ``t``; its coefficients are integrated exactly and the result is evaluated at
    ``t = Te``.  It is the reference against which (A.16)-(A.18) are checked.

    Parameters
    ----------
    x : sequence
        Initial state, length ``n >= 2`` (Fractions, floats or ring elements).
    v, w : number or ring element
        The held controls.
    Te : number, optional
        Holding time (default 1).

    Returns
    -------
    list
        The state at ``t = Te``.

    Examples
    --------
    >>> [str(c) for c in flow_by_integration([0, 0, 0, 0], 2, 3)]
    ['2', '3', '3', '2']
    """
    n = len(x)
    if n < 2:
        raise ValueError(f"a (2,n) chained system needs n >= 2, got n = {n}")
    coeffs = [[x[0], v], [x[1], w]]  # coordinate k as coefficients of t^0, t^1, ...
    for k in range(2, n):
        prev = coeffs[-1]
        integ = [x[k]] + [c * v * Fraction(1, m + 1) for m, c in enumerate(prev)]
        coeffs.append(integ)
    out = []
    for cs in coeffs:
        acc = cs[-1]
        for c in reversed(cs[:-1]):  # Horner in t = Te
            acc = acc * Te + c
        out.append(acc)
    return out
