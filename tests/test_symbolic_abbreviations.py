"""The per-link abbreviations of the rendered equations are exact rewritings."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from exolink.symbolic.abbreviations import abbreviate, definitions
from exolink.symbolic.simplify import tidy

from ._symbolic_helpers import simplified, symbolic


def _entries(eqs):
    return [e for e in (*eqs.M, *eqs.R, *sp.flatten(eqs.Gamma.tolist()), eqs.T, eqs.Pi) if e != 0]


def test_one_link_entries_rewrite_exactly():
    eqs = simplified(1)
    back = dict(definitions(1))
    for e in _entries(eqs):
        short = abbreviate(e, 1)
        assert not short.free_symbols & {sp.Symbol(n) for n in ("l_11", "I_11", "c_11")}
        # tidy: a polynomial in sines with cosines of degree <= 1, zero iff identically 0
        assert tidy(short.xreplace(back) - e) == 0


@pytest.mark.parametrize("n", [2])
def test_two_link_entries_rewrite_exactly_at_random_points(n):
    eqs = symbolic(n)  # unsimplified: the rewriting must hold for any form
    back = dict(definitions(n))
    rng = np.random.default_rng(5)
    symbols = sorted(set().union(*(e.free_symbols for e in _entries(eqs))), key=str)
    point = dict(zip(symbols, rng.uniform(0.2, 1.3, len(symbols)), strict=True))
    for e in _entries(eqs)[::7]:
        short = abbreviate(e, n).xreplace(back)
        assert abs(float(short.xreplace(point)) - float(e.xreplace(point))) < 1e-12 * (
            1 + abs(float(e.xreplace(point))))


def test_too_many_links_for_abbreviations():
    with pytest.raises(ValueError, match="n_links"):
        abbreviate(sp.Symbol("x"), 10)
