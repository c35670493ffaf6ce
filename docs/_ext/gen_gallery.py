"""The gallery page: the tools run on classic driftless systems (the examples of ``verify/examples.py``).

For each example the page shows the command lines a reader can copy and what they give, run during
the build as ``python -m verify growth|horizon|chained ... --json`` (cached like every engine run):
the growth vector, the horizon profile and the chained-form test.

The page is made of *sections*: :data:`SECTIONS` lists them in page order, each a
:class:`Section` with a ``runs(example)`` (the runs it needs, possibly none) and a
``render(example, results)`` (its reStructuredText, ``""`` to leave it out for that example).
A new section (an NMPC run on the car, say) is one more :class:`Section` appended to the tuple.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass

from engine_pages import Run
from render import code_block, escape, folded, heading, label, list_table, slug, text_with_math
from verify.examples import EXAMPLES, Example


@dataclass(frozen=True)
class Section:
    """One part of each example's entry."""

    title: str
    runs: Callable[[Example], list]
    """The engine runs of this section for one example (``[]`` when it does not apply)."""
    render: Callable[[Example, dict, dict], str]
    """The reStructuredText of the section, given every result of the build and the page's context
    (``context["figures"]``: the folder of the figures); ``""``: left out."""


def tool_run(ex: Example, tool: str) -> Run:
    """The build's run of ``python -m verify TOOL`` on ``ex``, with its JSON."""
    # exit 1 of horizon / chained means something stayed undecided: a result to show, not a failure
    return Run(ex.argv(tool, json="{json}"), ok=(0, 1), timeout=900)


def _result(ex: Example, tool: str, results: dict):
    res = results[tool_run(ex, tool)]
    if not isinstance(res.json, dict):
        raise RuntimeError(f"{ex.key}: `{ex.command(tool)}` wrote no JSON")
    return res


def _command(ex: Example, tool: str, res) -> str:
    return (
        code_block("$ " + ex.command(tool), "bash")
        + f"\n(Run during this build in {res.seconds:.1f} s, exit status {res.returncode}.)\n"
    )


def _output(ex: Example, tool: str, res) -> str:
    """What the command printed, folded."""
    return folded(f"Output of {tool}", code_block(f"$ {ex.command(tool)}\n" + res.stdout, "none"))


def _tuple(values) -> str:
    return "(" + ", ".join(map(str, values)) + ")" if values else "?"


# --- growth ------------------------------------------------------------------------------------


def growth_runs(ex: Example) -> list:
    return [tool_run(ex, "growth")]


def growth_render(ex: Example, results: dict, context: dict | None = None) -> str:
    res = _result(ex, "growth", results)
    g = res.json
    out = [_command(ex, "growth", res)]
    out.append(
        f"* growth vector (dimensions of :math:`\\mathfrak g_1 \\subset \\mathfrak g_2 \\subset \\dots`, "
        f"at a generic point): **{_tuple(g['growth'])}**"
    )
    out.append(f"* degree of nonholonomy: **{g['degree'] if g['degree'] is not None else 'none'}**")
    out.append(f"* Lie algebra rank condition: **{'holds' if g['larc'] else 'fails'}**\n")
    out.append(_output(ex, "growth", res))
    return "\n".join(out)


# --- horizon profile ---------------------------------------------------------------------------


def horizon_runs(ex: Example) -> list:
    return [tool_run(ex, "horizon")]


def _target_cell(t: dict) -> str:
    cert = t.get("certificate") or {}
    witness = t.get("witness") or {}
    if t.get("reached") is True:
        return (
            f"yes ({escape(cert.get('kind') or witness.get('strength') or '?')}, "
            f"{escape(witness.get('strength') or cert.get('strength') or '?')})"
        )
    if t.get("reached") is False:
        return f"**no** ({escape(cert.get('kind') or '?')}, {escape(cert.get('strength') or '?')})"
    return "? (searched, undecided)"


def _rank_cell(row: dict) -> str:
    text = f"{row['jacobian_rank']}"
    if not (row.get("rank") or {}).get("certified", True) and row.get("rank_kind") != "numerical":
        text += " (lower bound)"
    return text


def horizon_render(ex: Example, results: dict, context: dict | None = None) -> str:
    res = _result(ex, "horizon", results)
    h = res.json
    n = len(h["vars"])
    out = [_command(ex, "horizon", res)]
    out.append(
        f"Held moves of :math:`T_e = 1` from ({escape(', '.join(f'{v}={p}' for v, p in zip(h['vars'], h['point'])))}); "
        f"flows: **{escape(h['flows']['kind'])}** ({escape(h['flows']['reason'])}).\n"
    )
    out.append(
        "Targets: " + "; ".join(f"target {k}: ({escape(', '.join(t))})" for k, t in enumerate(h["targets"], 1)) + ".\n"
    )
    headers = (
        ["Nc", f"generic rank of ∂s/∂u (n = {n})", "rank kind"]
        + [f"target {k} reached (certificate, strength)" for k in range(1, len(h["targets"]) + 1)]
        + ["time"]
    )
    rows = []
    for r in h["rows"]:
        rows.append(
            [str(r["nc"]), _rank_cell(r), escape(r["rank_kind"])]
            + [_target_cell(t) for t in r["targets"]]
            + [f"{r['seconds']:.1f} s"]
        )
    out.append(list_table(headers, rows))
    mn = h["minimal_nc"]

    def minimal(key):
        if mn.get(key) is not None:
            return f"**{mn[key]}**"
        num = mn.get(key + "_numerical")
        return "not found up to Nc = {}".format(h["rows"][-1]["nc"] if h["rows"] else "?") + (
            f" (numerically: {num})" if num else ""
        )

    out.append(f"* smallest :math:`N_c` of full rank :math:`{n}`: {minimal('full_rank')}")
    out.append(f"* smallest :math:`N_c` reaching every target, certified: {minimal('all_targets')}\n")
    if h.get("chained_n"):
        out.append(
            f"These are the rows of ``python -m verify horizon --n {h['chained_n']}`` (the "
            f":math:`(2,{h['chained_n']})` chained system at the origin; see :doc:`/reachability`).\n"
        )
    for note in h.get("notes") or []:
        out.append(f"*Note:* {escape(note)}\n")
    out.append(_output(ex, "horizon", res))
    return "\n".join(out)


# --- chained form ------------------------------------------------------------------------------


def chained_runs(ex: Example) -> list:
    return [tool_run(ex, "chained")] if ex.inputs == 2 else []


def chained_verdict(ex: Example, results: dict) -> str:
    """One cell for the overview: yes / no / undecided / not applicable."""
    if ex.inputs != 2:
        return f"not applicable: {ex.inputs} inputs"
    c = _result(ex, "chained", results).json
    return {True: "yes", False: "**no**", None: "undecided"}[c["convertible"]]


def chained_render(ex: Example, results: dict, context: dict | None = None) -> str:
    if ex.inputs != 2:
        return (
            f"Not applicable: {ex.inputs} inputs (``python -m verify chained`` tests 2-input systems "
            "against the :math:`(2,n)` chained form).\n"
        )
    res = _result(ex, "chained", results)
    c = res.json
    out = [_command(ex, "chained", res)]
    out.append(
        f"Feedback-equivalent to the :math:`(2,{c['n']})` chained form, generically: "
        f"**{chained_verdict(ex, results).strip('*')}** — {escape(c['reason'])}.\n"
    )
    failing = [k for k in c["conditions"] if k["holds"] is False]
    rows = [
        (
            "holds" if k["holds"] else ("**fails**" if k["holds"] is False else "—"),
            escape(k["where"]),
            escape(k["name"]),
            escape(k["detail"] or ""),
        )
        for k in c["conditions"]
        if not k["name"].startswith("Murray-Sastry")
    ]
    out.append(list_table(("", "where", "condition", "detail"), rows, widths=(8, 10, 45, 37)))
    ms = [k for k in c["conditions"] if k["name"].startswith("Murray-Sastry")]
    if ms:
        out.append(
            f"The Murray–Sastry conditions of the construction ({len(ms)}, "
            f"{sum(k['holds'] is False for k in ms)} failing for the fields as given; a failure there is "
            "repaired by a feedback when the flags hold) are in the output below.\n"
        )
    if failing and c["convertible"] is False:
        first = failing[0]
        out.append(f"First failing condition: *{escape(first['name'])}* ({escape(first['detail'] or '')}).\n")
    S = c.get("singular_set")
    own = [x for x in c.get("singular") or [] if "(transformation singular)" not in x]
    if S is not None:
        out.append(_singular_section(S))
    elif own:
        out.append("Singular set:\n")
        out.append("\n".join(f"* {escape(x)}" for x in own) + "\n")
    t = c.get("transform")
    if t:
        out.append(_transform_section(c, t))
    elif c.get("construction"):
        out.append(f"Transformation: {escape(c['construction'])}.\n")
    elif not ex.construct:
        out.append("No transformation was asked for (``--no-construct``).\n")
    out.append(_output(ex, "chained", res))
    return "\n".join(out)


#: Longest expression typeset whole on the page (longer ones are in the JSON).
LONGEST = 300


def _math(text: str) -> str:
    """An expression of the engine's JSON (sympy's printing, trusted: the build wrote it) as inline math."""
    import sympy as sp

    return f":math:`{sp.latex(sp.sympify(text))}`"


def _singular_section(S: dict) -> str:
    out = []
    comps = S.get("components") or []
    if not comps and not any(r["polynomials"] for r in S.get("rest") or []):
        out.append(
            "The system's singular set (where the Lie flag loses dimension): **empty** "
            + (
                "(outside where the fields are undefined: " + escape("; ".join(S["fields_undefined"])) + ")"
                if S.get("fields_undefined")
                else ""
            )
            + ".\n"
        )
    else:
        out.append(
            "The system's singular set (where the Lie flag loses dimension, so that no chained form "
            "exists near the point):\n"
        )
        rows = [
            (
                escape(x["zero_set"]),
                f"E_{x['level']}",
                escape(x["strength"]),
                escape(str(tuple(x["lie_flag_at_point"]))) if x.get("lie_flag_at_point") else "—",
                escape(x["how"]),
            )
            for x in comps
        ]
        for r in S.get("rest") or []:
            if r["polynomials"] and not r["empty"]:
                rows.append(
                    (
                        f"{len(r['polynomials'])} polynomials all = 0 (codimension ≥ 2; in the JSON)",
                        f"E_{r['level']}",
                        "exact" if r["exact"] else "contains it",
                        "—",
                        f"the {r['minors']} minors of the generators, divided by their gcd",
                    )
                )
        out.append(
            list_table(
                ("where", "member that drops", "strength", "Lie flag there", "how it was decided"),
                rows,
                widths=(26, 10, 10, 14, 40),
            )
        )
        if S.get("fields_undefined"):
            out.append("The fields are undefined where " + escape("; ".join(S["fields_undefined"])) + ".\n")
    regular = S.get("not_singular") or []
    if regular:
        out.append(
            f"Checked and not singular ({len(regular)} hypersurface(s) where an adapted basis degenerates "
            "but the flag does not): " + "; ".join(escape(x["zero_set"][:80]) for x in regular) + ".\n"
        )
    return "\n".join(out)


def _transform_section(c: dict, t: dict) -> str:
    out = [
        f"Transformation ({escape(c.get('construction') or t.get('source') or '')}): "
        ":math:`x_1 = h_1`, :math:`x_n = h_2`, :math:`x_k = L_{f_1} x_{k+1}` with :math:`f_1 = g_1 / L_{g_1} h_1`; "
        "verified exactly: "
        f"**{'yes' if t['exact'] else 'no'}**"
        + ("; regular at the point" if t.get("singular_at_point") is False else "")
        + ".\n"
    ]
    rows = []
    n = len(t["coordinates"])

    def long(e, k=None):
        size = (
            "too large to expand readably; exact in the JSON's chart forms"
            if e is None
            else f"{len(e)} characters, in the JSON"
        )
        return f":math:`L_{{f_1}} x_{{{k + 1}}}` ({size})" if k is not None and 2 <= k < n else size

    for k, e in enumerate(t["coordinates"], 1):
        rows.append((f":math:`x_{{{k}}}`", _math(e) if e is not None and len(e) <= LONGEST else long(e, k)))
    for name in ("v", "w"):
        e = t["inputs"][name]
        rows.append((f":math:`{name}`", _math(e) if e is not None and len(e) <= LONGEST else long(e)))
    for name, key in (("det dx/dz", "det_jacobian"), ("det d(v,w)/du", "det_feedback")):
        e = t[key]
        rows.append((escape(name), _math(e) if len(e) <= LONGEST else f"{len(e)} characters, in the JSON"))
    out.append(list_table(("", "expression"), rows, widths=(20, 80)))
    if t.get("singular"):
        out.append("The transformation itself is singular where " + escape("; ".join(t["singular"])) + ".\n")
    return "\n".join(out)


# --- NMPC on the model ------------------------------------------------------------------------


def nmpc_run(ex: Example) -> Run:
    return Run(ex.argv("nmpc", json="{json}") + ("--plot", "{plot}"), ok=(0,), timeout=900)


def nmpc_runs(ex: Example) -> list:
    return [nmpc_run(ex)] if ex.nmpc else []


def nmpc_render(ex: Example, results: dict, context: dict | None = None) -> str:
    if not ex.nmpc:
        return ""
    res = results[nmpc_run(ex)]
    d = res.json
    if not isinstance(d, dict) or "x" not in d:
        raise RuntimeError(f"{ex.key}: `{ex.command('nmpc')}` wrote no trajectory")
    out = [
        code_block("$ " + ex.command("nmpc"), "bash")
        + f"\n(Run during this build in {res.seconds:.1f} s, exit status {res.returncode}.)\n"
    ]
    out.append(
        f"The paper's controller (Section IV: held moves after Nc, Internal Model Control, the bounds) on "
        f"this model, Np = {d['np']}, Nc = {d['nc']}, alpha = {d['alpha']:g}; its prediction model has "
        f"*{escape(d['flows'])}* flows (:class:`liealg.flows.field_model.FieldModel`), the process is the "
        f"model's flow made accurate to about 1e-12.\n"
    )
    steps = sorted(d["residual"], key=int)
    fs = d["first_search"] or {}
    later = sorted(d["solve_ms"][1:]) or d["solve_ms"]
    rows = [
        (
            escape("‖x − target‖ after " + ", ".join(steps) + " steps"),
            ", ".join(f"{d['residual'][k]:.2e}" for k in steps),
        ),
        (
            "largest state, between samples",
            ", ".join(f"{escape(k)}: {v:.3g}" for k, v in d["max_abs_x_by_state"].items()),
        ),
        (escape("max |u|"), f"{d['max_abs_u']:.3g}"),
        ("largest bound violation", f"{d['max_violation']:.1e}"),
        ("failed solves", str(len(d["failures"]))),
        ("median solve after the first step (ms)", f"{later[len(later) // 2]:.2f}"),
        (
            "first-step search",
            f"{fs.get('starts')} starts, {fs.get('distinct_minima')} distinct minima, {fs.get('seconds', 0):.1f} s",
        ),
        (
            "states against an independent integrator",
            f"{escape(d['replay']['method'])}: largest difference {d['replay']['max_abs_difference']:.1e}",
        ),
    ]
    out.append(list_table(("", "value"), rows, widths=(40, 60)))
    figures = (context or {}).get("figures")
    if figures is not None and res.plot is not None:
        import shutil

        figures.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(res.plot, figures / f"gallery-{ex.key}-nmpc{res.plot.suffix}")
        out.append(
            f".. figure:: /_generated/fig/gallery-{ex.key}-nmpc{res.plot.suffix}\n   :width: 90%\n"
            f"   :alt: NMPC on {escape(ex.name)}\n\n   States (between samples too) and held moves of the "
            f"closed loop, drawn during this build; the dashed lines are the state bounds.\n"
        )
    # the build's figure path is not the reader's (the command shown has no --plot)
    printed = "".join(line for line in res.stdout.splitlines(True) if not line.startswith("figure written to"))
    out.append(folded("Output of nmpc", code_block(f"$ {ex.command('nmpc')}\n" + printed, "none")))
    return "\n".join(out)


#: The sections of each example, in page order (append to add one).
SECTIONS = (
    Section("Growth vector", growth_runs, growth_render),
    Section("Horizon profile", horizon_runs, horizon_render),
    Section("Chained form", chained_runs, chained_render),
    Section("NMPC on the model", nmpc_runs, nmpc_render),
)


def runs(config):
    out = []
    for ex in EXAMPLES:
        for section in SECTIONS:
            out.extend(r for r in section.runs(ex) if r not in out)
    return out


def _overview(results: dict) -> str:
    rows = []
    for ex in EXAMPLES:
        g = _result(ex, "growth", results).json
        h = _result(ex, "horizon", results).json
        mn = h["minimal_nc"]
        last = h["rows"][-1]["nc"] if h["rows"] else 0

        def cell(key, mn=mn, last=last):
            if mn.get(key) is not None:
                return str(mn[key])
            return f"> {last}" + (f" (num. {mn[key + '_numerical']})" if mn.get(key + "_numerical") else "")

        rows.append(
            (
                f":ref:`{escape(ex.name)} <gallery-{slug(ex.key)}>`",
                str(ex.dimension),
                str(ex.inputs),
                _tuple(g["growth"]),
                str(g["degree"]),
                cell("full_rank"),
                cell("all_targets"),
                chained_verdict(ex, results),
            )
        )
    return list_table(
        (
            "system",
            "n",
            "m",
            "growth vector",
            "degree of nonholonomy",
            "smallest Nc of full rank",
            "smallest Nc reaching the targets",
            "chained form",
        ),
        rows,
        widths=(24, 5, 5, 14, 10, 12, 14, 16),
    )


def render(config, context):
    """The gallery: an overview table and a list of the examples on the page itself, each example on a page
    of its own (``_generated/gallery/<key>.rst``, a document of the site)."""
    results = context["results"]
    out = [heading("Overview", "-")]
    out.append(
        "One row per example; each links to its page. *Smallest Nc reaching the targets* counts "
        'certified witnesses only (exact or validated); "> N" means not found up to the largest '
        "horizon computed.\n"
    )
    out.append(_overview(results))
    out.append(
        ".. toctree::\n   :maxdepth: 1\n   :hidden:\n\n"
        + "".join(f"   _generated/gallery/{ex.key}\n" for ex in EXAMPLES)
    )
    files = {}
    for ex in EXAMPLES:
        page = [label(f"gallery-{ex.key}"), heading(ex.name, "=")]
        page.append(text_with_math(ex.description) + "\n")
        if ex.note:
            page.append(f".. note::\n\n   {escape(ex.note)}\n")
        for section in SECTIONS:
            body = section.render(ex, results, context)
            if body.strip():
                page.append(heading(section.title, "-"))
                page.append(body)
        data = {
            tool: _result(ex, tool, results).json
            for tool in ("growth", "horizon", "chained")
            if tool != "chained" or ex.inputs == 2
        }
        if ex.nmpc:
            data["nmpc"] = results[nmpc_run(ex)].json
        files[f"gallery-{ex.key}.json"] = json.dumps(data, indent=2) + "\n"
        page.append(
            f"All the JSON of this example: :download:`gallery-{ex.key}.json "
            f"</_generated/gallery-{ex.key}.json>`. Back to the :doc:`gallery overview </gallery>`.\n"
        )
        files[f"gallery/{ex.key}.rst"] = "\n".join(page)
    files["gallery.rst"] = "\n".join(out)
    files["gallery-intro.rst"] = (
        f"The tools of the package, run on {len(EXAMPLES)} driftless systems "
        ":math:`z' = \\sum_i u_i Z_i(z)`: " + escape(example_list()) + ".\n"
    )
    return files


def example_list() -> str:
    """The examples in a sentence, from ``verify/examples.py`` (for the page's introduction)."""
    names = [ex.name[0].lower() + ex.name[1:] if ex.name.startswith(("The ", "A ")) else ex.name for ex in EXAMPLES]
    return "; ".join(names[:-1]) + "; and " + names[-1]
