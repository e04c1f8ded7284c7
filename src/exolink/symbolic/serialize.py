"""Expressions to and from JSON-ready data, as a shared node table (no ``eval``).

An expression graph is stored once per distinct node: ``["S", name]`` a symbol,
``["I", "123"]`` an integer, ``["Q", p, q]`` a rational, ``["F", x]`` a float,
``["pi"]``, and ``[op, i, j, ...]`` with ``op`` in `OPS` and indices of earlier nodes.
Reading accepts only these; anything else is a `ValueError`. Rebuilt sums and products
keep the stored argument order, so they are identical to the originals.
"""

from __future__ import annotations

import sympy as sp

__all__ = ["Reader", "Writer"]

# Every stored expression is commutative (real symbols and functions of them); saying
# so spares SymPy from asking every argument again.
OPS = {
    "Add": lambda args: sp.Add._from_args(args, True),
    "Mul": lambda args: sp.Mul._from_args(args, True),
    "Pow": lambda args: sp.Pow(*args, evaluate=False),
    "sin": lambda args: sp.sin(*args, evaluate=False),
    "cos": lambda args: sp.cos(*args, evaluate=False),
}


class Writer:
    """Collects expressions into one node table; `add` returns an expression's index."""

    def __init__(self) -> None:
        self.nodes: list[list] = []
        self._index: dict[sp.Basic, int] = {}

    def add(self, e: sp.Basic) -> int:
        e = sp.sympify(e)
        hit = self._index.get(e)
        if hit is not None:
            return hit
        if e.is_Symbol:
            node = ["S", e.name]
        elif e.is_Integer:
            node = ["I", str(int(e))]
        elif e.is_Rational:
            node = ["Q", str(e.p), str(e.q)]
        elif e.is_Float:
            node = ["F", float(e)]
        elif e is sp.pi:
            node = ["pi"]
        else:
            op = type(e).__name__
            if op not in OPS:
                raise ValueError(f"cannot store an expression of type {op}")
            node = [op, *[self.add(a) for a in e.args]]
        self._index[e] = len(self.nodes)
        self.nodes.append(node)
        return self._index[e]


class Reader:
    """Rebuilds the expressions of a node table; ``reader[i]`` is node ``i``."""

    def __init__(self, nodes: list) -> None:
        if not isinstance(nodes, list):
            raise ValueError("node table must be a list")
        built: list[sp.Basic] = []
        for k, node in enumerate(nodes):
            if not isinstance(node, list) or not node or not isinstance(node[0], str):
                raise ValueError(f"node {k}: {node!r} is not a node")
            op, args = node[0], node[1:]
            if op == "S" and len(args) == 1 and isinstance(args[0], str):
                built.append(sp.Symbol(args[0]))
            elif op == "I" and len(args) == 1:
                built.append(sp.Integer(int(args[0])))
            elif op == "Q" and len(args) == 2:
                built.append(sp.Rational(int(args[0]), int(args[1])))
            elif op == "F" and len(args) == 1 and isinstance(args[0], float):
                built.append(sp.Float(args[0]))
            elif op == "pi" and not args:
                built.append(sp.pi)
            elif op in OPS and args and all(type(a) is int and 0 <= a < k for a in args):
                try:
                    built.append(OPS[op]([built[a] for a in args]))
                except (TypeError, ValueError):
                    raise ValueError(f"node {k}: {node!r} has the wrong arguments") from None
            else:
                raise ValueError(f"node {k}: {node!r} is not a valid node")
        self._built = built

    def __getitem__(self, i: int) -> sp.Basic:
        return self._built[i]
