"""reStructuredText and LaTeX helpers for the generated pages (formatting only, no mathematics).

Long formulas are broken so that they read in a browser: a sum is set one group of terms per
line in an ``aligned`` environment, a matrix is shown entry by entry.
"""
from __future__ import annotations

import json
import re
from typing import Iterable, Sequence

__all__ = [
    "escape",
    "statement_text",
    "literal",
    "text_with_math",
    "heading",
    "label",
    "list_table",
    "code_block",
    "indent",
    "verdict",
    "folded",
    "math_block",
    "latex_terms",
    "aligned_sum",
    "aligned_product",
    "sum_lines",
    "product_lines",
    "equations",
    "matrix_entries",
    "json_block",
]

_RST_SPECIAL = re.compile(r"([\\`*_|\[\]])")


_LIST_START = re.compile(r"^(\(?[0-9a-zA-Z#]{1,3}[.)]\s|[-+*•]\s|:[^:`\s][^:`]*:\s)")


def _protect_start(text: str) -> str:
    """A line that would start a list or a field (``(8) maps``, ``- x``) is escaped at its start."""
    return "\\" + text if _LIST_START.match(text) else text


def escape(text: str) -> str:
    """Escape reStructuredText inline markup in plain text (one line).

    >>> escape("(8) maps *x* to |y|")
    '\\\\(8) maps \\\\*x\\\\* to \\\\|y\\\\|'
    """
    text = " ".join(str(text).split())
    return _protect_start(_RST_SPECIAL.sub(r"\\\1", text))


def text_with_math(text: str) -> str:
    """Plain text in which ``$...$`` spans are LaTeX: turn them into ``:math:`` roles.

    >>> text_with_math("so $s_n = 0$ for *all* x")
    'so :math:`s_n = 0` for \\\\*all\\\\* x'
    """
    text = " ".join(str(text).split())
    parts = re.split(r"(?<!\\)\$(.+?)(?<!\\)\$", text)
    out = []
    for k, part in enumerate(parts):
        if k % 2:
            out.append(":math:`" + part.replace("`", r"\`") + "`")
        else:
            out.append(_RST_SPECIAL.sub(r"\\\1", part))
    # a role must be separated from the surrounding words by a space or punctuation
    joined = ""
    for piece in out:
        if joined and piece.startswith(":math:") and joined[-1].isalnum():
            joined += "\\ "
        elif joined.endswith("`") and piece and piece[0].isalnum():
            piece = "\\ " + piece
        joined += piece
    return _protect_start(joined)


_FORMULA_TOKENS = re.compile(r"_\{|\^|sum_|prod_|!=|<=|>=|->|\w\(\w|\w_\w")


def statement_text(text: str) -> str:
    """A claim's words: ``$...$`` becomes math; formula-like ASCII (``b_{i,j} = sum_{r=0}^{i} ...``)
    is set in a literal font, so that its indices read as written; plain prose stays prose.

    >>> statement_text("x(j) = (v_j, w_j, v_j w_j/2)")
    '``x(j) = (v_j, w_j, v_j w_j/2)``'
    >>> statement_text("With Nc < 5, the final position is not reached.")
    'With Nc < 5, the final position is not reached.'
    """
    text = " ".join(str(text).split())
    if "$" in text or len(_FORMULA_TOKENS.findall(text)) < 2:
        return text_with_math(text)
    return literal(text)


def literal(text: str) -> str:
    """Inline literal ````text```` (no escaping inside; a backtick-safe fallback otherwise)."""
    text = " ".join(str(text).split())
    if "``" in text or text.endswith("`") or text.startswith("`"):
        return escape(text)
    return f"``{text}``"


def heading(title: str, char: str = "-") -> str:
    """A section title underlined with ``char``."""
    title = " ".join(str(title).split())
    return f"{title}\n{char * max(len(title), 3)}\n"


def label(name: str) -> str:
    """An explicit target ``.. _name:`` (lower case, dots and spaces as dashes)."""
    return f".. _{slug(name)}:\n"


def slug(name: str) -> str:
    """``"A.22-sum"`` -> ``"a-22-sum"``."""
    return re.sub(r"[^a-z0-9]+", "-", str(name).lower()).strip("-")


def indent(text: str, spaces: int = 3) -> str:
    """Indent every non-empty line of ``text``."""
    pad = " " * spaces
    return "\n".join(pad + line if line.strip() else "" for line in str(text).splitlines())


def list_table(headers: Sequence[str], rows: Iterable[Sequence[str]], widths: Sequence[int] | None = None,
               title: str = "", classes: str = "") -> str:
    """A ``list-table``; each cell is reStructuredText (may span several lines)."""
    lines = [f".. list-table:: {title}".rstrip(), "   :header-rows: 1"]
    if widths:
        lines.append("   :widths: " + " ".join(str(w) for w in widths))
    if classes:
        lines.append(f"   :class: {classes}")
    lines.append("")
    for row in [list(headers)] + [list(r) for r in rows]:
        for k, cell in enumerate(row):
            cell = str(cell) if str(cell).strip() else "\\ "
            first, *rest = cell.splitlines() or [""]
            bullet = "   * - " if k == 0 else "     - "
            lines.append(bullet + first)
            lines.extend(("       " + line) if line.strip() else "" for line in rest)
    return "\n".join(lines) + "\n"


def code_block(text: str, language: str = "text") -> str:
    """A ``code-block`` directive around ``text``."""
    body = indent(str(text).rstrip("\n"), 3) or "   (no output)"
    return f".. code-block:: {language}\n\n{body}\n"


def pretty_json(value, width: int = 88, level: int = 0) -> str:
    """JSON with every list or object that fits in ``width`` characters kept on one line.

    >>> print(pretty_json({"v": ["1/2", "3"], "rows": [[1, 2], [3, 4]]}, width=20))
    {
      "v": ["1/2", "3"],
      "rows": [[1, 2], [3, 4]]
    }
    """
    flat = json.dumps(value, default=str)
    pad = "  " * level
    if len(flat) + len(pad) <= width or not isinstance(value, (list, dict)) or not value:
        return flat
    inner = "  " * (level + 1)
    if isinstance(value, dict):
        items = [f"{inner}{json.dumps(str(k))}: {pretty_json(v, width, level + 1).lstrip()}" for k, v in value.items()]
        return "{\n" + ",\n".join(items) + "\n" + pad + "}"
    items = [inner + pretty_json(v, width, level + 1).lstrip() for v in value]
    return "[\n" + ",\n".join(items) + "\n" + pad + "]"


def json_block(value, max_lines: int = 40) -> str:
    """JSON of ``value`` in a code block, cut after ``max_lines`` lines (and says so)."""
    text = pretty_json(value)
    lines = text.splitlines()
    if len(lines) > max_lines:
        cut = len(lines) - max_lines
        lines = lines[:max_lines] + [f"... ({cut} more lines in the JSON download)"]
    return code_block("\n".join(lines), "text")


def verdict(status: str, strength: str | None = None) -> str:
    """A coloured verdict badge, with the strength of the verdict beside it when given.

    The roles are declared in ``rst_prolog``.

    >>> verdict("holds", "exact")
    ':v-holds:`holds` :s-exact:`exact`'
    """
    badge = f":v-{status}:`{status}`"
    return f"{badge} :s-{strength}:`{strength}`" if strength else badge


def folded(summary: str, body: str) -> str:
    """``body`` (reStructuredText) inside a collapsible HTML ``<details>`` block titled ``summary``."""
    title = summary.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
    return (f".. raw:: html\n\n   <details class=\"folded\"><summary>{title}</summary>\n\n"
            f"{body.rstrip()}\n\n.. raw:: html\n\n   </details>\n")


def math_block(latex: str, name: str = "") -> str:
    """A displayed formula (``.. math::``), optionally labelled."""
    lines = [".. math::"]
    if name:
        lines.append(f"   :label: {slug(name)}")
    lines.append("")
    lines.extend("   " + line for line in latex.strip().splitlines())
    return "\n".join(lines) + "\n"


def visual_len(latex: str) -> int:
    r"""Rough width of rendered LaTeX in characters (``\left(v_{1} + v_{2}\right)`` counts 8).

    >>> visual_len(r"\left(v_{1} + v_{2}\right)")
    8
    """
    text = re.sub(r"\\(left|right|big|Big|quad|,|;)", "", latex)
    text = re.sub(r"\\frac", "", text)
    text = re.sub(r"\\[a-zA-Z]+", "x", text)
    text = re.sub(r"[{}_^ ]", "", text)
    return len(text) + latex.count(" + ") + latex.count(" - ")


def latex_terms(expr) -> list[str]:
    """The terms of a sympy sum as LaTeX strings, each with its sign (``"+ ..."`` / ``"- ..."``)."""
    import sympy

    expr = sympy.sympify(expr)
    terms = expr.as_ordered_terms() if isinstance(expr, sympy.Add) else [expr]
    out = []
    for term in terms:
        text = sympy.latex(term)
        if text.startswith("-"):
            out.append("- " + text[1:].lstrip())
        else:
            out.append("+ " + text)
    return out


def sum_lines(expr, width: int = 48) -> list[str]:
    """The terms of a sum in LaTeX, grouped into lines of about ``width`` rendered characters.

    Continuation lines start with their sign (``+ ...`` / ``- ...``).
    """
    terms = latex_terms(to_expr(expr))
    lines: list[str] = []
    current = ""
    for term in terms:
        if current and visual_len(current) + visual_len(term) + 1 > width:
            lines.append(current)
            current = term
        else:
            current = f"{current} {term}".strip()
    if current:
        lines.append(current)
    if lines and lines[0].startswith("+ "):
        lines[0] = lines[0][2:]
    return lines or ["0"]


def equations(rows: Sequence[tuple[str, Sequence[str]]], gap: str = "6pt") -> str:
    r"""Several equations ``lhs = rhs`` aligned on ``=``; a right side of several lines is set in
    a top-aligned inner ``aligned`` so that its continuation lines start under its first term.

    >>> print(equations([("a", ["1"]), ("b", ["x + y", "+ z"])]))
    \begin{aligned}
    a &= 1 \\[6pt]
    b &= \begin{aligned}[t] & x + y \\ & + z \end{aligned}
    \end{aligned}
    """
    body = []
    for lhs, lines in rows:
        if len(lines) == 1:
            body.append(f"{lhs} &= {lines[0]}")
        else:
            inner = r" \\ ".join(f"& {line}" for line in lines)
            body.append(f"{lhs} &= \\begin{{aligned}}[t] {inner} \\end{{aligned}}")
    return "\\begin{aligned}\n" + f" \\\\[{gap}]\n".join(body) + "\n\\end{aligned}"


def aligned_sum(lhs: str, expr, width: int = 48) -> str:
    r"""``lhs = expr``, several terms per line up to ``width`` rendered characters.

    >>> import sympy
    >>> a, b = sympy.symbols("a b")
    >>> print(aligned_sum("s", a + b))
    \begin{aligned}
    s &= a + b
    \end{aligned}
    >>> print(aligned_sum("s", sum(sympy.symbols("x0:8")), width=12))
    \begin{aligned}
    s &= \begin{aligned}[t] & x_{0} + x_{1} + x_{2} \\ & + x_{3} + x_{4} + x_{5} \\ & + x_{6} + x_{7} \end{aligned}
    \end{aligned}
    """
    return equations([(lhs, sum_lines(expr, width))])


def to_expr(value):
    """A sympy expression from an engine object (ring element, Fraction, number, expression)."""
    import sympy

    if hasattr(value, "as_expr"):
        return value.as_expr()
    if hasattr(value, "numerator") and hasattr(value, "denominator"):
        return sympy.Rational(value.numerator, value.denominator)
    return sympy.sympify(value)


def as_rows(matrix) -> list[list]:
    """Rows of a sympy Matrix, a DomainMatrix or a list of rows."""
    if hasattr(matrix, "to_Matrix"):
        matrix = matrix.to_Matrix()
    if hasattr(matrix, "shape") and hasattr(matrix, "tolist"):
        return matrix.tolist()
    return [list(row) for row in matrix]


def matrix_entries(name: str, matrix, row_offset: int = 1, col_offset: int = 1, width: int = 48) -> str:
    r"""A matrix shown entry by entry: one line-broken equation per entry, aligned on ``=``.

    ``matrix`` is a sympy Matrix, a DomainMatrix or a list of rows of engine objects.  Entries
    are labelled ``name_{i,j}`` with the paper's 1-based indices (``row_offset``, ``col_offset``
    shift them).
    """
    rows = []
    for i, row in enumerate(as_rows(matrix)):
        for j, value in enumerate(row):
            rows.append((f"{name}_{{{i + row_offset},{j + col_offset}}}", sum_lines(value, width)))
    return math_block(equations(rows)) if rows else ""


def product_lines(expr, width: int = 48) -> list[str]:
    r"""A (possibly unevaluated) sympy product in LaTeX, bracketed factors grouped into lines.

    The rational coefficient comes first, then the factors from the shortest.

    >>> import sympy
    >>> a, b = sympy.symbols("a b")
    >>> product_lines(sympy.Mul(sympy.Rational(-1, 2), a + b, a, evaluate=False))
    ['- \\frac{1}{2} a \\left(a + b\\right)']
    """
    import sympy

    expr = to_expr(expr)
    coeff = sympy.Integer(1)
    factors = []
    for arg in sympy.Mul.make_args(expr):
        if arg.is_number:
            coeff *= arg
        else:
            factors.append(arg)
    if not factors:
        return [sympy.latex(coeff)]
    factors.sort(key=lambda f: (isinstance(f, sympy.Add), len(str(f)), str(f)))
    pieces = [rf"\left({sympy.latex(f)}\right)" if isinstance(f, sympy.Add) else sympy.latex(f) for f in factors]
    lead = "" if coeff == 1 else "- " if coeff == -1 else ("- " if coeff < 0 else "") + sympy.latex(abs(coeff)) + " "
    lines, current = [], lead
    for piece in pieces:
        if visual_len(current) + visual_len(piece) > width and current.strip() not in ("", "-"):
            lines.append(current.rstrip())
            current = r"\cdot "
        current += piece + " "
    lines.append(current.rstrip())
    return lines


def aligned_product(lhs: str, expr, width: int = 48) -> str:
    """``lhs = product``, factors grouped into lines."""
    return equations([(lhs, product_lines(expr, width))])
