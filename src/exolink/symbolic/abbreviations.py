"""Per-link abbreviations that make simplified equations short enough to read.

For link ``i`` (all lengths from ``A_{i-1}``, every quantity a function of ``xi_i``):

    m_i      = m_i1 + m_i2                               mass of the link [kg]
    L_i      = l_i1 + xi_i + l_i2                        length A_{i-1}A_i [m]
    lambda_i = l_i1 + xi_i                               A_{i-1}C_i [m]
    d_i      = lambda_i + c_i2                           to the distal centre of mass [m]
    mu_i     = m_i1 c_i1 + m_i2 d_i                      first moment [kg*m]
    Theta_i  = I_i1 + I_i2 + m_i2 lambda_i (lambda_i + 2 c_i2)
                                                         transverse inertia [kg*m^2]
    J_i      = J_i1 + J_i2                               axial inertia [kg*m^2]

`abbreviate` rewrites an expression in the section parameters in terms of these by
eliminating ``l_i1, l_i2, c_i2, m_i1, c_i1, I_i1, J_i1`` (exactly: every original
parameter is a function of the abbreviations and ``m_i2, I_i2, J_i2, xi_i``), then
simplifies with `exolink.symbolic.simplify.tidy`; where the equations depend on the link
only through these aggregates, the rest cancels. For display only: the `Equations`
keep the section parameters (the abbreviations hide their dependence on ``xi_i``).
"""

from __future__ import annotations

import sympy as sp

from ..errors import ArgumentError
from .simplify import tidy
from .symbols import parameter

__all__ = ["abbreviate", "definitions"]

#: Above this, ``m_i`` would clash with the section parameters ``m_i1`` ... of link ``1i``.
MAX_LINKS = 9


def _names(i: int) -> dict[str, sp.Symbol]:
    return {k: sp.Symbol(f"{k}_{i}") for k in ("m", "L", "lambda", "d", "mu", "Theta", "J")}


def definitions(n_links: int) -> list[tuple[sp.Symbol, sp.Expr]]:
    """``(symbol, definition in section parameters)`` of every abbreviation, link by link."""
    out = []
    for i in range(1, n_links + 1):
        a = _names(i)

        def p(kind, j, i=i):
            return parameter(kind, i, j)

        xi = sp.Symbol(f"xi_{i}")
        lam = p("l", 1) + xi
        d = lam + p("c", 2)
        out += [
            (a["m"], p("m", 1) + p("m", 2)),
            (a["L"], lam + p("l", 2)),
            (a["lambda"], lam),
            (a["d"], d),
            (a["mu"], p("m", 1) * p("c", 1) + p("m", 2) * d),
            (a["Theta"], p("I", 1) + p("I", 2) + p("m", 2) * lam * (lam + 2 * p("c", 2))),
            (a["J"], p("J", 1) + p("J", 2)),
        ]
    return out


def _elimination(n_links: int) -> dict[sp.Symbol, sp.Expr]:
    out: dict[sp.Symbol, sp.Expr] = {}
    for i in range(1, n_links + 1):
        a = _names(i)

        def p(kind, j, i=i):
            return parameter(kind, i, j)

        xi, m2 = sp.Symbol(f"xi_{i}"), p("m", 2)
        lam, d = a["lambda"], a["d"]
        out |= {
            p("l", 1): lam - xi,
            p("l", 2): a["L"] - lam,
            p("c", 2): d - lam,
            p("m", 1): a["m"] - m2,
            # c_i1 only ever appears as m_i1 c_i1, so the denominator cancels.
            p("c", 1): (a["mu"] - m2 * d) / (a["m"] - m2),
            p("I", 1): a["Theta"] - p("I", 2) - m2 * lam * (2 * d - lam),
            p("J", 1): a["J"] - p("J", 2),
        }
    return out


def abbreviate(e: sp.Expr, n_links: int) -> sp.Expr:
    """``e`` in terms of the abbreviations (see the module docstring), simplified."""
    if n_links > MAX_LINKS:
        raise ArgumentError(f"n_links = {n_links} (abbreviations only up to {MAX_LINKS} links)")
    return tidy(sp.expand(e.xreplace(_elimination(n_links))))
