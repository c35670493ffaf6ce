"""Exact steering of the (2,n) chained system with ``n`` held moves (Proposition 1, sufficiency).

By left invariance (A.16)-(A.17), ``target = start . s(v, w)`` with ``s`` the endpoint map from
the identity, so the moves must realise ``s = start^{-1} . target``.  Choose ``v`` with
``sum v = s_1`` and pairwise distinct partial sums ``S_0 = 0, S_1, ..., S_{n-1}``; then the
linear map ``w -> (s_2..s_n) = A(v) w`` has full rank ``n - 1`` (a polynomial of degree
``<= n-1`` without constant term that takes one value at ``n`` distinct nodes is zero) and
``w`` is its least-norm exact solution.

- :func:`steer` — exact (Fractions), for any ``n >= 2`` and ``Nc >= n`` moves (also ``Nc = n-1``
  when ``s_1 != 0``);
- :func:`steer_float` — the same construction in floating point (numpy), e.g. as a warm start.
"""

from __future__ import annotations

from collections.abc import Sequence
from fractions import Fraction

import numpy as np

from ..exact.qq import exact_rank, solve_min_norm, to_fraction
from .group import endpoint, group_inverse, group_product
from .surjectivity import w_matrix

__all__ = ["relative_target", "default_v", "steer", "steer_float"]


def relative_target(start: Sequence, target: Sequence) -> list:
    """``start^{-1} . target``: the endpoint from the identity that the moves must produce.

    Examples
    --------
    >>> [int(c) for c in relative_target([1, 0, 0], [1, 2, 3])]
    [0, 2, 3]
    """
    if len(start) != len(target):
        raise ValueError(f"start has {len(start)} coordinates but target has {len(target)}")
    return group_product(group_inverse(list(start)), list(target))


def default_v(s1, n: int, nc: int, step=None) -> list:
    """The ``v`` moves used by :func:`steer`: ``(a, ..., a, s1 - (nc-1) a)``.

    The partial sums ``0, a, ..., (nc-1) a`` are distinct for ``a != 0``.  Default ``a``:
    ``s1/nc`` (all moves equal) when ``|s1| >= nc`` or when ``nc < n`` (then ``s1 != 0`` is needed
    and the ``nc + 1`` partial sums ``0, a, ..., nc a`` are distinct); otherwise ``+-1`` with the
    sign of ``s1``.  ``step`` overrides ``a``.

    Examples
    --------
    >>> [str(x) for x in default_v(0, 3, 3)]
    ['1', '1', '-2']
    """
    if step is not None:
        a = step
    elif s1 != 0 and (abs(s1) >= nc or nc < n):
        a = s1 / nc
    else:
        a = -1 if s1 < 0 else 1
    if a == 0:
        raise ValueError("the step a of the v moves must be nonzero")
    return [a] * (nc - 1) + [s1 - (nc - 1) * a]


def steer(start: Sequence, target: Sequence, nc: int | None = None, step=None) -> tuple[list[Fraction], list[Fraction]]:
    """Exact controls ``(vs, ws)`` of ``nc`` (default ``n``) held moves taking ``start`` to ``target``.

    Parameters
    ----------
    start, target : sequences of exact rationals (int, Fraction, ``"p/q"``)
        States of the (2,n) chained system, same length ``n >= 2``.
    nc : int, optional
        Number of moves, default ``n`` (the horizon of Proposition 1).  ``nc >= n`` always works;
        ``nc = n - 1`` works only when the relative target has ``s_1 != 0``.
    step : rational, optional
        The common value ``a`` of the first ``nc - 1`` moves of ``v`` (see :func:`default_v`).

    Returns
    -------
    vs, ws : list of Fraction
        ``nc`` moves each, with ``endpoint(vs, ws, x0=start) == target`` exactly.

    Raises
    ------
    ValueError
        When the chosen ``v`` does not give ``w -> (s_2..s_n)`` full rank (e.g. ``nc < n`` and
        ``s_1 = 0``: then no ``nc``-move sequence may exist at all, see Proposition 1).

    Examples
    --------
    >>> vs, ws = steer([0, 0, 0, 0], [0, 0, 0, 1])
    >>> [str(x) for x in vs], [str(x) for x in ws]
    (['1', '1', '1', '-3'], ['1', '-2', '1', '0'])
    >>> endpoint(vs, ws, n=4)
    [Fraction(0, 1), Fraction(0, 1), Fraction(0, 1), Fraction(1, 1)]
    """
    start = [to_fraction(x) for x in start]
    target = [to_fraction(x) for x in target]
    n = len(start)
    if n < 2:
        raise ValueError(f"a (2,n) chained system needs n >= 2, got n = {n}")
    nc = n if nc is None else nc
    if nc < 1:
        raise ValueError(f"nc must be >= 1, got {nc}")
    s = relative_target(start, target)
    vs = [Fraction(x) for x in default_v(s[0], n, nc, None if step is None else to_fraction(step))]
    A = w_matrix(vs, n)
    if exact_rank(A) < n - 1:
        raise ValueError(
            f"with nc = {nc} moves and v = {[str(x) for x in vs]} the map w -> (s_2..s_n) is rank deficient; "
            f"use nc >= n = {n}"
        )
    ws = solve_min_norm(A, s[1:])
    return vs, ws


def steer_float(start: Sequence[float], target: Sequence[float], nc: int | None = None, step: float | None = None):
    """Floating-point :func:`steer`: numpy arrays ``(v, w)`` of ``nc`` (default ``n``) moves.

    The same construction in double precision (least-norm ``w`` by ``numpy.linalg.lstsq``); its
    accuracy degrades with ``n`` like a Vandermonde system's.  For a reference, use :func:`steer`.

    Parameters
    ----------
    start, target : sequence of float
        States of the (2,n) chained system.
    nc : int, optional
        Number of moves (default ``n``; at least ``n``).
    step : float, optional
        The scale of the moves ``v`` (default: from the homogeneous norm of the relative target).

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        The moves ``v`` and ``w``, each of length ``nc``.

    Examples
    --------
    >>> v, w = steer_float([0.0, 0.0, 0.0], [1.0, 2.0, 3.0])
    >>> np.allclose(endpoint(list(v), list(w), n=3), [1.0, 2.0, 3.0])
    True
    """
    start = [float(x) for x in start]
    target = [float(x) for x in target]
    n = len(start)
    if n < 2 or len(target) != n:
        raise ValueError("start and target need the same length n >= 2")
    nc = n if nc is None else nc
    s = relative_target(start, target)
    vs = default_v(s[0], n, nc, step)
    cols = []
    for j in range(nc):
        e = [0.0] * nc
        e[j] = 1.0
        cols.append(endpoint(vs, e, n=n)[1:])
    A = np.array(cols, dtype=float).T
    rank = np.linalg.matrix_rank(A)
    if rank < n - 1:
        raise ValueError(f"with nc = {nc} moves the map w -> (s_2..s_n) is (numerically) rank deficient; use nc >= n")
    w, *_ = np.linalg.lstsq(A, np.array(s[1:], dtype=float), rcond=None)
    return np.array(vs, dtype=float), w
