"""Claims D2 and E1 of Section II, and what their checks would say if the paper were wrong."""

import sympy as sp

from liealg import models
from liealg.chained_form.feedback import transformation_residual
from paper_checks import run_check
from paper_checks.claim import Context


def test_d2_holds_for_n_5():
    claim = run_check("D2", Context(n=5))
    assert claim.status == "holds"
    assert claim.evidence["every_point_growth"] == [2, 3, 4, 5]


def test_e1_feedback_maps_the_car_onto_the_chained_car():
    claim = run_check("E1", Context(n=5))
    assert claim.status == "holds"
    assert claim.evidence["residual"] == ["0", "0", "0", "0"]
    assert claim.evidence["theta_singular"] == ["-pi/2", "pi/2"]
    assert claim.evidence["phi_singular_inside_configuration_space"] == []


def test_e1_residual_detects_a_wrong_feedback():
    # drop the factor 3 of the drift term of w: the check must see it
    l = sp.Symbol("l", positive=True)
    car = models.car(l)
    xc, yc, th, ph = car.coords
    (v, w), (u1, u2) = models.car_chained_feedback(l)
    wrong_w = u2 / (l * sp.cos(th) ** 3 * sp.cos(ph) ** 2) + sp.tan(ph) ** 2 * sp.sin(th) * u1 / (
        l**2 * sp.cos(th) ** 4
    )
    residual = transformation_residual(
        car, models.car_chained_coordinates(l), models.chained(4).fields, (v, wrong_w), (u1, u2)
    )
    assert residual[1] != 0 and residual[0] == residual[2] == residual[3] == 0
