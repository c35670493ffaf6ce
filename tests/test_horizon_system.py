"""``verify horizon --vars/--field``: the horizon profile of any driftless system (issue 11, points 1 and 6).

Witnesses are replayed by an integrator independent of the flow that found them (``solve_ivp``
for the enclosed and numerical flows, hand-derived exact formulas for the polynomial ones), and
the profile of the chained system given as fields is compared with ``verify horizon --n``.
"""

from __future__ import annotations

import json
import random
from fractions import Fraction

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

from liealg.chained.reachability import horizon_table
from liealg.flows import ClosedFormFlow, LieSeriesFlow, NumericalFlow, PolynomialFlow, held_flow, triangular_order
from liealg.lie.fields import DriftlessSystem
from liealg.models import car, chained, trailers, unicycle
from liealg.profile.horizon import ProfileSettings, as_chained, horizon_profile, profile_row, top_layer_directions
from verify.cli import main


def _origin(system):
    return {c: sp.Integer(0) for c in system.coords}


def brockett() -> DriftlessSystem:
    x, y, z = sp.symbols("x y z", real=True)
    return DriftlessSystem((x, y, z), (sp.Matrix([1, 0, -y]), sp.Matrix([0, 1, x])), name="Brockett")


def hilbert_cartan() -> DriftlessSystem:
    x, y, p, q, z = sp.symbols("x y p q z", real=True)
    return DriftlessSystem((x, y, p, q, z), (sp.Matrix([1, p, q, 0, q**2]), sp.Matrix([0, 0, 0, 1, 0])), name="HC")


def three_inputs() -> DriftlessSystem:
    x = sp.symbols("x1:6", real=True)
    return DriftlessSystem(
        x, (sp.Matrix([1, 0, 0, 0, 0]), sp.Matrix([0, 1, 0, x[0], 0]), sp.Matrix([0, 0, 1, 0, x[0]])), name="3 inputs"
    )


def replay_ivp(system, point, U, method="Radau"):
    """Integrate the held moves with scipy (an implicit method: not the flow that found them)."""
    f = sp.lambdify(
        [list(system.coords)],
        list(
            sum((sp.Matrix(Z) * sp.Symbol(f"w{i}") for i, Z in enumerate(system.fields)), sp.zeros(system.dimension, 1))
        ),
        "numpy",
    )
    ws = [sp.Symbol(f"w{i}") for i in range(system.inputs)]
    expr = sum((sp.Matrix(Z) * ws[i] for i, Z in enumerate(system.fields)), sp.zeros(system.dimension, 1))
    f = sp.lambdify([list(system.coords), ws], list(expr), "numpy")
    z = np.array([float(c) for c in point], float)
    for u in U:
        uu = [float(c) for c in u]
        sol = solve_ivp(lambda t, y, uu=uu: np.array(f(y, uu), float), (0, 1), z, method=method, rtol=1e-12, atol=1e-13)
        assert sol.success
        z = sol.y[:, -1]
    return z


# ---------------------------------------------------------------------------------------------
# the chained system given as fields is the chained system of verify horizon --n
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("n", [3, 4, 5])
def test_chained_fields_profile_equals_horizon_n(n):
    system = chained(n)
    assert as_chained(system) == n
    prof = horizon_profile(system, _origin(system), nc_max=n + 1)
    ref = horizon_table(n, n + 1, random.Random(f"0:horizon:{n}"))
    # the top-layer bracket ad_Z1^(n-2) Z2 = (-1)^n e_n is constant: its flow for s = 1 reaches (-1)^n e_n
    assert prof.targets == [["0"] * (n - 1) + [str((-1) ** n)]]
    assert prof.target_sources[0]["flow"] == "exact" and prof.target_sources[0]["level"] == n - 1
    assert [r.jacobian_rank for r in prof.rows] == [r.jacobian_rank for r in ref]
    assert [r.targets[0].reached for r in prof.rows] == [r.hardest_reachable for r in ref]
    assert [r.onto for r in prof.rows] == [r.surjective for r in ref]
    assert prof.minimal_nc["all_targets"] == n  # Proposition 1: Nc = p + 1 = n


def test_chained_cli_matches_horizon_n(tmp_path):
    mine, theirs = tmp_path / "fields.json", tmp_path / "n.json"
    assert main(["horizon", "--n", "4", "-q", "--json", str(theirs)]) == 0
    args = ["horizon", "--vars", "a,b,c,d", "--field", "1,0,b,c", "--field", "0,1,0,0", "-q", "--json", str(mine)]
    assert main(args) == 0
    a, b = json.loads(mine.read_text()), json.loads(theirs.read_text())
    assert [r["jacobian_rank"] for r in a["rows"]] == [r["jacobian_rank"] for r in b["rows"]]
    assert [r["targets"][0]["reached"] for r in a["rows"]] == [r["hardest_reachable"] for r in b["rows"]]
    assert [r["onto"] for r in a["rows"]] == [r["surjective"] for r in b["rows"]]
    assert len(a["rows"]) == len(b["rows"]) == 5  # the default rows are those of --n: Nc = 1..n+1
    assert a["minimal_nc"]["all_targets"] == 4 and a["growth"] == [2, 3, 4]


# ---------------------------------------------------------------------------------------------
# exact flows
# ---------------------------------------------------------------------------------------------


def _brockett_exact(U):
    """Brockett's integrator by hand: within a move z' = x0 b - y0 a is constant."""
    x = y = z = Fraction(0)
    for a, b in U:
        a, b = Fraction(a), Fraction(b)
        z += x * b - y * a
        x, y = x + a, y + b
    return [x, y, z]


def test_brockett_exact_flows_and_smallest_horizon():
    system = brockett()
    flow, _ = held_flow(system, (0, 0, 0))
    assert isinstance(flow, PolynomialFlow)
    R, s = flow.polys(2)
    a1, b1, a2, b2, _t = R.gens  # generators move-major: u1_1, u2_1, u1_2, u2_2, t
    assert s == [a1 + a2, b1 + b2, a1 * b2 - b1 * a2]
    prof = horizon_profile(system, _origin(system))
    assert prof.targets == [["0", "0", "2"]]  # exp([Z1, Z2])(0): [Z1, Z2] = 2 d/dz
    assert prof.growth == (2, 3) and prof.degree == 2
    ranks = [(r.jacobian_rank, r.rank_kind, r.rank["certified"]) for r in prof.rows]
    assert ranks == [(2, "exact", True), (3, "exact", True), (3, "exact", True)]
    for r in prof.rows[:2]:  # Nc = 1, 2: no control sequence reaches (0, 0, 1), over C
        t = r.targets[0]
        assert t.reached is False and t.certificate["kind"] == "groebner" and t.certificate["groebner_basis"] == ["1"]
    hit = prof.rows[2].targets[0]
    assert hit.reached and hit.witness["strength"] == "exact"
    assert _brockett_exact([[Fraction(c) for c in u] for u in hit.witness["u"]]) == [0, 0, 2]
    assert prof.minimal_nc == {"full_rank": 2, "all_targets": 3, "full_rank_numerical": 2, "all_targets_numerical": 3}


def test_three_input_system_exact():
    system = three_inputs()
    prof = horizon_profile(system, _origin(system))
    assert prof.flow_kind == "exact" and prof.growth == (3, 5)
    assert prof.targets == [["0", "0", "0", "1", "0"], ["0", "0", "0", "0", "1"]]
    assert [r.jacobian_rank for r in prof.rows] == [3, 5, 5]
    assert [[t.reached for t in r.targets] for r in prof.rows] == [[False, False], [False, False], [True, True]]
    for t in prof.rows[2].targets:  # replay by hand: x4 += x1 b + a b / 2, x5 += x1 c + a c / 2
        x = [Fraction(0)] * 5
        for a, b, c in ([Fraction(v) for v in u] for u in t.witness["u"]):
            x = [x[0] + a, x[1] + b, x[2] + c, x[3] + x[0] * b + a * b / 2, x[4] + x[0] * c + a * c / 2]
        assert x == [Fraction(v) for v in t.target]


def test_hilbert_cartan_exact_flows():
    system = hilbert_cartan()
    flow, _ = held_flow(system, (0, 0, 0, 0, 0))
    assert isinstance(flow, PolynomialFlow)
    z, _ = flow.evaluate_exact([[Fraction(2), Fraction(3)]])  # x = a, q = b, p = ab/2, y = a^2 b/6, z = a b^2/3
    assert z == [2, Fraction(2 * 2 * 3, 6), Fraction(2 * 3, 2), 3, Fraction(2 * 9, 3)]


@pytest.mark.slow
def test_hilbert_cartan_profile_and_replay():
    system = hilbert_cartan()
    prof = horizon_profile(system, _origin(system))
    # exp(Y)(0) for [Z1,[Z1,Z2]] = d/dy and [Z2,[Z1,Z2]] = -2 d/dz (constant along their flows)
    assert prof.growth == (2, 3, 5) and prof.targets == [["0", "1", "0", "0", "0"], ["0", "0", "0", "0", "-2"]]
    assert [r.jacobian_rank for r in prof.rows] == [2, 4, 5, 5]
    for r in prof.rows[:3]:
        assert all(t.reached is False and t.certificate["groebner_basis"] == ["1"] for t in r.targets)
    for t in prof.rows[3].targets:
        assert t.reached and t.witness["strength"] in ("exact", "validated")
        end = replay_ivp(system, [0] * 5, t.witness["u"])
        assert np.max(np.abs(end - [float(sp.Rational(c)) for c in t.target])) < 1e-9


# ---------------------------------------------------------------------------------------------
# enclosed flows: the unicycle and the car
# ---------------------------------------------------------------------------------------------


def test_car_flow_is_closed_form_with_quadratures():
    flow = ClosedFormFlow(car(), (0, 0, 0, 0))
    assert triangular_order(car()) == [3, 2, 0, 1]
    assert set(flow.closed) == {2, 3} and set(flow.quad) == {0, 1}
    U = [[1.0, 0.3], [-0.5, 0.2], [0.7, -0.4]]
    z, J = flow.evaluate(U)
    zn, Jn = NumericalFlow(car(), (0, 0, 0, 0)).evaluate(U)
    assert np.allclose(z, zn, atol=1e-11) and np.allclose(J, Jn, atol=1e-10)
    from flint import arb

    zb, Jb = flow.evaluate_ball([[arb(repr(c)) for c in u] for u in U])
    assert all(abs(float(zb[k].mid()) - zn[k]) < 1e-11 for k in range(4))
    assert all(float(zb[k].rad()) < 1e-10 for k in range(4))


def test_unicycle_profile():
    system = unicycle()
    prof = horizon_profile(system, _origin(system))
    assert prof.flow_kind == "validated" and prof.targets == [
        ["0", "-1", "0"]
    ]  # exp([Z1, Z2])(0), [Z1, Z2] = -d/dy at 0
    r1, r2 = prof.rows
    assert (r1.jacobian_rank, r1.rank_kind, r1.rank["certified"]) == (2, "validated", True)
    assert r1.targets[0].reached is None and "best residual" in r1.targets[0].coverage
    assert (r2.jacobian_rank, r2.rank_kind) == (3, "validated")
    t = r2.targets[0]
    assert t.reached and t.certificate["kind"] == "krawczyk" and t.witness["strength"] == "validated"
    end = replay_ivp(system, [0, 0, 0], t.witness["u"])
    assert np.max(np.abs(end - [0, -1, 0])) < 1e-8
    assert prof.minimal_nc["all_targets"] == 2


def test_car_lateral_target_reached_at_nc3_and_replayed():
    """Remark 3: the lateral move 0,0.5,0,0 is feasible with Nc = 3 in natural coordinates."""
    system = car()
    flow, _ = held_flow(system, (0, 0, 0, 0))
    target = [0, sp.Rational(1, 2), 0, 0]
    # with the default target exp([Z1,[Z1,Z2]])(0) = (0, 1, 0, 0) before it, as the profile runs them
    row = profile_row(flow, 3, [[0, 1, 0, 0], target], ProfileSettings())
    assert (row.jacobian_rank, row.rank_kind, row.rank["certified"]) == (4, "validated", True)
    assert row.targets[0].reached is True and row.targets[0].certificate["kind"] == "krawczyk"
    t = row.targets[1]
    assert t.reached is True and t.certificate["kind"] == "krawczyk" and t.certificate["strength"] == "validated"
    U = t.witness["u"]
    assert len(U) == 3 and all(len(u) == 2 for u in U) and all(isinstance(c, str) for u in U for c in u)
    phis = np.cumsum([float(u[1]) for u in U])
    assert np.max(np.abs(phis)) < np.pi / 2  # the model (7) is defined along the path
    end = replay_ivp(system, [0, 0, 0, 0], U)  # an integrator independent of the closed forms
    radius = t.witness["radius"]
    assert np.max(np.abs(end - [0, 0.5, 0, 0])) < 1e-8 + 100 * radius


def test_car_top_layer_is_lateral():
    dirs, filt = top_layer_directions(car(), _origin(car()))
    assert dirs == [[0, 1, 0, 0]] and filt.growth == (2, 3, 4)


# ---------------------------------------------------------------------------------------------
# numerical flows
# ---------------------------------------------------------------------------------------------


@pytest.mark.slow
def test_one_trailer_numerical_profile():
    system = trailers(1)
    flow, reason = held_flow(system, (0, 0, 0, 0))
    assert flow.kind == "numerical" and "not triangular" in reason
    prof = horizon_profile(system, _origin(system), nc_max=3)
    assert all(r.rank_kind == "numerical" for r in prof.rows)
    assert prof.rows[0].jacobian_rank == 2
    for r in prof.rows:
        for t in r.targets:
            assert (t.reached is None and t.coverage) or (t.reached and t.witness["strength"] == "numerical")
            if t.reached:
                end = replay_ivp(system, [0] * 4, t.witness["u"])
                assert np.max(np.abs(end - [float(sp.Rational(c)) for c in t.target])) < 1e-8


# ---------------------------------------------------------------------------------------------
# the command line
# ---------------------------------------------------------------------------------------------


def test_cli_json_shape(tmp_path, capsys):
    out = tmp_path / "b.json"
    code = main(
        [
            "horizon",
            "--vars",
            "x,y,z",
            "--field",
            "1,0,-y",
            "--field",
            "0,1,x",
            "--target",
            "1,0,0",
            "-q",
            "--json",
            str(out),
        ]
    )
    assert code == 0
    data = json.loads(out.read_text())
    assert data["vars"] == ["x", "y", "z"] and data["point"] == ["0", "0", "0"]
    assert set(data["minimal_nc"]) >= {"full_rank", "all_targets"}
    for row in data["rows"]:
        assert {"nc", "jacobian_rank", "rank_kind", "targets"} <= set(row)
        for t in row["targets"]:
            assert {"target", "reached", "certificate", "witness"} <= set(t)
            assert all(isinstance(c, str) for c in t["target"])
            if t["reached"]:
                assert all(isinstance(c, str) for u in t["witness"]["u"] for c in u)
                assert t["witness"]["strength"] in ("exact", "validated", "numerical")
            elif t["reached"] is False:
                assert t["certificate"]["kind"] and t["certificate"]["strength"] == "exact"
            else:
                assert t["coverage"]
    assert data["rows"][0]["targets"][1]["reached"] is True  # (1, 0, 0): one move


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--target", "0,0"], "component(s)"),
        (["--target", "0,0,1/0"], "division by zero"),
        (["--target", "0,0,w"], "unknown symbol"),
        (["--at", "q=1"], "not one of the variables"),
        (["--budget", "0"], "budget"),
        (["--budget", "inf"], "budget"),
        (["--budget", "0.5"], "over the budget"),
    ],
)
def test_cli_bad_input_is_one_line(capsys, argv, message):
    base = ["horizon", "--vars", "x,y,z", "--field", "1,0,-y", "--field", "0,1,x", "-q"]
    assert main(base + argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and message in err[0]


def test_cli_field_needs_vars(capsys):
    assert main(["horizon", "--field", "1,0", "-q"]) == 2
    assert "--vars" in capsys.readouterr().err


# ---------------------------------------------------------------------------------------------
# the default targets do not depend on the coordinates: a chained system in disguise
# ---------------------------------------------------------------------------------------------


def _psi_triangular(x):
    """A polynomial automorphism of R^4, psi(0) = 0, D psi(0) != I; the pushed fields stay triangular."""
    return [x[0] + x[3] ** 2 + x[2], x[1], x[2] + x[1] ** 2, x[3] + x[1] + x[2] * x[1]]


def _psi_triangular_inverse(z):
    x2 = z[1]
    x3 = z[2] - x2**2
    x4 = z[3] - x2 - x3 * x2
    return [z[0] - x4**2 - x3, x2, x3, x4]


def _psi_mixing(x):
    """Another one, whose pushed fields are triangular in no order (exact flows by their Lie series)."""
    a = x[0] + x[3] ** 2
    return [a, x[1] + 2 * a, x[2], x[3] + x[1] * x[2]]


def _psi_mixing_inverse(z):
    x2 = z[1] - 2 * z[0]
    x4 = z[3] - x2 * z[2]
    return [z[0] - x4**2, x2, z[2], x4]


DISGUISES = {
    "triangular": (_psi_triangular, _psi_triangular_inverse, PolynomialFlow),
    "not triangular": (_psi_mixing, _psi_mixing_inverse, LieSeriesFlow),
}


def disguised_chained4(psi, psi_inverse) -> DriftlessSystem:
    """The (2,4) chained system (6) in the coordinates z = psi(x), its fields pushed forward."""
    x = sp.symbols("x1:5", real=True)
    z = sp.symbols("z1:5", real=True)
    assert [sp.expand(e) for e in psi_inverse(psi(list(x)))] == list(x)
    assert [sp.expand(e) for e in psi(psi_inverse(list(z)))] == list(z)
    ref = chained(4)
    D = sp.Matrix(psi(list(x))).jacobian(x)
    back = dict(zip(x, psi_inverse(list(z))))
    fields = tuple(
        sp.Matrix([sp.expand(e) for e in (D * Z.subs(dict(zip(ref.coords, x)))).subs(back, simultaneous=True)])
        for Z in ref.fields
    )
    return DriftlessSystem(z, fields, name="chained (2,4) in disguise")


@pytest.mark.parametrize("kind", list(DISGUISES))
def test_disguised_chained_system_has_the_rows_of_its_chained_form(kind):
    psi, psi_inverse, flow_class = DISGUISES[kind]
    system = disguised_chained4(psi, psi_inverse)
    assert as_chained(system) is None  # not recognised: its rows are computed from its own flows
    assert isinstance(held_flow(system, (0,) * 4)[0], flow_class)
    plain = horizon_profile(chained(4), _origin(chained(4)), nc_max=4)  # Nc = 1..4: unreached, then reached
    disguised = horizon_profile(system, _origin(system), nc_max=4)
    # the same point of the state space: psi(exp(Y)(0)) with Y = [Z1,[Z1,Z2]] = e_4
    image = [str(c) for c in psi([0, 0, 0, 1])]
    assert plain.targets == [["0", "0", "0", "1"]] and disguised.targets == [image] and image != ["0", "0", "0", "1"]
    assert disguised.target_sources[0]["bracket"] == plain.target_sources[0]["bracket"] == "[Z1,[Z1,Z2]]"
    # the coordinate-dependent construction (z0 + the direction orthogonal to g_2(z0)) would miss it
    assert [[str(c) for c in d] for d in top_layer_directions(system, _origin(system))[0]] != [image]
    assert [r.jacobian_rank for r in disguised.rows] == [r.jacobian_rank for r in plain.rows]
    assert [[t.reached for t in r.targets] for r in disguised.rows] == [
        [t.reached for t in r.targets] for r in plain.rows
    ]
    assert [r.targets[0].reached for r in disguised.rows] == [False, False, False, True]
    for r in disguised.rows:
        t = r.targets[0]
        if t.reached is False:
            assert t.certificate["kind"] == "groebner" and t.certificate["groebner_basis"] == ["1"]
        else:
            assert t.strength in ("exact", "validated")
            end = replay_ivp(system, [0] * 4, t.witness["u"])
            assert np.max(np.abs(end - [float(c) for c in image])) < 1e-8
    assert disguised.minimal_nc["all_targets"] == plain.minimal_nc["all_targets"] == 4


def test_lie_series_flow_is_the_chained_flow_in_disguise():
    """Exact flows of the non-triangular disguise: psi(chained endpoint) at exact random controls."""
    system = disguised_chained4(_psi_mixing, _psi_mixing_inverse)
    flow = LieSeriesFlow(system, (0,) * 4)
    chained_flow = PolynomialFlow(chained(4), (0,) * 4)
    rng = random.Random(3)
    for nc in (1, 2, 3):
        U = [[Fraction(rng.randint(-9, 9), rng.randint(1, 5)) for _ in range(2)] for _ in range(nc)]
        assert flow.evaluate_exact(U)[0] == _psi_mixing(chained_flow.evaluate_exact(U)[0])


def test_bracket_flows_exact_or_integrated():
    from liealg.profile.targets import bracket_flow

    x, y = sp.symbols("x y", real=True)
    # a polynomial flow: the Lie series of (1, x) ends at order 2: (x, y) -> (x + s, y + s x + s^2/2)
    assert bracket_flow(sp.Matrix([1, x]), (x, y), {x: 1, y: 0}, 3) == (
        [4, sp.Rational(15, 2)],
        {"flow": "exact", "method": "Lie series, L_Y^3 z = 0: a polynomial of degree 2 in s"},
    )
    # x' = x, y' = 0 does not end: integrated, to 13 significant digits, with its error estimate
    value, how = bracket_flow(sp.Matrix([x, 0]), (x, y), {x: 1, y: 0}, 1)
    assert how["flow"] == "numerical" and how["error_estimate"] < 1e-10
    assert abs(float(value[0]) - float(sp.E)) < 1e-12 and value[1] == 0


def test_car_default_target_is_the_lateral_move():
    from liealg.profile.targets import top_layer_targets

    sysc = car()
    targets, sources, _ = top_layer_targets(sysc, _origin(sysc))
    assert targets == [[0, 1, 0, 0]] and sources[0]["bracket"] == "[Z1,[Z1,Z2]]" and sources[0]["flow"] == "exact"


# ---------------------------------------------------------------------------------------------
# numerical flows: large moves, stated searches, deadlines
# ---------------------------------------------------------------------------------------------


def test_two_trailers_lateral_target_reached_at_nc3_with_large_moves():
    """Issue 18.6: (0,1,0,-1,-1) is reached by three held moves (a search confined to small moves missed it)."""
    from liealg.profile.casadi_flow import search_flow

    system = trailers(2)
    flow, reason = search_flow(system, (0,) * 5)
    assert flow.kind == "numerical" and "replayed by solve_ivp" in reason
    row = profile_row(flow, 3, [[0, 1, 0, -1, -1]], ProfileSettings())
    assert row.jacobian_rank == 5
    t = row.targets[0]
    assert t.reached is True and t.strength == "numerical" and "solve_ivp" in t.witness["replayed"]
    assert float(t.witness["residual"]) < 1e-10
    U = [[float(c) for c in u] for u in t.witness["u"]]
    assert len(U) == 3 and max(abs(c) for u in U for c in u) > 2  # outside the box [-2, 2]^6 the start came from
    end = replay_ivp(system, [0] * 5, t.witness["u"])  # an implicit integrator, not the search's
    assert np.max(np.abs(end - [0, 1, 0, -1, -1])) < 1e-8
    assert t.search["stopped"] == "solved" and t.search["evaluations"] > 0


def test_undecided_target_states_its_search(tmp_path, capsys):
    out = tmp_path / "t.json"
    args = [
        "horizon",
        "--vars",
        "x,y,theta0,theta1",
        "--field",
        "cos(theta0),sin(theta0),0,sin(theta0-theta1)",
        "--field",
        "0,0,1,0",
        "--nc-max",
        "1",
        "-q",
        "--json",
        str(out),
    ]
    assert main(args) == 1
    text = capsys.readouterr().out
    data = json.loads(out.read_text())
    t = data["rows"][0]["targets"][0]
    assert t["reached"] is None and data["target_sources"][0]["kind"] == "top-layer bracket flow"
    search = t["search"]
    assert search["boxes"] == ["1", "2", "4", "8"] and set(search["runs_by_box"]) == {"1", "2", "4", "8"}
    assert search["runs"] == search["runs_planned"] == search["starts_planned"]  # numerical flows: one free pass
    assert search["deficient_rank"] is True  # rank 2 < n = 4: one start per box
    assert search["stopped"] == "all planned runs made" and search["evaluations"] >= search["runs"]
    assert {"max_iterations", "move_limit", "cap_seconds", "best_residual", "seconds"} <= set(search)
    line = next(ln for ln in text.splitlines() if ln.strip().startswith("Nc = 1, target 1:"))
    assert "searched:" in line and "[-8, 8]^(m Nc)" in line and "ended: all planned runs made" in line


def test_search_stops_at_the_deadline():
    import time

    from liealg.profile.casadi_flow import search_flow
    from liealg.profile.witness_search import _search

    flow, _ = search_flow(trailers(2), (0,) * 5)
    flow.evaluate(np.ones((3, 2)))  # compile outside the clock
    start, cpu = time.perf_counter(), time.process_time()
    _, _, record = _search(flow, [0, 3, 0, 1, -1], 3, random.Random(0), ProfileSettings(), deadline=start + 0.3)
    cpu = time.process_time() - cpu
    assert record["stopped"] == "at the deadline (time budget)" and record["runs"] < record["runs_planned"]
    # past the deadline: one flow evaluation at most, which may compile CasADi's function for larger moves
    # (about 1 s of CPU for 80 steps per move); CPU time, since the wall clock of a loaded machine is not
    assert cpu < 0.3 + 3.0
