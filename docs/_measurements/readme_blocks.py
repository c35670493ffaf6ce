"""Write the README's generated blocks from the recordings in this folder (run by hand, after recording).

Usage, from the repository root::

    python docs/_measurements/readme_blocks.py          # rewrite the blocks of README.md
    python docs/_measurements/readme_blocks.py --check  # exit 1 if README.md differs from what they give

Each block sits between ``<!-- generated: NAME -->`` and ``<!-- end generated: NAME -->`` and is made
only from recordings (``record.py``): the claims run (``bench_claims.json``) for *What it finds*, the
benchmark recordings for *Benchmarks*.  A recording made with other code than this checkout's
(:func:`record.code_sha256` of the script and every module it imports) is quoted with a **stale**
mark and the command that re-records it; a missing recording says so.  ``tests/test_readme.py``
checks that README.md is what this script writes.
"""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import record  # noqa: E402  (the same hash as the recordings and the benchmarks page)

ROOT = record.ROOT
README = ROOT / "README.md"
BLOCK = re.compile(r"(<!-- generated: (?P<name>[\w-]+) -->\n)(?P<body>.*?)(<!-- end generated: (?P=name) -->)", re.S)


# ------------------------------------------------------------------------------------------------
# recordings
# ------------------------------------------------------------------------------------------------


def load(stem: str) -> dict | None:
    path = HERE / f"{stem}.json"
    return json.loads(path.read_text(encoding="utf-8")) if path.exists() else None


def script_of(rec: dict) -> str:
    return rec["command"].split()[1]


def provenance(rec: dict | None, stem: str) -> str:
    """One line: where the numbers come from, and whether the code has changed since (stale)."""
    if rec is None:
        return (
            f"*No recording of `benchmarks/{stem}.py` yet: `python docs/_measurements/record.py benchmarks/{stem}.py`.*"
        )
    m = rec.get("machine") or {}
    where = (
        f"`{rec['command']}`, recorded {rec['date']} on {m.get('cpu', '?')} ({m.get('cores', '?')} cores, "
        f"load {fmt(m.get('load_1min_at_start'), 2)})"
    )
    script = script_of(rec)
    if not (ROOT / script).exists():
        return where + f" — **stale**: `{script}` no longer exists."
    if rec.get("code_sha256") != record.code_sha256(script):
        return (
            where + " — **stale**: recorded with other code than this checkout's; re-record with "
            f"`python docs/_measurements/record.py {rec['command'][len('python ') :]}`."
        )
    return where + "."


def fmt(x, digits: int = 3) -> str:
    if x is None:
        return "—"
    if isinstance(x, float):
        return f"{x:.{digits}g}" if abs(x) >= 1e-3 or x == 0 else f"{x:.1e}"
    return str(x)


# ------------------------------------------------------------------------------------------------
# What it finds: the claims run
# ------------------------------------------------------------------------------------------------


def _short(text: str, limit: int = 260) -> str:
    text = " ".join(str(text).split())
    return text if len(text) <= limit else text[: limit - 1].rsplit(" ", 1)[0] + " …"


def what_it_finds(rec: dict | None) -> str:
    out = [provenance(rec, "bench_claims")]
    if rec is None or not rec.get("data"):
        return "\n".join(out) + "\n"
    data = rec["data"]
    claims = data["claims"]
    by = {}
    for c in claims:
        by.setdefault(c["status"], []).append(c)
    counts = ", ".join(f"{len(by.get(s, []))} {s}" for s in ("holds", "corrected", "fails", "unresolved"))
    out.append(f"\nAt n = {data['n']} (seed {data['seed']}), {len(claims)} claims: {counts}.\n")
    holds = by.get("holds", [])
    if holds:
        groups = {}
        for c in holds:
            groups.setdefault(c.get("strength"), []).append(c["id"])
        out.append("- **Holds.** " + "; ".join(f"{st}: {', '.join(ids)}" for st, ids in groups.items()) + ".")
    for status, word in (("fails", "Fails"), ("corrected", "Corrected"), ("unresolved", "Unresolved")):
        for c in by.get(status, []):
            text = (
                c.get("correction")
                if status == "corrected" and c.get("correction")
                else c["evidence"].get("summary", "")
            )
            out.append(f"- **{word}** `{c['id']}` ({c.get('strength')}): {_short(text)}")
    return "\n".join(out) + "\n"


# ------------------------------------------------------------------------------------------------
# Benchmarks
# ------------------------------------------------------------------------------------------------


def growth(rec: dict | None) -> str:
    out = ["**Growth vectors** — " + provenance(rec, "bench_growth")]
    if rec and rec.get("data"):
        out.append("\n| system | growth vector | p | median |\n|---|---|---|---|")
        for r in rec["data"]["rows"]:
            out.append(f"| {r['case']} | {tuple(r['growth'])} | {r['degree']} | {fmt(r['median_s'])} s |")
    return "\n".join(out) + "\n"


def nmpc(rec: dict | None) -> str:
    out = [
        "**One NMPC solve** (median over warm-started closed-loop problems per simulation; *warm*: best of the "
        "back-to-back repeats, *interleaved*: best of the rounds in which the solvers take turns; ratios are the "
        "other solver's time over this controller's) — " + provenance(rec, "bench_nmpc")
    ]
    if rec and rec.get("data"):
        rows = rec["data"]["rows"]
        solvers = list(dict.fromkeys(r["solver"] for r in rows if r["solver"] != "this"))
        out.append(
            "\n| simulation | this controller, ms (warm / interleaved) | "
            + " | ".join(f"{s}: warm / interleaved ratio (worse cost)" for s in solvers)
            + " |"
        )
        out.append("|---" * (2 + len(solvers)) + "|")
        for sim in sorted({r["sim"] for r in rows}):
            mine = {r["solver"]: r for r in rows if r["sim"] == sim}
            me = mine.get("this")
            cells = [f"S{sim}", f"{fmt(me['warm_ms'], 2)} / {fmt(me['interleaved_ms'], 2)}" if me else "—"]
            for s in solvers:
                r = mine.get(s)
                if r is None or r.get("warm_ratio") is None:
                    cells.append("not timed")
                    continue
                inter = f" / {fmt(r['interleaved_ratio'], 2)}×" if r.get("interleaved_ratio") is not None else ""
                cells.append(f"{fmt(r['warm_ratio'], 2)}×{inter} ({r.get('worse', 0)} of {r.get('problems', '?')})")
            out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out) + "\n"


def sweep(rec: dict | None) -> str:
    out = [
        "**Sweep throughput** (independent closed loops on Dask; rows identical on every engine) — "
        + provenance(rec, "bench_sweep")
    ]
    if rec and rec.get("data"):
        rows = [r for r in rec["data"]["rows"] if r.get("kind") == "measured"]
        out.append("\n| engine | workers | loops | loops/s | CPU ms per loop | start-up s |\n|---|---|---|---|---|---|")
        for r in rows:
            out.append(
                f"| {r['engine']} | {r['workers']} | {r['loops']} | {fmt(r['loops_per_s'])} | "
                f"{fmt(r['cpu_ms_per_loop'])} | {fmt(r.get('startup_s'))} |"
            )
        d = rec["data"]
        out.append(
            f"\nLoad at the recording: {fmt(d.get('load'))}; serial fraction of a Dask task "
            f"{fmt(d.get('serial_fraction'))} (the Benchmarks page projects it to N cores)."
        )
    return "\n".join(out) + "\n"


def first_step(search: dict | None, step: dict | None, heldout: dict | None) -> str:
    out = ["**The first-step search** (the first NMPC problem of each simulation has several local minima):"]
    out.append("\n- Tuning (" + provenance(search, "bench_first_search") + ")")
    if search and search.get("data"):
        d = search["data"]
        cells = sorted({(r["sim"], r["nc"]) for r in d["rows"]})
        out.append(
            f"  the default schedule finds the best first plan of a {d['ref_starts']}-start reference (same "
            f"algorithm, {d['ref_seeds']} seeds) on every one of {len(cells)} (simulation, Nc) cells and seeds "
            f"0..{d['seeds'] - 1}: {d['default_matches_everywhere']}; the fewest random starts that do so "
            f"everywhere: {d['starts_needed_everywhere']}."
        )
    out.append("- Time (" + provenance(step, "bench_first_step") + ")")
    if step and step.get("data"):
        rows = step["data"]["rows"]
        ok = all(all(r["matches"]) for r in rows)
        out.append(
            f"  every run of {len(rows)} (simulation, Nc) cells matches the recorded reference: {ok}; "
            f"largest CPU time of one first step {fmt(max(r['cpu_seconds_max'] for r in rows))} s."
        )
    out.append("- Held out (" + provenance(heldout, "bench_first_search_heldout") + ")")
    if heldout and heldout.get("data"):
        d = heldout["data"]
        out.append(f"  {d['summary']}")
    return "\n".join(out) + "\n"


def benchmarks() -> str:
    parts = [
        growth(load("bench_growth")),
        nmpc(load("bench_nmpc")),
        sweep(load("bench_sweep")),
        first_step(load("bench_first_search"), load("bench_first_step"), load("bench_first_search_heldout")),
    ]
    return "\n".join(parts)


BLOCKS = {"what-it-finds": lambda: what_it_finds(load("bench_claims")), "benchmarks": benchmarks}


def render(text: str) -> str:
    """``text`` (the README) with every generated block rewritten."""

    def sub(m):
        name = m.group("name")
        if name not in BLOCKS:
            raise KeyError(f"README has a generated block {name!r} that this script does not know")
        return m.group(1) + BLOCKS[name]() + m.group(4)

    return BLOCK.sub(sub, text)


def main(argv: list[str]) -> int:
    text = README.read_text(encoding="utf-8")
    new = render(text)
    if "--check" in argv:
        if new != text:
            print(
                "README.md differs from its recordings: run python docs/_measurements/readme_blocks.py", file=sys.stderr
            )
            return 1
        return 0
    README.write_text(new, encoding="utf-8")
    print("README.md blocks written: " + ", ".join(m.group("name") for m in BLOCK.finditer(new)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
