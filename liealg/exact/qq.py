"""Exact linear algebra over QQ, in one place, on python-flint's ``fmpq_mat``.

Matrices are lists of rows of exact rationals (``int``, :class:`fractions.Fraction`, ``"p/q"``
strings, or anything with ``numerator``/``denominator``); results are :class:`~fractions.Fraction` s.  Every exact
rank, determinant, solve, null space and echelon form of the engine at a rational point goes
through here.  (Determinants *over polynomial rings* stay in :mod:`liealg.exact.polyring`, where
Bareiss and Berkowitz are the two independent routes the Appendix checks compare;
:func:`liealg.exact.polyring.berkowitz_det` over Fractions is the independent second route at points.)

``fmpq_mat`` is FLINT's fraction-free arithmetic, two to three orders of magnitude faster than
Gauss-Jordan over Python Fractions on 10 x 10 to 30 x 30 matrices (``benchmarks/bench_linalg.py``,
recorded on the Benchmarks page).
"""

from __future__ import annotations

from collections.abc import Sequence
from fractions import Fraction

import flint

__all__ = [
    "to_fraction",
    "to_fmpq_mat",
    "rank",
    "exact_rank",
    "det",
    "solve",
    "rref",
    "nullspace",
    "from_fmpq",
    "nonzero_maximal_minor",
    "solve_min_norm",
    "solve_exact",
]


def to_fraction(value) -> Fraction:
    """An exact rational (int, Fraction, sympy/gmpy/flint rational, ``"p/q"`` string) as a Fraction.

    Examples
    --------
    >>> to_fraction("-3/4"), to_fraction(2)
    (Fraction(-3, 4), Fraction(2, 1))
    """
    if isinstance(value, Fraction):
        return value
    if isinstance(value, (int, str)):
        return Fraction(value)
    if isinstance(value, flint.fmpq):
        return from_fmpq(value)
    if isinstance(value, float):
        raise TypeError("a float is not an exact rational; pass a Fraction, int or 'p/q' string")
    try:
        return Fraction(int(value.numerator), int(value.denominator))
    except AttributeError:
        raise TypeError(f"cannot read {value!r} as an exact rational") from None


def _q(value) -> flint.fmpq:
    if isinstance(value, flint.fmpq):
        return value
    if isinstance(value, int):
        return flint.fmpq(value)
    x = to_fraction(value)
    return flint.fmpq(x.numerator, x.denominator)


def from_fmpq(x: flint.fmpq) -> Fraction:
    """A flint rational as a :class:`~fractions.Fraction`."""
    return Fraction(int(x.p), int(x.q))


def to_fmpq_mat(rows: Sequence[Sequence], ncols: int | None = None) -> flint.fmpq_mat:
    """A list of rows as an ``fmpq_mat`` (``ncols`` for a matrix with no rows).

    Raises ``ValueError`` when the rows have different lengths.
    """
    rows = [list(r) for r in rows]
    width = len(rows[0]) if rows else (ncols or 0)
    if any(len(r) != width for r in rows):
        raise ValueError("the rows of the matrix have different lengths")
    M = flint.fmpq_mat(len(rows), width)
    for i, row in enumerate(rows):
        for j, x in enumerate(row):
            if x:
                M[i, j] = _q(x)
    return M


def rank(rows: Sequence[Sequence]) -> int:
    """Rank of a rational matrix.

    Parameters
    ----------
    rows : sequence of sequences of exact rationals
        The matrix, row by row.

    Returns
    -------
    int
        Its rank over QQ.

    Examples
    --------
    >>> rank([[1, 2], [2, 4]])
    1
    """
    if not rows or not len(rows[0]):
        return 0
    return to_fmpq_mat(rows).rank()


#: The name the reachability code has always used for :func:`rank`.
exact_rank = rank


def det(rows: Sequence[Sequence]) -> Fraction:
    """Determinant of a square rational matrix.

    Parameters
    ----------
    rows : sequence of sequences of exact rationals
        A square matrix, row by row (the empty matrix has determinant 1).

    Returns
    -------
    Fraction

    Examples
    --------
    >>> det([[1, 2], [3, 4]])
    Fraction(-2, 1)
    """
    if not rows:
        return Fraction(1)
    M = to_fmpq_mat(rows)
    if M.nrows() != M.ncols():
        raise ValueError(f"a determinant needs a square matrix, got {M.nrows()} x {M.ncols()}")
    return from_fmpq(M.det())


def solve(rows: Sequence[Sequence], rhs: Sequence) -> list[Fraction]:
    """The solution of the square nonsingular system ``A x = b``.

    Parameters
    ----------
    rows : sequence of sequences of exact rationals
        The square matrix ``A``.
    rhs : sequence of exact rationals
        The right side ``b``.

    Returns
    -------
    list of Fraction
        ``x``.

    Raises
    ------
    ZeroDivisionError
        When ``A`` is singular.

    Examples
    --------
    >>> solve([[2, 0], [0, 4]], [1, 1])
    [Fraction(1, 2), Fraction(1, 4)]
    """
    if not rows:
        return []
    A = to_fmpq_mat(rows)
    if A.nrows() != A.ncols():
        raise ValueError(f"solve needs a square matrix, got {A.nrows()} x {A.ncols()}")
    if A.rank() < A.nrows():
        raise ZeroDivisionError("singular system")
    b = to_fmpq_mat([[x] for x in rhs])
    x = A.solve(b)
    return [from_fmpq(x[i, 0]) for i in range(x.nrows())]


def rref(rows: Sequence[Sequence]) -> tuple[list[list[Fraction]], list[int]]:
    """Reduced row echelon form and the pivot columns.

    Parameters
    ----------
    rows : sequence of sequences of exact rationals
        The matrix, row by row.

    Returns
    -------
    (list of list of Fraction, list of int)
        The reduced rows (zero rows last, as many rows as given) and the pivot columns.

    Examples
    --------
    >>> rref([[2, 4], [1, 3]])[1]
    [0, 1]
    """
    if not rows:
        return [], []
    R, r = to_fmpq_mat(rows).rref()
    out = [[from_fmpq(R[i, j]) for j in range(R.ncols())] for i in range(R.nrows())]
    return out, _pivots(R, r)


def _pivots(R: flint.fmpq_mat, r: int) -> list[int]:
    """The pivot columns of the first ``r`` rows of a reduced echelon form."""
    return [next(j for j in range(R.ncols()) if R[i, j] != 0) for i in range(r)]


def nullspace(rows: Sequence[Sequence], ncols: int | None = None) -> list[list[Fraction]]:
    """A basis of the right null space (one vector per free column of the echelon form).

    Parameters
    ----------
    rows : sequence of sequences of exact rationals
        The matrix, row by row.
    ncols : int, optional
        The number of columns, needed only for a matrix with no rows.

    Returns
    -------
    list of list of Fraction
        Basis vectors ``x`` with ``A x = 0``; the free coordinate of each is 1.

    Examples
    --------
    >>> nullspace([[1, 1]])
    [[Fraction(-1, 1), Fraction(1, 1)]]
    """
    width = len(rows[0]) if rows else (ncols or 0)
    if ncols is not None and rows and ncols != width:
        raise ValueError(f"ncols = {ncols} but the rows have {width} entries")
    R, pivots = rref(rows) if rows else ([], [])
    basis = []
    for f in (c for c in range(width) if c not in pivots):
        x = [Fraction(0)] * width
        x[f] = Fraction(1)
        for i, c in enumerate(pivots):
            x[c] = -R[i][f]
        basis.append(x)
    return basis


def nonzero_maximal_minor(matrix: Sequence[Sequence]) -> tuple[list[int], Fraction] | None:
    """Columns of a nonzero maximal (rows x rows) minor and its determinant, or ``None``.

    A replayable certificate that a wide matrix has full row rank (the pivot columns of the
    echelon form, 0-based, and their determinant).

    Examples
    --------
    >>> nonzero_maximal_minor([[1, 1, 1], [0, 1, 2]])
    ([0, 1], Fraction(1, 1))
    """
    rows = [[to_fraction(x) for x in r] for r in matrix]
    if not rows:
        return [], Fraction(1)
    pivots = _pivots(*to_fmpq_mat(rows).rref())
    if len(pivots) < len(rows):
        return None
    return pivots, det([[r[c] for c in pivots] for r in rows])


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
    red, pivots = rref([gram[i] + [b[i]] for i in range(rows)])
    if pivots != list(range(rows)):
        raise ValueError("the matrix does not have full row rank")
    y = [red[i][rows] for i in range(rows)]
    cols = len(A[0]) if A else 0
    return [sum((A[i][j] * y[i] for i in range(rows)), Fraction(0)) for j in range(cols)]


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
    red, pivots = rref([A[i] + [b[i]] for i in range(len(A))])
    if cols in pivots:
        return None
    x = [Fraction(0)] * cols
    for r, c in enumerate(pivots):
        x[c] = red[r][cols]
    return x
