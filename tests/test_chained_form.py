"""The chained-form test (issue 11, point 2): systems known to pass and to fail, transformations checked
exactly and replayed numerically, the singular set, and the command line."""

import json
import random

import pytest
import sympy as sp

from liealg import models
from liealg.chained_form import chained_form, construct_transform, derived_flag, lie_flag, verify_transform
from liealg.lie.fields import DriftlessSystem
from liealg.lie.filtration import filtration_at, generic_filtration
from verify.cli import main


def _system(names, *fields):
    coords = sp.symbols(names, real=True)
    local = {c.name: c for c in coords}
    return DriftlessSystem(
        tuple(coords), tuple(sp.Matrix([sp.sympify(e, locals=local) for e in f.split(",")]) for f in fields)
    )


def hilbert_cartan():
    return _system("x y p q z", "1,p,q,0,q**2", "0,0,0,1,0")


def engel_like():
    """Goursat on R^4, but h2 = x1 x2^2 - 2 x2 x3 + x4 is no coordinate: needs the monomial family."""
    return _system("x1 x2 x3 x4", "1,0,x2,x2**2", "0,1,0,0")


def jump_at_x1_zero():
    """Generic growth (2,3,4), (2,3,3,4) on x1 = 0."""
    return _system("x1 x2 x3 x4", "1,0,0,0", "0,1,x1,x1**3")


def replay(system, t, seed=0, trials=3):
    """Independent numerical check: J(z) z' against X1(x) v + X2(x) w at random points and inputs
    (the largest difference, relative to the size of the chained side where it exceeds 1)."""
    rng = random.Random(seed)
    n = system.dimension
    X = models.chained(n)
    xs = X.coords
    u1, u2 = t.inputs
    J = sp.Matrix(t.coordinates).jacobian(sp.Matrix(system.coords))
    worst = 0.0
    for _ in range(trials):
        z = {c: rng.uniform(-0.6, 0.6) for c in system.coords}
        u = {u1: rng.uniform(-1, 1), u2: rng.uniform(-1, 1)}
        zdot = sum((u[ui] * g for ui, g in zip((u1, u2), system.fields)), sp.zeros(n, 1)).subs(z)
        lhs = (J.subs(z) * zdot).evalf()
        x = {xi: float(e.subs(z)) for xi, e in zip(xs, t.coordinates)}
        v, w = (float(e.subs(z).subs(u)) for e in t.feedback)
        rhs = (X.fields[0].subs(x) * v + X.fields[1].subs(x) * w).evalf()
        worst = max(worst, max(abs(float(a - b)) / max(1.0, abs(float(b))) for a, b in zip(lhs, rhs)))
    return worst


# --- known to pass -----------------------------------------------------------------------------


@pytest.mark.parametrize("n", [3, 4, 5, 6])
def test_the_chained_system_passes_with_the_identity_as_transformation(n):
    system = models.chained(n)
    r = chained_form(system)
    assert r.convertible is True
    assert r.derived.dims == r.lie.dims == tuple(range(2, n + 1))
    assert r.singular == ()
    assert r.transform is not None and r.transform.exact
    assert list(r.transform.coordinates) == list(system.coords)
    u1, u2 = r.transform.inputs
    assert r.transform.feedback == (u1, u2)


def test_the_unicycle_passes_and_its_constructed_transformation_is_exact_and_replays():
    system = models.unicycle()
    r = chained_form(system)
    assert r.convertible is True
    t = r.transform
    x, y, th = system.coords
    assert t.source == "constructed" and t.exact and all(c == 0 for c in t.residual)
    assert [sp.simplify(a - b) for a, b in zip(t.coordinates, (x, sp.tan(th), y))] == [0, 0, 0]
    assert any(s.startswith("cos(theta) = 0") for s in t.singular)
    assert replay(system, t) < 1e-12


def test_the_car_passes_everywhere_it_is_defined_and_the_construction_finds_8():
    system = models.car()
    r = chained_form(system)
    assert r.convertible is True and r.lie.dims == (2, 3, 4)
    # the distribution itself is regular wherever the fields are defined: cos(phi) = 0 only
    flags = [s for s in r.singular if "drops" in s]
    assert flags == []
    assert any(s.startswith("cos(phi) = 0") and "fields undefined" in s for s in r.singular)
    t = r.transform
    assert t.exact and (t.h1, t.h2) == system.coords[:2]
    assert [sp.simplify(a - b) for a, b in zip(t.coordinates, models.car_chained_coordinates())] == [0] * 4
    (v, w), _ = models.car_chained_feedback()
    u = dict(zip(sp.symbols("u1 u2", real=True), t.inputs))
    assert [sp.simplify(a - b.subs(u)) for a, b in zip(t.feedback, (v, w))] == [0, 0]
    # the transformation (8), not the system, is singular at cos(theta) = 0, and cos(phi) = 0 outside the domain
    assert sorted(s.split(" = 0")[0] for s in t.singular) == ["cos(phi)", "cos(theta)"]
    assert replay(system, t) < 1e-12


def test_the_car_with_the_paper_transformation_8_is_verified_exactly():
    system = models.car()
    (v, w), u = models.car_chained_feedback()
    t = verify_transform(system, models.car_chained_coordinates(), (v, w), u)
    assert t.exact and t.linear_in_inputs
    assert [str(f) for f in t.singular_factors] == ["cos(phi)", "cos(theta)"]
    assert "theta = -pi/2, pi/2" in " ".join(t.singular)


def test_the_car_at_theta_pi_over_2_gets_a_transformation_regular_there():
    system = models.car()
    xc, yc, th, ph = system.coords
    r = chained_form(system, point={th: sp.pi / 2, ph: 0})
    assert r.convertible_at_point is True and r.point_singular is False
    assert r.transform.exact and r.transform.h1 == yc
    assert r.transform_singular_at_point is False
    assert replay(system, r.transform) < 1e-12


def test_a_wrong_user_transformation_is_rejected_with_its_residual():
    system = models.car()
    xc, yc, th, ph = system.coords
    (v, w), (u1, u2) = models.car_chained_feedback()
    w_wrong = u2 / (sp.cos(th) ** 3 * sp.cos(ph) ** 2)  # the 3 tan^2(phi) sin(theta) u1 / cos^4(theta) term dropped
    t = verify_transform(system, models.car_chained_coordinates(), (v, w_wrong), (u1, u2))
    assert not t.exact
    assert [r == 0 for r in t.residual] == [True, False, True, True]
    r = chained_form(system, transform=(models.car_chained_coordinates(), (v, w_wrong), (u1, u2)))
    assert r.convertible is True and not r.transform.exact and r.transform.source == "given"


def test_a_singular_coordinate_map_is_rejected_even_with_zero_residual():
    system = models.chained(3)
    x1, x2, x3 = system.coords
    u1, u2 = sp.symbols("u1 u2", real=True)
    t = verify_transform(system, (x1, x2, x3), (u1, 0 * u2), (u1, u2))
    assert not t.exact and t.det_feedback == 0


def test_the_one_trailer_system_passes():
    r = chained_form(models.trailers(1), construct=False)
    assert r.convertible is True and r.lie.dims == (2, 3, 4)


def test_two_trailers_pass_generically_but_not_where_a_trailer_is_perpendicular():
    system = models.trailers(2)
    x, y, a, b, c = system.coords
    r = chained_form(system, point={x: 0, y: 0, a: 0, b: sp.pi / 2, c: sp.pi}, construct=False)
    assert r.convertible is True
    assert r.convertible_at_point is False and r.point_singular is True
    assert r.derived_at.dims == (2, 3, 4, 5)  # still a Goursat point ...
    assert r.lie_at.dims == (2, 3, 4, 4, 5)  # ... but the Lie flag drops: no chained form near it
    assert any(s.startswith("cos(theta0 - theta1) = 0") and "Lie flag drops" in s for s in r.singular)
    # the intrinsic singular set: both branches of cos(theta0 - theta1) = 0, exactly, and nothing else
    S = r.singular_set
    assert sorted(c.zero_set for c in S.components) == [
        "cos(theta0 - theta1) = 0 (theta0 - theta1 = -pi/2 mod 2 pi)",
        "cos(theta0 - theta1) = 0 (theta0 - theta1 = pi/2 mod 2 pi)",
    ]
    assert all(c.strength == "exact" and c.drops and c.lie_dims == (2, 3, 4, 4, 5) for c in S.components)
    assert all(rest.empty and rest.exact for rest in S.residual)


def test_a_goursat_system_whose_h2_is_a_cubic_is_constructed_exactly():
    system = engel_like()
    r = chained_form(system)
    assert r.convertible is True
    t = r.transform
    x1, x2, x3, x4 = system.coords
    assert t.exact and t.h1 == x2 and sp.expand(t.h2 - (x1 * x2**2 - 2 * x2 * x3 + x4)) == 0
    assert replay(system, t) < 1e-12


def test_a_growth_jump_on_a_hypersurface_is_the_singular_set():
    system = jump_at_x1_zero()
    x1 = system.coords[0]
    r = chained_form(system, point={x1: 0}, construct=False)
    assert r.convertible is True
    assert [s.split(" (")[0] for s in r.singular] == ["x1 = 0", "x1 = 0"]  # Lie flag and derived flag
    assert r.convertible_at_point is False and r.lie_at.dims == (2, 3, 3, 4) and r.derived_at.dims == (2, 3, 3)
    r = chained_form(system, point={x1: 1})
    assert r.convertible_at_point is True and r.transform.exact
    assert "x1" in [str(f) for f in r.transform.singular_factors] and r.transform_singular_at_point is False
    assert replay(system, r.transform) < 1e-12


def test_n_equal_2_is_trivially_chained():
    system = _system("a b", "1,a", "0,1")
    r = chained_form(system)
    assert r.convertible is True and r.transform.exact


def test_two_trailers_get_the_last_trailer_s_position_as_flat_output_exactly_and_regular_at_the_origin():
    system = models.trailers(2)
    x, y, th0, th1, th2 = system.coords
    r = chained_form(system, point={c: 0 for c in system.coords})
    t = r.transform
    assert r.convertible_at_point is True and t.exact and r.transform_singular_at_point is False
    assert (t.h1, t.h2) == (x - sp.cos(th1) - sp.cos(th2), y - sp.sin(th1) - sp.sin(th2))
    assert sp.simplify(t.coordinates[3] - sp.tan(th2)) == 0  # x4 = tan(theta2), the last trailer's heading
    # the transformation's own singular set (Sørdalen's): a hitch or the last trailer at a right angle
    assert sorted(str(f) for f in t.singular_factors) == ["cos(theta0 - theta1)", "cos(theta1 - theta2)", "cos(theta2)"]
    assert replay(system, t) < 1e-9


def _disguised_chained4():
    """The (2,4) chained system in polynomial disguise: z = psi(x), psi and its inverse polynomial."""
    x = sp.symbols("x1:5")
    z = sp.symbols("z1:5")
    psi = sp.Matrix([x[0] + x[3], x[1], x[2] + x[0] ** 2, x[3] + x[1] ** 2])
    inv = {x[1]: z[1], x[3]: z[3] - z[1] ** 2}
    inv[x[0]] = z[0] - inv[x[3]]
    inv[x[2]] = z[2] - inv[x[0]] ** 2
    D = psi.jacobian(sp.Matrix(x))
    g = [sp.expand((D * X).subs(inv)) for X in models.chained(4).fields]
    return DriftlessSystem(tuple(z), tuple(g))


def test_a_chained_system_in_disguise_gets_a_transformation_regular_at_the_origin():
    system = _disguised_chained4()
    origin = {c: 0 for c in system.coords}
    r = chained_form(system, point=origin)
    assert r.convertible is True and r.singular_set.components == () and r.convertible_at_point is True
    t = r.transform
    assert t.exact and r.transform_singular_at_point is False
    J = sp.Matrix(t.coordinates).jacobian(sp.Matrix(system.coords)).subs(origin)
    assert J.det() != 0  # independently of the engine: the Jacobian at the origin
    assert replay(system, t) < 1e-9


def test_a_hypersurface_where_the_adapted_basis_drops_but_the_flag_does_not_is_not_singular():
    # E_2 = span{g1, g2, [g1,g2], [g1,[g1,g2]] (zero on x1 = 0), [g2,[g1,g2]] (= e4 everywhere)}
    system = _system("x1 x2 x3 x4", "1,0,0,0", "0,1,x1,x1**3/6+x1*x2")
    r = chained_form(system, construct=False)
    assert r.convertible is True and r.singular_set.components == ()
    assert [(str(c.factor), c.drops, c.strength) for c in r.singular_set.regular] == [("x1", False, "exact")]
    assert filtration_at(system, {c: 0 for c in system.coords}).dims[:3] == (2, 3, 4)


def test_a_random_polynomial_system_on_R4_is_decided_with_its_singular_set_of_codimension_two():
    rng = random.Random(3)
    z = sp.symbols("z1:5")
    monomials = [sp.Integer(1), *z] + [a * b for i, a in enumerate(z) for b in z[i:]]

    def entry():
        return sum(rng.randint(-2, 2) * m for m in monomials if rng.random() < 0.35)

    system = DriftlessSystem(
        z, (sp.Matrix([1] + [entry() for _ in range(3)]), sp.Matrix([0, 1] + [entry() for _ in range(2)]))
    )
    r = chained_form(system, construct=False)
    assert r.convertible is True and r.lie.dims == (2, 3, 4)
    S = r.singular_set
    assert S.components == ()
    # every candidate hypersurface (a factor of an adapted basis' determinant) was shown regular at a point of it
    assert S.regular and all(not c.drops and c.strength == "exact" for c in S.regular)
    # the flags drop only on the common zeros of several minors: codimension >= 2, every minor computed
    assert [rest.empty for rest in S.residual] == [True, False, False] and all(rest.exact for rest in S.residual)
    assert all(len(rest.polynomials) >= 2 for rest in S.residual[1:])


def test_coordinates_named_like_the_inputs_are_not_confused_with_them():
    system = _system("u1 u2 th", "cos(th),sin(th),0", "0,0,1")
    t, note, _ = construct_transform(system)
    assert t.exact and {s.name for s in t.inputs} == {"u_1", "u_2"}
    assert replay(system, t) < 1e-12


# --- known to fail ------------------------------------------------------------------------------


def test_the_hilbert_cartan_system_is_not_chained():
    r = chained_form(hilbert_cartan())
    assert r.convertible is False
    assert r.derived.dims == (2, 3, 5) and r.lie.dims == (2, 3, 5)
    assert "derived flag has growth (2, 3, 5)" in r.reason
    assert r.transform is None and "conditions fail" in r.construction


def test_a_flag_that_stops_growing_is_not_chained():
    r = chained_form(_system("x1 x2 x3 x4", "1,0,0,0", "0,1,x1,0"))
    assert r.convertible is False and r.derived.dims == (2, 3)
    assert [c.holds for c in r.conditions[:3]] == [True, False, False]


def test_fields_of_rank_one_are_not_chained():
    r = chained_form(_system("x y z", "1,y,0", "x,x*y,0"))
    assert r.convertible is False and "rank 1" in r.reason


def test_a_system_with_three_fields_is_refused():
    system = _system("x y z", "1,0,0", "0,1,0", "0,0,1")
    with pytest.raises(ValueError, match="exactly 2 fields, got 3"):
        chained_form(system)


def test_fields_outside_the_rational_and_trigonometric_class_leave_the_verdict_undecided():
    r = chained_form(_system("x y z", "1,0,exp(y)", "0,1,0"))
    assert r.convertible is None and "undecided" in r.reason


# --- cross-checks ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "system",
    [models.car(), models.trailers(1), hilbert_cartan(), jump_at_x1_zero()],
    ids=["car", "trailer", "hilbert-cartan", "jump"],
)
def test_the_lie_flag_agrees_with_the_filtration_engine(system):
    assert lie_flag(system).dims == generic_filtration(system).growth


def test_murray_sastry_conditions_fail_for_the_car_as_given_and_hold_after_the_feedback():
    r = chained_form(models.car())
    given = {c.name: c.holds for c in r.conditions if "fields as given" in c.name}
    after = {c.name: c.holds for c in r.conditions if "after the feedback" in c.name}
    assert [v for k, v in given.items() if "h1 annihilates" in k] == [False]
    assert after and all(after.values())


def test_the_derived_flag_basis_starts_with_the_fields_and_their_bracket():
    assert derived_flag(hilbert_cartan()).words[:3] == ("Z1", "Z2", "[Z1,Z2]")


def test_construction_reports_when_it_cannot():
    t, note, _ = construct_transform(hilbert_cartan())
    assert t is None and note == "the derived flag has growth (2, 3, 5), not (2, 3, 4, 5): no chained form"


def test_the_one_trailer_construction_finds_the_trailer_s_position_as_h1_h2():
    system = models.trailers(1)
    x, y, th0, th1 = system.coords
    t, note, _ = construct_transform(system)
    assert t is not None and t.exact
    assert (t.h1, t.h2) == (x - sp.cos(th1), y - sp.sin(th1))
    assert t.singular_at({c: 0 for c in system.coords}) is False
    gap = t.coordinates[2] - sp.tan(th1)  # x3 = tan(theta1), the trailer's heading
    assert all(abs(float(gap.subs({th0: a, th1: b}))) < 1e-12 for a, b in [(0.3, -0.2), (-0.7, 0.4), (1.1, 0.9)])
    assert replay(system, t) < 1e-10


# --- the command line ---------------------------------------------------------------------------


def run(argv, capsys):
    code = main(argv)
    out = capsys.readouterr()
    return code, out.out, out.err


UNICYCLE = ["chained", "--vars", "x,y,theta", "--field", "cos(theta),sin(theta),0", "--field", "0,0,1"]
CAR = ["chained", "--vars", "xc,yc,theta,phi", "--field", "cos(theta),sin(theta),tan(phi),0", "--field", "0,0,0,1"]
EIGHT = [
    "--transform",
    "x=xc,tan(phi)/cos(theta)**3,tan(theta),yc",
    "--inputs",
    "v=u1*cos(theta),w=u2/(cos(theta)**3*cos(phi)**2)+3*tan(phi)**2*sin(theta)*u1/cos(theta)**4",
]


def test_cli_json_has_the_issue_s_shape(tmp_path, capsys):
    path = tmp_path / "c.json"
    code, out, _ = run(UNICYCLE + ["--at", "theta=0", "--json", str(path)], capsys)
    data = json.loads(path.read_text())
    assert code == 0 and data["convertible"] is True
    assert all({"name", "holds", "where"} <= set(c) for c in data["conditions"])
    assert {c["where"] for c in data["conditions"]} == {"generic", "at the point x=0, y=0, theta=0"}  # left out: 0
    assert isinstance(data["singular"], list)
    assert data["transform"]["coordinates"] == ["x", "tan(theta)", "y"] and data["transform"]["exact"] is True
    assert data["at_point"]["convertible"] is True
    assert "x2 = tan(theta)" in out


def test_cli_verifies_the_paper_s_transformation_of_the_car(tmp_path, capsys):
    path = tmp_path / "c.json"
    code, out, _ = run(CAR + EIGHT + ["--no-construct", "--json", str(path)], capsys)
    data = json.loads(path.read_text())
    assert code == 0 and data["transform"]["source"] == "given" and data["transform"]["exact"] is True
    assert data["transform"]["residual"] == ["0"] * 4
    assert "verified exactly" in out


def test_cli_rejects_a_wrong_transformation_and_shows_the_residual(capsys):
    wrong = ["--transform", EIGHT[1], "--inputs", "v=u1*cos(theta),w=u2"]
    code, out, _ = run(CAR + wrong, capsys)
    assert code == 0 and "NOT a transformation to chained form" in out and "residual" in out


def test_cli_says_hilbert_cartan_is_not_chained(tmp_path, capsys):
    path = tmp_path / "c.json"
    code, out, _ = run(
        ["chained", "--vars", "x,y,p,q,z", "--field", "1,p,q,0,q**2", "--field", "0,0,0,1,0", "--json", str(path)],
        capsys,
    )
    data = json.loads(path.read_text())
    assert code == 0 and data["convertible"] is False and data["transform"] is None
    assert "no transformation constructed" in out


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--field", "1,1,1"], "chained form needs exactly 2 fields, got 3"),
        (["--transform", "x,y,theta"], "--transform and --inputs go together"),
        (["--transform", "x,y", "--inputs", "u1,u2"], "--transform: 2 coordinate(s) but --vars names 3"),
        (["--transform", "x,tan(theta),y", "--inputs", "u1,u3"], "unknown symbol 'u3'"),
        (["--transform", "x,tan(theta),y", "--inputs", "u1"], "expected 2 expressions"),
        (["--at", "q=1"], "'q' is not one of the variables"),
    ],
)
def test_cli_bad_input_is_one_line_and_exit_2(extra, message, capsys):
    code, _, err = run(UNICYCLE + extra, capsys)
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and lines[0].startswith("error:") and message in lines[0]


def test_cli_one_field_is_a_usage_error(capsys):
    code, _, err = run(["chained", "--vars", "x,y,z", "--field", "1,0,0"], capsys)
    assert code == 2 and "exactly 2 fields, got 1" in err


def test_cli_json_to_stdout_is_pure_json_and_the_report_goes_to_stderr(capsys):
    code, out, err = run(UNICYCLE + ["--no-construct", "--json", "-"], capsys)
    data = json.loads(out)
    assert code == 0 and data["convertible"] is True and data["transform"] is None
    assert "feedback-equivalent to the (2,3) chained form" in err
