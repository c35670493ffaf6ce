"""Measured seconds of each Appendix check at n = 12: what the budget of :mod:`paper_checks.appendix` scales.

Written by ``python benchmarks/bench_appendix_costs.py --write``; do not edit by hand.  The numbers
are a recording (the machine and date below); the estimates multiply them by
:data:`paper_checks.appendix.COST_MARGIN`.
"""

#: How the numbers were measured.
RECORDED = {
    "command": "python benchmarks/bench_appendix_costs.py --write --n 12",
    "n": 12,
    "date": "2026-12-21 18:47 UTC",
    "machine": "x86_64, 2 cores, load 1.7",
}

#: CPU seconds of each check at n = 12 with the ring objects already derived (their cost is estimated apart).
MEASURED_SECONDS = {
    "A.16": 0.0134,
    "A.16-left-invariance": 0.0079,
    "A.17": 0.2601,
    "A.18": 0.0009,
    "A.19": 0.1095,
    "A.20": 0.1952,
    "A.21": 0.1655,
    "A.22": 0.3537,
    "A.22-sum": 0.2627,
    "A.23": 0.0953,
    "A.24": 0.4195,
    "A.25": 0.1951,
    "A.26": 0.0004,
    "A.27": 0.2192,
    "A.28": 0.1845,
    "A.29": 0.1589,
    "P-closed-form": 0.467,
    "A.30": 0.4551,
    "A.31": 0.1409,
    "detE-factored": 0.0135,
    "detF-factored": 1.6014,
    "A.32": 0.8616,
    "A.32-numerator": 0.1002,
    "A.33": 0.298,
}
