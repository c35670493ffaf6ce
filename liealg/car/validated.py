"""Validated (ball-arithmetic) held-control flows of the car (7), and a Krawczyk existence test.

For the car ``z = (xc, yc, θ, φ)``, ``z' = u1 (cos θ, sin θ, tan φ / l, 0) + u2 e_4`` (eq. (7)),
one move holds ``(u1, u2) = (a, b)`` for ``Te = 1``.  With ``φ(t) = φ0 + b t`` the heading is

    θ(t) = θ0 + a g(t),   g(t) = -(1/(l b)) log(cos(φ0 + b t) / cos φ0)   (g(t) = t tan φ0 / l if b = 0),

so the position moves by ``a e^{iθ0} I(a)`` in the complex plane ``xc + i yc``, with

    I(a) = ∫_0^1 exp(i a g(t)) dt,    I'(a) = ∫_0^1 i g(t) exp(i a g(t)) dt.

Both integrands are analytic near ``[0, 1]`` while ``|φ| < π/2`` on the move, and
``flint.acb.integral`` encloses them rigorously (the branch cut of ``log`` is checked through the
``analytic`` flag).  A parameter given as a ball (e.g. a speed ranging over a box) gives an
enclosure valid for every value in the ball, which yields a Jacobian enclosure over a box and so a
Krawczyk test (:func:`krawczyk_three_moves`): if ``K(X) ⊂ int X`` the system has exactly one root
in ``X``; if ``K(X) ∩ X = ∅`` it has none.

``max_t |θ(t)|`` is bounded rigorously by the rule used in :func:`liealg.car.moves.theta_max_abs`:
``θ' = u1 tan φ / l`` vanishes only where ``φ = 0``, so on a move the extremes of ``θ`` are at its
ends and at ``t = -φ0/b`` when that lies in ``(0, 1)``; the steering rates ``b`` are exact rationals
here, so that time is exact.

Everything returned is plain data: ``flint.arb`` balls, or strings and booleans in the records.
"""

from __future__ import annotations

import math  # noqa: F401  (the doctests use it)
from collections.abc import Sequence
from dataclasses import dataclass, field
from fractions import Fraction

from flint import acb, arb, ctx

__all__ = [
    "g_factory",
    "PREC",
    "to_arb",
    "ball_record",
    "heading_integral_arb",
    "move_integrals_arb",
    "moves_arb",
    "theta_max_abs_arb",
    "three_move_system",
    "upper_decimal",
    "refine_three_moves",
    "KrawczykResult",
    "krawczyk_three_moves",
]

#: Working precision (bits) of the validated computations.
PREC = 128


def to_arb(x) -> arb:
    """An ``arb`` ball containing ``x`` (int, Fraction, decimal string or arb), at the current precision.

    Decimal strings are read exactly as rationals (``Fraction``) first.

    Examples
    --------
    >>> to_arb("0.25").mid() == arb(1) / 4
    True
    """
    if isinstance(x, arb):
        return x
    if isinstance(x, str):
        x = Fraction(x)
    if isinstance(x, int):
        return arb(x)
    if isinstance(x, Fraction):
        return arb(x.numerator) / arb(x.denominator)
    raise TypeError(f"cannot enclose {x!r} exactly (give an int, a Fraction, a decimal string or an arb)")


def ball_record(x: arb, digits: int = 25) -> dict:
    """``{"mid": ..., "rad": ...}`` decimal strings of a ball (the radius is rounded up by arb)."""
    return {"mid": x.mid().str(digits, radius=False), "rad": x.rad().str(3, radius=False)}


def heading_integral_arb(phi0: Fraction, b: Fraction, l=1) -> arb:
    """``G = (1/l) ∫_0^1 tan(φ0 + b t) dt``, the heading change per unit of speed of one move (ball).

    ``-(1/(l b)) log(cos(φ0 + b)/cos φ0)``, or ``tan φ0 / l`` when ``b = 0``; requires
    ``|φ0|, |φ0 + b| < π/2``.

    Examples
    --------
    ``-2 ln cos(1/2)``:

    >>> abs(float(heading_integral_arb(Fraction(0), Fraction(1, 2)).mid()) + 2 * math.log(math.cos(0.5))) < 1e-15
    True
    """
    ll = to_arb(l)
    p0 = to_arb(phi0)
    if b == 0:
        return p0.tan() / ll
    bb = to_arb(b)
    return -((p0 + bb).cos() / p0.cos()).log() / (ll * bb)


def g_factory(phi0: Fraction, b: Fraction, l):
    """``t -> g(t)`` on complex balls, checking the branch cut of log when asked."""
    ll = acb(to_arb(l))
    p0 = to_arb(phi0)
    if b == 0:
        k = acb(p0.tan()) / ll
        return lambda t, analytic: k * t
    bb = to_arb(b)
    c0 = acb(p0.cos())
    scale = acb(-1) / (ll * acb(bb))
    return lambda t, analytic: scale * ((acb(p0) + acb(bb) * t).cos() / c0).log(analytic=analytic)


def move_integrals_arb(phi0: Fraction, b: Fraction, a: arb, l=1, derivative: bool = False):
    """Enclosures of ``I(a)`` and (optionally) ``I'(a)`` for one move, valid for every ``a`` in the ball.

    Returns ``(I, I')`` (``I'`` is ``None`` unless ``derivative``); raises ``ValueError`` when the
    steering angle reaches ``±π/2`` on the move or an enclosure is not finite.
    """
    half_pi = arb.pi() / 2
    if not (abs(to_arb(phi0)) < half_pi and abs(to_arb(phi0 + b)) < half_pi):
        raise ValueError("the steering angle is not certified inside (-π/2, π/2) on the move")
    g = g_factory(phi0, b, l)
    ia = acb(0, 1) * acb(a)

    def integrand(t, analytic):
        return (ia * g(t, analytic)).exp()

    I = acb.integral(integrand, 0, 1)
    dI = None
    if derivative:
        dI = acb.integral(lambda t, analytic: acb(0, 1) * g(t, analytic) * (ia * g(t, analytic)).exp(), 0, 1)
    for v in (I, dI):
        if v is not None and not v.is_finite():
            raise ValueError("non-finite enclosure of a move integral")
    return I, dI


def moves_arb(u1s: Sequence, u2s: Sequence, l=1, start: Sequence = (0, 0, 0, 0)) -> list:
    """Enclosure ``[xc, yc, θ, φ]`` of the final state of held moves (eq. (7), ``Te = 1``).

    ``u2s`` and the start's steering angle are exact (ints, Fractions or decimal strings); ``u1s``
    may be balls.  The result is valid for every ``u1`` in the given balls.

    Examples
    --------
    Straight ahead, then a quarter of a unit back:

    >>> end = moves_arb(["1", "-0.25"], [0, 0])
    >>> [float(c.mid()) for c in end]
    [0.75, 0.0, 0.0, 0.0]
    """
    with ctx.workprec(PREC):
        bs = [Fraction(b) for b in u2s]
        phi = Fraction(start[3])
        xc, yc, th = to_arb(start[0]), to_arb(start[1]), to_arb(start[2])
        pos = acb(xc, yc)
        for a, b in zip(u1s, bs):
            a = to_arb(a)
            I, _ = move_integrals_arb(phi, b, a, l)
            pos += acb(a) * (acb(0, 1) * acb(th)).exp() * I
            th = th + a * heading_integral_arb(phi, b, l)
            phi += b
        return [pos.real, pos.imag, th, to_arb(phi)]


def theta_max_abs_arb(u1s: Sequence, u2s: Sequence, l=1, theta0=0, phi0=0) -> arb:
    """A ball containing ``max_t |θ(t)|`` along the moves (for every ``u1`` in the given balls).

    The candidates are ``|θ|`` at the start, at each move's end and at ``t = -φ0/b`` inside a
    move (where ``φ = 0``, the only zero of ``θ'``); the maximum of their balls is returned, so
    ``result.upper()`` is a rigorous upper bound.

    Examples
    --------
    >>> abs(float(theta_max_abs_arb(["1", "-1"], ["0.5", "-0.5"]).mid()) + 2 * math.log(math.cos(0.5))) < 1e-15
    True
    """
    with ctx.workprec(PREC):
        th, phi = to_arb(theta0), Fraction(phi0)
        best = abs(th)
        for a, b in zip(u1s, u2s):
            a, b = to_arb(a), Fraction(b)
            if b != 0 and 0 < -phi / b < 1:
                crit = th + a * to_arb(phi).cos().log() / (to_arb(l) * to_arb(b))
                best = best.max(abs(crit))
            th = th + a * heading_integral_arb(phi, b, l)
            phi += b
            best = best.max(abs(th))
        return best


def three_move_system(a1: arb, a2: arb, u2s: Sequence, target: Sequence, l=1, jacobian: bool = False):
    """The 3-move system in ``(u1_1, u1_2)`` with ``u1_3`` eliminated from the heading equation.

    The steering rates ``u2s = (b1, b2, b3)`` are exact (the final steering angle is exactly
    ``b1 + b2 + b3``);
    ``target = (xt, yt, θt)`` (ints, Fractions, decimal strings or balls, e.g. ``arb.pi()/4``).
    The heading after three moves is ``a1 G1 + a2 G2 + a3 G3`` (linear in the speeds), so
    ``a3 = (θt - a1 G1 - a2 G2)/G3``.

    Returns ``(F, J, a3)``: ``F = [xc - xt, yc - yt]`` (balls), ``J`` its 2x2 Jacobian in
    ``(a1, a2)`` (balls, ``None`` unless ``jacobian``), ``a3`` (ball), all valid for every
    ``(a1, a2)`` in the given balls.
    """
    with ctx.workprec(PREC):
        bs = [Fraction(b) for b in u2s]
        phis = [Fraction(0), bs[0], bs[0] + bs[1]]
        G = [heading_integral_arb(phis[k], bs[k], l) for k in range(3)]
        xt, yt, tht = (to_arb(c) for c in target)
        a1, a2 = to_arb(a1), to_arb(a2)
        a3 = (tht - a1 * G[0] - a2 * G[1]) / G[2]
        a = [a1, a2, a3]
        Theta = [arb(0), a1 * G[0], a1 * G[0] + a2 * G[1]]
        i = acb(0, 1)
        h, dh_own = [], []
        for k in range(3):
            I, dI = move_integrals_arb(phis[k], bs[k], a[k], l, derivative=jacobian)
            rot = (i * acb(Theta[k])).exp()
            h.append(acb(a[k]) * rot * I)
            if jacobian:
                dh_own.append(rot * (I + acb(a[k]) * dI))
        Z = h[0] + h[1] + h[2]
        F = [Z.real - xt, Z.imag - yt]
        if not jacobian:
            return F, None, a3

        def partial(j):
            """d Z / d a_j with the three speeds independent (j = 0, 1, 2)."""
            out = dh_own[j]
            for k in range(j + 1, 3):  # Theta_{k} depends on a_j for j < k
                out += i * acb(G[j]) * h[k]
            return out

        p = [partial(j) for j in range(3)]
        cols = [p[0] - p[2] * acb(G[0] / G[2]), p[1] - p[2] * acb(G[1] / G[2])]
        J = [[cols[0].real, cols[1].real], [cols[0].imag, cols[1].imag]]
        return F, J, a3


@dataclass(frozen=True)
class KrawczykResult:
    """Outcome of a Krawczyk test of the 3-move system on a box ``X = mid ± rad`` in ``(u1_1, u1_2)``."""

    unique_root: bool
    """``K(X) ⊂ interior(X)``: the system has exactly one root in ``X``."""
    no_root: bool
    """``K(X) ∩ X = ∅``: the system has no root in ``X``."""
    mid: tuple
    """Decimal strings of the box centre (``u1_1``, ``u1_2``)."""
    rad: tuple
    """Decimal strings of the box half-widths."""
    u2: tuple
    """The exact steering rates (decimal strings)."""
    target: tuple
    """``(xt, yt, θt)`` as given (strings)."""
    K: tuple = field(default=())
    """Ball records ``{"mid", "rad"}`` of ``K(X)``."""
    F_mid: tuple = field(default=())
    """Ball records of ``F`` at the centre."""
    J_box: tuple = field(default=())
    """Ball records of the Jacobian over ``X`` (row-major)."""
    u1_3: dict = field(default_factory=dict)
    """Ball record of the eliminated speed ``u1_3`` over ``X``."""
    theta_max_upper: str = ""
    """Rigorous upper bound of ``max_t |θ(t)|`` over every control sequence with ``(u1_1, u1_2)`` in ``X``."""
    precision_bits: int = PREC
    """Working precision."""
    phi_final: str = ""
    """The final steering angle ``u2_1 + u2_2 + u2_3`` (exact rational, as a string)."""
    phi_target: str = "0"
    """The steering angle the target asks for (exact)."""
    phi_exact: bool = False
    """``phi_final == phi_target`` in exact rational arithmetic (the fourth equation, decided exactly)."""

    @property
    def reaches_target(self) -> bool:
        """What the test proves: a unique ``(u1_1, u1_2)`` in the box, with ``u1_3`` from the heading
        equation, reaches the whole target ``(xc, yc, θ, φ)`` exactly (``xc, yc`` by Krawczyk, ``θ``
        by the exact elimination of ``u1_3``, ``φ`` by the exact sum of the steering rates)."""
        return bool(self.unique_root and self.phi_exact)


def upper_decimal(x: arb, digits: int = 12) -> str:
    """A decimal string ``>= x.upper()`` (rounded up at ``digits`` decimals): a safe upper bound."""
    man, exp = x.upper().mid().man_exp()
    q = Fraction(int(man)) * (Fraction(2) ** int(exp))
    scaled = q * 10**digits
    n = -((-scaled.numerator) // scaled.denominator)
    sign = "-" if n < 0 else ""
    n = abs(n)
    whole, frac = divmod(n, 10**digits)
    return f"{sign}{whole}.{frac:0{digits}d}"


def krawczyk_three_moves(mid: Sequence, rad: Sequence, u2s: Sequence, target: Sequence, l=1) -> KrawczykResult:
    """Krawczyk test for the 3-move system of :func:`three_move_system` on the box ``mid ± rad``.

    ``target`` is ``(xt, yt, θt)`` or ``(xt, yt, θt, φt)`` (``φt`` exact, default 0): the final
    steering angle ``sum u2s`` is compared with ``φt`` exactly, so
    :attr:`KrawczykResult.reaches_target` covers all four equations.

    ``K(X) = m - Y F(m) + (I - Y J(X)) (X - m)`` with ``Y`` an approximate inverse of the
    Jacobian at the centre; ``J(X)`` is enclosed by ball evaluation of the differentiated
    integrals (:func:`move_integrals_arb`), so the test is rigorous.  ``mid``, ``rad`` are decimal
    strings (or Fractions); ``u2s`` exact.

    Examples
    --------
    The endpoint of known controls is a target with a root at those controls; a box around them
    is certified, a box 0.01 away is excluded:

    >>> u2 = ("1/2", "-1/4", "-1/4")
    >>> target = moves_arb(["1", "-2", "1"], u2)[:3]
    >>> r = krawczyk_three_moves(("1", "-2"), ("1e-6", "1e-6"), u2, target)
    >>> r.unique_root, r.u1_3["mid"][:8], r.phi_final, r.reaches_target
    (True, '1.000000', '0', True)
    >>> krawczyk_three_moves(("1.01", "-2"), ("1e-6", "1e-6"), u2, target).no_root
    True
    """
    phi_t = Fraction(target[3]) if len(target) > 3 else Fraction(0)
    target = tuple(target[:3])
    phi_end = sum((Fraction(b) for b in u2s), Fraction(0))
    with ctx.workprec(PREC):
        m = [to_arb(c) for c in mid]
        r = [to_arb(c) for c in rad]
        X = [arb(mi.mid(), (ri + mi.rad()).upper()) for mi, ri in zip(m, r)]
        Fm, Jm, _ = three_move_system(m[0], m[1], u2s, target, l, jacobian=True)
        _, JX, a3X = three_move_system(X[0], X[1], u2s, target, l, jacobian=True)
        # Y: floating inverse of the centre Jacobian (any matrix is valid; a good one makes K small)
        j = [[float(Jm[p][q].mid()) for q in range(2)] for p in range(2)]
        det = j[0][0] * j[1][1] - j[0][1] * j[1][0]
        Y = [[arb(j[1][1] / det), arb(-j[0][1] / det)], [arb(-j[1][0] / det), arb(j[0][0] / det)]]
        YF = [Y[p][0] * Fm[0] + Y[p][1] * Fm[1] for p in range(2)]
        M = [
            [(arb(1) if p == q else arb(0)) - (Y[p][0] * JX[0][q] + Y[p][1] * JX[1][q]) for q in range(2)]
            for p in range(2)
        ]
        D = [X[q] - m[q] for q in range(2)]
        K = [m[p] - YF[p] + M[p][0] * D[0] + M[p][1] * D[1] for p in range(2)]
        unique = all(X[p].contains_interior(K[p]) for p in range(2))
        disjoint = any(not X[p].overlaps(K[p]) for p in range(2))
        u1_box = [X[0], X[1], a3X]
        tmax = theta_max_abs_arb(u1_box, u2s, l)
        return KrawczykResult(
            unique_root=bool(unique),
            no_root=bool(disjoint),
            mid=tuple(str(c) for c in mid),
            rad=tuple(str(c) for c in rad),
            u2=tuple(str(b) for b in u2s),
            target=tuple(str(c) for c in target),
            K=tuple(ball_record(k) for k in K),
            F_mid=tuple(ball_record(f) for f in Fm),
            J_box=tuple(ball_record(JX[p][q], 8) for p in range(2) for q in range(2)),
            u1_3=ball_record(a3X),
            theta_max_upper=upper_decimal(tmax),
            phi_final=str(phi_end),
            phi_target=str(phi_t),
            phi_exact=phi_end == phi_t,
        )


def refine_three_moves(
    guess: Sequence, u2s: Sequence, target: Sequence, l=1, steps: int = 4, digits: int = 25
) -> tuple:
    """Newton steps on the 3-move system of :func:`three_move_system`, in ball arithmetic at the centre.

    Only proposes a centre for :func:`krawczyk_three_moves` (it proves nothing by itself).
    Returns ``(u1_1, u1_2)`` as decimal strings with ``digits`` significant digits.
    """
    with ctx.workprec(PREC):
        x = [to_arb(Fraction(c)) if isinstance(c, str) else arb(c) for c in guess]
        for _ in range(steps):
            F, J, _ = three_move_system(x[0], x[1], u2s, target, l, jacobian=True)
            j = [[J[p][q].mid() for q in range(2)] for p in range(2)]
            det = j[0][0] * j[1][1] - j[0][1] * j[1][0]
            f = [F[0].mid(), F[1].mid()]
            dx = [(j[1][1] * f[0] - j[0][1] * f[1]) / det, (-j[1][0] * f[0] + j[0][0] * f[1]) / det]
            x = [(x[p] - dx[p]).mid() for p in range(2)]
        return tuple(c.str(digits, radius=False) for c in x)
