"""Flows of held inputs of a driftless system ``z' = sum_i u_i Z_i(z)``: exact, enclosed, numerical.

A *move* holds the inputs ``u = (u_1..u_m)`` constant for ``Te = 1``; ``Nc`` moves from a point
``z0`` give the endpoint map ``s : R^{m Nc} -> R^n`` (the general form of (10)).  Three kinds of
flow, strongest first, chosen by :func:`held_flow`:

- :class:`PolynomialFlow` (``kind = "exact"``): polynomial fields over ``QQ`` whose combined field
  is *triangular* (each component depends only on coordinates earlier in some order, found by a
  topological sort of the dependency graph): the flow of a constant input is polynomial in time,
  computed by successive exact quadrature in ``Q[u, t]``; ``s`` is a polynomial map over ``QQ``
  (chained, power form, Brockett's integrator, Hilbert-Cartan, nilpotent approximations);
  :class:`LieSeriesFlow` (also ``"exact"``) when polynomial fields are not triangular but the Lie
  series of their combined field ends (their flows are polynomial: a chained system in polynomial
  coordinates);
- :class:`ClosedFormFlow` (``kind = "validated"``): fields whose components, taken in a triangular
  order, integrate in closed form (polynomials in ``t``, ``c f(a + b t)`` for ``f`` in sin, cos,
  tan, exp), except *sinks* (components no other depends on), which are quadratures
  ``int_0^1 h(t) dt``.  Evaluated in ball arithmetic (python-flint ``acb``, quadratures by
  ``acb.integral``, rigorous), with the Jacobian from symbolic derivatives (under the integral
  sign) and the chain rule.  The unicycle and the car (7) are of this kind (the car's steering
  is linear in time, its heading a closed form, its position two quadratures, as in
  :mod:`liealg.car.moves`);
- :class:`NumericalFlow` (``kind = "numerical"``): anything else (trailers): ``solve_ivp``
  (DOP853, ``rtol = atol = 1e-12``) on the state and its variational equations.  A horizon
  profile searches on faster numerical flows (:func:`liealg.profile.casadi_flow.search_flow`: CasADi's
  fixed-step DOP853) and replays on ``solve_ivp``.

Every flow offers ``evaluate(U) -> (z, J)`` in double precision (``U`` of shape ``(Nc, m)``,
Jacobian columns move-major: column ``j m + i`` is input ``i`` of move ``j``), or ``None`` where
the flow leaves the domain of the fields.  Exact flows offer ``polys(nc)``; exact and enclosed
flows offer ``evaluate_ball(U)`` on python-flint balls (an enclosure for every control in the
balls).
"""

from __future__ import annotations

from collections.abc import Sequence
from fractions import Fraction

import numpy as np
import sympy as sp

from ..lie.fields import DriftlessSystem

__all__ = [
    "arb_of",
    "dummy_cse",
    "triangular_order",
    "is_polynomial_system",
    "PolynomialFlow",
    "LieSeriesFlow",
    "ClosedFormFlow",
    "NumericalFlow",
    "held_flow",
    "NotEnclosable",
    "ball_evaluator",
]


def _compose_moves(z, U, m, move):
    """Endpoint and Jacobian of a sequence of held moves, by the chain rule.

    ``move(z, u)`` returns the state after one move and its derivative ``[d/dz | d/du]``
    (``n x (n + m)``), or ``None`` where the flow is undefined (then ``None`` here too).
    """
    n = len(z)
    J = np.zeros((n, len(U) * m))
    for j, u in enumerate(U):
        got = move(z, u)
        if got is None:
            return None
        z, D = got
        J = D[:, :n] @ J
        J[:, j * m : (j + 1) * m] = D[:, n:]
    return z, J


class NotEnclosable(ValueError):
    """The held-input flow has no closed form / quadrature description known to this module."""


# ---------------------------------------------------------------------------------------------
# structure of the fields
# ---------------------------------------------------------------------------------------------


def _combined(system: DriftlessSystem) -> list:
    """Components of ``sum_i Z_i`` (the dependency pattern of a generic constant input)."""
    return [sum((Z[k] for Z in system.fields), sp.Integer(0)) for k in range(system.dimension)]


def triangular_order(system: DriftlessSystem) -> list | None:
    """An order of the coordinates in which each component of every field depends only on earlier ones.

    Returns the list of coordinate indices, or ``None`` when a component depends on its own
    coordinate or the dependencies have a cycle.

    Examples
    --------
    >>> from liealg.models import car
    >>> triangular_order(car())  # phi, theta, then xc, yc
    [3, 2, 0, 1]
    """
    coords = system.coords
    n = len(coords)
    deps = []
    for k in range(n):
        used = set()
        for Z in system.fields:
            used |= Z[k].free_symbols
        d = {coords.index(c) for c in used if c in coords}
        if k in d:
            return None
        deps.append(d)
    order: list = []
    done: set = set()
    while len(order) < n:
        ready = [k for k in range(n) if k not in done and deps[k] <= done]
        if not ready:
            return None
        # keep the original order among ready coordinates, but put sinks last
        ready.sort(key=lambda k: (any(k in deps[j] for j in range(n)) is False, k))
        k = ready[0]
        order.append(k)
        done.add(k)
    return order


def is_polynomial_system(system: DriftlessSystem) -> bool:
    """Whether every component of every field is a polynomial in the coordinates over ``QQ``."""
    for Z in system.fields:
        for e in Z:
            if not e.is_polynomial(*system.coords):
                return False
            try:
                sp.Poly(e, *system.coords, domain=sp.QQ)
            except Exception:
                return False
    return True


def _to_fraction(value) -> Fraction:
    value = sp.nsimplify(value) if isinstance(value, float) else sp.sympify(value)
    if not value.is_Rational:
        raise ValueError(f"{value} is not rational")
    return Fraction(int(value.p), int(value.q))


# ---------------------------------------------------------------------------------------------
# exact flows: polynomial triangular fields
# ---------------------------------------------------------------------------------------------


def _eval_terms(poly, values, one=1):
    """Evaluate a sympy ring element at ``values`` (numbers of any kind supporting + and *)."""
    total = _scale(one, Fraction(0))
    for monom, coeff in poly.terms():
        term = None
        for v, e in zip(values, monom):
            if e:
                f = v**e
                term = f if term is None else term * f
        c = Fraction(int(coeff.numerator), int(coeff.denominator))
        total = total + _scale(one if term is None else term, c)
    return total


def _scale(x, c: Fraction):
    if isinstance(x, (int, Fraction)):
        return x * c
    if isinstance(x, float) or isinstance(x, np.ndarray):
        return x * (c.numerator / c.denominator)
    from flint import arb

    return x * arb(c.numerator) / c.denominator


class PolynomialFlow:
    """Exact held-input flows of polynomial triangular fields (``kind = "exact"``).

    Examples
    --------
    Brockett's integrator, one move ``(a, b)`` from the origin:

    >>> import sympy as sp
    >>> from liealg.lie.fields import DriftlessSystem
    >>> x, y, z = sp.symbols("x y z")
    >>> brockett = DriftlessSystem((x, y, z), (sp.Matrix([1, 0, -y]), sp.Matrix([0, 1, x])))
    >>> flow = PolynomialFlow(brockett, (0, 0, 0))
    >>> R, s = flow.polys(1)
    >>> s
    [_u1_1, _u2_1, 0]
    """

    kind = "exact"

    def __init__(self, system: DriftlessSystem, point: Sequence):
        self.system = system
        self.n, self.m = system.dimension, system.inputs
        self.point = tuple(_to_fraction(c) for c in point)
        order = triangular_order(system)
        if order is None or not is_polynomial_system(system):
            raise NotEnclosable("not polynomial and triangular")
        self.order = order
        self._cache: dict = {}
        self._float: dict = {}

    def polys(self, nc: int):
        """``(R, s)``: the endpoint map of ``nc`` moves as elements of ``Q[u1_1..um_nc, t]``.

        Generator ``ui_j`` is input ``i`` of move ``j`` (generators move-major), the last one the
        time ``t``; every generator is a :class:`sympy.Dummy`, so no name a user gives a
        coordinate can clash with it.
        """
        if nc in self._cache:
            return self._cache[nc]
        from sympy import QQ
        from sympy.polys.rings import ring

        names = [f"u{i}_{j}" for j in range(1, nc + 1) for i in range(1, self.m + 1)] + ["t"]
        R, *gens = ring([sp.Dummy(name) for name in names], QQ)
        t = gens[-1]
        coords = self.system.coords
        Zpolys = [[sp.Poly(Z[k], *coords, domain=QQ) for k in range(self.n)] for Z in self.system.fields]
        state = [R(QQ(c.numerator, c.denominator)) for c in self.point]
        it = len(names) - 1
        for j in range(nc):
            u = gens[j * self.m : (j + 1) * self.m]
            z = list(state)
            for k in self.order:
                rhs = R.zero
                for i in range(self.m):
                    P = Zpolys[i][k]
                    if P.is_zero:
                        continue
                    val = R.zero
                    for monom, coeff in P.terms():
                        term = R(coeff)
                        for c, e in zip(z, monom):
                            if e:
                                term = term * c**e
                        val += term
                    rhs += u[i] * val
                z[k] = state[k] + _integrate_t(R, rhs, it)
            state = [p.subs(t, 1) for p in z]
        out = (R, [p for p in state])
        self._cache[nc] = out
        return out

    def jacobian_polys(self, nc: int) -> list:
        """``ds/du`` as a list of rows of ring elements."""
        R, s = self.polys(nc)
        gens = R.gens[:-1]
        return [[p.diff(g) for g in gens] for p in s]

    def _values(self, U) -> list:
        flat = [c for move in U for c in move]
        return flat + [0]

    def evaluate_exact(self, U: Sequence[Sequence]) -> tuple:
        """Exact endpoint and Jacobian at rational controls (Fractions)."""
        nc = len(U)
        R, s = self.polys(nc)
        vals = [Fraction(c) for move in U for c in move] + [Fraction(0)]
        z = [Fraction(_eval_terms(p, vals)) for p in s]
        J = [[Fraction(_eval_terms(q, vals)) for q in row] for row in self.jacobian_polys(nc)]
        return z, J

    def evaluate(self, U):
        nc = len(U)
        if nc not in self._float:
            R, s = self.polys(nc)
            syms = list(R.symbols)
            exprs = [p.as_expr(*syms) for p in s]
            jac = [[sp.diff(e, g) for g in syms[:-1]] for e in exprs]
            self._float[nc] = (sp.lambdify(syms[:-1], exprs, "numpy"), sp.lambdify(syms[:-1], jac, "numpy"))
        f, df = self._float[nc]
        flat = [float(c) for move in U for c in move]
        return np.array(f(*flat), dtype=float).reshape(self.n), np.array(df(*flat), dtype=float).reshape(
            self.n, nc * self.m
        )

    def evaluate_ball(self, U):
        """Endpoint and Jacobian on balls (python-flint ``arb``), an enclosure."""
        from flint import arb, arb_mat

        nc = len(U)
        R, s = self.polys(nc)
        vals = [c if isinstance(c, arb) else arb(c) for move in U for c in move] + [arb(0)]
        z = [_eval_terms(p, vals, arb(1)) for p in s]
        J = arb_mat([[_eval_terms(q, vals, arb(1)) for q in row] for row in self.jacobian_polys(nc)])
        return z, J


class LieSeriesFlow(PolynomialFlow):
    """Exact held-input flows of polynomial fields whose flows are polynomial, triangular or not (``kind = "exact"``).

    The flow for a time 1 of ``X = sum_i u_i Z_i`` is its Lie series ``Phi(z, u) = sum_k L_X^k(z) / k!``;
    when ``L_X^K z = 0`` exactly (in ``Q[z, u]``) for some ``K <= max_order`` the series is a polynomial
    and the flow exact.  A chained system in polynomial coordinates ``z = psi(x)`` has such flows,
    though its fields are in general not triangular in any order.  The endpoint map of ``Nc`` moves
    composes ``Phi`` ``Nc`` times in ``Q[u]``; everything else is :class:`PolynomialFlow`'s.

    Examples
    --------
    >>> import sympy as sp
    >>> from liealg.lie.fields import DriftlessSystem
    >>> a, b, c = sp.symbols("a b c")
    >>> nil = DriftlessSystem((a, b, c), (sp.Matrix([a + b, -a - b, 0]), sp.Matrix([0, 0, 1])))  # z' = A z, A^2 = 0
    >>> triangular_order(nil) is None
    True
    >>> [str(c) for c in LieSeriesFlow(nil, (1, 0, 0)).evaluate_exact([[1, 3]])[0]]  # z0 + A z0, c + 3
    ['2', '-1', '3']
    """

    def __init__(self, system: DriftlessSystem, point: Sequence, max_order: int | None = None, max_terms: int = 2000):
        from sympy import QQ
        from sympy.polys.rings import ring

        self.system = system
        self.n, self.m = system.dimension, system.inputs
        self.point = tuple(_to_fraction(c) for c in point)
        if not is_polynomial_system(system):
            raise NotEnclosable("not polynomial")
        n, m = self.n, self.m
        S, *gens = ring(",".join([f"z{k}" for k in range(n)] + [f"v{i}" for i in range(m)]), QQ)
        z, v = gens[:n], gens[n:]
        coords = system.coords

        def to_ring(expr):
            P = sp.Poly(expr, *coords, domain=QQ)
            return S.from_dict({mon + (0,) * m: c for mon, c in P.terms()}) if not P.is_zero else S.zero

        X = [sum((v[i] * to_ring(system.fields[i][k]) for i in range(m)), S.zero) for k in range(n)]
        max_order = 2 * n + 2 if max_order is None else max_order
        phi = []
        for k in range(n):
            term, total, fact = z[k], z[k], 1
            for j in range(1, max_order + 2):
                term = sum((term.diff(z[l]) * X[l] for l in range(n) if X[l]), S.zero)
                if not term:
                    break
                if j > max_order:
                    raise NotEnclosable(
                        f"the Lie series of the fields does not end by order {max_order}: no polynomial flow found"
                    )
                if len(term.terms()) > max_terms:
                    raise NotEnclosable(
                        f"the Lie series of the fields has over {max_terms} terms at order {j}: "
                        "no polynomial flow found"
                    )
                fact *= j
                total += term * QQ(1, fact)
            phi.append(total)
        self.order = None  # type: ignore[assignment]  # no triangular order: the series gives the flow
        self._phi = phi
        self._cache: dict = {}
        self._float: dict = {}

    def polys(self, nc: int):
        """``(R, s)`` as :meth:`PolynomialFlow.polys` (the last generator ``t`` is unused here)."""
        if nc in self._cache:
            return self._cache[nc]
        from sympy import QQ
        from sympy.polys.rings import ring

        names = [f"u{i}_{j}" for j in range(1, nc + 1) for i in range(1, self.m + 1)] + ["t"]
        R, *gens = ring(",".join(names), QQ)
        state = [R(QQ(c.numerator, c.denominator)) for c in self.point]
        for j in range(nc):
            values = state + gens[j * self.m : (j + 1) * self.m]
            powers: dict = {}
            new = []
            for p in self._phi:
                acc = R.zero
                for monom, coeff in p.terms():
                    term = R(coeff)
                    for k, e in enumerate(monom):
                        if e:
                            if (k, e) not in powers:
                                powers[(k, e)] = values[k] ** e
                            term = term * powers[(k, e)]
                    acc += term
                new.append(acc)
            state = new
        out = (R, state)
        self._cache[nc] = out
        return out


def _integrate_t(R, p, it: int):
    """``int_0^t p dt`` for a ring element ``p`` (``t`` is generator number ``it``)."""
    from sympy import QQ

    out = {}
    for monom, coeff in p.terms():
        e = monom[it]
        new = list(monom)
        new[it] = e + 1
        out[tuple(new)] = coeff * QQ(1, e + 1)
    return R.from_dict(out) if out else R.zero


# ---------------------------------------------------------------------------------------------
# ball evaluation of sympy expressions
# ---------------------------------------------------------------------------------------------


def ball_evaluator(expr: sp.Expr, symbols: Sequence[sp.Symbol]):
    """Compile a sympy expression into ``f(values, analytic) -> acb`` on python-flint balls.

    Supports numbers, ``pi``, ``E``, ``+``, ``*``, powers, sin, cos, tan, exp, log (with the
    ``analytic`` flag of ``acb.integral`` forwarded to branch cuts), sec, csc, cot.  Raises
    ``NotEnclosable`` on anything else.

    Examples
    --------
    >>> import sympy as sp
    >>> from flint import acb
    >>> x = sp.Symbol("x")
    >>> f = ball_evaluator(sp.sin(x) ** 2 + sp.cos(x) ** 2, [x])
    >>> f([acb("0.3")], False).contains(1)
    True
    """
    from flint import acb, arb

    index = {s: i for i, s in enumerate(symbols)}

    def build(e):
        if e.is_Symbol:
            if e not in index:
                raise NotEnclosable(f"unknown symbol {e}")
            i = index[e]
            return lambda v, a: v[i]
        if e.is_Integer:
            c = acb(int(e))
            return lambda v, a: c
        if e.is_Rational:
            c = acb(arb(int(e.p)) / int(e.q))
            return lambda v, a: c
        if e is sp.pi:
            return lambda v, a: acb(arb.pi())
        if e is sp.E:
            return lambda v, a: acb(arb(1).exp())
        if e.is_Float:
            c = acb(arb(str(e)))
            return lambda v, a: c
        if e.is_Add:
            parts = [build(x) for x in e.args]

            def add(v, a):
                total = parts[0](v, a)
                for p in parts[1:]:
                    total = total + p(v, a)
                return total

            return add
        if e.is_Mul:
            parts = [build(x) for x in e.args]

            def mul(v, a):
                total = parts[0](v, a)
                for p in parts[1:]:
                    total = total * p(v, a)
                return total

            return mul
        if e.is_Pow:
            base, ex = e.args
            b = build(base)
            if ex.is_Integer:
                k = int(ex)
                if k >= 0:
                    return lambda v, a: b(v, a) ** k
                return lambda v, a: 1 / (b(v, a) ** (-k))
            if ex == sp.Rational(1, 2):
                return lambda v, a: b(v, a).sqrt(analytic=a)
            if ex == sp.Rational(-1, 2):
                return lambda v, a: 1 / b(v, a).sqrt(analytic=a)
            x = build(ex)
            return lambda v, a: (b(v, a).log(analytic=a) * x(v, a)).exp()
        funcs = {
            sp.sin: lambda z, a: z.sin(),
            sp.cos: lambda z, a: z.cos(),
            sp.tan: lambda z, a: z.tan(),
            sp.exp: lambda z, a: z.exp(),
            sp.log: lambda z, a: z.log(analytic=a),
            sp.sec: lambda z, a: 1 / z.cos(),
            sp.csc: lambda z, a: 1 / z.sin(),
            sp.cot: lambda z, a: z.cot(),
        }
        if e.func in funcs and len(e.args) == 1:
            g = funcs[e.func]
            inner = build(e.args[0])
            return lambda v, a: g(inner(v, a), a)
        raise NotEnclosable(f"no ball evaluation of {e.func}")

    return build(sp.sympify(expr))


# ---------------------------------------------------------------------------------------------
# enclosed flows: closed forms and quadratures
# ---------------------------------------------------------------------------------------------

_ELEMENTARY = {
    # f: antiderivative of f(alpha + beta t) from 0 to t, times beta
    sp.sin: lambda A, B: sp.cos(A) - sp.cos(B),
    sp.cos: lambda A, B: sp.sin(B) - sp.sin(A),
    sp.tan: lambda A, B: -(sp.log(sp.cos(B)) - sp.log(sp.cos(A))),
    sp.exp: lambda A, B: sp.exp(B) - sp.exp(A),
}


def _antiderivative(expr: sp.Expr, t: sp.Symbol):
    """``int_0^t expr dt`` in closed form for sums of ``c t^k`` and ``c f(alpha + beta t)``, else ``None``."""
    total = sp.Integer(0)
    for term in sp.Add.make_args(sp.expand(expr, trig=False, log=False, power_exp=False, power_base=False)):
        coeff, rest = term.as_independent(t, as_Add=False)
        if rest == 1:
            total += coeff * t
            continue
        if rest.is_polynomial(t):
            total += coeff * sp.integrate(rest, (t, 0, t))
            continue
        if rest.func in _ELEMENTARY and len(rest.args) == 1:
            arg = sp.expand(rest.args[0])
            beta = sp.diff(arg, t)
            if beta.has(t) or beta == 0:
                return None
            alpha = arg.subs(t, 0)
            total += coeff * _ELEMENTARY[rest.func](alpha, alpha + beta * t) / beta
            continue
        return None
    return total


class ClosedFormFlow:
    """Held-input flows in closed form with quadratures for the sinks (``kind = "validated"``).

    Built symbolically once (one move, parameters ``z0`` and ``u``); evaluated in double precision
    (Gauss-Legendre, 4 panels of 40 nodes) for searches and in ball arithmetic (``acb.integral``)
    for certificates.  The closed forms divide by the rate ``beta`` of a linear argument
    (e.g. the steering rate of the car); controls with such a rate exactly 0 are not evaluated.

    Examples
    --------
    >>> from liealg.models import unicycle
    >>> flow = ClosedFormFlow(unicycle(), (0, 0, 0))
    >>> z, J = flow.evaluate([[1.0, 1e-3]])
    >>> [round(float(c), 6) for c in z]
    [1.0, 0.0005, 0.001]
    """

    kind = "validated"

    def __init__(self, system: DriftlessSystem, point: Sequence):
        order = triangular_order(system)
        if order is None:
            raise NotEnclosable("the fields are not triangular in any order of the coordinates")
        self.system = system
        self.n, self.m = system.dimension, system.inputs
        self.point = tuple(sp.sympify(c) for c in point)
        n, m = self.n, self.m
        coords = system.coords
        # parameters of one move: Dummies, so that no coordinate name can clash with them
        self.z0 = tuple(sp.Dummy(f"z0_{k}", real=True) for k in range(1, n + 1))
        self.u = tuple(sp.Dummy(f"u_{i}", real=True) for i in range(1, m + 1))
        t = self.t = sp.Dummy("t", real=True)
        F = [sum((self.u[i] * system.fields[i][k] for i in range(m)), sp.Integer(0)) for k in range(n)]
        deps = [{coords.index(c) for c in F[k].free_symbols if c in coords} for k in range(n)]
        sinks = [not any(k in deps[j] for j in range(n)) for k in range(n)]
        path: dict = {}
        self.closed: dict = {}
        self.quad: dict = {}
        for k in order:
            rhs = F[k].subs({coords[j]: path[j] for j in deps[k]}, simultaneous=True)
            if sinks[k]:
                self.quad[k] = rhs.subs(t, t)  # integrand in t
                continue
            anti = _antiderivative(rhs, t)
            if anti is None:
                raise NotEnclosable(f"component {coords[k]} has no closed form known here and others depend on it")
            path[k] = self.z0[k] + anti
            self.closed[k] = path[k].subs(t, 1)
        self.params = tuple(self.z0) + tuple(self.u)
        # derivatives
        self.closed_d = {k: [sp.diff(e, p) for p in self.params] for k, e in self.closed.items()}
        self.quad_d = {k: [sp.diff(h, p) for p in self.params] for k, h in self.quad.items()}
        # double precision
        args = list(self.params)
        self._f_closed = {
            k: sp.lambdify(args, [e] + d, "numpy")
            for k, (e, d) in ((k, (self.closed[k], self.closed_d[k])) for k in self.closed)
        }
        self._f_quad = {
            k: sp.lambdify(args + [t], [h] + d, "numpy")
            for k, (h, d) in ((k, (self.quad[k], self.quad_d[k])) for k in self.quad)
        }
        nodes, weights = np.polynomial.legendre.leggauss(40)
        panels = 4
        self._t = np.concatenate([(p + (nodes + 1) / 2) / panels for p in range(panels)])
        self._w = np.concatenate([weights / (2 * panels)] * panels)
        self._ball: dict | None = None

    # one move, double precision: state and Jacobian wrt (z0, u)
    def _move_float(self, z, u):
        n = self.n
        args = list(z) + list(u)
        new = np.array(z, dtype=float)
        D = np.zeros((n, n + self.m))
        for k in range(n):
            if k not in self.closed and k not in self.quad:
                D[k, k] = 1.0
        with np.errstate(all="ignore"):
            for k, f in self._f_closed.items():
                vals = f(*args)
                new[k] = float(vals[0])
                D[k, :] = [float(v) for v in vals[1:]]
            for k, f in self._f_quad.items():
                vals = f(*args, self._t)
                integ = [float(np.dot(self._w, np.broadcast_to(v, self._t.shape))) for v in vals]
                new[k] = z[k] + integ[0]
                D[k, :] = integ[1:]
                D[k, k] += 1.0
        if not (np.all(np.isfinite(new)) and np.all(np.isfinite(D))):
            return None
        return new, D

    def evaluate(self, U):
        z = np.array([float(c) for c in self.point])
        return _compose_moves(z, U, self.m, lambda z, u: self._move_float(z, [float(c) for c in u]))

    def _ball_functions(self):
        if self._ball is None:
            args = list(self.params)
            self._ball = {
                "closed": {
                    k: (
                        ball_evaluator(self.closed[k], args),
                        [None if d == 0 else ball_evaluator(d, args) for d in self.closed_d[k]],
                    )
                    for k in self.closed
                },
                "quad": {
                    k: (
                        ball_evaluator(self.quad[k], args + [self.t]),
                        [None if d == 0 else ball_evaluator(d, args + [self.t]) for d in self.quad_d[k]],
                    )
                    for k in self.quad
                },
            }
        return self._ball

    def _move_ball(self, z, u):
        from flint import acb, arb, arb_mat

        n, m = self.n, self.m
        fns = self._ball_functions()
        v = [acb(c) for c in list(z) + list(u)]
        new = list(z)
        D = [[arb(1) if (c == k and k not in self.closed) else arb(0) for c in range(n + m)] for k in range(n)]

        def real(x):
            if not x.imag.contains(0) or not x.is_finite():
                raise NotEnclosable("the enclosure is not finite (the flow may leave the domain)")
            return x.real

        for k, (f, ds) in fns["closed"].items():
            new[k] = real(f(v, False))
            D[k] = [arb(0) if d is None else real(d(v, False)) for d in ds]

        def integral(g):
            val = acb.integral(lambda tt, an: g(v + [tt], an), 0, 1)
            return real(val)

        for k, (h, ds) in fns["quad"].items():
            new[k] = z[k] + integral(h)
            row = [arb(0) if d is None else integral(d) for d in ds]
            row[k] = row[k] + 1
            D[k] = row
        return new, arb_mat(D)

    def evaluate_ball(self, U):
        """Endpoint and Jacobian enclosures for controls in balls ``U`` (python-flint ``arb``)."""
        from flint import arb, arb_mat

        n, m = self.n, self.m
        z = [arb_of(c) for c in self.point]
        nc = len(U)
        J = arb_mat(n, nc * m)
        for j, u in enumerate(U):
            z, D = self._move_ball(z, [c if isinstance(c, arb) else arb(c) for c in u])
            Dz = arb_mat([[D[r, c] for c in range(n)] for r in range(n)])
            J = Dz * J
            for r in range(n):
                for i in range(m):
                    J[r, j * m + i] = D[r, n + i]
        return z, J


def arb_of(value):
    """An ``arb`` enclosing an exact sympy number (rationals exactly, others by evaluation)."""
    from flint import arb

    value = sp.sympify(value)
    if value.is_Rational:
        return arb(int(value.p)) / int(value.q)
    f = ball_evaluator(value, [])
    return f([], False).real


# ---------------------------------------------------------------------------------------------
# numerical flows
# ---------------------------------------------------------------------------------------------


class NumericalFlow:
    """Held-input flows by ``solve_ivp`` (DOP853, ``rtol = atol = 1e-12``) with variational equations.

    Examples
    --------
    >>> from liealg.models import trailers
    >>> flow = NumericalFlow(trailers(1), (0, 0, 0, 0))
    >>> z, J = flow.evaluate([[1.0, 0.0]])
    >>> [round(float(c), 9) for c in z]
    [1.0, 0.0, 0.0, 0.0]
    """

    kind = "numerical"
    rtol = 1e-12
    atol = 1e-12

    def __init__(self, system: DriftlessSystem, point: Sequence, method: str = "DOP853"):
        self.system = system
        self.n, self.m = system.dimension, system.inputs
        self.point = tuple(float(sp.N(c)) for c in point)
        self.method = method
        coords = list(system.coords)
        n, m = self.n, self.m
        Zm = sp.Matrix.hstack(*system.fields)
        # inputs and sensitivities: Dummies, so that no coordinate name can clash with them
        u = [sp.Dummy(f"u_{i}", real=True) for i in range(1, m + 1)]
        S = sp.Matrix(n, n + m, [sp.Dummy(f"s_{k}", real=True) for k in range(n * (n + m))])
        A = sum((u[i] * system.fields[i].jacobian(coords) for i in range(m)), sp.zeros(n, n))
        dS = A * S + sp.Matrix.hstack(sp.zeros(n, n), Zm)
        flat = list(Zm * sp.Matrix(u)) + list(dS)
        # one compiled right-hand side for the state and its sensitivities (common subexpressions
        # named by Dummies too)
        self._f = sp.lambdify([list(coords) + list(S), list(u)], flat, "math", cse=dummy_cse)

    def _rhs(self, t, y, u):
        return self._f(y, u)

    def move(self, z, u, sensitivities: bool = True):
        from scipy.integrate import solve_ivp

        n, m = self.n, self.m
        y0 = np.concatenate([np.asarray(z, float), np.hstack([np.eye(n), np.zeros((n, m))]).ravel()])
        with np.errstate(all="ignore"):
            sol = solve_ivp(
                self._rhs,
                (0.0, 1.0),
                y0,
                method=self.method,
                rtol=self.rtol,
                atol=self.atol,
                args=(np.asarray(u, float),),
            )
        if not sol.success or not np.all(np.isfinite(sol.y[:, -1])):
            return None
        y = sol.y[:, -1]
        return y[:n], y[n:].reshape(n, n + m)

    def evaluate(self, U):
        return _compose_moves(np.array(self.point, float), U, self.m, self.move)


def dummy_cse(exprs):
    """``sympy.cse`` with :class:`sympy.Dummy` temporaries (never the name of a coordinate)."""
    return sp.cse(exprs, symbols=sp.numbered_symbols("c", cls=sp.Dummy), list=False)


def held_flow(system: DriftlessSystem, point: Sequence):
    """The strongest flow this module has for the system: exact, else enclosed, else numerical.

    Returns ``(flow, reason)`` with ``reason`` saying why a stronger kind was not available.
    """
    reasons = []
    try:
        return PolynomialFlow(system, point), "polynomial fields, triangular: exact flows"
    except NotEnclosable as exc:
        reasons.append(str(exc))
        if is_polynomial_system(system):
            try:
                return LieSeriesFlow(system, point), "; ".join(
                    reasons + ["polynomial fields whose Lie series ends (polynomial flows): exact flows"]
                )
            except NotEnclosable as exc2:
                reasons.append(str(exc2))
            except ValueError as exc2:
                reasons.append(f"exact flows need a rational point ({exc2})")
    except ValueError as exc:
        reasons.append(f"exact flows need a rational point ({exc})")
    try:
        return ClosedFormFlow(system, point), "; ".join(reasons + ["closed forms and quadratures: enclosed flows"])
    except NotEnclosable as exc:
        reasons.append(str(exc))
    return NumericalFlow(system, point), "; ".join(reasons + ["numerical flows (solve_ivp)"])
