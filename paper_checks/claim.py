"""The claim record and the context a check runs in.

A check is a function ``check(ctx) -> Claim`` registered with :func:`check`.  It states the
paper's words, the reading it uses, and *computes* its verdict; the runner times it and turns
an exception into an ``unresolved`` verdict that carries the error.
"""

from __future__ import annotations

import random
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any

__all__ = [
    "STATUSES",
    "STRENGTHS",
    "RIGOROUS",
    "SCOPES",
    "Claim",
    "Part",
    "Context",
    "Bounded",
    "TooLarge",
    "NotApplicable",
    "check",
    "estimate",
    "ESTIMATES",
    "plan",
    "Timer",
    "apply_strength_rule",
    "apply_parts_rule",
    "apply_bound_rule",
    "compose",
    "weakest",
    "strongest",
    "sz_bound",
    "missing_bounds",
]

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
    scope_words: str = ""
    """The paper's words that set :attr:`scope` (``"any rotation"``, ``"tend to"``, ``"with Nc = 5 ... converges"``)."""

    def __post_init__(self) -> None:
        if self.status not in STATUSES:
            raise ValueError(f"unknown status {self.status!r}; expected one of {STATUSES}")
        if self.strength is not None and self.strength not in STRENGTHS:
            raise ValueError(f"unknown strength {self.strength!r}; expected one of {STRENGTHS}")
        if self.scope not in SCOPES:
            raise ValueError(f"unknown scope {self.scope!r}; expected one of {SCOPES}")
        if self.evidence.get("parts"):  # the verdict of a claim with parts is their conjunction
            apply_parts_rule(self)

    def to_json(self) -> dict:
        return asdict(self)


@dataclass
class Part:
    """One of the things a claim's sentence asserts, with its own verdict, strength and numbers.

    A claim whose sentence asserts several things lists them in ``evidence["parts"]`` (as
    :meth:`to_json` dicts); the runner composes the claim's verdict from them (:func:`compose`).
    """

    name: str
    """Short key of the part, e.g. ``"converges"``."""
    asserts: str
    """The words of the sentence this part checks (the paper's, or the reading of them)."""
    status: str
    """One of :data:`STATUSES` (``corrected``: false as printed, a corrected form was checked)."""
    strength: str | None
    """One of :data:`STRENGTHS` (``None`` only when undecided)."""
    scope: str = "continuum"
    """What the part quantifies over, one of :data:`SCOPES`."""
    numbers: dict = field(default_factory=dict)
    """The computed values the part's verdict rests on (JSON-serialisable)."""
    summary: str = ""
    """One line composed from :attr:`numbers`."""

    def __post_init__(self) -> None:
        if self.status not in STATUSES:
            raise ValueError(f"unknown status {self.status!r} of part {self.name!r}")
        if self.strength is not None and self.strength not in STRENGTHS:
            raise ValueError(f"unknown strength {self.strength!r} of part {self.name!r}")
        if self.scope not in SCOPES:
            raise ValueError(f"unknown scope {self.scope!r} of part {self.name!r}")

    def to_json(self) -> dict:
        return asdict(self)


def weakest(strengths) -> str | None:
    """The weakest of the given strengths (``None`` if one is ``None`` or there is none)."""
    strengths = list(strengths)
    if not strengths or any(s is None for s in strengths):
        return None
    return max(strengths, key=STRENGTHS.index)


def strongest(strengths) -> str | None:
    """The strongest of the given strengths, ignoring ``None`` (``None`` if there is none)."""
    strengths = [s for s in strengths if s is not None]
    return min(strengths, key=STRENGTHS.index) if strengths else None


def _part_after_strength_rule(part: dict) -> dict:
    """A part decided on numerical evidence alone about a continuum is undecided (as a claim would be)."""
    if part["status"] != "unresolved" and (
        part.get("strength") is None
        or (part.get("scope", "continuum") == "continuum" and part["strength"] not in RIGOROUS)
    ):
        part = dict(part, numerical_verdict=part["status"], status="unresolved")
    return part


def compose(parts, correction: str | None = None) -> tuple[str, str | None, str]:
    """The verdict of a claim from its parts: ``(status, strength, scope)``.

    The rule, in one place: a claim whose sentence asserts several things ``holds`` only if every
    part holds (strength: the weakest of the parts).  If a part ``fails`` (or holds only
    ``corrected``), the conjunction is false: the claim is ``corrected`` when the check states what
    holds instead (``correction``; strength: the weakest of the decided parts), and ``fails``
    otherwise (strength: the strongest refutation among the failing parts).  Otherwise (a part
    undecided, none false) it is ``unresolved``.  Each part first goes through the strength rule
    (a part about a continuum decided on numerical evidence alone is undecided).  The scope is
    ``continuum`` if any part's is.

    Parameters
    ----------
    parts : list of Part or dict
        The parts (``Part`` or its :meth:`Part.to_json`).
    correction : str or None
        What holds instead, if the check found it.

    Examples
    --------
    >>> ok = Part("a", "x converges", "holds", "numerical", "instance")
    >>> bad = Part("b", "and x grows", "fails", "numerical", "instance")
    >>> compose([ok, ok])
    ('holds', 'numerical', 'instance')
    >>> compose([ok, bad]), compose([ok, bad], correction="x converges, x shrinks")[0]
    (('fails', 'numerical', 'instance'), 'corrected')
    """
    parts = [_part_after_strength_rule(p.to_json() if isinstance(p, Part) else dict(p)) for p in parts]
    if not parts:
        raise ValueError("a claim composed from parts needs at least one part")
    scope = "continuum" if any(p.get("scope", "continuum") == "continuum" for p in parts) else "instance"
    false = [p for p in parts if p["status"] in ("fails", "corrected")]
    if false:
        if correction:
            decided = [p["strength"] for p in parts if p["status"] != "unresolved"]
            return "corrected", weakest(decided), scope
        return "fails", strongest(p["strength"] for p in false), scope
    if any(p["status"] == "unresolved" for p in parts):
        return "unresolved", None, scope
    return "holds", weakest(p["strength"] for p in parts), scope


def apply_parts_rule(claim: Claim) -> Claim:
    """Give a claim with ``evidence["parts"]`` the verdict :func:`compose` gives its parts (in place).

    Called when the claim is made and again by the runner.  A check gives no verdict of its own
    for such a claim (``status`` left ``"unresolved"``); if it does and it differs, the composed one
    wins and ``evidence["parts_rule"]`` says what the check had said.  A correction is dropped when
    every part holds (nothing to correct).
    """
    parts = claim.evidence.get("parts")
    if not parts:
        return claim
    status, strength, scope = compose(parts, claim.correction)
    if claim.status != "unresolved" and (status, strength, scope) != (claim.status, claim.strength, claim.scope):
        claim.evidence["parts_rule"] = (
            f"the check said {claim.status!r} ({claim.strength}, {claim.scope}); "
            f"its parts give {status!r} ({strength}, {scope})"
        )
    claim.status, claim.strength, claim.scope = status, strength, scope
    if status == "holds":
        claim.correction = None
    return claim


def sz_bound(degree: int, values: int, points: int, what: str = "", sample_set: str = "") -> dict:
    """One Schwartz-Zippel bound as numbers: a nonzero polynomial of degree <= ``degree`` vanishes at
    ``points`` independent uniform points of a set of ``values`` values per coordinate with
    probability at most ``(degree/values)^points``.

    Examples
    --------
    >>> sz_bound(10, 2**32 + 1, 3)["error_bound"] < 1e-25
    True
    """
    if not (
        isinstance(degree, int)
        and degree >= 0
        and isinstance(values, int)
        and values > 1
        and isinstance(points, int)
        and points > 0
    ):
        raise ValueError(
            f"a Schwartz-Zippel bound needs integers degree >= 0, values > 1, points > 0; "
            f"got {degree!r}, {values!r}, {points!r}"
        )
    bound = min(1.0, (degree / values) ** points)
    return {
        "what": what,
        "degree": degree,
        "sample_set": sample_set,
        "values": values,
        "points": points,
        "error_bound": float(f"{bound:.3e}") if bound else 0.0,
    }


def missing_bounds(evidence: dict) -> str | None:
    """Why a probabilistic verdict's evidence does not state its bound as numbers, or ``None`` if it does.

    Required: ``evidence["random_points"]["bounds"]``, a non-empty list of :func:`sz_bound` records
    (integer degree, values and points, a float error bound in ``[0, 1)``) and ``"seed"``.
    """
    rp = evidence.get("random_points")
    if not isinstance(rp, dict):
        return "no random_points record"
    if "seed" not in rp:
        return "random_points has no seed"
    bounds = rp.get("bounds")
    if not isinstance(bounds, list) or not bounds:
        return "random_points has no list of bounds"
    for b in bounds:
        if not isinstance(b, dict):
            return f"a bound is not a record: {b!r}"
        for key in ("degree", "values", "points"):
            if not isinstance(b.get(key), int) or isinstance(b.get(key), bool):
                return f"a bound's {key} is not an integer: {b.get(key)!r}"
        err = b.get("error_bound")
        if not isinstance(err, float) or not 0.0 <= err < 1.0:
            return f"a bound's error_bound is not a number in [0, 1): {err!r}"
        if b["points"] <= 0 or b["values"] <= 1:
            return f"a bound needs points > 0 and values > 1: {b!r}"
    return None


def apply_bound_rule(claim: Claim) -> Claim:
    """A ``probabilistic`` verdict whose evidence does not state its bound as numbers is undecided (in place)."""
    if claim.strength == "probabilistic" and claim.status != "unresolved":
        why = missing_bounds(claim.evidence)
        if why:
            claim.evidence["bound_rule"] = f"a probabilistic verdict must state its Schwartz-Zippel bound: {why}"
            claim.evidence["numerical_verdict"] = claim.status
            claim.evidence["summary"] = (
                f"undecided by the bound rule ({why}); the check suggested "
                f"{claim.status!r}: " + str(claim.evidence.get("summary", ""))
            )
            claim.status = "unresolved"
    return claim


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
            f"one of {', '.join(s for s in STRENGTHS if s in RIGOROUS)}"
        )
    else:
        return claim
    claim.evidence["numerical_verdict"] = claim.status
    claim.evidence["summary"] = (
        f"undecided by the strength rule ({claim.evidence['strength_rule']}); "
        f"the check suggested {claim.status!r}: " + str(claim.evidence.get("summary", ""))
    )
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


class Bounded:
    """A small least-recently-used cache with a size limit (``key in cache``, ``cache[key]``, ``cache[key] = value``).

    For results the claims of one process share (rows, samples); unlike ``functools.lru_cache``
    a caller can ask whether a key is there (to leave cached work out of a budget estimate).

    Examples
    --------
    >>> c = Bounded(2); c["a"] = 1; c["b"] = 2; c["c"] = 3
    >>> "a" in c, c["c"], len(c)
    (False, 3, 2)
    """

    def __init__(self, maxsize: int) -> None:
        from collections import OrderedDict

        self.maxsize = int(maxsize)
        self._data: OrderedDict = OrderedDict()

    def __contains__(self, key) -> bool:
        return key in self._data

    def __getitem__(self, key):
        self._data.move_to_end(key)
        return self._data[key]

    def __setitem__(self, key, value) -> None:
        self._data[key] = value
        self._data.move_to_end(key)
        while len(self._data) > self.maxsize:
            self._data.popitem(last=False)

    def __len__(self) -> int:
        return len(self._data)

    def clear(self) -> None:
        self._data.clear()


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


def plan(ctx: Context, ids, budget: float | None = None) -> dict:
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
            "checks: "
            + ", ".join(f"{k} {v:.0f} s" for k, v in top)
            + " (raise it with --budget, or choose a smaller --n, or fewer claims with --only)"
        )
    return est


def check(claim_id: str) -> Callable:
    """Register ``func(ctx) -> Claim`` as the check of ``claim_id``."""

    def register(func: Callable[[Context], Claim]) -> Callable[[Context], Claim]:
        if claim_id in REGISTRY:
            raise ValueError(f"claim {claim_id} registered twice")
        REGISTRY[claim_id] = func
        func.claim_id = claim_id  # type: ignore[attr-defined]  # the registry reads it back from the function
        return func

    return register


class Timer:
    """Wall-clock timer: ``with Timer() as t: ...; t.seconds``."""

    def __enter__(self) -> Timer:
        self._start = time.perf_counter()
        self.seconds = 0.0
        return self

    def __exit__(self, *exc: Any) -> None:
        self.seconds = time.perf_counter() - self._start
