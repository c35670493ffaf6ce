"""Measure each Appendix check at n = 12: the costs the budget estimates scale (issue 21, point 2).

Run by hand from the repository root, on an idle machine::

    python benchmarks/bench_appendix_costs.py            # print the measured seconds
    python benchmarks/bench_appendix_costs.py --write    # and write paper_checks/appendix_costs.py

Each check runs once to derive the shared ring objects (whose cost the estimate adds apart, per term
of s_n), then is timed again with them cached; the CPU time of that second run is what
:data:`paper_checks.appendix_costs.MEASURED_SECONDS` records, with the machine and the date.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from datetime import datetime, timezone
from pathlib import Path

import paper_checks
from paper_checks import appendix as pa
from paper_checks.claim import Context

OUT = Path(__file__).resolve().parents[1] / "paper_checks" / "appendix_costs.py"


def measure(n: int = 12) -> dict:
    ctx = Context(n=n, seed=0, budget=1e9)
    out = {}
    for identity in pa.IDENTITIES:
        paper_checks.run_check(identity.id, ctx)  # derive and cache the ring objects
        t0 = time.process_time()
        claim = paper_checks.run_check(identity.id, ctx)
        out[identity.id] = round(time.process_time() - t0, 4)
        print(f"{identity.id:<22} {out[identity.id]:8.3f} s  {claim.status}", flush=True)
    return out


def write(seconds: dict, n: int) -> None:
    body = "\n".join(f'    "{k}": {v!r},' for k, v in seconds.items())
    # one key per line with a trailing comma: the file is as ruff format writes it
    recorded = {
        "command": f"python benchmarks/bench_appendix_costs.py --write --n {n}",
        "n": n,
        "date": datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        "machine": f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, load "
        f"{os.getloadavg()[0]:.1f}",
    }
    rows = "\n".join(f"    {json.dumps(k)}: {json.dumps(v)}," for k, v in recorded.items())
    title = "Measured seconds of each Appendix check at n = 12: what the budget of :mod:`paper_checks.appendix` scales."
    OUT.write_text(
        f'''"""{title}

Written by ``python benchmarks/bench_appendix_costs.py --write``; do not edit by hand.  The numbers
are a recording (the machine and date below); the estimates multiply them by
:data:`paper_checks.appendix.COST_MARGIN`.
"""

#: How the numbers were measured.
RECORDED = {{
{rows}
}}

#: CPU seconds of each check at n = {n} with the ring objects already derived (their cost is estimated apart).
MEASURED_SECONDS = {{
{body}
}}
''',
        encoding="utf-8",
    )
    print(f"wrote {OUT}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=12)
    parser.add_argument("--write", action="store_true", help="write paper_checks/appendix_costs.py")
    parser.add_argument("--json", help="write the measurement here")
    args = parser.parse_args()
    seconds = measure(args.n)
    if args.json:
        Path(args.json).write_text(
            json.dumps({"n": args.n, "rows": [{"id": k, "seconds": v} for k, v in seconds.items()]})
        )
    if args.write:
        write(seconds, args.n)


if __name__ == "__main__":
    main()
