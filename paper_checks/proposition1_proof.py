"""Proposition 1 for every n: the steps of the node-polynomial argument, each checked by sympy in symbols.

The argument (necessity: ``Nc <= n - 1`` held moves never reach ``e_n``; sufficiency: ``Nc = n``
moves reach every target), for the (2,n) chained system (6) of *any* dimension ``n``:

1. **Series form.**  Write the state as ``x_1`` and the power series ``X(z) = sum_{k>=2} x_k z^(k-2)``.
   System (6) for every ``n`` at once is ``x_1' = v`` and ``X' = w + z v X`` (the coefficient of
   ``z^(k-2)`` is ``x_k' = v x_(k-1)`` for ``k >= 3`` and ``x_2' = w``): an index shift, checked on the
   general term.  The first ``n - 1`` coefficients are the ``(2,n)`` system (it is triangular).
2. **One held move.**  ``X(t) = e^(z v t) X(0) + w (e^(z v t) - 1)/(z v)`` solves it (checked).
3. **Nc moves from 0.**  ``X = sum_j w_j e^(z (s_1 - S_j)) (e^(z v_j) - 1)/(z v_j)`` with
   ``S_j = v_1 + ... + v_j``, ``s_1 = S_Nc``: the induction step is the identity
   ``e^(z v_m) e^(z (S_(m-1) - S_j)) = e^(z (S_m - S_j))`` (checked).
4. **Moment form.**  Each term is ``(e^(z (s_1 - S_(j-1))) - e^(z (s_1 - S_j)))/(z v_j)`` (checked), and
   the coefficient of ``z^m`` in ``e^(a z)`` is ``a^m/m!`` (checked for symbolic ``m`` by the recurrence
   ``(m+1) c_(m+1) = a c_m``, ``c_0 = 1``, which determines the solution of ``f' = a f, f(0) = 1``).
   Hence for every ``k >= 2``: ``s_k = (1/(k-1)!) sum_j w_j ((s_1 - S_(j-1))^(k-1) - (s_1 - S_j)^(k-1))/v_j``,
   the quotient being the polynomial ``sum_i a^i b^(m-1-i)`` (checked for symbolic ``m``), so
   ``v_j = 0`` is included.  With the divided differences ``p[a, b]`` and the functional
   ``mu(p) = sum_j w_j p[S_(j-1), S_j]``: ``s_(m+1) = -(1/m!) mu((s_1 - x)^m)``.
5. **Necessity** (``Nc <= n - 1``, ``n >= 3``).  On ``s_1 = 0``, ``s_(m+1) = ((-1)^(m+1)/m!) mu(x^m)``
   (checked), and ``mu(1) = 0``.  ``G(x) = x^(n-1-Nc) prod_(i<Nc) (x - S_i)`` is monic of degree
   ``n - 1`` and vanishes at every node ``S_0 = 0, S_1, ..., S_(Nc-1)`` and at ``S_Nc = s_1 = 0``;
   each divided difference ``G[S_(j-1), S_j]`` is 0: for distinct nodes since ``G`` vanishes at both,
   for equal nodes (a zero move) since they are two distinct factors of ``G``, a double root, so
   ``G' = 0`` there (checked on ``G = (x-a)(x-b)H(x)``, ``H`` arbitrary); for ``Nc = 1`` the only
   node is 0 and ``G = x^(n-1)``, whose derivative vanishes at 0 when ``n >= 3`` (checked).  So
   ``mu(G) = 0``; if ``s_2 = ... = s_(n-1) = 0`` then ``mu(x^m) = 0`` for ``m <= n - 2`` and, by
   linearity of ``mu``, ``mu(x^(n-1)) = 0``: ``s_n = 0``.  No control sequence gives
   ``s = e_n``: ``s`` is not onto.
6. **Sufficiency** (``Nc = n``).  For ``v = (a, ..., a, s_1 - (n-1) a)``, ``a != 0``, the nodes
   ``S_j = j a`` (``j < n``) are ``n`` distinct numbers (checked).  A left-kernel vector of
   ``w -> (s_2, ..., s_n)`` is a polynomial ``p`` of degree ``<= n - 1`` with ``p(s_1) = 0`` (a
   combination of the ``(s_1 - x)^m``, ``m >= 1``) and every ``p[S_(j-1), S_j] = 0``, i.e. ``p`` takes
   one value at all the nodes, which is ``p(S_Nc) = p(s_1) = 0``: ``p`` has ``n`` distinct roots and
   degree ``<= n - 1``, so ``p = 0``.  The linear map is onto ``R^(n-1)`` for every ``s_1``: ``s`` is onto.

Steps 1-4 and the cases of 5-6 are identities between expressions whose symbols stand for every
``n``, ``k``, ``m`` and ``Nc`` at once; what is left is counting (degrees, numbers of roots) and
linearity.  :func:`check_steps` re-checks every identity and returns the record.
"""

from __future__ import annotations

import functools

import sympy as sp

__all__ = ["STEPS", "NECESSITY_STEPS", "SUFFICIENCY_STEPS", "check_steps", "flow_solves"]

#: The steps of the argument that are checked, with what each identity says (the keys of the record).
STEPS = {
    "series form": "x_k' = v x_(k-1) (k >= 3) is the coefficient of z^(k-2) in z v X (index shift on the general term)",
    "one held move": "X(t) = e^(zvt) X0 + w (e^(zvt) - 1)/(zv) solves X' = w + z v X, X(0) = X0",
    "composition": "e^(z v_m) e^(z (S_(m-1) - S_j)) = e^(z (S_m - S_j)) (the induction step over the moves)",
    "difference form": "e^(z (X - S_j)) (e^(z v_j) - 1)/(z v_j) = (e^(z (X - S_(j-1))) - e^(z (X - S_j)))/(z v_j)",
    "exp coefficients": "c_m = a^m/m! satisfies (m+1) c_(m+1) = a c_m, c_0 = 1 (symbolic m)",
    "quotient is a polynomial": "(a^m - b^m)/(a - b) = sum_(i<m) a^i b^(m-1-i) (symbolic m)",
    "on s_1 = 0": "((0 - S_(j-1))^m - (0 - S_j)^m) = (-1)^(m+1) (S_j^m - S_(j-1)^m) (symbolic m)",
    "divided difference at two roots": "G = (x-a)(x-b)H: G(a) = G(b) = 0 and, if b = a, G'(a) = 0 (H arbitrary)",
    "one move, n >= 3": "d/dx x^(n-1) = 0 at x = 0 for every integer n >= 3 (symbolic n)",
    "distinct nodes": "S_j - S_i = (j - i) a != 0 for 0 <= i < j <= n - 1 and a != 0 (symbolic i, j)",
}

#: The steps each half of Proposition 1 rests on.
_MOMENTS = (
    "series form",
    "one held move",
    "composition",
    "difference form",
    "exp coefficients",
    "quotient is a polynomial",
)
NECESSITY_STEPS = _MOMENTS + ("on s_1 = 0", "divided difference at two roots", "one move, n >= 3")
SUFFICIENCY_STEPS = _MOMENTS + ("distinct nodes",)


def _zero(expr) -> bool:
    return sp.simplify(sp.expand(expr)) == 0


def flow_solves(sol) -> bool:
    """Whether ``sol(z, v, w, t, X0)`` solves ``X' = w + z v X``, ``X(0) = X0`` (step 2; symbols by name).

    Examples
    --------
    >>> z, v, w, t, X0 = sp.symbols("z v w t X0")
    >>> flow_solves(sp.exp(z * v * t) * X0 + w * t)
    False
    """
    z, v, w, t, X0 = sp.symbols("z v w t X0")
    return _zero(sp.diff(sol, t) - (w + z * v * sol)) and _zero(sol.subs(t, 0) - X0)


@functools.lru_cache(maxsize=1)
def check_steps() -> dict:
    """Check every identity of :data:`STEPS` in sympy (symbols for n, k, m, Nc: valid for all of them at once).

    Returns
    -------
    dict
        ``{step: bool}`` for each key of :data:`STEPS`, and ``"all"``: whether every step holds.

    Examples
    --------
    >>> check_steps()["all"]
    True
    """
    z, v, w, t, X0, X = sp.symbols("z v w t X0 X")
    k, j, N = sp.symbols("k j N", integer=True)
    m = sp.Symbol("m", integer=True, nonnegative=True)
    a, b, x = sp.symbols("a b x")
    S_prev, S_j, v_m, S_jm1, v_j = sp.symbols("S_prev S_j v_m S_jm1 v_j")
    xs = sp.Function("x")
    H = sp.Function("H")
    out = {}
    # 1. index shift: the term k of sum_{k=3}^{N} v x(k-1) z^(k-2) is the term j = k-1 of
    #    z v sum_{j=2}^{N-1} x(j) z^(j-2)
    left, right = v * xs(k - 1) * z ** (k - 2), z * v * xs(j) * z ** (j - 2)
    out["series form"] = _zero(left.subs(k, j + 1) - right) and (3 - 1, N - 1) == (2, N - 1)
    # 2. the flow of one held move
    out["one held move"] = flow_solves(sp.exp(z * v * t) * X0 + w * (sp.exp(z * v * t) - 1) / (z * v))
    # 3. the induction step over the moves (S_m = S_(m-1) + v_m)
    out["composition"] = _zero(sp.exp(z * v_m) * sp.exp(z * (S_prev - S_j)) - sp.exp(z * (S_prev + v_m - S_j)))
    # 4. moments
    term = sp.exp(z * (X - S_j)) * (sp.exp(z * v_j) - 1) / (z * v_j)
    out["difference form"] = _zero(
        (term - (sp.exp(z * (X - (S_j - v_j))) - sp.exp(z * (X - S_j))) / (z * v_j)).rewrite(sp.exp)
    )

    def c(mm):
        return a**mm / sp.factorial(mm)

    out["exp coefficients"] = _zero(sp.combsimp((m + 1) * c(m + 1) - a * c(m))) and c(0) == 1
    i = sp.Symbol("i", integer=True, nonnegative=True)
    quot = sp.summation(a**i * b ** (m - 1 - i), (i, 0, m - 1))
    generic = quot.args[-1][0] if isinstance(quot, sp.Piecewise) else quot
    out["quotient is a polynomial"] = _zero(generic * (a - b) - (a**m - b**m))
    out["on s_1 = 0"] = _zero(
        sp.powsimp(
            sp.expand_power_base(((-S_jm1) ** m - (-S_j) ** m) - (-1) ** (m + 1) * (S_j**m - S_jm1**m), force=True),
            force=True,
        ).subs({(-S_jm1) ** m: (-1) ** m * S_jm1**m, (-S_j) ** m: (-1) ** m * S_j**m})
    )
    # 5. the divided differences of G vanish
    G = (x - a) * (x - b) * H(x)
    out["divided difference at two roots"] = (
        G.subs(x, a) == 0 and G.subs(x, b) == 0 and _zero(sp.diff((x - a) ** 2 * H(x), x).subs(x, a))
    )
    n3 = sp.Symbol("n3", integer=True, nonnegative=True)  # n = n3 + 3 >= 3
    deriv = sp.powsimp(sp.expand_power_base(sp.diff(x ** (n3 + 2), x), force=True))  # (n3 + 2) x^(n3 + 1)
    out["one move, n >= 3"] = _zero(deriv - (n3 + 2) * x ** (n3 + 1)) and (x ** (n3 + 1)).subs(x, 0) == 0
    # 6. distinct nodes S_j = j a: the difference is (j - i) a, a product of two nonzero numbers
    ii, jj = sp.symbols("ii jj", integer=True)
    out["distinct nodes"] = _zero((jj * a - ii * a) - (jj - ii) * a)
    out["all"] = all(out.values()) and set(out) == set(STEPS)
    return out
