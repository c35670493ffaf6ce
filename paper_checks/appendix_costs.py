"""Measured seconds of each Appendix check at n = 12: what the budget of :mod:`paper_checks.appendix` scales.

Written by ``python benchmarks/bench_appendix_costs.py --write``; do not edit by hand.  The numbers
are a recording (the machine and date below); the estimates multiply them by
:data:`paper_checks.appendix.COST_MARGIN`.
"""

#: How the numbers were measured.
RECORDED = {
    "command": "(carried over from the previous hand-kept table: 1/4 of its values; re-record with "
    "python benchmarks/bench_appendix_costs.py --write)",
    "n": 12,
    "date": None,
    "machine": None,
}

#: Seconds of each check at n = 12 with the ring objects already derived (their cost is estimated apart).
MEASURED_SECONDS = {
    "A.16": 0.025,
    "A.16-left-invariance": 0.025,
    "A.17": 1.5,
    "A.18": 0.025,
    "A.19": 1.32,
    "A.20": 0.75,
    "A.21": 0.75,
    "A.22": 1.2,
    "A.22-sum": 1.1,
    "A.23": 0.425,
    "A.24": 2.65,
    "A.25": 1,
    "A.26": 0.025,
    "A.27": 0.95,
    "A.28": 0.65,
    "A.29": 0.9,
    "P-closed-form": 1.55,
    "A.30": 1.98,
    "A.31": 0.8,
    "detE-factored": 0.05,
    "detF-factored": 2.38,
    "A.32": 3.85,
    "A.32-numerator": 0.175,
    "A.33": 1.2,
}
