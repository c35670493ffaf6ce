"""The errata page: every claim whose verdict is ``fails`` or ``corrected`` in a claims run.

Nothing here is written by hand: the printed statement, the formula that holds and the
counterexample all come from the claims' JSON (the same runs as the claims page).
"""

from __future__ import annotations

from gen_claims import claims_by_n, claims_run, format_sizes, parts_table, printed_math, verdicts_by_n
from render import escape, evidence_table, heading, label, list_table, raw_json, slug, statement_text, text_with_math

#: Evidence keys that carry a counterexample or a witness, shown first.
COUNTER_KEYS = ("counterexample", "counter", "witness", "point", "mismatch", "example")


def runs(config):
    return [claims_run(n) for n in config.engine_pages_claims_n]


def _counter_items(evidence: dict) -> list[tuple[str, object]]:
    items = [
        (k, v)
        for k, v in evidence.items()
        if k not in ("summary", "traceback") and any(word in k.lower() for word in COUNTER_KEYS)
    ]
    return items


def render(config, context):
    data = claims_by_n(config, context)
    errata: dict[str, dict[int, dict]] = {}
    for n, d in data.items():
        for c in d["claims"]:
            if c["status"] in ("fails", "corrected"):
                errata.setdefault(c["id"], {})[n] = c
    ns = ", ".join(str(n) for n in data)
    out = []
    if not errata:
        out.append(f"No claim fails or needs a correction in the runs for n = {ns}.\n")
        return {"errata.rst": "\n".join(out)}
    rows = []
    for cid, per in errata.items():
        first = next(iter(per.values()))
        rows.append(
            (f":ref:`{escape(cid)} <{slug('erratum-' + cid)}>`", escape(first.get("ref", "")), verdicts_by_n(per))
        )
    out.append(f"{len(errata)} of the paper's claims fail or hold only in a corrected form in the runs for n = {ns}.\n")
    out.append(list_table(("claim", "where in the paper", "verdict"), rows, widths=(15, 55, 30)))
    for cid, per in errata.items():
        first = next(iter(per.values()))
        out.append(label(f"erratum-{cid}"))
        out.append(heading(f"{cid} — {first.get('ref', '')}", "-"))
        corr = next((c.get("correction") for c in per.values() if c.get("correction")), None)
        printed = statement_text(first.get("statement", ""))
        if first.get("statement_tex"):
            printed = printed_math(first["statement_tex"]) + "\n\n" + printed
        side = [
            ("As printed", printed),
            ("Holds instead", statement_text(corr) if corr else "no formula that holds was found (verdict *fails*)"),
        ]
        out.append(list_table(("version", "formula"), side, widths=(18, 82), classes="erratum"))
        if first.get("reading"):
            out.append(f":Reading checked: {statement_text(first['reading'])}")
        out.append(f":See also: :ref:`the full record <{slug('claim-' + cid)}>` on the claims page")
        out.append("")
        groups: list[tuple[list[int], str]] = []  # runs with the same evidence are shown once
        for n, c in per.items():
            ev = c.get("evidence") or {}
            items = _counter_items(ev)
            body = [text_with_math(ev.get("summary", "")) + "\n"]
            if ev.get("parts"):
                body.append("The parts of the sentence and their verdicts:\n")
                body.append(parts_table(c))
            if not items:
                body.append(
                    f"(No separate counterexample: the evidence above is the measurement; every "
                    f"number is in :ref:`the full record <{slug('claim-' + cid)}>`.)\n"
                )
            if items:
                body.append(evidence_table(dict(items)))
                body.append(raw_json(dict(items), "Raw JSON of the counterexample"))
            body = "\n".join(body)
            for ns, seen in groups:
                if seen == body:
                    ns.append(n)
                    break
            else:
                groups.append(([n], body))
        for ns, body in groups:
            sizes = "; ".join(format_sizes(per[n].get("sizes") or {}) for n in ns)
            out.append(f".. rubric:: Counterexample and evidence, n = {' and '.join(map(str, ns))}\n")
            out.append(f"Sizes covered: {sizes}.\n")
            out.append(body)
    return {"errata.rst": "\n".join(out)}
