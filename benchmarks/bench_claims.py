"""The claims run (``python -m verify --n N``): every verdict, its strength and its time, for the README.

Run by hand from the repository root::

    python benchmarks/bench_claims.py --n 5 --json out.json

The README's "What it finds" is generated from the recording of this script
(``python docs/_measurements/record.py benchmarks/bench_claims.py``, then
``python docs/_measurements/readme_blocks.py``), so that what the README says is what this code
computes (a recording made with other code is marked stale there).
"""

from __future__ import annotations

import argparse
import json
import time

import paper_checks
from paper_checks.claim import Context


def run(n: int, seed: int) -> dict:
    """The claims of the run for ``n``, as the JSON of ``python -m verify --json`` has them."""
    start = time.perf_counter()
    claims = paper_checks.run_all(Context(n=n, seed=seed))
    records = [dict(c.to_json(), seconds=None) for c in claims]  # verdicts, not timings (timed elsewhere)
    return {
        "n": n,
        "seed": seed,
        "seconds": round(time.perf_counter() - start, 2),
        "claims": records,
        "rows": [{"id": c.id, "status": c.status, "strength": c.strength} for c in claims],
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=5, help="dimension of the chained system (default 5)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", help="write the run here")
    args = parser.parse_args()
    out = run(args.n, args.seed)
    for row in out["rows"]:
        print(f"{row['id']:<22} {row['status']:<10} {row['strength']}")
    print(f"{len(out['rows'])} claims for n = {args.n} in {out['seconds']:.1f} s")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as handle:
            json.dump(out, handle, indent=1, default=str)


if __name__ == "__main__":
    main()
