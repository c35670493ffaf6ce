"""The benchmarks page: the measurements recorded by hand, with the machine they ran on.

Benchmarks are not run during the build (they take minutes and measure the machine).  Each is
recorded by ``python docs/_measurements/record.py benchmarks/bench_xxx.py [ARGS]``, which stores
the command, date, machine, wall time, the script's printed tables and its JSON output (when the
script has ``--json``) in ``docs/_measurements/bench_xxx.json``.  This page renders every such
file: the JSON rows as a table when there are any, and the printed output verbatim (the scripts
print medians and ratios side by side).  A recording made with other code (by content hash of the script and ``liealg``) is flagged.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

from engine_pages import DOCS, ROOT
from render import code_block, escape, heading, list_table

MEASUREMENTS = DOCS / "_measurements"


def files() -> list[Path]:
    return sorted(MEASUREMENTS.glob("bench_*.json"))


def _cell(value) -> str:
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, list) and value and all(isinstance(v, int) for v in value):
        return "(" + ", ".join(map(str, value)) + ")"  # a growth vector
    if isinstance(value, (dict, list)):
        return escape(json.dumps(value, default=str))
    return escape(str(value)) if value is not None else "—"


#: Unit suffixes of the JSON field names, shown as units in the column headings.
_UNITS = (("_ms", "ms"), ("_us", "µs"), ("_s", "s"), ("_seconds", "s"), ("_per_s", "per s"))


def column_name(key: str) -> str:
    """``"warm_ms"`` -> ``"warm (ms)"``, ``"median_s"`` -> ``"median (s)"``, ``"nc"`` -> ``"Nc"``.

    >>> column_name("before_ms"), column_name("loops_per_s"), column_name("nc")
    ('before (ms)', 'loops (per s)', 'Nc')
    """
    special = {"nc": "Nc", "np": "Np", "n": "n", "q": "q", "all_targets_nc": "smallest Nc reaching the targets",
               "chained": "chained form", "horizon_runs": "horizon runs"}
    if key in special:
        return special[key]
    for suffix, unit in sorted(_UNITS, key=lambda su: -len(su[0])):
        if key.endswith(suffix) and len(key) > len(suffix):
            return f"{key[:-len(suffix)].replace('_', ' ')} ({unit})"
    return key.replace("_", " ")


def _title(text: str) -> str:
    """A heading from a docstring's first line: inline literals lose their backticks."""
    return escape(text.replace("``", "").replace("`", "").rstrip("."))


def _rows_table(data) -> str:
    rows = data.get("rows") if isinstance(data, dict) else data
    if not isinstance(rows, list) or not rows:
        return ""
    if isinstance(rows[0], dict):
        columns = list(dict.fromkeys(k for r in rows for k in r))
        body = [[_cell(r.get(c)) for c in columns] for r in rows]
    elif isinstance(data, dict) and data.get("columns"):
        columns, body = data["columns"], [[_cell(v) for v in r] for r in rows]
    else:
        return ""
    return list_table([escape(column_name(str(c))) for c in columns], body)


def _stale(record: dict, script: Path) -> str:
    """A note when the benchmark script or the engine changed since the recording (by content hash)."""
    if not script.exists():
        return ".. note::\n\n   The benchmark script of this recording no longer exists.\n"
    sys.path.insert(0, str(MEASUREMENTS))
    try:
        from record import code_sha256       # the same hash the recording stored
    finally:
        sys.path.pop(0)
    if record.get("code_sha256") == code_sha256(str(script.relative_to(ROOT))):
        return ""
    return (".. note::\n\n   The benchmark script or the engine (``liealg``) has changed since this recording; "
            "the numbers are those of the code as it was then. Re-record to refresh them.\n")


#: Routes of ``bench_certificates`` drawn against n, with their labels.
_ROUTES = (("flint-exact", "identity expanded in flint (exact)"), ("points", "exact random points (probabilistic)"),
           ("sympy-derivation", "sympy derivation and expansion"), ("groebner", "Groebner basis (Buchberger)"))


def certificate_figure(record: dict, path: Path) -> bool:
    """Time of the unreachability certificate against n, route by route (log scale), with the fitted
    growth in the legend; from the recorded JSON (nothing is measured during the build)."""
    data = record.get("data") or {}
    rows, fits = data.get("rows") or [], data.get("fits") or {}
    if not rows:
        return False
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for key, label in _ROUTES:
        pts = [(r["n"], r[key]) for r in rows if isinstance(r.get(key), (int, float)) and r[key] > 0]
        if not pts:
            continue
        fit = fits.get(key) or {}
        if fit.get("factor_per_n"):
            label += f": x{fit['factor_per_n']:.2f} per n"
        ax.plot(*zip(*pts), marker="o", ms=3, label=label)
    table = data.get("horizon_table") or []
    if table:
        fit = fits.get("horizon-table") or {}
        ax.plot([t["n"] for t in table], [t["seconds"] for t in table], "k--", marker="s", ms=3,
                label="whole horizon table" + (f": x{fit['factor_per_n']:.2f} per n" if fit.get("factor_per_n") else ""))
    ax.set_yscale("log")
    ax.set_xlabel("n (row Nc = n - 1)")
    ax.set_ylabel("seconds (median)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True


def render(config, context):
    found = files()
    if not found:
        raise RuntimeError("no recorded benchmark in docs/_measurements/bench_*.json: record one with "
                           "python docs/_measurements/record.py benchmarks/bench_xxx.py, or leave the page "
                           "out of engine_pages_toc")
    out = []
    for path in found:
        record = json.loads(path.read_text(encoding="utf-8"))
        script = ROOT / "benchmarks" / f"{path.stem}.py"
        out.append(heading(_title(record.get("title") or path.stem), "-"))
        m = record.get("machine") or {}
        out.append(f":Command: ``{record.get('command', '')}``")
        out.append(f":Recorded: {escape(record.get('date', '?'))}, {record.get('seconds', '?')} s wall time")
        out.append(f":Machine: {escape(m.get('cpu', '?'))}, {m.get('cores', '?')} cores, "
                   f"Python {escape(m.get('python', '?'))}, {escape(m.get('system', ''))}"
                   + (f", load {m['load_1min_at_start']:.2f} at start" if m.get("load_1min_at_start") is not None else ""))
        out.append("")
        stale = _stale(record, script)
        if stale:
            out.append(stale)
        if path.stem == "bench_certificates":
            figures = context["figures"]
            figures.mkdir(parents=True, exist_ok=True)
            if certificate_figure(record, figures / "bench-certificates.png"):
                out.append(".. figure:: /_generated/fig/bench-certificates.png\n   :width: 85%\n   :alt: certificate time "
                           "against n\n\n   The cost of the unreachability certificate against n, route by route, "
                           "from this recording (drawn by the build).\n")
        table = _rows_table(record.get("data"))
        if table:
            out.append(table)
        if record.get("stdout", "").strip():
            out.append("What the script printed:\n")
            out.append(code_block(record["stdout"]))
    return {"benchmarks.rst": "\n".join(out)}
