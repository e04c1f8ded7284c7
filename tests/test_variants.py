"""Hinge and link variants and attachments (issue 5, docs/variants.md).

Every variant is checked against the full 3-D chain with the locked coordinates held
(inverse dynamics restricted to the free coordinates, mass matrix = the sub-block),
against Pinocchio's own reduction of the full model (built from the links, attachments
as separate bodies, the held values taken from the docs), and against closed forms
derived by hand: the planar double pendulum for sagittal hinges with fixed links, the
static torque of a point mass, and the moments of inertia of a rigid attachment about
the hinge axes.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from exolink import Attachment, Chain, Link, Section, inverse_dynamics, mass_matrix
from exolink.dynamics import kinetic_energy, potential_energy


def section(rng, *, axial=True):
    length = rng.uniform(0.05, 0.4)
    mass = rng.uniform(0.3, 5.0)
    com = rng.uniform(0.1, 0.9) * length
    transverse = rng.uniform(0.001, 0.05)  # about the centre of mass
    return Section(length=length, mass=mass, inertia=mass * com**2 + transverse,
                   axial_inertia=rng.uniform(0.05, 1.0) * 2 * transverse if axial else 0.0,
                   com=com)


def payload(rng, part):
    a = rng.normal(size=(3, 3))
    spread = 0.02 * (a @ a.T)  # second moment of the mass distribution [kg*m^2]
    inertia = np.trace(spread) * np.eye(3) - spread  # a physical inertia tensor
    return Attachment(part, mass=rng.uniform(0.5, 20.0), position=tuple(rng.normal(0, 0.1, 3)),
                      inertia=(inertia[0, 0], inertia[1, 1], inertia[2, 2],
                               inertia[0, 1], inertia[0, 2], inertia[1, 2]), name="load")


def full_of(chain: Chain) -> Chain:
    """The full 3-D chain of the same bodies: default hinges, every link variable."""
    return dataclasses.replace(chain, links=tuple(
        dataclasses.replace(k, hinge=None, fixed_xi=None) for k in chain.links))


def held_state(chain: Chain, full: Chain, q, qd, qdd):
    """The full chain's state with the variant's locked coordinates held."""
    shape = q.shape[:-1] + (full.dof,)
    qf, qdf, qddf = np.zeros(shape), np.zeros(shape), np.zeros(shape)
    for k, name in enumerate(full.coordinates):
        if name in chain.locked:
            qf[..., k] = chain.locked[name]
        else:
            j = chain.coordinates.index(name)
            qf[..., k], qdf[..., k], qddf[..., k] = q[..., j], qd[..., j], qdd[..., j]
    return qf, qdf, qddf


def random_state(rng, chain, size):
    q = rng.uniform(0.4, 2.7, (size, chain.dof))
    for k, name in enumerate(chain.coordinates):
        if name.startswith("xi_"):
            q[:, k] = rng.uniform(0.02, 0.2, size)
        elif name.startswith("gamma_"):
            q[:, k] = rng.uniform(-1.5, 1.5, size)
    return q, rng.normal(0, 1.5, (size, chain.dof)), rng.normal(0, 5.0, (size, chain.dof))


VARIANTS = {
    # name: per link (hinge, fixed_xi or None, attachment sections)
    "universal at A_1": [(None, None, ()), ("universal", None, ())],
    "sagittal at A_0": [("sagittal", None, ()), (None, None, ())],
    "sagittal everywhere": [("sagittal", None, ()), ("sagittal", None, ()), ("sagittal", None, ())],
    "fixed links": [(None, 0.07, ()), (None, 0.0, ()), (None, 0.12, ())],
    "mixed, with payloads": [("sagittal", 0.05, ("distal",)), ("spherical", None, ("proximal",)),
                             ("universal", 0.1, ("distal", "distal")), ("sagittal", None, ())],
    "attachments only": [(None, None, ("proximal", "distal")), (None, None, ("distal",))],
}


def build(rng, spec, *, axial=True) -> Chain:
    return Chain(tuple(
        Link(section(rng, axial=axial), section(rng, axial=axial), hinge=hinge, fixed_xi=xi,
             attachments=tuple(payload(rng, part) for part in parts))
        for hinge, xi, parts in spec))


@pytest.mark.parametrize("name", list(VARIANTS))
def test_variant_equals_full_chain_with_locked_coordinates_held(name):
    rng = np.random.default_rng(sum(map(ord, name)))
    chain = build(rng, VARIANTS[name])
    full = full_of(chain)
    assert full.dof == 4 * chain.n_links - 1
    # The free coordinates are the names of docs/conventions.md, in chain order, minus the
    # locked ones.
    assert chain.coordinates == tuple(c for c in full.coordinates if c not in chain.locked)
    assert chain.forces == tuple(("F_" + c[3:]) if c.startswith("xi_") else "M_" + c
                                 for c in chain.coordinates)
    q, qd, qdd = random_state(rng, chain, 16)
    qf, qdf, qddf = held_state(chain, full, q, qd, qdd)
    free = [full.coordinates.index(c) for c in chain.coordinates]
    Q = inverse_dynamics(chain, q=q, qd=qd, qdd=qdd)
    Qf = inverse_dynamics(full, q=qf, qd=qdf, qdd=qddf)
    np.testing.assert_allclose(Q, Qf[:, free], rtol=1e-12, atol=1e-12 * np.abs(Qf).max())
    M = mass_matrix(chain, q=q)
    Mf = mass_matrix(full, q=qf)
    np.testing.assert_allclose(M, Mf[:, free][:, :, free], rtol=1e-12, atol=1e-13)
    np.testing.assert_allclose(kinetic_energy(chain, q=q, qd=qd),
                               kinetic_energy(full, q=qf, qd=qdf), rtol=1e-12)
    np.testing.assert_allclose(potential_energy(chain, q=q), potential_energy(full, q=qf),
                               rtol=1e-12, atol=1e-12)


def test_locked_values_and_names():
    s = Section(0.1, 1.0, 0.01)
    chain = Chain([Link(s, s, hinge="sagittal", fixed_xi=0.03), Link(s, s, hinge="universal"),
                   Link(s, s, hinge="sagittal")])
    assert chain.locked == {"alpha_1": math.pi / 2, "xi_1": 0.03, "gamma_1": 0.0,
                            "gamma_2": 0.0, "alpha_3": math.pi / 2}
    assert chain.coordinates == ("beta_1", "alpha_2", "beta_2", "xi_2", "beta_3", "xi_3")
    assert chain.forces == ("M_beta_1", "M_alpha_2", "M_beta_2", "F_2", "M_beta_3", "F_3")


@pytest.mark.parametrize("kind", ["sagittal", "universal"])
def test_variant_energy_balance(kind):
    """dE/dt = Q . qd along a smooth motion of a variant with payloads (central differences)."""
    rng = np.random.default_rng(7)
    chain = build(rng, [(kind, None, ("distal",)), (kind, 0.05, ("proximal",)), (None, None, ())])
    a, w = rng.uniform(0.1, 0.4, chain.dof), rng.uniform(1, 4, chain.dof)
    p = rng.uniform(0, 6, chain.dof)
    base = np.where([c.startswith("xi_") for c in chain.coordinates], 0.1, 1.4)
    amp = np.where([c.startswith("xi_") for c in chain.coordinates], 0.05, 1.0) * a

    def motion(t):
        t = np.asarray(t)[..., None]
        return (base + amp * np.sin(w * t + p), amp * w * np.cos(w * t + p),
                -amp * w * w * np.sin(w * t + p))

    t, h = np.linspace(0.0, 1.0, 11), 1e-5
    q, qd, qdd = motion(t)
    power = np.einsum("nk,nk->n", inverse_dynamics(chain, q=q, qd=qd, qdd=qdd), qd)

    def energy(tt):
        qq, qqd, _ = motion(tt)
        return kinetic_energy(chain, q=qq, qd=qqd) + potential_energy(chain, q=qq)

    dE = (energy(t + h) - energy(t - h)) / (2 * h)
    np.testing.assert_allclose(dE, power, rtol=1e-6, atol=1e-6 * np.abs(power).max())


def test_sagittal_fixed_chain_is_the_planar_double_pendulum():
    """Two sagittal hinges, fixed links: the textbook double pendulum in absolute angles.

    With theta_1 = beta_1 and theta_2 = beta_1 + beta_2 - pi/2 (the link directions from
    the world x axis in the x-z plane, derived from R_i of docs/conventions.md), body 1 of mass m1,
    first moment m1 d1 about A_0 and inertia I1 about A_0, body 2 likewise about A_1,
    and L1 the length of link 1:

        Q_th1 = (I1 + m2 L1^2) th1'' + m2 L1 d2 [cos(th1-th2) th2'' + sin(th1-th2) th2'^2]
                + g (m1 d1 + m2 L1) cos th1
        Q_th2 = I2 th2'' + m2 L1 d2 [cos(th1-th2) th1'' - sin(th1-th2) th1'^2] + g m2 d2 cos th2

    and, by virtual work, Q_beta1 = Q_th1 + Q_th2, Q_beta2 = Q_th2.
    """
    rng = np.random.default_rng(3)
    sections = [section(rng) for _ in range(4)]
    xi = (0.06, 0.11)
    chain = Chain([Link(sections[0], sections[1], hinge="sagittal", fixed_xi=xi[0]),
                   Link(sections[2], sections[3], hinge="sagittal", fixed_xi=xi[1])], g=9.81)
    assert chain.coordinates == ("beta_1", "beta_2")

    def lumped(prox, dist, x):  # mass, first moment and inertia about the proximal hinge
        a = prox.length + x
        m = prox.mass + dist.mass
        first = prox.mass * prox.com_distance + dist.mass * (a + dist.com_distance)
        inertia = prox.inertia + dist.inertia + dist.mass * (a * a + 2 * a * dist.com_distance)
        return m, first, inertia, a + dist.length

    m1, h1, I1, L1 = lumped(sections[0], sections[1], xi[0])
    m2, h2, I2, _ = lumped(sections[2], sections[3], xi[1])
    q, qd, qdd = random_state(rng, chain, 20)
    th1, th2 = q[:, 0], q[:, 0] + q[:, 1] - math.pi / 2
    w1, w2 = qd[:, 0], qd[:, 0] + qd[:, 1]
    a1, a2 = qdd[:, 0], qdd[:, 0] + qdd[:, 1]
    g = 9.81
    c, s = np.cos(th1 - th2), np.sin(th1 - th2)
    Q1 = (I1 + m2 * L1**2) * a1 + h2 * L1 * (c * a2 + s * w2**2) + g * (h1 + m2 * L1) * np.cos(th1)
    Q2 = I2 * a2 + h2 * L1 * (c * a1 - s * w1**2) + g * h2 * np.cos(th2)
    expected = np.column_stack([Q1 + Q2, Q2])
    np.testing.assert_allclose(inverse_dynamics(chain, q=q, qd=qd, qdd=qdd), expected,
                               rtol=1e-11, atol=1e-11)


def _rx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _ry(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def test_point_mass_static_torque_by_hand():
    """A point mass on massless sections of one link: Q = dPi/dq with Pi = m g z.

    On the link axis at distance L = l_11 + xi + p from A_0 (distal section):
    z = L sin(beta) sin(alpha), so M_alpha = m g L sin(beta) cos(alpha),
    M_beta = m g L cos(beta) sin(alpha), F = m g sin(beta) sin(alpha).
    """
    massless = Section(0.2, 0.0, 0.0)
    m, p, g = 3.0, 0.05, 9.81
    chain = Chain([Link(massless, massless, attachments=[Attachment("distal", m, (0, 0, p))])], g=g)
    rng = np.random.default_rng(11)
    q = np.column_stack([rng.uniform(0.3, 2.8, 10), rng.uniform(0.3, 2.8, 10),
                         rng.uniform(0, 0.2, 10)])
    alpha, beta, xi = q.T
    L = 0.2 + xi + p
    expected = m * g * np.column_stack([L * np.sin(beta) * np.cos(alpha),
                                        L * np.cos(beta) * np.sin(alpha),
                                        np.sin(beta) * np.sin(alpha)])
    zero = np.zeros_like(q)
    np.testing.assert_allclose(inverse_dynamics(chain, q=q, qd=zero, qdd=zero), expected,
                               rtol=1e-12, atol=1e-12)


def test_off_axis_point_mass_static_torque_by_finite_differences():
    """Off the axis, z of the mass from R_1 = Rx(alpha - pi/2) Ry(pi/2 - beta).

    R_1 as in docs/conventions.md.
    """
    massless = Section(0.2, 0.0, 0.0)
    m, pos, g = 2.5, np.array([0.04, -0.03, 0.07]), 9.81
    load = Attachment("proximal", m, tuple(pos))
    chain = Chain([Link(massless, massless, attachments=[load])], g=g)

    def height(alpha, beta):
        return (_rx(alpha - math.pi / 2) @ _ry(math.pi / 2 - beta) @ pos)[2]

    rng = np.random.default_rng(5)
    for _ in range(5):
        alpha, beta, xi = rng.uniform(0.3, 2.8), rng.uniform(0.3, 2.8), rng.uniform(0, 0.2)
        h = 1e-6
        expected = m * g * np.array([(height(alpha + h, beta) - height(alpha - h, beta)) / (2 * h),
                                     (height(alpha, beta + h) - height(alpha, beta - h)) / (2 * h),
                                     0.0])  # on the proximal section: xi does not move it
        Q = inverse_dynamics(chain, q=[alpha, beta, xi], qd=[0, 0, 0], qdd=[0, 0, 0])
        np.testing.assert_allclose(Q, expected, atol=1e-8)


def test_rigid_attachment_moments_about_the_hinge_axes():
    """At beta = pi/2 the alpha axis is x_1 and the beta axis -y_1 (frame 1 through A_0), so
    M_aa = I_o,xx, M_bb = I_o,yy, M_ab = -I_o,xy with I_o = I_c + m (|p|^2 E - p p^T) and p
    measured from A_0 (distal section: from C_1, plus l_11 + xi along z)."""
    massless = Section(0.15, 0.0, 0.0)
    m, pos = 4.0, np.array([0.03, 0.05, 0.02])
    Ic = np.array([[0.04, 0.004, -0.002], [0.004, 0.05, 0.001], [-0.002, 0.001, 0.03]])
    six = (Ic[0, 0], Ic[1, 1], Ic[2, 2], Ic[0, 1], Ic[0, 2], Ic[1, 2])
    load = Attachment("distal", m, tuple(pos), six)
    chain = Chain([Link(massless, massless, attachments=[load])])
    xi = 0.08
    p = pos + np.array([0, 0, 0.15 + xi])
    Io = Ic + m * (p @ p * np.eye(3) - np.outer(p, p))
    M = mass_matrix(chain, q=[1.1, math.pi / 2, xi])
    assert M[0, 0] == pytest.approx(Io[0, 0], rel=1e-12)
    assert M[1, 1] == pytest.approx(Io[1, 1], rel=1e-12)
    assert M[0, 1] == pytest.approx(-Io[0, 1], rel=1e-12)
    assert M[2, 2] == pytest.approx(m, rel=1e-12)  # xi moves the whole distal body


def test_point_attachment_equals_adding_mass_to_the_section():
    """A point mass m on the axis at c from the section's proximal end is the section with
    mass m_s + m, centre of mass (m_s c_s + m c) / (m_s + m) and inertia I_s + m c^2."""
    rng = np.random.default_rng(13)
    base = [section(rng) for _ in range(4)]
    m, c = 6.0, 0.7 * base[3].length
    loaded = Chain([Link(base[0], base[1]),
                    Link(base[2], base[3], attachments=[Attachment("distal", m, (0, 0, c))])])
    s = base[3]
    merged = Section(length=s.length, mass=s.mass + m, inertia=s.inertia + m * c * c,
                     axial_inertia=s.axial_inertia,
                     com=(s.mass * s.com_distance + m * c) / (s.mass + m))
    plain = Chain([Link(base[0], base[1]), Link(base[2], merged)])
    q, qd, qdd = random_state(rng, plain, 12)
    np.testing.assert_allclose(inverse_dynamics(loaded, q=q, qd=qd, qdd=qdd),
                               inverse_dynamics(plain, q=q, qd=qd, qdd=qdd), rtol=1e-12, atol=1e-10)
    np.testing.assert_allclose(mass_matrix(loaded, q=q), mass_matrix(plain, q=q),
                               rtol=1e-12, atol=1e-12)


def _pinocchio_reduced(pin, chain: Chain):
    """Pinocchio's model of the full chain, built from the links (not from exolink's compiled
    structure), attachments as separate bodies, then reduced by Pinocchio itself with the
    variant's locked joints held."""
    model = pin.Model()
    parent, names = 0, []
    joint_model = {"rx": pin.JointModelRX, "ry": pin.JointModelRY, "rz": pin.JointModelRZ,
                   "pz": pin.JointModelPZ}
    for i, link in enumerate(chain.links, start=1):
        joints = [("rz", f"gamma_{i - 1}", chain.links[i - 2].distal.length)] if i > 1 else []
        joints += [("rx", f"alpha_{i}", 0.0), ("ry", f"beta_{i}", 0.0),
                   ("pz", f"xi_{i}", link.proximal.length)]
        for kind, name, shift in joints:
            parent = model.addJoint(parent, joint_model[kind](),
                                    pin.SE3(np.eye(3), np.array([0.0, 0.0, shift])), name)
            model.addJointFrame(parent)  # buildReducedModel needs the joints' frames
            names.append((kind, name))
            if kind in ("ry", "pz"):
                part = "proximal" if kind == "ry" else "distal"
                sec = getattr(link, part)
                c, m = sec.com_distance, sec.mass
                perp = sec.inertia - m * c * c
                body = pin.Inertia(m, np.array([0.0, 0.0, c]),
                                   np.diag([perp, perp, sec.axial_inertia]))
                model.appendBodyToJoint(parent, body, pin.SE3.Identity())
                for a in link.attachments:
                    if a.section == part:
                        model.appendBodyToJoint(
                            parent, pin.Inertia(a.mass, np.array(a.position),
                                                np.array(a.inertia_matrix())), pin.SE3.Identity())
    model.gravity.linear = np.array([0.0, 0.0, -chain.g])
    offset = np.array([{"rx": -math.pi / 2, "ry": math.pi / 2}.get(k, 0.0) for k, _ in names])
    sign = np.array([-1.0 if k == "ry" else 1.0 for k, _ in names])
    locked = {}  # from docs/variants.md, not from Chain.locked
    for i, link in enumerate(chain.links, start=1):
        hinge = link.hinge or ("universal" if i == 1 else "spherical")
        if i > 1 and hinge != "spherical":
            locked[f"gamma_{i - 1}"] = 0.0
        if hinge == "sagittal":
            locked[f"alpha_{i}"] = math.pi / 2
        if link.fixed_xi is not None:
            locked[f"xi_{i}"] = link.fixed_xi
    held = np.array([locked.get(n, 0.0) for _, n in names])
    reference = offset + sign * held
    lock = [model.getJointId(n) for _, n in names if n in locked]
    reduced = pin.buildReducedModel(model, lock, reference) if lock else model
    free = [k for k, (_, n) in enumerate(names) if n not in locked]
    assert [names[k][1] for k in free] == list(chain.coordinates)
    return reduced, offset[free], sign[free]


@pytest.mark.parametrize("name", list(VARIANTS))
def test_variant_against_pinocchio_reduced_model(name):
    pin = pytest.importorskip("pinocchio", reason="Pinocchio (pip install pin) is not installed")
    rng = np.random.default_rng(sum(map(ord, name)) + 1)
    chain = build(rng, VARIANTS[name])
    model, offset, sign = _pinocchio_reduced(pin, chain)
    data = model.createData()
    q, qd, qdd = random_state(rng, chain, 4)
    Q = inverse_dynamics(chain, q=q, qd=qd, qdd=qdd)
    M = mass_matrix(chain, q=q)
    for k in range(len(q)):
        qp = offset + sign * q[k]
        tau = pin.rnea(model, data, qp, sign * qd[k], sign * qdd[k]) * sign
        np.testing.assert_allclose(Q[k], tau, rtol=0, atol=1e-10 * np.abs(tau).max())
        Mp = pin.crba(model, data, qp)
        Mp = np.triu(Mp) + np.triu(Mp, 1).T
        np.testing.assert_allclose(M[k], sign[:, None] * Mp * sign[None, :], rtol=0,
                                   atol=1e-10 * np.abs(Mp).max())


@pytest.mark.parametrize("hinges, nullity", [
    ((None, None, None), 2),  # the base model: n - 1
    ((None, "universal", None), 1),  # only the last link spins freely
    ((None, None, "universal"), 1),  # link 2 spins, link 3 re-aimed by alpha_3, beta_3
    ((None, None, "sagittal"), 0),  # a sagittal A_2 cannot re-aim link 3
    (("sagittal", "universal", "universal"), 0),
    (("sagittal", "spherical", "sagittal"), 0),  # link 2's spin would tilt link 3's plane
    (("universal", "spherical", "spherical", "sagittal"), 1),  # link 2 only
])
def test_thin_link_nullity_follows_the_spherical_hinges(hinges, nullity):
    """docs/variants.md: links i >= 2 with A_{i-1} spherical whose spin the links beyond
    can follow (the next hinge that is not universal is spherical, or none)."""
    rng = np.random.default_rng(len(hinges) + 10 * nullity)
    chain = Chain(tuple(Link(section(rng, axial=False), section(rng, axial=False), hinge=h)
                        for h in hinges))
    q, _, _ = random_state(rng, chain, 3)
    for M in mass_matrix(chain, q=q):
        eig = np.linalg.eigvalsh(M)
        assert int(np.sum(eig < 1e-10 * eig.max())) == nullity
    # with axial inertia every variant's mass matrix is positive definite
    stiff = chain.with_axial_inertia(1e-3)
    assert np.all(np.linalg.eigvalsh(mass_matrix(stiff, q=q)) > 0)
