"""Checks at the doors of the public API: a wrong argument is a ``TypeError`` or ``ValueError`` naming it.

The engine's functions are called from Python with anything a caller can pass; these helpers check the
type, the integrality, the range and the finiteness of an argument at the top of a public function, so
that a bad one is refused with a message that names it, not answered with nonsense or an error from deep
inside.  Expressions are never parsed from text: :func:`expression` refuses a ``str`` (sympy's
``Matrix`` and ``sympify`` would evaluate it as Python).

>>> integer(3, "Nc", low=1)
3
>>> integer(2.5, "Nc", low=1)
Traceback (most recent call last):
...
TypeError: Nc must be an integer, got float 2.5
>>> expression("__import__('os')", "fields[0][0]")
Traceback (most recent call last):
...
TypeError: fields[0][0] is a str: text is never parsed as an expression here; build it with sympy (e.g.
sympy.cos(theta))
"""

from __future__ import annotations

import math
import numbers

import sympy as sp

__all__ = ["integer", "real", "expression", "shown"]


def shown(value) -> str:
    """``repr(value)``, cut to 60 characters, for messages."""
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def integer(value, name: str, low: int | None = None, high: int | None = None) -> int:
    """``value`` as an ``int`` if it is an integer (not a bool, not a float) in ``[low, high]``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name} must be an integer, got {type(value).__name__} {shown(value)}")
    value = int(value)
    if low is not None and value < low:
        raise ValueError(f"{name} must be >= {low}, got {value}")
    if high is not None and value > high:
        raise ValueError(f"{name} must be <= {high}, got {value}")
    return value


def real(
    value,
    name: str,
    low: float | None = None,
    high: float | None = None,
    strict_low: bool = False,
    allow_inf: bool = False,
) -> float:
    """``value`` as a ``float`` if it is a real number (not a bool, not a str), finite (or ``+inf`` with
    ``allow_inf``), in ``[low, high]`` (``(low, high]`` with ``strict_low``)."""
    if isinstance(value, (bool, str, bytes)) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a real number, got {type(value).__name__} {shown(value)}")
    value = float(value)
    if math.isnan(value) or (math.isinf(value) and not (allow_inf and value > 0)):
        raise ValueError(f"{name} must be finite, got {value}")
    if low is not None and (value <= low if strict_low else value < low):
        raise ValueError(f"{name} must be {'>' if strict_low else '>='} {low:g}, got {value:g}")
    if high is not None and value > high:
        raise ValueError(f"{name} must be <= {high:g}, got {value:g}")
    return value


def expression(value, name: str) -> sp.Expr:
    """``value`` as a sympy expression: a number or a sympy ``Expr``, never text (``str``/``bytes``) nor an
    object that sympy would turn into text to parse it."""
    if isinstance(value, (str, bytes)):
        raise TypeError(
            f"{name} is a {type(value).__name__}: text is never parsed as an expression here; "
            f"build it with sympy (e.g. sympy.cos(theta))"
        )
    try:
        expr = sp.sympify(value, strict=True)
    except (sp.SympifyError, TypeError, ValueError):
        raise TypeError(
            f"{name} must be a number or a sympy expression, got {type(value).__name__} {shown(value)}"
        ) from None
    if not isinstance(expr, sp.Expr):
        raise TypeError(f"{name} must be a number or a sympy expression, got {type(expr).__name__} {shown(expr)}")
    return expr
