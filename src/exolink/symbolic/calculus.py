"""Differentiation of large shared expression trees, memoized per node.

SymPy's ``diff`` walks a tree without remembering shared subtrees, and the entries of
a mass matrix share most of theirs (the body Jacobians). `Differentiator` keeps one
memo per variable, so each distinct node is differentiated once. It knows the
functions the derivation produces: sums, products, integer powers, sines, cosines.
"""

from __future__ import annotations

import sympy as sp

__all__ = ["Differentiator"]


class Differentiator:
    """``d(expr, x)``: the derivative of ``expr`` with respect to the symbol ``x``;
    ``d.along(expr, rates)``: the directional derivative ``sum_s rates[s] d expr/ds``
    (with ``rates = {q: qd, qd: qdd}`` the total time derivative)."""

    def __init__(self) -> None:
        self._memo: dict[object, dict[sp.Basic, sp.Expr]] = {}

    def __call__(self, expr: sp.Expr, x: sp.Symbol) -> sp.Expr:
        return self._d(sp.sympify(expr), {x: sp.S.One}, self._memo.setdefault(x, {}))

    def along(self, expr: sp.Expr, rates: dict[sp.Symbol, sp.Expr]) -> sp.Expr:
        tag = tuple(sorted(rates.items(), key=str))
        return self._d(sp.sympify(expr), rates, self._memo.setdefault(tag, {}))

    def _d(self, e: sp.Expr, x: dict, memo: dict) -> sp.Expr:
        if e.is_Atom:
            return x.get(e, sp.S.Zero)
        hit = memo.get(e)
        if hit is not None:
            return hit
        if e.is_Add:
            out = sp.Add(*[self._d(a, x, memo) for a in e.args])
        elif e.is_Mul:
            args = e.args
            terms = []
            for i, a in enumerate(args):
                da = self._d(a, x, memo)
                if da != 0:
                    terms.append(sp.Mul(*args[:i], da, *args[i + 1:]))
            out = sp.Add(*terms)
        elif e.is_Pow and e.exp.is_Number:
            db = self._d(e.base, x, memo)
            out = sp.S.Zero if db == 0 else e.exp * e.base ** (e.exp - 1) * db
        elif isinstance(e, sp.sin):
            du = self._d(e.args[0], x, memo)
            out = sp.S.Zero if du == 0 else sp.cos(e.args[0]) * du
        elif isinstance(e, sp.cos):
            du = self._d(e.args[0], x, memo)
            out = sp.S.Zero if du == 0 else -sp.sin(e.args[0]) * du
        else:
            out = sp.Add(*[r * sp.diff(e, s) for s, r in x.items()])
        memo[e] = out
        return out
