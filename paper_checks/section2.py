"""Section II: Definition 2 (degree of nonholonomy of the (2,n) chained system) and Example 1 (the car)."""

from __future__ import annotations

import sympy as sp

from liealg import models
from liealg.chained_form.feedback import singular_factors, transformation_residual
from liealg.lie.fields import jacobian
from liealg.lie.filtration import filtration_at, generic_filtration, growth_everywhere, lie_algebra_span

from .claim import Claim, Context, Part, check, estimate


@estimate("D2")
def _estimate_d2(ctx: Context) -> float:
    """Measured about 2-8 s at n = 12 on 2 loaded cores; brackets, jets and minors grow about like n^4."""
    return 0.5 + 8.0 * (ctx.n / 12) ** 4


@check("D2")
def check_d2(ctx: Context) -> Claim:
    """Definition 2: the (2,n) chained system has growth vector (2, 3, ..., n) and p = n - 1."""
    n = ctx.n
    ctx.require(_estimate_d2(ctx), f"D2 for n = {n}")
    system = models.chained(n)
    expected = tuple(range(2, n + 1))
    ctx.progress(f"generic filtration of the (2,{n}) chained system")
    generic = generic_filtration(system, seed=ctx.seed)
    # At every point: an R-basis of the whole Lie algebra and a constant nonzero minor per length.
    everywhere, certificate = growth_everywhere(system, seed=ctx.seed)
    # And an independent computation at a random exact point (Taylor jets).
    rng = ctx.rng("D2")
    point = {c: sp.Rational(rng.randint(-50, 50), rng.randint(1, 9)) for c in system.coords}
    at_point = filtration_at(system, point, seed=ctx.seed)
    holds = (
        generic.growth == expected
        and generic.degree == n - 1
        and everywhere == expected
        and at_point.growth == expected
    )
    basis, words, _ = lie_algebra_span(system, seed=ctx.seed)
    brackets = {w: [str(e) for e in v] for w, v in zip(words, basis)}
    return Claim(
        id="D2",
        ref="Definition 2, eq. (6)",
        statement="The degree of nonholonomy of system (6) is p = n - 1.",
        reading="growth vector (dim g_1, ..., dim g_p) = (2, 3, ..., n) at every point, hence p = n - 1",
        status="holds" if holds else "fails",
        strength="exact",
        scope="continuum",
        scope_words="'the degree of nonholonomy of system (6)' (a regular system, Definition 1): at every point of R^n",
        method="exact: rank over QQ(x) of the brackets (generic); at every point, an R-basis of the whole Lie algebra "
        "(closed) with a nonzero constant minor per length; Taylor jets at a random rational point",
        sizes={"n": n},
        evidence={
            "summary": f"generic growth {generic.growth}, p = {generic.degree}; at every point "
            + (
                f"growth {everywhere} (constant minors {[c['minor'] for c in certificate]})"
                if everywhere
                else f"undecided ({certificate})"
            ),
            "generic_growth": list(generic.growth),
            "degree": generic.degree,
            "every_point_growth": list(everywhere) if everywhere else None,
            "every_point_certificate": certificate,
            "lie_algebra_basis": brackets,
            "random_point": {str(k): str(v) for k, v in point.items()},
            "random_point_growth": list(at_point.growth),
            "seed": ctx.seed,
        },
    )


@check("E1")
def check_e1(ctx: Context) -> Claim:
    """Example 1: the coordinates and feedback (8) turn the car (7) into the chained system (9)."""
    l = sp.Symbol("l", positive=True)
    car = models.car(l)
    xc, yc, th, ph = car.coords
    phi = models.car_chained_coordinates(l)
    (v, w), (u1, u2) = models.car_chained_feedback(l)
    chained4 = models.chained(4)
    ctx.progress("differentiating the chained coordinates along (7)")
    residual = transformation_residual(car, phi, chained4.fields, (v, w), (u1, u2))
    exact = all(r == 0 for r in residual)
    # Where are the map, its Jacobian inverse and the feedback inverse undefined?
    J = jacobian(phi, car.coords)
    detJ = sp.simplify(J.det())
    G = sp.Matrix([[sp.diff(v, u1), sp.diff(v, u2)], [sp.diff(w, u1), sp.diff(w, u2)]])
    detG = sp.simplify(G.det())
    factors = singular_factors(list(phi) + [v, w, 1 / detJ, 1 / detG], (th, ph))
    zeros: dict = {}
    for f in factors:
        for var in sorted(f.free_symbols & {th, ph}, key=str):
            sols = sp.solveset(f, var, sp.Interval.Lopen(-sp.pi, sp.pi))
            zeros.setdefault(str(var), set()).update(str(s) for s in sols)
    theta_zeros = sorted(zeros.get("theta", set()))
    phi_zeros = sorted(zeros.get("phi", set()))
    configuration = sp.Interval.open(-sp.pi / 2, sp.pi / 2)  # Example 1: φ ∈ (-π/2, π/2)
    phi_inside = [z for z in phi_zeros if sp.sympify(z) in configuration]
    paper_set = sorted(["-pi/2", "pi/2"])
    singular_as_paper = theta_zeros == paper_set and not phi_inside
    parts = [
        Part(
            "writes (7) as (9)",
            "the change of coordinates and feedback (8) write the car (7) as the (2,4) chained system (9)",
            "holds" if exact else "fails",
            "exact",
            "continuum",
            numbers={"residual": [str(r) for r in residual]},
        ),
        Part(
            "singular at θ = ±π/2",
            "the feedback (8) is singular at θ = ±π/2 (and nowhere else in the configuration space, φ in (-π/2, π/2))",
            "holds" if singular_as_paper else "fails",
            "exact",
            "continuum",
            numbers={"theta_singular": theta_zeros, "phi_singular_inside": phi_inside},
        ),
    ]
    extra = (
        f"; also phi = {', '.join(phi_zeros)} (cos phi = 0), outside the configuration space phi in (-pi/2, pi/2)"
        if phi_zeros
        else ""
    )
    return Claim(
        id="E1",
        ref="Example 1, eqs. (7)-(9)",
        statement="The change of coordinates and feedback (8) write the car (7) as the (2,4) chained system (9), "
        "X1 = (1, 0, x2, x3), X2 = (0, 1, 0, 0); the feedback is singular at theta = ±pi/2.",
        reading="x = (xc, tan(phi)/(l cos^3 theta), tan(theta), yc), v = u1 cos(theta), "
        "w = u2/(l cos^3(theta) cos^2(phi)) + 3 tan^2(phi) sin(theta) u1/(l^2 cos^4(theta)); "
        "singular set = where x, the feedback or their inverses are undefined, theta, phi in (-pi, pi]",
        scope="continuum",
        scope_words="'the car-like vehicle can be written in chained form': every configuration and input",
        method="exact: dx/dt along (7) minus X1(x) v + X2 w, as rational functions of the half-angle tangents "
        "(cancel decides); denominators of x, (v, w), 1/det(dx/dz), 1/det(d(v,w)/du) factored and solved",
        sizes={"n": 4, "l": "symbolic > 0"},
        evidence={
            "summary": f"(8) maps (7) onto (9) {'exactly' if exact else 'NOT exactly'} (residual {residual}); "
            f"singular at theta = {', '.join(theta_zeros)}{extra}",
            "residual": [str(r) for r in residual],
            "det_dx_dz": str(detJ),
            "det_feedback": str(detG),
            "singular_factors": [str(f) for f in factors],
            "theta_singular": theta_zeros,
            "phi_singular": phi_zeros,
            "phi_singular_inside_configuration_space": phi_inside,
            "parts": [p.to_json() for p in parts],
        },
    )
