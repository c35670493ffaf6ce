"""The claim record and the context a check runs in.

A check is a function ``check(ctx) -> Claim`` registered with :func:`check`.  It states the
paper's words, the reading it uses, and *computes* its verdict; the runner times it and turns
an exception into an ``unresolved`` verdict that carries the error.
"""
from __future__ import annotations

import random
import time
from dataclasses import asdict, dataclass, field
from typing import Any, Callable

__all__ = ["STATUSES", "STRENGTHS", "RIGOROUS", "SCOPES", "Claim", "Context", "TooLarge", "NotApplicable",
           "check", "estimate", "ESTIMATES", "plan", "Timer", "apply_strength_rule"]

#: The four verdicts, in the order the summary line lists them.
STATUSES = ("holds", "corrected", "fails", "unresolved")

#: How sure a verdict is, strongest first.
#:
#: ``proof``
#:     an argument valid for every size, whose steps the engine re-checks;
#: ``exact``
#:     exact computation (rational or polynomial arithmetic), for the sizes in ``sizes``;
#: ``probabilistic``
#:     exact arithmetic at random points; the evidence gives the points, the seed and the
#:     Schwartz-Zippel bound on a false verdict;
#: ``validated``
#:     ball or interval arithmetic with rigorous error bounds (python-flint's arb);
#: ``numerical``
#:     floating point (or mpmath) without rigorous bounds: searches, simulations.
STRENGTHS = ("proof", "exact", "probabilistic", "validated", "numerical")

#: The strengths on which a claim about a continuum may be decided.
RIGOROUS = frozenset(STRENGTHS[:4])

#: What a claim quantifies over: ``continuum`` ("every", "only", "requires", "impossible", ...:
#: decided only on a rigorous strength), or ``instance`` (one given computation, such as a
#: simulation from given data, which may be decided on ``numerical`` strength).
SCOPES = ("continuum", "instance")


@dataclass
class Claim:
    """One claim of the paper and the verdict of its check.

    The field names are the keys of the ``--json`` output (a public interface).
    """

    id: str
    """Claim id, e.g. ``"D2"`` or ``"A.22"``."""
    ref: str
    """Where the paper says it, e.g. ``"Definition 2, eq. (6)"``."""
    statement: str
    """The claim as printed (formulas in plain text or LaTeX)."""
    reading: str
    """The reading of the printed text that was checked (the transcription notes ambiguities)."""
    statement_tex: str | None = None
    """The printed formula in LaTeX (:mod:`paper_checks.printed`), ``None`` for a claim in prose."""
    status: str = "unresolved"
    """One of :data:`STATUSES`."""
    strength: str | None = None
    """How sure the verdict is, one of :data:`STRENGTHS` (``None`` only for a check that crashed)."""
    scope: str = "continuum"
    """What the claim quantifies over, one of :data:`SCOPES`; see :func:`apply_strength_rule`."""
    correction: str | None = None
    """For ``corrected``: the formula that holds, checked the same way."""
    method: str = ""
    """How the verdict was computed (exact ring arithmetic, Schwartz-Zippel points, ...)."""
    sizes: dict = field(default_factory=dict)
    """The sizes covered, e.g. ``{"n": 5, "Nc": [3, 4, 5]}``; what is not covered is not claimed."""
    evidence: dict = field(default_factory=dict)
    """JSON-serialisable evidence; always has a one-line ``"summary"``."""
    seconds: float = 0.0
    """Wall time of the check."""

    def __post_init__(self) -> None:
        if self.status not in STATUSES:
            raise ValueError(f"unknown status {self.status!r}; expected one of {STATUSES}")
        if self.strength is not None and self.strength not in STRENGTHS:
            raise ValueError(f"unknown strength {self.strength!r}; expected one of {STRENGTHS}")
        if self.scope not in SCOPES:
            raise ValueError(f"unknown scope {self.scope!r}; expected one of {SCOPES}")

    def to_json(self) -> dict:
        return asdict(self)


def apply_strength_rule(claim: Claim) -> Claim:
    """Enforce the strength rule on a claim, in place, and return it.

    A decided verdict (``holds``, ``corrected``, ``fails``) needs a strength.  A claim whose
    :attr:`~Claim.scope` is ``continuum`` may be decided only on a strength in :data:`RIGOROUS`;
    decided on ``numerical`` evidence alone it becomes ``unresolved``, and its evidence keeps the
    verdict the numerics suggested (``numerical_verdict``) and why it was not given
    (``strength_rule``).  A claim about one given computation (``scope = "instance"``) may be
    decided on ``numerical`` strength.

    Examples
    --------
    >>> c = Claim("X", "", "every x", "", status="holds", strength="numerical", evidence={"summary": "s"})
    >>> apply_strength_rule(c).status, c.evidence["numerical_verdict"]
    ('unresolved', 'holds')
    """
    if claim.status == "unresolved":
        return claim
    if claim.strength is None:
        claim.evidence["strength_rule"] = f"the check decided {claim.status!r} without saying how sure it is"
    elif claim.scope == "continuum" and claim.strength not in RIGOROUS:
        claim.evidence["strength_rule"] = (
            f"the check decided {claim.status!r} on {claim.strength} evidence alone; a claim over a continuum needs "
            f"one of {', '.join(s for s in STRENGTHS if s in RIGOROUS)}")
    else:
        return claim
    claim.evidence["numerical_verdict"] = claim.status
    claim.evidence["summary"] = (f"undecided by the strength rule ({claim.evidence['strength_rule']}); "
                                 f"the check suggested {claim.status!r}: " + str(claim.evidence.get("summary", "")))
    claim.status = "unresolved"
    return claim


@dataclass
class Context:
    """What a check may depend on: the size asked for, the seed, and a progress callback."""

    n: int
    """Dimension of the (2,n) chained system the run is about."""
    seed: int = 0
    """Seed of every random point; each claim draws from its own stream (see :meth:`rng`)."""
    nc_max: int | None = None
    """Largest control horizon for identities that do not depend on n (default: n)."""
    progress: Callable[[str], None] = lambda message: None
    """Called with a short message on long work; the CLI prints it on stderr."""
    budget: float = 600.0
    """Seconds a single check may plan to spend; a check whose estimate exceeds it raises
    :class:`TooLarge` instead of starting (see :meth:`require`)."""

    def require(self, estimate_seconds: float, what: str) -> None:
        """Refuse work estimated to take longer than :attr:`budget`."""
        if estimate_seconds > self.budget:
            raise TooLarge(
                f"{what}: estimated {estimate_seconds:.3g} s exceeds the budget of "
                f"{self.budget:.3g} s (raise it with --budget, or choose a smaller size)"
            )

    def rng(self, claim_id: str) -> random.Random:
        """A random stream that depends only on the seed and the claim id (not on run order)."""
        return random.Random(f"{self.seed}:{claim_id}")


class TooLarge(Exception):
    """A computation refused because its estimated time exceeds the budget."""


class NotApplicable(Exception):
    """The claim says nothing at this size (e.g. an Appendix object needs Nc >= 3 but n = 2).

    The runner lists such a claim as skipped, with the reason, instead of giving it a verdict.
    """


#: id -> check function, in registration order.
REGISTRY: dict[str, Callable[[Context], Claim]] = {}

#: id -> ``estimate(ctx) -> seconds``, a conservative cost of the check at ``ctx``'s size (checks
#: whose cost grows with ``n``; the others are cheap or fixed-size and have none).
ESTIMATES: dict[str, Callable[[Context], float]] = {}

#: What :func:`plan` counts for a check without an estimate: the checks whose size does not depend on
#: n (Remark 3, the simulations) take 1-12 s each on the reference machine under load.
FIXED_SIZE_SECONDS = 12.0


def estimate(claim_id: str) -> Callable:
    """Register ``func(ctx) -> seconds`` as the cost estimate of ``claim_id`` (see :func:`plan`)."""

    def register(func: Callable[[Context], float]) -> Callable[[Context], float]:
        ESTIMATES[claim_id] = func
        return func

    return register


def plan(ctx: "Context", ids, budget: float | None = None) -> dict:
    """Estimate a run up front: ``{id: seconds}`` for the checks that have an estimate.

    Raises :class:`TooLarge` when the estimates add up to more than ``budget`` (default
    ``ctx.budget``), so that the run is refused before any work, naming its largest checks.  A check
    estimated above ``ctx.budget`` on its own counts 0 s: it refuses itself when it runs
    (``unresolved`` with the reason, see :meth:`Context.require`).
    """
    budget = ctx.budget if budget is None else budget
    est = {}
    for cid in ids:
        if cid in ESTIMATES:
            try:
                est[cid] = float(ESTIMATES[cid](ctx))
            except NotApplicable:
                continue
        else:  # a check of fixed size (Remark 3 at n = 4, the simulations at n = 5)
            est[cid] = FIXED_SIZE_SECONDS
    total = sum(v for v in est.values() if v <= ctx.budget)
    if total > budget:
        top = sorted(((k, v) for k, v in est.items() if v <= ctx.budget), key=lambda kv: -kv[1])[:4]
        raise TooLarge(
            f"the run for n = {ctx.n} is estimated at {total:.0f} s, over the budget of {budget:.0f} s; the largest "
            "checks: " + ", ".join(f"{k} {v:.0f} s" for k, v in top)
            + " (raise it with --budget, or choose a smaller --n, or fewer claims with --only)")
    return est


def check(claim_id: str) -> Callable:
    """Register ``func(ctx) -> Claim`` as the check of ``claim_id``."""

    def register(func: Callable[[Context], Claim]) -> Callable[[Context], Claim]:
        if claim_id in REGISTRY:
            raise ValueError(f"claim {claim_id} registered twice")
        REGISTRY[claim_id] = func
        func.claim_id = claim_id
        return func

    return register


class Timer:
    """Wall-clock timer: ``with Timer() as t: ...; t.seconds``."""

    def __enter__(self) -> "Timer":
        self._start = time.perf_counter()
        self.seconds = 0.0
        return self

    def __exit__(self, *exc: Any) -> None:
        self.seconds = time.perf_counter() - self._start
