"""Your own driftless system, from its fields to an NMPC closed loop: the unicycle.

Run it from a checkout or with the package installed: ``python tutorial_unicycle.py [FIGURE.svg]``.
Each section prints what it found; the documentation's tutorial page is this script and its output.
"""

import sys

import sympy as sp

import liealg
from liealg.chained_form import chained_form
from liealg.profile import horizon_profile

# --- 1. The system: coordinates and vector fields ------------------------------------------------
# The unicycle: position (x, y), heading theta; it rolls forward (u1) and turns (u2).
x, y, theta = sp.symbols("x y theta")
unicycle = liealg.DriftlessSystem(
    (x, y, theta),
    (sp.Matrix([sp.cos(theta), sp.sin(theta), 0]), sp.Matrix([0, 0, 1])),
)
print("## fields")
for k, field in enumerate(unicycle.fields, start=1):
    print(f"g{k} = {tuple(field)}")

# --- 2. Growth vector: which directions the brackets reach -----------------------------------------
filtration = liealg.generic_filtration(unicycle)
print("## growth")
print("growth vector (generic):", filtration.growth)
print("degree of nonholonomy:", liealg.degree_of_nonholonomy(unicycle))
origin = {x: 0, y: 0, theta: 0}
print("growth vector at the origin:", liealg.filtration_at(unicycle, origin).growth)

# --- 3. Chained form: is it feedback-equivalent to the (2, n) chained system? ----------------------
report = chained_form(unicycle, seed=0)
print("## chained")
print("convertible:", report.convertible, "-", report.reason)
if report.transform is not None:
    print("chained coordinates:", report.transform.coordinates)
    print("singular where:", report.transform.singular or "nowhere")

# --- 4. Horizon profile: how many held moves reach each target -------------------------------------
profile = horizon_profile(unicycle, origin)
print("## horizon")
for row in profile.rows:
    reached = ["reached" if t.reached else "not reached" if t.reached is False else "undecided" for t in row.targets]
    print(f"Nc = {row.nc}: rank of ds/du = {row.jacobian_rank} ({row.rank_kind}); targets: {', '.join(reached)}")
print("smallest Nc per target:", profile.minimal_nc)

# --- 5. NMPC: a closed loop on the model of the fields ---------------------------------------------
model = liealg.FieldModel(unicycle)
settings = liealg.model_settings(model, Nc=3)
start = [0.0, 0.5, 0.0]  # a pure sideways offset: the hardest motion
loop = liealg.simulate(settings, start, 12, model=model)
print("## nmpc")
print(f"model flows: {model.kind}; Np = {settings.Np}, Nc = {settings.Nc}")
for k in (0, 3, 6, 12):
    print(f"after {k:2d} steps: |x| = {loop.residual(k):.3g}")

if len(sys.argv) > 1:  # the figure: the path in the plane, and the moves
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(7.0, 3.0))
    ax1.plot(loop.x[:, 0], loop.x[:, 1], marker="o", ms=3)
    ax1.set_xlabel("x")
    ax1.set_ylabel("y")
    ax1.set_title("path of the unicycle")
    ax1.set_aspect("equal", adjustable="datalim")
    ax2.step(range(len(loop.u)), loop.u[:, 0], where="post", label="u1 (roll)")
    ax2.step(range(len(loop.u)), loop.u[:, 1], where="post", label="u2 (turn)")
    ax2.set_xlabel("step")
    ax2.set_title("held moves")
    ax2.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(sys.argv[1])
    print("figure written to", sys.argv[1])
