"""The derived-formulas page: the objects of the proof, from :mod:`liealg.chained.appendix`, in LaTeX.

Everything shown is computed here by the engine (``B_derived``, ``Bbar_derived``, ``D_derived``,
``P_closed_form``, ``det_F_factored``, ``det_E_factored``, ``genericity_factors``) and printed
with ``sympy.latex``; nothing is copied from the paper.
"""

from __future__ import annotations

import sympy

from render import equations, heading, math_block, matrix_entries, product_lines, sum_lines, to_expr

#: (n, Nc) for which B, Bbar and D are shown.
B_SIZES = ((4, 3), (5, 4))
BBAR_SIZES = ((5, 4), (5, 5))
D_SIZES = ((5, 4), (5, 5))
#: Horizons and q for P_{Nc,q}; horizons for det F and det E.
P_NC = (3, 4, 5)
P_Q = (0, 1, 2, 3)
DETF_NC = (3, 4, 5, 6)
DETE_NC = (4, 5, 6)


def _display(ring_expr):
    """Engine polynomial -> sympy expression with the paper's names (``l_j`` -> ``lambda_j``)."""
    expr = to_expr(ring_expr)
    subs = {s: sympy.Symbol(rf"\lambda_{{{s.name[1:]}}}") for s in expr.free_symbols if s.name.startswith("l")}
    return expr.xreplace(subs) if subs else expr


def render(config, context):
    from liealg.chained import appendix

    out = []
    # ------------------------------------------------------------------ B (A.19)-(A.20)
    out.append(heading("B(ν̃): the endpoint map is linear in w̃ (A.19)–(A.20)", "-"))
    out.append(
        "With :math:`x_0 = 0`, :math:`(s_3, \\dots, s_n) = B(\\tilde v)\\,\\tilde w`; entry "
        ":math:`b_{i,j}` is the coefficient of :math:`w_j` in :math:`s_{i+2}`, taken from the "
        "endpoint map computed by the group product (``liealg.chained.appendix.B_derived``).\n"
    )
    for n, nc in B_SIZES:
        _, B = appendix.B_derived(n, nc)
        out.append(heading(f"n = {n}, Nc = {nc}: B is {len(B)} × {len(B[0])}", "~"))
        out.append(matrix_entries("b", [[_display(e) for e in row] for row in B]))
    # ------------------------------------------------------------------ Bbar (A.21)-(A.22)
    out.append(heading("B̄(ν̃): after s₁ = s₂ = 0 (A.21)–(A.22)", "-"))
    out.append(
        "The engine substitutes :math:`v_{N_c} = -S_{N_c-1}` and "
        ":math:`w_{N_c} = -(w_1 + \\dots + w_{N_c-1})` in the endpoint map "
        "(``Bbar_derived``); :math:`\\bar b_{i,j}` is the coefficient of :math:`w_j` in "
        ":math:`s_{i+2}`, :math:`j \\le N_c - 1`. Each row satisfies "
        ":math:`\\sum_j v_j \\bar b_{i,j} = 0` (the value computed here is shown).\n"
    )
    for n, nc in BBAR_SIZES:
        C, Bb, _ = appendix.Bbar_derived(n, nc)
        out.append(heading(f"n = {n}, Nc = {nc}: B̄ is {len(Bb)} × {len(Bb[0])}", "~"))
        out.append(matrix_entries("\\bar b", [[_display(e) for e in row] for row in Bb]))
        sums = [sum((C.v[j] * row[j] for j in range(len(row))), C.ring.zero) for row in Bb]
        out.append(
            math_block(
                ", \\quad ".join(
                    f"\\textstyle\\sum_j v_j \\bar b_{{{i + 1},j}} = {sympy.latex(to_expr(s))}"
                    for i, s in enumerate(sums)
                )
            )
        )
    # ------------------------------------------------------------------ D and lambda (A.23)
    out.append(heading("D(ν̃) and λ (A.23)", "-"))
    out.append(
        "With :math:`\\lambda_j = w_j - v_j w_{N_c-1}/v_{N_c-1}` (:math:`j \\le N_c - 2`) the "
        "engine rewrites :math:`(s_3, \\dots, s_n)` as :math:`D(\\tilde v)\\,\\lambda` "
        "(``D_derived``); the coefficient of :math:`w_{N_c-1}/v_{N_c-1}` that the change "
        "leaves in each row is printed after the entries (it vanishes exactly when "
        ":math:`\\sum_j v_j \\bar b_{i,j} = 0`).\n"
    )
    for n, nc in D_SIZES:
        _, D, residual = appendix.D_derived(n, nc)
        out.append(heading(f"n = {n}, Nc = {nc}: D is {len(D)} × {len(D[0])}", "~"))
        out.append(matrix_entries("d", [[_display(e) for e in row] for row in D]))
        out.append(
            math_block(
                "\\text{coefficient of } w_{N_c-1}/v_{N_c-1} \\text{ in } (s_3, \\dots, s_n) = ("
                + ", ".join(sympy.latex(to_expr(r)) for r in residual)
                + ")"
            )
        )
    # ------------------------------------------------------------------ P (A.29), closed form
    out.append(heading("The closed form of :math:`P_{N_c,q}`", "-"))
    out.append(
        "``liealg.chained.appendix.P_closed_form`` gives :math:`P_{N_c,q}` of (A.29) in the partial sums "
        ":math:`S_m = v_1 + \\dots + v_m` as"
        "\n\n.. math::\n\n   P_{N_c,q} = \\frac{(-1)^q\\,(N_c-1)!}{(N_c+q-1)!}\\, "
        "h_q(S_1, \\dots, S_{N_c-1}),\n\n"
        "with :math:`h_q` the complete homogeneous symmetric polynomial of degree :math:`q` (the sum of "
        "all monomials of degree :math:`q`). The engine's value for each size (rational content "
        "factored out); the :doc:`claims` page checks it against "
        ":math:`\\det F_{N_c+q} / \\det F_{N_c}` and against the printed (A.29).\n"
    )
    rows = []
    for nc in P_NC:
        for q in P_Q:
            content, primitive = appendix.P_closed_form(nc, q).as_content_primitive()
            if primitive.could_extract_minus_sign():
                content, primitive = -content, sympy.expand(-primitive)
            lines = sum_lines(primitive)
            if content != 1 and primitive != 1:
                c = ("- " if content < 0 else "") + sympy.latex(abs(content))
                lines = [f"{c} \\Big( {lines[0]}"] + lines[1:]
                lines[-1] += " \\Big)"
            elif content != 1:
                lines = [sympy.latex(content)]
            rows.append((f"P_{{{nc},{q}}}", lines))
    out.append(math_block(equations(rows)))
    out.append("The same, expanded in the controls for :math:`N_c = 3` (``P_closed_form_poly``):\n")
    C3 = appendix.control_ring(3)
    out.append(
        math_block(equations([(f"P_{{3,{q}}}", sum_lines(appendix.P_closed_form_poly(3, q, C3))) for q in P_Q[1:]]))
    )
    # ------------------------------------------------------------------ det F, det E
    out.append(heading("det F and det E, factored (A.30)–(A.31)", "-"))
    out.append(
        "``det_F_factored`` and ``det_E_factored`` return the determinants as products; "
        ":math:`T_j = v_{N_c-1} + \\dots + v_{N_c-j}`. Read off the factors: "
        ":math:`\\det F_{N_c+q}` vanishes exactly when :math:`v_{N_c-1} = 0`, when one of the sums "
        "of successive controls listed below (``genericity_factors``) vanishes, or when "
        ":math:`P_{N_c,q} = 0`; :math:`\\det E` vanishes exactly when one of its factors does. "
        "These are the genericity conditions under which Step 4 of the proof works.\n"
    )
    out.append(
        math_block(
            equations([(f"\\det F_{{{nc}+q}}", product_lines(appendix.det_F_factored(nc, None))) for nc in DETF_NC])
        )
    )
    rows = []
    for nc in DETF_NC:
        sums = [" + ".join(f"v_{{{r}}}" for r in range(a, b + 1)) for a, b in appendix.genericity_factors(nc)]
        if not sums:
            rows.append(f"N_c = {nc}: & \\quad \\text{{none}}")
        for k in range(0, len(sums), 4):
            head = f"N_c = {nc}:" if k == 0 else ""
            rows.append(f"{head} & \\quad " + ", \\ ".join(sums[k : k + 4]) + ("," if k + 4 < len(sums) else ""))
    out.append("Sums of successive controls dividing :math:`\\det F_{N_c+q}` (``genericity_factors``):\n")
    out.append(math_block("\\begin{aligned}\n" + " \\\\\n".join(rows) + "\n\\end{aligned}"))
    out.append(":math:`\\det E` for :math:`N_c = " + ", ".join(map(str, DETE_NC)) + "`:\n")
    out.append(
        math_block(
            equations([(f"\\det E\\big|_{{N_c={nc}}}", product_lines(appendix.det_E_factored(nc))) for nc in DETE_NC])
        )
    )
    return {"formulas.rst": "\n".join(out)}
