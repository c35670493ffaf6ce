"""A chart in which a system's fields are rational functions with rational coefficients.

Exact linear algebra needs exact numbers.  A field such as ``(cos θ, sin θ, 0)`` is not rational
in ``θ``, but in the chart ``t = tan((θ - θ0)/2)`` (with ``θ0`` a multiple of ``π/2``) it is:
``cos θ`` and ``sin θ`` become rational in ``t`` and ``θ' = 2 t'/(1 + t²)``.  A change of
coordinates does not change the rank of a family of vector fields, generically or at a point,
so ranks computed in this chart are the ranks of the original system.  The fields are stored
as elements of the fraction field ``QQ(chart coordinates)`` (``sympy.polys`` domain), where
sums, products, derivatives and zero tests are exact and fast.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import sympy as sp
from sympy import QQ

from .fields import DriftlessSystem

__all__ = ["NotRational", "RationalChart", "rational_chart", "angle_coordinates", "to_sin_cos"]

_TRIG = (sp.sin, sp.cos, sp.tan, sp.cot, sp.sec, sp.csc)


class NotRational(ValueError):
    """The fields cannot be written as rational functions over QQ in any chart this module knows."""


@dataclass(frozen=True)
class RationalChart:
    """The system in a chart where its fields are rational over QQ."""

    system: DriftlessSystem
    """The system in its own coordinates."""
    symbols: tuple
    """Chart coordinates: the system's own, with each angle ``θ`` replaced by ``t_θ``."""
    domain: Any
    """The fraction field ``QQ(symbols)`` (a sympy domain)."""
    fields: tuple
    """The fields as tuples of domain elements."""
    bases: Mapping
    """Angle coordinate -> base angle ``θ0``; the chart is ``t = tan((θ - θ0)/2)``."""

    def chart_point(self, point: Mapping) -> dict:
        """Chart coordinates of a (possibly partial) point given in the system's coordinates.

        Values are exact sympy numbers; an angle ``θ`` maps to ``tan((θ - θ0)/2)``.
        """
        out = {}
        for c, s in zip(self.system.coords, self.symbols):
            if c not in point:
                continue
            value = sp.nsimplify(point[c]) if isinstance(point[c], float) else sp.sympify(point[c])
            if c in self.bases:
                value = sp.simplify(sp.tan((value - self.bases[c]) / 2))
                if value.has(sp.zoo, sp.oo, sp.nan):
                    raise ValueError(f"{c} = {point[c]} is outside the chart with base {self.bases[c]}")
            out[s] = value
        return out


def angle_coordinates(system: DriftlessSystem) -> set:
    """Coordinates that appear inside a trigonometric function of some field."""
    found = set()
    for field in system.fields:
        for entry in field:
            for atom in entry.atoms(*_TRIG):
                found |= atom.args[0].free_symbols & set(system.coords)
    return found


def to_sin_cos(expr: sp.Expr) -> sp.Expr:
    """``expr`` with ``tan``, ``cot``, ``sec``, ``csc`` through ``sin`` and ``cos``, trigonometric sums expanded.

    Examples
    --------
    >>> import sympy as sp
    >>> a = sp.Symbol("a")
    >>> to_sin_cos(sp.tan(a) + sp.sec(a))
    sin(a)/cos(a) + 1/cos(a)
    """
    expr = expr.replace(sp.tan, lambda a: sp.sin(a) / sp.cos(a))
    expr = expr.replace(sp.cot, lambda a: sp.cos(a) / sp.sin(a))
    expr = expr.replace(sp.sec, lambda a: 1 / sp.cos(a))
    expr = expr.replace(sp.csc, lambda a: 1 / sp.sin(a))
    return sp.expand_trig(expr)


def _base_for(value) -> sp.Expr:
    """A multiple of π/2 for which tan((value - base)/2) is finite, rational if possible."""
    value = sp.sympify(value)
    candidates = [sp.Integer(0), sp.pi / 2, -sp.pi / 2, sp.pi]
    finite = []
    for base in candidates:
        t = sp.simplify(sp.tan((value - base) / 2))
        if t.has(sp.zoo, sp.oo, sp.nan):
            continue
        if t.is_Rational:
            return base
        finite.append(base)
    return finite[0] if finite else sp.Integer(0)


def rational_chart(system: DriftlessSystem, near: Mapping | None = None) -> RationalChart:
    """Write ``system`` in a chart where its fields are rational over QQ.

    Parameters
    ----------
    system : DriftlessSystem
    near : mapping, optional
        A (partial) point of the system's coordinates; each angle gets a base ``θ0`` so that the
        point lies in the chart, with a rational chart coordinate when possible.

    Raises
    ------
    NotRational
        If a field contains a symbol that is not a coordinate (a parameter such as a symbolic
        wheelbase), an angle also appears outside trigonometric functions, a trigonometric argument
        is not an integer combination of angles, or a coefficient is irrational.

    Examples
    --------
    >>> from liealg.models import unicycle
    >>> chart = rational_chart(unicycle())
    >>> chart.symbols
    (x, y, _t_theta)
    >>> [str(chart.domain.to_sympy(e)) for e in chart.fields[0]]
    ['(1 - _t_theta**2)/(_t_theta**2 + 1)', '2*_t_theta/(_t_theta**2 + 1)', '0']
    """
    near = near or {}
    params = sorted(
        {str(s) for f in system.fields for e in f for s in sp.sympify(e).free_symbols} - {str(c) for c in system.coords}
    )
    if params:
        raise NotRational(
            f"the fields contain the parameter(s) {', '.join(params)}, which are not coordinates; symbolic "
            f"parameters are not supported: give each a rational value (e.g. {params[0]} = 1)"
        )
    angles = angle_coordinates(system)
    symbols, bases, replace = [], {}, {}
    for c in system.coords:
        if c in angles:
            t = sp.Dummy(f"t_{c.name}")  # never a name a user can type
            base = _base_for(near[c]) if c in near else sp.Integer(0)
            bases[c] = base
            C = (1 - t**2) / (1 + t**2)
            S = 2 * t / (1 + t**2)
            replace[sp.cos(c)] = sp.cos(base) * C - sp.sin(base) * S
            replace[sp.sin(c)] = sp.sin(base) * C + sp.cos(base) * S
            symbols.append(t)
        else:
            symbols.append(c)
    domain = QQ.frac_field(*symbols)
    fields = []
    for k, field in enumerate(system.fields, 1):
        entries = []
        for i, entry in enumerate(field):
            e = to_sin_cos(sp.sympify(entry))
            for atom in e.atoms(sp.sin, sp.cos):
                arg = atom.args[0]
                if not (arg.free_symbols <= angles) or atom not in replace:
                    raise NotRational(
                        f"field Z{k}, component {i + 1}: {atom} is not a sine or cosine of a coordinate angle "
                        "(after expanding sums and integer multiples)"
                    )
            e = e.xreplace(replace)
            if e.free_symbols & angles:
                raise NotRational(f"field Z{k}, component {i + 1}: an angle appears outside trigonometric functions")
            c = system.coords[i]
            if c in angles:  # t = tan((θ - θ0)/2)  =>  t' = (1 + t²)/2 · θ'
                e = (1 + symbols[i] ** 2) / 2 * e
            e = sp.cancel(sp.together(e))
            try:
                entries.append(domain.from_sympy(e))
            except Exception as exc:  # irrational coefficient, unknown function, parameter...
                raise NotRational(f"field Z{k}, component {i + 1}: {e} is not rational over QQ ({exc})") from None
        fields.append(tuple(entries))
    return RationalChart(system, tuple(symbols), domain, tuple(fields), bases)
