"""reStructuredText and LaTeX helpers for the generated pages (formatting only, no mathematics).

Long formulas are broken so that they read in a browser: a sum is set one group of terms per
line in an ``aligned`` environment, a matrix is shown entry by entry.
"""

from __future__ import annotations

import json
import math
import re
import textwrap
from collections.abc import Iterable, Sequence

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
    "wrap_lines",
    "public_title",
    "key_label",
    "number_text",
    "value_rst",
    "evidence_table",
    "raw_json",
    "is_scalar",
    "records_table",
    "parts_table",
    "vector_math",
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


def list_table(
    headers: Sequence[str],
    rows: Iterable[Sequence[str]],
    widths: Sequence[int] | None = None,
    title: str = "",
    classes: str = "",
) -> str:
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


#: Widest line of a code block of commands or output (longer lines are wrapped, never cut).
CODE_COLUMNS = 100


def wrap_lines(text: str, width: int = CODE_COLUMNS) -> str:
    """Lines longer than ``width`` broken at spaces (or anywhere, when a word is longer): a command
    (``$ ...``) continues with `` \\`` as a shell would read it, output continues indented.

    >>> print(wrap_lines("$ python -m verify growth --vars x,y --field 1,0", width=30))
    $ python -m verify growth \\
        --vars x,y --field 1,0
    >>> print(wrap_lines("a" * 12, width=5))
    aaaaa
      aaa
      aaa
      a
    """
    out = []
    for line in str(text).splitlines():
        if len(line) <= width:
            out.append(line)
            continue
        command = line.startswith("$ ")
        lead = len(line) - len(line.lstrip(" "))
        pad = " " * (lead + (4 if command else 2))
        pieces = textwrap.wrap(
            line,
            width=width - (2 if command else 0),
            subsequent_indent=pad,
            break_long_words=True,
            break_on_hyphens=False,
            drop_whitespace=True,
            initial_indent=" " * lead,
        )
        out.extend(p + " \\" for p in pieces[:-1]) if command else out.extend(pieces[:-1])
        out.append(pieces[-1])
    return "\n".join(out)


def code_block(text: str, language: str = "text") -> str:
    """A ``code-block`` directive around ``text``; commands and output (languages ``text``,
    ``none``, ``bash``, ``console``) wrapped to :data:`CODE_COLUMNS` columns."""
    text = str(text).rstrip("\n")
    if language in ("text", "none", "bash", "console"):
        text = wrap_lines(text)
    body = indent(text, 3) or "   (no output)"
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
    return (
        f'.. raw:: html\n\n   <details class="folded"><summary>{title}</summary>\n\n'
        f"{body.rstrip()}\n\n.. raw:: html\n\n   </details>\n"
    )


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


# --- evidence and measurements as tables ------------------------------------------------------
_REF = r"issues? \d+(?:,? points? [\d.,\s-]+)?"
_INTERNAL = re.compile(rf"\s*\((?:see )?{_REF}(?:;\s*{_REF})*\)" r"|\bissues? \d+(?:,? points? [\d.-]+)?:\s*")


def public_title(text: str) -> str:
    """A title without the project's internal references (``(issue 10, point 6)``, ``issue 10:``).

    >>> public_title("How many starts are needed (issue 10, point 6)")
    'How many starts are needed'
    >>> public_title("CPU time of the first step (issue 10: at most a second).")
    'CPU time of the first step (at most a second).'
    >>> public_title("Speed on a user's model (issue 11, point 5; issue 22, point 4): one step")
    "Speed on a user's model: one step"
    """
    return " ".join(_INTERNAL.sub(lambda m: "" if m.group(0).lstrip().startswith("(") else "", str(text)).split())


#: Keys of an engine record that are bookkeeping, not evidence (never shown in a table).
HIDDEN_KEYS = frozenset({"n_asked", "summary", "traceback"})
_UNITS = (("_per_s", "per s"), ("_seconds", "s"), ("_ms", "ms"), ("_us", "µs"), ("_s", "s"))
_SPECIAL_KEYS = {"nc": "Nc", "np": "Np", "n": "n", "q": "q", "sim": "simulation", "dps": "digits"}


def key_label(key) -> str:
    """A record key as a reader's words: ``"warm_ms"`` -> ``"warm (ms)"``, ``"nc"`` -> ``"Nc"``.

    >>> key_label("before_ms"), key_label("loops_per_s"), key_label("nc"), key_label("max_abs_theta")
    ('before (ms)', 'loops (per s)', 'Nc', 'max abs theta')
    """
    key = str(key)
    if key.lower() in _SPECIAL_KEYS:
        return _SPECIAL_KEYS[key.lower()]
    for suffix, unit in _UNITS:
        if key.endswith(suffix) and len(key) > len(suffix):
            return f"{key[: -len(suffix)].replace('_', ' ')} ({unit})"
    return key.replace("_", " ")


_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")
_RATIONAL = re.compile(r"^-?\d+(?:/\d+)?$")


def number_text(value, digits: int = 4) -> str:
    """A measured number for a reader: 4 significant digits, powers of ten as ``×10⁻⁴``; integers
    and exact rationals (``"-41/5"``) as they are.

    >>> number_text(0.00031622776601683794), number_text(2441406.0), number_text(12), number_text(0.5)
    ('3.162×10⁻⁴', '2.441×10⁶', '12', '0.5')
    """
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, str):
        return value
    value = float(value)
    if math.isnan(value):
        return "NaN"
    if math.isinf(value):
        return "∞" if value > 0 else "−∞"
    if value == int(value) and abs(value) < 10**digits:
        return str(int(value))
    text = f"{value:.{digits - 1}e}" if value and not 1e-3 <= abs(value) < 10 ** (digits + 2) else f"{value:.{digits}g}"
    if "e" in text:
        mantissa, exp = text.split("e")
        mantissa = mantissa.rstrip("0").rstrip(".") if "." in mantissa else mantissa
        return f"{mantissa}×10{str(int(exp)).translate(_SUPERSCRIPT)}"
    return text


def is_scalar(value) -> bool:
    """A value shown as it is in one cell: ``None``, a bool, a number, a short one-line string."""
    return (
        value is None
        or isinstance(value, (bool, int, float))
        or (isinstance(value, str) and len(value) <= 40 and "\n" not in value)
    )


def _numeric(value) -> bool:
    return (isinstance(value, (int, float)) and not isinstance(value, bool)) or (
        isinstance(value, str) and bool(_RATIONAL.match(value))
    )


def _latex_number(value) -> str:
    if isinstance(value, str) and "/" in value:
        num, den = value.split("/")
        sign = "-" if num.startswith("-") else ""
        return rf"{sign}\tfrac{{{num.lstrip('-')}}}{{{den}}}"
    text = number_text(value)
    if "×10" in text:
        mantissa, exp = text.split("×10")
        exp = exp.translate(str.maketrans("⁻⁰¹²³⁴⁵⁶⁷⁸⁹", "-0123456789"))
        return rf"{mantissa} \times 10^{{{exp}}}"
    return text.replace("−", "-").replace("∞", r"\infty")


def vector_math(values: Sequence, head: int = 8) -> str:
    """A tuple of numbers typeset, long ones shortened with an ellipsis (the JSON has them all).

    >>> vector_math(["1", "-5/6", 0.25])
    ':math:`(1, -\\\\tfrac{5}{6}, 0.25)`'
    """
    items = [_latex_number(v) for v in values]
    if len(items) > head + 2:
        items = items[:head] + [r"\dots"] + items[-1:]
    return ":math:`(" + ", ".join(items) + ")`"


def _scalar_rst(value, key: str = "") -> str:
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if key in ("verdict", "status") and value in ("holds", "corrected", "fails", "unresolved"):
        return verdict(value)
    if key == "strength" and value in ("proof", "exact", "probabilistic", "validated", "numerical"):
        return f":s-{value}:`{value}`"
    if isinstance(value, str) and "/" in value and _RATIONAL.match(value):
        return ":math:`" + _latex_number(value) + "`"
    if isinstance(value, (int, float)):
        return escape(number_text(value))
    text = str(value)
    if "$" in text:
        return text_with_math(text)
    return escape(text)


def _is_records(value) -> bool:
    return (
        isinstance(value, list)
        and value
        and all(isinstance(r, dict) for r in value)
        and all(
            all(is_scalar(v) or (isinstance(v, list) and all(is_scalar(x) for x in v)) for v in r.values())
            for r in value
        )
    )


#: Columns of a table in a claim's evidence at most (a wider one is turned on its side).
MAX_EVIDENCE_COLUMNS = 7


def records_table(rows: Sequence[dict], max_rows: int = 40, hidden=HIDDEN_KEYS, classes: str = "numbers") -> str:
    """A list of flat records as one table, a column per key (the union, in order of appearance);
    records with more keys than :data:`MAX_EVIDENCE_COLUMNS` and few enough rows are turned on their
    side (a row per key), else listed one record per item."""
    columns = [k for k in dict.fromkeys(k for r in rows for k in r) if k not in hidden]
    if len(columns) > MAX_EVIDENCE_COLUMNS:
        name = columns[0] if columns[0] == "" else None  # a dict of dicts: its keys name the rows
        heads = [str(r.get(name, k + 1)) if name is not None else str(k + 1) for k, r in enumerate(rows)]
        keys = [c for c in columns if c != name]
        if len(rows) + 1 <= MAX_EVIDENCE_COLUMNS:
            body = [[escape(key_label(c))] + [value_rst(r.get(c), key=c, depth=2) for r in rows] for c in keys]
            # turned on its side, a cell holds a record's long value: it wraps, so the table fits its column
            return list_table([""] + [escape(key_label(h)) for h in heads], body, classes=classes + " wrap")
        items = [
            "* " + ", ".join(f"{escape(key_label(c))} = {value_rst(r.get(c), key=c, depth=2)}" for c in columns)
            for r in rows[:max_rows]
        ]
        return "\n".join(items) + ("\n* …" if len(rows) > max_rows else "") + "\n"
    body = [[value_rst(r.get(c), key=c, depth=2) for c in columns] for r in rows[:max_rows]]
    table = list_table([escape(key_label(c)) for c in columns], body, classes=classes)
    if len(rows) > max_rows:
        table += f"\n({len(rows) - max_rows} more rows in the JSON.)\n"
    return table


def value_rst(value, key: str = "", depth: int = 0) -> str:
    """Any JSON value of a record as reStructuredText a reader can use: numbers formatted, exact
    rationals and vectors typeset, lists of flat records as tables, objects as two-column tables;
    what is too deep to show well is said to be in the raw JSON.

    >>> value_rst(["1", "-5/6"])
    ':math:`(1, -\\\\tfrac{5}{6})`'
    >>> value_rst([True, True, False])
    '2 of 3 yes'
    >>> value_rst({"x1": "1/2", "rank": 3})
    ':math:`x_{1} = \\\\tfrac{1}{2}`, rank = 3'
    """
    if is_scalar(value) or (isinstance(value, str) and "\n" not in value):
        if isinstance(value, str) and len(value) > 40:
            return text_with_math(value) if "$" in value else escape(value)
        return _scalar_rst(value, key)
    if isinstance(value, str):
        return code_block(value)
    if isinstance(value, list):
        if not value:
            return "none"
        if all(isinstance(v, bool) for v in value):
            return f"{sum(value)} of {len(value)} yes"
        if all(_numeric(v) for v in value):
            if len(value) > 2 and all(v == value[0] for v in value):
                return f":math:`{_latex_number(value[0])}` (all {len(value)})"
            return vector_math(value)
        if (
            all(isinstance(v, list) and v and all(_numeric(x) for x in v) for v in value)
            and len(value) <= 8
            and max(len(v) for v in value) <= 8
        ):
            rows = [" & ".join(_latex_number(x) for x in v) for v in value]
            return r":math:`\begin{pmatrix}" + r" \\ ".join(rows) + r"\end{pmatrix}`"
        symbolic = [_symbol_tex(v) for v in value] if all(isinstance(v, str) for v in value) else []
        if symbolic and all(symbolic) and len(value) <= 12:
            return ":math:`(" + ", ".join(symbolic) + ")`"  # a vector of expressions: (1, 0, x_2)
        if all(is_scalar(v) for v in value):
            shown = ", ".join(_scalar_rst(v) for v in value[:12])
            return shown + (f", … ({len(value)} in all)" if len(value) > 12 else "")
        if _is_records(value) and depth < 2:
            return records_table(value, max_rows=12)
        if depth >= 2:
            return f"({len(value)} entries: in the raw JSON)"
        items = [value_rst(v, depth=depth + 1) for v in value[:8]]
        text = "\n".join("* " + indent(item, 2).lstrip() for item in items)
        return text + (f"\n* … ({len(value) - 8} more in the raw JSON)" if len(value) > 8 else "")
    if isinstance(value, dict):
        shown = {k: v for k, v in value.items() if k not in HIDDEN_KEYS}
        if (
            all(is_scalar(v) for v in shown.values())
            and len(shown) <= 8
            and all(len(str(v)) <= 24 for v in shown.values())
        ):
            return ", ".join(_pair(k, v) for k, v in shown.items()) or "—"
        if (
            shown
            and depth < 2
            and all(isinstance(v, dict) and all(is_scalar(x) for x in v.values()) for v in shown.values())
        ):
            return records_table([{"": k, **v} for k, v in shown.items()], max_rows=40)
        if depth >= 2:
            return f"({len(shown)} fields: in the raw JSON)"
        rows = [(escape(key_label(k)), value_rst(v, key=k, depth=depth + 1)) for k, v in shown.items()]
        return list_table(("", ""), rows, widths=(30, 70), classes="fields") if rows else "—"
    return escape(str(value))


_SYMBOL = re.compile(r"^([A-Za-z]+)_?(\d+)$")


def _symbol_tex(text: str) -> str | None:
    """A number or a short expression of an engine's vector as TeX (``"x2"`` -> ``x_{2}``), else ``None``."""
    if _numeric(text):
        return _latex_number(text)
    if len(text) > 24:
        return None
    from docstring_math import formula_tex

    return formula_tex(text)


def _pair(key, value) -> str:
    """``x1 = 1/2`` with the name typeset as a symbol when it is one (``x1`` -> :math:`x_{1}`)."""
    match = _SYMBOL.match(str(key))
    if match and (_numeric(value)):
        return f":math:`{match.group(1)}_{{{match.group(2)}}} = {_latex_number(value)}`"
    return f"{escape(key_label(key))} = {_scalar_rst(value, str(key))}"


def raw_json(value, title: str = "Raw JSON") -> str:
    """The value as JSON in a folded block: one click away, never in a table cell."""
    return folded(title, json_block(value, max_lines=60))


def evidence_table(evidence: dict, hidden=HIDDEN_KEYS) -> str:
    """A record's evidence as a table of (what, value), each value by :func:`value_rst`; ``parts``
    (a list of sub-verdicts) as a table of its own, first."""
    ev = {k: v for k, v in (evidence or {}).items() if k not in hidden}
    out = []
    parts = ev.pop("parts", None)
    if isinstance(parts, list) and parts and all(isinstance(p, dict) for p in parts):
        out.append(parts_table(parts))
    if ev:
        rows = [(escape(key_label(k)), value_rst(v, key=k)) for k, v in ev.items()]
        out.append(list_table(("evidence", "value"), rows, widths=(22, 78), classes="evidence"))
    return "\n".join(out)


def parts_table(parts: Sequence[dict]) -> str:
    """The parts of a verdict: name, verdict, strength first, then every other field of each part."""
    first = ("name", "what", "verdict", "status", "strength")
    rows = []
    for part in parts:
        name = next((part[k] for k in ("name", "what") if k in part), "")
        status = next((part[k] for k in ("verdict", "status") if k in part), None)
        rest = {k: v for k, v in part.items() if k not in first and k not in HIDDEN_KEYS}
        details = "\n".join(
            f"* {escape(key_label(k))}: " + indent(value_rst(v, key=k, depth=1), 4).lstrip() for k, v in rest.items()
        )
        rows.append(
            (
                text_with_math(str(name)) if "$" in str(name) else escape(str(name)),
                (
                    verdict(status, part.get("strength"))
                    if status in ("holds", "corrected", "fails", "unresolved")
                    else escape(str(status or "—"))
                ),
                details or "—",
            )
        )
    return list_table(("part", "verdict", "numbers"), rows, widths=(26, 20, 54), classes="evidence parts")
