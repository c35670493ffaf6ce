"""The NMPC page: the four simulations of Section V, the horizon sweep and the NMPC claims.

Runs ``python -m verify nmpc --sim K --plot FIG --json FILE`` for K = 1..4 (figures like the
paper's Fig. 2).  The sweep over the control horizon, the residual floor and the claims ``S1`` …
``S4``, ``S1-short``, ``R4``, ``IV.6`` come from the evidence of the claims run at n = 5 (the
same closed loops the verdicts were decided on).
"""

from __future__ import annotations

import shutil

from engine_pages import Run
from gen_claims import claim_section, claims_by_n, claims_run
from liealg.nmpc import paper_settings
from paper_checks.simulations import CONVERGED
from render import escape, heading, list_table, text_with_math, verdict

SIMS = (1, 2, 3, 4)
NMPC_CLAIMS = ("S1", "S2", "S3", "S4", "S1-short", "R4", "IV.6", "IV.6-floor")


def sim_run(k: int) -> Run:
    return Run(("nmpc", "--sim", str(k), "--plot", "{plot}", "--json", "{json}"), ok=(0,), timeout=600)


#: The sweeps shown on the page (serial engine: the rows are the same on every engine, and the
#: build needs no cluster): random initial states of simulation 1, and a grid for simulation 2.
SWEEPS = {
    "sim1": ("sweep", "--sim", "1", "--nc", "2,3,4,5,6", "--x0-random", "12", "--seed", "0", "--steps", "20"),
    "sim2-grid": ("sweep", "--sim", "2", "--nc", "3,4,5", "--x0-grid", "x3=-1:1:5,x5=-1:1:5", "--steps", "20"),
}


def sweep_run(name: str) -> Run:
    return Run(
        SWEEPS[name] + ("--engine", "serial", "-q", "--plot", "{plot}", "--json", "{json}"), ok=(0,), timeout=1200
    )


def runs(config):
    return [sim_run(k) for k in SIMS] + [claims_run(5)] + [sweep_run(name) for name in SWEEPS]


def sweep_section(results, figures) -> str:
    """The sweeps: the figure of each and, per Nc, how many initial states reach the target and how fast."""
    out = []
    for name in SWEEPS:
        res = results[sweep_run(name)]
        data = res.json
        if not data or not data.get("rows"):
            raise RuntimeError(f"the sweep {name} returned no row")
        shutil.copyfile(res.plot, figures / f"sweep-{name}{res.plot.suffix}")
        shown = " ".join(a for a in res.run.shown().split() if a not in ("-q",))
        out.append(f"``{escape(shown)}``\n")
        rows = []
        for nc in data["grid"]["nc"]:
            mine = [r for r in data["rows"] if r["nc"] == nc]
            steps = [r["steps_to_reach"] for r in mine if r["steps_to_reach"] is not None]
            rows.append(
                (
                    str(nc),
                    f"{len(steps)} of {len(mine)}",
                    f"{min(steps)}–{max(steps)}" if steps else "—",
                    _num(_median(steps)) if steps else "—",
                    str(sum(r["failures"] for r in mine)),
                    _num(max(r["max_violation"] for r in mine)),
                )
            )
        out.append(
            list_table(
                (
                    "Nc",
                    f"states reaching {data['reach']:g}",
                    "steps (range)",
                    "steps (median)",
                    "failed solves",
                    "max violation",
                ),
                rows,
                title=f"simulation {data['sim']}: {data['jobs']} closed loops of {data['steps']} steps",
                classes="numbers",
            )
        )
        out.append(
            f".. figure:: /_generated/fig/sweep-{name}{res.plot.suffix}\n   :width: 90%\n   :alt: sweep {name}\n\n"
            f"   Steps until :math:`\\|x\\|` stays below :math:`{data['reach']:g}`, drawn during this build "
            f"from the rows above (a cross or the top line: not reached).\n"
        )
    return "\n".join(out)


def _num(x, digits=3) -> str:
    if x is None:
        return "—"
    if isinstance(x, (int, float)):
        return f"{x:.{digits}g}" if abs(x) >= 1e-3 or x == 0 else f"{x:.2e}"
    return escape(str(x))


def _median(values):
    values = sorted(v for v in values if v is not None)
    if not values:
        return None
    mid = len(values) // 2
    return values[mid] if len(values) % 2 else (values[mid - 1] + values[mid]) / 2


def _norm(x) -> float:
    return sum(c * c for c in x) ** 0.5


def shapes_section(results, claims) -> str:
    """What this build's four closed loops do against the paper's Fig. 2, each sentence from the runs."""
    out = [heading("Shapes against the paper's Fig. 2", "-")]
    out.append(
        "Read with the figures; every statement below is computed from the runs above (``nmpc --sim K``) and "
        "from the claims' records.\n"
    )
    items = []
    for k in SIMS:
        data = results[sim_run(k)].json
        xs, us = data["x"], data["u"]
        steps = next((i for i, x in enumerate(xs) if _norm(x) <= CONVERGED), None)
        x1 = [x[0] for x in xs[:11]]
        ext = max(x1, key=abs)
        ax = _need(claims, f"S{k}")["evidence"]["fig2_axis_ranges_paper"]
        inside = ax["states"][0] <= min(min(r) for r in xs[:11]) and max(max(r) for r in xs[:11]) <= ax["states"][1]
        bound = (paper_settings(k).u_max or (None,))[0]
        umax = max(abs(c) for u in us for c in u)
        sat = f"; its largest control is {_num(umax)}" + (f" (the bound {_num(bound)})" if bound else "")
        items.append(
            f"**Simulation {k}.** The residual first falls below {CONVERGED:g} after "
            f"{steps if steps is not None else 'more than ' + str(len(xs) - 1)} samples (the paper's panels span "
            f"10 s); x₁ goes furthest to {_num(ext)} within the first 10 samples; the states "
            f"{'stay inside' if inside else 'leave'} the paper's axis range [{ax['states'][0]}, {ax['states'][1]}]"
            f"{sat}."
        )
    s2 = next(
        (p for p in (_need(claims, "S2")["evidence"].get("parts") or []) if p["name"] == "state_amplitude_greater"),
        None,
    )
    if s2:
        items.append(
            f"**The paper's remark on simulation 2** (a greater state amplitude than simulation 1): "
            f"{verdict(s2['status'], s2.get('strength'))}, {escape(s2['summary'])} (claim S2)."
        )
    out.append("\n".join(f"* {i}" for i in items) + "\n")
    out.append(
        "The system (6) has the symmetry :math:`(v, w) \\mapsto (-v, -w)`, "
        ":math:`x \\mapsto (-x_1, -x_2, x_3, -x_4, x_5)`, which fixes the start :math:`e_5` and the target, so "
        "every optimal manoeuvre has a mirror image with the same cost: the sign of :math:`x_1` above says which of "
        "the two this build's first-step search found.\n"
    )
    return "\n".join(out)


def _claims5(config, context) -> dict:
    data = claims_by_n(config, context)
    if 5 not in data:
        raise RuntimeError("the NMPC page needs the claims run at n = 5 (engine_pages_claims_n)")
    return {c["id"]: c for c in data[5]["claims"]}


def _need(claims: dict, cid: str) -> dict:
    if cid not in claims:
        raise RuntimeError(f"claim {cid} is not registered: the NMPC page cannot show it")
    return claims[cid]


def render(config, context):
    results = context["results"]
    figures = context["figures"]
    figures.mkdir(parents=True, exist_ok=True)
    claims = _claims5(config, context)
    out = [heading("The four simulations", "-")]
    out.append(
        "Each row is one run of ``python -m verify nmpc --sim K`` (the paper's settings, 40 steps "
        "unless the tool's default says otherwise); :math:`\\|x\\|` is the Euclidean norm of the "
        "state, the target being the origin.\n"
    )
    rows = []
    for k in SIMS:
        res = results[sim_run(k)]
        data = res.json
        if not data or "x" not in data:
            raise RuntimeError(f"nmpc --sim {k} returned no trajectory")
        shutil.copyfile(res.plot, figures / f"nmpc-sim{k}{res.plot.suffix}")
        resid = data.get("residual") or {}
        fails = data.get("failures")
        rows.append(
            (
                str(k),
                str(data.get("nc")),
                str(data.get("np")),
                *(_num(resid.get(s)) for s in ("10", "20", "40")),
                _num(data.get("max_abs_u")),
                _num(data.get("max_abs_x")),
                _num(data.get("max_violation")),
                _num(_median(data.get("solve_ms") or [])),
                str(len(fails)) if isinstance(fails, list) else escape(str(fails)),
            )
        )
    out.append(
        list_table(
            (
                "sim",
                "Nc",
                "Np",
                "‖x‖ after 10",
                "after 20",
                "after 40",
                escape("max |u|"),
                escape("max |x|"),
                "max violation",
                "median solve (ms)",
                "failed solves",
            ),
            rows,
            classes="numbers",
        )
    )
    for k in SIMS:
        res = results[sim_run(k)]
        out.append(heading(f"Simulation {k}", "~"))
        out.append(f"``{escape(res.run.shown())}``\n")
        out.append(
            f".. figure:: /_generated/fig/nmpc-sim{k}{res.plot.suffix}\n   :width: 90%\n   :alt: simulation {k}\n\n"
            f"   States and controls of simulation {k} against time, drawn during this build.\n"
        )
    # --- against the paper's figure ------------------------------------------------------------
    out.append(heading("Against the paper's Fig. 2", "-"))
    out.append(
        "The paper's panels span 0–10 s; the vertical axis range of each panel (its tick labels, "
        "recorded in the claims' evidence as ``fig2_axis_ranges_paper``) bounds what the paper's "
        "states and controls did. Beside them, the range of this controller's samples over the "
        "same 10 s (states at the sampling instants, controls as applied).\n"
    )
    rows = []
    for k in SIMS:
        data = results[sim_run(k)].json
        ax = _need(claims, f"S{k}")["evidence"].get("fig2_axis_ranges_paper")
        if not ax:
            raise RuntimeError(f"claim S{k} has no fig2_axis_ranges_paper in its evidence")
        xs, us = data["x"][:11], data["u"][:10]
        xlo, xhi = min(min(r) for r in xs), max(max(r) for r in xs)
        ulo, uhi = min(min(r) for r in us), max(max(r) for r in us)
        inside_x = ax["states"][0] <= xlo and xhi <= ax["states"][1]
        inside_u = ax["controls"][0] <= ulo and uhi <= ax["controls"][1]
        rows.append(
            (
                str(k),
                f":math:`[{ax['states'][0]}, {ax['states'][1]}]`",
                f":math:`[{_num(xlo)}, {_num(xhi)}]`",
                "yes" if inside_x else "**no**",
                f":math:`[{ax['controls'][0]}, {ax['controls'][1]}]`",
                f":math:`[{_num(ulo)}, {_num(uhi)}]`",
                "yes" if inside_u else "**no**",
            )
        )
    out.append(
        list_table(
            ("sim", "paper: states axis", "here: states", "within", "paper: controls axis", "here: controls", "within"),
            rows,
        )
    )
    # --- the horizon sweep ---------------------------------------------------------------------
    out.append(heading("The horizon sweep", "-"))
    out.append(
        "The residual :math:`\\|x(k)\\|` after 10, 20 and 40 steps for each control horizon, from "
        "the closed loops the claims :ref:`S1 … S4 <nmpc-claim-s1>` were decided on (the paper: "
        "*with* :math:`N_c < 5` *the final position is not reached*).\n"
    )
    tables = {k: _need(claims, f"S{k}")["evidence"].get("table") or {} for k in SIMS}
    if not all(tables.values()):
        raise RuntimeError("the claims S1..S4 carry no sweep table")
    ncs = list(next(iter(tables.values())))
    for pair in ((1, 2), (3, 4)):
        rows = []
        for nc in ncs:
            cells = [f"**{nc}**"]
            for k in pair:
                resid = (tables[k].get(nc) or {}).get("residual") or {}
                cells += [_num(resid.get(c)) for c in ("10", "20", "40")]
            rows.append(cells)
        headers = ["Nc"] + [f"S{k}: k = {c}" for k in pair for c in ("10", "20", "40")]
        out.append(list_table(headers, rows, title=f"‖x(k)‖, simulations {pair[0]} and {pair[1]}", classes="numbers"))
    rows = []
    for nc in ncs:
        cells = [f"**{nc}**"]
        for k in SIMS:
            row = tables[k].get(nc) or {}
            cells.append(
                f"{row.get('failures', '—')} / {_num(row.get('max_violation'))} / {_num(row.get('median_solve_ms'))}"
            )
        rows.append(cells)
    out.append(
        list_table(
            ["Nc"] + [f"S{k}" for k in SIMS],
            rows,
            title="failed solves / largest constraint violation / median solve time (ms)",
            classes="numbers",
        )
    )
    out.append(shapes_section(results, claims))
    # --- the residual floor ----------------------------------------------------------------------
    floor = _need(claims, "IV.6-floor")
    ev = floor["evidence"]
    out.append(heading("Why it stalls: the residual floor", "-"))
    out.append(
        f"From the record of claim :ref:`IV.6-floor <nmpc-claim-iv-6-floor>` ({escape(floor['ref'])}): "
        f"verdict {verdict(floor['status'], floor.get('strength'))}.\n"
    )
    out.append(f":Statement: {text_with_math(floor.get('statement', ''))}")
    out.append(f":Reading checked: {text_with_math(floor.get('reading', ''))}")
    if floor.get("correction"):
        out.append(f":Finding: {text_with_math(floor['correction'])}")
    out.append("")
    by_dir = ev.get("floor_by_direction") or {}
    if by_dir:
        fixed = ev.get("fixed_by_direction") or {}
        stat = ev.get("zero_plan_stationary_at_1e-2_e_k") or {}
        rows = [
            (escape(d), _num(v), _num(fixed.get(d)), {True: "yes", False: "no"}.get(stat.get(d), "—"))
            for d, v in by_dir.items()
        ]
        out.append(
            list_table(
                (
                    "direction of the initial error",
                    "final ‖x‖ (NMPC)",
                    "final ‖x‖ (with the steering terminal mode)",
                    "zero plan stationary",
                ),
                rows,
                title="the floor against the direction of the error",
                classes="numbers",
            )
        )
    for key, name in (("floor_by_alpha_x5", "α"), ("floor_by_nc_x5", "Nc")):
        values = ev.get(key) or {}
        if values:
            out.append(
                list_table(
                    [name] + [escape(str(a)) for a in values],
                    [["final ‖x‖"] + [_num(v) for v in values.values()]],
                    title=f"the floor against {name} (error along x5)",
                    classes="numbers",
                )
            )
    fixed_s1, fixed_s3 = ev.get("fixed_S1_residual") or {}, ev.get("fixed_S3_residual") or {}
    if fixed_s1:
        rows = [(escape(k), _num(v), _num(fixed_s3.get(k))) for k, v in fixed_s1.items()]
        out.append(
            list_table(
                ("step k", "S1 ‖x(k)‖", "S3 ‖x(k)‖"),
                rows,
                title="simulations 1 and 3 with the steering terminal mode",
                classes="numbers",
            )
        )
    # --- the claims ----------------------------------------------------------------------------
    out.append(heading("The claims of Section IV–V", "-"))
    for cid in NMPC_CLAIMS:
        out.append(claim_section(cid, {5: _need(claims, cid)}, "~", "nmpc-claim"))
    return {"nmpc.rst": "\n".join(out), "nmpc-sweep.rst": sweep_section(results, figures)}
