"""Simulation with loads and a moving base: the power balance dE/dt = Q.qd + loads' power
+ base power along a prescribed motion (finite differences of the world energy), the
energy residual of a run, a uniformly moving base (Galilean), callables of time and of
the state, and bad input."""

import numpy as np
import pytest

import exolink as ex
from exolink import article, examples
from exolink.kinematics import frame_poses
from exolink.loads import LoadsFunction, section_joint
from exolink.power import base_power, load_power, world_energies

JITS = [False, True]
CHAIN = examples.article(3e-3)
LAW = article.walking_law()


def _rz(a):
    c, s, o, z = np.cos(a), np.sin(a), np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([c, -s, z], -1), np.stack([s, c, z], -1),
                     np.stack([z, z, o], -1)], -2)


def _rx(a):
    c, s, o, z = np.cos(a), np.sin(a), np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([o, z, z], -1), np.stack([z, c, -s], -1),
                     np.stack([z, s, c], -1)], -2)


def swaying_base(t, scale=1.0):
    """A base translating and turning sinusoidally, R = Rz(phi) Rx(theta), with its
    derivatives written out by hand (omega = phi' e_z + theta' Rz(phi) e_x)."""
    t = np.asarray(t, dtype=float)
    w1, w2 = 3.0, 5.0
    phi, dphi, ddphi = (scale * 0.4 * f for f in (np.sin(w1 * t), w1 * np.cos(w1 * t),
                                                  -w1 ** 2 * np.sin(w1 * t)))
    th, dth, ddth = (scale * 0.3 * f for f in (np.sin(w2 * t), w2 * np.cos(w2 * t),
                                               -w2 ** 2 * np.sin(w2 * t)))
    ez = np.broadcast_to([0.0, 0.0, 1.0], t.shape + (3,))
    ex_ = _rz(phi)[..., :, 0]
    omega = dphi[..., None] * ez + dth[..., None] * ex_
    domega = (ddphi[..., None] * ez + ddth[..., None] * ex_
              + (dphi * dth)[..., None] * np.cross(ez, ex_))
    amp, om = scale * np.array([0.1, 0.05, 0.08]), np.array([4.0, 6.0, 7.0])
    wt = om * t[..., None]
    return ex.BaseMotion(position=amp * np.sin(wt), rotation=_rz(phi) @ _rx(th),
                         velocity=amp * om * np.cos(wt), angular_velocity=omega,
                         acceleration=-amp * om ** 2 * np.sin(wt),
                         angular_acceleration=domega)


LOADS = [ex.Load(2, 2, point=(0.03, 0.01, 0.1), force=(5.0, -3.0, -40.0),
                 moment=(0.5, 1.5, -0.2)),
         ex.Load(1, 1, world_point=(0.02, 0.01, 0.03), force=(10.0, 4.0, 30.0))]


def _d_dt(f, t, h=1e-4):
    """Fourth-order central difference."""
    return (-f(t + 2 * h) + 8 * f(t + h) - 8 * f(t - h) + f(t - 2 * h)) / (12 * h)


def _energy(t):
    q, qd, _ = LAW.evaluate(t)
    T, Pi = world_energies(CHAIN, q=q, qd=qd, base=swaying_base(t))
    return T + Pi


@pytest.mark.parametrize("jit", JITS)
def test_power_balance_along_a_prescribed_motion(jit):
    t = np.linspace(0.01, 0.35, 60)
    q, qd, qdd = LAW.evaluate(t)
    base = swaying_base(t)
    Q = ex.inverse_dynamics(CHAIN, q=q, qd=qd, qdd=qdd, loads=LOADS, base=base, jit=jit)
    drives = np.einsum("ni,ni->n", Q, qd)
    loads = load_power(CHAIN, q=q, qd=qd, loads=LOADS, base=base)
    moving = base_power(CHAIN, q=q, qd=qd, qdd=qdd, loads=LOADS, base=base, jit=jit)
    dE = _d_dt(_energy, t)
    scale = np.abs(dE).max()
    assert scale > 100.0 and np.abs(loads).max() > 10.0 and np.abs(moving).max() > 10.0
    assert np.abs(dE - (drives + loads + moving)).max() < 1e-7 * scale
    # each term matters: a sign broken anywhere breaks the balance
    for wrong in (drives - loads + moving, drives + loads - moving, -drives + loads + moving):
        assert np.abs(dE - wrong).max() > 1e-2 * scale


def test_load_power_is_force_times_the_velocity_of_its_point():
    """For a link-point load, F . dx/dt with x from the world poses (independently of the
    velocity kinematics in `load_power`)."""
    load = LOADS[0]
    j = section_joint(CHAIN.structure, load.link, load.section)

    def x(t):
        W, r = frame_poses(CHAIN, q=LAW.evaluate(t)[0])
        b = swaying_base(t)
        return b.position + np.einsum("nij,nj->ni", b.rotation, r[:, j] + W[:, j] @ load.point)

    t = np.linspace(0.02, 0.34, 20)
    q, qd, _ = LAW.evaluate(t)
    only_force = ex.Load(load.link, load.section, point=load.point, force=load.force)
    got = load_power(CHAIN, q=q, qd=qd, loads=[only_force], base=swaying_base(t))
    want = _d_dt(x, t) @ load.force
    assert np.abs(got - want).max() < 1e-7 * np.abs(want).max()


def test_world_energies_without_a_base_are_the_plain_energies():
    q, qd, _ = LAW.evaluate(np.linspace(0.0, 0.36, 9))
    T, Pi = world_energies(CHAIN, q=q, qd=qd)
    np.testing.assert_allclose(T, ex.kinetic_energy(CHAIN, q=q, qd=qd), rtol=1e-13)
    np.testing.assert_allclose(Pi, ex.potential_energy(CHAIN, q=q), rtol=1e-13, atol=1e-12)


Q0 = np.array([np.pi / 2, 1.8, 0.08, 0.3, np.pi / 2, 1.3, 0.08])


@pytest.mark.parametrize("jit", JITS)
def test_energy_residual_with_a_world_point_load_and_a_swaying_base(jit, monkeypatch):
    if not jit:
        monkeypatch.setenv("EXOLINK_NO_JIT", "1")
    sim = ex.simulate(CHAIN, (0.0, 0.1), q0=Q0, qd0=np.zeros(7), loads=LOADS[1:],
                      base=swaying_base, rtol=1e-11, atol=1e-13)
    assert sim.status == "finished", sim.message
    assert np.ptp(sim.E) > 0.1 and np.abs(sim.W).max() > 0.1  # the loads and base do work
    assert np.abs(sim.residual).max() < 1e-8


@pytest.mark.parametrize("jit", JITS)
def test_uniformly_moving_base_changes_the_motion_not(jit, monkeypatch):
    if not jit:
        monkeypatch.setenv("EXOLINK_NO_JIT", "1")
    turn = _rz(np.array(0.7))
    v = np.array([1.2, 0.4, -0.3])

    def uniform(t):  # the position advances with the velocity: the energies see it
        return ex.BaseMotion(position=np.array([0.3, -0.2, 0.1]) + v * t, rotation=turn,
                             velocity=v)

    kw = dict(q0=Q0, qd0=np.zeros(7), loads=[ex.Load(2, 2, point=(0, 0, 0.1),
                                                     force=(0.0, 0.0, -30.0))],
              samples=30, rtol=1e-11, atol=1e-13)
    fixed = ex.simulate(CHAIN, (0.0, 0.1), **kw)
    moving = ex.simulate(CHAIN, (0.0, 0.1), base=uniform, **kw)
    np.testing.assert_allclose(moving.q, fixed.q, rtol=0, atol=1e-9)
    # one BaseMotion for all times: the same motion (its position is not advanced)
    constant = ex.simulate(CHAIN, (0.0, 0.1), base=uniform(0.0), **kw)
    np.testing.assert_allclose(constant.q, fixed.q, rtol=0, atol=1e-9)
    assert np.abs(moving.residual).max() < 1e-8
    # its kinetic energy is measured in the world: it includes the translation
    assert moving.T[0] == pytest.approx(0.5 * 11.84 * (1.2**2 + 0.4**2 + 0.3**2), rel=1e-12)


def test_no_loads_and_a_fixed_base_are_the_plain_run_bit_for_bit():
    kw = dict(q0=Q0, qd0=np.zeros(7), samples=20)
    plain = ex.simulate(CHAIN, (0.0, 0.05), **kw)
    empty = ex.simulate(CHAIN, (0.0, 0.05), loads=(), base=None, **kw)
    assert np.array_equal(plain.table(), empty.table())


@pytest.mark.parametrize("jit", JITS)
def test_loads_of_time_and_of_state(jit, monkeypatch):
    """A load of time equal to a constant one gives the same run; a spring of the state
    (a LoadsFunction) does work that the balance sees."""
    if not jit:
        monkeypatch.setenv("EXOLINK_NO_JIT", "1")
    kw = dict(q0=Q0, qd0=np.zeros(7), samples=20, rtol=1e-11, atol=1e-13)
    const = ex.simulate(CHAIN, (0.0, 0.08), loads=LOADS, **kw)
    of_t = ex.simulate(CHAIN, (0.0, 0.08), loads=lambda t: LOADS, **kw)
    np.testing.assert_allclose(of_t.q, const.q, rtol=0, atol=1e-12)
    k = CHAIN.coordinates.index("beta_1")

    def spring(t, q, qd):  # a horizontal pull on the thigh's end, growing with beta_1
        return [ex.Load(2, 2, point=(0.0, 0.0, 0.2), force=(-200.0 * (q[k] - 1.8), 0.0, 0.0))]

    sim = ex.simulate(CHAIN, (0.0, 0.08), loads=LoadsFunction(spring), base=swaying_base, **kw)
    assert sim.status == "finished" and np.abs(sim.residual).max() < 1e-8


def test_bad_loads_and_bases_in_a_run_are_named():
    kw = dict(q0=Q0, qd0=np.zeros(7))
    with pytest.raises(ex.LoadError, match="link = 3"):
        ex.simulate(CHAIN, (0.0, 0.01), loads=[ex.Load(3, 1, point=(0, 0, 0), force=(1, 0, 0))],
                    **kw)
    with pytest.raises(ex.LoadError, match="must be a sequence"):
        ex.simulate(CHAIN, (0.0, 0.01), loads=lambda t: 3.0, **kw)
    with pytest.raises(ex.LoadError, match="BaseMotion"):
        ex.simulate(CHAIN, (0.0, 0.01), base=lambda t: None, **kw)
    with pytest.raises(ex.LoadError, match="must be a sequence"):
        ex.simulate(CHAIN, (0.0, 0.01), loads=LOADS[0], **kw)

    class Table:
        t_range = (0.0, 0.05)

        def __call__(self, t):
            return LOADS

    with pytest.raises(ex.LoadError, match=r"leaves the interval \[0.0, 0.05\]"):
        ex.simulate(CHAIN, (0.0, 0.1), loads=Table(), **kw)
    assert issubclass(ex.LoadError, ex.ExolinkError)
