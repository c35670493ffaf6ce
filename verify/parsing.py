"""Turning command-line text into sympy objects, with one-line errors (no mathematics here)."""
from __future__ import annotations

import sympy as sp
from sympy.parsing.sympy_parser import auto_number, auto_symbol, parse_expr, rationalize, standard_transformations

from .errors import UsageError

_FUNCTIONS = {
    name: getattr(sp, name)
    for name in ("sin", "cos", "tan", "cot", "sec", "csc", "exp", "log", "sqrt", "sinh", "cosh", "tanh", "atan", "asin", "acos")
}
_CONSTANTS = {"pi": sp.pi}
_BASE = {"Integer": sp.Integer, "Float": sp.Float, "Rational": sp.Rational, "Symbol": sp.Symbol}
_TRANSFORMS = standard_transformations + (rationalize,)


def parse_vars(text: str) -> tuple:
    """``"x,y,theta"`` -> ``(x, y, theta)`` (real symbols)."""
    names = [t.strip() for t in text.split(",")]
    if not names or any(not t for t in names):
        raise UsageError(f"--vars: empty variable name in {text!r}")
    for name in names:
        if not name.isidentifier():
            raise UsageError(f"--vars: {name!r} is not a valid variable name")
        if name in _FUNCTIONS or name in _CONSTANTS:
            raise UsageError(f"--vars: {name!r} is a reserved function or constant name")
    if len(set(names)) != len(names):
        raise UsageError(f"--vars: repeated variable in {text!r}")
    return tuple(sp.Symbol(t, real=True) for t in names)


def parse_expression(text: str, symbols: tuple, what: str) -> sp.Expr:
    """Parse one expression in the given symbols; unknown names and syntax errors are UsageErrors."""
    local = {s.name: s for s in symbols}
    local.update(_FUNCTIONS)
    local.update(_CONSTANTS)
    try:
        expr = parse_expr(text, local_dict=local, global_dict=dict(_BASE), transformations=_TRANSFORMS)
    except Exception as exc:  # sympy raises many kinds here
        raise UsageError(f"{what}: cannot parse {text!r} ({type(exc).__name__})") from None
    if not isinstance(expr, sp.Expr):
        raise UsageError(f"{what}: {text!r} is not an expression")
    unknown = sorted(str(s) for s in expr.free_symbols if s not in symbols)
    if unknown:
        names = ", ".join(s.name for s in symbols)
        raise UsageError(f"{what}: unknown symbol {unknown[0]!r} (the variables are {names})")
    undefined = sorted(str(f.func) for f in expr.atoms(sp.Function) if isinstance(f.func, sp.core.function.UndefinedFunction))
    if undefined:
        raise UsageError(f"{what}: unknown function {undefined[0]!r}")
    return expr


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
        expr = parse_expression(value, (), f"--at {name}")
        if expr.has(sp.zoo, sp.oo, sp.nan):
            raise UsageError(f"--at {name}: {value!r} is not a finite number")
        point[by_name[name]] = expr
    if not point:
        raise UsageError("--at: no coordinates given")
    return point
