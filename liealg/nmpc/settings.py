"""Settings of the NMPC of Sections IV-V (eqs. (1), (13), (14)) and the simulations of Section V."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["NMPCSettings", "MULTISTART", "MULTISTART_STEERED", "PAPER_X0", "paper_settings", "model_settings"]


#: Random plans of the first-step search while ``Nc < n + 3``: the fewest of the ladder 4, 8, 12,
#: 16, 24 that find the best first plan of every simulation of Section V and Nc in 1..6 on seeds
#: 0..4 (16 misses it once, simulation 4 with Nc = 6; benchmarks/bench_first_search.py).
MULTISTART = 24
#: Random plans of the first-step search when ``Nc >= n + 3``: the exact-steering starts of every
#: length n..n+3 find the best plan alone there (Nc = 8, 10), 4 random plans on every seed; 8 keep
#: a margin and hold the first step under a second (benchmarks/bench_first_search.py).
MULTISTART_STEERED = 8
#: Largest state or input dimension and largest horizon the settings accept (arrays of these sizes are built).
DIMENSION_LIMIT, HORIZON_LIMIT = 10**4, 10**4
#: Largest power of ten of the weights alpha^(Np-1) of eq. (14) (beyond, costs overflow double precision).
WEIGHT_EXPONENT_LIMIT = 300


@dataclass(frozen=True)
class NMPCSettings:
    """Settings of the NMPC of Section IV (defaults: the (2,5) simulations of Section V).

    Parameters
    ----------
    n : int
        Dimension of the (2,n) chained system (the paper simulates n = 5).
    Te : float
        Sampling period ``T_e`` in seconds; each move is held for ``T_e`` (12).
    Np : int
        Prediction horizon ``N_p`` (number of predicted samples in the cost).
    Nc : int
        Control horizon ``N_c``: number of free moves, ``1 <= Nc <= Np``.
    alpha : float
        Growth of the weights (14): ``Q(j) = alpha Q(j-1)``, ``alpha >= 1``.
    q1 : tuple, optional
        Diagonal of ``Q(1)`` (length n); ``None`` is the identity, as in Section V.
    u_max : tuple, optional
        Bounds ``(v_max, w_max)``: ``|v| <= v_max``, ``|w| <= w_max`` (one per input, ``m`` of
        them); ``None``: no bound.
    x_max : float | tuple, optional
        Bound on the states over the prediction, ``|x_i(t)| <= x_max[i]`` (a number for all i);
        ``None``: no state bound. Imposed at the samples and at ``substeps`` points inside each
        interval; the closed-loop trajectory is then checked exactly between samples
        (:func:`interval_max_abs`).
    substeps : int
        Points per interval (the sample included) where state bounds are imposed in the solver.
    tail : str
        Moves after the ``Nc`` free ones: ``"hold"`` (the paper: equal to the last free move) or
        ``"zero"``.
    max_iter : int
        Iteration limit of each solve (Levenberg-Marquardt or SLSQP).
    tol : float
        Relative tolerance on the cost decrease / projected gradient / step of a solve.
    multistart : int or None
        Seeded random plans of the first-step search of a closed loop (:func:`first_search`), besides
        the zero plan and the exact-steering plans; ``None`` (default): :meth:`random_starts`'s
        schedule, 24 or 8 by the control horizon.
    seed : int
        Seed of the random plans of the first-step search.
    first_explore : int
        Most Levenberg-Marquardt iterations that explore each start of the first-step search.
    first_tol : float
        Relative tolerance that stops the exploration of a start (near the bottom of its basin).
    first_refine : int
        Lowest explored plans of the first-step search that are solved to convergence (from the random
        starts, and as many from the structured ones: zero, continuation, steering).
    first_continuation : bool
        First-step search with continuation in Nc (the best plan for ``Nc - 1``, padded, as a start).
    first_steering : bool
        First-step search with the exact-steering starts of :func:`steering_starts` (when Nc >= n).
    m : int
        Inputs of the model: 2, ``(v, w)``, for the chained system; a user's model's own
        (:func:`liealg.nmpc.model_loop.model_settings`).
    engine : str
        Inner loop of the chained system's solves (:mod:`liealg.nmpc.engine`): ``"auto"`` (compiled
        when numba is installed), ``"compiled"`` or ``"numpy"`` (the reference).

    Examples
    --------
    >>> s = NMPCSettings(u_max=(2.0, 2.0), x_max=4.0)
    >>> s.Np, s.Nc, s.alpha, s.weights()[:3].tolist()
    (10, 5, 5.0, [1.0, 5.0, 25.0])
    """

    n: int = 5
    """Dimension of the (2,n) chained system (the paper simulates n = 5)."""
    Te: float = 1.0
    """Sampling period ``T_e`` in seconds; each move is held for ``T_e`` (12)."""
    Np: int = 10
    """Prediction horizon ``N_p`` (number of predicted samples in the cost)."""
    Nc: int = 5
    """Control horizon ``N_c``: number of free moves, ``1 <= Nc <= Np``."""
    alpha: float = 5.0
    """Growth of the weights (14): ``Q(j) = alpha Q(j-1)``, ``alpha >= 1``."""
    q1: tuple | None = None
    """Diagonal of ``Q(1)`` (length n); ``None`` is the identity, as in Section V."""
    u_max: tuple | None = None
    """Bounds ``(v_max, w_max)``: ``|v| <= v_max``, ``|w| <= w_max``; ``None``: no bound."""
    x_max: float | tuple | None = None
    """Bound on the states over the prediction, ``|x_i(t)| <= x_max[i]`` (a number for all i;
    ``inf`` leaves a state unbounded); ``None``: no state bound.  Imposed at the samples and at ``substeps`` points
    inside each interval; the closed-loop trajectory is then checked exactly between samples
    (:func:`interval_max_abs`)."""
    substeps: int = 4
    """Points per interval (the sample included) where state bounds are imposed in the solver."""
    tail: str = "hold"
    """Moves after the ``Nc`` free ones: ``"hold"`` (the paper: equal to the last free move) or
    ``"zero"``."""
    max_iter: int = 300
    """Iteration limit of each solve (Levenberg-Marquardt or SLSQP)."""
    tol: float = 1e-10
    """Relative tolerance on the cost decrease / projected gradient / step of a solve."""
    multistart: int | None = None
    """Seeded random plans of the first-step search of a closed loop (:func:`first_search`), besides
    the zero plan and the exact-steering plans; ``None``: the schedule of :meth:`random_starts`."""
    seed: int = 0
    """Seed of the random plans of the first-step search."""
    first_explore: int = 40
    """Most Levenberg-Marquardt iterations that explore each start of the first-step search."""
    first_tol: float = 1e-4
    """Relative tolerance that stops the exploration of a start (near the bottom of its basin)."""
    first_refine: int = 4
    """Lowest explored plans of the first-step search that are solved to convergence (from the random
    starts, and as many from the structured ones: zero, continuation, steering)."""
    first_continuation: bool = False
    """First-step search with continuation in Nc (the best plan for ``Nc - 1``, padded, as a start)."""
    first_steering: bool = True
    """First-step search with the exact-steering starts of :func:`steering_starts` (when Nc >= n)."""
    m: int = 2
    """Inputs of the model: 2, ``(v, w)``, for the chained system; a user's model's own."""
    engine: str = "auto"
    """Inner loop of the chained system's solves: ``"auto"`` (compiled when numba is installed),
    ``"compiled"`` (numba, :mod:`liealg.nmpc.compiled`) or ``"numpy"`` (the reference); the same
    method step for step (:mod:`liealg.nmpc.engine`)."""

    def __post_init__(self) -> None:
        self._check_types()
        # lists and arrays are accepted and stored as tuples of floats (the settings are hashable)
        for name in ("q1", "u_max"):
            value = getattr(self, name)
            if value is not None and not isinstance(value, tuple):
                object.__setattr__(self, name, tuple(float(v) for v in np.ravel(np.asarray(value, dtype=float))))
        if self.x_max is not None and not isinstance(self.x_max, (int, float, tuple)):
            xm = np.asarray(self.x_max, dtype=float)
            object.__setattr__(self, "x_max", float(xm) if xm.ndim == 0 else tuple(float(v) for v in xm.ravel()))
        for name in ("q1", "u_max", "x_max"):
            value = getattr(self, name)
            # x_max may leave a state unbounded (+inf), as --xmax NAME=VALUE does
            ok = np.isfinite if name != "x_max" else (lambda a: ~np.isnan(a) & (a != -np.inf))
            if value is not None and not np.all(ok(np.asarray(value, dtype=float))):
                raise ValueError(f"{name} must be finite, got {value}")
        if self.m == 2 and self.n < 2:
            raise ValueError(f"a (2,n) chained system needs n >= 2, got n = {self.n}")
        if self.n < 1 or self.m < 1:
            raise ValueError(f"the model needs n >= 1 states and m >= 1 inputs, got n = {self.n}, m = {self.m}")
        if not self.Te > 0:
            raise ValueError(f"the sampling period Te must be positive, got {self.Te}")
        if self.Nc < 1:
            raise ValueError(f"the control horizon Nc must be >= 1, got {self.Nc}")
        if self.Nc > self.Np:
            raise ValueError(f"the control horizon Nc = {self.Nc} exceeds the prediction horizon Np = {self.Np}")
        if not self.alpha >= 1:
            raise ValueError(f"alpha must be >= 1 (eq. (14)), got {self.alpha}")
        if self.q1 is not None and (len(self.q1) != self.n or min(self.q1) <= 0):
            raise ValueError(f"q1 must be {self.n} positive numbers, got {self.q1}")
        if self.u_max is not None and (len(self.u_max) != self.m or min(self.u_max) <= 0):
            what = "two positive bounds (v_max, w_max)" if self.m == 2 else f"{self.m} positive bounds, one per input"
            raise ValueError(f"u_max must be {what}, got {self.u_max}")
        if self.x_max is not None:
            xm = self.x_max_vector()
            if len(xm) != self.n or xm.min() <= 0:
                raise ValueError(f"x_max must be positive (one number or {self.n}), got {self.x_max}")
        if self.tail not in ("hold", "zero"):
            raise ValueError(f"tail must be 'hold' or 'zero', got {self.tail!r}")
        if self.substeps < 1:
            raise ValueError(f"substeps must be >= 1, got {self.substeps}")
        if self.engine not in ("auto", "compiled", "numpy"):
            raise ValueError(f"engine must be 'auto', 'compiled' or 'numpy', got {self.engine!r}")
        if (self.multistart is not None and self.multistart < 0) or self.first_explore < 0 or self.first_refine < 1:
            raise ValueError(
                f"the first-step search needs multistart >= 0, first_explore >= 0 and first_refine >= 1, "
                f"got {self.multistart}, {self.first_explore}, {self.first_refine}"
            )

    def _check_types(self) -> None:
        """Every scalar setting: its type (integers integral, reals real, flags bool), finiteness and range,
        a ``TypeError``/``ValueError`` naming it; stored as a plain ``int``/``float``."""
        import math

        from ..arguments import integer, real

        ints = {
            "n": (1, DIMENSION_LIMIT),
            "Np": (1, HORIZON_LIMIT),
            "Nc": (1, HORIZON_LIMIT),
            "m": (1, DIMENSION_LIMIT),
            "substeps": (1, 10**4),
            "max_iter": (1, None),
            "seed": (0, None),
            "first_explore": (0, None),
            "first_refine": (1, None),
        }
        for name, (low, high) in ints.items():
            object.__setattr__(self, name, integer(getattr(self, name), name, low, high))
        if self.multistart is not None:
            object.__setattr__(self, "multistart", integer(self.multistart, "multistart", 0))
        object.__setattr__(self, "Te", real(self.Te, "Te", 0.0, strict_low=True))
        object.__setattr__(self, "alpha", real(self.alpha, "alpha", 1.0))
        object.__setattr__(self, "tol", real(self.tol, "tol", 0.0))
        object.__setattr__(self, "first_tol", real(self.first_tol, "first_tol", 0.0))
        for name in ("first_continuation", "first_steering"):
            if not isinstance(getattr(self, name), (bool, np.bool_)):
                raise TypeError(f"{name} must be True or False, got {getattr(self, name)!r}")
        if not isinstance(self.tail, str):
            raise TypeError(f"tail must be 'hold' or 'zero', got {self.tail!r}")
        if (self.Np - 1) * math.log10(self.alpha) > WEIGHT_EXPONENT_LIMIT:
            raise ValueError(
                f"alpha = {self.alpha:g} with Np = {self.Np}: the weight alpha^(Np-1) of eq. (14) exceeds "
                f"1e{WEIGHT_EXPONENT_LIMIT} (the cost would overflow double precision)"
            )

    def random_starts(self) -> int:
        """Seeded random plans of the first-step search: ``multistart``, or by default
        :data:`MULTISTART` (24) when ``Nc < n + 3`` and :data:`MULTISTART_STEERED` (8) when the
        exact-steering starts of every length ``n..n+3`` are there (``Nc >= n + 3``).

        Examples
        --------
        >>> NMPCSettings(Nc=5).random_starts(), NMPCSettings(Nc=10).random_starts()
        (24, 8)
        >>> NMPCSettings(Nc=10, multistart=24).random_starts()
        24
        """
        if self.multistart is not None:
            return int(self.multistart)
        if self.first_steering and self.Nc >= self.n + 3:
            return MULTISTART_STEERED
        return MULTISTART

    def weights(self) -> np.ndarray:
        """``alpha^{j-1}``, ``j = 1..Np`` (eq. (14))."""
        return float(self.alpha) ** np.arange(self.Np)

    def q1_vector(self) -> np.ndarray:
        """Diagonal of ``Q(1)``."""
        return np.ones(self.n) if self.q1 is None else np.asarray(self.q1, dtype=float)

    def x_max_vector(self) -> np.ndarray | None:
        """State bounds as a vector of length n (or ``None``)."""
        if self.x_max is None:
            return None
        xm = np.asarray(self.x_max, dtype=float)
        return np.full(self.n, float(xm)) if xm.ndim == 0 else xm

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds of the decision vector ``(v_1, w_1, ..., v_Nc, w_Nc)`` (``m`` inputs a move)."""
        if self.u_max is None:
            ub = np.full(self.m * self.Nc, np.inf)
        else:
            ub = np.tile(np.asarray(self.u_max, dtype=float), self.Nc)
        return -ub, ub


#: Initial states of Section V: simulations 1-3 and simulation 4.
PAPER_X0 = {
    1: (0.0, 0.0, 0.0, 0.0, 1.0),
    2: (0.0, 0.0, 0.0, 0.0, 1.0),
    3: (0.0, 0.0, 0.0, 0.0, 1.0),
    4: (0.2, -0.6, 0.25, -0.3, 0.5),
}


def paper_settings(sim: int, **changes) -> NMPCSettings:
    """Settings of simulation ``sim`` (1..4) of Section V, with optional changes.

    1: no constraints; 2: ``|v|, |w| <= 2``; 3 and 4: also ``|x_i| <= 4``.  ``Te = 1``,
    ``Np = 10``, ``Nc = 5``, ``alpha = 5``, ``Q(1) = I``, n = 5.

    Parameters
    ----------
    sim : int
        The simulation, 1..4.
    **changes
        Fields of :class:`NMPCSettings` to change (e.g. ``Nc=3``).

    Returns
    -------
    NMPCSettings
        The settings of that simulation, with the changes applied.

    Examples
    --------
    >>> paper_settings(3).x_max, paper_settings(2).u_max
    (4.0, (2.0, 2.0))
    """
    if sim not in (1, 2, 3, 4):
        raise ValueError(f"the paper has simulations 1..4, got {sim}")
    base = dict(n=5, Te=1.0, Np=10, Nc=5, alpha=5.0)
    if sim >= 2:
        base["u_max"] = (2.0, 2.0)
    if sim >= 3:
        base["x_max"] = 4.0
    base.update(changes)
    return NMPCSettings(**base)


def model_settings(model, **changes) -> NMPCSettings:
    """Settings of the NMPC on a user's model: its ``n``, ``m`` and move length, the paper's weights.

    Defaults as in Section V (``Np = 10``, ``alpha = 5``, ``Q(1) = I``, no bounds) with ``Nc = n``
    (the paper's necessary horizon for a (2,n) chained system; ``python -m verify horizon`` gives the
    smallest one for the user's system), at most ``Np``.

    Parameters
    ----------
    model : FieldModel
        The model (anything with ``n``, ``m`` and ``Te``).
    **changes
        Fields of :class:`NMPCSettings` to change (e.g. ``Nc=3``, ``x_max=(inf, inf, inf, 1.2)``).

    Returns
    -------
    NMPCSettings
        The settings for the model, with the changes applied.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> s = model_settings(SimpleNamespace(n=4, m=2, Te=1.0), x_max=(float("inf"),) * 3 + (1.2,))
    >>> s.n, s.m, s.Nc, s.x_max_vector().tolist()
    (4, 2, 4, [inf, inf, inf, 1.2])
    """
    base = dict(n=int(model.n), m=int(model.m), Te=float(model.Te), Np=10, alpha=5.0)
    base["Nc"] = min(base["n"], changes.get("Np", base["Np"]))
    base.update(changes)
    return NMPCSettings(**base)
