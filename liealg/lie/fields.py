"""Vector fields, driftless systems and the Lie bracket ``[X, Y] = DY X - DX Y``.

A vector field is a ``sympy.Matrix`` column over a tuple of coordinate symbols; a driftless
system ``z' = sum_i u_i Z_i(z)`` (eq. (3)) is a :class:`DriftlessSystem`.  The bracket is
computed with Jacobians, not with ``sympy.diffgeom`` (its ``Commutator`` is known to miss cases).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import sympy as sp

__all__ = ["DriftlessSystem", "jacobian", "bracket", "lie_derivative", "is_zero_field"]


@dataclass(frozen=True)
class DriftlessSystem:
    """A driftless control system ``z' = sum_i u_i Z_i(z)``, eq. (3).

    Parameters
    ----------
    coords : tuple of sympy.Symbol
        The coordinates ``z = (z_1, ..., z_n)``.
    fields : tuple of sympy.Matrix
        The vector fields ``Z_1, ..., Z_m``, each an ``n x 1`` column in ``coords``.
    name : str, optional
        A name for reports.

    Examples
    --------
    >>> import sympy as sp
    >>> x, y, th = sp.symbols("x y theta")
    >>> uni = DriftlessSystem((x, y, th), (sp.Matrix([sp.cos(th), sp.sin(th), 0]), sp.Matrix([0, 0, 1])))
    >>> uni.dimension, uni.inputs
    (3, 2)
    """

    coords: tuple
    """The coordinate symbols ``z_1, ..., z_n``."""
    fields: tuple
    """The control vector fields ``Z_1, ..., Z_m`` as ``n x 1`` sympy matrices."""
    name: str = ""
    """A label for reports."""

    def __post_init__(self) -> None:
        if isinstance(self.coords, (str, bytes)) or not hasattr(self.coords, "__iter__"):
            raise TypeError(f"coords must be a sequence of sympy Symbols, got {type(self.coords).__name__}")
        coords = tuple(self.coords)
        if not coords:
            raise ValueError("a system needs at least one coordinate")
        bad = next((c for c in coords if not isinstance(c, sp.Symbol)), None)
        if bad is not None:
            raise TypeError(f"coords must be sympy Symbols, got {type(bad).__name__} {bad!r}")
        if len(set(coords)) != len(coords):
            raise ValueError(f"repeated coordinate in {coords}")
        if not isinstance(self.name, str):
            raise TypeError(f"name must be a str, got {type(self.name).__name__}")
        if isinstance(self.fields, (str, bytes, sp.MatrixBase)) or not hasattr(self.fields, "__iter__"):
            raise TypeError(
                f"fields must be a sequence of vector fields (one column each), got {type(self.fields).__name__}"
            )
        fields = tuple(_field(f, f"fields[{k}]") for k, f in enumerate(self.fields))
        if not fields:
            raise ValueError("a system needs at least one vector field")
        for k, f in enumerate(fields, 1):
            if f.shape != (len(coords), 1):
                raise ValueError(
                    f"field Z{k} has {f.shape[0] * f.shape[1]} components but there are {len(coords)} coordinates"
                )
        object.__setattr__(self, "coords", coords)
        object.__setattr__(self, "fields", fields)

    @property
    def dimension(self) -> int:
        """Number of coordinates ``n``."""
        return len(self.coords)

    @property
    def inputs(self) -> int:
        """Number of inputs ``m``."""
        return len(self.fields)


def _field(value, name: str) -> sp.Matrix:
    """One vector field as a sympy Matrix, every component checked first (:func:`liealg.arguments.expression`):
    text is refused, never handed to ``sp.Matrix`` (which would evaluate it)."""
    from ..arguments import expression

    if isinstance(value, sp.MatrixBase):
        return sp.Matrix(value)

    def entries(item, where):
        if hasattr(item, "tolist") and not isinstance(item, sp.Basic):  # numpy arrays
            item = item.tolist()
        if isinstance(item, (list, tuple)):
            return [entries(e, f"{where}[{i}]") for i, e in enumerate(item)]
        return expression(item, where)

    if isinstance(value, (str, bytes)) or not (hasattr(value, "__iter__") or hasattr(value, "tolist")):
        raise TypeError(
            f"{name} must be a sympy Matrix or a sequence of components, got {type(value).__name__} {value!r:.60}"
        )
    return sp.Matrix(entries(value if hasattr(value, "tolist") else list(value), name))


def jacobian(X: sp.Matrix, coords: Sequence[sp.Symbol]) -> sp.Matrix:
    """``DX``: the ``n x n`` Jacobian matrix ``dX_i/dz_j``.

    Parameters
    ----------
    X : sympy.Matrix
        A vector field (``n x 1`` column).
    coords : sequence of sympy.Symbol
        The ``n`` coordinates.

    Returns
    -------
    sympy.Matrix
        The ``n x n`` matrix of partial derivatives.
    """
    return sp.Matrix(X).jacobian(sp.Matrix(list(coords)))


def bracket(X: sp.Matrix, Y: sp.Matrix, coords: Sequence[sp.Symbol]) -> sp.Matrix:
    """Lie bracket ``[X, Y] = DY X - DX Y``.

    Parameters
    ----------
    X, Y : sympy.Matrix
        Vector fields (``n x 1`` columns) in ``coords``.
    coords : sequence of sympy.Symbol
        The coordinates.

    Returns
    -------
    sympy.Matrix
        ``[X, Y]``, an ``n x 1`` column (entries expanded, not simplified).

    Examples
    --------
    The first bracket of the (2,3) chained system is ``-e_3``:

    >>> import sympy as sp
    >>> x1, x2, x3 = sp.symbols("x1:4")
    >>> bracket(sp.Matrix([1, 0, x2]), sp.Matrix([0, 1, 0]), (x1, x2, x3)).T
    Matrix([[0, 0, -1]])
    """
    X, Y = sp.Matrix(X), sp.Matrix(Y)
    return jacobian(Y, coords) * X - jacobian(X, coords) * Y


def lie_derivative(f: sp.Expr, X: sp.Matrix, coords: Sequence[sp.Symbol]) -> sp.Expr:
    """``L_X f = df . X``, the derivative of a function along a field."""
    return sum(sp.diff(f, c) * X[i] for i, c in enumerate(coords))


def is_zero_field(X: sp.Matrix) -> bool:
    """Whether every component simplifies to zero (sympy's ``simplify`` after ``expand_trig``).

    ``True`` is certain (each entry was rewritten to 0); ``False`` means only that ``simplify``
    found no zero, which it can miss for complicated entries.  The exact zero test of the engine
    is the rational-chart one (:mod:`liealg.lie.charts`, :mod:`liealg.lie.filtration`).
    """
    return all(sp.simplify(sp.expand_trig(e)) == 0 for e in sp.Matrix(X))
