"""The reachability page: ``python -m verify horizon --n N --json`` for each N of ``engine_pages_horizon_n``.

One table across n (what each control horizon reaches), then per n the rows with their
certificates and exact witnesses, and the records of the claims ``P1-necessary`` and
``P1-sufficient`` from the claims runs.
"""

from __future__ import annotations

import json

from engine_pages import Run
from gen_claims import claim_section, claims_by_n, claims_run
from render import equations, escape, heading, list_table, math_block, sum_lines, text_with_math, verdict

#: Sizes over which the steps of the general argument are re-checked during the build.
GENERAL_N = (3, 4, 5, 6, 7, 8)
#: The size whose certificate is printed in full.
SHOWN = (4, 3)

P1_CLAIMS = ("P1-necessary", "P1-sufficient", "R3-lateral", "R3-rotation", "R3-why")


def horizon_run(n: int) -> Run:
    # exit 1 means a row stayed undecided: that is a result to show, not a failed run
    return Run(("horizon", "--n", str(n), "--json", "{json}"), ok=(0, 1), timeout=600)


def runs(config):
    return [horizon_run(n) for n in config.engine_pages_horizon_n] + [
        claims_run(n) for n in config.engine_pages_claims_n
    ]


def _yes(value) -> str:
    if value is None:
        return "—"
    return "yes" if value else "**no**"


def _witness(w) -> str:
    if not w:
        return "—"
    v, ww = w.get("v", []), w.get("w", [])
    return f":math:`\\tilde v = ({', '.join(map(str, v))})`, :math:`\\tilde w = ({', '.join(map(str, ww))})`"


def _poly_lines(text: str) -> list[str]:
    import sympy

    return sum_lines(sympy.sympify(text))


def _certificate(n: int, row: dict) -> str:
    """How one row is certified, in words and formulas (the full JSON is downloadable)."""
    cert = row.get("certificate") or {}
    kind = cert.get("kind", "")
    items = []
    if "groebner_basis" in cert:
        gb = ", ".join(cert["groebner_basis"])
        f5 = ", ".join(cert.get("groebner_basis_f5b") or [])
        items.append(
            f"reduced Gröbner basis of {escape(cert.get('ideal', 'the ideal'))}: "
            f":math:`\\{{{gb}\\}}` ({escape(cert.get('method', ''))})"
            + (f", recomputed by F5B: :math:`\\{{{f5}\\}}`" if f5 else "")
        )
    null = cert.get("nullstellensatz")
    if null:
        cof = null.get("cofactors") or []
        items.append(
            f"Nullstellensatz identity {escape(null.get('identity', ''))}; expanded to zero: "
            f"**{'yes' if null.get('expanded_to_zero') else 'no'}**"
            + ("" if n <= 4 else f" ({len(cof)} cofactors, in the JSON download)")
        )
    if cert.get("onto_off_s1_zero"):
        extra = cert["onto_off_s1_zero"]
        items.append(escape(extra.get("statement", "")) + f" (:math:`\\tilde v = ({', '.join(extra.get('v', []))})`)")
    if cert.get("argument"):
        items.append(escape(cert["argument"]))
        for key in ("sum0", "sum1"):
            if isinstance(cert.get(key), dict):
                w = cert[key]
                minor = w.get("minor") or {}
                items.append(
                    f"{key}: :math:`\\tilde v = ({', '.join(w.get('v', []))})`, maximal minor on columns "
                    f"{escape(str(minor.get('columns')))} equal to :math:`{minor.get('det')}`"
                )
    if row.get("witness"):
        items.append(
            f"witness replayed by exact flow composition: **{'yes' if row['witness'].get('replayed') else 'no'}**"
        )
    for note in row.get("notes") or []:
        items.append(f"*{escape(note)}*")
    out = [f".. rubric:: n = {n}, Nc = {row['nc']}: {escape(kind)}\n"]
    out.append("\n".join(f"* {item}" for item in items) + "\n")
    if null and n <= 4 and any(c != "0" for c in null.get("cofactors") or []):
        out.append(math_block(equations([(f"c_{{{k + 1}}}", _poly_lines(c)) for k, c in enumerate(null["cofactors"])])))
    return "\n".join(out)


def render(config, context):
    results = context["results"]
    tables = {n: results[horizon_run(n)] for n in config.engine_pages_horizon_n}
    for n, res in tables.items():
        if not res.json or not res.json.get("rows"):
            raise RuntimeError(f"horizon --n {n} returned no rows")
    out = []
    # --- the overview: one row per n, one column per Nc -----------------------------------------
    nc_all = sorted({row["nc"] for res in tables.values() for row in res.json["rows"]})
    rows = []
    for n, res in tables.items():
        by_nc = {row["nc"]: row for row in res.json["rows"]}
        cells = [f"**{n}**"]
        for nc in nc_all:
            row = by_nc.get(nc)
            if row is None:
                cells.append("")
            elif row.get("surjective") is None and row.get("hardest_reachable") is None:
                cells.append(":v-unresolved:`undecided`")
            elif row.get("surjective"):
                cells.append(":v-holds:`onto`")
            elif row.get("hardest_reachable"):
                cells.append(":v-corrected:`reaches eₙ, not onto`")
            else:
                cells.append(":v-fails:`misses eₙ`")
        rows.append(cells)
    out.append(heading("What each control horizon reaches", "-"))
    out.append(
        "Rows: the dimension :math:`n`; columns: the control horizon :math:`N_c`. *onto*: every "
        "target is reached by some sequence of :math:`N_c` moves; *misses* :math:`e_n`: no real "
        "control sequence reaches the hardest target :math:`e_n = (0,\\dots,0,1)` (certificate "
        "below).\n"
    )
    out.append(list_table(["n"] + [f"Nc = {nc}" for nc in nc_all], rows, widths=[6] + [12] * len(nc_all)))
    out.append(general_argument())
    out.append(heading("The claims of Proposition 1 and Remark 3", "-"))
    data = claims_by_n(config, context)
    shown = 0
    for cid in P1_CLAIMS:
        per = {n: c for n, d in data.items() for c in d["claims"] if c["id"] == cid}
        if per:
            out.append(claim_section(cid, per, "~", "reach-claim"))
            shown += 1
    if not shown:
        raise RuntimeError("no claim of Proposition 1 / Remark 3 is registered")
    # --- per n ---------------------------------------------------------------------------------
    out.append(heading("The tables, n by n, with their certificates", "-"))
    out.append(
        "Each row as ``python -m verify horizon --n N`` reports it, and below the table how each "
        "row is certified. The full JSON of each table is offered for download.\n"
    )
    first = next(iter(tables.values())).json
    if first.get("rank_explanation"):
        out.append(heading("What a rank count proves", "~"))
        out.append("As the tool itself explains (``rank_explanation`` of its JSON):\n")
        out.append(".. epigraph::\n\n" + "   " + escape(first["rank_explanation"]) + "\n")
    for n, res in tables.items():
        out.append(heading(f"n = {n}", "~"))
        out.append(
            f"``{escape(res.run.shown())}`` ran in {res.seconds:.1f} s "
            f"(:download:`JSON </_generated/horizon-n{n}.json>`).\n"
        )
        rows = []
        for row in res.json["rows"]:
            cert = row.get("certificate") or {}
            rows.append(
                (
                    str(row["nc"]),
                    str(row.get("jacobian_rank", "—")),
                    _yes(row.get("hardest_reachable")),
                    _yes(row.get("surjective")),
                    escape(cert.get("kind", "—")),
                    _witness(row.get("witness")),
                )
            )
        out.append(
            list_table(
                ("Nc", "generic rank of ∂s/∂ν̃", "eₙ reachable", "s onto", "certificate", "exact witness reaching eₙ"),
                rows,
                widths=(5, 12, 10, 8, 20, 45),
            )
        )
        for row in res.json["rows"]:
            out.append(_certificate(n, row))
    files = {"reachability.rst": "\n".join(out)}
    for n, res in tables.items():
        files[f"horizon-n{n}.json"] = json.dumps(res.json, indent=2) + "\n"
    return files


def proof_steps_table() -> str:
    """The identities of the argument for every n (paper_checks.proposition1_proof), re-checked in symbols now,
    and what the claim P1-necessary says at n = 2 (where the system is holonomic)."""
    from paper_checks import run_check
    from paper_checks.claim import Context
    from paper_checks.proposition1_proof import NECESSITY_STEPS, STEPS, SUFFICIENCY_STEPS, check_steps

    steps = check_steps()
    rows = [
        (
            escape(k),
            escape(STEPS[k]),
            "holds" if steps[k] else "**fails**",
            ", ".join(
                w for w, group in (("necessity", NECESSITY_STEPS), ("sufficiency", SUFFICIENCY_STEPS)) if k in group
            ),
        )
        for k in STEPS
    ]
    out = [
        list_table(
            ("step", "identity (symbols stand for every n, k, m, Nc)", "checked", "used by"),
            rows,
            widths=(18, 52, 10, 20),
        )
    ]
    two = run_check("P1-necessary", Context(n=2))
    out.append(
        f"At :math:`n = 2` the claim ``P1-necessary`` is {verdict(two.status, two.strength)}: "
        f"{text_with_math(two.evidence.get('summary', ''))} (``python -m verify --n 2``).\n"
    )
    return "\n".join(out)


def general_argument() -> str:
    """The argument for every n, with each step re-checked by the engine for the sizes above."""
    import time

    from liealg.chained import reachability as rc
    from render import to_expr

    out = [heading("The general argument: no Nc ≤ n − 1 reaches eₙ", "-")]
    out.append(
        "The certificates of the tables below are per :math:`n`. The engine's node-polynomial certificate "
        "(``liealg.chained.reachability.nullstellensatz_certificate``) rests on an argument that covers every "
        ":math:`n`:\n\n"
        "1. **Moment form** (``moment_identity_holds``). With :math:`S_j = v_1 + \\dots + v_j` and "
        ":math:`X = S_{N_c} = s_1`, for :math:`k = 2, \\dots, n`\n\n"
        "   .. math::\n\n"
        "      s_k = -\\frac{1}{(k-1)!} \\sum_{j=1}^{N_c} w_j\\,"
        "\\frac{(X - S_j)^{k-1} - (X - S_{j-1})^{k-1}}{v_j}\n\n"
        "   (the quotient is a polynomial, so :math:`v_j = 0` is included). On :math:`s_1 = 0` this reads "
        ":math:`s_k = \\frac{(-1)^k}{(k-1)!}\\,\\mu(x^{k-1})` with the linear functional "
        ":math:`\\mu(G) = \\sum_j w_j\\, G[S_{j-1}, S_j]` (divided differences).\n"
        "2. **Node polynomial.** :math:`\\omega(x) = \\prod_{i=0}^{N_c-1} (x - S_i)` vanishes at every node "
        ":math:`S_0 = 0, S_1, \\dots, S_{N_c-1}`, and on :math:`s_1 = 0` also at :math:`S_{N_c} = 0`; so "
        ":math:`G = x^{\\,n-1-N_c}\\,\\omega` has :math:`\\mu(G) = 0`. :math:`G` is monic of degree "
        ":math:`n - 1` exactly when :math:`N_c \\le n - 1`, and expanding :math:`\\mu(G) = 0` in the "
        "monomials writes :math:`(-1)^n (n-1)!\\, s_n` as a combination of :math:`s_2, \\dots, s_{n-1}` "
        "on :math:`s_1 = 0`.\n"
        "3. **Certificate.** The difference vanishes on the hyperplane :math:`s_1 = 0`, so it is divisible "
        "by :math:`s_1`: :math:`s_n = \\sum_{k<n} c_k s_k` in :math:`\\mathbb Q[\\tilde v, \\tilde w]`. Hence "
        ":math:`1 = \\sum_k c_k s_k - (s_n - 1)`: no complex, hence no real, control sequence of "
        ":math:`N_c \\le n - 1` moves gives :math:`s_1 = \\dots = s_{n-1} = 0,\\ s_n = 1`, and :math:`s` "
        "is not onto.\n"
        "4. **Sufficiency** (:math:`N_c = n`). Write :math:`s_{m+1} = -\\frac{1}{m!}\\,\\mu\\big((s_1 - x)^m\\big)` "
        "with :math:`\\mu(G) = \\sum_j w_j\\, G[S_{j-1}, S_j]` (the moment form for any :math:`s_1`). For "
        ":math:`\\tilde v = (a, \\dots, a, s_1 - (n-1)a)`, :math:`a \\ne 0`, the nodes :math:`S_j = ja`, "
        ":math:`j < n`, are :math:`n` distinct numbers. A left-kernel vector of :math:`\\tilde w \\mapsto "
        "(s_2, \\dots, s_n)` is a polynomial :math:`p` of degree :math:`\\le n - 1` with :math:`p(s_1) = 0` and "
        "every :math:`p[S_{j-1}, S_j] = 0`: it takes one value at all the nodes, :math:`p(S_{N_c}) = p(s_1) = 0`, "
        "so it has :math:`n` roots and is 0. The map is onto for every :math:`s_1`: :math:`s` is onto.\n\n"
        "Steps 1 and 3 are identities between explicit polynomials; the engine re-checks them by "
        "expansion (``check_nullstellensatz`` recomputes :math:`s` from the group law) for each size "
        "below, while this page was built. For every :math:`n` at once, the claims ``P1-necessary`` and "
        "``P1-sufficient`` rest on the argument of ``paper_checks.proposition1_proof``, whose identities are "
        "checked in symbols (the next table); the table after it is the machine check of the certificates "
        "for these sizes.\n"
    )
    out.append(proof_steps_table())
    rows = []
    for n in GENERAL_N:
        t0 = time.perf_counter()
        moment = all(rc.moment_identity_holds(n, nc) for nc in range(1, n))
        certs = []
        for nc in range(1, n):
            R, c = rc.nullstellensatz_certificate(n, nc)
            certs.append(rc.check_nullstellensatz(n, nc, c, R))
        rows.append(
            (
                str(n),
                f"1..{n - 1}",
                "holds" if moment else "**fails**",
                f"{sum(certs)} of {len(certs)} checked" if all(certs) else f"**{len(certs) - sum(certs)} fail**",
                f"{time.perf_counter() - t0:.2f} s",
            )
        )
        if not (moment and all(certs)):
            raise RuntimeError(f"a step of the general argument fails for n = {n}")
    out.append(
        list_table(
            ("n", "Nc", "moment form (step 1)", "certificate s_n = Σ c_k s_k (step 3)", "time"),
            rows,
            widths=(8, 12, 25, 40, 15),
        )
    )
    n, nc = SHOWN
    R, c = rc.nullstellensatz_certificate(n, nc)
    out.append(
        f"The certificate for :math:`n = {n}`, :math:`N_c = {nc}`: "
        f":math:`s_{n} = " + " + ".join(f"c_{k + 1} s_{k + 1}" for k in range(n - 1)) + "` with\n"
    )
    out.append(math_block(equations([(f"c_{{{k + 1}}}", sum_lines(to_expr(ck))) for k, ck in enumerate(c)])))
    return "\n".join(out)
