"""Shared subexpressions of unsimplified equations, for printing.

Unsimplified entries are graphs: the body Jacobians are shared by many entries, and a
printer that writes each entry as a tree repeats them, exponentially in the number of
links (four links print to gigabytes). `share` names every subexpression that is used
more than once (sines, cosines and their powers of a single coordinate stay inline), in
one linear pass over the graph, so that the text grows like the graph does.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable

import sympy as sp

__all__ = ["share"]


def _inline(e: sp.Basic) -> bool:
    """Short enough to repeat: atoms, ``sin q``, ``cos q``, their powers, ``-x``."""
    if e.is_Atom:
        return True
    if isinstance(e, (sp.sin, sp.cos)) and e.args[0].is_Atom:
        return True
    if e.is_Pow and e.exp.is_Integer:
        return _inline(e.base)
    return e.is_Mul and len(e.args) == 2 and e.args[0].is_Number and _inline(e.args[1])


def post_order(roots: Iterable[sp.Basic]) -> tuple[list[sp.Basic], Counter]:
    """The distinct nodes of expression graphs, children before parents.

    Returns the nodes and, for each node, how often it stands as an argument of
    another (a node used more than once is a shared subexpression).
    """
    uses: Counter = Counter()
    order: list[sp.Basic] = []
    seen: set = set()
    for root in roots:
        stack = [(sp.sympify(root), False)]  # sympify of an expression, never of text
        while stack:
            node, done = stack.pop()
            if done:
                order.append(node)
                continue
            if node in seen:
                continue
            seen.add(node)
            stack.append((node, True))
            for a in node.args:
                uses[a] += 1
                if a not in seen:
                    stack.append((a, False))
    return order, uses


def share(exprs: list[sp.Expr], prefix: str = "x") -> tuple[list[tuple[sp.Symbol, sp.Expr]],
                                                           list[sp.Expr]]:
    """Name the subexpressions of ``exprs`` used more than once.

    Returns
    -------
    definitions : list of (Symbol, Expr)
        ``x_0 = ...``, ``x_1 = ...`` in an order where each uses only earlier ones.
    rewritten : list of Expr
        ``exprs`` in terms of them.
    """
    order, uses = post_order(exprs)
    new: dict[sp.Basic, sp.Expr] = {}
    definitions: list[tuple[sp.Symbol, sp.Expr]] = []
    for node in order:  # children before parents
        e = node if node.is_Atom else node.func(*[new[a] for a in node.args])
        if uses[node] > 1 and not _inline(node):
            name = sp.Symbol(f"{prefix}_{len(definitions)}")
            definitions.append((name, e))
            e = name
        new[node] = e
    return definitions, [new[sp.sympify(e)] for e in exprs]
