"""The words that go with a row of the horizon table: what each certificate says, and what a rank shows.

The engine (:func:`liealg.chained.reachability.horizon_row`) returns data: kinds, sizes, Groebner bases and
cofactors as polynomials.  :func:`certificate_json` turns a row's certificate into the JSON record
of ``verify horizon`` and of claim P1 (the keys they have always had), adding the sentences below
and writing the polynomials as strings.
"""

from __future__ import annotations

from liealg.chained.endpoint_jacobian import JACOBIAN_PRIME

__all__ = ["RANK_EXPLANATION", "certificate_json", "row_json", "profile_row_json"]

#: The certificate kinds of :func:`liealg.chained.reachability.horizon_row`.
KINDS = ("nullstellensatz", "groebner+nullstellensatz", "full-rank-in-w", "none")
#: The certificate kinds of a target of :func:`liealg.profile.horizon.horizon_profile` that come with words.
PROFILE_KINDS = ("krawczyk", "groebner")

#: What a rank count does and does not prove (printed by ``verify horizon``).
RANK_EXPLANATION = (
    "The generic rank of ds/dnu is min(n, 2 Nc) (certified by the rank at one exact integer point, "
    "taken modulo a large prime, which is a lower bound, and the size, which is an upper bound). A rank < n (Nc < "
    "n/2) proves that "
    "s is not onto (its image has measure zero, Sard). A rank = n proves nothing about the hardest target "
    "e_n: for n/2 <= Nc <= n-1 the rank is n, the image has interior points (it even contains every "
    "target with s_1 != 0 when Nc = n-1), and yet e_n is unreachable; conversely full rank at Nc = n "
    "alone would not show that every target is reached. Hence each row carries a certificate: a "
    "Nullstellensatz identity s_n = sum c_k s_k from the node polynomial, expanded exactly (or, when too large, "
    "checked at exact random points with its Schwartz-Zippel bound), with a Groebner basis {1} as a second route "
    "where it fits (unreachable); or exact witnesses and a full-rank linear system in w (reachable, onto)."
)

ONTO_ARGUMENT = (
    "for fixed v, (s_2..s_n) = A(v) w; A(v0) (sum v0 = 0) and A(v1) (sum v1 = 1) have "
    "rank n-1 (nonzero maximal minors below); s_k is homogeneous of degree k-2 in v, so "
    "A(l v1) = diag(l^(k-2)) A(v1) keeps rank n-1 for l != 0: every target (y_1 = 0 with v0, "
    "y_1 != 0 with v = y_1 v1) is reached"
)
IDEAL = "(s_1, ..., s_{n-1}, s_n - 1) in Q[v, w]"
IDENTITY = "s_n = sum_{k<n} c_k s_k in Q[v_1..v_Nc, w_1..w_Nc], so 1 = sum c_k s_k - (s_n - 1)"
SYMPY_METHOD = (
    "c_2..c_(n-1) from the node polynomial, c_1 by exact division by s_1 in Q[v, w] (sympy), identity expanded"
)
ELIMINATED = "v_Nc = -(v_1+...+v_{Nc-1}), w_Nc = -(w_1+...+w_{Nc-1}) (from s_1, s_2)"
JACOBIAN_METHOD = {
    "mod-p": f"rank mod {JACOBIAN_PRIME} (a lower bound of the rank over Q) at an integer point",
    "exact": "exact rank over Q at an integer point",
}
KRAWCZYK_STATEMENT = (
    "with the other moves exactly as printed, exactly one solution of s(u) = target has its "
    "free controls (move, input) within {radius:g} (max-norm) of the printed values "
    "(Krawczyk operator enclosed in ball arithmetic)"
)
PROFILE_GROEBNER_IDEAL = "(s_k(u) - target_k, k = 1..n) in QQ[u]"
PROFILE_GROEBNER_STATEMENT = (
    "the basis is {1}: no complex, hence no real, control sequence of Nc moves reaches the target"
)
ONTO_OFF_S1_ZERO = (
    "every target with s_1 != 0 is reached (A(v) has rank n-1 at this v with sum v = 1; dilation v -> s_1 v)"
)


def _nullstellensatz(null: dict) -> dict:
    out = {}
    for key, value in null.items():
        if key == "formula":
            out["identity"] = IDENTITY
        if key == "sympy_route":
            if value.get("skipped") == "size":
                value = {"skipped": f"s_n has {value['terms']} terms in Q[v, w] (> {value['limit']})"}
            elif "error" not in value:
                value = {"method": SYMPY_METHOD, **value}
        elif key == "cofactors":
            value = [str(c) for c in value]
        out[key] = value
    return out


def certificate_json(cert: dict) -> dict:
    """A row's certificate as its JSON record: the engine's data plus the sentences that explain it.

    Parameters
    ----------
    cert : dict
        ``HorizonRow.certificate`` (or a copy of it).

    Returns
    -------
    dict
        A new dict with the same keys as before the engine returned data only (``"argument"``,
        ``"ideal"``, ``"identity"``, ``"eliminated"``, ``"statement"``, skipped routes in words)
        and polynomials as strings.
    """
    if cert.get("kind") in PROFILE_KINDS:
        return _profile_certificate(cert)
    if cert.get("kind") not in KINDS:  # a certificate with no words to add
        return dict(cert)
    out = {}
    for key, value in cert.items():
        if key == "nullstellensatz":
            value = _nullstellensatz(value)
        elif key in ("groebner_basis", "groebner_basis_f5b"):
            if key == "groebner_basis":
                out["eliminated"] = ELIMINATED
            value = [str(g) for g in value]
        elif key == "groebner" and value.get("skipped") == "size":
            value = {
                "skipped": f"n = {value['n']} > {value['max_n']}: the Groebner route costs about "
                f"{value['seconds']:.0f} s here (12x per n beyond 8)"
            }
        elif key == "onto_off_s1_zero":
            value = {"statement": ONTO_OFF_S1_ZERO, **value}
        out[key] = value
        if key == "kind" and value in ("nullstellensatz", "groebner+nullstellensatz"):
            out["ideal"] = IDEAL
        if key == "strength" and cert.get("kind") == "full-rank-in-w":
            out["argument"] = ONTO_ARGUMENT
    return out


def _profile_certificate(cert: dict) -> dict:
    out = {}
    for key, value in cert.items():
        out[key] = value
        if cert["kind"] == "krawczyk" and key == "free":
            out["statement"] = KRAWCZYK_STATEMENT.format(radius=cert["radius"])
        if cert["kind"] == "groebner":
            if key == "strength":
                out["ideal"] = PROFILE_GROEBNER_IDEAL
            elif key == "method":
                out["statement"] = PROFILE_GROEBNER_STATEMENT
    return out


def jacobian_json(jac: dict) -> dict:
    """A rank certificate of :func:`liealg.chained.endpoint_jacobian.generic_jacobian_rank` with its method in words."""
    out = dict(jac)
    if out.get("method") in JACOBIAN_METHOD:
        out["method"] = JACOBIAN_METHOD[out["method"]]
    return out


def row_json(row) -> dict:
    """``row.to_json()`` with its certificate as :func:`certificate_json` writes it."""
    out = row.to_json()
    out["jacobian"] = jacobian_json(row.jacobian)
    out["certificate"] = certificate_json(row.certificate)
    return out


def profile_row_json(row) -> dict:
    """``row.to_json()`` of a :class:`liealg.profile.horizon.ProfileRow`, its targets' certificates as
    :func:`certificate_json` writes them (the rows of a chained system carry ``horizon_row``'s)."""
    out = row.to_json()
    out["rank"] = jacobian_json(out["rank"])
    for target in out["targets"]:
        if target.get("certificate"):
            target["certificate"] = certificate_json(target["certificate"])
    return out
