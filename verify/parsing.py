"""Turning command-line text into sympy objects, with one-line errors (no mathematics here).

Every expression goes through :func:`verify.safe_expr.parse_expression` (a whitelist walk of Python's
``ast``; no ``parse_expr``, no ``eval``).
"""
from __future__ import annotations

import sympy as sp

from .errors import UsageError
from .safe_expr import parse_constant, parse_expression, parse_vars

__all__ = ["parse_vars", "parse_expression", "parse_field", "parse_point"]


def _split_top_level(text: str) -> list:
    """Split on commas that are not inside parentheses: ``"sin(a),f(x,y)"`` -> 2 parts."""
    parts, depth, current = [], 0, []
    for ch in text:
        if ch in "([":
            depth += 1
        elif ch in ")]":
            depth -= 1
        if ch == "," and depth == 0:
            parts.append("".join(current))
            current = []
        else:
            current.append(ch)
    parts.append("".join(current))
    return [p.strip() for p in parts]


def parse_field(text: str, symbols: tuple, index: int) -> sp.Matrix:
    """``"cos(theta),sin(theta),0"`` -> a column vector; its length must match the variables."""
    parts = _split_top_level(text)
    if len(parts) != len(symbols):
        raise UsageError(
            f"--field {index}: {len(parts)} component(s) but --vars names {len(symbols)} variable(s)"
        )
    return sp.Matrix([parse_expression(p, symbols, f"--field {index}, component {k}") for k, p in enumerate(parts, 1)])


def parse_point(text: str, symbols: tuple) -> dict:
    """``"theta=pi/2,x=1"`` -> ``{theta: pi/2, x: 1}``; names must be variables, values constants."""
    point = {}
    by_name = {s.name: s for s in symbols}
    for item in _split_top_level(text):
        if "=" not in item:
            raise UsageError(f"--at: expected name=value, got {item!r}")
        name, value = (t.strip() for t in item.split("=", 1))
        if name not in by_name:
            raise UsageError(f"--at: {name!r} is not one of the variables ({', '.join(by_name)})")
        if by_name[name] in point:
            raise UsageError(f"--at: {name!r} is given twice")
        point[by_name[name]] = parse_constant(value, f"--at {name}")
    if not point:
        raise UsageError("--at: no coordinates given")
    return point
