"""Remark 3: held-control flows of the car (7), lateral motion and pure rotation with 3 moves."""

from __future__ import annotations

import math
import random

import mpmath as mp
import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

from liealg.car import (
    heading_integral_float,
    heading_integral_mp,
    is_retracing,
    move_mp,
    moves_float,
    moves_mp,
    rotation,
    solve_three_moves_float,
    solve_three_moves_mp,
    theta_max_abs,
)
from liealg.models import car


def _ivp(u1s, u2s):
    """The ODE of liealg.models.car(1), integrated move by move (independent of liealg.car.moves)."""
    system = car(1)
    z = sp.Matrix(system.coords)
    u1, u2 = sp.symbols("u1 u2")
    rhs = sp.lambdify((z, u1, u2), list(system.fields[0] * u1 + system.fields[1] * u2), "math")
    state = np.zeros(4)
    path = [state]
    for a, b in zip(u1s, u2s):
        sol = solve_ivp(lambda t, y, a=a, b=b: rhs(y, a, b), (0, 1), state, rtol=1e-12, atol=1e-13, dense_output=True)
        path.append(sol.sol(np.linspace(0, 1, 2001)).T)
        state = sol.y[:, -1]
    return state, np.vstack(path[1:])


CASES = [
    ([1.3, -2.0, 0.7], [0.4, -0.9, 0.5]),
    ([0.5, 2.0, -1.0], [1.0, -1.5, 0.3]),
    ([2.0, 0.0, -1.0], [0.0, 0.6, -0.6]),
]


@pytest.mark.parametrize("u1s,u2s", CASES)
def test_car_flow_matches_the_ode_of_model_7(u1s, u2s):
    ref, path = _ivp(u1s, u2s)
    fast, tmax = moves_float(u1s, u2s)
    with mp.workdps(25):
        high = [float(c) for c in moves_mp(u1s, u2s)]
    assert np.allclose(fast, ref, atol=1e-9) and np.allclose(high, ref, atol=1e-9)
    assert abs(tmax - np.max(np.abs(path[:, 2]))) < 1e-6
    assert abs(theta_max_abs(u1s, u2s) - tmax) < 1e-9


def test_heading_integral_small_steering_rate():
    for phi0 in (0.0, 0.3, -1.2):
        assert abs(heading_integral_float(phi0, 1e-9) - float(heading_integral_mp(phi0, mp.mpf("1e-9")))) < 1e-12


def test_move_refuses_steering_angle_pi_over_2():
    with pytest.raises(ValueError):
        move_mp([0, 0, 0, 0], 1, 2)
    assert moves_float([1], [2])[0] is None


def test_retracing_sequences_return_to_the_start():
    u2s = [0.5, -1.25, 0.75]
    u1s = [2 * b for b in u2s]  # all moves parallel in the (sigma, phi) plane, sum zero
    assert is_retracing(u1s, u2s)
    with mp.workdps(30):
        end = moves_mp(u1s, u2s)
        assert max(abs(c) for c in end) < mp.mpf(10) ** -25


def test_r3_lateral_narrow_search_only_finds_solutions_through_pi_over_2():
    """The previous, narrow search (|φ| < 1.5, |u1| < 12): its lateral motions pass |θ| = π/2.

    True of that search, not of the claim (see the validated counterexample below).
    """
    rng = random.Random(7)
    for _ in range(400):
        sol = solve_three_moves_float(
            (0, 0.5, 0, 0), (rng.uniform(-1.5, 1.5), rng.uniform(-3, 3)), (rng.uniform(-5, 5), rng.uniform(-5, 5))
        )
        if sol is not None and sol[2] < 1e-9 and max(map(abs, sol[0])) < 12:
            break
    else:
        pytest.fail("no lateral solution found")
    with mp.workdps(30):
        u1s, u2s, res = solve_three_moves_mp((0, mp.mpf("0.5"), 0, 0), sol[1][:2], sol[0][:2], dps=30)
    assert res < mp.mpf(10) ** -25
    assert theta_max_abs(u1s, u2s) > math.pi / 2
    ref, _ = _ivp([float(x) for x in u1s], [float(x) for x in u2s])
    assert np.allclose(ref, [0, 0.5, 0, 0], atol=1e-8)


def test_r3_rotation_solution_stays_inside_the_chart():
    rng = random.Random(3)
    for _ in range(400):
        sol = solve_three_moves_float(
            (0, 0, math.pi / 4, 0),
            (rng.uniform(-1.5, 1.5), rng.uniform(-3, 3)),
            (rng.uniform(-5, 5), rng.uniform(-5, 5)),
        )
        if sol is not None and sol[2] < 1e-9 and not is_retracing(sol[0], sol[1], 1e-6) and sol[3] < math.pi / 2:
            break
    else:
        pytest.fail("no rotation found")
    ref, _ = _ivp(sol[0], sol[1])
    assert np.allclose(ref, [0, 0, math.pi / 4, 0], atol=1e-8)


def test_r3_chained_kernel_identity_and_rotation_witness():
    """Chained form n = 4, Nc = 3: s_1 = s_2 = s_3 = 0 forces w = λ v; yet (0, 0, 1, 0) is reached."""
    from fractions import Fraction

    from liealg.chained.group import endpoint
    from liealg.chained.reachability import solve_exact, w_matrix
    from paper_checks import remark3

    assert remark3._chained_kernel_identity()
    vs = [Fraction(1), Fraction(-2), Fraction(1)]
    ws = solve_exact(w_matrix(vs, 4), [0, 1, 0])
    assert endpoint(vs, ws, n=4) == [0, 0, 1, 0]
    assert solve_exact(w_matrix(vs, 4), [0, 0, 1]) is None  # the lateral target is not


@pytest.mark.slow
def test_r3_lateral_many_solutions_all_pass_pi_over_2():
    """The narrow search (|φ| < 1.5, seeded): every 3-move lateral motion it finds has max|θ| >= π/2.

    Motions inside |θ| < π/2 need the steering close to ±π/2 (within about 0.06 rad on the branch mapped;
    see R3-lateral).
    """
    rng = random.Random(11)
    found = []
    for _ in range(1500):
        sol = solve_three_moves_float(
            (0, 0.5, 0, 0), (rng.uniform(-1.5, 1.5), rng.uniform(-3, 3)), (rng.uniform(-8, 8), rng.uniform(-8, 8))
        )
        if sol is not None and sol[2] < 1e-9 and max(map(abs, sol[0])) < 20:
            found.append(sol[3])
    assert len(found) >= 20
    assert min(found) > math.pi / 2


@pytest.mark.slow
def test_r3_family_inside_the_chart_retraces():
    """On {xc = θ = φ = 0 after 3 moves}, every point with max|θ| < π/2 retraces and has yc = 0."""
    from paper_checks import remark3
    from paper_checks.claim import Context

    old = remark3.FAMILY_POINTS
    remark3.FAMILY_POINTS = 400
    try:
        scan = remark3._family_scan(Context(n=4, seed=5))
    finally:
        remark3.FAMILY_POINTS = old
    assert scan["points_with_max_abs_theta_below_pi/2"] > 100
    assert scan["of_which_retracing"] == scan["points_with_max_abs_theta_below_pi/2"]
    assert scan["their_max_abs_yc"] < 1e-9
    assert scan["non_retracing_min_of_max_abs_theta"] > math.pi / 2


# ---------------------------------------------------------------------------------------------
# validated numerics (issue 10): the counterexample of R3-lateral, R3-rotation's witnesses, R3-why
# ---------------------------------------------------------------------------------------------

from fractions import Fraction

from liealg.car.validated import krawczyk_three_moves, moves_arb, theta_max_abs_arb
from paper_checks.claim import Context


def _replay_dop853(u1s, u2s, l=1.0):
    """solve_ivp (DOP853, rtol = atol = 1e-12) of (7) move by move; final state and max|θ| on the dense output."""
    state, tmax = np.zeros(4), 0.0
    for a, b in zip(u1s, u2s):

        def rhs(t, z, a=a, b=b):
            return [a * math.cos(z[2]), a * math.sin(z[2]), a * math.tan(z[3]) / l, b]

        sol = solve_ivp(rhs, (0, 1), state, method="DOP853", rtol=1e-12, atol=1e-12, dense_output=True)
        assert sol.success
        tmax = max(tmax, float(np.max(np.abs(sol.sol(np.linspace(0, 1, 20001))[2]))))
        state = sol.y[:, -1]
    return state, tmax


def cx_d(claim) -> str:
    """The lateral displacement of the claim's counterexample (decimal string)."""
    return claim.evidence["counterexample"]["endpoint"][1]


@pytest.fixture(scope="module")
def lateral_claim():
    from paper_checks import remark3

    return remark3.check_r3_lateral(Context(n=5, seed=0))


@pytest.fixture(scope="module")
def rotation_claim():
    from paper_checks import remark3

    return remark3.check_r3_rotation(Context(n=5, seed=0))


def test_r3_lateral_fails_on_a_validated_counterexample(lateral_claim):
    c = lateral_claim
    assert (c.status, c.strength) == ("fails", "validated")
    cx = c.evidence["counterexample"]
    assert set(cx) == {"u1", "u2", "l", "Te", "endpoint", "max_abs_theta"}
    assert all(isinstance(x, str) for x in cx["u1"] + cx["u2"] + cx["endpoint"] + [cx["max_abs_theta"]])
    assert Fraction(cx["max_abs_theta"]) < Fraction(math.pi / 2)
    assert sum(Fraction(b) for b in cx["u2"]) == 0  # φ ends at 0 exactly
    k = c.evidence["validation"]["krawczyk"]
    assert k["K_inside_box_interior"] and not k["K_disjoint_from_box"]
    # the certificate itself proves the fourth coordinate: the exact sum of the steering rates
    assert k["final_phi"] == {"sum_of_u2": "0", "target": "0", "equal_exactly": True} and k["reaches_target"]
    assert [p["status"] for p in c.evidence["parts"]] == ["holds", "fails"]


def test_krawczyk_refuses_a_sequence_whose_final_steering_angle_is_not_the_target():
    u2 = ("1/2", "-1/4", "-1/8")  # sums to 1/8, not 0
    target = moves_arb(["1", "-2", "1"], u2)[:3]
    r = krawczyk_three_moves(("1", "-2"), ("1e-6", "1e-6"), u2, tuple(target) + (0,))
    assert r.unique_root and not r.phi_exact and not r.reaches_target


def test_no_claim_reads_the_docs_tree():
    import inspect

    from paper_checks import remark3

    assert "_measurements" not in inspect.getsource(remark3).replace("bench_remark3_map.py (its recording", "")


def test_r3_lateral_counterexample_replayed_by_solve_ivp(lateral_claim):
    """Any ODE solver replays the decimal strings: endpoint (0, d, 0, 0), max|θ| < π/2 all along."""
    cx = lateral_claim.evidence["counterexample"]
    end, tmax = _replay_dop853([float(a) for a in cx["u1"]], [float(b) for b in cx["u2"]])
    # decimals carry 25 digits; the 1e-8 tolerance is the integrator's (the steering comes close to π/2)
    assert np.allclose(end, [float(e) for e in cx["endpoint"]], atol=1e-8)
    assert tmax < float(cx["max_abs_theta"]) + 1e-9 < math.pi / 2
    assert tmax > float(cx["max_abs_theta"]) - 1e-6  # the bound is attained, not loose


def test_r3_lateral_counterexample_mirrored_and_scaled_by_the_engine(lateral_claim):
    """Reflection (u2 -> -u2) gives d -> -d; wheelbase l with u1 -> l u1 gives d -> l d (ball arithmetic)."""
    cx = lateral_claim.evidence["counterexample"]
    d = float(cx["endpoint"][1])
    cases = [
        (cx["u1"], [str(-Fraction(b)) for b in cx["u2"]], 1, -d),
        ([str(3 * Fraction(a)) for a in cx["u1"]], cx["u2"], 3, 3 * d),
    ]
    for u1s, u2s, l, target in cases:
        end = moves_arb(u1s, u2s, l=l)
        assert max(abs(float(e.mid()) - t) for e, t in zip(end, [0, target, 0, 0])) < 1e-15
        assert float(theta_max_abs_arb(u1s, u2s, l=l).upper()) < math.pi / 2


def test_krawczyk_certifies_the_lateral_box_and_rejects_a_box_without_root(lateral_claim):
    v = lateral_claim.evidence["validation"]
    centre, u2s = v["u1"][:2], [Fraction(b) for b in v["u2"]]
    target = (0, Fraction(cx_d(lateral_claim)), 0)
    good = krawczyk_three_moves(centre, ("1e-6", "1e-6"), u2s, target)
    assert good.unique_root and not good.no_root
    shifted = (str(Fraction(centre[0]) + Fraction(1, 1000)), centre[1])
    bad = krawczyk_three_moves(shifted, ("1e-6", "1e-6"), u2s, target)
    assert not bad.unique_root and bad.no_root
    # a different target (d + 0.01) has no root in the certified box either
    other = krawczyk_three_moves(
        centre, ("1e-9", "1e-9"), u2s, (0, Fraction(cx_d(lateral_claim)) + Fraction(1, 100), 0)
    )
    assert not other.unique_root


def test_ball_enclosures_contain_the_ode_flow():
    """moves_arb / theta_max_abs_arb against solve_ivp on ordinary moves (the enclosures are thin and right)."""
    for u1s, u2s in CASES:
        ref, tmax = _replay_dop853(u1s, u2s)
        dec1, dec2 = [repr(a) for a in u1s], [repr(b) for b in u2s]
        end = moves_arb(dec1, dec2)
        assert all(float(e.rad()) < 1e-20 for e in end)
        assert np.allclose([float(e.mid()) for e in end], ref, atol=1e-10)
        bound = theta_max_abs_arb(dec1, dec2)
        assert abs(float(bound.mid()) - tmax) < 1e-7


def test_r3_rotation_validated_witnesses_replayed_by_solve_ivp(rotation_claim):
    c = rotation_claim
    assert (c.status, c.strength) == ("holds", "validated")
    for label, mult in (("π/4", 0.25), ("π/2", 0.5), ("π", 1.0)):
        w = c.evidence["natural"][label]["witness"]
        assert w["krawczyk"]["K_inside_box_interior"]
        end, _ = _replay_dop853([float(a) for a in w["u1"]], [float(b) for b in w["u2"]])
        assert np.allclose(end, [0, 0, mult * math.pi, 0], atol=1e-9)
    assert float(c.evidence["natural"]["π/4"]["witness"]["max_abs_theta_upper"]) < math.pi / 2


def test_r3_why_exact_facts_and_verdict():
    from liealg.car.symmetry import feedback_rates_along_held_move, speed_rate_along_held_chained_move
    from liealg.chained.reachability import groebner_certificate
    from paper_checks import remark3

    fb = feedback_rates_along_held_move()
    xc, yc, th, ph = fb["coords"]
    u1, u2 = fb["inputs"]
    assert fb["dv_dt_closed_form_holds"]
    assert sp.simplify(fb["dv_dt"] + u1**2 * sp.sin(th) * sp.tan(ph)) == 0
    assert sp.simplify(fb["dw_dt"].subs({th: 0, ph: sp.pi / 4, u1: 1, u2: 0})) == 3
    assert speed_rate_along_held_chained_move()["closed_form_holds"]
    assert groebner_certificate(4, 3) == [1]
    c = remark3.check_r3_why(Context(n=5, seed=0))
    # the conclusion holds for Proposition 1's reason (exact), the inference fails (validated): corrected
    assert (c.status, c.strength) == ("corrected", "validated")
    parts = {p["name"]: p for p in c.evidence["parts"]}
    assert (parts["conclusion"]["status"], parts["conclusion"]["strength"]) == ("holds", "exact")
    assert (parts["inference"]["status"], parts["inference"]["strength"]) == ("fails", "validated")
    assert "Nc = 3 < n = 4 (Proposition 1)" in c.correction
    assert parts["conclusion"]["numbers"]["node_polynomial_identity_s4_=_sum_ck_sk"]
    assert c.evidence["conclusion_chained_impossible"]["holds"]
    assert c.evidence["premise_false"]["chained_image_of_target"] == ["0", "0", "0", str(remark3.LATERAL_D)]


def test_car_symmetries_are_exact_and_a_wrong_map_is_refused():
    from liealg.car.symmetry import pushforward_identity, reflection_symmetry, wheelbase_scaling

    assert reflection_symmetry() and wheelbase_scaling()
    # reflecting yc alone is not a symmetry, nor scaling without u1 -> u1/l
    assert not pushforward_identity(1, lambda z: (z[0], -z[1], z[2], z[3]), lambda a, b: a, lambda a, b: b, 1)
    l = sp.Symbol("l", positive=True)
    assert not pushforward_identity(l, lambda z: (z[0] / l, z[1] / l, z[2], z[3]), lambda a, b: a, lambda a, b: b, 1)


# ---- R3-rotation's cover: recorded boxes are proposals, tested again -----------------------------
def test_r3_rotation_recorded_cover_is_complete_and_abuts_from_0_to_pi():
    """The recorded boxes (package data) of both families pass their Krawczyk tests again and abut exactly
    from 0 to the float above π, so the claim's cover does not depend on finding them afresh."""
    recorded = rotation.recorded_boxes()
    assert len(recorded) == len(rotation.FAMILIES)
    ends = []
    for family, lo, hi in zip(rotation.FAMILIES, rotation.SPLIT, rotation.SPLIT[1:]):
        boxes = recorded[(family.rates, lo, hi)]
        res = rotation.replay(family, lo, hi, boxes)
        assert res.complete and res.tests == len(boxes) and res.source == "recorded"
        ends.append((res.boxes[0][0], res.covered_to))
    assert ends[0][0] == 0.0 and ends[-1][1] > math.pi
    assert all(a[1] == b[0] for a, b in zip(ends, ends[1:]))


def test_r3_rotation_a_tampered_recorded_box_is_refused_and_the_family_covered_afresh():
    """A recorded box moved off its root fails its test: the replay stops there, and every_rotation covers
    that family by continuation instead (the verdict never rests on the file)."""
    recorded = dict(rotation.recorded_boxes())
    family, lo, hi = rotation.FAMILIES[0], rotation.SPLIT[0], rotation.SPLIT[1]
    boxes = list(recorded[(family.rates, lo, hi)])
    a, b, m1, m2, r1, r2 = boxes[5]
    boxes[5] = (a, b, m1 + 20 * r1, m2, r1, r2)
    stopped = rotation.replay(family, lo, hi, boxes)
    assert not stopped.complete and stopped.covered_to == a and stopped.tests == 6
    recorded[(family.rates, lo, hi)] = boxes
    covers = rotation.every_rotation(recorded=recorded)
    assert [c.source for c in covers] == ["computed", "recorded"]
    assert all(c.complete for c in covers)
