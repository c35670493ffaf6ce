"""Words the command line adds about the user's own system: engine messages made plain, warnings.

The engine's exceptions may carry internal representations (sympy's ``Rational function field in
x, y over QQ with lex order``, polynomial rings, Dummies); a user sees :func:`plain` of them, one
line.  :func:`one_input_warning` says when a system's rank condition cannot hold whatever it is.
"""

from __future__ import annotations

import re

__all__ = ["plain", "not_rational", "one_input_warning"]

#: Words that only an internal representation contains (a parenthesis holding one is dropped).
_INTERNAL = (
    "function field",
    "polynomial ring",
    "over QQ with",
    "over ZZ with",
    "lex order",
    "PolyElement",
    "FracElement",
    "DomainMatrix",
    "DMP",
    "Dummy",
    "expected an expression convertible",
    "<class ",
    "object at 0x",
    "QQ[",
    "QQ(",
    "ZZ[",
    "Traceback",
)


def _drop_internal_parentheses(text: str) -> str:
    """Remove each balanced ``( ... )`` whose own words (outside the parentheses it holds) mention an
    internal representation; a parenthesis around one keeps the rest of its words."""
    spans, stack = [], []
    for i, ch in enumerate(text):
        if ch == "(":
            stack.append(i)
        elif ch == ")" and stack:
            spans.append((stack.pop(), i))
    drop = [False] * len(text)
    for a, b in spans:
        children = [(c, d) for c, d in spans if a < c and d < b]
        own = "".join(ch for k, ch in enumerate(text[a + 1 : b], a + 1) if not any(c <= k <= d for c, d in children))
        if any(w in own for w in _INTERNAL):
            for k in range(a, b + 1):
                drop[k] = True
    return "".join(ch for ch, gone in zip(text, drop) if not gone)


def plain(message) -> str:
    """An engine message for the user: its first line, no internal representation, fields named as typed.

    Examples
    --------
    >>> plain("field Z1, component 3: sqrt(x**2 + 1) is not rational over QQ (expected an expression "
    ...       "convertible to a rational function in Rational function field in x, y over QQ with lex order, got "
    ...       "sqrt(x**2 + 1))")
    '--field 1, component 3: sqrt(x**2 + 1) is not rational over QQ'
    >>> plain("undecided: not rational (field Z2, component 1: exp(x) is not rational over QQ (expected ... "
    ...       "Rational function field in x over QQ with lex order, got exp(x)))")
    'undecided: not rational (--field 2, component 1: exp(x) is not rational over QQ)'
    """
    text = str(message).strip().splitlines()[0] if str(message).strip() else ""
    text = _drop_internal_parentheses(text)
    text = re.sub(r"\bfield Z(\d+)\b", r"--field \1", text)
    text = re.sub(r"_Dummy_\d+", "(internal)", text)
    text = re.sub(r"\s+([),;:])", r"\1", " ".join(text.split()))
    return text.rstrip(" ;,")


def not_rational(message, command: str) -> str:
    """The one line for fields outside the exact engine (``sqrt``, ``exp``, ... of the coordinates)."""
    reach = {
        "growth": "horizon --vars and nmpc --vars take them numerically",
        "chained": "horizon --vars and nmpc --vars take them numerically",
    }.get(command, "")
    return (
        f"unsupported fields: {plain(message)}: {command} computes exactly with fields rational in the "
        f"coordinates (sin, cos, tan, cot, sec, csc of an angle coordinate are rational in its half-angle "
        f"tangent)" + (f"; {reach}" if reach else "")
    )


def one_input_warning(m: int, n: int) -> str | None:
    """The warning for one field on ``n >= 2`` coordinates: its rank condition cannot hold.

    The brackets of one field with itself vanish, so ``g_k = span{Z1}`` for every ``k`` and has
    dimension at most 1 < n: no point is reachable off the field's own orbit, whatever the horizon.

    >>> one_input_warning(1, 3)
    'warning: one field on 3 coordinates: the rank condition cannot hold (its brackets with itself vanish, so every g_k
    = span{Z1} has dimension <= 1 < 3)'
    >>> one_input_warning(2, 3) is None
    True
    """
    if m != 1 or n < 2:
        return None
    return (
        f"warning: one field on {n} coordinates: the rank condition cannot hold (its brackets with itself "
        f"vanish, so every g_k = span{{Z1}} has dimension <= 1 < {n})"
    )
