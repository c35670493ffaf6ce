"""Proposition 1 (Section III) and Remark 1: the control horizon ``Nc = p + 1 = n``.

Two claims, both decided for the ``n`` of the run, for every ``Nc`` they speak about:

- ``P1-necessary``: with ``Nc <= n - 1`` the endpoint map ``s`` (10) is not onto.  Certificate for
  each ``Nc``: the hardest target ``e_n`` is unreachable, because the explicit identity
  ``s_n = sum_{k<n} c_k s_k`` in ``Q[v, w]`` holds (a Nullstellensatz certificate whose cofactors
  come from the node polynomial, :mod:`liealg.chained.certificate`), expanded in python-flint where the
  expansion fits (``exact``) and else at exact random points (``probabilistic``, Schwartz-Zippel
  bound in the evidence); for ``n <= 8`` also because the reduced Groebner basis of
  ``(s_1, ..., s_{n-1}, s_n - 1)`` is ``{1}`` (Buchberger, recomputed by F5B).  The claim's strength
  is the weakest of its rows.
- ``P1-sufficient``: with ``Nc = n`` the map is onto.  Certificate: exact ``v`` with ``sum v = 0``
  and ``sum v = 1`` where ``w -> (s_2..s_n)`` has rank ``n - 1`` (a nonzero maximal minor), plus
  the dilation ``v -> l v``; and an exact control sequence reaching ``e_n``, replayed with the
  group law.

By left invariance (A.16)-(A.17) the endpoint from any ``x0`` is ``x0 . s``, so surjectivity from
the identity is surjectivity from every start (Problem 1's "arbitrary initial and final
configurations").
"""

from __future__ import annotations

from fractions import Fraction

from liealg.chained.group import endpoint
from liealg.chained.reachability import (
    GROEBNER_MAX_N,
    exact_rank,
    generating_function_holds,
    hardest_target,
    horizon_row,
    moment_identity_holds,
    row_estimate_seconds,
    w_matrix,
)

from .claim import Bounded, Claim, Context, check, estimate
from .horizon_prose import RANK_EXPLANATION, certificate_json
from .proposition1_proof import NECESSITY_STEPS, STEPS, SUFFICIENCY_STEPS, check_steps

STATEMENT = (
    "Proposition 1: Solving Problem 1 for any (2,n) chained system (6) generically requires a control "
    "horizon Nc = p + 1 = n.  Remark 1: it is a sufficient and necessary condition on Nc."
)

#: The rows of the horizon table the two claims share, by (n, Nc, seed) (bounded: 32 rows).
_ROWS = Bounded(32)


def _rows(ctx: Context, ncs, extra: float = 0.0) -> dict:
    todo = [nc for nc in ncs if (ctx.n, nc, ctx.seed) not in _ROWS]
    ctx.require(
        extra + sum(row_estimate_seconds(ctx.n, nc) for nc in todo),
        f"Proposition 1 certificates for n = {ctx.n}, Nc = {ncs[0]}..{ncs[-1]}",
    )
    out = {}
    for nc in ncs:
        key = (ctx.n, nc, ctx.seed)
        if key not in _ROWS:
            ctx.progress(f"certificate n = {ctx.n}, Nc = {nc}")
            _ROWS[key] = horizon_row(ctx.n, nc, ctx.rng(f"P1:{nc}"))
        out[nc] = _ROWS[key]
    return out


def _bound_record(nc: int, ev: dict) -> dict:
    """The Schwartz-Zippel bound of one probabilistic row, as numbers (:func:`paper_checks.claim.sz_bound`)."""
    from .claim import sz_bound

    return dict(
        sz_bound(
            int(ev["degree"]),
            int(ev["values"]),
            int(ev["points"]),
            what=f"Nc = {nc}: the node-polynomial identity",
            sample_set=str(ev.get("coordinates", "")),
        ),
        error_bound=float(ev["error_bound"]),
    )


def _degenerate_families(n: int, nc: int, rng) -> dict:
    """Replay the cases the Appendix's derivation divides by, at exact random points.

    For ``v`` in each family (with ``sum v = 0``), the row of ``s_n`` in ``A(v)`` must lie in the
    row span of ``s_2..s_{n-1}``: then ``s_2 = ... = s_{n-1} = 0`` forces ``s_n = 0``.  This is
    implied by the Groebner certificate; it is shown here case by case for the reader.
    """
    if nc < 2:
        return {}
    families = {}

    def point(kind):
        head = [Fraction(rng.randint(-9, 9) or 1, rng.randint(1, 4)) for _ in range(nc - 1)]
        if kind == "v_{Nc-1} = 0":
            head[nc - 2] = Fraction(0)
        elif kind == "S_i = 0 for some 1 <= i <= Nc-1" and nc >= 3:
            i = rng.randrange(1, nc - 1)
            head[i] = -sum(head[:i])
        elif kind == "a zero move v_j = 0":
            head[rng.randrange(0, nc - 1)] = Fraction(0)
        elif kind == "two equal partial sums S_i = S_j" and nc >= 3:
            i = rng.randrange(1, nc - 1)
            head[i] = -head[i - 1]
        return head + [-sum(head)]

    for kind in (
        "v_{Nc-1} = 0",
        "S_i = 0 for some 1 <= i <= Nc-1",
        "a zero move v_j = 0",
        "two equal partial sums S_i = S_j",
    ):
        vs = point(kind)
        A = w_matrix(vs, n)
        lower = exact_rank(A[:-1])
        full = exact_rank(A)
        families[kind] = {"v": [str(x) for x in vs], "s_n row in span of s_2..s_{n-1} rows": full == lower}
    return families


def _necessary_extra_seconds(n: int, ncs) -> float:
    """The moment-form checks and the degenerate families, beyond the rows (conservative)."""
    return sum(0.01 + 3e-5 * n * n * nc * (1 + nc // 4) + 8e-5 * n * n * nc * nc for nc in ncs) + 0.02 * n * n


@estimate("P1-necessary")
def _estimate_necessary(ctx: Context) -> float:
    ncs = list(range(1, ctx.n))
    return _necessary_extra_seconds(ctx.n, ncs) + sum(row_estimate_seconds(ctx.n, nc) for nc in ncs)


@estimate("P1-sufficient")
def _estimate_sufficient(ctx: Context) -> float:
    return sum(row_estimate_seconds(ctx.n, nc) for nc in (ctx.n, ctx.n + 1))


@check("P1-necessary")
def check_p1_necessary(ctx: Context) -> Claim:
    """Nc <= n-1 => s not surjective."""
    n = ctx.n
    ncs = list(range(1, n))
    rows = _rows(ctx, ncs, _necessary_extra_seconds(n, ncs)) if ncs else {}
    per_nc = {}
    onto = []
    undecided = []
    strengths = set()
    for nc, row in rows.items():
        cert = certificate_json(row.certificate)
        entry = {
            "jacobian_rank": row.jacobian_rank,
            "hardest_reachable": row.hardest_reachable,
            "surjective": row.surjective,
            "kind": cert["kind"],
            "strength": cert.get("strength"),
        }
        if "nullstellensatz" in cert:
            ns = cert["nullstellensatz"]
            entry["nullstellensatz"] = {k: ns[k] for k in ("route", "strength", "holds", "expanded_to_zero") if k in ns}
            entry["nullstellensatz"]["evidence"] = ns.get("check")
            if "sympy_route" in ns:
                entry["nullstellensatz"]["sympy_route"] = ns["sympy_route"]
            if ns.get("cofactors") is not None:
                entry["nullstellensatz_cofactors"] = ns["cofactors"]
            entry["nullstellensatz_expanded_to_zero"] = ns.get("expanded_to_zero")
            if "groebner_basis" in cert:
                entry["groebner_basis"] = cert["groebner_basis"]
                entry["groebner_basis_f5b"] = cert.get("groebner_basis_f5b")
            else:
                entry["groebner"] = cert.get("groebner")
            entry["degenerate_families"] = _degenerate_families(n, nc, ctx.rng(f"P1-degenerate:{nc}"))
        elif row.witness is not None:
            entry["witness"] = row.witness
            entry["certificate"] = cert
        per_nc[str(nc)] = entry
        if row.surjective is True:
            onto.append(nc)
        elif row.surjective is None or cert.get("strength") is None:
            undecided.append(nc)
        else:
            strengths.add(cert["strength"])
    general = {
        "moment_form (s_k = -1/(k-1)! sum_j w_j Delta_j[(X-x)^(k-1)])": all(moment_identity_holds(n, nc) for nc in ncs),
        "group law in generating-function form": generating_function_holds(n),
    }
    exact_ncs = [nc for nc in ncs if per_nc[str(nc)].get("strength") == "exact"]
    prob_ncs = [nc for nc in ncs if per_nc[str(nc)].get("strength") == "probabilistic"]
    gb_ncs = [nc for nc in ncs if "groebner_basis" in per_nc[str(nc)]]
    rows_strength = "probabilistic" if "probabilistic" in strengths else "exact"
    steps = check_steps()
    proof_steps = {k: steps[k] for k in NECESSITY_STEPS}
    proof_ok = all(proof_steps.values())
    rows_ok = not onto and not undecided and bool(ncs)
    if onto:
        status, strength = "fails", "exact"
        summary = (
            f"n = {n}: Nc = {onto} < n already reaches every target (exact witness); "
            "the claim holds only for n >= 3 (the argument for every n needs n >= 3: its step 'one move, n >= 3')"
        )
    elif undecided or not ncs:
        status, strength = "unresolved", None
        summary = f"n = {n}: undecided for Nc = {undecided}"
    else:
        parts = []
        if exact_ncs:
            parts.append(f"s_n = sum c_k s_k (node polynomial) expanded to 0 in Q[Y, w] for Nc = {exact_ncs}")
        if prob_ncs:
            worst = max(per_nc[str(nc)]["nullstellensatz"]["evidence"]["error_bound"] for nc in prob_ncs)
            parts.append(
                f"holds at exact random points for Nc = {prob_ncs} (Schwartz-Zippel error <= {worst:.1e} each)"
            )
        if gb_ncs:
            parts.append(f"GB(s_1..s_{{n-1}}, s_n - 1) = {{1}} (Buchberger and F5B) for Nc = {gb_ncs}")
        else:
            parts.append(f"Groebner route skipped (n > {GROEBNER_MAX_N})")
        rows_words = (
            f"n = {n}: e_n is unreachable for every Nc = 1..{n - 1}, degenerate controls included: " + "; ".join(parts)
        )
        status = "holds" if proof_ok else "unresolved"
        strength = "proof" if proof_ok else None
        summary = (
            f"every n >= 3, every Nc <= n - 1: the node-polynomial argument, its {len(proof_steps)} identities "
            f"checked in symbols ({sum(proof_steps.values())} hold); confirmed for this n by its certificates "
            f"({rows_strength}): {rows_words}"
        )
    return Claim(
        id="P1-necessary",
        ref="Proposition 1 and Remark 1 (necessity); Appendix (A.33)",
        statement=STATEMENT,
        reading="necessity: for every Nc <= n-1 = p the endpoint map s of Nc held moves (Te = 1) is not onto; "
        "shown by the hardest target e_n = (0,...,0,1) having no preimage in C^(2 Nc)",
        status=status,
        strength=strength,
        scope="continuum",
        scope_words="'for any (2,n) chained system', 'generically requires': every n and every control sequence",
        method="proof for every n >= 3: the node-polynomial argument of paper_checks.proposition1_proof, each identity "
        "checked by sympy in symbols (n, k, m, Nc symbolic), the rest counting and linearity; confirmed for this n by "
        "the "
        "Nullstellensatz identity s_n = sum_k c_k s_k with closed-form cofactors from the node polynomial, "
        "s from the group law: expanded in python-flint over Q[Y_0..Y_(Nc-1), w] (Y_j = s_1 - S_j) where it fits, "
        "else at exact random integer points (Schwartz-Zippel); for small sizes also derived in sympy (c_1 by exact "
        "division) and expanded; exact Groebner bases over QQ (buchberger, recomputed by f5b) for n <= "
        f"{GROEBNER_MAX_N}; "
        "generic Jacobian rank at an exact point",
        sizes={
            "n": n,
            "Nc": ncs,
            "Nc_exact": exact_ncs,
            "Nc_probabilistic": prob_ncs,
            "Nc_groebner": gb_ncs,
            "proof_covers": "every n >= 3 and every Nc <= n - 1",
        },
        evidence={
            "summary": summary,
            "proof": {
                "steps": {k: {"says": STEPS[k], "holds": v} for k, v in proof_steps.items()},
                "argument": "paper_checks.proposition1_proof (its docstring: steps 1-5)",
                "all_hold": proof_ok,
                "confirmed_by_this_n": rows_ok,
                "rows_strength": rows_strength,
            },
            "per_nc": per_nc,
            "degenerate_cases": "covered without case split: the Nullstellensatz identity is a polynomial identity "
            "valid at every (complex) point, so every control sequence (v_{Nc-1} = 0, vanishing or equal partial sums, "
            "zero moves) is excluded; so does a Groebner basis {1} where computed; "
            "per_nc[..]['degenerate_families'] replays one exact point of each family",
            "general_argument_checks": general,
            "rank_note": RANK_EXPLANATION,
            "random_points": {
                "seed": ctx.seed,
                "streams": f"random.Random('{ctx.seed}:P1:<Nc>') per row; the row draws the 64-bit seed of its points "
                "(per_nc[Nc]['nullstellensatz']['evidence']['seed'], replay in its 'replay')",
                "points_per_row": {
                    str(nc): per_nc[str(nc)]["nullstellensatz"]["evidence"]["points"] for nc in prob_ncs
                },
                "schwartz_zippel": {
                    str(nc): per_nc[str(nc)]["nullstellensatz"]["evidence"]["schwartz_zippel"] for nc in prob_ncs
                },
                "bounds": [_bound_record(nc, per_nc[str(nc)]["nullstellensatz"]["evidence"]) for nc in prob_ncs],
            }
            if prob_ncs
            else None,
            "not_covered": "n = 2 (the system is holonomic there: one move is onto); Nc >= n is P1-sufficient"
            + (
                f"; for this n and Nc = {prob_ncs} the confirming identity is checked at random points only"
                if prob_ncs
                else ""
            ),
        },
    )


@check("P1-sufficient")
def check_p1_sufficient(ctx: Context) -> Claim:
    """Nc = n => s surjective."""
    n = ctx.n
    rows = _rows(ctx, [n, n + 1])
    row = rows[n]
    extra = rows[n + 1]
    wit = row.witness
    replayed = False
    if wit is not None:
        vs = [Fraction(x) for x in wit["v"]]
        ws = [Fraction(x) for x in wit["w"]]
        replayed = endpoint(vs, ws, n=n) == hardest_target(n)
    steps = check_steps()
    proof_steps = {k: steps[k] for k in SUFFICIENCY_STEPS}
    proof_ok = all(proof_steps.values())
    strength: str | None = "exact"
    if row.surjective is True and replayed:
        cert = certificate_json(row.certificate)
        rows_words = (
            f"n = {n}, Nc = n: A(v) has rank n-1 at v0 = {cert['sum0']['v']} (sum 0, minor "
            f"{cert['sum0']['minor']['det']}) "
            f"and v1 = {cert['sum1']['v']} (sum 1, minor {cert['sum1']['minor']['det']}); with the dilation, s is "
            "onto; "
            f"e_n reached exactly by v = {wit['v']}, w = {wit['w']}"
        )
        status = "holds" if proof_ok else "unresolved"
        strength = "proof" if proof_ok else None
        summary = (
            f"every n: with v = (a, ..., a, s_1 - (n-1) a) the n nodes are distinct, so w -> (s_2..s_n) is onto "
            f"(the moment form: its {len(proof_steps)} identities checked in symbols, {sum(proof_steps.values())} "
            f"hold); confirmed for this n (exact): {rows_words}"
        )
    elif row.surjective is False:
        status = "fails"
        summary = f"n = {n}: Nc = n does not reach e_n (Groebner basis {{1}})"
    else:
        status = "unresolved"
        summary = f"n = {n}: no surjectivity certificate found for Nc = n"
    return Claim(
        id="P1-sufficient",
        ref="Proposition 1 and Remark 1 (sufficiency); Appendix, step 4",
        statement=STATEMENT,
        reading="sufficiency: with Nc = n = p + 1 held moves (Te = 1) the endpoint map s is onto R^n (so, by left "
        "invariance, every initial configuration is steered to every final one)",
        status=status,
        strength=strength,
        scope="continuum",
        scope_words="'sufficient ... condition', 'arbitrary initial and final configurations': every target",
        method="proof for every n: the moment form and the distinct nodes of v = (a, ..., a, s_1 - (n-1) a) "
        "(paper_checks.proposition1_proof, step 6, each identity checked by sympy in symbols); confirmed for this n: "
        "s is linear in w for fixed v: exact rank n-1 of A(v) (nonzero maximal minor, python-flint fmpq_mat) "
        "at witnesses v with sum 0 and sum 1; homogeneity of s_k in v from the dilation automorphism of the group "
        "law, checked in Q[l, x, y, v, w] (it covers every s_1 and every Nc); e_n witness replayed with the group law "
        "(A.16)",
        sizes={"n": n, "Nc": [n, n + 1], "proof_covers": "every n >= 2, Nc = n"},
        evidence={
            "summary": summary,
            "proof": {
                "steps": {k: {"says": STEPS[k], "holds": v} for k, v in proof_steps.items()},
                "argument": "paper_checks.proposition1_proof (its docstring: steps 1-4 and 6)",
                "all_hold": proof_ok,
            },
            "certificate": certificate_json(row.certificate),
            "witness": wit,
            "jacobian_rank": row.jacobian_rank,
            "nc_plus_one": {"surjective": extra.surjective, "witness": extra.witness},
            "rank_note": RANK_EXPLANATION,
            "not_covered": "Nc > n (more moves: pad with zero moves); the per-n certificates are for this n only",
        },
    )
