"""The claims of docs/errata.md: the article's printed (2)-(4) and (6) against the
derived one-link equations, in the article's angles."""

from __future__ import annotations

import pytest
import sympy as sp

from exolink.symbolic import derive


@pytest.fixture(scope="module")
def article():
    """Derived equations in the article's angles: beta_a = beta - pi/2 and
    alpha_a = pi/2 - alpha (or alpha_a = alpha), thin rods with c_ij = l_ij / 2."""
    eqs = derive(1, cache=False, progress=False)
    s = {str(x): x for x in (*eqs.parameters, *eqs.q, *eqs.qd, *eqs.qdd)}
    al, be, _ = eqs.q
    ald, bed, _ = eqs.qd
    aldd, bedd, _ = eqs.qdd
    a, b, ad, bd, add, bdd = sp.symbols("a b ad bd add bdd")
    rod = {s["c_11"]: s["l_11"] / 2, s["c_12"]: s["l_12"] / 2, s["J_11"]: 0, s["J_12"]: 0}

    def convert(alpha_from_complement: bool):
        if alpha_from_complement:
            amap, sign = {al: sp.pi / 2 - a, ald: -ad, aldd: -add}, -1
        else:
            amap, sign = {al: a, ald: ad, aldd: add}, 1
        sub = {be: b + sp.pi / 2, bed: bd, bedd: bdd, **amap}
        lhs = [sp.expand(sp.expand_trig(x.subs(rod).subs(sub))) for x in eqs.lhs]
        lhs[0] = sign * lhs[0]  # the alpha_a equation is sign times the alpha equation
        return lhs, sp.expand(sp.expand_trig(eqs.Pi.subs(rod).subs(sub)))

    return s, (a, b, ad, bd, add, bdd), convert


def _printed(s, v):
    l11, l12, m11, m12, I11, I12, g, xi, xid, xidd = (s[k] for k in (
        "l_11", "l_12", "m_11", "m_12", "I_11", "I_12", "g", "xi_1", "xidot_1", "xiddot_1"))
    a, b, ad, bd, add, bdd = v
    inner = m12 * ((2 * l11 + l12) * xi + (l11 + l12) * l11 + xi**2)
    K = I11 + I12 + inner
    mu = m11 * l11 / 2 + m12 * (l11 + l12 / 2 + xi)
    lever = m12 * (2 * l11 + l12 + 2 * xi)
    return {
        "2": I11 + I12 + inner * (add * sp.cos(b)**2 - 2 * ad * bd * sp.cos(b) * sp.sin(b))
        + lever * sp.cos(b)**2 * xid * ad + g * (m11 * l11 + lever) * sp.cos(b),
        "3": K * bdd + sp.cos(b) * sp.sin(b) * K * ad**2 + lever * xid * bd
        - g * mu * sp.cos(a) * sp.sin(b),
        "4": -lever * (ad**2 * sp.cos(b)**2 + bd**2) / 2 + g * m12 * sp.cos(a) * sp.cos(b)
        + m12 * xidd,
        "6": g * mu * sp.cos(a) * sp.sin(b),
        "2 corrected": K * (add * sp.cos(b)**2 - 2 * ad * bd * sp.cos(b) * sp.sin(b))
        + lever * sp.cos(b)**2 * xid * ad - g * mu * sp.sin(a) * sp.cos(b),
        "6 corrected": g * mu * sp.cos(a) * sp.cos(b),
        "3 corrected, alpha_a = alpha": K * bdd + sp.cos(b) * sp.sin(b) * K * ad**2
        + lever * xid * bd - g * mu * sp.sin(a) * sp.sin(b),
        "4 corrected, alpha_a = alpha": -lever * (ad**2 * sp.cos(b)**2 + bd**2) / 2
        + g * m12 * sp.sin(a) * sp.cos(b) + m12 * xidd,
        "2 corrected, alpha_a = alpha":
        K * (add * sp.cos(b)**2 - 2 * ad * bd * sp.cos(b) * sp.sin(b))
        + lever * sp.cos(b)**2 * xid * ad + g * mu * sp.cos(a) * sp.cos(b),
        "6 corrected, alpha_a = alpha": g * mu * sp.sin(a) * sp.cos(b),
    }


def _same(x, y):
    return sp.expand(x - y) == 0


def test_printed_3_and_4_hold_with_alpha_from_the_complement(article):
    s, v, convert = article
    lhs, _ = convert(True)
    p = _printed(s, v)
    assert _same(lhs[1], p["3"]) and _same(lhs[2], p["4"])


def test_printed_2_is_wrong_and_the_corrected_form_holds(article):
    s, v, convert = article
    lhs, _ = convert(True)
    p = _printed(s, v)
    assert not _same(lhs[0], p["2"])
    assert _same(lhs[0], p["2 corrected"])
    # The only defects: missing parentheses around the inertia, and the gravity term.
    g, m11, l11 = s["g"], s["m_11"], s["l_11"]
    a, b = v[0], v[1]
    with_parentheses = p["2"] - s["I_11"] - s["I_12"] + (s["I_11"] + s["I_12"]) * (
        v[4] * sp.cos(b)**2 - 2 * v[2] * v[3] * sp.cos(b) * sp.sin(b))
    mu = m11 * l11 / 2 + s["m_12"] * (l11 + s["l_12"] / 2 + s["xi_1"])
    gravity = -g * mu * sp.sin(a) * sp.cos(b) - 2 * g * mu * sp.cos(b)
    assert _same(lhs[0] - with_parentheses, gravity)


def test_printed_energy_6_has_the_wrong_factor_in_beta(article):
    s, v, convert = article
    _, Pi = convert(True)
    p = _printed(s, v)
    assert not _same(Pi, p["6"]) and _same(Pi, p["6 corrected"])


def test_with_alpha_as_printed_3_and_4_need_sin_alpha(article):
    s, v, convert = article
    lhs, Pi = convert(False)
    p = _printed(s, v)
    assert not _same(lhs[1], p["3"]) and not _same(lhs[2], p["4"])
    assert _same(lhs[0], p["2 corrected, alpha_a = alpha"])
    assert _same(Pi, p["6 corrected, alpha_a = alpha"])
    assert _same(lhs[1], p["3 corrected, alpha_a = alpha"])
    assert _same(lhs[2], p["4 corrected, alpha_a = alpha"])
