"""The systems of the paper and a few classic relatives.

- :func:`chained` — the (2,n) chained system, Definition 2, eq. (6);
- :func:`car` — the car-like vehicle in natural coordinates, eq. (7);
- :func:`car_chained_coordinates`, :func:`car_chained_feedback` — the change of coordinates and
  feedback (8) that turn (7) into the (2,4) chained system (9);
- :func:`unicycle` and :func:`trailers` — the unicycle, alone or towing N trailers hitched at the
  axle centres.
"""

from __future__ import annotations

import sympy as sp

from .lie.fields import DriftlessSystem

__all__ = ["chained", "car", "car_chained_coordinates", "car_chained_feedback", "chained_car", "unicycle", "trailers"]


def chained(n: int) -> DriftlessSystem:
    """The (2,n) chained system (6): ``X1 = (1, 0, x2, ..., x_{n-1})``, ``X2 = e_2``.

    Parameters
    ----------
    n : int
        The dimension, ``n >= 2``.

    Returns
    -------
    DriftlessSystem
        Coordinates ``(x1, ..., xn)``, fields ``(X1, X2)``.

    Examples
    --------
    >>> chained(4).fields[0].T
    Matrix([[1, 0, x2, x3]])
    """
    if not isinstance(n, int) or n < 2:
        raise ValueError(f"a (2,n) chained system needs an integer n >= 2, got {n!r}")
    x = sp.symbols(f"x1:{n + 1}")
    X1 = sp.Matrix([1, 0] + [x[k - 1] for k in range(2, n)])
    X2 = sp.Matrix([0, 1] + [0] * (n - 2))
    return DriftlessSystem(tuple(x), (X1, X2), name=f"(2,{n}) chained system")


def car(l=1) -> DriftlessSystem:
    """Car-like vehicle in natural coordinates ``z = (xc, yc, θ, φ)``, eq. (7).

    ``Z1 = (cos θ, sin θ, tan φ / l, 0)`` (linear velocity ``u1``), ``Z2 = (0, 0, 0, 1)``
    (steering velocity ``u2``); ``l`` is the wheelbase.  The filtration engine needs a rational
    ``l`` (it works over QQ and refuses a symbolic one, naming it); a positive symbol is fine for
    exact symbolic work such as claim E1's check of (8).

    Parameters
    ----------
    l : int, Fraction or sympy expression, optional
        The wheelbase (default 1).

    Returns
    -------
    DriftlessSystem
        Coordinates ``(xc, yc, theta, phi)``, fields ``(Z1, Z2)``.
    """
    xc, yc, th, ph = sp.symbols("xc yc theta phi", real=True)
    Z1 = sp.Matrix([sp.cos(th), sp.sin(th), sp.tan(ph) / l, 0])
    Z2 = sp.Matrix([0, 0, 0, 1])
    return DriftlessSystem((xc, yc, th, ph), (Z1, Z2), name="car (7)")


def car_chained_coordinates(l=1) -> sp.Matrix:
    """Chained coordinates (8) of the car: ``x = (xc, tan φ/(l cos³θ), tan θ, yc)``."""
    xc, yc, th, ph = car(l).coords
    return sp.Matrix([xc, sp.tan(ph) / (l * sp.cos(th) ** 3), sp.tan(th), yc])


def car_chained_feedback(l=1) -> tuple:
    """Feedback (8) as printed: ``(v, w)`` in terms of ``(z, u1, u2)``, and the input symbols.

    ``v = u1 cos θ``, ``w = u2/(l cos³θ cos²φ) + 3 tan²φ sin θ u1/(l² cos⁴θ)``.

    Returns
    -------
    (v, w), (u1, u2)
    """
    xc, yc, th, ph = car(l).coords
    u1, u2 = sp.symbols("u1 u2", real=True)
    v = u1 * sp.cos(th)
    w = u2 / (l * sp.cos(th) ** 3 * sp.cos(ph) ** 2) + 3 * sp.tan(ph) ** 2 * sp.sin(th) * u1 / (l**2 * sp.cos(th) ** 4)
    return (v, w), (u1, u2)


def chained_car() -> DriftlessSystem:
    """The chained car (9): the (2,4) chained system ``X1 = (1, 0, x2, x3)``, ``X2 = e_2``."""
    return chained(4)


def unicycle() -> DriftlessSystem:
    """Unicycle ``(x, y, θ)``: ``Z1 = (cos θ, sin θ, 0)``, ``Z2 = (0, 0, 1)``.

    Returns
    -------
    DriftlessSystem
        Coordinates ``(x, y, theta)``, fields ``(Z1, Z2)``.
    """
    x, y, th = sp.symbols("x y theta", real=True)
    return DriftlessSystem((x, y, th), (sp.Matrix([sp.cos(th), sp.sin(th), 0]), sp.Matrix([0, 0, 1])), name="unicycle")


def trailers(N: int) -> DriftlessSystem:
    """Unicycle towing ``N`` trailers hitched at the axle centres (unit hitch lengths).

    Coordinates ``(x, y, θ0, θ1, ..., θN)``; inputs ``u1 = v0`` (the unicycle's speed) and
    ``u2 = θ0'``.  Trailer ``i`` obeys ``θi' = v_{i-1} sin(θ_{i-1} - θi)`` and
    ``v_i = v_{i-1} cos(θ_{i-1} - θi)``.

    Parameters
    ----------
    N : int
        The number of trailers, ``N >= 0``.

    Returns
    -------
    DriftlessSystem
        Coordinates ``(x, y, theta0, ..., thetaN)``, fields ``(Z1, Z2)``.
    """
    if not isinstance(N, int) or N < 0:
        raise ValueError(f"the number of trailers must be an integer >= 0, got {N!r}")
    x, y = sp.symbols("x y", real=True)
    th = sp.symbols(f"theta0:{N + 1}", real=True)
    speed = sp.Integer(1)  # v_{i-1} / v0
    Z1 = [sp.cos(th[0]), sp.sin(th[0]), 0]
    for i in range(1, N + 1):
        Z1.append(speed * sp.sin(th[i - 1] - th[i]))
        speed = speed * sp.cos(th[i - 1] - th[i])
    Z2 = [0, 0, 1] + [0] * N
    return DriftlessSystem((x, y) + tuple(th), (sp.Matrix(Z1), sp.Matrix(Z2)), name=f"unicycle with {N} trailer(s)")
