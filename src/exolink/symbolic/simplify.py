"""Readable forms of symbolic entries: trigonometric polynomials with factored coefficients."""

from __future__ import annotations

import sympy as sp

__all__ = ["tidy"]


def _chop(e: sp.Expr) -> sp.Expr:
    floats = e.atoms(sp.Float)
    if not floats or not e.is_Add:
        return e
    scale = max(abs(float(f)) for f in floats)
    small = {f: 0 for f in floats if abs(float(f)) < 1e-13 * scale}
    return e.xreplace(small) if small else e


def tidy(e: sp.Expr) -> sp.Expr:
    """Readable form of an entry: a polynomial in sines and cosines.

    Each ``cos^2`` is replaced by ``1 - sin^2``, each coefficient collected by the
    masses ``m_ij`` and factored. With numbers (a chain), round-off left by
    cancellations (terms below ``1e-13`` of the entry's largest coefficient) is dropped.
    """
    e = _chop(sp.expand(e))
    squares = {p: (1 - sp.sin(p.base.args[0]) ** 2) ** (p.exp // 2) * p.base ** (p.exp % 2)
               for p in e.atoms(sp.Pow)
               if isinstance(p.base, sp.cos) and p.exp.is_Integer and p.exp >= 2}
    if squares:
        e = _chop(sp.expand(e.xreplace(squares)))
    masses = sorted((s for s in e.free_symbols if s.name.startswith("m_")), key=str)

    def coefficient(c: sp.Expr) -> sp.Expr:
        return sp.factor(c) if not masses else sp.collect(c, masses, func=sp.factor)

    trig = sorted(e.atoms(sp.sin, sp.cos), key=sp.default_sort_key)
    if e == 0 or not trig:
        return coefficient(e)
    poly = sp.Poly(e, *trig)
    return sp.Add(*[coefficient(c) * sp.Mul(*[t ** k for t, k in zip(trig, m, strict=True)])
                    for m, c in poly.terms()])
