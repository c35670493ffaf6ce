"""The compiled inner loop of the chained NMPC (numba): one Levenberg-Marquardt solve in one call.

The same method as :func:`liealg.nmpc.solver.levenberg_marquardt` and :func:`liealg.nmpc.solver._box_qp` -- the same
steps, damping, working sets and stopping tests, in the same order -- written as loops over
scalars and compiled by numba (``cache=True``: compiled once per machine, then loaded from
``__pycache__``).  The pure-numpy solver stays the reference: the tests compare the two on random
problems (costs, plans, Gram matrices, states and Jacobians).

The evaluation here is the sequential one: the state and its sensitivity ``S = dx/dz`` are carried
from move to move, ``x+ = exp(A v t) x + b(v, w, t)`` and ``S+ = exp(A v t) S + [dx+/dv, dx+/dw]``
in the columns of the move (the flow (6) in the group law (A.16), see :mod:`liealg.nmpc`), and the
scaled residuals ``r`` and Jacobian ``J`` of each sample are added to the Gram matrix
``[r J]^T [r J]`` at once: about 5000 multiply-adds for the (2,5) problem of Section V
(``Np = 10``, ``Nc = 5``).  The numpy evaluator (:mod:`.samples`) computes the same polynomials in
another order (the powers of ``E_j - E_s``); the two agree to rounding.

Every function takes plain arrays: ``idx[j]`` is the free move used by interval ``j`` (``-1``: a
zero move), ``scale`` the residual weights ``(Np, n)``.  Nothing here is imported unless numba is
installed and the compiled engine is chosen (:mod:`.engine`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["lm", "lm_into", "gram", "states", "max_violation", "box_qp"]


@njit(cache=True)
def _advance(x, S, ncol, v, w, t, col, xo, So, cm, jac):
    """State (and sensitivity) after holding ``(v, w)`` for ``t`` from ``x`` (``S``): into ``xo`` (``So``).

    ``cm[m] = (v t)^m / m!``; ``x+_0 = x_0 + v t``, ``x+_k = sum_{m<k} cm[m] x_{k-m} + w t cm[k-1] / k``.
    Only the first ``ncol`` columns of ``S`` can be nonzero; the move's own columns are ``2 col``
    and ``2 col + 1``.
    """
    n = x.shape[0]
    tau = v * t
    cm[0] = 1.0
    for m in range(1, n):
        cm[m] = cm[m - 1] * tau / m
    xo[0] = x[0] + tau
    for k in range(1, n):
        acc = w * t * cm[k - 1] / k
        for m in range(k):
            acc += cm[m] * x[k - m]
        xo[k] = acc
    if not jac:
        return
    for a in range(ncol):
        So[0, a] = S[0, a]
    for k in range(1, n):
        for a in range(ncol):
            So[k, a] = S[k, a]
        for m in range(1, k):
            cmm = cm[m]
            for a in range(ncol):
                So[k, a] += cmm * S[k - m, a]
    for a in range(ncol, S.shape[1]):
        for k in range(n):
            So[k, a] = 0.0
    # the move's own derivatives at the old state
    So[0, 2 * col] += t
    for k in range(1, n):
        dv = 0.0
        for m in range(1, k):
            dv += cm[m - 1] * x[k - m]
        dv *= t
        if k >= 2:
            dv += w * t * t * cm[k - 2] / k
        So[k, 2 * col] += dv
        So[k, 2 * col + 1] += t * cm[k - 1] / k


@njit(cache=True)
def _gram_work(n, nv, Np):
    """The work arrays of :func:`_gram` (allocated once per solve: a cold allocation is slow)."""
    return (
        np.empty(n),
        np.empty(n),
        np.zeros((n, nv)),
        np.zeros((n, nv)),
        np.empty(n),
        np.zeros((nv + 1, Np * n)),
        np.empty(nv + 1, dtype=np.int64),
    )


@njit(cache=True)
def _gram(x0, yd, z, idx, T, scale, G, x, xo, S, So, cm, B, first):
    """:func:`gram` on work arrays: the rows ``[r_q, J_q]`` are written as the columns of ``B`` (zeros
    from the allocation stay where a move has not started: ``first[a]`` is the first row that column
    ``a`` of ``J`` can reach, the same at every call), then ``G = B B^T`` by one BLAS product (a tenth
    of the time of loops over 11 x 11 dot products of length 50)."""
    n = x0.shape[0]
    Np = idx.shape[0]
    nv = z.shape[0]
    Q = Np * n
    for k in range(n):
        x[k] = x0[k]
        for a in range(nv):
            S[k, a] = 0.0
    first[0] = 0
    for a in range(1, nv + 1):
        first[a] = Q
    ncol = 0
    q = 0
    for j in range(Np):
        c = idx[j]
        if c >= 0:
            if 2 * c + 2 > ncol:
                for a in range(ncol, 2 * c + 2):
                    first[1 + a] = q
                ncol = 2 * c + 2
            _advance(x, S, ncol, z[2 * c], z[2 * c + 1], T, c, xo, So, cm, True)
            x, xo = xo, x
            S, So = So, S
        for k in range(n):
            sc = scale[j, k]
            B[0, q] = sc * (x[k] - yd[k])
            for a in range(ncol):
                B[1 + a, q] = sc * S[k, a]
            q += 1
    np.dot(B, B.T, G)


@njit(cache=True)
def gram(x0, yd, z, idx, T, scale, G):
    """``G = [r J]^T [r J]`` (shape ``(1 + nv, 1 + nv)``) of the scaled residuals of the samples at ``z``."""
    x, xo, S, So, cm, B, first = _gram_work(x0.shape[0], z.shape[0], idx.shape[0])
    _gram(x0, yd, z, idx, T, scale, G, x, xo, S, So, cm, B, first)


@njit(cache=True)
def states(x0, z, idx, T, substeps, jac):
    """States at ``t = (j + m / substeps) T`` (``m = 1..substeps``) and, if ``jac``, their Jacobian.

    Returns ``X`` (Np substeps, n) and ``S`` (Np substeps, n, nv) (``S`` empty without ``jac``): the
    values of :func:`liealg.nmpc.predict_with_jacobian`.
    """
    n = x0.shape[0]
    Np = idx.shape[0]
    nv = z.shape[0]
    X = np.empty((Np * substeps, n))
    Sout = np.zeros((Np * substeps if jac else 0, n, nv))
    x = x0.copy()
    xo = np.empty(n)
    S = np.zeros((n, nv))
    So = np.zeros((n, nv))
    cm = np.empty(n)
    ncol = 0
    q = 0
    for j in range(Np):
        c = idx[j]
        if c >= 0:
            ncol = max(ncol, 2 * c + 2)
        for m in range(1, substeps + 1):
            if c >= 0:
                _advance(x, S, ncol, z[2 * c], z[2 * c + 1], T * m / substeps, c, xo, So, cm, jac)
                X[q] = xo
                if jac:
                    Sout[q] = So
            else:
                X[q] = x
                if jac:
                    Sout[q] = S
            q += 1
        if c >= 0:
            x, xo = xo, x
            S, So = So, S
    return X, Sout


@njit(cache=True)
def max_violation(x0, z, idx, T, substeps, xmax):
    """``max(0, max |x_k(t)| - xmax_k)`` over the points of :func:`states` (the state bounds' violation)."""
    X, _ = states(x0, z, idx, T, substeps, False)
    worst = 0.0
    for q in range(X.shape[0]):
        for k in range(X.shape[1]):
            e = abs(X[q, k]) - xmax[k]
            if e > worst:
                worst = e
    return worst


@njit(cache=True)
def _chol_solve(A, rows, nr, b, out, L):
    """Solve ``A[rows, rows] p = b`` (the first ``nr`` of ``rows``) by Cholesky (``L``: work, at least
    ``nr x nr``); return 0, or ``j + 1`` when the ``j``-th pivot is not positive (LAPACK ``dposv``'s
    ``info``)."""
    for j in range(nr):
        rj = rows[j]
        s = A[rj, rj]
        for p in range(j):
            s -= L[j, p] * L[j, p]
        if not s > 0.0:
            return j + 1
        d = math.sqrt(s)
        L[j, j] = d
        for i in range(j + 1, nr):
            s2 = A[rows[i], rj]
            for p in range(j):
                s2 -= L[i, p] * L[j, p]
            L[i, j] = s2 / d
    for i in range(nr):
        s = b[i]
        for p in range(i):
            s -= L[i, p] * out[p]
        out[i] = s / L[i, i]
    for i in range(nr - 1, -1, -1):
        s = out[i]
        for p in range(i + 1, nr):
            s -= L[p, i] * out[p]
        out[i] = s / L[i, i]
    return 0


@njit(cache=True)
def _qp_work(nv):
    """The work arrays of :func:`_box_qp`."""
    return (
        np.empty(nv, dtype=np.bool_),
        np.empty(nv, dtype=np.bool_),
        np.empty(nv),
        np.empty(nv, dtype=np.int64),
        np.empty(nv, dtype=np.int64),
        np.empty(nv),
        np.empty(nv),
        np.empty((nv, nv)),
    )


@njit(cache=True)
def box_qp(A, g, lo, hi, at_lo, at_hi, p0, use_p0):
    """``min g.p + p.A.p/2`` on ``lo <= p <= hi``: the primal active-set method of
    :func:`liealg.nmpc.solver._box_qp`, step for step.  Returns ``(p, info)`` (``p`` a new array)."""
    held_lo, held_hi, p, fi, hj, rhs, pf, L = _qp_work(g.shape[0])
    info = _box_qp(A, g, lo, hi, at_lo, at_hi, p0, use_p0, held_lo, held_hi, p, fi, hj, rhs, pf, L)
    return p, info


@njit(cache=True)
def _box_qp(A, g, lo, hi, at_lo, at_hi, p0, use_p0, held_lo, held_hi, p, fi, hj, rhs, pf, L):
    nv = g.shape[0]
    for i in range(nv):
        held_lo[i] = at_lo[i]
        held_hi[i] = at_hi[i]
        p[i] = 0.0
    if use_p0:
        for i in range(nv):
            p[i] = min(max(p0[i], lo[i]), hi[i])
            if held_lo[i]:
                p[i] = lo[i]
            if held_hi[i]:
                p[i] = hi[i]
    gmax = 0.0
    for i in range(nv):
        gmax = max(gmax, abs(g[i]))
    for _ in range(4 * nv + 4):
        nf = 0
        nh = 0
        for i in range(nv):
            if held_lo[i] or held_hi[i]:
                hj[nh] = i
                nh += 1
            else:
                fi[nf] = i
                nf += 1
        for a in range(nf):
            i = fi[a]
            s = -g[i]
            for b in range(nh):
                s -= A[i, hj[b]] * p[hj[b]]
            rhs[a] = s
        if nf:
            info = _chol_solve(A, fi, nf, rhs, pf, L)
            if info != 0:
                return info
        blocked = False
        for a in range(nf):
            i = fi[a]
            if lo[i] - pf[a] > 0.0 or pf[a] - hi[i] > 0.0:
                blocked = True
                break
        if blocked:
            # a bound blocks the way to the face's minimiser: go as far as it, hold it
            tbest = np.inf
            jb = 0
            for a in range(nf):
                i = fi[a]
                d = pf[a] - p[i]
                if d > 0:
                    t = (hi[i] - p[i]) / d
                elif d < 0:
                    t = (lo[i] - p[i]) / d
                else:
                    t = np.inf
                if t < tbest:
                    tbest = t
                    jb = a
            alpha = min(max(tbest, 0.0), 1.0)
            k = fi[jb]
            up = pf[jb] - p[k] > 0
            for a in range(nf):
                i = fi[a]
                p[i] = p[i] + alpha * (pf[a] - p[i])
            if up:
                p[k] = hi[k]
                held_hi[k] = True
            else:
                p[k] = lo[k]
                held_lo[k] = True
            continue
        for a in range(nf):
            p[fi[a]] = pf[a]
        if nh == 0:
            return 0
        # multipliers of the held bounds: q >= 0 at a lower bound, q <= 0 at an upper one
        jw = 0
        wbest = -np.inf
        qbest = 0.0
        for b in range(nh):
            i = hj[b]
            q = g[i]
            for a in range(nv):
                q += A[i, a] * p[a]
            wrong = -q if held_lo[i] else q
            if wrong > wbest:
                wbest = wrong
                jw = b
                qbest = q
        if wbest <= 1e-14 * (abs(qbest) + gmax + 1e-300):
            return 0
        k = hj[jw]
        held_lo[k] = False
        held_hi[k] = False
    return 0


@njit(cache=True)
def lm(x0, yd, idx, T, scale, z0, lb, ub, boxed, max_iter, tol):
    """Levenberg-Marquardt on the box ``lb <= z <= ub``: :func:`liealg.nmpc.solver.levenberg_marquardt`, step for step.

    Returns ``(z, f, converged, iterations, evaluations, factorised)``: ``f = r^T r`` at ``z``, the
    number of Gram evaluations and of iterations that formed the damped matrix (the flop model).
    """
    nv = z0.shape[0]
    z = np.empty(nv)
    for i in range(nv):
        z[i] = min(max(z0[i], lb[i]), ub[i]) if boxed else z0[i]
    G = np.empty((nv + 1, nv + 1))
    Gt = np.empty((nv + 1, nv + 1))
    x, xo, S, So, cm, B, first = _gram_work(x0.shape[0], nv, idx.shape[0])
    held_lo, held_hi, p, fi, hj, rhs, pf, L = _qp_work(nv)
    _gram(x0, yd, z, idx, T, scale, G, x, xo, S, So, cm, B, first)
    nev = 1
    nfact = 0
    mu = -1.0
    nu = 2.0
    converged = False
    it = 0
    fresh = True
    was_lo = np.zeros(nv, dtype=np.bool_)
    was_hi = np.zeros(nv, dtype=np.bool_)
    start_lo = np.zeros(nv, dtype=np.bool_)
    start_hi = np.zeros(nv, dtype=np.bool_)
    retry = np.zeros(nv)
    have_retry = False
    g = np.empty(nv)
    dfl = np.empty(nv)
    A = np.empty((nv, nv))
    lo_z = np.empty(nv)
    hi_z = np.empty(nv)
    z_try = np.empty(nv)
    dz = np.empty(nv)
    rows = np.arange(nv)
    f = G[0, 0]
    dmax = 1.0
    znorm = 0.0
    for it in range(1, max_iter + 1):  # noqa: B007  (the count of iterations is returned after the loop)
        if fresh:
            f = G[0, 0]
            for i in range(nv):
                g[i] = G[0, 1 + i]
            dmax = 1e-12
            for i in range(nv):
                dmax = max(dmax, G[1 + i, 1 + i])
            crit = -np.inf
            for i in range(nv):
                dfl[i] = max(G[1 + i, 1 + i], 1e-12 * dmax)
                pg = g[i]
                if boxed:
                    lo_i = z[i] <= lb[i] and g[i] > 0
                    hi_i = z[i] >= ub[i] and g[i] < 0
                    if lo_i or hi_i:
                        pg = 0.0
                    # the QP's working set also starts with the variables the last QP held, at their bound
                    start_lo[i] = lo_i or (z[i] <= lb[i] and was_lo[i])
                    start_hi[i] = hi_i or (z[i] >= ub[i] and was_hi[i])
                crit = max(crit, pg * (pg / dfl[i]))
            if crit <= 1e-16 * f or f <= 1e-30:
                converged = True
                break
            if mu < 0:
                mu = 1e-9 * dmax
            zz = 0.0
            for i in range(nv):
                zz += z[i] * z[i]
            znorm = math.sqrt(zz)
            fresh = False
        nfact += 1
        for a in range(nv):
            for b in range(nv):
                A[a, b] = G[1 + a, 1 + b]
            A[a, a] += mu * dfl[a]
        if boxed:
            for i in range(nv):
                lo_z[i] = lb[i] - z[i]
                hi_z[i] = ub[i] - z[i]
            if have_retry:
                info = _box_qp(A, g, lo_z, hi_z, was_lo, was_hi, retry, True, held_lo, held_hi, p, fi, hj, rhs, pf, L)
            else:
                info = _box_qp(
                    A, g, lo_z, hi_z, start_lo, start_hi, retry, False, held_lo, held_hi, p, fi, hj, rhs, pf, L
                )
            for i in range(nv):
                was_lo[i] = p[i] <= lo_z[i]
                was_hi[i] = p[i] >= hi_z[i]
                retry[i] = p[i]
            have_retry = info == 0
            ss = 0.0
            for i in range(nv):
                zt = min(max(z[i] + p[i], lb[i]), ub[i])  # rounding only: p is in the box
                if was_lo[i]:
                    zt = lb[i]
                if was_hi[i]:
                    zt = ub[i]
                z_try[i] = zt
                dz[i] = zt - z[i]
                ss += dz[i] * dz[i]
            gd = 0.0
            dHd = 0.0
            for a in range(nv):
                gd += g[a] * dz[a]
                s = 0.0
                for b in range(nv):
                    s += G[1 + a, 1 + b] * dz[b]
                dHd += dz[a] * s
            pred = -(2.0 * gd + dHd)
        else:
            info = _chol_solve(A, rows, nv, g, dz, L)  # dz = step, the move is -step
            ss = 0.0
            gs = 0.0
            ds = 0.0
            for i in range(nv):
                ss += dz[i] * dz[i]
                z_try[i] = z[i] - dz[i]
                gs += g[i] * dz[i]
                ds += dz[i] * dz[i] * dfl[i]
            pred = gs + mu * ds
        if info != 0 or not math.isfinite(ss):
            mu *= nu
            nu *= 2.0
            continue
        if math.sqrt(ss) <= tol * (znorm + tol):
            converged = True
            break
        if 0.0 <= pred <= tol * f and mu <= 1e-6 * dmax:
            converged = True
            break
        _gram(x0, yd, z_try, idx, T, scale, Gt, x, xo, S, So, cm, B, first)
        nev += 1
        f_t = Gt[0, 0]
        rho = (f - f_t) / pred if pred > 0 else -1.0
        if rho > 0:
            small = (f - f_t) <= tol * f and mu <= 1e-6 * dmax  # not a heavily damped step
            for i in range(nv):
                z[i] = z_try[i]
            G, Gt = Gt, G
            fresh = True
            have_retry = False
            mu *= max(1.0 / 3.0, 1.0 - (2.0 * rho - 1.0) ** 3)
            nu = 2.0
            if small:
                converged = True
                break
        else:
            mu *= nu
            nu *= 2.0
    return z, G[0, 0], converged, it, nev, nfact


@njit(cache=True)
def lm_into(x0, yd, idx, T, scale, z0, lb, ub, boxed, max_iter, tol, out):
    """:func:`lm` writing ``(z, f, converged, iterations, evaluations, factorised)`` into ``out``
    (length ``nv + 5``): one array back to Python instead of a tuple of six objects (a call from a
    cold cache pays for every object it boxes)."""
    z, f, converged, it, nev, nfact = lm(x0, yd, idx, T, scale, z0, lb, ub, boxed, max_iter, tol)
    nv = z.shape[0]
    for i in range(nv):
        out[i] = z[i]
    out[nv] = f
    out[nv + 1] = 1.0 if converged else 0.0
    out[nv + 2] = it
    out[nv + 3] = nev
    out[nv + 4] = nfact
