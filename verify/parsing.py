"""Turning command-line text into sympy objects, with one-line errors (no mathematics here).

Every expression goes through :func:`verify.safe_expr.parse_expression` (a whitelist walk of Python's
``ast``; no ``parse_expr``, no ``eval``).
"""

from __future__ import annotations

import sympy as sp

from .errors import UsageError
from .safe_expr import parse_constant, parse_expression, parse_vars

__all__ = [
    "parse_vars",
    "parse_expression",
    "parse_field",
    "parse_point",
    "resolve_point",
    "point_text",
    "parse_transform",
]


def split_top_level(text: str) -> list:
    """Split on commas that are not inside parentheses: ``"sin(a),f(x,y)"`` -> 2 parts."""
    parts: list = []
    current: list = []
    depth = 0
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
    parts = split_top_level(text)
    if len(parts) != len(symbols):
        raise UsageError(f"--field {index}: {len(parts)} component(s) but --vars names {len(symbols)} variable(s)")
    return sp.Matrix([parse_expression(p, symbols, f"--field {index}, component {k}") for k, p in enumerate(parts, 1)])


def parse_point(text: str, symbols: tuple) -> dict:
    """``"theta=pi/2,x=1"`` -> ``{theta: pi/2, x: 1}``; names must be variables, values constants."""
    point = {}
    by_name = {s.name: s for s in symbols}
    for item in split_top_level(text):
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


def resolve_point(text: str | None, symbols: tuple) -> dict:
    """The point ``--at`` means in every command: each coordinate given its value, every other one 0.

    Parameters
    ----------
    text : str or None
        ``"theta=pi/2,x=1"`` (as :func:`parse_point` reads it); ``None``: the origin; an empty text is
        an error (a point was asked for and none given).
    symbols : tuple of sympy.Symbol
        The coordinates, in order.

    Returns
    -------
    dict
        ``{coordinate: exact value}`` for *every* coordinate, in the order of ``symbols``.

    Examples
    --------
    >>> x, y, th = parse_vars("x,y,theta")
    >>> resolve_point("theta=pi/2", (x, y, th))
    {x: 0, y: 0, theta: pi/2}
    """
    if text is not None and not text.strip():
        raise UsageError("--at is empty: give name=value items, e.g. --at theta=0 (or leave --at out)")
    given = parse_point(text, symbols) if text is not None else {}
    return {s: given.get(s, sp.Integer(0)) for s in symbols}


def point_text(point: dict) -> str:
    """``"x=0, y=0, theta=pi/2"``: every coordinate of a point, for the output."""
    return ", ".join(f"{k}={v}" for k, v in point.items())


def parse_transform(transform: str | None, inputs: str | None, symbols: tuple):
    """``--transform`` / ``--inputs`` -> ``(φ, (v, w), (u1, u2))`` for a change to chained form, or ``None``.

    ``transform``: the new coordinates ``x1..xn``, comma-separated expressions in the variables (an
    optional ``x=`` prefix, unless a variable is called ``x``); ``inputs``: ``v``, ``w`` in the variables and the
    original inputs ``u1, u2`` (optional ``v=``, ``w=`` labels).  The inputs are named by the user, so a variable may
    not be called ``u1`` or ``u2``.

    >>> p, q, th = parse_vars("p,q,theta")
    >>> parse_transform("x=p,tan(theta),q", "v=u1*cos(theta),w=u2/cos(theta)**2", (p, q, th))
    ([p, tan(theta), q], (u1*cos(theta), u2/cos(theta)**2), (u1, u2))
    """
    if (transform is None) != (inputs is None):
        raise UsageError("--transform and --inputs go together (the new coordinates and the new inputs)")
    if transform is None:
        return None
    names = {c.name for c in symbols}
    if names & {"u1", "u2"}:
        raise UsageError("the original inputs are called u1, u2: rename the variables u1, u2")
    text = transform.strip()
    if text.startswith("x=") and "x" not in names:
        text = text[2:]
    parts = split_top_level(text)
    if len(parts) != len(symbols):
        raise UsageError(f"--transform: {len(parts)} coordinate(s) but --vars names {len(symbols)} variable(s)")
    phi = [parse_expression(p, symbols, f"--transform, coordinate x{k}") for k, p in enumerate(parts, 1)]
    u1, u2 = sp.symbols("u1 u2", real=True)  # typed by the user in --inputs: user-facing names
    assert inputs is not None  # given together with transform (checked above)
    parts = split_top_level(inputs)
    if len(parts) != 2:
        raise UsageError(f"--inputs: expected 2 expressions (v, w), got {len(parts)}")
    feedback = []
    for name, part in zip(("v", "w"), parts):
        if "=" in part:
            label, part = (t.strip() for t in part.split("=", 1))
            if label != name:
                raise UsageError(f"--inputs: expected {name}=..., got {label}=...")
        feedback.append(parse_expression(part, tuple(symbols) + (u1, u2), f"--inputs {name}"))
    return phi, tuple(feedback), (u1, u2)
