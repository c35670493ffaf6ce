"""The records of a horizon profile (:mod:`liealg.profile.horizon`): settings, one target, one row, the profile.

Also the two ways numbers are written in them: exact rationals as ``"p/q"``, floats by ``repr``.
"""

from __future__ import annotations

import random
from dataclasses import dataclass, field
from fractions import Fraction

__all__ = [
    "ProfileSettings",
    "TargetResult",
    "ProfileRow",
    "Profile",
    "STRENGTH_ORDER",
    "float_str",
    "exact_str",
    "random_controls",
]

#: The strengths of a rank or a witness, strongest first (to keep the strongest of several).
STRENGTH_ORDER = {"exact": 0, "validated": 1, "numerical": 2}


@dataclass(frozen=True)
class ProfileSettings:
    """How hard each row searches (every cap is stated in the search record of a target)."""

    seed: int = 0
    """Seed of every random point and start."""
    rank_points: int = 3
    """Random control sequences at which the Jacobian rank is evaluated (the maximum is kept)."""
    starts: int = 12
    """Seeded starts of the witness search (exact and enclosed flows), spread over the boxes; each is run with
    steps capped at 1, then free."""
    groebner_seconds: float = 20.0
    """Time limit of one Groebner basis (in a child process)."""
    tolerance: float = 1e-11
    """Residual (max-norm) under which a numerical solve counts as converged."""
    numerical_starts: int = 32
    """Seeded starts for numerical flows, spread over the boxes (one evaluation is about a millisecond)."""
    homotopies: int = 6
    """Target homotopies ``s(U0) -> target`` tried when the direct starts fail (none when the rank is below
    ``n``: the image is then a null set and a homotopy has no path to follow)."""
    dilations: tuple = (8.0, 4.0, 2.0)
    """Continuation in the target: after the direct runs, targets ``z0 + k (target - z0)`` for these ``k`` are
    solved from fresh starts and each solution followed back to ``k = 1`` (lateral moves of the car are easier
    when larger)."""
    dilation_starts: int = 16
    """Seeded starts per dilated target."""
    search_seconds: float = 30.0
    """Wall-time cap of the witness search for one target in one row (stated in the coverage)."""
    boxes: tuple = (1.0, 2.0, 4.0, 8.0)
    """Half-widths ``s`` of the start boxes ``[-s, s]^(m Nc)``; starts go to the boxes in turn."""
    max_iterations: int = 60
    """Levenberg-Marquardt iterations of one run (one flow evaluation each)."""
    move_limit: float = 32.0
    """Largest ``|u|`` a run may step to (a step beyond is rejected and damped)."""
    replay_tolerance: float = 1e-10
    """Numerical flows: a witness is reported when its ``solve_ivp`` replay is this close to the target."""
    target_time: int = 1
    """``s`` of the default targets ``exp(s Y)(z0)`` (``Y`` a top-layer bracket field)."""


@dataclass
class TargetResult:
    """Whether one target is reached with ``Nc`` moves, and the evidence."""

    target: list
    """The target state, as strings."""
    reached: bool | None
    """``True``, ``False``, or ``None`` (undecided: see ``coverage``)."""
    certificate: dict | None = None
    """``{"kind", "strength", ...}``: why ``reached`` holds."""
    witness: dict | None = None
    """``{"u": [[one string per input] per move], "strength", ...}`` when reached."""
    coverage: str | None = None
    """What the search covered when undecided."""
    search: dict | None = None
    """The search made (caps, boxes, starts, runs, evaluations, time, why it stopped, best residual)."""

    def to_json(self) -> dict:
        out: dict = {
            "target": self.target,
            "reached": self.reached,
            "certificate": self.certificate,
            "witness": self.witness,
        }
        if self.coverage is not None:
            out["coverage"] = self.coverage
        if self.search is not None:
            out["search"] = self.search
        return out

    @property
    def strength(self) -> str | None:
        src = self.witness if self.reached else self.certificate
        return None if src is None else src.get("strength")


@dataclass
class ProfileRow:
    """One control horizon."""

    nc: int
    """Number of held moves."""
    jacobian_rank: int
    """Generic rank of ``ds/du`` (certified or a lower bound: see ``rank``)."""
    rank_kind: str
    """``exact``, ``validated`` or ``numerical``."""
    rank: dict
    """The rank evidence: bound, points, minors or singular values."""
    targets: list
    """One :class:`TargetResult` per target."""
    onto: bool | None = None
    """Whether ``s`` is onto (known for the chained system only)."""
    seconds: float = 0.0
    """Wall time of the row."""
    notes: list = field(default_factory=list)
    """Remarks."""

    def to_json(self) -> dict:
        return {
            "nc": self.nc,
            "jacobian_rank": self.jacobian_rank,
            "rank_kind": self.rank_kind,
            "rank": self.rank,
            "upper_bound": self.rank.get("upper_bound"),
            "onto": self.onto,
            "targets": [t.to_json() for t in self.targets],
            "seconds": round(self.seconds, 4),
            "notes": self.notes,
        }


@dataclass
class Profile:
    """The horizon profile of a system."""

    rows: list
    flow_kind: str
    """``exact``, ``validated`` or ``numerical``: the strongest flows available."""
    flow_reason: str
    targets: list
    """The targets (as strings) and where each came from."""
    minimal_nc: dict
    """``{"full_rank", "all_targets", "all_targets_numerical"}``."""
    growth: tuple | None
    degree: int | None
    chained_n: int | None = None
    notes: list = field(default_factory=list)
    target_sources: list = field(default_factory=list)
    """Per target: where it comes from (``{"kind": "top-layer bracket flow", "bracket", "s", "flow", ...}``
    or ``{"kind": "given"}``)."""


def float_str(x: float) -> str:
    """A float as the records write it: ``repr`` (the shortest string that reads back the same double).

    Examples
    --------
    >>> float_str(0.1), float_str(2)
    ('0.1', '2.0')
    """
    return repr(float(x))


def exact_str(x) -> str:
    """An exact number as the records write it: ``"p/q"`` for a rational, ``str`` for anything else.

    Examples
    --------
    >>> from fractions import Fraction
    >>> exact_str(Fraction(6, 4)), exact_str(3)
    ('3/2', '3')
    """
    return str(Fraction(x)) if isinstance(x, (int, Fraction)) else str(x)


def random_controls(rng: random.Random, nc: int, m: int, scale: float = 0.5):
    """``nc`` moves of ``m`` inputs each, uniform in ``[-scale, scale]``, drawn from ``rng``.

    Examples
    --------
    >>> import random
    >>> moves = random_controls(random.Random(0), 2, 3)
    >>> len(moves), len(moves[0]), all(abs(u) <= 0.5 for move in moves for u in move)
    (2, 3, True)
    """
    return [[scale * (2 * rng.random() - 1) for _ in range(m)] for _ in range(nc)]
