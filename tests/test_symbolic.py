"""The symbolic equations against the recursive numeric kernels and closed forms."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import sympy as sp

import exolink
from exolink import Attachment, Chain, Link, Section
from exolink.symbolic import ARTICLE_MATRICES, derive, parameter_values

from ._symbolic_helpers import numeric, random_chain, random_states, symbolic


def _relative(a, b):
    """max |a - b| per state over max |b| of that state."""
    scale = np.abs(b).reshape(b.shape[0], -1).max(axis=1)
    return (np.abs(a - b).reshape(b.shape[0], -1).max(axis=1) / scale).max()


@pytest.mark.parametrize("n", [1, 2, 3, pytest.param(4, marks=pytest.mark.slow)])
def test_numeric_matches_kernels(n):
    chain, num = numeric(n, seed=10 + n)
    q, qd, qdd = random_states(chain.dof, seed=n)
    Q = exolink.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd)
    assert _relative(num.inverse_dynamics(q, qd, qdd), Q) < 1e-10
    M = exolink.mass_matrix(chain, q=q)
    assert _relative(num.mass_matrix(q), M) < 1e-10
    h = exolink.bias_forces(chain, q=q, qd=qd)
    assert _relative(num.bias(q, qd), h) < 1e-10


@pytest.mark.parametrize("n", [1, 2])
def test_christoffel_form_matches_kernels(n):
    chain, num = numeric(n, seed=20 + n, form="christoffel")
    q, qd, qdd = random_states(chain.dof, seed=5 + n)
    Q = exolink.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd)
    assert _relative(num.inverse_dynamics(q, qd, qdd), Q) < 1e-10


def test_numeric_is_batched_over_leading_axes():
    chain, num = numeric(2, seed=3)
    q, qd, qdd = random_states(chain.dof, seed=9, samples=12)
    Q = num.inverse_dynamics(q.reshape(3, 4, -1), qd.reshape(3, 4, -1), qdd.reshape(3, 4, -1))
    assert Q.shape == (3, 4, chain.dof)
    np.testing.assert_allclose(Q.reshape(12, -1), num.inverse_dynamics(q, qd, qdd), rtol=0, atol=0)
    assert num.mass_matrix(q[0]).shape == (chain.dof, chain.dof)


def test_energies_match_kernels():
    eqs = symbolic(3)
    chain = random_chain(3, seed=4)
    values = parameter_values(chain)
    q, qd, _ = random_states(chain.dof, seed=2, samples=3)
    T = sp.lambdify([eqs.q, eqs.qd, eqs.parameters], eqs.T)
    Pi = sp.lambdify([eqs.q, eqs.parameters], eqs.Pi)
    p = [values[s] for s in eqs.parameters]
    for k in range(3):
        assert np.isclose(T(q[k], qd[k], p), exolink.kinetic_energy(chain, q=q[k], qd=qd[k]),
                          rtol=1e-12, atol=0)
        assert np.isclose(Pi(q[k], p), exolink.potential_energy(chain, q=q[k]), rtol=1e-12,
                          atol=1e-14)


def test_one_link_energies_equal_model_checks():
    eqs = derive(1, cache=False, progress=False)
    s = {str(x): x for x in (*eqs.parameters, *eqs.q, *eqs.qd)}
    l11, l12, m11, m12 = s["l_11"], s["l_12"], s["m_11"], s["m_12"]
    I11, I12, g = s["I_11"], s["I_12"], s["g"]
    al, be, xi = eqs.q
    ald, bed, xid = eqs.qd
    # docs/conventions.md "Checks" (c_ij = l_ij / 2, thin rod J = 0).
    T_model = (m12 * xid**2 + (I11 + I12 + m12 * (l11**2 + l11 * l12 + 2 * xi * l11 + xi * l12
                                                  + xi**2)) * (bed**2 + ald**2 * sp.sin(be)**2)) / 2
    Pi_model = g * (m11 * l11 / 2 + m12 * (l11 + xi + l12 / 2)) * sp.sin(al) * sp.sin(be)
    rod = {s["c_11"]: l11 / 2, s["c_12"]: l12 / 2, s["J_11"]: 0, s["J_12"]: 0}
    assert sp.expand(eqs.T.subs(rod) - T_model) == 0
    assert sp.expand(eqs.Pi.subs(rod) - Pi_model) == 0
    # ... and the article's (1) with its beta counted from the horizontal.
    b = sp.Symbol("b")
    article = (m12 * xid**2 + (I11 + I12 + m12 * (l11**2 + l11 * l12 + 2 * xi * l11 + xi * l12
                                                  + xi**2)) * (ald**2 * sp.cos(b)**2 + bed**2)) / 2
    assert sp.expand(sp.expand_trig(article.subs(b, be - sp.pi / 2)) - T_model) == 0


@pytest.mark.slow
def test_mass_matrix_is_the_hessian_of_T():
    eqs = symbolic(2)
    values = parameter_values(random_chain(2, seed=7))
    q, _, _ = random_states(eqs.dof, seed=3, samples=1)
    point = {**values, **dict(zip(eqs.q, q[0], strict=True))}
    hessian = sp.hessian(eqs.T, eqs.qd)
    for a in range(eqs.dof):
        for c in range(a, eqs.dof):
            assert abs(float(hessian[a, c].subs(point) - eqs.M[a, c].subs(point))) < 1e-12


@pytest.mark.parametrize("n", [1, pytest.param(2, marks=pytest.mark.slow)])
def test_christoffel_form_equals_lagrange_with_sympy_diff(n):
    """M qdd + Gamma qd qd + g R = d/dt dT/dqd - dT/dq + dPi/dq, the right side by sympy.diff."""
    eqs = symbolic(n)
    chain, christoffel = numeric(n, seed=30 + n, form="christoffel")
    values = parameter_values(chain)
    q, qd, qdd = random_states(eqs.dof, seed=40 + n, samples=3)
    T, Pi = eqs.T.subs(values), eqs.Pi.subs(values)
    lagrange = []
    for k in range(eqs.dof):
        p = sp.diff(T, eqs.qd[k])
        dt = sum(sp.diff(p, x) * xd for x, xd in zip(eqs.q, eqs.qd, strict=True))
        dt += sum(sp.diff(p, xd) * xdd for xd, xdd in zip(eqs.qd, eqs.qdd, strict=True))
        lagrange.append(dt - sp.diff(T, eqs.q[k]) + sp.diff(Pi, eqs.q[k]))
    f_lagrange = sp.lambdify([eqs.q, eqs.qd, eqs.qdd], lagrange, cse=True)
    for s in range(3):
        a = christoffel.inverse_dynamics(q[s], qd[s], qdd[s])
        b = np.array(f_lagrange(q[s], qd[s], qdd[s]), dtype=float)
        assert np.abs(a - b).max() < 1e-10 * np.abs(b).max()


def test_chain_with_attachments_and_locks_matches_kernels():
    thin = Section(0.2, 1.5, 0.03, 0.001, 0.08)
    box = Attachment("distal", 0.7, (0.02, -0.01, 0.05), (0.003, 0.003, 0.002, 1e-4, 0, 2e-4))
    chain = Chain((Link(thin, Section(0.15, 1.0, 0.02), hinge="sagittal"),
                   Link(Section(0.25, 2.0, 0.06, 0.002), thin, hinge="universal",
                        fixed_xi=0.04, attachments=(box,))), g=9.7)
    eqs = derive(chain, cache=False, progress=False)
    assert eqs.coordinates == chain.coordinates and not eqs.parameters
    num = eqs.numeric()
    q, qd, qdd = random_states(chain.dof, seed=8)
    Q = exolink.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd)
    assert _relative(num.inverse_dynamics(q, qd, qdd), Q) < 1e-10
    assert _relative(num.mass_matrix(q), exolink.mass_matrix(chain, q=q)) < 1e-10


def _placeholders(eqs):
    """The equations with every entry of M, Gamma, R replaced by its own symbol."""
    n = eqs.dof
    M = sp.ImmutableMatrix(n, n, lambda a, c: sp.Symbol(f"M_{min(a, c)}_{max(a, c)}"))
    G = sp.ImmutableDenseNDimArray(
        [[[sp.Symbol(f"G_{k}_{min(i, j)}_{max(i, j)}") for j in range(n)] for i in range(n)]
         for k in range(n)])
    R = sp.ImmutableMatrix([sp.Symbol(f"R_{k}") for k in range(n)])
    return dataclasses.replace(eqs, M=M, Gamma=G, R=R)


def test_article_matrices_reassemble_the_equations():
    eqs = _placeholders(symbolic(2))
    blocks = eqs.article_matrices()
    kinds = {k: [i for i, c in enumerate(eqs.coordinates) if c.startswith(k + "_")]
             for k in ("alpha", "beta", "gamma", "xi")}
    for kappa, rows in kinds.items():
        for r, row in enumerate(rows):
            total = eqs.g * blocks[kappa]["R"][r]
            for name, pair in ARTICLE_MATRICES.items():
                block = blocks[kappa][name]
                if len(pair) == 1:
                    total += sum(block[r, c] * eqs.qdd[j] for c, j in enumerate(kinds[pair[0]]))
                else:
                    twice = 1 if pair[0] == pair[1] else 2
                    total += twice * sum(block[r, a, b] * eqs.qd[i] * eqs.qd[j]
                                         for a, i in enumerate(kinds[pair[0]])
                                         for b, j in enumerate(kinds[pair[1]]))
            assert sp.expand(total - eqs.lhs[row]) == 0


@pytest.mark.parametrize("n", [2, 3])
def test_xi_xi_block_absent_from_the_article_vanishes(n):
    """Lengths change no direction: d^2 r / dxi_i dxi_j = 0, so the article's (5) needs no
    xi-xi term. The entries are not simplified; evaluate them at a random point."""
    eqs = symbolic(n)
    values = parameter_values(random_chain(n, seed=1))
    p = [values[s] for s in eqs.parameters]
    q = np.linspace(0.3, 1.2, eqs.dof)
    scale = np.abs(sp.lambdify([eqs.q, eqs.parameters], list(eqs.M), cse=True)(q, p)).max()
    for blocks in eqs.article_matrices().values():
        S = sp.flatten(blocks["S"].tolist())
        assert np.abs(sp.lambdify([eqs.q, eqs.parameters], S, cse=True)(q, p)).max() < 1e-13 * scale


def test_bad_sources_are_rejected():
    for bad in (0, -2, 1.5, "2", True):
        with pytest.raises(ValueError, match="n_links|source"):
            derive(bad, cache=False)
    with pytest.raises(ValueError, match="chain"):
        symbolic(1).numeric()
    with pytest.raises(ValueError, match="links"):
        symbolic(1).numeric(random_chain(2, seed=0))
    with pytest.raises(ValueError, match="form"):
        symbolic(1).numeric(random_chain(1, seed=0), form="kane")
