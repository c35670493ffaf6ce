"""The cover of every rotation angle (claim R3-rotation): found afresh against replayed from its recording.

Run by hand from the repository root::

    python benchmarks/bench_rotation_cover.py            # time both routes (the cover is found once)
    python benchmarks/bench_rotation_cover.py --write    # and write liealg/car/rotation_cover.json

:func:`liealg.car.rotation.cover` finds the boxes (continuation, refused intervals halved: about 2.4
Krawczyk tests per box); :func:`liealg.car.rotation.replay` tests given boxes once each.  The claim
replays the recording (package data) and covers afresh any family whose recorded boxes do not all pass,
so the recording only saves time: it proves nothing by itself.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from datetime import datetime, timezone
from pathlib import Path

from liealg.car import rotation

OUT = Path(rotation.__file__).resolve().parent / rotation.RECORDED


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help=f"write {OUT.name} from the cover found here")
    parser.add_argument("--json", help="write the timings here")
    args = parser.parse_args()
    load = os.getloadavg()[0]
    t0 = time.process_time()
    found = rotation.every_rotation(recorded={})
    t_found = time.process_time() - t0
    boxes = {(c.family.rates, c.lo, c.hi): c.boxes for c in found}
    t0 = time.process_time()
    again = rotation.every_rotation(recorded=boxes)
    t_replay = time.process_time() - t0
    rows = [
        {
            "rates": list(f.family.rates),
            "interval": [f.lo, f.hi],
            "boxes": len(f.boxes),
            "tests_found": f.tests,
            "cpu_found_s": round(f.seconds, 3),
            "tests_replayed": r.tests,
            "cpu_replayed_s": round(r.seconds, 3),
            "replay_complete": r.complete,
        }
        for f, r in zip(found, again)
    ]
    for row in rows:
        print(
            f"rates {row['rates']} on [{row['interval'][0]:.4f}, {row['interval'][1]:.4f}]: {row['boxes']} boxes; "
            f"found with {row['tests_found']} tests in {row['cpu_found_s']:.2f} s, replayed with "
            f"{row['tests_replayed']} in {row['cpu_replayed_s']:.2f} s (complete: {row['replay_complete']})"
        )
    print(
        f"load {load:.2f}; CPU found {t_found:.2f} s, replayed {t_replay:.2f} s: {t_found / t_replay:.1f}x "
        f"(every family complete both ways: {all(c.complete for c in found + again)})"
    )
    if args.write:
        if not all(c.complete for c in found):
            raise SystemExit("the cover is not complete: nothing written")
        data = {
            "what": "boxes of the parametric Krawczyk cover of claim R3-rotation (liealg.car.rotation); each is "
            "tested again when the claim runs, so this file only saves the search",
            "written_by": "python benchmarks/bench_rotation_cover.py --write",
            "date": datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
            "machine": f"{platform.machine()}, {os.cpu_count()} cores",
            "prec_bits": rotation.PREC,
            "families": [
                {"rates": list(c.family.rates), "interval": [c.lo, c.hi], "boxes": [list(b) for b in c.boxes]}
                for c in found
            ],
        }
        # one box per line: a readable diff when the cover changes
        families = data.pop("families")
        head = json.dumps(data, indent=1)[:-2]
        rows = [
            f'  {{"rates": {json.dumps(f["rates"])}, "interval": {json.dumps(f["interval"])}, "boxes": [\n'
            + ",\n".join("   " + json.dumps(b) for b in f["boxes"])
            + "\n  ]}"
            for f in families
        ]
        OUT.write_text(head + ',\n "families": [\n' + ",\n".join(rows) + "\n ]\n}\n", encoding="utf-8")
        print(f"wrote {OUT} ({sum(len(c.boxes) for c in found)} boxes)")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as handle:
            json.dump({"rows": rows, "cpu_found_s": t_found, "cpu_replayed_s": t_replay, "load": load}, handle)


if __name__ == "__main__":
    main()
