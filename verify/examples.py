"""The example systems of the gallery, as plain data: what a user types on the command line.

One list, :data:`EXAMPLES`, is read by the docs' gallery page (``docs/_ext/gen_gallery.py``), by the
benchmark ``benchmarks/bench_examples.py`` and by ``tests/test_gallery.py``.  Each example holds the
variables and the fields exactly as they are given to ``python -m verify growth|horizon|chained``
(``--vars``, one ``--field`` per input), the start point and extra targets of the horizon profile
and its largest control horizon.  Nothing here computes: :meth:`Example.argv` gives the arguments of
a command, :meth:`Example.command` the line to copy, :meth:`Example.system` the parsed system (as
the commands parse it).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

__all__ = ["Example", "EXAMPLES", "by_key"]

_PLAIN = re.compile(r"^[A-Za-z0-9_.,=/+-]+$")


def _quote(arg: str) -> str:
    """An argument as typed in a POSIX shell: double quotes when it has a character the shell reads."""
    return arg if _PLAIN.match(arg) else f'"{arg}"'


@dataclass(frozen=True)
class Example:
    """One driftless system ``z' = sum_i u_i Z_i(z)`` of the gallery."""

    key: str
    """Short identifier (file names, benchmark rows)."""
    name: str
    """Title shown on the page."""
    description: str
    """One sentence: what the system is (reStructuredText-free plain text; ``$...$`` is math)."""
    vars: str
    """``--vars``: comma-separated coordinate names."""
    fields: tuple
    """One ``--field`` string per input: comma-separated components in the variables."""
    at: str | None = None
    """``--at`` of the horizon profile (default: the origin)."""
    targets: tuple = ()
    """Extra ``--target`` states of the horizon profile (the top layer of the filtration is always tried)."""
    nc_max: int | None = None
    """``--nc-max`` of the horizon profile (``None``: the command's default)."""
    construct: bool = True
    """Whether ``chained`` constructs a transformation (``False`` adds ``--no-construct``: the verdict only)."""
    note: str = ""
    """Why a setting was chosen (e.g. a capped ``nc_max``), shown on the page."""
    nmpc: tuple = ()
    """Arguments of ``nmpc`` on this model after the fields (``--x0``, bounds, ``--steps``); ``()``: no run."""

    @property
    def inputs(self) -> int:
        return len(self.fields)

    @property
    def dimension(self) -> int:
        return len(self.vars.split(","))

    def argv(self, tool: str, json: str | None = None) -> tuple:
        """Arguments after ``python -m verify`` of ``tool`` (``growth``, ``horizon``, ``chained`` or ``nmpc``).

        ``json`` adds ``--json JSON``.  ``chained`` is defined for 2 inputs only, ``nmpc`` for the
        examples with :attr:`nmpc` arguments (``ValueError`` otherwise).
        """
        args = [tool, "--vars", self.vars]
        for f in self.fields:
            # a field starting with a minus sign would read as an option: --field=VALUE keeps it a value
            args += [f"--field={f}"] if f.startswith("-") else ["--field", f]
        if tool == "horizon":
            if self.at:
                args += ["--at", self.at]
            for t in self.targets:
                args += ["--target", t]
            if self.nc_max is not None:
                args += ["--nc-max", str(self.nc_max)]
        elif tool == "chained":
            if self.inputs != 2:
                raise ValueError(f"{self.key}: the chained-form test is for 2 inputs, this system has {self.inputs}")
            if not self.construct:
                args.append("--no-construct")
        elif tool == "nmpc":
            if not self.nmpc:
                raise ValueError(f"{self.key}: no NMPC run is defined for this example")
            args += list(self.nmpc)
        elif tool != "growth":
            raise ValueError(f"unknown tool {tool!r}")
        if json is not None:
            args += ["--json", json]
        return tuple(args)

    def command(self, tool: str) -> str:
        """The command line a user types (``python -m verify ...``), quoted for a POSIX shell."""
        return " ".join(["python", "-m", "verify"] + [_quote(a) for a in self.argv(tool)])

    def system(self):
        """The system as the commands parse it: ``(DriftlessSystem, point)`` (point: every coordinate, exact)."""
        import sympy as sp

        from liealg.lie.fields import DriftlessSystem

        from .parsing import parse_field, parse_point, parse_vars

        coords = parse_vars(self.vars)
        fields = tuple(parse_field(text, coords, k) for k, text in enumerate(self.fields, 1))
        given = parse_point(self.at, coords) if self.at else {}
        point = {c: sp.sympify(given.get(c, 0)) for c in coords}
        return DriftlessSystem(coords, fields, name=self.name), point

    def parsed_targets(self) -> list:
        """The extra targets as exact numbers (as ``horizon --target`` reads them)."""
        from .horizon_system import parse_target

        return [parse_target(t, self.dimension, k) for k, t in enumerate(self.targets, 1)]


#: The gallery, in the order of the page.
EXAMPLES = (
    Example(
        "unicycle",
        "The unicycle",
        "A wheel rolling without slipping on the plane: position $(x, y)$, heading $\\theta$; "
        "inputs: the speed and the turning rate.",
        "x,y,theta",
        ("cos(theta),sin(theta),0", "0,0,1"),
    ),
    Example(
        "car",
        "The car (7), natural coordinates",
        "The car-like vehicle of the paper, eq. (7), wheelbase 1: rear-axle position $(x_c, y_c)$, heading "
        "$\\theta$, steering angle $\\phi$; inputs: the speed and the steering rate.",
        "xc,yc,theta,phi",
        ("cos(theta),sin(theta),tan(phi),0", "0,0,0,1"),
        nc_max=3,
        note="The profile stops at Nc = 3, the first horizon at which the lateral target is reached.",
        nmpc=("--x0", "0,0.5,0,0", "--xmax", "phi=1.2", "--steps", "20"),
    ),
    Example(
        "car-chained",
        "The car in chained form (9)",
        "The car after the change of coordinates and inputs (8): the $(2,4)$ chained system (6), "
        "$x_1' = v$, $x_2' = w$, $x_3' = x_2 v$, $x_4' = x_3 v$.",
        "x1,x2,x3,x4",
        ("1,0,x2,x3", "0,1,0,0"),
    ),
    Example(
        "trailer-1",
        "The unicycle with one trailer",
        "A unicycle $(x, y, \\theta_0)$ towing one trailer of heading $\\theta_1$, hitched at the axle centre "
        "(unit hitch length).",
        "x,y,theta0,theta1",
        ("cos(theta0),sin(theta0),0,sin(theta0-theta1)", "0,0,1,0"),
        nc_max=4,
    ),
    Example(
        "trailer-2",
        "The unicycle with two trailers",
        "The same unicycle towing two trailers of headings $\\theta_1, \\theta_2$ (unit hitch lengths): "
        "trailer 2 moves at the speed $\\cos(\\theta_0 - \\theta_1)$ of trailer 1.",
        "x,y,theta0,theta1,theta2",
        ("cos(theta0),sin(theta0),0,sin(theta0-theta1),cos(theta0-theta1)*sin(theta1-theta2)", "0,0,1,0,0"),
        nc_max=5,
    ),
    Example(
        "trailer-3",
        "The unicycle with three trailers",
        "Three trailers of headings $\\theta_1, \\theta_2, \\theta_3$ (unit hitch lengths); trailer $i$ moves at "
        "the speed of trailer $i - 1$ times $\\cos(\\theta_{i-2} - \\theta_{i-1})$.",
        "x,y,theta0,theta1,theta2,theta3",
        (
            "cos(theta0),sin(theta0),0,sin(theta0-theta1),cos(theta0-theta1)*sin(theta1-theta2),"
            "cos(theta0-theta1)*cos(theta1-theta2)*sin(theta2-theta3)",
            "0,0,1,0,0,0",
        ),
        nc_max=6,
    ),
    Example(
        "disguised-4",
        "A (2,4) chained system in disguise",
        "The chained system (6) with $n = 4$ after the polynomial change of coordinates "
        "$z = (x_1 + x_4,\\ x_2,\\ x_3 + x_1^2,\\ x_4 + x_2^2)$ (whose inverse is polynomial too): "
        "the same system, written so that nothing shows it.",
        "z1,z2,z3,z4",
        (
            "-z1**2-2*z1*z2**2+2*z1*z4-z2**4+2*z2**2*z4+z3-z4**2+1,0,2*z1+2*z2**2+z2-2*z4,"
            "-z1**2-2*z1*z2**2+2*z1*z4-z2**4+2*z2**2*z4+z3-z4**2",
            "0,1,0,2*z2",
        ),
        nc_max=4,
    ),
    Example(
        "random-4",
        "A random polynomial system on R^4",
        "Two fields with random small integer coefficients and entries of degree at most 2 (drawn once, "
        "then fixed): the generic case, where a chained form exists away from a set of codimension 2 but "
        "no simple function gives it.",
        "z1,z2,z3,z4",
        (
            "1,z1*z4+2*z1-z3*z4+2,2*z1*z2+2*z3-2*z4,-z1+z3",
            "0,1,2*z1*z3-2*z1*z4+z2**2-2*z2*z3,-2*z1*z2+2*z1*z3-z1*z4-2*z2*z4+2*z2+2",
        ),
        nc_max=4,
    ),
    Example(
        "brockett",
        "Brockett's nonholonomic integrator",
        "$x' = u_1$, $y' = u_2$, $z' = x u_2 - y u_1$: the simplest system with a bracket direction.",
        "x,y,z",
        ("1,0,-y", "0,1,x"),
    ),
    Example(
        "free-3-2",
        "Three inputs: the free nilpotent system of step 2",
        "$x' = u_1$, $y' = u_2$, $z' = u_3$ and one coordinate per bracket: $a' = x u_2$, $b' = x u_3$, "
        "$c' = y u_3$, so that the brackets $[Z_1, Z_2]$, $[Z_1, Z_3]$, $[Z_2, Z_3]$ are the directions $a$, $b$, $c$ "
        "(up to sign): the growth is $(3, 6)$.",
        "x,y,z,a,b,c",
        ("1,0,0,0,0,0", "0,1,0,x,0,0", "0,0,1,0,x,y"),
    ),
    Example(
        "hilbert-cartan",
        "The Hilbert–Cartan system",
        "Cartan's $(2,3,5)$ distribution on $(x, y, p, q, z)$ (Hilbert's equation $z' = y''^2$): "
        "$Z_1 = (1, p, q, 0, q^2)$, $Z_2 = (0, 0, 0, 1, 0)$.",
        "x,y,p,q,z",
        ("1,p,q,0,q**2", "0,0,0,1,0"),
    ),
)


def by_key(key: str) -> Example:
    """The example named ``key``."""
    for ex in EXAMPLES:
        if ex.key == key:
            return ex
    raise KeyError(key)
