"""The claims page: every registered check, run at build time for each n of ``engine_pages_claims_n``.

The runs are ``python -m verify --n N --json FILE`` (the public JSON interface); the page shows the
verdict, method, sizes and evidence of each claim, for each n, and offers the JSON for download.
"""

from __future__ import annotations

import json
from datetime import datetime, timezone

from engine_pages import Run
from render import (
    HIDDEN_KEYS,
    code_block,
    escape,
    evidence_table,
    folded,
    heading,
    label,
    list_table,
    literal,
    raw_json,
    slug,
    statement_text,
    text_with_math,
    value_rst,
    verdict,
)

STATUSES = ("holds", "corrected", "fails", "unresolved")
STRENGTHS = ("proof", "exact", "probabilistic", "validated", "numerical")

#: What each strength means (the legend of the claims page; the same words as paper_checks.claim).
STRENGTH_MEANING = {
    "proof": "an argument valid for every size, whose steps the engine re-checks",
    "exact": "exact computation (rational or polynomial arithmetic) for the sizes listed",
    "probabilistic": "exact arithmetic at random points; the evidence gives the points, the seed and the "
    "Schwartz–Zippel bound on a false verdict",
    "validated": "ball or interval arithmetic with rigorous error bounds",
    "numerical": "floating point without rigorous bounds (searches, simulations); a claim about a continuum "
    "is never decided on this strength alone",
}


def claims_run(n: int) -> Run:
    """The run that checks every claim for n (shared with the other pages)."""
    return Run(("--n", str(n), "--json", "{json}", "-q"), ok=(0, 1), timeout=900)


def runs(config):
    return [claims_run(n) for n in config.engine_pages_claims_n]


def claims_by_n(config, context) -> dict[int, dict]:
    """``{n: JSON of the claims run}`` in the order of ``engine_pages_claims_n``."""
    out = {}
    for n in config.engine_pages_claims_n:
        data = context["results"][claims_run(n)].json
        if not data or not data.get("claims"):
            raise RuntimeError(f"the claims run for n = {n} returned no claim")
        out[n] = data
    return out


def counts_line(data: dict) -> str:
    """``n = 5 (seed 0): 37 claims: 31 holds (20 exact, 7 probabilistic, 4 numerical), ...``."""
    parts = []
    for status in STATUSES:
        group = [c for c in data["claims"] if c["status"] == status]
        text = f"{len(group)} {verdict(status)}"
        by = [(st, sum(c.get("strength") == st for c in group)) for st in STRENGTHS]
        if group and status != "unresolved":
            text += " (" + ", ".join(f"{k} {st}" for st, k in by if k) + ")"
        parts.append(text)
    return (
        f"**n = {data['n']}** (seed {data['seed']}): {len(data['claims'])} claims: {', '.join(parts)}; "
        f"{data['seconds']:.1f} s"
    )


def printed_math(tex: str) -> str:
    """The printed formula as a displayed formula, one line per top-level clause.

    MathJax does not break lines, so the clauses the printed formula separates by ``\\qquad``,
    ``;\\quad`` or ``,\\quad`` (outside braces) are set on lines of their own.
    """
    tex = " ".join(tex.split())
    parts, depth, start, k = [], 0, 0, 0
    seps = (r";\quad", r",\qquad", r"\qquad", r",\quad")
    while k < len(tex):
        ch = tex[k]
        depth += {"{": 1, "}": -1}.get(ch, 0)
        sep = next((x for x in seps if tex.startswith(x, k)), None) if depth == 0 else None
        if sep and "\\begin" not in tex[start:k] + tex[k : k + 8]:
            parts.append(tex[start:k] + ("," if sep.startswith(",") else ";" if sep.startswith(";") else ""))
            k += len(sep)
            start = k
            continue
        k += 1
    parts.append(tex[start:])
    body = r" \\ ".join(p.strip() for p in parts if p.strip())
    if len(parts) > 1:
        body = r"\begin{gathered}" + body + r"\end{gathered}"
    return ".. math::\n\n   " + body + "\n"


def legend() -> str:
    """The strengths, one line each."""
    rows = [(verdict("holds", st).split(" ", 1)[1], escape(STRENGTH_MEANING[st])) for st in STRENGTHS]
    return list_table(("strength", "what it means"), rows, widths=(18, 82), classes="legend")


def one_size(per_n: dict[int, dict]) -> bool:
    """Whether every run checked the same sizes (a claim that always runs at n = 5, say)."""

    def key(c):
        sizes = {k: v for k, v in (c.get("sizes") or {}).items() if k != "n_asked"}
        return json.dumps(sizes, sort_keys=True, default=str), c["status"], c.get("strength")

    return (
        len(per_n) > 1
        and len({key(c) for c in per_n.values()}) == 1
        and all("n_asked" in (c.get("sizes") or {}) for c in per_n.values())
    )


def format_sizes(sizes: dict) -> str:
    parts = []
    for key, value in sizes.items():
        if (
            isinstance(value, list)
            and value
            and all(isinstance(v, int) for v in value)
            and value == list(range(value[0], value[0] + len(value)))
            and len(value) > 2
        ):
            value = f"{value[0]}..{value[-1]}"
        elif isinstance(value, list):
            value = ", ".join(str(v) for v in value)
        parts.append(f"{key} = {value}")
    return escape("; ".join(parts)) if parts else ""


def value_cell(value) -> str:
    """An evidence value as a reader's table cell (numbers formatted, vectors typeset): :func:`render.value_rst`."""
    return value_rst(value)


def parts_table(claim: dict) -> str:
    """The parts of a claim (``evidence["parts"]``): what each asserts, its verdict and the line its numbers make.

    The claim's verdict is their conjunction (:func:`paper_checks.claim.compose`); parts whose name
    starts with ``instead:`` check what holds instead.
    """
    parts = (claim.get("evidence") or {}).get("parts") or []
    if not parts:
        return ""

    def computed(p):
        if p.get("summary"):
            return text_with_math(p["summary"])
        numbers = p.get("numbers") or {}
        return value_rst(numbers) if numbers else ""

    rows = [
        (literal(p["name"]), text_with_math(p.get("asserts", "")), verdict(p["status"], p.get("strength")), computed(p))
        for p in parts
    ]
    return list_table(("part", "asserts", "verdict", "computed"), rows, widths=(14, 36, 14, 36), classes="claim-parts")


def evidence_rst(claim: dict) -> str:
    """The evidence as a table (one row per key, structured values rendered generically), its raw
    JSON folded below, and a traceback when the check crashed."""
    ev = dict(claim.get("evidence") or {})
    ev.pop("summary", None)
    ev.pop("parts", None)  # shown as the table of parts
    tb = ev.pop("traceback", None)
    shown = {k: v for k, v in ev.items() if k not in HIDDEN_KEYS}
    out = []
    if shown:
        out.append(evidence_table(shown))
        out.append(raw_json(shown, "Raw JSON of this evidence"))
    if tb:
        out.append(".. rubric:: Traceback\n\n" + code_block(tb, "pytb"))
    return "\n".join(out)


def claim_section(cid: str, per_n: dict[int, dict], level: str = "-", prefix: str = "claim") -> str:
    """One claim's record for each n; ``level`` is the heading underline, ``prefix`` the label's."""
    first = next(iter(per_n.values()))
    out = [label(f"{prefix}-{cid}"), heading(f"{cid} — {first['ref']}" if first.get("ref") else cid, level)]
    fields = [
        ("As printed", statement_text(first.get("statement", ""))),
        ("Reading checked", statement_text(first.get("reading", ""))),
    ]
    if first.get("statement_tex"):
        fields.insert(1, ("Printed formula", printed_math(first["statement_tex"])))
    for key, name in (("correction", "Holds instead"), ("method", "Method")):
        groups: dict[str, list[int]] = {}
        for n, c in per_n.items():
            if c.get(key):
                groups.setdefault(c[key], []).append(n)
        for text, ns in groups.items():
            suffix = "" if len(groups) == 1 else f" (n = {', '.join(map(str, ns))})"
            fields.append((name + suffix, statement_text(text) if key == "correction" else text_with_math(text)))
    scope = first.get("scope")
    if scope:
        fields.append(
            (
                "Quantifies over",
                (
                    "one given computation: it may be decided on numerical evidence"
                    if scope == "instance"
                    else "a continuum: it is decided only on a proof, exact, "
                    "probabilistic or validated check, never on numerics alone"
                )
                + (f" (set by the paper's words {escape(first['scope_words'])})" if first.get("scope_words") else ""),
            )
        )
    for name, body in fields:
        if body and "\n" in body.strip():  # a directive (a displayed formula) goes on its own lines
            out.append(
                f":{name}:\n\n" + "\n".join(("   " + l) if l.strip() else "" for l in body.strip().splitlines()) + "\n"
            )
        elif body:
            out.append(f":{name}: {body}")
    out.append("")
    fixed = one_size(per_n)
    if fixed:
        n0 = next(iter(per_n))
        per_n = {n0: per_n[n0]}
        out.append(
            f"This claim is about one given size, so every run checks the same thing "
            f"(sizes: {format_sizes({k: v for k, v in (per_n[n0].get('sizes') or {}).items() if k != 'n_asked'})}); "
            f"it is shown once.\n"
        )
    rows = []
    for n, claim in per_n.items():
        rows.append(
            (
                str(n) if not fixed else "any",
                verdict(claim["status"], claim.get("strength")),
                format_sizes({k: v for k, v in (claim.get("sizes") or {}).items() if k != "n_asked"}),
                f"{claim.get('seconds', 0):.2f} s",
                text_with_math(claim.get("evidence", {}).get("summary", "")),
            )
        )
    out.append(
        list_table(
            ("run --n", "verdict", "sizes covered", "time", "evidence (summary)"),
            rows,
            widths=(6, 14, 20, 8, 52),
            classes="claim-runs",
        )
    )
    shown_parts: list[str] = []
    for n, claim in per_n.items():
        table = parts_table(claim)
        if table and table not in shown_parts:
            shown_parts.append(table)
            which = "" if len(per_n) == 1 else f" (run for n = {n})"
            out.append(f"The sentence asserts several things; the verdict is their conjunction{which}:\n")
            out.append(table)
    groups: list[tuple[list[int], str]] = []  # runs with the same evidence are shown once
    for n, claim in per_n.items():
        body = evidence_rst(claim)
        if not body:
            continue
        for ns, seen in groups:
            if seen == body:
                ns.append(n)
                break
        else:
            groups.append(([n], body))
    for ns, body in groups:
        which = "" if fixed else f" of the run for n = {' and '.join(map(str, ns))}"
        out.append(folded(f"Evidence{which} (click to open; the full record is in the JSON download)", body))
    return "\n".join(out) + "\n"


def verdicts_by_n(per: dict[int, dict]) -> str:
    """``corrected (n = 5, 7)``, or one badge per verdict when they differ between the runs."""
    if one_size(per):
        c = next(iter(per.values()))
        return f"{verdict(c['status'], c.get('strength'))} (one size)"
    by_status: dict[tuple, list[int]] = {}
    for n, c in per.items():
        by_status.setdefault((c["status"], c.get("strength")), []).append(n)
    return "; ".join(f"{verdict(*st)} (n = {', '.join(map(str, ns))})" for st, ns in by_status.items())


def summary(data: dict[int, dict]) -> str:
    """The front page's *at a glance*: verdict counts per n and the claims that are not ``holds``."""
    out = ["\n".join(f"* {counts_line(d)}" for d in data.values()) + "\n"]
    flagged: dict[str, dict[int, dict]] = {}
    for n, d in data.items():
        for c in d["claims"]:
            if c["status"] != "holds":
                flagged.setdefault(c["id"], {})[n] = c
    if flagged:
        rows = []
        for cid, per in flagged.items():
            first = next(iter(per.values()))
            statuses = verdicts_by_n(per)
            rows.append(
                (
                    f":ref:`{escape(cid)} <{slug('claim-' + cid)}>`",
                    statuses,
                    text_with_math(first.get("evidence", {}).get("summary", "")),
                )
            )
        out.append(list_table(("claim", "verdict", "evidence (summary)"), rows, widths=(14, 30, 56)))
    return "\n".join(out)


#: The parts of the paper the claims pages follow: ``(page key, title)``.
PARTS = (
    ("section-2", "Section II: the chained system and the car"),
    ("appendix", "The Appendix: the endpoint map and the proof, (A.16)–(A.33)"),
    ("proposition-1", "Proposition 1: the control horizon"),
    ("remarks", "Remarks 3 and 4"),
    ("simulations", "Sections IV–V: the NMPC and its simulations"),
)


def part_of(claim_id: str) -> str:
    """The page of a claim, from its id (the ids name the paper's equations, remarks and simulations)."""
    if claim_id in ("D2", "E1"):
        return "section-2"
    if claim_id.startswith("P1"):
        return "proposition-1"
    if claim_id.startswith(("R3", "R4")):
        return "remarks"
    if claim_id.startswith(("S", "IV")):
        return "simulations"
    return "appendix"


def render(config, context):
    data = claims_by_n(config, context)
    ids: list[str] = []
    for d in data.values():
        for c in d["claims"]:
            if c["id"] not in ids:
                ids.append(c["id"])
    machine = context["machine"]
    stamp = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    out = [
        f"Generated {stamp} by running every registered check on {escape(machine['cpu'])} "
        f"({machine['cores']} cores, Python {machine['python']}). Downloads: "
        + ", ".join(f":download:`n = {n} </_generated/claims-n{n}.json>`" for n in data)
        + ".\n"
    ]
    out.append("\n".join(f"* {counts_line(d)}" for d in data.values()) + "\n")
    out.append("Each verdict carries its strength, how sure it is:\n")
    out.append(legend())
    out.append(heading("Overview", "-"))
    rows = []
    for cid in ids:
        per = {n: next((c for c in d["claims"] if c["id"] == cid), None) for n, d in data.items()}
        some = next(c for c in per.values() if c)
        done = {n: c for n, c in per.items() if c}
        if one_size(done) and len(done) == len(per):
            cells = [verdict(some["status"], some.get("strength")) + " (one size)"] + ["same run"] * (len(per) - 1)
        else:
            cells = [verdict(c["status"], c.get("strength")) if c else "not run" for c in per.values()]
        rows.append([f":ref:`{escape(cid)} <{slug('claim-' + cid)}>`", escape(some.get("ref", ""))] + cells)
    out.append(
        list_table(
            ["claim", "where in the paper"] + [f"n = {n}" for n in data], rows, widths=[14, 40] + [23] * len(data)
        )
    )
    # the records themselves, one page per part of the paper (a single page would be too long to read)
    files = {"claims.rst": "", "summary.rst": summary(data)}
    groups: dict = {}
    for cid in ids:
        groups.setdefault(part_of(cid), []).append(cid)
    out.append("The records, by part of the paper:\n")
    out.append(
        ".. toctree::\n   :maxdepth: 1\n\n"
        + "".join(f"   _generated/claims/{key}\n" for key, _ in PARTS if key in groups)
    )
    for key, title in PARTS:
        if key not in groups:
            continue
        page = [
            heading(title, "="),
            "The claims of this part, as on the :doc:`overview </claims>`; the "
            "verdicts' strengths are explained there.\n",
        ]
        for cid in groups[key]:
            per = {n: c for n, d in data.items() for c in d["claims"] if c["id"] == cid}
            page.append(claim_section(cid, per))
        files[f"claims/{key}.rst"] = "\n".join(page)
    files["claims.rst"] = "\n".join(out)
    for n, d in data.items():
        files[f"claims-n{n}.json"] = json.dumps(d, indent=2) + "\n"
    return files
