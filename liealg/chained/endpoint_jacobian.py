"""The endpoint map of the (2,n) chained system as exact polynomials, and the rank of its Jacobian.

The endpoint map (10)/(A.17) of ``Nc`` held moves ``(v_j, w_j)`` started at the identity is a
polynomial map ``s : Q^{2 Nc} -> Q^n``:

- :func:`endpoint_polys` — ``s`` as polynomials of a sympy ring over ``QQ`` (built with the group
  law of :mod:`liealg.chained.group`, nothing re-implemented);
- :func:`jacobian_at` / :func:`jacobian_rank_at` / :func:`jacobian_rank_mod_p` — ``ds/dnu`` at an
  exact point by forward jets through the group law, and its rank over ``Q`` or modulo a prime;
- :func:`generic_jacobian_rank` — the generic rank a point certifies (point rank <= generic rank
  <= ``min(n, 2 Nc)``).

Indices are 0-based in code (``s[0]`` is the paper's ``s_1``).
"""

from __future__ import annotations

import random
from collections.abc import Sequence
from fractions import Fraction

import flint
from sympy import QQ
from sympy.polys.rings import ring

from ..exact.qq import exact_rank, to_fraction
from .group import endpoint

__all__ = [
    "controls_ring",
    "endpoint_polys",
    "jacobian_at",
    "jacobian_rank_at",
    "jacobian_rank_mod_p",
    "generic_jacobian_rank",
    "JACOBIAN_PRIME",
]


def controls_ring(nc: int, eliminate: bool = False):
    """The ring ``Q[v_1..v_Nc, w_1..w_Nc]`` and the control lists ``(vs, ws)`` in it.

    With ``eliminate=True`` the ring is ``Q[v_1..v_{Nc-1}, w_1..w_{Nc-1}]`` and
    ``v_Nc = -(v_1+...+v_{Nc-1})``, ``w_Nc = -(w_1+...+w_{Nc-1})``: the quotient of the full
    ring by ``(s_1, s_2)``, a ring isomorphism (so a Groebner basis ``{1}`` transfers).

    Examples
    --------
    >>> R, vs, ws = controls_ring(2, eliminate=True)
    >>> vs, ws
    ([v1, -v1], [w1, -w1])
    """
    if nc < 1:
        raise ValueError(f"Nc must be >= 1, got {nc}")
    free = nc - 1 if eliminate else nc
    names = [f"v{j}" for j in range(1, free + 1)] + [f"w{j}" for j in range(1, free + 1)]
    if not names:  # Nc = 1 eliminated: v_1 = w_1 = 0, use a dummy ring
        R, _ = ring("t", QQ)
        return R, [R.zero], [R.zero]
    R, *gens = ring(",".join(names), QQ)
    vs, ws = list(gens[:free]), list(gens[free:])
    if eliminate:
        vs.append(-sum(vs, R.zero))
        ws.append(-sum(ws, R.zero))
    return R, vs, ws


def endpoint_polys(n: int, nc: int, eliminate: bool = False):
    """The endpoint map from the identity, ``s = e^{Y_1}(0) ... e^{Y_Nc}(0)``, as ring elements.

    Returns ``(R, vs, ws, s)`` with ``s`` a list of ``n`` elements of ``R`` (see
    :func:`controls_ring` for ``eliminate``).

    Examples
    --------
    >>> R, vs, ws, s = endpoint_polys(3, 1)
    >>> s
    [v1, w1, 1/2*v1*w1]
    """
    R, vs, ws = controls_ring(nc, eliminate)
    return R, vs, ws, endpoint(vs, ws, n=n)


class _Jet:
    """A first-order jet ``value + sum_i grad_i d_i`` over Fractions (forward differentiation)."""

    __slots__ = ("val", "grad")

    def __init__(self, val, grad):
        self.val, self.grad = val, grad

    @staticmethod
    def _lift(x):
        return x if isinstance(x, _Jet) else _Jet(x, None)

    def __add__(self, o):
        o = self._lift(o)
        if o.grad is None:
            return _Jet(self.val + o.val, self.grad)
        if self.grad is None:
            return _Jet(self.val + o.val, o.grad)
        return _Jet(self.val + o.val, [a + b for a, b in zip(self.grad, o.grad)])

    __radd__ = __add__

    def __neg__(self):
        return _Jet(-self.val, None if self.grad is None else [-a for a in self.grad])

    def __sub__(self, o):
        return self + (-self._lift(o))

    def __rsub__(self, o):
        return (-self) + o

    def __mul__(self, o):
        o = self._lift(o)
        if o.grad is None:
            return _Jet(self.val * o.val, None if self.grad is None else [a * o.val for a in self.grad])
        if self.grad is None:
            return _Jet(self.val * o.val, [self.val * b for b in o.grad])
        return _Jet(self.val * o.val, [self.val * b + o.val * a for a, b in zip(self.grad, o.grad)])

    __rmul__ = __mul__


def jacobian_at(n: int, vs: Sequence, ws: Sequence) -> list[list[Fraction]]:
    """The exact ``n x 2 Nc`` Jacobian ``ds/d(v, w)`` at a rational point (forward jets through the group law).

    Examples
    --------
    >>> [[str(x) for x in row] for row in jacobian_at(3, [1], [2])]
    [['1', '0'], ['0', '1'], ['1', '1/2']]
    """
    point = [to_fraction(x) for x in list(vs) + list(ws)]
    size = len(point)
    jets = []
    for i, x in enumerate(point):
        grad = [Fraction(0)] * size
        grad[i] = Fraction(1)
        jets.append(_Jet(x, grad))
    nc = len(vs)
    s = endpoint(jets[:nc], jets[nc:], n=n)
    return [list(c.grad) if isinstance(c, _Jet) and c.grad is not None else [Fraction(0)] * size for c in s]


def jacobian_rank_at(n: int, vs: Sequence, ws: Sequence) -> int:
    """Exact rank of ``ds/d(v, w)`` (an ``n x 2 Nc`` matrix) at a rational point.

    The Jacobian comes from forward jets through the group law (:func:`jacobian_at`), its rank
    from python-flint ``fmpq_mat``.

    Examples
    --------
    >>> jacobian_rank_at(4, [1, 2], [3, 5])
    4
    """
    return exact_rank(jacobian_at(n, vs, ws))


#: The prime of :func:`jacobian_rank_mod_p` (a Mersenne prime, larger than every factorial denominator met).
JACOBIAN_PRIME = 2**61 - 1


class _ModJet:
    """A first-order jet over ``Z/p`` (Fractions are mapped by their inverse denominators mod p)."""

    __slots__ = ("val", "grad")
    p = JACOBIAN_PRIME

    def __init__(self, val, grad):
        self.val, self.grad = val, grad

    @classmethod
    def _lift(cls, x):
        if isinstance(x, _ModJet):
            return x
        x = to_fraction(x) if not isinstance(x, int) else x
        if isinstance(x, Fraction):
            x = x.numerator * pow(x.denominator, -1, cls.p)
        return _ModJet(x % cls.p, None)

    def __add__(self, o):
        o, p = self._lift(o), self.p
        if o.grad is None or self.grad is None:
            return _ModJet((self.val + o.val) % p, self.grad if o.grad is None else o.grad)
        return _ModJet((self.val + o.val) % p, [(a + b) % p for a, b in zip(self.grad, o.grad)])

    __radd__ = __add__

    def __neg__(self):
        return _ModJet(-self.val % self.p, None if self.grad is None else [-a % self.p for a in self.grad])

    def __sub__(self, o):
        return self + (-self._lift(o))

    def __rsub__(self, o):
        return (-self) + o

    def __mul__(self, o):
        o, p = self._lift(o), self.p
        if o.grad is None:
            return _ModJet(self.val * o.val % p, None if self.grad is None else [a * o.val % p for a in self.grad])
        if self.grad is None:
            return _ModJet(self.val * o.val % p, [self.val * b % p for b in o.grad])
        return _ModJet(self.val * o.val % p, [(self.val * b + o.val * a) % p for a, b in zip(self.grad, o.grad)])

    __rmul__ = __mul__


def jacobian_rank_mod_p(n: int, vs: Sequence[int], ws: Sequence[int]) -> int:
    """Rank modulo :data:`JACOBIAN_PRIME` of ``ds/d(v, w)`` at an integer point: a lower bound of the exact rank.

    At an integer point every entry is a rational whose denominator divides a product of
    factorials ``k!`` with ``k < n < p``, so it reduces mod ``p``; a minor nonzero mod ``p`` is a
    nonzero rational, hence rank over ``Q`` >= rank mod ``p``.  About 30x faster than Fractions.

    Examples
    --------
    >>> jacobian_rank_mod_p(4, [1, 2], [3, 5])
    4
    """
    if not all(isinstance(x, int) or to_fraction(x).denominator == 1 for x in list(vs) + list(ws)):
        raise ValueError("the modular rank needs an integer point")
    point = [int(to_fraction(x)) for x in list(vs) + list(ws)]
    size = len(point)
    jets = [_ModJet(x % JACOBIAN_PRIME, [1 if j == i else 0 for j in range(size)]) for i, x in enumerate(point)]
    nc = len(vs)
    s = endpoint(jets[:nc], jets[nc:], n=n)
    rows = [c.grad if isinstance(c, _ModJet) and c.grad is not None else [0] * size for c in s]
    return flint.nmod_mat(n, size, [x for r in rows for x in r], JACOBIAN_PRIME).rank()


def generic_jacobian_rank(n: int, nc: int, rng: random.Random | None = None, tries: int = 3) -> dict:
    """Generic rank of ``ds/dnu``, certified when a point reaches the bound ``min(n, 2 Nc)``.

    The rank at any point is at most the generic rank, which is at most ``min(n, 2 Nc)``; so one
    exact point of rank ``min(n, 2 Nc)`` certifies the generic rank.  The points are integers in
    ``[-60, 60]``; the rank is first taken modulo a large prime (:func:`jacobian_rank_mod_p`, a
    lower bound of the rank over ``Q``), and over ``Q`` (:func:`jacobian_rank_at`) when that falls
    short.  Returns a dict with ``rank``, ``upper_bound``, ``certified``, ``method`` (``"mod-p"``:
    the rank modulo :data:`JACOBIAN_PRIME`; ``"exact"``: the rank over ``Q``) and the ``point``
    (``"p/q"`` strings).

    Examples
    --------
    >>> generic_jacobian_rank(5, 2, random.Random(0))["rank"]
    4
    """
    rng = rng or random.Random(0)
    upper = min(n, 2 * nc)
    best = -1
    best_point: list = []
    method = ""
    for _ in range(tries):
        point = [rng.randint(-60, 60) for _ in range(2 * nc)]
        r = jacobian_rank_mod_p(n, point[:nc], point[nc:])
        how = "mod-p"
        if r < upper:
            r = jacobian_rank_at(n, point[:nc], point[nc:])
            how = "exact"
        if r > best:
            best, best_point, method = r, point, how
        if best == upper:
            break
    return {
        "rank": best,
        "upper_bound": upper,
        "certified": best == upper,
        "method": method,
        "point": {"v": [str(x) for x in best_point[:nc]], "w": [str(x) for x in best_point[nc:]]},
    }
