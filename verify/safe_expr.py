"""A safe parser for expressions typed on the command line: a whitelist walk of Python's ``ast``.

User input is untrusted.  ``sympy.parse_expr`` (and ``sympify`` of a string) *evaluates Python*, so an
attribute walk such as ``sin.eval.__func__.__globals__[...]`` runs arbitrary code.  This module never
hands text to ``eval``, ``parse_expr`` or ``sympify``: it parses the text with ``ast.parse(mode="eval")``,
accepts only the nodes below, and builds the sympy expression itself.

Accepted
    numbers (``int`` and finite ``float`` literals; a float is read as the exact decimal it shows,
    ``0.1 -> 1/10``), the declared variables, the constants ``pi`` and ``E``, the operators
    ``+ - * / **`` and unary ``+ -``, and calls ``f(expr)`` of one argument to a function of
    :data:`FUNCTIONS`.  (The exact tools, ``growth`` and ``chained``, need fields rational in the
    coordinates and in the half-angle tangents of angles; ``sqrt``, ``exp``, ``log``, the hyperbolic and
    inverse functions of a coordinate are for the numerical ones, ``nmpc --vars`` and ``horizon --vars``.)
    An expression that sympy turns into an absolute value (``sqrt(x**2)`` is ``|x|`` for real ``x``) is
    refused: it is not differentiable where it vanishes.
Refused (a :class:`~verify.errors.UsageError`, one line)
    everything else: attributes, subscripts, lambdas, comprehensions, strings and f-strings, keyword
    or starred arguments, comparisons, boolean operators, conditional and walrus expressions, any name
    not declared (in particular any name starting with ``_``), and any non-ASCII character (so unicode
    look-alikes such as fullwidth ``ｓｉｎ``, which Python would silently read as ``sin``, are refused).
Size limits, checked *before* anything is built
    :data:`MAX_CHARS` characters, :data:`MAX_NODES` syntax nodes, nesting depth :data:`MAX_DEPTH`
    (brackets :data:`MAX_BRACKETS`),
    literals of at most :data:`MAX_LITERAL_DIGITS` digits and magnitude :data:`MAX_LITERAL`; a constant
    exponent must be a rational ``p/q`` with ``|p|, q <= MAX_EXPONENT`` (so ``9**9**9`` and
    ``x**1000000`` are refused, never computed); an estimate of the polynomial degree stays below
    :data:`MAX_DEGREE` and the size of exact constants below :data:`MAX_CONSTANT_BITS` bits.

Every command that reads expressions uses :func:`parse_expression` (and :func:`parse_vars` for the
names); a new command taking ``--field`` should call it too, never ``parse_expr``.

Examples
--------
>>> import sympy as sp
>>> x, theta = parse_vars("x,theta")
>>> parse_expression("cos(theta) + x**2/2", (x, theta))
x**2/2 + cos(theta)
>>> parse_expression("0.1*x", (x,))
x/10
>>> parse_expression("sin.__class__", (x,))
Traceback (most recent call last):
...
verify.errors.UsageError: expression: 'sin.__class__': attribute access (.__class__) is not allowed
"""

from __future__ import annotations

import ast
import math
from fractions import Fraction

import sympy as sp

from .errors import UsageError

__all__ = [
    "FUNCTIONS",
    "CONSTANTS",
    "parse_expression",
    "parse_vars",
    "parse_constant",
    "MAX_CHARS",
    "MAX_NODES",
    "MAX_DEPTH",
    "MAX_BRACKETS",
    "MAX_EXPONENT",
    "MAX_DEGREE",
    "MAX_LITERAL",
    "MAX_LITERAL_DIGITS",
    "MAX_CONSTANT_BITS",
    "MAX_VARIABLES",
]

#: The functions an expression may call (one argument each), mapped to sympy.
FUNCTIONS = {
    name: getattr(sp, name)
    for name in (
        "sin",
        "cos",
        "tan",
        "cot",
        "sec",
        "csc",
        "exp",
        "log",
        "sqrt",
        "sinh",
        "cosh",
        "tanh",
        "atan",
        "asin",
        "acos",
    )
}
#: The named constants an expression may use.
CONSTANTS = {"pi": sp.pi, "E": sp.E}

#: Longest expression text, in characters.
MAX_CHARS = 2000
#: Most syntax nodes in one expression.
MAX_NODES = 1000
#: Deepest nesting of syntax nodes (a sum of k terms nests k deep).
MAX_DEPTH = 200
#: Deepest nesting of brackets in the text.
MAX_BRACKETS = 40
#: Largest |p| and q of a constant exponent p/q.
MAX_EXPONENT = 64
#: Largest estimated polynomial degree of an expression (a product adds degrees, a power multiplies them).
MAX_DEGREE = 256
#: Largest magnitude of a number literal (and smallest nonzero one is 1/MAX_LITERAL).
MAX_LITERAL = 10.0**100
#: Most digits in a number literal.
MAX_LITERAL_DIGITS = 120
#: Largest size, in bits, of an exact rational constant built from powers of literals.
MAX_CONSTANT_BITS = 4096
#: Most variables a command may declare.
MAX_VARIABLES = 40

_BINOPS = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/", ast.Pow: "**"}
_UNARY = {ast.UAdd: "+", ast.USub: "-"}

#: Human names of refused node types, for the one-line message.
_REFUSED = {
    "Attribute": "attribute access",
    "Subscript": "subscripts",
    "Lambda": "lambda",
    "ListComp": "comprehensions",
    "SetComp": "comprehensions",
    "DictComp": "comprehensions",
    "GeneratorExp": "comprehensions",
    "JoinedStr": "f-strings",
    "FormattedValue": "f-strings",
    "Starred": "starred arguments",
    "Compare": "comparisons",
    "BoolOp": "boolean operators",
    "IfExp": "conditional expressions",
    "NamedExpr": "assignment expressions",
    "List": "lists",
    "Tuple": "tuples",
    "Set": "sets",
    "Dict": "dicts",
    "Await": "await",
    "Yield": "yield",
    "YieldFrom": "yield",
    "Slice": "slices",
}


def _fail(what: str, text: str, reason: str) -> UsageError:
    shown = text if len(text) <= 80 else text[:77] + "..."
    return UsageError(f"{what}: {shown!r}: {reason}")


def _check_text(text: str, what: str) -> None:
    if not isinstance(text, str):
        raise UsageError(f"{what}: expected text, got {type(text).__name__}")
    if not text.strip():
        raise UsageError(f"{what}: empty expression")
    for ch in text:
        if not ch.isascii():
            raise _fail(what, text, f"non-ASCII character {ch!r} (U+{ord(ch):04X}); use ASCII names and operators")
        if not ch.isprintable() and ch not in " \t":
            raise _fail(what, text, f"control character U+{ord(ch):04X}")
    if len(text) > MAX_CHARS:
        raise _fail(what, text, f"longer than {MAX_CHARS} characters")
    depth = deepest = 0
    for ch in text:
        if ch in "([{":
            depth += 1
            deepest = max(deepest, depth)
        elif ch in ")]}":
            depth -= 1
    if deepest > MAX_BRACKETS:
        raise _fail(what, text, f"brackets nested deeper than {MAX_BRACKETS}")


def _literal(value, what: str, text: str, source: str | None = None) -> sp.Rational:
    if type(value) is int:  # noqa: E721 - bool is an int subclass and is refused
        if len(str(abs(value))) > MAX_LITERAL_DIGITS:
            raise _fail(what, text, f"number literal longer than {MAX_LITERAL_DIGITS} digits")
        if abs(value) > MAX_LITERAL:
            raise _fail(what, text, f"number literal larger than {MAX_LITERAL:.0e}")
        return sp.Integer(value)
    if type(value) is float:  # noqa: E721
        if not math.isfinite(value):
            raise _fail(what, text, "number literal is not finite")
        underflow = value == 0 and any(c in "123456789" for c in (source or "").lower().split("e")[0])
        if underflow or value != 0 and not (1 / MAX_LITERAL <= abs(value) <= MAX_LITERAL):  # 1e-400 reads as 0
            raise _fail(what, text, f"number literal outside [{1 / MAX_LITERAL:.0e}, {MAX_LITERAL:.0e}]")
        return sp.Rational(repr(value))
    kind = {str: "strings", bytes: "bytes", complex: "complex numbers", bool: "booleans"}.get(type(value), repr(value))
    raise _fail(what, text, f"{kind} are not allowed")


def _bits(q: sp.Rational) -> int:
    return int(q.p).bit_length() + int(q.q).bit_length()


class _Builder:
    """Walks the tree once: refuses what is not whitelisted, tracks sizes, builds sympy objects."""

    def __init__(self, text: str, names: dict, what: str):
        self.text, self.names, self.what = text, names, what

    def fail(self, reason: str) -> UsageError:
        return _fail(self.what, self.text, reason)

    def build(self, node, depth: int = 0):
        """Return ``(expr, degree, has_variable)``."""
        if depth > MAX_DEPTH:
            raise self.fail(f"nested deeper than {MAX_DEPTH}")
        kind = type(node).__name__
        if isinstance(node, ast.Constant):
            return _literal(node.value, self.what, self.text, ast.get_source_segment(self.text.strip(), node)), 0, False
        if isinstance(node, ast.Name):
            name = node.id
            if name.startswith("_") or "__" in name:
                raise self.fail(f"name {name!r} is not allowed")
            if name in self.names:
                return self.names[name], 1, True
            if name in CONSTANTS:
                return CONSTANTS[name], 0, False
            if name in FUNCTIONS:
                raise self.fail(f"function {name!r} must be called, e.g. {name}(x)")
            allowed = ", ".join(n for n in self.names) or "none"
            raise self.fail(
                f"unknown symbol {name!r} (variables: {allowed}; functions: {', '.join(FUNCTIONS)}; constants: pi, E)"
            )
        if isinstance(node, ast.UnaryOp):
            if type(node.op) not in _UNARY:
                raise self.fail(f"operator {type(node.op).__name__} is not allowed (only unary + and -)")
            expr, deg, var = self.build(node.operand, depth + 1)
            return (-expr if isinstance(node.op, ast.USub) else expr), deg, var
        if isinstance(node, ast.BinOp):
            if type(node.op) not in _BINOPS:
                raise self.fail(f"operator {type(node.op).__name__} is not allowed (only + - * / **)")
            left, dl, vl = self.build(node.left, depth + 1)
            right, dr, vr = self.build(node.right, depth + 1)
            if isinstance(node.op, ast.Pow):
                out = self.power(left, dl, vl, right, dr, vr)
                self.check_smooth(out[0], node)
                return out
            if isinstance(node.op, (ast.Add, ast.Sub)):
                deg = max(dl, dr)
            else:
                deg = dl + dr
            self.check_degree(deg)
            if isinstance(node.op, ast.Div) and right == 0:
                raise self.fail("division by zero")
            for value in (left, right):
                self.check_constant(value)
            expr = {
                ast.Add: lambda: left + right,
                ast.Sub: lambda: left - right,
                ast.Mult: lambda: left * right,
                ast.Div: lambda: left / right,
            }[type(node.op)]()
            self.check_constant(expr)
            return expr, deg, vl or vr
        if isinstance(node, ast.Call):
            func = node.func
            if isinstance(func, ast.Attribute):
                raise self.fail(f"attribute access (.{func.attr}) is not allowed")
            if not isinstance(func, ast.Name):
                raise self.fail("only calls of the named functions are allowed, e.g. sin(x)")
            if func.id not in FUNCTIONS:
                if func.id.startswith("_") or "__" in func.id:
                    raise self.fail(f"name {func.id!r} is not allowed")
                raise self.fail(f"unknown function {func.id!r} (functions: {', '.join(FUNCTIONS)})")
            if node.keywords:
                raise self.fail("keyword arguments are not allowed")
            if len(node.args) != 1 or isinstance(node.args[0], ast.Starred):
                raise self.fail(f"{func.id} takes exactly one argument")
            arg, deg, var = self.build(node.args[0], depth + 1)
            expr = FUNCTIONS[func.id](arg)
            if expr.has(sp.zoo, sp.oo, -sp.oo, sp.nan):
                raise self.fail(f"{func.id} is not finite there")
            self.check_constant(expr)
            self.check_smooth(expr, node)
            return expr, max(deg, 1 if var else 0), var
        if isinstance(node, ast.Attribute):
            raise self.fail(f"attribute access (.{node.attr}) is not allowed")
        raise self.fail(f"{_REFUSED.get(kind, 'syntax ' + kind)} {'is' if kind not in _REFUSED else 'are'} not allowed")

    def power(self, base, db, vb, exponent, de, ve):
        if ve:  # a variable exponent, e.g. 2**x: as large as a function of its arguments
            deg = max(db, de, 1)
            self.check_degree(deg)
            return sp.Pow(base, exponent), deg, True
        # a constant exponent: refused unless a small rational (or a small real such as pi)
        if isinstance(exponent, sp.Rational):
            p, q = int(exponent.p), int(exponent.q)
            if abs(p) > MAX_EXPONENT or q > MAX_EXPONENT:
                shown = exponent if _bits(exponent) < 64 else "(huge)"
                limit = (
                    f"outside [-{MAX_EXPONENT}, {MAX_EXPONENT}]"
                    if abs(p) > MAX_EXPONENT
                    else f"a fraction with a denominator above {MAX_EXPONENT}"
                )
                raise self.fail(f"exponent {shown} is {limit}")
            scale = Fraction(abs(p), q)
        else:
            try:
                value = float(exponent.evalf(15))
            except (TypeError, ValueError):
                raise self.fail("exponent is not a real number") from None
            if not math.isfinite(value) or abs(value) > MAX_EXPONENT:
                raise self.fail(f"exponent is outside [-{MAX_EXPONENT}, {MAX_EXPONENT}]")
            scale = Fraction(math.ceil(abs(value)))
        deg = math.ceil(db * scale) if db else 0
        self.check_degree(deg)
        if isinstance(base, sp.Rational):
            if base == 0 and exponent.is_negative:
                raise self.fail("division by zero (0 to a negative power)")
            if _bits(base) * scale > MAX_CONSTANT_BITS:
                raise self.fail(f"constant larger than {MAX_CONSTANT_BITS} bits")
        expr = sp.Pow(base, exponent)
        self.check_constant(expr)
        return expr, deg, vb

    def check_smooth(self, expr, node) -> None:
        # the variables are real, so sympy writes sqrt(x**2) as Abs(x): a name never typed, and a
        # function not differentiable where it vanishes (no Lie bracket there)
        if expr.has(sp.Abs):
            shown = ast.get_source_segment(self.text.strip(), node) or "it"
            raise self.fail(
                f"{shown} is an absolute value for real variables (e.g. sqrt(x**2) = |x|), which "
                f"is not differentiable where it vanishes: write the field without it"
            )

    def check_degree(self, deg) -> None:
        if deg > MAX_DEGREE:
            raise self.fail(f"degree above {MAX_DEGREE} (estimated {deg})")

    def check_constant(self, expr) -> None:
        if isinstance(expr, sp.Rational) and _bits(expr) > MAX_CONSTANT_BITS:
            raise self.fail(f"constant larger than {MAX_CONSTANT_BITS} bits")
        if expr.has(sp.zoo, sp.oo, -sp.oo, sp.nan):
            raise self.fail("not finite")
        if expr.has(sp.I):
            raise self.fail("complex values are not allowed")


def parse_expression(text: str, variables: tuple = (), what: str = "expression") -> sp.Expr:
    """Parse ``text`` into a sympy expression in ``variables``, safely (see the module docstring).

    Parameters
    ----------
    text : str
        The expression, e.g. ``"cos(theta) + x**2"``.
    variables : tuple of sympy.Symbol
        The names the expression may use (from :func:`parse_vars`); others are refused.
    what : str
        How the message names the input, e.g. ``"--field 1, component 2"``.

    Returns
    -------
    sympy.Expr
        Built node by node from the whitelisted syntax (no ``eval``, no ``sympify`` of text).

    Raises
    ------
    verify.errors.UsageError
        One line naming the input and the reason: refused syntax or name, a size limit, not finite.

    Examples
    --------
    >>> x, y = parse_vars("x,y")
    >>> parse_expression("x*y**2 - sqrt(2)", (x, y))
    x*y**2 - sqrt(2)
    >>> parse_expression("9**9**9*x", (x, y))
    Traceback (most recent call last):
    ...
    verify.errors.UsageError: expression: '9**9**9*x': exponent 387420489 is outside [-64, 64]
    """
    _check_text(text, what)
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        raise _fail(
            what, text, f"cannot parse (syntax error{f' at column {exc.offset}' if exc.offset else ''})"
        ) from None
    except (ValueError, RecursionError, MemoryError, OverflowError):
        raise _fail(what, text, "cannot parse") from None
    nodes = sum(1 for _ in ast.walk(tree))
    if nodes > MAX_NODES:
        raise _fail(what, text, f"more than {MAX_NODES} syntax nodes")
    names = {}
    for s in variables:
        names[s.name] = s
    try:
        expr, _, _ = _Builder(text, names, what).build(tree.body)
    except UsageError:
        raise
    except (
        RecursionError,
        MemoryError,
        OverflowError,
        ValueError,
        TypeError,
        ZeroDivisionError,
        ArithmeticError,
    ) as exc:
        raise _fail(what, text, f"cannot build ({type(exc).__name__})") from None
    if not isinstance(expr, sp.Expr):
        raise _fail(what, text, "not an expression")
    return expr


def parse_constant(text: str, what: str) -> sp.Expr:
    """A constant expression (no variables), finite and real, e.g. ``"pi/2"``.

    >>> parse_constant("pi/2", "--at theta")
    pi/2
    """
    expr = parse_expression(text, (), what)
    try:
        value = complex(expr.evalf(30))
    except (TypeError, ValueError):
        raise _fail(what, text, "not a number") from None
    if value.imag != 0 or not math.isfinite(value.real):
        raise _fail(what, text, "not a finite real number")
    return expr


def parse_vars(text: str, what: str = "--vars") -> tuple:
    """``"x,y,theta"`` -> ``(x, y, theta)`` (real symbols): ASCII identifiers, not reserved, not repeated.

    >>> parse_vars("x,y,theta")
    (x, y, theta)
    """
    if not isinstance(text, str) or not text.strip():
        raise UsageError(f"{what}: no variable names given")
    if not text.isascii():
        bad = next(ch for ch in text if not ch.isascii())
        raise UsageError(f"{what}: non-ASCII character {bad!r} (U+{ord(bad):04X}); use ASCII names")
    if len(text) > MAX_CHARS:
        raise UsageError(f"{what}: longer than {MAX_CHARS} characters")
    names = [t.strip() for t in text.split(",")]
    if any(not t for t in names):
        raise UsageError(f"{what}: empty variable name in {text!r}")
    if len(names) > MAX_VARIABLES:
        raise UsageError(f"{what}: {len(names)} variables, more than the limit of {MAX_VARIABLES}")
    import keyword

    for name in names:
        if not name.isidentifier() or keyword.iskeyword(name):
            raise UsageError(f"{what}: {name!r} is not a valid variable name")
        if name.startswith("_"):
            raise UsageError(f"{what}: {name!r}: names starting with '_' are not allowed")
        if name in FUNCTIONS or name in CONSTANTS:
            raise UsageError(f"{what}: {name!r} is a reserved function or constant name")
        if len(name) > 32:
            raise UsageError(f"{what}: {name!r} is longer than 32 characters")
    if len(set(names)) != len(names):
        raise UsageError(f"{what}: repeated variable in {text!r}")
    return tuple(sp.Symbol(t, real=True) for t in names)
