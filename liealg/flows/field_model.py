"""The prediction model of a driftless system ``x' = sum_i u_i g_i(x)`` for NMPC: held moves, states, Jacobian.

A *move* holds the inputs ``u = (u_1..u_m)`` constant for ``Te``; ``N`` moves from ``x0`` give the
states ``X[j]`` at the move ends and their Jacobian with respect to the ``N m`` inputs.
:class:`FieldModel` builds this once for a :class:`~liealg.lie.fields.DriftlessSystem` and evaluates it
in double precision, one call per solver iteration.  Three routes (``kind``):

- ``"exact"``: polynomial fields whose combined field is triangular (chained, power form,
  Brockett): the flow of one move is a polynomial in ``(x, u)`` with rational coefficients, from
  :class:`liealg.flows.held.PolynomialFlow`; evaluated as sums of monomials (exact to rounding).
- ``"casadi-dop853"`` (the default otherwise): the explicit Runge-Kutta scheme of order 8 of
  Dormand and Prince (the tableau of :class:`scipy.integrate.DOP853`) in ``substeps`` fixed steps per
  move, built as one CasADi ``SX`` function of ``(x0, U)`` for the ``N`` moves with the Jacobian by
  automatic differentiation (each move's ``d x_next / d(x, u)`` composed by the chain rule).  The
  fields are turned into CasADi expressions by a walk over the sympy tree (no text is evaluated).
  With the default 10 substeps the states agree with ``solve_ivp`` (DOP853, ``rtol = atol = 1e-13``)
  to 6e-11 on the car and 5e-12 on the one-trailer system (20 random sequences of 10 moves,
  ``|u_1| <= 2``, ``|u_2| <= 1``, ``|phi| <= 1.2``), about 1 ms per call with the Jacobian;
  ``benchmarks/bench_model_flow.py`` measures it against CasADi's RK4 and CVODES and scipy.
  Larger moves need more substeps (the error of one move grows like ``(|u| Te / substeps)^8``);
  DOP853's own error estimate guards against gross failures (:class:`ModelAccuracyError`).
- ``"scipy-dop853"`` (fallback when CasADi is not installed, or ``method="scipy"``): ``solve_ivp``
  (DOP853, tolerance ``1e-12``) on the state and its variational equations (the right-hand side
  of :class:`liealg.flows.held.NumericalFlow`), per move, stopped where a guard vanishes; accurate
  and about a hundred times slower.

Where the fields are undefined (a denominator vanishes, ``tan`` or ``sec`` at a pole, ``log`` or
``sqrt`` of a non-positive number, ``asin``/``acos`` outside ``[-1, 1]``) the model raises
:class:`ModelDomainError`, and it raises it too for any non-finite result: a controller catches it
and shortens its step.  The check is made at every substep end (``"casadi"``; by events of
``solve_ivp`` for ``"scipy"``): a *guard* (each such denominator or argument) must keep the sign it
has at ``x0`` (be positive, for ``log``/``sqrt``/``asin``).  A guard that changes sign twice
between two substep ends is missed (never on the car, whose ``phi`` is linear in a move); next to a
pole the error estimate still fires.

CasADi is the optional extra ``model`` (``pip install 'chained-nmpc[model]'``); without it
``method="auto"`` falls back to scipy.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import sympy as sp

from ..lie.fields import DriftlessSystem
from .held import NotEnclosable, NumericalFlow, PolynomialFlow, ball_evaluator

__all__ = ["FieldModel", "ModelDomainError", "ModelAccuracyError", "domain_guards", "to_casadi"]

#: Substeps of the fixed-step DOP853 scheme per move (chosen by benchmarks/bench_model_flow.py).
DEFAULT_SUBSTEPS = 10
#: Right-hand side evaluations after which one move of the scipy route counts as stalled.
_MAX_RHS_CALLS = 20000


class ModelDomainError(ArithmeticError):
    """The predicted trajectory leaves the domain of the fields (or a result is not finite).

    Attributes ``move`` (index of the first offending move, or ``None``) and ``guard`` (the sympy
    expression whose sign changed, or ``None`` for a non-finite result).
    """

    def __init__(self, message: str, move: int | None = None, guard=None):
        super().__init__(message)
        self.move = move
        self.guard = guard


class ModelAccuracyError(ModelDomainError):
    """The integrator's own error estimate (DOP853's, summed over the substeps) is too large.

    A coarse alarm, not the accuracy claim: the estimate exceeds the true error by 10 to 1000
    times on the car and the trailer (``benchmarks/bench_model_flow.py``); it fires for moves far
    larger than those measured, or next to a pole of the fields (the car at ``phi = pi/2``).
    """


# ---------------------------------------------------------------------------------------------
# sympy -> CasADi, by a walk over the tree (no eval, no lambdify)
# ---------------------------------------------------------------------------------------------

_CASADI_FUNCS = {
    "sin": "sin",
    "cos": "cos",
    "tan": "tan",
    "exp": "exp",
    "log": "log",
    "sinh": "sinh",
    "cosh": "cosh",
    "tanh": "tanh",
    "atan": "atan",
    "asin": "asin",
    "acos": "acos",
}


def to_casadi(expr, env: Mapping):
    """A CasADi expression for a sympy expression, built node by node.

    Parameters
    ----------
    expr : sympy.Expr
        Numbers, ``pi``, ``E``, symbols of ``env``, ``+``, ``*``, powers and the functions sin,
        cos, tan, cot, sec, csc, exp, log, sqrt, sinh, cosh, tanh, atan, asin, acos.
    env : mapping
        Each symbol to its CasADi value (``SX`` or ``MX``).

    Returns
    -------
    casadi.SX or casadi.MX
        The expression; a ``ValueError`` names any node outside the list above.

    Examples
    --------
    >>> import casadi as ca
    >>> x = sp.Symbol("x")
    >>> X = ca.SX.sym("x")
    >>> float(ca.Function("f", [X], [to_casadi(sp.tan(x) / 2 + x**2, {x: X})])(0.5))
    0.523151...
    """
    import casadi as ca

    def walk(e):
        if e.is_Symbol:
            if e not in env:
                raise ValueError(f"unknown symbol {e}")
            return env[e]
        if e.is_Number:
            if not e.is_finite or not e.is_real:
                raise ValueError(f"number {e} is not a finite real")
            return ca.DM(float(e))
        if e is sp.pi or e is sp.E:
            return ca.DM(float(e))
        if e.is_Add or e.is_Mul:
            parts = [walk(a) for a in e.args]
            out = parts[0]
            for p in parts[1:]:
                out = out + p if e.is_Add else out * p
            return out
        if e.is_Pow:  # integer powers of negative bases too (constpow), sqrt, else b^x
            if e.exp.is_Integer:
                return ca.constpow(walk(e.base), int(e.exp))
            return ca.sqrt(walk(e.base)) if e.exp == sp.Rational(1, 2) else ca.power(walk(e.base), walk(e.exp))
        name = type(e).__name__
        if len(e.args) == 1:
            inner = walk(e.args[0])
            if name in _CASADI_FUNCS:
                return getattr(ca, _CASADI_FUNCS[name])(inner)
            if name == "sec":
                return 1 / ca.cos(inner)
            if name == "csc":
                return 1 / ca.sin(inner)
            if name == "cot":
                return 1 / ca.tan(inner)
        raise ValueError(f"no CasADi translation of {name} (in {e})")

    return walk(sp.sympify(expr))


def domain_guards(exprs: Sequence) -> list:
    """The expressions whose sign must not change along a trajectory for ``exprs`` to stay defined.

    Parameters
    ----------
    exprs : sequence of sympy.Expr
        The components of the fields.

    Returns
    -------
    list of (sympy.Expr, bool)
        ``(g, positive)``: ``g`` must keep its sign (``positive=False``: denominators, ``cos`` under
        ``tan``/``sec``, ``sin`` under ``cot``/``csc``) or stay positive (``positive=True``: the
        arguments of ``log`` and of non-integer powers, ``1 - a**2`` for ``asin``/``acos``).

    Examples
    --------
    >>> phi, x = sp.symbols("phi x")
    >>> domain_guards([sp.tan(phi), sp.sqrt(x)])
    [(cos(phi), False), (x, True)]
    """
    out: list = []

    def add(g, positive):
        g = sp.sympify(g)
        if g.is_number:
            return
        if (g, positive) not in out:
            out.append((g, positive))

    def walk(e):
        for a in e.args:
            walk(a)
        name = type(e).__name__
        if e.is_Pow:
            base, ex = e.args
            if ex.is_Integer and ex < 0:
                add(base, False)
            elif not ex.is_Integer:
                add(base, True)
        elif name in ("tan", "sec"):
            add(sp.cos(e.args[0]), False)
        elif name in ("cot", "csc"):
            add(sp.sin(e.args[0]), False)
        elif name == "log":
            add(e.args[0], True)
        elif name in ("asin", "acos"):
            add(1 - e.args[0] ** 2, True)

    for e in exprs:
        walk(sp.sympify(e))
    return out


# ---------------------------------------------------------------------------------------------
# the model
# ---------------------------------------------------------------------------------------------


class FieldModel:
    """Prediction model of a driftless system for NMPC: held moves of length ``Te``.

    Parameters
    ----------
    system : DriftlessSystem
        The fields ``g_1..g_m`` in the coordinates ``x_1..x_n``; no other free symbol (give the
        values of constants such as a wheelbase in ``parameters``).
    Te : float, optional
        Duration of one move (default 1).
    method : {"auto", "exact", "casadi", "scipy"}, optional
        ``"auto"`` (default): exact flows when the fields are polynomial and triangular, else
        CasADi when it is installed, else scipy.
    substeps : int, optional
        Fixed DOP853 steps per move for ``"casadi"`` (default :data:`DEFAULT_SUBSTEPS`).
    parameters : mapping, optional
        Values of the free symbols that are not coordinates (symbol or name to a number).
    max_error_estimate : float, optional
        For ``"casadi"``: a prediction whose error estimate (:class:`ModelAccuracyError`) exceeds
        this raises (default ``1e-6``).
    jit : bool, optional
        For ``"casadi"``: the moves as compiled C (:mod:`liealg.flows.compiled_move`, the same values):
        ``None`` (default) compiles in the background after
        :data:`~liealg.flows.compiled_move.JIT_AFTER` evaluations (or loads the library then, when it is
        cached), ``True`` compiles now (waiting for the compiler), ``False`` keeps CasADi's virtual
        machine.

    Attributes
    ----------
    n, m : int
        Numbers of coordinates and of inputs.
    names : tuple of str
        The coordinate names.
    kind : str
        ``"exact"``, ``"casadi-dop853"`` or ``"scipy-dop853"``.
    guards : list of (sympy.Expr, bool)
        The domain guards (:func:`domain_guards`) checked along every prediction.

    Examples
    --------
    >>> from liealg.models import car, chained
    >>> model = FieldModel(car())
    >>> model.kind, model.n, model.m, model.names
    ('casadi-dop853', 4, 2, ('xc', 'yc', 'theta', 'phi'))
    >>> X, J = model.predict_jacobian([0, 0, 0, 0], [[1, 0], [1, 0.5]])
    >>> X.shape, J.shape
    ((2, 4), (8, 4))
    >>> [round(float(c), 12) for c in X[0]]
    [1.0, 0.0, 0.0, 0.0]
    >>> FieldModel(chained(4)).flow([0, 0, 0, 0], [1, 1])
    array([1.        , 1.        , 0.5       , 0.16666667])
    """

    def __init__(
        self,
        system: DriftlessSystem,
        Te: float = 1.0,
        method: str = "auto",
        substeps: int | None = None,
        parameters: Mapping | None = None,
        max_error_estimate: float = 1e-6,
        jit: bool | None = None,
    ):
        system = _with_parameters(system, parameters)
        self.system = system
        self._jit_option = jit
        self.n, self.m = system.dimension, system.inputs
        self.names = tuple(str(c) for c in system.coords)
        self.Te = float(Te)
        if not (np.isfinite(self.Te) and self.Te > 0):
            raise ValueError(f"Te must be a positive number, got {Te!r}")
        if method not in ("auto", "exact", "casadi", "scipy"):
            raise ValueError(f"method must be 'auto', 'exact', 'casadi' or 'scipy', got {method!r}")
        components = [c for Z in system.fields for c in Z]
        self.guards = domain_guards(components)
        self.substeps = int(substeps or DEFAULT_SUBSTEPS)
        self.max_error_estimate = float(max_error_estimate)
        if method in ("auto", "exact"):
            try:
                self._exact = _ExactMoves(system)
                self.kind = "exact"
                return
            except (NotEnclosable, ValueError) as exc:
                if method == "exact":
                    raise ValueError(f"no exact flow for this system: {exc}") from None
        if method in ("auto", "casadi"):
            try:
                import casadi  # noqa: F401
            except ImportError:
                if method == "casadi":
                    raise ImportError("method='casadi' needs CasADi: pip install 'chained-nmpc[model]'") from None
            else:
                self.kind = "casadi-dop853"
                self._casadi: dict = {}
                self._build_casadi_move()
                self._evaluations = 0
                self._jit = None  # the compiled move (liealg.flows.compiled_move), once loaded
                self._jit_path = None  # its library, once compiled (set by the compiling thread)
                self._jit_state = "vm" if jit is not False else "off"  # "vm", "compiling", "compiled" or "off"
                if jit:
                    self.compile(block=True)
                return
        self.kind = "scipy-dop853"

    # -- public -------------------------------------------------------------------------------

    def flow(self, x, u) -> np.ndarray:
        """The state after one move.

        Parameters
        ----------
        x : array_like, shape (n,)
            The state at the start of the move.
        u : array_like, shape (m,)
            The inputs held during the move.

        Returns
        -------
        numpy.ndarray, shape (n,)
            The state at the end of the move; :class:`ModelDomainError` where undefined.
        """
        return self.predict(x, [u])[0]

    def predict(self, x0, U) -> np.ndarray:
        """The states at the ends of ``N`` held moves.

        Parameters
        ----------
        x0 : array_like, shape (n,)
            The initial state.
        U : array_like, shape (N, m)
            Row ``j`` holds the inputs of move ``j``.

        Returns
        -------
        numpy.ndarray, shape (N, n)
            Row ``j`` is the state at the end of move ``j``; :class:`ModelDomainError` where
            undefined.
        """
        return self._evaluate(x0, U, jacobian=False)[0]

    def predict_jacobian(self, x0, U) -> tuple:
        """The states at the ends of ``N`` held moves and their Jacobian with respect to ``U``.

        Parameters
        ----------
        x0, U : array_like
            As in :meth:`predict`: the initial state (shape ``(n,)``), the moves (shape ``(N, m)``).

        Returns
        -------
        X : numpy.ndarray, shape (N, n)
            As :meth:`predict`.
        J : numpy.ndarray, shape (N n, N m)
            ``J[j n + k, l m + i] = d X[j, k] / d U[l, i]`` (rows and columns move-major, as
            ``X.ravel()`` and ``U.ravel()``; zero for ``l > j``).  :class:`ModelDomainError`
            where undefined.
        """
        return self._evaluate(x0, U, jacobian=True)

    def reference(self, x0, U, tol: float = 1e-13) -> np.ndarray:
        """The states of :meth:`predict` by ``solve_ivp`` (DOP853) at a tight tolerance: slow, for checks.

        The right-hand side (state and variational equations) is sympy's, not the model's, so the
        comparison checks the CasADi translation too.

        Parameters
        ----------
        x0, U : array_like
            As in :meth:`predict`.
        tol : float, optional
            ``rtol = atol`` of ``solve_ivp`` (default ``1e-13``).

        Returns
        -------
        numpy.ndarray, shape (N, n)
            The states at the move ends (:class:`ModelDomainError` where undefined).
        """
        x0, U = self._checked(x0, U)
        got = self._moves(x0, U * self.Te, tol=tol)
        if got is None:
            self._domain_error(None, None)
        return got[0]

    def compile(self, block: bool = True) -> bool:
        """Evaluate the CasADi route by compiled C from now on (:mod:`liealg.flows.compiled_move`).

        A model does this by itself, in the background, after :data:`liealg.flows.compiled_move.JIT_AFTER`
        evaluations; this starts it now.  The library is cached per machine: for a second model of
        the same fields (and ``Te``, ``substeps``) this loads it at once.

        Parameters
        ----------
        block : bool
            Wait for the compiler (default); else compile in the background.

        Returns
        -------
        bool
            Whether the compiled route is in use now (``False``: another route, no C compiler,
            ``CHAINED_NMPC_JIT=0``, a failed compilation, or still compiling).
        """
        if self.kind != "casadi-dop853":
            return False
        if self._jit is None and self._jit_state == "vm":
            self._start_jit(block)
        if self._jit is None and self._jit_path is not None:
            self._load_jit()
        return self._jit is not None

    # -- routes -------------------------------------------------------------------------------

    def _jit_step(self):
        """Count an evaluation; start the compilation after JIT_AFTER of them; load the library once there."""
        if self._jit_path is not None:
            self._load_jit()
            return
        self._evaluations += 1
        if self._jit_state == "vm":
            from .compiled_move import JIT_AFTER

            if self._evaluations >= JIT_AFTER:
                self._start_jit(block=False)

    def _start_jit(self, block: bool):
        from .compiled_move import c_source, compiler, library_for, start_compile

        source = c_source(self._move_fn, self._sign_fn)
        target = library_for(source)
        if target.exists():
            self._jit_path = target
            self._load_jit()
            return
        if compiler() is None:
            self._jit_state = "off"
            return
        self._jit_state = "compiling"

        def done(ok: bool):
            if ok:
                self._jit_path = target
            else:
                self._jit_state = "off"

        thread = start_compile(source, target, done)
        if thread is None:
            self._jit_state = "off"
        elif block:
            thread.join()

    def _load_jit(self):
        from .compiled_move import CompiledMove

        try:
            self._jit = CompiledMove(self._jit_path, self.n, self.m, len(self.guards))
            self._jit_state = "compiled"
        except RuntimeError:  # a library that does not load (a broken cache file): the VM goes on
            self._jit_state = "off"
        self._jit_path = None if self._jit is None else self._jit_path

    def _checked(self, x0, U):
        x0 = np.asarray(x0, dtype=float).reshape(self.n)
        U = np.asarray(U, dtype=float)
        if U.ndim != 2 or U.shape[1] != self.m or U.shape[0] < 1:
            raise ValueError(f"U must have shape (N, {self.m}) with N >= 1, got {U.shape}")
        if not (np.all(np.isfinite(x0)) and np.all(np.isfinite(U))):
            raise ValueError("x0 and U must be finite")
        return x0, U

    def _evaluate(self, x0, U, jacobian: bool):
        x0, U = self._checked(x0, U)
        if self.kind == "casadi-dop853":
            if self._jit is None and self._jit_state != "off":
                self._jit_step()
            if self._jit is not None:
                X, J, G, error = self._jit(x0, U, jacobian)
            else:
                X, J, G, error = self._casadi_call(x0, U, jacobian)
            bad = np.nonzero(np.any(~(G > 0), axis=0))[0] if G.size else []
            if len(bad):
                j = int(bad[0])
                k = int(np.nonzero(~(G[:, j] > 0))[0][0])
                self._domain_error(j, self.guards[k][0])
            self._check_finite(X, J)
            if not error <= self.max_error_estimate:
                raise ModelAccuracyError(
                    f"the integrator's error estimate {error:.1e} exceeds {self.max_error_estimate:.0e} "
                    f"(moves too large, or too close to where the fields are undefined)"
                )
        else:
            got = self._moves(x0, U * self.Te)
            if got is None:
                self._domain_error(None, None)
            X, J = got
            J = J * self.Te
            self._check_finite(X, J)
        return X, J

    def _check_finite(self, X, J):
        if not (np.all(np.isfinite(X)) and (J is None or np.all(np.isfinite(J)))):
            bad = np.nonzero(~np.all(np.isfinite(X), axis=1))[0]
            self._domain_error(int(bad[0]) if len(bad) else None, None)

    def _domain_error(self, move, guard):
        if guard is None:
            where = f" in move {move}" if move is not None else ""
            raise ModelDomainError(
                f"the prediction leaves the domain of the fields{where} (a result is not finite "
                f"or a guard changed sign)",
                move,
                None,
            )
        raise ModelDomainError(
            f"the prediction leaves the domain of the fields in move {move}: {guard} changes sign or vanishes",
            move,
            guard,
        )

    def _scipy_parts(self):
        """The sympy right-hand side with variational equations and the guards on balls, built once."""
        if not hasattr(self, "_numerical"):
            self._numerical = NumericalFlow(self.system, [0] * self.n)
            self._positive = np.array([positive for _, positive in self.guards], dtype=bool)
            self._guard_f = [_ball_or_none(g, self.system.coords) for g, _ in self.guards]

    def _moves(self, x0, U, tol: float | None = None):
        """Exact or scipy route (``tol``: that of solve_ivp): the states at the move ends and their Jacobian."""
        n, m = self.n, self.m
        z = np.asarray(x0, float)
        scipy = self.kind != "exact" or tol is not None
        if scipy:
            self._scipy_parts()
            tol = NumericalFlow.rtol if tol is None else tol
            signs = np.where(self._positive, 1.0, np.sign(self._guard_values(z)))
            if not np.all(signs * self._guard_values(z) > 0):
                return None
        states, J, row = [], np.zeros((len(U) * n, len(U) * m)), np.zeros((n, 0))
        for j, u in enumerate(U):
            got = self._scipy_move(z, u, signs, j, tol) if scipy else self._exact.move(z, u)
            if got is None:
                return None
            z, D = got
            if scipy and not np.all(signs * self._guard_values(z) > 0):
                return None
            row = np.hstack([D[:, :n] @ row, D[:, n:]])
            J[j * n : (j + 1) * n, : row.shape[1]] = row
            states.append(z)
        return np.array(states), J

    def _scipy_move(self, z, u, signs, move, tol):
        """One move by solve_ivp on the state and its variational equations, stopped where a guard vanishes."""
        from scipy.integrate import solve_ivp

        n, m = self.n, self.m
        rhs_sens, calls, last = self._numerical._f, [0], [z]

        def rhs(t, y):
            calls[0] += 1
            if calls[0] > _MAX_RHS_CALLS:
                raise FloatingPointError("the integrator stalls")
            last[0] = y[:n]
            return rhs_sens(y, u)

        events, watched = [], [k for k, f in enumerate(self._guard_f) if f is not None]
        for k in watched:
            events.append(lambda t, y, k=k: signs[k] * self._guard_values(y[:n], only=k)[0])
            events[-1].terminal = True
        y0 = np.concatenate([z, np.hstack([np.eye(n), np.zeros((n, m))]).ravel()])
        try:
            with np.errstate(all="ignore"):
                sol = solve_ivp(rhs, (0.0, 1.0), y0, method="DOP853", rtol=tol, atol=tol, events=events or None)
            status = sol.status
        except (ArithmeticError, ValueError):
            status = -1
        if status == 1:
            hit = next(i for i, t in enumerate(sol.t_events) if len(t))
            self._domain_error(move, self.guards[watched[hit]][0])
        if status == 0 and np.all(np.isfinite(sol.y[:, -1])):
            y = sol.y[:, -1]
            return y[:n], y[n:].reshape(n, n + m)
        if watched:
            # the integrator failed or stalled: blame the guard closest to vanishing where it stopped
            values = signs * self._guard_values(last[0])
            self._domain_error(move, self.guards[int(np.nanargmin(np.where(np.isfinite(values), values, -np.inf)))][0])
        return None

    def _guard_values(self, z, only=None):
        """The guards at ``z`` (midpoints of ball evaluations; 1 for a guard with no ball form, not checked)."""
        from flint import acb

        out = []
        for f in self._guard_f if only is None else [self._guard_f[only]]:
            if f is None:
                out.append(1.0)
                continue
            try:
                v = f([acb(float(c)) for c in z], False)
                out.append(float(v.real.mid()) if v.is_finite() else np.nan)
            except (ZeroDivisionError, ValueError):
                out.append(np.nan)
        return np.array(out)

    # -- CasADi ---------------------------------------------------------------------------------

    def _build_casadi_move(self):
        """One move (DOP853 fixed steps, time scaled to [0, 1]) and the guard values at its substep ends."""
        import casadi as ca
        from scipy.integrate import DOP853

        n, m, k = self.n, self.m, self.substeps
        x = ca.SX.sym("x", n)
        u = ca.SX.sym("u", m)
        s = ca.SX.sym("s", len(self.guards))  # sign each guard must keep
        env = {c: x[i] for i, c in enumerate(self.system.coords)}
        rhs = ca.DM.zeros(n, 1)
        for i, Z in enumerate(self.system.fields):
            rhs = rhs + self.Te * u[i] * ca.vertcat(*[to_casadi(c, env) for c in Z])
        f = ca.Function("rhs", [x, u], [rhs])
        gexpr = [to_casadi(g, env) for g, _ in self.guards]
        g = ca.Function("guards", [x], [ca.vertcat(*gexpr) if gexpr else ca.DM.zeros(0, 1)])
        A, B, E3, E5 = DOP853.A, DOP853.B, DOP853.E3, DOP853.E5
        h = 1.0 / k
        z = x
        gmin = s * g(x)
        error = 0
        for _ in range(k):
            K = []
            for st in range(DOP853.n_stages):
                zs = z
                for j in range(st):
                    if A[st, j] != 0:
                        zs = zs + (h * A[st, j]) * K[j]
                K.append(f(zs, u))
            z = z + sum(((h * B[st]) * K[st] for st in range(DOP853.n_stages) if B[st] != 0), ca.DM.zeros(n, 1))
            gmin = ca.fmin(gmin, s * g(z))
            # the error estimate of DOP853 (Hairer, Norsett, Wanner; as in scipy), per component
            K.append(f(z, u))
            e5 = sum((E5[st] * K[st] for st in range(len(K)) if E5[st] != 0), ca.DM.zeros(n, 1))
            e3 = sum((E3[st] * K[st] for st in range(len(K)) if E3[st] != 0), ca.DM.zeros(n, 1))
            error = error + h * ca.mmax(e5**2 / ca.sqrt(e5**2 + 0.01 * e3**2 + 1e-300))
        xu = ca.vertcat(x, u)
        self._move_sx = (x, u, s, z, ca.jacobian(z, xu), gmin, error)
        # the move alone, dense outputs: what liealg.flows.compiled_move compiles to C
        self._move_fn = ca.Function(
            "move", [x, u, s], [z, ca.densify(self._move_sx[4]), ca.densify(ca.vertcat(gmin, error))]
        )
        self._guard_sign = ca.Function(
            "sign",
            [x],
            [
                ca.vertcat(*[ca.DM(1) if positive else ca.sign(ge) for ge, (_, positive) in zip(gexpr, self.guards)])
                if gexpr
                else ca.DM.zeros(0, 1)
            ],
        )
        self._sign_fn = ca.Function("sign", [x], [ca.densify(self._guard_sign(x))])

    def _casadi_function(self, N: int, jacobian: bool):
        key = (N, jacobian)
        if key in self._casadi:
            return self._casadi[key]
        if len(self._casadi) >= 16:  # the horizons of a few controllers: bounded
            self._casadi.pop(next(iter(self._casadi)))
        import casadi as ca

        n, m = self.n, self.m
        x, u, s, z, D, gmin, error = self._move_sx
        step = ca.Function(
            "step", [x, u, s], [z, D, ca.vertcat(gmin, error)] if jacobian else [z, ca.vertcat(gmin, error)]
        )
        X0 = ca.SX.sym("x0", n)
        U = ca.SX.sym("U", m, N)
        S = self._guard_sign(X0)
        state, Xs, Gs, rows = X0, [], [], []
        for j in range(N):
            out = step(state, U[:, j], S)
            if jacobian:
                state, Dj, gj = out
                Dx, Du = Dj[:, :n], Dj[:, n:]
                prev = rows[-1] if rows else []
                rows.append([Dx @ blk for blk in prev] + [Du])
            else:
                state, gj = out
            Xs.append(state)
            Gs.append(gj)
        outs = [ca.horzcat(*Xs), ca.horzcat(*Gs)]
        if jacobian:
            Jm = ca.vertcat(*[ca.horzcat(*(row + [ca.SX.zeros(n, m)] * (N - len(row)))) for row in rows])
            outs.append(Jm)
        fn = ca.Function(f"predict{N}", [X0, U], outs)
        self._casadi[key] = fn
        return fn

    def _casadi_call(self, x0, U, jacobian):
        N = U.shape[0]
        out = self._casadi_function(N, jacobian)(x0, U.T)
        X = np.array(out[0]).T.reshape(N, self.n)
        G = np.array(out[1]).reshape(len(self.guards) + 1, N)
        J = np.array(out[2]) if jacobian else None
        return X, J, G[:-1], float(np.sum(G[-1]))


def _ball_or_none(expr, coords):
    """:func:`liealg.flows.held.ball_evaluator` of a guard, or ``None`` (NaN: refused) when it has no ball form."""
    try:
        return ball_evaluator(expr, list(coords))
    except NotEnclosable:
        return None


def _with_parameters(system: DriftlessSystem, parameters: Mapping | None) -> DriftlessSystem:
    """Substitute the parameter values; refuse any free symbol that is not a coordinate, naming it."""
    coords = set(system.coords)
    fields = system.fields
    if parameters:
        by_name = {}
        for key, value in parameters.items():
            name = key.name if isinstance(key, sp.Symbol) else str(key)
            value = sp.nsimplify(value) if isinstance(value, float) else sp.sympify(value)
            if not (value.is_number and value.is_finite and value.is_real):
                raise ValueError(f"parameter {name} must be a finite real number, got {value}")
            by_name[name] = value
        subs = {s: by_name[s.name] for Z in fields for s in Z.free_symbols if s not in coords and s.name in by_name}
        fields = tuple(Z.subs(subs) for Z in fields)
    extra = sorted({s for Z in fields for s in Z.free_symbols} - coords, key=str)
    if extra:
        names = ", ".join(str(s) for s in extra)
        raise ValueError(
            f"the fields have free symbol(s) {names} that are not coordinates "
            f"{tuple(str(c) for c in system.coords)}: give their values (parameters={{'{extra[0]}': ...}})"
        )
    return DriftlessSystem(system.coords, fields, name=system.name)


# ---------------------------------------------------------------------------------------------
# exact moves: the polynomial flow in (x, u) from liealg.flows.held.PolynomialFlow
# ---------------------------------------------------------------------------------------------


class _ExactMoves:
    """One held move of polynomial triangular fields as polynomials in ``(x, u)`` with float coefficients.

    :class:`PolynomialFlow` gives flows from a fixed rational point.  The flow from a general
    ``x`` is obtained from it on the system with ``n`` extra translation fields ``e_k`` (still
    polynomial and triangular): a first move ``(u = 0, v = x)`` from the origin reaches ``x``, the
    second move ``(u, v = 0)`` is the move wanted.
    """

    def __init__(self, system: DriftlessSystem):
        n, m = system.dimension, system.inputs
        translations = tuple(sp.Matrix([1 if r == k else 0 for r in range(n)]) for k in range(n))
        extended = DriftlessSystem(system.coords, tuple(system.fields) + translations)
        flow = PolynomialFlow(extended, [0] * n)
        R, s = flow.polys(2)
        gens = list(R.symbols)
        mm = m + n
        x = [sp.Dummy(f"x{k}") for k in range(n)]  # Dummies: never a coordinate's name
        u = [sp.Dummy(f"u{i}") for i in range(m)]
        subs = {}
        for i in range(mm):
            subs[gens[i]] = 0 if i < m else x[i - m]  # move 1: u = 0, v = x
            subs[gens[mm + i]] = u[i] if i < m else 0  # move 2: u, v = 0
        variables = list(x) + list(u)
        self.n, self.m = n, m
        # every value and every partial derivative as rows of one matrix over one set of monomials
        polys = []
        for p in s:
            P = sp.Poly(p.as_expr(*gens).subs(subs), *variables, domain=sp.QQ)
            polys.append(P)
        polys += [P.diff(v) for P in polys[:n] for v in variables]
        monomials = sorted({mon for P in polys for mon in P.monoms()})
        column = {mon: c for c, mon in enumerate(monomials)}
        self.exponents = np.array(monomials, dtype=float).reshape(len(monomials), n + m)
        self.coefficients = np.zeros((len(polys), len(monomials)))
        for r, P in enumerate(polys):
            for mon, coef in P.terms():
                self.coefficients[r, column[mon]] = float(coef)

    def move(self, z, u):
        v = np.concatenate([np.asarray(z, float), np.asarray(u, float)])
        with np.errstate(all="ignore"):
            values = self.coefficients @ np.prod(v**self.exponents, axis=1)
        n = self.n
        return values[:n], values[n:].reshape(n, n + self.m)
