"""Exact steering of a user's 2-input model through its chained form (Proposition 1, sufficiency, mapped back).

A change of coordinates and inputs ``x = φ(z)``, ``(v, w) = G(z) u`` (a
:class:`~liealg.chained_form.transform.Transform`, checked exactly) turns the model
``z' = g1(z) u1 + g2(z) u2`` into the (2,n) chained form (6), where held ``(v, w)`` moves are the native
controls: ``n`` of them steer any state to any other exactly (:func:`liealg.chained.steering.steer`).  So:

1. map the current state and the target to chained coordinates, ``x = φ(z)``;
2. compute the ``n`` exact moves in the chained group (:func:`chained_moves`: the error dilated to unit
   size, steered exactly in rationals, the moves scaled back, as the terminal mode of
   :func:`liealg.nmpc.simulate` does for the chained system, so that the path stays near the target);
3. apply them to the model as the state feedback ``u(z) = G(z)^{-1} (v, w)``, integrated by
   ``solve_ivp`` (DOP853, ``rtol = atol = 1e-13``), refusing (:class:`SingularPath`) where the
   transformation is singular on the path (one of its singular factors, e.g. ``cos θ`` for the car,
   changes sign or falls below :data:`FACTOR_FLOOR`, or a value is not finite);
4. replay: ``φ`` of the integrated states against the chained group's exact flow of the moves (A.16).

:func:`steer_model` does all of it; :func:`first_within` finds where a closed loop hands over.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
import sympy as sp

from ..lie.fields import DriftlessSystem

__all__ = ["SingularPath", "ChainedChart", "ModelSteering", "chained_moves", "steer_model", "first_within"]

#: Points per move where the path is sampled for ``max |z_i|``, ``max |u_i|`` and the determinants.
SAMPLES = 32
#: Smallest ``|f|`` of a singular factor ``f`` of the transformation still called regular.
FACTOR_FLOOR = 1e-8


class SingularPath(ValueError):
    """The transformation is singular (or undefined) at a point of the steering path."""


class ChainedChart:
    """A transformation to chained form compiled for floats: ``φ``, ``G = d(v, w)/du``, the fields, singular factors.

    Parameters
    ----------
    system : DriftlessSystem
        Two fields on ``n`` coordinates.
    transform : liealg.chained_form.transform.Transform
        Exact (:attr:`~liealg.chained_form.transform.Transform.exact`), its feedback linear in the inputs.

    Examples
    --------
    >>> from liealg import models
    >>> from liealg.chained_form.transform import verify_transform
    >>> (v, w), u = models.car_chained_feedback()
    >>> chart = ChainedChart(models.car(), verify_transform(models.car(), models.car_chained_coordinates(), (v, w), u))
    >>> [float(c) for c in chart.phi([0.0, 0.5, 0.0, 0.0])]
    [0.0, 0.0, 0.0, 0.5]
    """

    def __init__(self, system: DriftlessSystem, transform):
        if system.inputs != 2:
            raise ValueError(f"exact steering through the chained form needs 2 inputs, got {system.inputs}")
        if not transform.exact:
            raise ValueError("the transformation is not an exact transformation to chained form")
        coords = list(system.coords)
        u1, u2 = transform.inputs
        phi = sp.Matrix(list(transform.coordinates))
        v, w = transform.feedback
        G = sp.Matrix([[sp.diff(v, u1), sp.diff(v, u2)], [sp.diff(w, u1), sp.diff(w, u2)]])
        if G.free_symbols & {u1, u2}:
            raise ValueError("the feedback (v, w) is not linear in the inputs")
        self.n = system.dimension
        self.system, self.transform = system, transform
        # user coordinates as lambdify arguments: dummified (no name a user gives can clash)
        self._phi = sp.lambdify([coords], list(phi), "math", dummify=True)
        self._G = sp.lambdify([coords], G.tolist(), "math", dummify=True)
        self._g = sp.lambdify([coords], sp.Matrix.hstack(*system.fields).tolist(), "math", dummify=True)
        factors = list(transform.singular_factors)
        self._factors = sp.lambdify([coords], factors, "math", dummify=True) if factors else None

    def phi(self, z) -> np.ndarray:
        """Chained coordinates ``x = φ(z)`` (may be non-finite off the domain)."""
        with np.errstate(all="ignore"):
            return np.array(_values(self._phi, z), dtype=float)

    def gain(self, z) -> np.ndarray:
        """``G(z) = d(v, w)/du`` at ``z`` (2 x 2)."""
        return np.array(_values(self._G, z), dtype=float).reshape(2, 2)

    def margin(self, z) -> float:
        """``min |f(z)|`` over the transformation's singular factors (``inf`` without any; ``nan`` off the domain)."""
        if self._factors is None:
            return float("inf") if np.all(np.isfinite(self.phi(z))) else float("nan")
        values = _values(self._factors, z)
        if not isinstance(values, list) or not np.all(np.isfinite(values)):
            return float("nan")
        return float(np.min(np.abs(values)))

    def sign(self, z) -> float:
        """The product of the singular factors at ``z`` (changes sign across the singular set; 1 without any)."""
        if self._factors is None:
            return 1.0
        values = _values(self._factors, z)
        return float(np.prod(values)) if isinstance(values, list) and np.all(np.isfinite(values)) else 0.0

    def regular(self, z) -> bool:
        """``z`` is off the transformation's singular set (by :data:`FACTOR_FLOOR`) and ``φ(z)`` is finite."""
        m = self.margin(z)
        return bool(m > FACTOR_FLOOR and np.all(np.isfinite(self.phi(z))))  # nan > floor is False

    def inputs(self, z, vw) -> np.ndarray:
        """The model's inputs ``u = G(z)^{-1} (v, w)`` giving the chained inputs ``(v, w)`` at ``z``."""
        return np.linalg.solve(self.gain(z), np.asarray(vw, dtype=float))

    def velocity(self, z, vw) -> np.ndarray:
        """``z' = g1(z) u1 + g2(z) u2`` under the feedback ``u = G(z)^{-1} (v, w)``."""
        g = np.array(_values(self._g, z), dtype=float).reshape(self.n, 2)
        return g @ self.inputs(z, vw)


def _values(f, z):
    try:
        return f([float(c) for c in z])
    except (ValueError, ZeroDivisionError, OverflowError):  # math domain errors: off the domain
        return float("nan")


def chained_moves(start: Sequence[float] | np.ndarray, target: Sequence[float] | np.ndarray) -> np.ndarray:
    """``n`` held ``(v, w)`` moves (unit time) taking ``start`` to ``target`` in the (2,n) chained form.

    The group error ``e = target^{-1} . start`` is dilated to unit size, ``Δ_{1/a}(e)`` with
    ``a = homogeneous_norm(e)`` (weights ``1, 1, 2, ..., n-1``), steered to the identity exactly
    (:func:`liealg.chained.steering.steer`, in rationals: the dilated error read on a grid of ``2^-64``), and the
    moves are scaled by ``a`` (homogeneity; left invariance makes steering ``e`` to 0 the same as
    ``start`` to ``target``).  Moves are of the size of the error's homogeneous norm.

    Returns
    -------
    numpy.ndarray, shape (n, 2)
        Row ``j``: ``(v_j, w_j)``.

    Examples
    --------
    >>> from liealg.chained.group import endpoint
    >>> m = chained_moves([0.0, 0.0, 0.0, 0.5], [0.0, 0.0, 0.0, 0.0])
    >>> [abs(round(float(c), 12)) for c in endpoint(list(m[:, 0]), list(m[:, 1]), x0=[0.0, 0.0, 0.0, 0.5])]
    [0.0, 0.0, 0.0, 0.0]
    """
    from ..chained.group import group_inverse, group_product
    from ..chained.steering import steer
    from .reference import homogeneous_norm

    start = [float(c) for c in start]
    target = [float(c) for c in target]
    n = len(start)
    if n < 2 or len(target) != n:
        raise ValueError("start and target need the same length n >= 2")
    e = np.array(group_product(group_inverse(target), start), dtype=float)
    a = homogeneous_norm(e)
    if not np.isfinite(a):
        raise ValueError("the chained coordinates of the start or the target are not finite")
    if a == 0.0:
        return np.zeros((n, 2))
    r = np.maximum(np.arange(n), 1).astype(float)
    # the unit error read on a grid of 2^-64 (within 1e-19 of the float; small exact rationals)
    unit_error = np.sign(e) * (np.abs(e) ** (1.0 / r) / a) ** r  # e_k / a^r_k, never 0/0 when a^r_k underflows
    unit = [Fraction(round(float(c) * 2**64), 2**64) for c in unit_error]
    vs, ws = steer(unit, [0] * n, nc=n)
    return a * np.array([[float(v), float(w)] for v, w in zip(vs, ws)])


@dataclass(frozen=True)
class ModelSteering:
    """Exact steering of a model through its chained form, replayed (:func:`steer_model`)."""

    moves: np.ndarray
    """``(n, 2)``: the held chained inputs ``(v, w)`` of each move (per unit time: held ``(v, w)/Te`` for ``Te``)."""
    chained: np.ndarray
    """``(n + 1, n)``: the chained states ``φ(z)`` the moves give exactly (the group law (A.16), floats)."""
    x: np.ndarray
    """``(n + 1, n)``: the model's states after each move (``solve_ivp`` of the feedback loop)."""
    u_first: np.ndarray
    """``(n, 2)``: the model's inputs ``u = G(z)^{-1} (v, w)`` at the start of each move."""
    max_abs_u: float
    """``max |u_i|`` along the path (sampled, :data:`SAMPLES` points a move)."""
    max_abs_x: np.ndarray
    """``max |z_i|`` along the path, per coordinate (sampled)."""
    replay_error: float
    """``max_k |φ(z_k) - chained_k|``: the integrated states mapped to chained coordinates against the exact flow."""
    final_error: float
    """``||z_n - target||``."""
    method: str
    """How the path was integrated."""


def steer_model(
    system: DriftlessSystem,
    transform,
    start: Sequence[float] | np.ndarray,
    target: Sequence[float] | np.ndarray,
    Te: float = 1.0,
    rtol: float = 1e-13,
    atol: float = 1e-13,
    chart: ChainedChart | None = None,
) -> ModelSteering:
    """Steer ``system`` from ``start`` to ``target`` exactly through the chained form ``transform``.

    Parameters
    ----------
    system : DriftlessSystem
        Two fields.
    transform : liealg.chained_form.transform.Transform
        An exact transformation to the (2,n) chained form (given and checked, or constructed by
        :func:`liealg.chained_form.equivalence.chained_form`).
    start, target : sequence of float
        States of the model.
    Te : float
        Duration of a move.
    rtol, atol : float
        Tolerances of ``solve_ivp`` (DOP853).
    chart : ChainedChart, optional
        The compiled ``transform`` (to reuse).

    Returns
    -------
    ModelSteering
        The moves, the chained states they give exactly, the model's states by ``solve_ivp``, the
        inputs at the start of each move, the largest inputs and states along the path, the replay
        error and the final error.

    Raises
    ------
    SingularPath
        When the transformation is singular or undefined at the start, the target or a point of the
        path (a singular factor changes sign or falls below :data:`FACTOR_FLOOR`, or a value is not
        finite).

    Examples
    --------
    >>> from liealg import models
    >>> from liealg.chained_form.transform import verify_transform
    >>> (v, w), u = models.car_chained_feedback()
    >>> t = verify_transform(models.car(), models.car_chained_coordinates(), (v, w), u)
    >>> got = steer_model(models.car(), t, [0.0, 0.05, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0])
    >>> got.final_error < 1e-11, got.replay_error < 1e-11
    (True, True)
    """
    from scipy.integrate import solve_ivp

    from ..chained.group import flow

    chart = chart or ChainedChart(system, transform)
    n = chart.n
    start = np.asarray(start, dtype=float)
    target = np.asarray(target, dtype=float)
    for name, z in (("start", start), ("target", target)):
        if not chart.regular(z):
            raise SingularPath(f"the transformation to chained form is singular at the {name} {_shown(z)}")
    x0, xT = chart.phi(start), chart.phi(target)
    moves = chained_moves(x0, xT)
    chained = [x0]
    states, firsts = [start], []
    max_x = np.abs(start).copy()
    max_u = 0.0
    samples = np.linspace(0.0, Te, SAMPLES + 1)[1:]
    regular = chart.regular

    for vw in moves:
        held = vw / Te
        z = states[-1]
        if not regular(z):
            raise SingularPath(f"the transformation to chained form is singular on the path, at {_shown(z)}")
        firsts.append(chart.inputs(z, held))

        def rhs(t, y, held=held):
            with np.errstate(all="ignore"):
                try:
                    return chart.velocity(y, held)
                except np.linalg.LinAlgError:
                    return np.full(n, np.nan)

        def crossing(t, y):  # a singular factor changing sign: singular between samples
            return chart.sign(y)

        crossing.terminal = True  # type: ignore[attr-defined]  # solve_ivp reads an event's attributes
        sol = solve_ivp(rhs, (0.0, Te), z, method="DOP853", rtol=rtol, atol=atol, dense_output=True, events=crossing)
        if sol.status != 0 or not np.all(np.isfinite(sol.y[:, -1])):
            raise SingularPath(
                f"the transformation to chained form is singular on the path (the feedback "
                f"loop stopped near {_shown(sol.y[:, -1])})"
            )
        for t in samples:
            y = sol.sol(t)
            if not regular(y):
                raise SingularPath(f"the transformation to chained form is singular on the path, near {_shown(y)}")
            max_x = np.maximum(max_x, np.abs(y))
            max_u = max(max_u, float(np.max(np.abs(chart.inputs(y, held)))))
        states.append(sol.y[:, -1])
        chained.append(np.array(flow(list(chained[-1]), float(vw[0]), float(vw[1])), dtype=float))
    X = np.array(states)
    C = np.array(chained)
    replay = float(np.max(np.abs(np.array([chart.phi(z) for z in X]) - C)))
    return ModelSteering(
        moves=moves,
        chained=C,
        x=X,
        u_first=np.array(firsts),
        max_abs_u=max_u,
        max_abs_x=max_x,
        replay_error=replay,
        final_error=float(np.linalg.norm(X[-1] - target)),
        method=f"solve_ivp (DOP853, rtol = {rtol:g}, atol = {atol:g}) of z' = g(z) G(z)^-1 (v, w)",
    )


def first_within(x: np.ndarray, target: Sequence[float] | np.ndarray, radius: float) -> int | None:
    """The first index ``k`` with ``||x[k] - target|| < radius`` (where a closed loop hands over), or ``None``.

    >>> first_within(np.array([[1.0, 0.0], [0.1, 0.0], [0.01, 0.0]]), [0.0, 0.0], 0.5)
    1
    """
    d = np.linalg.norm(np.asarray(x, dtype=float) - np.asarray(target, dtype=float), axis=1)
    hits = np.nonzero(d < radius)[0]
    return int(hits[0]) if len(hits) else None


def _shown(z) -> str:
    return "(" + ", ".join(f"{float(c):.6g}" for c in z) + ")"
