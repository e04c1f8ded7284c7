"""Differentiation of large shared expression trees, memoized per node.

SymPy's ``diff`` walks a tree without remembering shared subtrees, and the entries of
a mass matrix share most of theirs (the body Jacobians). `Differentiator` keeps one
memo per variable, so each distinct node is differentiated once. It knows the
functions the derivation produces: sums, products, integer powers, sines, cosines.
"""

from __future__ import annotations

import sympy as sp

from .shared import post_order

__all__ = ["Differentiator"]


class Differentiator:
    """Derivatives, cached: partial ones and directional ones.

    ``d(expr, x)``: the derivative of ``expr`` with respect to the symbol ``x``;
    ``d.along(expr, rates)``: the directional derivative ``sum_s rates[s] d expr/ds``
    (with ``rates = {q: qd, qd: qdd}`` the total time derivative).
    """

    def __init__(self) -> None:
        self._memo: dict[object, dict[sp.Basic, sp.Expr]] = {}

    def __call__(self, expr: sp.Expr, x: sp.Symbol) -> sp.Expr:
        """The partial derivative of ``expr`` with respect to the symbol ``x``."""
        return self._d(sp.sympify(expr), {x: sp.S.One}, self._memo.setdefault(x, {}))

    def along(self, expr: sp.Expr, rates: dict[sp.Symbol, sp.Expr]) -> sp.Expr:
        """The directional derivative ``sum_s rates[s] d expr/ds`` of ``expr``."""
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


def gradient(expr: sp.Expr, wrt: tuple[sp.Symbol, ...]) -> list[sp.Expr]:
    """``[d expr / d s for s in wrt]`` by reverse accumulation over the expression graph.

    Every distinct node gets one adjoint (the derivative of ``expr`` with respect to
    it), built from its parents' adjoints, so the partial derivatives share their
    subexpressions: after elimination the code is far shorter than ``len(wrt)``
    separate forward derivatives.
    """
    order, _ = post_order([expr])  # children before parents: the root is last
    parts: dict[sp.Basic, list[sp.Expr]] = {order[-1]: [sp.S.One]}
    adjoint: dict[sp.Basic, sp.Expr] = {}
    for node in reversed(order):  # parents before children
        adj = sp.Add(*parts.pop(node, ()))
        adjoint[node] = adj
        if adj == 0 or node.is_Atom:
            continue
        args = node.args
        if node.is_Add:
            pieces = [(a, adj) for a in args]
        elif node.is_Mul:
            pieces = [(a, sp.Mul(adj, *args[:i], *args[i + 1:])) for i, a in enumerate(args)]
        elif node.is_Pow and node.exp.is_Number:
            pieces = [(node.base, adj * node.exp * node.base ** (node.exp - 1))]
        elif isinstance(node, sp.sin):
            pieces = [(args[0], adj * sp.cos(args[0]))]
        elif isinstance(node, sp.cos):
            pieces = [(args[0], -adj * sp.sin(args[0]))]
        else:
            raise ValueError(f"gradient: unsupported node {type(node).__name__}")
        for a, contribution in pieces:
            if not a.is_Number:
                parts.setdefault(a, []).append(contribution)
    return [adjoint.get(s, sp.S.Zero) for s in wrt]
