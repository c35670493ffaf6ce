"""The records of a horizon profile (:mod:`liealg.horizon_profile`): settings, one target, one row, the profile.

Also the two ways numbers are written in them: exact rationals as ``"p/q"``, floats by ``repr``.
"""
from __future__ import annotations

import random
from dataclasses import dataclass, field
from fractions import Fraction

__all__ = ["ProfileSettings", "TargetResult", "ProfileRow", "Profile"]

STRENGTH_ORDER = {"exact": 0, "validated": 1, "numerical": 2}


@dataclass(frozen=True)
class ProfileSettings:
    """How hard each row searches."""

    seed: int = 0
    """Seed of every random point and start."""
    rank_points: int = 3
    """Random control sequences at which the Jacobian rank is evaluated (the maximum is kept)."""
    starts: int = 12
    """Seeded starts of the Gauss-Newton search for a witness."""
    groebner_seconds: float = 20.0
    """Time limit of one Groebner basis (in a child process)."""
    tolerance: float = 1e-11
    """Residual (max-norm) under which a numerical solve counts as converged."""
    numerical_starts: int = 6
    """Starts for numerical flows (each evaluation integrates the variational equations)."""
    homotopies: int = 6
    search_seconds: float = 60.0
    """Wall-time cap of the witness search for one target in one row (stated in the coverage)."""
    """Target homotopies ``s(U0) -> target`` tried when the direct starts fail (3 for numerical flows, none when
    the rank is below ``n``: the image is then a null set and a homotopy has no path to follow)."""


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

    def to_json(self) -> dict:
        out = {"target": self.target, "reached": self.reached, "certificate": self.certificate, "witness": self.witness}
        if self.coverage is not None:
            out["coverage"] = self.coverage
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
        return {"nc": self.nc, "jacobian_rank": self.jacobian_rank, "rank_kind": self.rank_kind, "rank": self.rank,
                "upper_bound": self.rank.get("upper_bound"), "onto": self.onto,
                "targets": [t.to_json() for t in self.targets], "seconds": round(self.seconds, 4), "notes": self.notes}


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

def _dec(x: float) -> str:
    return repr(float(x))


def _exact_str(x) -> str:
    return str(Fraction(x)) if isinstance(x, (int, Fraction)) else str(x)


def _random_controls(rng: random.Random, nc: int, m: int, scale: float = 0.5):
    return [[scale * (2 * rng.random() - 1) for _ in range(m)] for _ in range(nc)]

