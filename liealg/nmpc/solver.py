"""One NMPC optimisation (2): Levenberg-Marquardt on the box of the bounds, SLSQP under state bounds."""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .engine import resolve_engine
from .model_problem import ModelProblem
from .prediction import move_index, predict_with_jacobian, residual_scale, states_at_offsets
from .samples import fill_samples, sample_layout, samples_t
from .settings import NMPCSettings

__all__ = ["SolveReport", "solve", "Problem", "make_problem", "levenberg_marquardt", "refine_plan", "lapack_dposv"]


@dataclass
class SolveReport:
    """What one NMPC optimisation returned."""

    u: np.ndarray
    """The plan: ``Nc`` moves, shape ``(Nc, m)`` (``(Nc, 2)``: ``(v, w)``, for the chained system)."""
    cost: float
    """Its cost ``J`` (1) with the weights (14) (not normalised)."""
    status: str
    """``"converged"``, ``"max_iter"``, ``"infeasible"`` or the SLSQP message."""
    success: bool
    """False when the solver did not meet its tolerance or a constraint is violated."""
    iterations: int
    """Iterations (summed over the stages and the starts)."""
    nfev: int
    """Evaluations of the prediction (with or without Jacobian)."""
    njev: int
    """Evaluations of the analytic Jacobian."""
    seconds: float
    """Wall time of the solve."""
    method: str
    """``"lm"`` or ``"lm+slsqp"`` (and ``"multistart(K)"`` at a first step)."""
    flops: int = 0
    """Model of the floating-point work (Jacobians, normal equations, solves): machine-independent."""
    violation: float = 0.0
    """Largest state-bound violation of the plan at the constraint points."""


@functools.lru_cache(maxsize=64)
def _constants(s: NMPCSettings) -> tuple:
    """What every problem of the settings ``s`` shares (residual scale, layout, flop model, bounds, the
    compiled kernels or ``None``, the move index of each interval), computed once per settings."""
    sc = residual_scale(s)
    npow = max(s.n - 1, 1)
    nv = 2 * s.Nc
    # flops of one evaluation: the two products D P and Z P, and the scaling
    ev = 2 * s.Np * npow * (s.Np + 1) * s.n * (1 + nv) + 2 * s.Np * s.n * nv
    ev += 2 * s.Np * s.n * (nv + 1) ** 2 + s.Np * s.n * (nv + 1)  # the Gram product and scaling
    idx = np.array(
        [-1 if move_index(j, s.Nc, s.tail) is None else move_index(j, s.Nc, s.tail) for j in range(s.Np)],
        dtype=np.int64,
    )
    xm = s.x_max_vector()
    return (
        sc,
        float(s.weights()[-1]),
        sample_layout(s.n, s.Np, s.Nc, s.tail, s.Te),
        np.ascontiguousarray(sc.T),
        ev,
        s.bounds(),
        s.u_max is not None,
        np.eye(2 * s.Nc),
        resolve_engine(s.engine),
        idx,
        np.ascontiguousarray(sc),
        None if xm is None else np.ascontiguousarray(np.minimum(xm, 1e300)),
    )


class Problem:
    """The least-squares problem of one NMPC step, counting its evaluations.

    With the compiled engine (``s.engine``, :mod:`.engine`) the evaluations and the
    Levenberg-Marquardt loop run in :mod:`.compiled` (attribute ``kernels``); ``kernels is None``:
    the numpy reference.
    """

    def __init__(self, x0, y_d, s: NMPCSettings):
        if s.m != 2:
            raise ValueError(
                f"the chained system has two inputs (v, w), the settings have m = {s.m}: "
                "give the model (model=FieldModel(...)) for another system"
            )
        self.x0 = np.array(x0, dtype=float)  # own copy: the layout caches the start state by identity
        self.y_d = np.ascontiguousarray(y_d, dtype=float)
        self.s = s
        (
            self.scale,
            self.unscale,
            self._layout,
            self._scaleT,
            self._eval_flops,
            self.bounds,
            self.boxed,
            self.eye,
            self.kernels,
            self._idx,
            self._scale_c,
            self._xmax,
        ) = _constants(s)
        self.nfev = 0
        self.njev = 0
        self.flops = 0
        self.nvar = 2 * s.Nc
        self._last = None
        self._ydT = self.y_d[:, None]
        self._ydsc = self._ydT * self._scaleT if self.y_d.any() else None

    def gram(self, z):
        """``G = [r J]^T [r J]`` at ``z`` (shape (2Nc+1, 2Nc+1)): all the Gauss-Newton method reads.

        ``G[0, 0] = r^T r``, ``G[0, 1:] = J^T r`` and ``G[1:, 1:] = J^T J`` for the scaled
        residuals and Jacobian of :meth:`residual_jac`: one evaluation (:func:`fill_samples`), one scaling
        and one product, so an iteration never forms ``J`` as an array of its own.
        """
        self.nfev += 1
        self.njev += 1
        self.flops += self._eval_flops
        if self.kernels is not None:
            G = np.empty((1 + self.nvar, 1 + self.nvar))
            self.kernels.gram(
                self.x0, self.y_d, np.ascontiguousarray(z, dtype=float), self._idx, float(self.s.Te), self._scale_c, G
            )
            return G
        L = self._layout
        B = fill_samples(L, self.x0, z)
        B3 = B.reshape(1 + self.nvar, L.n, L.Np)
        np.multiply(B3, self._scaleT, out=B3)
        if self._ydsc is not None:
            B[: L.n] -= self._ydsc
        B2 = B.reshape(1 + self.nvar, -1)
        return B2 @ B2.T

    def residual_jac(self, z):
        """Scaled residuals ``r`` (n*Np, ordered (k, j)) and their Jacobian ``J`` (n*Np, 2Nc).

        ``r^T r = J_cost / alpha^{Np-1}``; ``J`` is returned as the transpose of a C-ordered
        (2Nc, n*Np) array (``J.T @ r`` and ``J.T @ J`` are the products the solver needs).
        """
        self.nfev += 1
        self.njev += 1
        self.flops += self._eval_flops
        if self.kernels is not None:
            X, S = self.kernels.states(
                self.x0, np.ascontiguousarray(z, dtype=float), self._idx, float(self.s.Te), 1, True
            )
            r = ((X - self.y_d) * self.scale).T.ravel()
            J = (S * self.scale[:, :, None]).transpose(1, 0, 2).reshape(-1, self.nvar)
            return r, J
        XT, ST = samples_t(self.x0, z, self._layout)
        XT -= self._ydT
        XT *= self._scaleT
        ST *= self._scaleT
        return XT.ravel(), ST.reshape(self.nvar, -1).T

    def cost_of(self, z) -> float:
        last = self._last
        if last is not None and (last[0] is z or np.array_equal(last[0], z)):
            return last[1] * self.unscale
        if self.kernels is not None:
            X, _ = self.kernels.states(
                self.x0, np.ascontiguousarray(z, dtype=float), self._idx, float(self.s.Te), 1, False
            )
            return float(np.sum(((X - self.y_d) * self.scale) ** 2)) * self.unscale
        XT, _ = samples_t(self.x0, np.asarray(z, dtype=float), self._layout, False)
        return float(np.sum(((XT - self._ydT) * self._scaleT) ** 2)) * self.unscale

    def state_constraints(self, z):
        """Values ``x_max - |x|`` as two-sided rows (>= 0 feasible) at the constraint points, and Jacobian."""
        s = self.s
        self.nfev += 1
        self.njev += 1
        if self.kernels is not None:
            X, S = self.kernels.states(
                self.x0, np.ascontiguousarray(z, dtype=float), self._idx, float(s.Te), s.substeps, True
            )
        else:
            X, S = predict_with_jacobian(self.x0, z, s, substeps=s.substeps)
        xm = s.x_max_vector()
        c = np.concatenate([(xm - X).ravel(), (xm + X).ravel()])
        Sf = S.reshape(-1, self.nvar)
        dc = np.vstack([-Sf, Sf])
        self.flops += s.Np * s.substeps * (2 * s.n * s.n * self.nvar + 4 * s.n * s.n)
        return c, dc

    def violation(self, z) -> float:
        """Largest violation of the state bounds at the constraint points (0 without state bounds)."""
        s = self.s
        if s.x_max is None:
            return 0.0
        self.nfev += 1
        if self.kernels is not None:
            return float(
                self.kernels.max_violation(
                    self.x0, np.ascontiguousarray(z, dtype=float), self._idx, float(s.Te), s.substeps, self._xmax
                )
            )
        offsets = tuple(float(s.Te) * m / s.substeps for m in range(1, s.substeps + 1))
        X, _ = states_at_offsets(self.x0, z, s, offsets, False)
        return float(max(0.0, np.max(np.abs(X) - s.x_max_vector())))


_DPOSV = None


def lapack_dposv():
    """LAPACK ``dposv`` (imported on first use: importing scipy.linalg takes a tenth of a second)."""
    global _DPOSV
    if _DPOSV is None:
        from scipy.linalg.lapack import dposv as _DPOSV
    return _DPOSV


def _box_qp(
    A: np.ndarray,
    g: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    at_lo: np.ndarray,
    at_hi: np.ndarray,
    dposv,
    p0: np.ndarray | None = None,
) -> tuple[np.ndarray, int]:
    """``min g.p + p.A.p/2`` on the box ``lo <= p <= hi`` (A positive definite, ``lo <= 0 <= hi``).

    Primal active-set method (Nocedal & Wright, Algorithm 16.3, for bounds): from ``p = 0`` with
    the working set ``at_lo``/``at_hi`` (variables held at a bound), solve for the minimiser on the
    face, step towards it until a bound blocks (then hold that variable), and when the face's
    minimiser is reached release the held variable whose multiplier has the wrong sign, until the
    KKT conditions hold.  A strictly convex QP: finite, usually one round.  With ``p0`` (a feasible
    point, e.g. the minimiser of the same box for a smaller damping, the variables of the working
    set at their bounds) the method starts there instead of ``p = 0``: a rejected
    Levenberg-Marquardt step is re-solved from its own solution, whose working set is nearly the
    new one.  Returns ``(p, info)``, ``info != 0`` when a Cholesky factorisation failed.
    """
    nv = len(g)
    held_lo, held_hi = at_lo.copy(), at_hi.copy()
    held = held_lo | held_hi
    if p0 is None:
        p = np.zeros(nv)
    else:
        p = np.minimum(np.maximum(p0, lo), hi)
        p[held_lo] = lo[held_lo]
        p[held_hi] = hi[held_hi]
    for _ in range(4 * nv + 4):
        some_held = bool(held.any())
        if some_held:
            fi = np.flatnonzero(~held)
            hj = np.flatnonzero(held)
            if fi.size:
                _, pf, info = dposv(A[fi[:, None], fi], -(g[fi] + A[fi[:, None], hj] @ p[hj]))
                if info != 0:
                    return p, info
            else:
                pf = np.zeros(0)
            cur, lo_f, hi_f = p[fi], lo[fi], hi[fi]
        else:
            _, pf, info = dposv(A, -g)
            if info != 0:
                return p, info
            cur, lo_f, hi_f = p, lo, hi
        if pf.size and float(np.maximum(lo_f - pf, pf - hi_f).max()) > 0.0:
            # a bound blocks the way to the face's minimiser: go as far as it, hold it
            d = pf - cur
            t = np.full(d.size, np.inf)
            up, down = d > 0, d < 0
            t[up] = (hi_f[up] - cur[up]) / d[up]
            t[down] = (lo_f[down] - cur[down]) / d[down]
            j = int(np.argmin(t))
            alpha = min(max(float(t[j]), 0.0), 1.0)
            new = cur + alpha * d
            k = int(fi[j]) if some_held else j
            if some_held:
                p[fi] = new
            else:
                p = new
            if d[j] > 0:
                p[k], held_hi[k] = hi[k], True
            else:
                p[k], held_lo[k] = lo[k], True
            held[k] = True
            continue
        if some_held:
            p[fi] = pf
        else:
            return pf, 0
        # multipliers of the held bounds: q >= 0 at a lower bound, q <= 0 at an upper one
        q = A[hj] @ p + g[hj]
        wrong = np.where(held_lo[hj], -q, q)
        j = int(np.argmax(wrong))
        if wrong[j] <= 1e-14 * (abs(float(q[j])) + float(np.abs(g).max()) + 1e-300):
            return p, 0
        k = int(hj[j])
        held_lo[k] = held_hi[k] = held[k] = False
    return p, 0


def levenberg_marquardt(prob: Problem, z0: np.ndarray, lb: np.ndarray, ub: np.ndarray, max_iter: int, tol: float):
    """Levenberg-Marquardt on the box ``lb <= z <= ub`` (Nielsen's damping update).

    Each iteration minimises the damped Gauss-Newton model
    ``||r + J dz||^2 + mu dz^T diag(J^T J) dz`` -- without bounds by one Cholesky factorisation of
    the 2Nc x 2Nc normal equations (LAPACK ``dposv``; a matrix that is not positive definite raises
    ``mu``), with bounds exactly on the box ``lb - z <= dz <= ub - z`` by a small active-set
    method (:func:`_box_qp`, warm-started with the variables at a bound whose gradient pushes
    outwards).  ``J^T J``, ``J^T r`` and ``r^T r`` come together from one Gram product per
    evaluated point (:meth:`Problem.gram`).  Stops ("converged") on a projected-gradient cosine
    <= 1e-8, on a relative cost decrease <= ``tol`` of an accepted step, on a relative step
    <= ``tol``, or -- without evaluating the step -- when the model predicts a relative decrease
    <= ``tol`` for an (almost) undamped step (``mu <= 1e-6`` relative to ``diag(J^T J)``: the
    model's own measure of stationarity); else ``max_iter`` (then ``status = "max_iter"``).
    Returns ``(z, f, status, iterations)`` with ``f = r^T r`` at ``z``.  On the chained system with
    the compiled engine the whole loop is one call of :func:`liealg.nmpc.compiled.lm` (the same
    steps).
    """
    if lb is prob.bounds[0] and ub is prob.bounds[1]:
        boxed = prob.boxed
    else:
        boxed = bool(np.isfinite(lb).any() or np.isfinite(ub).any())
    kernels = getattr(prob, "kernels", None)
    if kernels is not None:
        return _lm_compiled(prob, kernels, z0, lb, ub, boxed, max_iter, tol)
    dposv = lapack_dposv()
    z = np.clip(z0, lb, ub) if boxed else np.array(z0, dtype=float)
    G = prob.gram(z)
    mu = None
    nu = 2.0
    status = "max_iter"
    it = 0
    fl_iter = len(z) ** 3 // 3 + 3 * len(z) ** 2
    fresh = True  # a new point: its gradient, held set and scaling are (re)computed
    was_lo = was_hi = np.zeros(len(z), dtype=bool)
    retry = None  # the last QP's solution, while its step is re-solved with more damping
    for it in range(1, max_iter + 1):  # noqa: B007  (the count of iterations is returned after the loop)
        if fresh:
            f = float(G[0, 0])
            g = G[0, 1:]
            H = G[1:, 1:]
            if boxed:
                at_lo = (z <= lb) & (g > 0)
                at_hi = (z >= ub) & (g < 0)
                pg = g * ~(at_lo | at_hi)
                # the QP's working set also starts with the variables the last QP held, when they
                # are at their bound (valid: they are active at dz = 0; the active-set method
                # releases those with the wrong multiplier).  Same minimiser, fewer rounds.
                start_lo = at_lo | ((z <= lb) & was_lo)
                start_hi = at_hi | ((z >= ub) & was_hi)
            else:
                pg = g
            d = H.diagonal()
            dmax = max(float(d.max()), 1e-12)
            dfl = np.maximum(d, 1e-12 * dmax)
            # cosine of the projected gradient with each column of J: |pg_i| / (||J_i|| ||r||) <= 1e-8
            if float((pg * (pg / dfl)).max()) <= 1e-16 * f or f <= 1e-30:
                status = "converged"
                break
            if mu is None:
                mu = 1e-9 * dmax
            Dm = prob.eye * dfl
            znorm = math.sqrt(float(z @ z))
            fresh = False
        prob.flops += fl_iter
        A = mu * Dm
        A += H
        if boxed:
            lo_z, hi_z = lb - z, ub - z
            if retry is None:
                dz, info = _box_qp(A, g, lo_z, hi_z, start_lo, start_hi, dposv)
            else:
                dz, info = _box_qp(A, g, lo_z, hi_z, was_lo, was_hi, dposv, p0=retry)
            was_lo, was_hi = dz <= lo_z, dz >= hi_z
            retry = dz.copy() if info == 0 else None
            z_try = np.minimum(np.maximum(z + dz, lb), ub)  # rounding only: dz is in the box
            z_try[was_lo] = lb[was_lo]  # held variables exactly at their bound
            z_try[was_hi] = ub[was_hi]
            dz = z_try - z
            ss = float(dz @ dz)
            pred = -(2.0 * float(g @ dz) + float(dz @ (H @ dz)))  # f - ||r + J dz||^2
        else:
            _, step, info = dposv(A, g, overwrite_a=1)  # dz = -step
            ss = float(step @ step)
            z_try = z - step
            # A step = g: f - ||r - J step||^2 = g.step + mu sum(dfl step^2)
            pred = float(g @ step) + mu * float((step * step) @ dfl)
        if info != 0 or not math.isfinite(ss):
            mu *= nu
            nu *= 2.0
            continue
        if math.sqrt(ss) <= tol * (znorm + tol):
            status = "converged"
            break
        if 0.0 <= pred <= tol * f and mu <= 1e-6 * dmax:
            status = "converged"
            break
        G_t = prob.gram(z_try)
        f_t = float(G_t[0, 0])
        rho = (f - f_t) / pred if pred > 0 else -1.0
        if rho > 0:
            small = (f - f_t) <= tol * f and mu <= 1e-6 * dmax  # not a heavily damped step
            z, G, fresh, retry = z_try, G_t, True, None
            mu *= max(1.0 / 3.0, 1.0 - (2.0 * rho - 1.0) ** 3)
            nu = 2.0
            if small:
                status = "converged"
                break
        else:
            mu *= nu
            nu *= 2.0
    f = float(G[0, 0])
    prob._last = (z, f)
    return z, f, status, it


def _lm_compiled(prob: Problem, kernels, z0, lb, ub, boxed: bool, max_iter: int, tol: float):
    """:func:`levenberg_marquardt` as one compiled call, with the counts (evaluations, flops) the numpy loop keeps."""
    z, f, converged, it, nev, nfact = kernels.lm(
        prob.x0,
        prob.y_d,
        prob._idx,
        float(prob.s.Te),
        prob._scale_c,
        np.ascontiguousarray(z0, dtype=float),
        np.ascontiguousarray(lb, dtype=float),
        np.ascontiguousarray(ub, dtype=float),
        bool(boxed),
        int(max_iter),
        float(tol),
    )
    nv = len(z)
    prob.nfev += nev
    prob.njev += nev
    prob.flops += nev * prob._eval_flops + nfact * (nv**3 // 3 + 3 * nv**2)
    f = float(f)
    prob._last = (z, f)
    return z, f, ("converged" if converged else "max_iter"), int(it)


def _slsqp(prob: Problem, z0: np.ndarray, lb: np.ndarray, ub: np.ndarray, max_iter: int, tol: float):
    """SLSQP with the analytic gradient of the cost and of the state constraints.

    Only the constraint rows that are near active at the start (``|x| >= 3 x_max / 4``) are passed
    to SLSQP; if the result violates another row, that row is added and SLSQP restarts from the
    result (at most 4 rounds).  The returned plan is checked on every row by the caller.
    """
    from scipy.optimize import minimize

    cache = {}

    def fg(z):
        key = z.tobytes()
        if key not in cache:
            got = prob.residual_jac(z)
            cache.clear()
            if got is None:  # off a user's model's domain
                cache[key] = (np.inf, np.zeros(len(z)))
            else:
                r, J = got
                cache[key] = (r @ r, 2.0 * (J.T @ r))
        return cache[key]

    ccache = {}

    def cons(z):
        key = z.tobytes()
        if key not in ccache:
            ccache.clear()
            ccache[key] = prob.state_constraints(z)
        return ccache[key]

    bounds = [(None if not np.isfinite(a) else a, None if not np.isfinite(b) else b) for a, b in zip(lb, ub)]
    z = np.clip(z0, lb, ub)
    c0, _ = cons(z)
    # an unbounded state (x_max = inf) is never selected: its rows are +inf
    xm2 = np.concatenate([np.tile(np.minimum(prob.s.x_max_vector(), 1e300), len(c0) // (2 * prob.s.n))] * 2)
    rows = np.flatnonzero(c0 <= 0.25 * xm2)  # |x| >= 0.75 x_max on that side
    nit = 0
    res = None
    for _ in range(4):
        sel = rows.copy()
        res = minimize(
            lambda q: fg(q)[0],
            z,
            jac=lambda q: fg(q)[1],
            method="SLSQP",
            bounds=bounds,
            constraints=[
                {
                    "type": "ineq",
                    "fun": lambda q, sel=sel: cons(q)[0][sel],
                    "jac": lambda q, sel=sel: cons(q)[1][sel],
                }
            ],
            options={"maxiter": max_iter, "ftol": max(tol, 1e-14)},
        )
        nit += int(res.nit)
        z = np.clip(res.x, lb, ub)
        c, _ = cons(z)
        bad = np.setdiff1d(np.flatnonzero(c < -1e-9), rows)
        if bad.size == 0:
            break
        rows = np.union1d(rows, np.flatnonzero(c <= 0.25 * xm2))
    return z, res, nit


def _violation(prob: Problem, z) -> float:
    return prob.violation(z)


def make_problem(x0, y_d, s: NMPCSettings, model=None):
    """The least-squares problem of one NMPC step: on the exact chained model (``model=None``) or
    on a user's model (a :class:`liealg.flows.field_model.FieldModel`, :class:`.model_problem.ModelProblem`)."""
    if model is None:
        return Problem(x0, y_d, s)
    return ModelProblem(model, x0, y_d, s)


def refine_plan(prob: Problem, z: np.ndarray, s: NMPCSettings):
    """Full solve from an explored plan: LM to convergence, then SLSQP if a state bound is violated."""
    lb, ub = prob.bounds
    z, f, status, it = levenberg_marquardt(prob, z, lb, ub, 3 * s.max_iter, s.tol)
    viol = _violation(prob, z)
    stage = "lm"
    if viol > 1e-9 and np.isfinite(f):  # (f = inf: off a user's model's domain, nothing to repair)
        stage = "lm+slsqp"
        z, res, it2 = _slsqp(prob, z, lb, ub, s.max_iter, s.tol)
        it += it2
        viol = _violation(prob, z)
        status = "converged" if res.success else f"slsqp: {res.message}"
        if viol > 1e-6 and res.success:
            status = "infeasible"
    return z, prob.cost_of(z), status, viol, stage, it


_LAST_SETTINGS: list = [None, None]


def _settings_constants(s: NMPCSettings) -> tuple:
    """:func:`_constants` of ``s``, the last settings' by identity (hashing the settings of every
    solve of a closed loop is work a cold cache makes slow)."""
    last = _LAST_SETTINGS
    if last[0] is not s:
        last[0], last[1] = s, _constants(s)
    return last[1]


def _solve_compiled(x0, y_d, s: NMPCSettings, guess, t0: float):
    """:func:`solve` from one start without state bounds, with the compiled engine: one compiled call
    and as little Python around it as can be (``None``: not the compiled engine, take the general path)."""
    c = _settings_constants(s)
    kernels = c[8]
    if kernels is None:
        return None
    nv = 2 * s.Nc
    z0 = np.zeros(nv) if guess is None else np.ascontiguousarray(guess, dtype=float).reshape(nv)
    lb, ub = c[5]
    out = np.empty(nv + 5)
    kernels.lm_into(
        np.ascontiguousarray(x0, dtype=float),
        np.ascontiguousarray(y_d, dtype=float),
        c[9],
        float(s.Te),
        c[10],
        z0,
        lb,
        ub,
        c[6],
        s.max_iter,
        s.tol,
        out,
    )
    f, converged, it, nev, nfact = out[nv:].tolist()
    flops = int(nev) * c[4] + int(nfact) * (nv**3 // 3 + 3 * nv**2)
    status = "converged" if converged else "max_iter"
    return SolveReport(
        u=out[:nv].reshape(s.Nc, 2),
        cost=f * c[1],
        status=status,
        success=bool(converged),
        iterations=int(it),
        nfev=int(nev),
        njev=int(nev),
        seconds=time.perf_counter() - t0,
        method="lm",
        flops=flops,
        violation=0.0,
    )


def solve(
    x0: Sequence[float], y_d: Sequence[float], s: NMPCSettings, guess=None, starts=None, model=None
) -> SolveReport:
    """One NMPC optimisation (2): the plan of ``Nc`` moves minimising (1) from the model state ``x0``.

    Parameters
    ----------
    x0 : sequence of n floats
        Model state ``y_m(k)`` the prediction starts from.
    y_d : sequence of n floats
        Desired output ``y_d = y_ref - eps`` (constant over the prediction, Section IV-1).
    s : NMPCSettings
    guess : array (Nc, 2), optional
        Initial plan (e.g. the shifted last plan); default zero.
    starts : list of arrays (Nc, 2), optional
        Further initial plans (multistart); the lowest final cost wins (feasible first).
    model : FieldModel, optional
        A user's model (``s.n``, ``s.m`` its dimensions, plans of shape ``(Nc, m)``); default the
        exact chained model.

    Returns
    -------
    SolveReport
        The plan, its cost, the solver's status and counts.

    Examples
    --------
    From ``x = (1, 0, 0, 0, 0)`` with one predicted step, a move back along ``x_1`` is the plan:

    >>> rep = solve([1, 0, 0, 0, 0], [0] * 5, NMPCSettings(Np=1, Nc=1))
    >>> rep.status, round(float(rep.u[0, 0]), 6), rep.cost < 1e-12
    ('converged', -1.0, True)
    """
    t0 = time.perf_counter()
    if model is None and not starts and s.x_max is None:
        fast = _solve_compiled(x0, y_d, s, guess, t0)
        if fast is not None:
            return fast
    lapack_dposv()  # a one-time import is not solve time
    t0 = time.perf_counter()
    prob = make_problem(x0, y_d, s, model)
    lb, ub = prob.bounds
    candidates = [np.zeros(s.m * s.Nc) if guess is None else np.asarray(guess, dtype=float).ravel()]
    for extra in starts or []:
        candidates.append(np.asarray(extra, dtype=float).ravel())
    best = None
    iters = 0
    method = "lm"
    explore = s.max_iter if len(candidates) == 1 else min(s.max_iter, 15)
    if s.x_max is not None:
        explore = min(explore, 60)  # a long LM run is wasted when its plan violates the state bounds
    for z0 in candidates:
        z, f, status, it = levenberg_marquardt(prob, z0, lb, ub, explore, s.tol)
        iters += it
        viol = _violation(prob, z)
        if status == "max_iter" and explore < s.max_iter and viol <= 1e-9 and len(candidates) == 1:
            # the cap under state bounds is for plans that violate them: a feasible one goes on
            z, f, status, it = levenberg_marquardt(prob, z, lb, ub, s.max_iter - explore, s.tol)
            iters += it
            viol = _violation(prob, z)
        stage = "lm"
        if viol > 1e-9 and len(candidates) == 1:
            stage = "lm+slsqp"
            z2, res, it2 = _slsqp(prob, z, lb, ub, s.max_iter, s.tol)
            iters += it2
            v2 = _violation(prob, z2)
            status = "converged" if res.success else f"slsqp: {res.message}"
            z, viol = z2, v2
            if v2 > 1e-6:
                status = "infeasible" if res.success else status
        c = prob.cost_of(z)
        key = (viol > 1e-6, c)
        if best is None or key < best[0]:
            best = (key, z, status, viol, stage)
    (_, c), z, status, viol, stage = best
    if len(candidates) > 1:
        # multistart: each start explores (15 LM iterations, bounds on u only); the lowest
        # cost is then refined (LM, then SLSQP if it violates the state bounds)
        z, c, status, viol, refined, it = refine_plan(prob, z, s)
        iters += it
        stage = refined if refined != "lm" else stage
    method = stage if len(candidates) == 1 else f"{stage}, multistart({len(candidates)})"
    return SolveReport(
        u=z.reshape(s.Nc, s.m),
        cost=c,
        status=status,
        success=(status == "converged" and viol <= 1e-6),
        iterations=iters,
        nfev=prob.nfev,
        njev=prob.njev,
        seconds=time.perf_counter() - t0,
        method=method,
        flops=prob.flops,
        violation=viol,
    )
