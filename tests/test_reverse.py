"""The same leg from both ends (issue 12): the article's leg from the ankle and from the
hip give the same hinge torques and drive forces after the mapping of `exolink.reverse`;
the mapping itself (hinge positions, round trip, rates by finite differences, the
sagittal hand case, what is refused)."""

import math

import numpy as np
import pytest

import exolink as ex
from exolink import article, examples
from exolink.kinematics import points
from exolink.model import Hinge
from exolink.reverse import (
    ankle_load,
    reverse_coordinates,
    reverse_forces,
    reverse_motion,
    reversed_chain,
)

JITS = [False, True]
T = np.linspace(0.0, article.T_K, 73)


def _mixed():
    """Four links: universal A_0, spherical, sagittal, spherical; a held drive; sections
    with their centres of mass off the middle and axial inertia."""
    def sec(length, mass, inertia, com):
        return ex.Section(length=length, mass=mass, inertia=inertia, axial_inertia=2e-3,
                          com=com)
    return ex.Chain((
        ex.Link(sec(0.15, 1.4, 0.012, 0.06), sec(0.2, 1.6, 0.03, 0.12)),
        ex.Link(sec(0.2, 4.0, 0.06, 0.09), sec(0.18, 3.0, 0.04, 0.07)),
        ex.Link(sec(0.1, 1.0, 0.005, 0.05), sec(0.12, 0.8, 0.006, 0.04), hinge=Hinge.SAGITTAL,
                fixed_xi=0.05),
        ex.Link(sec(0.25, 6.0, 0.15, 0.1), sec(0.1, 2.0, 0.008, 0.05)),
    ))


def _sines(chain, t, seed=3):
    """q = q0 + A sin(w t + phi) per coordinate, with exact derivatives."""
    rng = np.random.default_rng(seed)
    d = chain.dof
    q0 = np.array([0.08 if c.startswith("xi") else (0.2 if c.startswith("gamma") else 1.5)
                   for c in chain.coordinates]) + rng.uniform(-0.1, 0.1, d)
    amp = np.array([0.02 if c.startswith("xi") else 0.3 for c in chain.coordinates])
    w, phi = rng.uniform(2.0, 9.0, d), rng.uniform(0.0, 6.0, d)
    s, c = np.sin(np.outer(t, w) + phi), np.cos(np.outer(t, w) + phi)
    return q0 + amp * s, amp * w * c, -amp * w * w * s


def _both_ends(chain, q, qd, qdd, jit, hip=(math.pi / 2, math.pi / 2)):
    Q = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, jit=jit)
    rm = reverse_motion(chain, q=q, qd=qd, qdd=qdd, hip=hip)
    load = ankle_load(chain, q=q, qd=qd, qdd=qdd)
    Q2 = ex.inverse_dynamics(rm.chain, q=rm.q, qd=rm.qd, qdd=rm.qdd, loads=[load],
                             base=rm.base, jit=jit)
    react = ex.base_reaction(rm.chain, q=rm.q, qd=rm.qd, qdd=rm.qdd, loads=[load],
                             base=rm.base, jit=jit)
    return Q, Q2, reverse_forces(chain, q=q, Q=Q), react


@pytest.mark.parametrize("jit", JITS)
def test_the_article_leg_from_the_ankle_and_from_the_hip(jit):
    chain = examples.article()
    q, qd, qdd = article.walking_law().evaluate(T)
    Q, Q2, mapped, react = _both_ends(chain, q, qd, qdd, jit)
    rev = reversed_chain(chain)
    assert rev.forces == chain.forces  # the same names, other links
    scale = np.abs(Q).max()
    assert scale > 100.0
    assert np.abs(Q2 - mapped).max() < 1e-9 * scale
    # the drives exchange their links and keep their forces
    np.testing.assert_allclose(Q2[:, rev.forces.index("F_1")], Q[:, chain.forces.index("F_2")],
                               rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(Q2[:, rev.forces.index("F_2")], Q[:, chain.forces.index("F_1")],
                               rtol=0, atol=1e-9 * scale)
    # the hip is the original's free end: the new base carries nothing, its hinge no torque
    assert np.abs(Q2[:, :2]).max() < 1e-9 * scale
    assert np.abs(react).max() < 1e-9 * scale
    # the knee torque is the same power through the knee
    k, k2 = [3, 4, 5], [3, 4, 5]
    rm = reverse_motion(chain, q=q, qd=qd, qdd=qdd)
    np.testing.assert_allclose(np.einsum("ni,ni->n", Q2[:, k2], rm.qd[:, k2]),
                               np.einsum("ni,ni->n", Q[:, k], qd[:, k]), rtol=0,
                               atol=1e-9 * scale)


@pytest.mark.parametrize("jit", JITS)
def test_a_mixed_chain_with_a_turned_hip_from_both_ends(jit):
    chain = _mixed()
    q, qd, qdd = _sines(chain, np.linspace(0.0, 1.0, 41))
    Q, Q2, mapped, react = _both_ends(chain, q, qd, qdd, jit, hip=(1.3, 1.9))
    scale = np.abs(Q).max()
    assert np.abs(Q2 - mapped).max() < 1e-9 * scale
    assert np.abs(react).max() < 1e-9 * scale


@pytest.mark.parametrize("make", [examples.article, _mixed, examples.sagittal])
def test_every_point_is_where_it_was(make):
    chain = make()
    q, qd, qdd = _sines(chain, np.linspace(0.0, 1.0, 17))
    rm = reverse_motion(chain, q=q, qd=qd, qdd=qdd)
    n = chain.n_links
    here, there = points(chain, q=q), points(rm.chain, q=rm.q)
    R, p = rm.base.rotation, rm.base.position

    def world(name):
        return p + np.einsum("nij,nj->ni", R, there[name])

    for i in range(n + 1):
        np.testing.assert_allclose(world(f"A_{n - i}"), here[f"A_{i}"], rtol=0, atol=1e-14)
    for i in range(1, n + 1):
        k = n + 1 - i
        np.testing.assert_allclose(world(f"B_{k}"), here[f"C_{i}"], rtol=0, atol=1e-14)
        np.testing.assert_allclose(world(f"C_{k}"), here[f"B_{i}"], rtol=0, atol=1e-14)
        np.testing.assert_allclose(world(f"G_{k}1"), here[f"G_{i}2"], rtol=0, atol=1e-14)
        np.testing.assert_allclose(world(f"G_{k}2"), here[f"G_{i}1"], rtol=0, atol=1e-14)


def _wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


@pytest.mark.parametrize("make", [examples.article, _mixed, examples.sagittal])
def test_round_trip(make):
    chain = make()
    q, _, _ = _sines(chain, np.linspace(0.0, 1.0, 25))
    twice = reversed_chain(reversed_chain(chain))
    assert twice.coordinates == chain.coordinates
    for a, b in zip(twice.links, chain.links, strict=True):
        for part in ("proximal", "distal"):
            x, y = getattr(a, part), getattr(b, part)
            assert x.length == y.length and x.mass == y.mass
            assert x.inertia == pytest.approx(y.inertia, rel=1e-14)
            assert x.com_distance == pytest.approx(y.com_distance, rel=1e-14)
    q1 = reverse_coordinates(chain, q)
    # back, with the first hinge of the original as the hip of the second reversal
    out = np.empty_like(q)
    for s in range(len(q)):
        a1 = q[s, chain.coordinates.index("alpha_1")] if "alpha_1" in chain.coordinates \
            else math.pi / 2
        b1 = q[s, chain.coordinates.index("beta_1")]
        out[s] = reverse_coordinates(reversed_chain(chain), q1[s], hip=(a1, b1))
    np.testing.assert_allclose(_wrap(out - q), 0.0, rtol=0, atol=1e-13)


@pytest.mark.parametrize("make", [examples.article, _mixed])
def test_rates_are_the_derivatives_of_the_angles(make):
    chain = make()
    t, h = np.linspace(0.05, 0.95, 19), 1e-5

    def angles(t):
        q, qd, qdd = _sines(chain, t)
        return reverse_motion(chain, q=q, qd=qd, qdd=qdd)

    rm = angles(t)
    a, b = angles(t + h), angles(t - h)
    np.testing.assert_allclose(_wrap(a.q - b.q) / (2 * h), rm.qd, rtol=0, atol=1e-7)
    np.testing.assert_allclose((a.qd - b.qd) / (2 * h), rm.qdd, rtol=0, atol=1e-5)
    # the base's motion too
    np.testing.assert_allclose((a.base.position - b.base.position) / (2 * h), rm.base.velocity,
                               rtol=0, atol=1e-8)
    np.testing.assert_allclose((a.base.velocity - b.base.velocity) / (2 * h),
                               rm.base.acceleration, rtol=0, atol=1e-6)
    dR = (a.base.rotation - b.base.rotation) / (2 * h)
    w = np.einsum("nij,nkj->nik", dR, rm.base.rotation)  # [omega]x
    np.testing.assert_allclose(np.stack([w[:, 2, 1], w[:, 0, 2], w[:, 1, 0]], -1),
                               rm.base.angular_velocity, rtol=0, atol=1e-8)


def test_sagittal_hinges_keep_their_angle():
    """By hand: S Ry(b)^T S = Ry(b) with S = Rx(pi), so beta'_2 = beta_2; the drives swap."""
    chain = examples.sagittal()
    q = np.array([1.7, 0.06, 2.2, 0.09])  # beta_1, xi_1, beta_2, xi_2
    rev = reversed_chain(chain)
    assert rev.coordinates == ("beta_1", "xi_1", "beta_2", "xi_2")
    np.testing.assert_allclose(reverse_coordinates(chain, q), [np.pi / 2, 0.09, 2.2, 0.06],
                               rtol=0, atol=1e-15)


def test_sections_seen_from_the_other_end():
    s = ex.Section(length=0.2, mass=4.0, inertia=0.06, com=0.08)
    chain = ex.Chain((ex.Link(s, examples.shin()),))
    link = reversed_chain(chain).links[0]
    assert link.distal.com_distance == pytest.approx(0.12)
    # about the centre of mass: 0.06 - 4 * 0.08^2 = 0.0344; moved to the other end
    assert link.distal.inertia == pytest.approx(0.0344 + 4.0 * 0.12 ** 2)
    assert link.proximal.length == examples.shin().length


def test_what_cannot_be_reversed_is_refused():
    with pytest.raises(ex.ModelError, match="universal"):
        reversed_chain(ex.Chain((ex.Link(examples.shin(), examples.shin()),
                                 ex.Link(examples.thigh(), examples.thigh(),
                                         hinge=Hinge.UNIVERSAL))))
    with pytest.raises(ex.ModelError, match="attachments"):
        reversed_chain(examples.attachments())
