"""Whether one target is reached with ``Nc`` moves: exact rational moves, a Newton search, a Groebner basis.

For polynomial flows: exact rational moves when fixing the moves of some inputs makes the rest
of ``s = target`` affine, else a Gauss-Newton search whose result :mod:`liealg.krawczyk` certifies,
and a Groebner basis ``{1}`` of ``(s - target)`` (in a child process, with a time limit) for a
target that is not reached.  For enclosed or numerical flows: the search, then Krawczyk or the
residual.
"""
from __future__ import annotations

import random
import time
from fractions import Fraction
from itertools import combinations
from typing import Sequence

import numpy as np
import sympy as sp

from .flows import PolynomialFlow
from .krawczyk import krawczyk
from .polyring import row_echelon_fraction
from .profile_data import ProfileSettings, TargetResult, _dec, _exact_str, _random_controls
from .qq import nullspace, solve_exact

__all__ = []


def _gauss_newton(flow, target: np.ndarray, U0: np.ndarray, iters: int | None = None, tol: float = 1e-13,
                  clip: float | None = None, deadline: float | None = None):
    """Min-norm Gauss-Newton with backtracking on ``s(u) = target``; returns ``(u, residual)``.

    ``iters`` defaults to 40 (20 for numerical flows, whose evaluations integrate ODEs)."""
    cheap = flow.kind != "numerical"
    if iters is None:
        iters = 40 if cheap else 20
    lam_min = 1e-3 if cheap else 0.04
    nc, m = U0.shape
    x = U0.ravel().copy()
    got = flow.evaluate(x.reshape(nc, m))
    if got is None:
        return None, np.inf
    z, J = got
    res = np.max(np.abs(z - target))
    history = []
    for it in range(iters):
        if res < tol or (deadline is not None and time.perf_counter() > deadline):
            break
        history.append(res)
        if it >= (8 if cheap else 5) and res > 0.5 * history[-(6 if cheap else 4)]:
            break  # stagnating: not converging to a solution
        step = np.linalg.lstsq(J, target - z, rcond=None)[0]
        big = np.max(np.abs(step))
        if clip is not None and big > clip:  # a trust region: stay near the start (small moves)
            step = step * (clip / big)
        lam = 1.0
        improved = False
        while lam > lam_min:
            xn = x + lam * step
            g = flow.evaluate(xn.reshape(nc, m))
            if g is not None:
                rn = np.max(np.abs(g[0] - target))
                if np.isfinite(rn) and rn < res:
                    x, (z, J), res, improved = xn, g, rn, True
                    break
            lam /= 2
        if not improved:
            break
    return x.reshape(nc, m), res


def _search(flow, target, nc: int, rng: random.Random, settings: ProfileSettings, extra_starts=(), deficient=False):
    target = np.array([float(c) for c in target])
    best_u, best_res = None, np.inf
    tried = 0
    stop = time.perf_counter() + settings.search_seconds
    starts = list(extra_starts)
    count = settings.numerical_starts if flow.kind == "numerical" else settings.starts
    if deficient:
        count = min(count, 4)
    for k in range(count):
        scale = (0.5, 1.0, 2.0)[k % 3]
        starts.append(np.array(_random_controls(rng, nc, flow.m, scale)))
    passes = [(U0, 1.0) for U0 in starts] if flow.kind != "numerical" else []  # small steps first: small moves
    passes += [(U0, None) for U0 in starts]
    runs = "steps capped at 1, then free" if flow.kind != "numerical" else "free steps"
    for U0, clip in passes:
        tried += 1
        U, res = _gauss_newton(flow, target, np.asarray(U0, float), clip=clip, deadline=stop)
        if U is not None and res < best_res:
            best_u, best_res = U, res
        if time.perf_counter() > stop:
            return best_u, best_res, (f"{tried} Gauss-Newton runs from {len(starts)} seeded starts (uniform in [-s, s]^(m Nc), s = 0.5, 1, 2; {runs}),"
                                      f" stopped by the {settings.search_seconds:g} s search cap")
        if best_res < settings.tolerance:
            return best_u, best_res, f"{tried} Gauss-Newton runs from {len(starts)} seeded starts (uniform in [-s, s]^(m Nc), s = 0.5, 1, 2; {runs})"
    # Newton homotopy: from s(U0) (reached by U0) to the target, in steps
    homotopies = 0
    limit = 0 if deficient else 3 if flow.kind == "numerical" else settings.homotopies
    for U0 in starts[len(extra_starts):][:limit]:
        got = flow.evaluate(U0)
        if got is None:
            continue
        homotopies += 1
        U, res = _continuation(flow, U0, got[0], target, steps=8 if flow.kind == "numerical" else 12, deadline=stop)
        if U is not None:
            U, res = _gauss_newton(flow, target, U, deadline=stop)
            if res < best_res:
                best_u, best_res = U, res
        if best_res < settings.tolerance or time.perf_counter() > stop:
            break
    return best_u, best_res, (f"{tried} Gauss-Newton runs from {len(starts)} seeded starts (uniform in [-s, s]^(m Nc), s = 0.5, 1, 2; {runs}) and target homotopies "
                              f"s(U0) -> target from {homotopies} of them")


def _continuation(flow, U: np.ndarray, source: Sequence, target: Sequence, steps: int = 10,
                  deadline: float | None = None):
    """Follow solutions of ``s(u) = (1 - l) source + l target`` from a solution ``U`` for ``source``."""
    a = np.array([float(c) for c in source])
    b = np.array([float(c) for c in target])
    X = np.asarray(U, float)
    for k in range(1, steps + 1):
        lam = k / steps
        X, res = _gauss_newton(flow, (1 - lam) * a + lam * b, X, iters=12, tol=1e-9, deadline=deadline)
        if X is None or res > 1e-6:
            return None, np.inf
    return X, res


def _tdeg(p) -> int:
    return max((sum(mon) for mon in p.monoms()), default=0) if p else 0


def _exact_affine_witness(flow: PolynomialFlow, target: Sequence, nc: int, rng: random.Random, tries: int = 3):
    """Exact rational moves: fix the moves of some inputs so that the rest of ``s = target`` is affine.

    For each proper subset ``I`` of the inputs: the equations involving only the moves of ``I``
    must be linear in them (solved with random rational free values); the others, after
    substitution, must be affine in the remaining moves (solved exactly).  Verified by exact
    evaluation.  Returns ``(U, inputs_fixed)`` or ``None``.
    """
    m = flow.m
    R, s = flow.polys(nc)
    gens = R.gens[:-1]
    tgt = [Fraction(int(sp.Rational(c).p), int(sp.Rational(c).q)) for c in target]
    eqs = [p - R(sp.QQ(t.numerator, t.denominator)) for p, t in zip(s, tgt)]
    index = {g: k for k, g in enumerate(gens)}

    def used(p):
        return {k for k in range(len(gens)) if p.degree(gens[k]) > 0}

    subsets = [()] + [c for r in range(1, m) for c in combinations(range(m), r)]
    for inputs in subsets:
        F = [j * m + i for j in range(nc) for i in inputs]
        Fset = set(F)
        only_f = [p for p in eqs if used(p) <= Fset]
        if any(_tdeg(p) > 1 for p in only_f if p):
            continue
        rest = [p for p in eqs if not used(p) <= Fset]
        for _ in range(tries if F else 1):
            values = {}
            if F:
                # linear system in F: random values for non-pivot columns
                rows = [[Fraction(0)] * (len(F) + 1) for _ in only_f]
                for r, p in enumerate(only_f):
                    for monom, coeff in p.terms():
                        c = Fraction(int(coeff.numerator), int(coeff.denominator))
                        ks = [k for k, e in enumerate(monom) if e]
                        if not ks:
                            rows[r][-1] -= c
                        else:
                            rows[r][F.index(ks[0])] += c
                red, piv = row_echelon_fraction(rows) if rows else ([], [])
                if len(F) in piv:
                    break  # inconsistent
                vals = [None] * len(F)
                for col in range(len(F)):
                    if col not in piv:
                        vals[col] = Fraction(rng.randint(-9, 9) or 1, rng.randint(1, 4))
                for r in reversed(range(len(piv))):
                    col = piv[r]
                    vals[col] = red[r][-1] - sum(red[r][c] * vals[c] for c in range(len(F)) if c != col and red[r][c])
                values = {F[k]: vals[k] for k in range(len(F))}
            point = [None] * len(gens)
            for k, v in values.items():
                point[k] = v
            free = [k for k in range(len(gens)) if k not in Fset]
            A, b, ok, special = [], [], True, []
            for p in rest:
                q = p
                for k, v in values.items():
                    q = q.subs(gens[k], sp.QQ(v.numerator, v.denominator))
                if _tdeg(q) > 1:
                    special.append(p)
                    if len(special) > 1 or not values:
                        ok = False
                        break
                    continue
                row = [Fraction(0)] * len(free)
                const = Fraction(0)
                for monom, coeff in q.terms():
                    c = Fraction(int(coeff.numerator), int(coeff.denominator))
                    ks = [k for k, e in enumerate(monom) if e]
                    if not ks:
                        const += c
                    else:
                        row[free.index(ks[0])] += c
                A.append(row)
                b.append(-const)
            if not ok:
                break
            sol = solve_exact(A, b) if A else [Fraction(0)] * len(free)
            if sol is None:
                continue
            if special:
                # one equation is not affine: move along the solutions of the affine ones, then dilate the
                # fixed moves so that it holds (exact when it is homogeneous of degree 1 in them; checked below)
                null = nullspace(A, len(free)) if A else [[Fraction(int(i == j)) for j in range(len(free))]
                                                                  for i in range(len(free))]
                if not null:
                    continue
                coef = [Fraction(rng.randint(-5, 5) or 1, rng.randint(1, 3)) for _ in null]
                sol = [x + sum(c * v[i] for c, v in zip(coef, null)) for i, x in enumerate(sol)]
                k_eq = eqs.index(special[0])
                full = dict(values)
                full.update(zip(free, sol))
                args = [sp.QQ(full[k].numerator, full[k].denominator) for k in range(len(gens))] + [sp.QQ(0)]
                val = s[k_eq](*args)
                if val == 0 or tgt[k_eq] == 0:
                    continue
                kappa = tgt[k_eq] / Fraction(int(val.numerator), int(val.denominator))
                for k in values:
                    point[k] = values[k] * kappa
            for k, v in zip(free, sol):
                point[k] = v
            U = [[point[j * m + i] for i in range(m)] for j in range(nc)]
            z, _ = flow.evaluate_exact(U)
            if z == tgt:
                return U, inputs
            for k, v in values.items():
                point[k] = v
    return None


_JOB: tuple | None = None


def _groebner_job(queue) -> None:
    from sympy.polys.groebnertools import groebner

    R, s, tgt = _JOB
    gens = [g for g in (p - R(t) for p, t in zip(s, tgt)) if g]
    basis = groebner(gens, R, method="buchberger")
    queue.put([str(g.as_expr()) for g in basis])


def _groebner_with_timeout(flow: PolynomialFlow, nc: int, target: Sequence, seconds: float):
    """Reduced Groebner basis (grevlex) of ``(s - target)`` over ``QQ`` in the control ring.

    Computed in a forked child process stopped after ``seconds``; ``None`` when it did not finish.
    """
    import multiprocessing as mp
    import queue as queue_mod

    from sympy import QQ
    from sympy.polys.orderings import grevlex
    from sympy.polys.rings import ring

    global _JOB
    R0, s0 = flow.polys(nc)
    R, *_ = ring(R0.symbols[:-1], QQ, grevlex)   # the flow's Dummy generators, without t
    s = [R.from_dict({mon[:-1]: c for mon, c in p.terms()}) if p else R.zero for p in s0]
    tgt = [QQ(int(sp.Rational(c).p), int(sp.Rational(c).q)) for c in target]
    _JOB = (R, s, tgt)
    ctx = mp.get_context("fork")
    q = ctx.Queue()
    proc = ctx.Process(target=_groebner_job, args=(q,), daemon=True)
    proc.start()
    try:
        return q.get(timeout=seconds)
    except queue_mod.Empty:
        return None
    finally:
        if proc.is_alive():
            proc.terminate()
        proc.join(1)
        _JOB = None


def _target_exact(flow, target, nc, rng, settings, rank) -> TargetResult:
    strs = [str(c) for c in target]
    rational = all(sp.sympify(c).is_Rational for c in target)
    if rational:
        hit = _exact_affine_witness(flow, target, nc, rng)
        if hit is not None:
            U, inputs = hit
            how = ("fixed the moves of input(s) " + ", ".join(str(i + 1) for i in inputs) + " (random rationals on the linear "
                   "equations they alone enter), solved the remaining affine equations exactly (and, when one equation "
                   "is not affine, dilated the fixed moves to satisfy it)") if inputs else \
                "s - target is affine in the controls: solved exactly"
            return TargetResult(strs, True,
                                certificate={"kind": "exact-witness", "strength": "exact", "method": how,
                                             "replayed": "s(u) == target exactly (rational arithmetic)"},
                                witness={"u": [[_exact_str(c) for c in u] for u in U], "strength": "exact"})
    # rank < n: Sard, not a certificate for one target; try the numerical search + Krawczyk
    U, res, tried = _search(flow, target, nc, rng, settings, deficient=rank["rank"] < flow.n)
    if U is not None and res < 1e-8:
        cert = krawczyk(flow, target, U)
        if cert is not None:
            return TargetResult(strs, True, certificate=cert["certificate"], witness=cert["witness"])
    gb = None
    if rational:
        gb = _groebner_with_timeout(flow, nc, target, settings.groebner_seconds)
        if gb == ["1"]:
            return TargetResult(strs, False, certificate={
                "kind": "groebner", "strength": "exact", "groebner_basis": gb, "method": "sympy buchberger, grevlex"})
    if U is not None and res < settings.tolerance:
        return TargetResult(strs, True, certificate={"kind": "residual", "strength": "numerical", "residual": f"{res:.3g}"},
                            witness={"u": [[_dec(c) for c in u] for u in U], "strength": "numerical", "residual": f"{res:.3g}"})
    gb_text = ("the Groebner basis is not {1} (complex solutions exist)" if gb else
               f"no Groebner basis within {settings.groebner_seconds:g} s" if rational else "the target is not rational")
    return TargetResult(strs, None, coverage=(f"no exact affine witness; {tried}, best residual {res:.3g}; {gb_text}"))


def _target_search(flow, target, nc, rng, settings, rank) -> TargetResult:
    strs = [str(c) for c in target]
    U, res, tried = _search(flow, target, nc, rng, settings, deficient=rank["rank"] < flow.n)
    if U is not None and res < 1e-8 and flow.kind == "validated":
        cert = krawczyk(flow, target, U)
        if cert is not None:
            return TargetResult(strs, True, certificate=cert["certificate"], witness=cert["witness"])
    if U is not None and res < settings.tolerance:
        where = "Krawczyk test failed; " if flow.kind == "validated" else ""
        return TargetResult(strs, True,
                            certificate={"kind": "residual", "strength": "numerical", "residual": f"{res:.3g}",
                                         "method": where + "Gauss-Newton on the flow, residual max |s(u) - target|"},
                            witness={"u": [[_dec(c) for c in u] for u in U], "strength": "numerical",
                                     "residual": f"{res:.3g}"})
    return TargetResult(strs, None, coverage=f"{tried}, best residual {res:.3g}; no certificate of unreachability for these flows")


