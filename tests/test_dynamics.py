"""The numeric kernels against closed forms, energy, finite differences and each other.

The checks of inverse dynamics and the mass matrix run on both back ends (``jit``):
the numpy reference and, when numba is installed, the compiled kernels.
"""

import importlib.util
import math

import numpy as np
import pytest

import exolink as ex
from exolink import Chain, Link, Section, examples
from exolink.article import article_chain, walking_law

from .conftest import random_state
from .engines import pinocchio_model

G = 9.81
EPS = np.finfo(float).eps

BACKENDS = [
    pytest.param(False, id="numpy"),
    pytest.param(True, id="numba", marks=pytest.mark.skipif(
        importlib.util.find_spec("numba") is None, reason="numba is not installed")),
]


@pytest.fixture(params=BACKENDS)
def jit(request):
    """``jit=`` for the dynamics functions: each back end in turn."""
    return request.param


def _step(x, power=1 / 3):
    """A finite-difference step for ``x``: ``eps**power * max(1, |x|)`` (eps**(1/3) for
    central differences), elementwise."""
    return EPS**power * np.maximum(1.0, np.abs(x))


def _one_link_closed_form(link: Link, q, qd):
    """T and Pi of docs/conventions.md "Checks" (c_ij = l_ij / 2), written out independently."""
    s1, s2 = link.proximal, link.distal
    l11, l12, m11, m12 = s1.length, s2.length, s1.mass, s2.mass
    a, b, xi = q[..., 0], q[..., 1], q[..., 2]
    ad, bd, xid = qd[..., 0], qd[..., 1], qd[..., 2]
    inertia = s1.inertia + s2.inertia + m12 * (l11**2 + l11 * l12 + 2 * xi * l11 + xi * l12 + xi**2)
    T = (m12 * xid**2 + inertia * (bd**2 + ad**2 * np.sin(b) ** 2)) / 2
    Pi = G * (m11 * l11 / 2 + m12 * (l11 + xi + l12 / 2)) * np.sin(a) * np.sin(b)
    return T, Pi


def test_one_link_energies_match_model_md(rng):
    chain = examples.random(rng, 1, ("midpoint",))
    q, qd, _ = random_state(rng, chain, 50)
    T, Pi = _one_link_closed_form(chain.links[0], q, qd)
    np.testing.assert_allclose(ex.kinetic_energy(chain, q=q, qd=qd), T, rtol=1e-12)
    np.testing.assert_allclose(ex.potential_energy(chain, q=q), Pi, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("n", [1, 2, 3, 5])
def test_mass_matrix_times_qdd_plus_bias_is_inverse_dynamics(rng, n, jit):
    chain = examples.random(rng, n, ("axial",))
    q, qd, qdd = random_state(rng, chain, 20)
    M = ex.mass_matrix(chain, q=q, jit=jit)
    h = ex.bias_forces(chain, q=q, qd=qd, jit=jit)
    Q = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, jit=jit)
    scale = np.abs(Q).max(axis=-1, keepdims=True)
    assert np.all(np.abs(np.einsum("nij,nj->ni", M, qdd) + h - Q) <= 1e-12 * scale)


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_mass_matrix_is_the_hessian_of_kinetic_energy(rng, n, jit):
    """T is quadratic in qd, so M_ij = T(e_i + e_j) - T(e_i) - T(e_j) exactly."""
    chain = examples.random(rng, n, ("axial",))
    q, _, _ = random_state(rng, chain, 4)
    eye = np.eye(chain.dof)
    Ti = np.stack([ex.kinetic_energy(chain, q=q, qd=np.broadcast_to(e, q.shape)) for e in eye], -1)
    pairs = eye[:, None, :] + eye[None, :, :]
    Tij = ex.kinetic_energy(chain, q=q[:, None, None, :], qd=pairs[None])
    M_from_T = Tij - Ti[:, :, None] - Ti[:, None, :]
    M = ex.mass_matrix(chain, q=q, jit=jit)
    np.testing.assert_allclose(M, M_from_T, atol=1e-12 * np.abs(M).max())


@pytest.mark.parametrize("n", [1, 2, 4])
def test_gravity_is_the_gradient_of_potential_energy(rng, n, jit):
    chain = examples.random(rng, n, ("axial",))
    q, _, _ = random_state(rng, chain, 5)
    h = _step(q)
    grad = np.stack(
        [
            (ex.potential_energy(chain, q=q + h * e) - ex.potential_energy(chain, q=q - h * e))
            / (2 * h[:, k])
            for k, e in enumerate(np.eye(chain.dof))
        ],
        -1,
    )
    np.testing.assert_allclose(ex.gravity_forces(chain, q=q, jit=jit), grad, atol=1e-6)


@pytest.mark.parametrize("n", [1, 2, 3])
def test_lagrange_equations_by_finite_differences(rng, n, jit):
    """Q_k = d/dt dT/dqd_k - dT/dq_k + dPi/dq_k, every derivative by central differences."""
    chain = examples.random(rng, n, ("axial",))
    q, qd, qdd = random_state(rng, chain, 3)
    eye = np.eye(chain.dof)

    def dT_dqd(q_, qd_):
        eps = _step(qd_)
        return np.stack(
            [
                (
                    ex.kinetic_energy(chain, q=q_, qd=qd_ + eps * e)
                    - ex.kinetic_energy(chain, q=q_, qd=qd_ - eps * e)
                )
                / (2 * eps[:, k])
                for k, e in enumerate(eye)
            ],
            -1,
        )

    # d/dt of p(q(t), qd(t)) along q(t) = q + qd t + qdd t^2 / 2 at t = 0, by central
    # differences of dT_dqd, whose values carry a rounding error of about eps**(2/3):
    # the step that balances it against the truncation error is eps**(2/9).
    dt = EPS ** (2 / 9)
    eps = _step(q)
    ddt = (
        dT_dqd(q + qd * dt + qdd * dt**2 / 2, qd + qdd * dt)
        - dT_dqd(q - qd * dt + qdd * dt**2 / 2, qd - qdd * dt)
    ) / (2 * dt)
    dL_dq = np.stack(
        [
            (
                ex.kinetic_energy(chain, q=q + eps * e, qd=qd)
                - ex.potential_energy(chain, q=q + eps * e)
                - ex.kinetic_energy(chain, q=q - eps * e, qd=qd)
                + ex.potential_energy(chain, q=q - eps * e)
            )
            / (2 * eps[:, k])
            for k, e in enumerate(eye)
        ],
        -1,
    )
    Q = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, jit=jit)
    np.testing.assert_allclose(Q, ddt - dL_dq, atol=2e-5 * np.abs(Q).max())


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_mass_matrix_symmetric_psd_and_thin_link_nullity(rng, n, jit):
    for axial, nullity in ((False, n - 1), (True, 0)):
        chain = examples.random(rng, n, ("axial",) if axial else ())
        q, _, _ = random_state(rng, chain, 10)
        M = ex.mass_matrix(chain, q=q, jit=jit)
        np.testing.assert_allclose(M, M.transpose(0, 2, 1), atol=1e-14 * np.abs(M).max())
        eig = np.linalg.eigvalsh(M)
        top = eig[:, -1:]
        assert np.all(eig >= -1e-12 * top)
        zero = np.sum(eig < 1e-10 * top, axis=-1)
        assert np.all(zero == nullity), (axial, zero)


def test_thin_link_null_direction_carries_no_force(rng, jit):
    """Inverse dynamics is unaffected by the singularity: Q is orthogonal to the null space."""
    chain = examples.random(rng, 3, ())
    q, qd, qdd = random_state(rng, chain, 5)
    M = ex.mass_matrix(chain, q=q, jit=jit)
    w, v = np.linalg.eigh(M)
    null = v[:, :, :2]  # nullity n - 1 = 2
    for x in (ex.gravity_forces(chain, q=q, jit=jit), ex.bias_forces(chain, q=q, qd=qd, jit=jit)):
        assert np.abs(np.einsum("nk,nkj->nj", x, null)).max() < 1e-10 * np.abs(x).max()
    assert w[:, 2].min() > 1e-6


@pytest.mark.parametrize("n", [1, 2, 3])
def test_mdot_minus_2c_is_skew(rng, n, jit):
    """qd^T (Mdot - 2C) qd = 0, with C qd = h(q, qd) - g(q) and Mdot along qd."""
    chain = examples.random(rng, n, ("axial",))
    q, qd, _ = random_state(rng, chain, 8)
    eps = _step(np.abs(q).max(axis=-1))[:, None, None]
    Mdot = (ex.mass_matrix(chain, q=q + eps[..., 0] * qd, jit=jit)
            - ex.mass_matrix(chain, q=q - eps[..., 0] * qd, jit=jit)) / (
        2 * eps
    )
    Cqd = ex.bias_forces(chain, q=q, qd=qd, jit=jit) - ex.gravity_forces(chain, q=q, jit=jit)
    lhs = np.einsum("ni,nij,nj->n", qd, Mdot, qd)
    rhs = 2 * np.einsum("ni,ni->n", qd, Cqd)
    np.testing.assert_allclose(lhs, rhs, rtol=1e-6, atol=1e-8)


def test_power_balance_along_the_article_motion(jit):
    """dE/dt = sum_k Q_k qd_k along the walking law (E by a 5-point stencil in time)."""
    chain = article_chain()
    law = walking_law()
    t = np.linspace(0.01, 0.35, 35)
    h = EPS ** (1 / 5)  # a 5-point (fourth-order) stencil; |t| < 1
    energy = []
    for shift in (-2, -1, 1, 2):
        q, qd, _ = law.evaluate(t + shift * h)
        energy.append(ex.kinetic_energy(chain, q=q, qd=qd) + ex.potential_energy(chain, q=q))
    dE = (energy[0] - 8 * energy[1] + 8 * energy[2] - energy[3]) / (12 * h)
    q, qd, qdd = law.evaluate(t)
    power = np.sum(ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, jit=jit) * qd, axis=-1)
    np.testing.assert_allclose(dE, power, atol=1e-6 * np.abs(power).max())


def test_static_horizontal_thigh_on_vertical_shin_by_hand():
    """Link 1 vertical, link 2 horizontal forward: every torque from weights and levers.

    Lifting link 2 about either beta hinge raises its sections at the rates of their
    horizontal distances r from A_1, so M_beta_1 = M_beta_2 = g * sum(m r); the drive of
    link 1 carries everything above it, F_1 = g (m_12 + m_21 + m_22); F_2 is horizontal
    and carries nothing; alpha and gamma turn link 2 about horizontal or vertical axes
    through it and change no height.
    """
    shin = Section(length=0.2, mass=1.5, inertia=0.03, com=0.08)
    thigh_p = Section(length=0.25, mass=3.0, inertia=0.1, com=0.1)
    thigh_d = Section(length=0.15, mass=2.0, inertia=0.03, com=0.05)
    chain = Chain([Link(shin, shin), Link(thigh_p, thigh_d)])
    xi2 = 0.07
    q = np.array([math.pi / 2, math.pi / 2, 0.1, 0.0, math.pi / 2, 0.0, xi2])
    zero = np.zeros(7)
    lever = thigh_p.mass * 0.1 + thigh_d.mass * (0.25 + xi2 + 0.05)
    expected = [
        0.0,
        G * lever,
        G * (shin.mass + thigh_p.mass + thigh_d.mass),
        0.0,
        0.0,
        G * lever,
        0.0,
    ]
    np.testing.assert_allclose(
        ex.inverse_dynamics(chain, q=q, qd=zero, qdd=zero), expected, atol=1e-12
    )


def test_static_one_link_tilted_by_hand():
    """One link tilted by theta from the vertical in the sagittal plane, at rest."""
    s1 = Section(length=0.3, mass=2.0, inertia=0.08, com=0.12)
    s2 = Section(length=0.2, mass=1.0, inertia=0.02, com=0.1)
    chain = Chain([Link(s1, s2)])
    theta, xi = 0.4, 0.05
    q = np.array([math.pi / 2, math.pi / 2 + theta, xi])  # beta > pi/2 tilts backwards
    zero = np.zeros(3)
    # Height of a point at distance r: r cos(theta); raising beta lowers it:
    # dz/dbeta = -r sin(theta).
    weight_lever = 2.0 * 0.12 + 1.0 * (0.3 + xi + 0.1)
    expected = [0.0, -G * weight_lever * math.sin(theta), G * 1.0 * math.cos(theta)]
    np.testing.assert_allclose(
        ex.inverse_dynamics(chain, q=q, qd=zero, qdd=zero), expected, atol=1e-12
    )


def test_pendulum_closed_form():
    """A point-like bob on a rigid massless-drive link swinging in the sagittal plane."""
    bob = Section(length=0.1, mass=2.0, inertia=2.0 * 0.05**2, com=0.05)  # no own inertia
    rod = Section(length=0.1, mass=0.0, inertia=0.0)
    chain = Chain([Link(rod, bob)])
    xi, theta, thetad, thetadd = 0.3, 0.7, 1.3, -2.0
    r = 0.1 + xi + 0.05
    q = np.array([math.pi / 2, math.pi / 2 + theta, xi])
    qd = np.array([0.0, thetad, 0.0])
    qdd = np.array([0.0, thetadd, 0.0])
    Q = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd)
    # Polar coordinates: torque m r^2 thetadd - m g r sin(theta);
    # radial force -m r thetad^2 + m g cos(theta).
    np.testing.assert_allclose(
        Q,
        [
            0.0,
            2.0 * r * r * thetadd - 2.0 * G * r * math.sin(theta),
            -2.0 * r * thetad**2 + 2.0 * G * math.cos(theta),
        ],
        atol=1e-12,
    )


def test_batched_equals_per_sample(rng):
    chain = examples.random(rng, 3, ("axial",))
    q, qd, qdd = random_state(rng, chain, (3, 4))
    Q = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd)
    M = ex.mass_matrix(chain, q=q)
    assert Q.shape == (3, 4, chain.dof) and M.shape == (3, 4, chain.dof, chain.dof)
    for idx in np.ndindex(3, 4):
        np.testing.assert_array_equal(
            Q[idx], ex.inverse_dynamics(chain, q=q[idx], qd=qd[idx], qdd=qdd[idx])
        )
        np.testing.assert_allclose(M[idx], ex.mass_matrix(chain, q=q[idx]), rtol=1e-15, atol=1e-15)
        assert ex.kinetic_energy(chain, q=q[idx], qd=qd[idx]).shape == ()


def test_broadcast_of_state_arguments(rng):
    chain = examples.random(rng, 2, ("axial",))
    q, qd, qdd = random_state(rng, chain, 6)
    Q = ex.inverse_dynamics(chain, q=q[0], qd=qd, qdd=qdd[0])
    np.testing.assert_allclose(Q[2], ex.inverse_dynamics(chain, q=q[0], qd=qd[2], qdd=qdd[0]))


@pytest.mark.parametrize("jit", [True, False])
def test_one_states_q_with_a_batch_of_velocities_broadcasts(rng, jit, monkeypatch):
    """One state's ``q`` (1-D) with a batch of ``qd``: the numbers of ``q`` repeated, on
    every call after the chain's first (its one-state path then tries the 1-D arrays
    only); a batch that does not broadcast, or a non-finite entry, is named."""
    chain = article_chain()
    q, qd, qdd = random_state(rng, chain, 5)
    Q0 = ex.inverse_dynamics(chain, q=q[0], qd=qd[0], qdd=qdd[0], jit=jit)  # registers it
    for _ in range(2):
        Q = ex.inverse_dynamics(chain, q=q[0], qd=qd, qdd=qdd, jit=jit)
        np.testing.assert_array_equal(Q, ex.inverse_dynamics(
            chain, q=np.repeat(q[:1], 5, axis=0), qd=qd, qdd=qdd, jit=jit))
        np.testing.assert_array_equal(Q[0], Q0)
        np.testing.assert_array_equal(ex.bias_forces(chain, q=q[0], qd=qd, jit=jit),
                                      ex.bias_forces(chain, q=np.repeat(q[:1], 5, axis=0),
                                                     qd=qd, jit=jit))
    with pytest.raises(ValueError, match="do not broadcast"):
        ex.inverse_dynamics(chain, q=q[:2], qd=qd, qdd=qdd, jit=jit)
    if jit:  # the one-state kernel is not tried on the batch (numba took ~120 us, twice,
        from exolink import lean  # to refuse it)

        entry, tried = lean.STATES[id(chain)], []
        monkeypatch.setitem(lean.STATES, id(chain), (
            *entry[:2], lambda *a: tried.append(a) or entry[2](*a), *entry[3:]))
        ex.inverse_dynamics(chain, q=q[0], qd=qd, qdd=qdd)
        assert not tried
        np.testing.assert_array_equal(ex.inverse_dynamics(chain, q=q[0], qd=qd[0],
                                                          qdd=qdd[0]), Q0)
        assert len(tried) == 1
    qd[3, 2] = np.nan
    with pytest.raises(ValueError, match=r"qd is not finite at index \(3, 2\) \(xi_1\)"):
        ex.inverse_dynamics(chain, q=q[0], qd=qd, qdd=qdd, jit=jit)


@pytest.mark.parametrize(
    "bad, match",
    [
        (dict(q=np.zeros(6)), r"q has shape \(6,\); its last axis must have 7 entries"),
        (dict(q=[0.0] * 6 + [float("nan")]), r"q is not finite at index \(6,\) \(xi_2\): nan"),
        (dict(q="abc"), "q must be a real numeric array of shape \\(..., 7\\), not str"),
        (dict(q=np.zeros(7) + 1j), "q must be a real numeric array"),
    ],
)
def test_bad_state_arguments(bad, match):
    chain = article_chain()
    with pytest.raises(ValueError, match=match):
        ex.mass_matrix(chain, **bad)


def test_keyword_only_state():
    chain = article_chain()
    with pytest.raises(TypeError):
        ex.inverse_dynamics(chain, np.zeros(7), np.zeros(7), np.zeros(7))


def test_points_geometry(rng):
    chain = examples.random(rng, 2, ("axial",))
    q, _, _ = random_state(rng, chain, 4)
    p = ex.points(chain, q=q)
    xi = q[:, [2, 6]]
    for i, link in enumerate(chain.links, start=1):
        np.testing.assert_allclose(
            np.linalg.norm(p[f"B_{i}"] - p[f"A_{i - 1}"], axis=-1), link.proximal.length
        )
        np.testing.assert_allclose(np.linalg.norm(p[f"C_{i}"] - p[f"B_{i}"], axis=-1), xi[:, i - 1])
        np.testing.assert_allclose(
            np.linalg.norm(p[f"A_{i}"] - p[f"C_{i}"], axis=-1), link.distal.length
        )
    # Link 1's direction is e_1 = (cos b, sin b cos a, sin b sin a) (docs/conventions.md).
    a, b = q[:, 0], q[:, 1]
    e1 = np.stack([np.cos(b), np.sin(b) * np.cos(a), np.sin(b) * np.sin(a)], -1)
    np.testing.assert_allclose(
        p["A_1"] / np.linalg.norm(p["A_1"], axis=-1, keepdims=True), e1, atol=1e-14
    )


def test_straight_chain_is_vertical():
    chain = article_chain()
    q = np.array([math.pi / 2, math.pi / 2, 0.085, 0.3, math.pi / 2, math.pi / 2, 0.077])
    p = ex.points(chain, q=q)
    np.testing.assert_allclose(
        p["A_2"], [0.0, 0.0, 0.15 + 0.085 + 0.15 + 0.2 + 0.077 + 0.2], atol=1e-14
    )


def test_against_pinocchio(rng):
    pin = pytest.importorskip("pinocchio", reason="Pinocchio (pip install pin) is not installed")
    for n in (1, 2, 4):
        chain = examples.random(rng, n, ("axial",))
        model, to_pin = pinocchio_model(pin, chain)
        data = model.createData()
        q, qd, qdd = random_state(rng, chain, 5)
        Q = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd)
        M = ex.mass_matrix(chain, q=q)
        for k in range(5):
            qp, sign = to_pin(q[k])
            tau = pin.rnea(model, data, qp, sign * qd[k], sign * qdd[k]) * sign
            np.testing.assert_allclose(tau, Q[k], atol=1e-10 * np.abs(Q[k]).max())
            Mp = pin.crba(model, data, qp)
            Mp = np.triu(Mp) + np.triu(Mp, 1).T
            np.testing.assert_allclose(
                sign[:, None] * Mp * sign[None, :], M[k], atol=1e-10 * np.abs(M[k]).max()
            )



def test_attachment_points(rng):
    from exolink import Attachment

    s = Section(0.2, 1.0, 0.02)
    load = Attachment("distal", 3.0, position=(0.01, -0.02, 0.05), name="load")
    chain = Chain([Link(s, s, attachments=(load,))])
    q = np.array([1.2, 1.9, 0.08])
    p = ex.points(chain, q=q)
    W, r = ex.frame_poses(chain, q=q)
    np.testing.assert_allclose(r[2], p["C_1"])  # the xi joint's frame sits at C_1
    np.testing.assert_allclose(p["P_1_1"], p["C_1"] + W[2] @ np.array([0.01, -0.02, 0.05]))
    # Along the link, the z offset alone moves the point towards A_1.
    e = (p["A_1"] - p["C_1"]) / 0.2
    np.testing.assert_allclose((p["P_1_1"] - p["C_1"]) @ e, 0.05, atol=1e-15)
