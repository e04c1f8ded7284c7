"""LaTeX, Markdown and JSON renderings of `Equations`.

Each equation is written term by term, one coefficient per line, grouped by
coordinate: the accelerations ``qdd_j`` (coefficients ``M_kj``), the velocity
products ``qd_i qd_j`` (coefficients ``Gamma_kij``, doubled for ``i != j``) and the
gravity term ``g R_k``; long coefficients are broken after every few terms.
"""

from __future__ import annotations

import json
from typing import TYPE_CHECKING

import sympy as sp

from .simplify import tidy
from .symbols import latex_names

if TYPE_CHECKING:
    from .equations import Equations

__all__ = ["json_text", "latex", "markdown"]

TERMS_PER_LINE = 3


def _tex(eqs, e: sp.Expr) -> str:
    return sp.latex(e, symbol_names=latex_names(eqs.coordinates))


def _coefficient_lines(eqs, coef: sp.Expr, factor: sp.Expr, first: bool) -> list[str]:
    """``+ (c_1 + c_2 + ...) factor`` over as many lines as it needs."""
    f = _tex(eqs, factor)
    if not coef.is_Add:
        sign, coef = ("-", -coef) if coef.could_extract_minus_sign() else ("+", coef)
        text = f"{_tex(eqs, coef)} \\, {f}" if coef != 1 else f
        return [f"- {text}" if sign == "-" else (text if first else f"+ {text}")]
    terms = coef.as_ordered_terms()
    chunks = [terms[i:i + TERMS_PER_LINE] for i in range(0, len(terms), TERMS_PER_LINE)]
    lines = []
    for n, chunk in enumerate(chunks):
        body = " ".join(_signed(eqs, t, first=(k == 0 and n == 0)) for k, t in enumerate(chunk))
        open_ = (r"\big(" if first else r"+ \big(") if n == 0 else r"\qquad "
        close = r"\big) \, " + f if n == len(chunks) - 1 else ""
        lines.append(f"{open_}{body}{close}")
    return lines


def _signed(eqs, term: sp.Expr, first: bool) -> str:
    if term.could_extract_minus_sign():
        return f"- {_tex(eqs, -term)}"
    return _tex(eqs, term) if first else f"+ {_tex(eqs, term)}"


class _Display:
    """What is printed: the entries of ``M``, ``Gamma``, ``R`` and the energies.

    Simplified equations with symbolic parameters: in the per-link abbreviations
    (`exolink.symbolic.abbreviations`, listed in ``definitions``). Unsimplified ones: in
    terms of their shared subexpressions (`exolink.symbolic.shared`, listed in
    ``subexpressions``), since printed as trees they grow exponentially with the links.
    """

    def __init__(self, eqs, *, abbreviations: bool = True):
        from .abbreviations import MAX_LINKS, abbreviate, definitions
        from .shared import share

        self.short = bool(abbreviations and eqs.simplified and eqs.parameters
                          and eqs.n_links <= MAX_LINKS)
        self.definitions = definitions(eqs.n_links) if self.short else []
        self.subexpressions: list[tuple[sp.Symbol, sp.Expr]] = []
        T, Pi = (tidy(eqs.T), tidy(eqs.Pi)) if eqs.simplified else (eqs.T, eqs.Pi)
        memo: dict = {}
        if not eqs.simplified:
            n = eqs.dof
            entries = [T, Pi, *eqs.R]
            entries += [eqs.M[a, c] for a in range(n) for c in range(a, n)]
            entries += [eqs.Gamma[k, i, j] for k in range(n) for i in range(n)
                        for j in range(i, n)]
            self.subexpressions, rewritten = share(entries)
            memo = dict(zip(entries, rewritten, strict=True))

        def show(e):
            if e == 0 or not (self.short or memo):
                return e
            if e not in memo:
                memo[e] = abbreviate(e, eqs.n_links)
            return memo[e]

        self.show = show
        self.T, self.Pi = show(T), show(Pi)


def _subexpression_lines(eqs, display: _Display) -> list[str]:
    return [f"{_tex(eqs, s)} &= {_tex(eqs, e)}" for s, e in display.subexpressions]


def _where(eqs, display: _Display, math: str) -> list[str]:
    if not display.definitions:
        return []
    items = [math.format(f"{_tex(eqs, s)} = {_tex(eqs, d)}") for s, d in display.definitions]
    return ["Abbreviations (per link; each a function of its $\\xi_i$): " + ", ".join(items) + "."]


def _equation(eqs, k: int, display: _Display) -> list[str]:
    """The lines of equation ``k`` for an ``aligned``/``align*`` block."""
    show = display.show
    pieces: list[tuple[sp.Expr, sp.Expr]] = []
    for j in range(eqs.dof):
        if eqs.M[k, j] != 0:
            pieces.append((show(eqs.M[k, j]), eqs.qdd[j]))
    for i in range(eqs.dof):
        for j in range(i, eqs.dof):
            c = eqs.Gamma[k, i, j]
            if c != 0:
                c = show(c)
                pieces.append((c if i == j else 2 * c, eqs.qd[i] * eqs.qd[j]))
    if eqs.R[k] != 0:
        pieces.append((show(eqs.R[k]), eqs.g))
    lines: list[str] = []
    for coef, factor in pieces:
        lines += _coefficient_lines(eqs, coef, factor, first=not lines)
    if not lines:
        lines = ["0"]
    lines[-1] += f" = {_tex(eqs, eqs.Q[k])}"
    return ["&" + line for line in lines]


def _broken(eqs, name: str, e: sp.Expr) -> str:
    r"""``name &= t_1 + t_2 + t_3 \\ &\quad + ...``: a long sum over several lines."""
    terms = e.as_ordered_terms() if e.is_Add else [e]
    chunks = [terms[i:i + TERMS_PER_LINE] for i in range(0, len(terms), TERMS_PER_LINE)]
    lines = [" ".join(_signed(eqs, t, first=(n == 0 and k == 0)) for k, t in enumerate(chunk))
             for n, chunk in enumerate(chunks)]
    return f"{name} &= " + " \\\\\n&\\quad ".join(lines)


def _heading(eqs) -> str:
    source = "symbolic parameters" if eqs.parameters else "the chain's numbers"
    return f"Equations of motion of a {eqs.n_links}-link chain ({source})"


def _coordinates_text(eqs, math: str) -> str:
    q = ", ".join(math.format(_tex(eqs, s)) for s in eqs.q)
    forces = ", ".join(math.format(_tex(eqs, s)) for s in eqs.Q)
    return f"Coordinates {q}; generalized forces {forces}."


def latex(eqs: Equations, *, document: bool = True) -> str:
    """LaTeX text: a complete ``article`` (amsmath only), or just its body."""
    display = _Display(eqs)
    T, Pi = display.T, display.Pi
    body = [
        rf"\section*{{{_heading(eqs)}}}",
        _coordinates_text(eqs, "${}$") + r" Lagrange's equations of the second kind,"
        r" $\frac{d}{dt}\frac{\partial T}{\partial \dot q_k} - \frac{\partial T}{\partial q_k}"
        r" + \frac{\partial \Pi}{\partial q_k} = Q_k$, in the form"
        r" $\sum_j M_{kj}\ddot q_j + \sum_{i,j}\Gamma_{kij}\dot q_i\dot q_j + g R_k = Q_k$.",
        *[line + "\n" for line in _where(eqs, display, "${}$")],
    ]
    if display.subexpressions:
        body += [r"\subsection*{Shared subexpressions}", r"\begin{align*}",
                 " \\\\\n".join(_subexpression_lines(eqs, display)), r"\end{align*}"]
    body += [
        r"\subsection*{Energies}",
        r"\begin{align*}",
        _broken(eqs, "T", T) + " \\\\",
        _broken(eqs, r"\Pi", Pi),
        r"\end{align*}",
        r"\subsection*{Equations}",
    ]
    for k in range(eqs.dof):
        body += [r"\begin{align*}", " \\\\\n".join(_equation(eqs, k, display)),
                 r"\end{align*}"]
    text = "\n".join(body) + "\n"
    if not document:
        return text
    return ("\\documentclass[10pt]{article}\n\\usepackage{amsmath}\n\\allowdisplaybreaks\n"
            "\\setlength{\\textwidth}{6.5in}\\setlength{\\oddsidemargin}{0in}\n"
            "\\begin{document}\n" + text + "\\end{document}\n")


def markdown(eqs: Equations) -> str:
    r"""Markdown text with ``$...$`` and ``$$\begin{aligned}...$$`` mathematics."""
    display = _Display(eqs)
    T, Pi = display.T, display.Pi
    out = [
        f"## {_heading(eqs)}",
        "",
        _coordinates_text(eqs, "${}$"),
        "",
        *[line + "\n" for line in _where(eqs, display, "${}$")],
    ]
    if display.subexpressions:
        out += ["### Shared subexpressions", "", "$$\\begin{aligned}",
                " \\\\\n".join(_subexpression_lines(eqs, display)), "\\end{aligned}$$", ""]
    out += [
        "### Energies",
        "",
        "$$\\begin{aligned}", _broken(eqs, "T", T), "\\end{aligned}$$",
        "",
        "$$\\begin{aligned}", _broken(eqs, r"\Pi", Pi), "\\end{aligned}$$",
        "",
        "### Equations",
        "",
    ]
    for k in range(eqs.dof):
        out += [f"Equation of ${_tex(eqs, eqs.q[k])}$:", "",
                "$$\\begin{aligned}", " \\\\\n".join(_equation(eqs, k, display)),
                "\\end{aligned}$$", ""]
    return "\n".join(out)


def json_text(eqs: Equations) -> str:
    """JSON: names and every nonzero expression as SymPy text (``sympy.sstr``).

    Unsimplified equations are written in terms of ``"subexpressions"`` (``x_k``, each
    using only earlier ones), as the LaTeX and Markdown are.
    """
    n = eqs.dof
    display = _Display(eqs, abbreviations=False)  # the section parameters, for machines
    show = display.show

    def text(e):
        return sp.sstr(show(e))

    data = {
        "n_links": eqs.n_links,
        "coordinates": list(eqs.coordinates),
        "velocities": [str(s) for s in eqs.qd],
        "accelerations": [str(s) for s in eqs.qdd],
        "forces": [str(s) for s in eqs.Q],
        "parameters": [str(s) for s in eqs.parameters],
        "g": sp.sstr(eqs.g),
        "simplified": eqs.simplified,
        "subexpressions": [[str(s), sp.sstr(e)] for s, e in display.subexpressions],
        "T": text(eqs.T),
        "Pi": text(eqs.Pi),
        "M": [[text(eqs.M[a, c]) for c in range(n)] for a in range(n)],
        "Gamma": {f"{eqs.coordinates[k]},{eqs.coordinates[i]},{eqs.coordinates[j]}":
                  text(eqs.Gamma[k, i, j])
                  for k in range(n) for i in range(n) for j in range(i, n)
                  if eqs.Gamma[k, i, j] != 0},
        "R": [text(r) for r in eqs.R],
        "equation_form": "sum_j M[k][j] qdd_j + sum_ij Gamma[k,i,j] qd_i qd_j + g R[k] = Q_k",
    }
    return json.dumps(data, indent=1) + "\n"
