"""Sphinx extension: formulas written as inline literals in the engine's docstrings are typeset.

The docstrings of ``liealg`` write formulas in plain text, as a reader of the source sees them
(````[X, Y] = DY X - DX Y````, ````z' = sum_i u_i Z_i(z)````, ````Nc >= n````).  On the API pages
such a literal becomes ``:math:`` when every token of it is mathematics: one-letter names (with
digits, primes or subscripts), Greek letters, numbers, operators and a few known words (``sum``,
``det``, ``Nc``...).  Anything that reads as code (a parameter such as ``max_length``, a call
``solve_ivp(...)``, ``s.n``, a string, ``None``) stays a literal.  Lines of examples (``>>>``) and
literal blocks are left alone.
"""

from __future__ import annotations

import re

#: Words that are mathematics, and how they are set.
WORDS = {
    "sum": r"\sum",
    "prod": r"\prod",
    "det": r"\det",
    "rank": r"\operatorname{rank}",
    "max": r"\max",
    "min": r"\min",
    "log": r"\log",
    "exp": r"\exp",
    "sin": r"\sin",
    "cos": r"\cos",
    "tan": r"\tan",
    "sqrt": r"\operatorname{sqrt}",
    "dim": r"\dim",
    "span": r"\operatorname{span}",
    "mod": r"\bmod",
    "Nc": "N_c",
    "Np": "N_p",
    "Te": "T_e",
    "QQ": r"\mathbb{Q}",
    "ZZ": r"\mathbb{Z}",
    "RR": r"\mathbb{R}",
    "alpha": r"\alpha",
    "beta": r"\beta",
    "gamma": r"\gamma",
    "delta": r"\delta",
    "epsilon": r"\epsilon",
    "theta": r"\theta",
    "phi": r"\phi",
    "psi": r"\psi",
    "nu": r"\nu",
    "mu": r"\mu",
    "lambda": r"\lambda",
    "omega": r"\omega",
    "sigma": r"\sigma",
    "tau": r"\tau",
    "pi": r"\pi",
    "Delta": r"\Delta",
}
#: Operators, longest first, and how they are set.
OPERATORS = [
    ("**", "^"),
    ("<=", r"\le "),
    (">=", r"\ge "),
    ("!=", r"\ne "),
    ("->", r"\to "),
    ("..", r"\dots "),
    ("*", r"\, "),
    ("⊂", r"\subset "),
    ("±", r"\pm "),
    ("≤", r"\le "),
    ("≥", r"\ge "),
    ("·", r"\cdot "),
    ("×", r"\times "),
    (".", r"\cdot "),
]
_NAME = re.compile(r"[A-Za-zα-ωΑ-Ω]\d*'*")  # x, x0, u1, θ, z'
_TOKEN = re.compile(
    r"\s+|\*\*|<=|>=|!=|->|\.\.|[A-Za-zα-ωΑ-Ω][A-Za-zα-ωΑ-Ω0-9]*'*|\d+(?:\.\d+)?|(?<= )\.(?= )"
    r"|[-+*/=<>^_(){}\[\],|⊂±≤≥·×:;!]"
)
_CODE = re.compile(r"[\"'`]\w|\w\.\w|\w=\w|==|::|--|\b(?:None|True|False|self|lambda|import)\b|\w+\(\w+=")


def _name_tex(word: str) -> str | None:
    """A token that is a name, as TeX (``x0`` -> ``x_{0}``); ``None`` when it reads as code."""
    if word in WORDS:
        return WORDS[word]
    match = re.fullmatch(r"([A-Za-zα-ωΑ-Ω])(\d*)('*)", word)
    if not match:
        return None
    letter, digits, primes = match.groups()
    return letter + primes + (f"_{{{digits}}}" if digits else "")


def formula_tex(text: str) -> str | None:
    r"""The TeX of an inline literal that is a formula, or ``None`` when it is code.

    >>> formula_tex("[X, Y] = DY X - DX Y") is None     # DY is not a name: left as written
    True
    >>> formula_tex("z' = sum_i u_i Z_i(z)")
    "z' = \\sum_i u_i Z_i(z)"
    >>> formula_tex("v_Nc = -S_{Nc-1}")
    'v_{N_c} = -S_{N_c-1}'
    >>> formula_tex("Nc >= n"), formula_tex("x0"), formula_tex("w_1..w_Nc")
    ('N_c \\ge n', 'x_{0}', 'w_1\\dots w_{N_c}')
    >>> [formula_tex(t) for t in ("max_length", "solve_ivp", "s.n", "None", '"p/q"', "point", "u2s", "Nc=3")]
    [None, None, None, None, None, None, None, None]
    >>> formula_tex("{-2..2}^Nc"), formula_tex("Δ = span{g1, g2}")
    ('\\{-2\\dots 2\\}^{N_c}', 'Δ = \\operatorname{span}\\{g_{1}, g_{2}\\}')
    >>> formula_tex("x . y = exp(A y_1) x + y")
    'x \\cdot y = \\exp (A y_1) x + y'
    >>> formula_tex("dim Δ^(i) = i + 2")
    '\\dim Δ^{(i)} = i + 2'

    """
    text = text.strip()
    if not text or _CODE.search(text) or len(text) > 120:
        return None
    if re.fullmatch(r"\d+(?:\.\d+)?e[-+]?\d+", text):  # 1e-12
        mantissa, exp = text.split("e")
        return (f"{mantissa} \\times " if mantissa != "1" else "") + f"10^{{{int(exp)}}}"
    tokens = _TOKEN.findall(text)
    if "".join(tokens) != text:
        return None  # a character outside the formula alphabet
    out, k, groups = [], 0, []  # groups: is each open brace a TeX group?
    while k < len(tokens):
        tok = tokens[k]
        nxt = tokens[k + 1] if k + 1 < len(tokens) else ""
        if tok.isspace():
            out.append(" ")
        elif tok in ("_", "^"):  # a sub/superscript: one name, number or {group}
            if nxt == "{":
                out.append(tok + "{")
                groups.append(True)
                k += 1
            elif re.fullmatch(r"\d+|[A-Za-zα-ωΑ-Ω]", nxt) or nxt in ("Nc", "Np", "T"):
                out.append(tok + (f"{{{WORDS[nxt]}}}" if nxt in WORDS else nxt))
                k += 1
            elif tok == "^" and nxt in ("(", "-"):
                out.append("^")
            else:
                return None  # x_max: a parameter's name, not a subscript
        elif tok == "{":  # a set's brace, shown
            out.append(r"\{")
            groups.append(False)
        elif tok == "}":
            if not groups:
                return None
            out.append("}" if groups.pop() else r"\}")
        elif tok[0].isalpha():
            tex = _name_tex(tok)
            if tex is None or ("_{" in tex and k + 1 < len(tokens) and tokens[k + 1] == "_"):
                return None  # u1_j: a name, not a double subscript
            out.append(tex + (" " if tex.startswith("\\") and tex[-1].isalpha() else ""))
        elif tok[0].isdigit():
            out.append(tok)
        else:
            out.append(next((tex for op, tex in OPERATORS if op == tok), tok))
        k += 1
    if groups:
        return None
    tex = re.sub(r" +", " ", "".join(out)).strip()
    tex = re.sub(r"\\(\w+) ([_^])", r"\\\1\2", tex)  # \sum _i -> \sum_i
    tex = re.sub(r"\^\(([^()]*)\)", r"^{(\1)}", tex)  # Δ^(i) -> Δ^{(i)}
    return tex if any(c.isalpha() for c in tex) else None


_LITERAL = re.compile(r"(?<![`\w])``([^`]+?)``(?![`\w])")


def _literal_or_math(match) -> str:
    """A formula as ``:math:``; code kept literal, its ``...`` and `` . `` set as ``…`` and ``·``
    (a period followed by a space would end the summary line autosummary takes)."""
    tex = formula_tex(match.group(1))
    if tex:
        return f":math:`{tex}`"
    return "``" + match.group(1).replace("...", "…").replace(" . ", " · ").replace(". ", ".\u200b\u00a0") + "``"


def typeset_literals(lines: list[str]) -> None:
    """Replace, in place, the formula literals of docstring lines outside examples and literal blocks."""
    block_indent = None
    for i, line in enumerate(lines):
        stripped = line.lstrip()
        indent = len(line) - len(stripped)
        if block_indent is not None:
            if stripped and indent <= block_indent:
                block_indent = None
            else:
                continue
        if stripped.startswith((">>>", "...", ".. ")):
            continue
        lines[i] = _LITERAL.sub(_literal_or_math, line)
        if line.rstrip().endswith("::"):
            block_indent = indent


def _process(app, what, name, obj, options, lines):
    if name.startswith("liealg"):
        typeset_literals(lines)


def setup(app):
    app.connect("autodoc-process-docstring", _process)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
