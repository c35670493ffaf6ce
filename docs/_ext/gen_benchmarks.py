"""The benchmarks page: the measurements recorded by hand, with the machine they ran on.

Benchmarks are not run during the build (they take minutes and measure the machine).  Each is
recorded by ``python docs/_measurements/record.py benchmarks/bench_xxx.py [ARGS]``, which stores
the command, date, machine, wall time, the script's printed tables and its JSON output (when the
script has ``--json``) in ``docs/_measurements/bench_xxx.json``.  This page renders every such
file: its JSON as typeset tables (numbers to 4 significant digits; a wide record split into tables
that repeat its key columns, the further ones folded), the whole file as a download, and the printed
output folded.  A recording made with other code (by content hash of the script and ``liealg``) is
flagged.
"""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

from engine_pages import DOCS, ROOT
from render import (
    HIDDEN_KEYS,
    code_block,
    escape,
    folded,
    heading,
    is_scalar,
    key_label,
    list_table,
    number_text,
    public_title,
    value_rst,
)

MEASUREMENTS = DOCS / "_measurements"


def files() -> list[Path]:
    return sorted(MEASUREMENTS.glob("bench_*.json"))


#: Columns of one table at most (a wider record is split into tables that repeat its key columns).
MAX_COLUMNS = 7
#: Rows of one table at most (the JSON download has them all).
MAX_ROWS = 24


def column_name(key: str) -> str:
    """``"warm_ms"`` -> ``"warm (ms)"``, ``"median_s"`` -> ``"median (s)"``, ``"nc"`` -> ``"Nc"``.

    >>> column_name("before_ms"), column_name("loops_per_s"), column_name("nc")
    ('before (ms)', 'loops (per s)', 'Nc')
    """
    special = {
        "all_targets_nc": "smallest Nc reaching the targets",
        "chained": "chained form",
        "horizon_runs": "horizon runs",
    }
    return special.get(key) or key_label(key)


def _title(text: str) -> str:
    """A heading from a recording's title: no backticks, no internal references, no final stop."""
    return escape(public_title(text.replace("``", "").replace("`", "")).rstrip("."))


def _shown(value) -> bool:
    """Whether a field fits in a table cell (a number, a word, a short vector or a flat pair list)."""
    if is_scalar(value):
        return True
    if isinstance(value, list):
        return all(is_scalar(v) for v in value) and len(value) <= 12
    return False


def flatten(row: dict) -> tuple[dict, list[str]]:
    """One level of nested objects as ``"outer inner"`` columns; what is deeper (lists of records,
    objects of objects) is left to the JSON, and its keys are returned."""
    flat, left = {}, []
    for key, value in row.items():
        if isinstance(value, dict) and all(_shown(v) for v in value.values()):
            flat.update({f"{key} {k}": v for k, v in value.items()})
        elif _shown(value):
            flat[key] = value
        else:
            left.append(key)
    return flat, left


def key_columns(rows: list[dict], columns: list[str]) -> list[str]:
    """The leading columns that name a row (words or integers: ``sim``, ``nc``, ``case``), at most 3."""
    keys = []
    for c in columns[:3]:
        values = [r.get(c) for r in rows]
        if all(isinstance(v, str) or (isinstance(v, int) and not isinstance(v, bool)) for v in values):
            keys.append(c)
        else:
            break
    return keys


def cell_width(value) -> int:
    """Rough rendered width of a cell in characters (a vector's entries, a number's digits)."""
    if isinstance(value, list):
        if len(value) > 1 and all(v == value[0] for v in value):
            return cell_width(value[0]) + 8
        return sum(cell_width(v) + 2 for v in value[:10]) + 2
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return len(number_text(value))
    return min(len(str(value)), 24)


def header_width(label: str) -> int:
    """A heading wraps at spaces: its longest word, or the whole label when short."""
    return len(label) if len(label) <= 12 else max(len(w) for w in label.split()) + 2


def pack_columns(keys: list[str], others: list[str], widths: dict[str, int], budget: int) -> list[list[str]]:
    """Columns grouped into tables whose estimated widths stay under ``budget`` characters, each
    table repeating the key columns."""
    base = sum(widths[k] for k in keys)
    chunks, current, used = [], [], base
    for c in others:
        if current and (used + widths[c] > budget or len(keys) + len(current) >= MAX_COLUMNS):
            chunks.append(current)
            current, used = [], base
        current.append(c)
        used += widths[c]
    if current or not chunks:
        chunks.append(current)
    return chunks


#: Width of the content column in characters of the tables' font (about 736 px at 0.85 em).
TABLE_BUDGET = 92


def records_tables(rows: list[dict], title: str = "") -> str:
    """Rows of records as typeset tables that fit the column: a wide record is split into tables
    that repeat its key columns."""
    flat_rows, left = [], []
    for row in rows:
        flat, rest = flatten(row)
        flat_rows.append(flat)
        left.extend(k for k in rest if k not in left)
    columns = [c for c in dict.fromkeys(k for r in flat_rows for k in r) if c not in HIDDEN_KEYS]
    if not columns:
        return ""
    keys = key_columns(flat_rows, columns)
    others = [c for c in columns if c not in keys]
    widths = {
        c: 3 + max([header_width(column_name(c))] + [cell_width(r.get(c, "")) for r in flat_rows]) for c in columns
    }
    chunks = pack_columns(keys, others, widths, TABLE_BUDGET)
    out, more = [], []
    for k, chunk in enumerate(chunks):
        cols = keys + chunk
        body = [[value_rst(r.get(c), key=c, depth=2) for c in cols] for r in flat_rows[:MAX_ROWS]]
        caption = title + (f" (columns {k + 1} of {len(chunks)})" if len(chunks) > 1 else "")
        (out if k == 0 else more).append(
            list_table([escape(column_name(c)) for c in cols], body, title=escape(caption.strip()), classes="numbers")
        )
    if more:  # the first table shows the rows; the other columns are one click away
        names = [column_name(c) for chunk in chunks[1:] for c in chunk]
        out.append(
            folded(
                f"{len(names)} more columns: " + ", ".join(names[:6]) + (", …" if len(names) > 6 else ""),
                "\n".join(more),
            )
        )
    notes = []
    if len(rows) > MAX_ROWS:
        notes.append(f"the first {MAX_ROWS} of {len(rows)} rows are shown")
    if left:
        notes.append("the nested fields " + ", ".join(f"``{k}``" for k in left) + " are in the JSON")
    if notes:
        out.append("(" + "; ".join(notes) + ".)\n")
    return "\n".join(out)


def data_tables(data) -> str:
    """Every part of a recording's JSON a reader can use: its settings in one line, each list of
    records as tables, each object of values as a two-column table."""
    if isinstance(data, list):
        data = {"rows": data}
    if not isinstance(data, dict):
        return ""
    out, settings = [], []
    for key, value in data.items():
        if key in HIDDEN_KEYS or key in ("columns", "machine"):
            continue
        if _shown(value) and not isinstance(value, list):
            settings.append(f"{escape(column_name(key))} = {value_rst(value, key=key)}")
        elif _shown(value):
            settings.append(f"{escape(column_name(key))} = {value_rst(value, key=key)}")
        elif isinstance(value, list) and value and all(isinstance(r, dict) for r in value):
            out.append(records_tables(value, "" if key == "rows" else column_name(key)))
        elif isinstance(value, dict):
            out.append(f"**{escape(column_name(key))}**\n\n" + value_rst(value, key=key, depth=1) + "\n")
    if settings:
        out.insert(0, "Settings: " + "; ".join(settings) + ".\n")
    return "\n".join(out)


def _stale(record: dict, script: Path) -> str:
    """A note when the benchmark script or the engine changed since the recording (by content hash)."""
    if not script.exists():
        return ".. note::\n\n   The benchmark script of this recording no longer exists.\n"
    sys.path.insert(0, str(MEASUREMENTS))
    try:
        from record import code_sha256  # the same hash the recording stored
    finally:
        sys.path.pop(0)
    if record.get("code_sha256") == code_sha256(str(script.relative_to(ROOT))):
        return ""
    return (
        ".. note::\n\n   The benchmark script or the engine (``liealg``) has changed since this recording; "
        "the numbers are those of the code as it was then. Re-record to refresh them.\n"
    )


#: Routes of ``bench_certificates`` drawn against n, with their labels.
_ROUTES = (
    ("flint-exact", "identity expanded in flint (exact)"),
    ("points", "exact random points (probabilistic)"),
    ("sympy-derivation", "sympy derivation and expansion"),
    ("groebner", "Groebner basis (Buchberger)"),
)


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

    fig, ax = plt.subplots(figsize=(7.0, 4.4))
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
        growth = f": x{fit['factor_per_n']:.2f} per n" if fit.get("factor_per_n") else ""
        ax.plot(
            [t["n"] for t in table],
            [t["seconds"] for t in table],
            "k--",
            marker="s",
            ms=3,
            label="whole horizon table" + growth,
        )
    ax.set_yscale("log")
    ax.set_xlabel("n (row Nc = n - 1)")
    ax.set_ylabel("seconds (median)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return True


def _rows_of(data):
    """A recording whose rows are lists with a ``columns`` header, as records."""
    if isinstance(data, dict) and data.get("columns") and data.get("rows") and isinstance(data["rows"][0], list):
        data = dict(data, rows=[dict(zip(data["columns"], r)) for r in data["rows"]])
    return data


def render(config, context):
    found = files()
    if not found:
        raise RuntimeError(
            "no recorded benchmark in docs/_measurements/bench_*.json: record one with "
            "python docs/_measurements/record.py benchmarks/bench_xxx.py, or leave the page "
            "out of engine_pages_toc"
        )
    out = []
    downloads = context["generated"] / "bench"
    downloads.mkdir(parents=True, exist_ok=True)
    for path in found:
        record = json.loads(path.read_text(encoding="utf-8"))
        script = ROOT / "benchmarks" / f"{path.stem}.py"
        shutil.copyfile(path, downloads / path.name)
        out.append(heading(_title(record.get("title") or path.stem), "-"))
        m = record.get("machine") or {}
        load = m.get("load_1min_at_start")
        out.append(
            f"``{record.get('command', '')}``, recorded {escape(record.get('date', '?'))} "
            f"({value_rst(record.get('seconds'))} s wall time) on {escape(m.get('cpu', '?'))}, "
            f"{m.get('cores', '?')} cores, Python {escape(m.get('python', '?'))}"
            + (f", load {load:.2f} at start" if load is not None else "")
            + f". Raw data: :download:`{path.name} </_generated/bench/{path.name}>`.\n"
        )
        out.append("")
        stale = _stale(record, script)
        if stale:
            out.append(stale)
        if path.stem == "bench_certificates":
            figures = context["figures"]
            figures.mkdir(parents=True, exist_ok=True)
            if certificate_figure(record, figures / "bench-certificates.svg"):
                out.append(
                    ".. figure:: /_generated/fig/bench-certificates.svg\n   :alt: certificate time "
                    "against n\n\n   The cost of the unreachability certificate against n, route by route, "
                    "from this recording (drawn by the build).\n"
                )
        tables = data_tables(_rows_of(record.get("data")))
        if tables:
            out.append(tables)
        if record.get("stdout", "").strip():
            out.append(folded("What the script printed", code_block(record["stdout"])))
    return {"benchmarks.rst": "\n".join(out)}
