"""External loads and a moving base: against Pinocchio with a free-flyer root, hand
cases (weight, doubled gravity, uniform motion, -J^T F by finite differences), the
compiled kernels against numpy, and bad input."""

import numpy as np
import pytest

import exolink as ex
from exolink import examples
from exolink.kinematics import frame_poses
from exolink.loads import ORTHONORMAL_TOLERANCE, LoadError, section_joint

from .engines import pinocchio_floating

JITS = [False, True]


def _rotations(rng, n):
    """Random rotations (n, 3, 3) from normalised quaternions."""
    quat = rng.normal(size=(n, 4))
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    w, x, y, z = quat.T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
    ], -2)


def _states(rng, chain, n):
    q = rng.uniform(0.3, 2.8, (n, chain.dof))
    for k, name in enumerate(chain.coordinates):
        if name.startswith("xi"):
            q[:, k] = rng.uniform(0.0, 0.3, n)
    return q, rng.normal(size=q.shape), 3.0 * rng.normal(size=q.shape)


def _random_base(rng, n):
    return ex.BaseMotion(position=rng.normal(size=(n, 3)), rotation=_rotations(rng, n),
                         velocity=rng.normal(size=(n, 3)),
                         angular_velocity=rng.normal(size=(n, 3)),
                         acceleration=5.0 * rng.normal(size=(n, 3)),
                         angular_acceleration=5.0 * rng.normal(size=(n, 3)))


def _random_loads(rng, chain, n):
    """A link-point load on every link (a constant point, per-sample force and moment)
    and two world-point loads (per-sample points), over the n samples."""
    out = []
    for i in range(1, chain.n_links + 1):
        out.append(ex.Load(i, int(rng.integers(1, 3)), point=rng.normal(scale=0.2, size=3),
                           force=50.0 * rng.normal(size=(n, 3)),
                           moment=10.0 * rng.normal(size=(n, 3))))
    for _ in range(2):
        out.append(ex.Load(int(rng.integers(1, chain.n_links + 1)), int(rng.integers(1, 3)),
                           world_point=rng.normal(size=(n, 3)),
                           force=50.0 * rng.normal(size=(n, 3))))
    return out


def _pinocchio(chain, q, qd, qdd, loads, base):
    """Q and the base reaction (world, about A_0) from Pinocchio's rnea with fext and a
    free-flyer root, one sample at a time."""
    pin = pytest.importorskip("pinocchio")
    model, to_pin, section_joints = pinocchio_floating(pin, chain)
    data = model.createData()
    n = q.shape[0]

    def at(a, k, width=(3,)):
        return np.broadcast_to(a, (n,) + width)[k]

    Q = np.empty_like(q)
    react = np.empty((n, 6))
    for k in range(n):
        R, p = at(base.rotation, k, (3, 3)), at(base.position, k)
        v, w = at(base.velocity, k), at(base.angular_velocity, k)
        a, dw = at(base.acceleration, k), at(base.angular_acceleration, k)
        x, sign = to_pin(q[k])
        quat = pin.Quaternion(R).coeffs()  # x, y, z, w
        qpin = np.concatenate([p, quat, x])
        v_loc, w_loc = R.T @ v, R.T @ w
        # The free flyer's velocity is local; its acceleration the derivative of that
        # (spatial): the classical acceleration minus w x v, in the local frame.
        vpin = np.concatenate([v_loc, w_loc, sign * qd[k]])
        apin = np.concatenate([R.T @ a - np.cross(w_loc, v_loc), R.T @ dw, sign * qdd[k]])
        pin.forwardKinematics(model, data, qpin)
        fext = pin.StdVec_Force()
        for _ in range(model.njoints):
            fext.append(pin.Force.Zero())
        for load in loads:
            jid = section_joints[(load.link, load.section)]
            M = data.oMi[jid]
            force = at(load.force, k)
            if load.world_point is not None:
                xw = at(load.world_point, k)
            else:
                xw = M.translation + M.rotation @ at(load.point, k)
            moment = np.cross(xw - M.translation, force) + at(load.moment, k)
            f = fext[jid]
            fext[jid] = pin.Force(f.linear + M.rotation.T @ force,
                                  f.angular + M.rotation.T @ moment)
        tau = np.array(pin.rnea(model, data, qpin, vpin, apin, fext))
        Q[k] = sign * tau[6:]
        react[k] = np.concatenate([R @ tau[:3], R @ tau[3:6]])
    return Q, react


def _rel(a, b):
    scale = np.maximum(np.abs(b).max(axis=-1, keepdims=True), 1e-300)
    return float((np.abs(a - b) / scale).max())


@pytest.mark.parametrize("jit", JITS)
@pytest.mark.parametrize("n_links, variants, seed", [
    (1, ("axial",), 0), (2, ("axial", "attachments"), 1), (3, (), 2),
    (4, ("axial", "attachments"), 3), (7, ("axial",), 4)])
def test_against_pinocchio_free_flyer(jit, n_links, variants, seed):
    rng = np.random.default_rng(seed)
    chain = examples.random(seed, n_links, variants)
    n = 12
    q, qd, qdd = _states(rng, chain, n)
    loads, base = _random_loads(rng, chain, n), _random_base(rng, n)
    Q = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, loads=loads, base=base, jit=jit)
    react = ex.base_reaction(chain, q=q, qd=qd, qdd=qdd, loads=loads, base=base, jit=jit)
    Q_pin, react_pin = _pinocchio(chain, q, qd, qdd, loads, base)
    assert _rel(Q, Q_pin) < 1e-10
    assert _rel(react, react_pin) < 1e-10
    # The comparison can fail: a load's sign or frame, or the base's, shows.
    Q_wrong = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, loads=loads[1:], base=base,
                                  jit=jit)
    assert _rel(Q_wrong, Q_pin) > 1e-3


@pytest.mark.parametrize("jit", JITS)
def test_fixed_base_reaction_against_pinocchio(jit):
    """No base motion given: frame 0 is the world (identity, at rest)."""
    rng = np.random.default_rng(7)
    chain = examples.random(7, 3, ("axial", "attachments"))
    q, qd, qdd = _states(rng, chain, 6)
    loads = _random_loads(rng, chain, 6)
    react = ex.base_reaction(chain, q=q, qd=qd, qdd=qdd, loads=loads, jit=jit)
    Q = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, loads=loads, jit=jit)
    Q_pin, react_pin = _pinocchio(chain, q, qd, qdd, loads, ex.BaseMotion())
    assert _rel(Q, Q_pin) < 1e-10
    assert _rel(react, react_pin) < 1e-10


@pytest.mark.parametrize("variants", [("hinges", "fixed", "axial", "attachments"),
                                      ("midpoint",)])
def test_compiled_agrees_with_numpy(variants):
    rng = np.random.default_rng(11)
    chain = examples.random(11, 5, variants)
    n = 150  # more than a block of samples
    q, qd, qdd = _states(rng, chain, n)
    loads, base = _random_loads(rng, chain, n), _random_base(rng, n)
    kw = {"q": q, "qd": qd, "qdd": qdd, "loads": loads, "base": base}
    for fn in (ex.inverse_dynamics, ex.base_reaction):
        a, b = fn(chain, **kw, jit=False), fn(chain, **kw, jit=True)
        assert _rel(b, a) < 1e-12
    h = [ex.bias_forces(chain, q=q, qd=qd, loads=loads, base=base, jit=j) for j in JITS]
    assert _rel(h[1], h[0]) < 1e-12


@pytest.mark.parametrize("jit", JITS)
def test_forward_dynamics_inverts_inverse_dynamics(jit):
    rng = np.random.default_rng(5)
    for n_links in (2, 7):  # Cholesky below 24 coordinates, ABA from there
        chain = examples.random(5, n_links, ("axial",))
        q, qd, qdd = _states(rng, chain, 20)
        loads, base = _random_loads(rng, chain, 20), _random_base(rng, 20)
        Q = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, loads=loads, base=base, jit=jit)
        out = ex.forward_dynamics(chain, q=q, qd=qd, Q=Q, loads=loads, base=base, jit=jit)
        np.testing.assert_allclose(out, qdd, atol=1e-8 * np.abs(qdd).max())
        h = ex.bias_forces(chain, q=q, qd=qd, loads=loads, base=base, jit=jit)
        M = ex.mass_matrix(chain, q=q, jit=jit)
        np.testing.assert_allclose(np.einsum("nij,nj->ni", M, qdd) + h, Q,
                                   atol=1e-10 * np.abs(Q).max())


def test_forward_dynamics_singular_with_loads_is_diagnosed():
    chain = examples.article()  # thin links: M singular everywhere
    q = np.array([1.5, 1.6, 0.08, 0.1, 1.4, 1.7, 0.08])
    load = ex.Load(2, 2, point=(0, 0, 0.1), force=(0, 0, -10.0))
    with pytest.raises(ex.SingularConfigurationError, match="axial inertia"):
        ex.forward_dynamics(chain, q=q, qd=np.zeros(7), Q=np.zeros(7), loads=[load])


# --- hand cases -------------------------------------------------------------------------


@pytest.mark.parametrize("jit", JITS)
def test_static_chain_carries_its_weight(jit):
    rng = np.random.default_rng(3)
    chain = examples.random(3, 4, ("axial",))
    q, _, _ = _states(rng, chain, 5)
    zero = np.zeros_like(q)
    react = ex.base_reaction(chain, q=q, qd=zero, qdd=zero, jit=jit)
    pts = ex.points(chain, q=q)
    mass = sum(s.mass for link in chain.links for s in (link.proximal, link.distal))
    first = sum(s.mass * pts[f"G_{i}{k}"] for i, link in enumerate(chain.links, start=1)
                for k, s in ((1, link.proximal), (2, link.distal)))
    weight = np.array([0.0, 0.0, mass * chain.g])
    np.testing.assert_allclose(react[:, :3], np.broadcast_to(weight, (5, 3)), rtol=1e-13,
                               atol=1e-12 * mass * chain.g)
    np.testing.assert_allclose(react[:, 3:], np.cross(first / mass, weight),
                               atol=1e-12 * mass * chain.g)


@pytest.mark.parametrize("jit", JITS)
def test_base_accelerating_up_at_g_is_doubled_gravity(jit):
    rng = np.random.default_rng(4)
    chain, heavy = examples.random(4, 3, ("axial",)), examples.random(4, 3, ("axial",), g=2 * 9.81)
    q, qd, qdd = _states(rng, chain, 8)
    base = ex.BaseMotion(acceleration=(0.0, 0.0, 9.81), velocity=(1.0, 2.0, 3.0))
    kw = {"q": q, "qd": qd, "qdd": qdd}
    np.testing.assert_allclose(ex.inverse_dynamics(chain, **kw, base=base, jit=jit),
                               ex.inverse_dynamics(heavy, **kw, jit=jit), rtol=1e-13, atol=1e-11)
    np.testing.assert_allclose(ex.base_reaction(chain, **kw, base=base, jit=jit),
                               ex.base_reaction(heavy, **kw, jit=jit), rtol=1e-13, atol=1e-11)


@pytest.mark.parametrize("jit", JITS)
def test_uniformly_moving_base_changes_nothing(jit):
    """Constant velocity, a constant rotation about the vertical: Q as on a fixed base,
    the reaction turned with the base; link-point loads turn with it."""
    rng = np.random.default_rng(6)
    chain = examples.random(6, 3, ("axial", "attachments"))
    q, qd, qdd = _states(rng, chain, 8)
    t = 0.7
    Rz = np.array([[np.cos(t), -np.sin(t), 0.0], [np.sin(t), np.cos(t), 0.0], [0.0, 0.0, 1.0]])
    base = ex.BaseMotion(position=(3.0, -1.0, 0.5), rotation=Rz, velocity=(1.2, -0.4, 0.3))
    force = 40 * rng.normal(size=(8, 3))
    fixed_load = ex.Load(2, 2, point=(0.01, 0.02, 0.05), force=force)
    moving_load = ex.Load(2, 2, point=(0.01, 0.02, 0.05), force=force @ Rz.T)
    kw = {"q": q, "qd": qd, "qdd": qdd}
    Q0 = ex.inverse_dynamics(chain, **kw, loads=[fixed_load], jit=jit)
    Q1 = ex.inverse_dynamics(chain, **kw, loads=[moving_load], base=base, jit=jit)
    np.testing.assert_allclose(Q1, Q0, rtol=1e-12, atol=1e-11)
    r0 = ex.base_reaction(chain, **kw, loads=[fixed_load], jit=jit)
    r1 = ex.base_reaction(chain, **kw, loads=[moving_load], base=base, jit=jit)
    np.testing.assert_allclose(r1[:, :3], r0[:, :3] @ Rz.T, rtol=1e-12, atol=1e-10)
    np.testing.assert_allclose(r1[:, 3:], r0[:, 3:] @ Rz.T, rtol=1e-12, atol=1e-10)


def _pose(chain, q, link, section):
    W, r = frame_poses(chain, q=q)
    j = section_joint(chain.structure, link, section)
    return W[..., j, :, :], r[..., j, :]


@pytest.mark.parametrize("jit", JITS)
def test_load_is_minus_jacobian_transpose(jit):
    """Q(load) - Q(none) = -J^T F (J: finite differences of the point's world position)
    and -J_w^T M for a free moment (J_w: finite differences of the rotation)."""
    rng = np.random.default_rng(8)
    chain = examples.random(8, 3, ("axial", "attachments", "hinges"))
    q, qd, qdd = _states(rng, chain, 1)
    q, qd, qdd = q[0], qd[0], qdd[0]
    link, section, point = 2, 2, np.array([0.03, -0.02, 0.07])
    force, moment = np.array([12.0, -30.0, 7.0]), np.array([1.5, 2.0, -4.0])
    eps = 1e-6
    J = np.empty((3, chain.dof))
    Jw = np.empty((3, chain.dof))
    R0, _ = _pose(chain, q, link, section)
    for k in range(chain.dof):
        dq = np.zeros(chain.dof)
        dq[k] = eps
        Rp, rp = _pose(chain, q + dq, link, section)
        Rm, rm = _pose(chain, q - dq, link, section)
        J[:, k] = ((rp + Rp @ point) - (rm + Rm @ point)) / (2 * eps)
        S = (Rp - Rm) / (2 * eps) @ R0.T  # skew: [w]x
        Jw[:, k] = (S[2, 1] - S[1, 2]) / 2, (S[0, 2] - S[2, 0]) / 2, (S[1, 0] - S[0, 1]) / 2
    kw = {"q": q, "qd": qd, "qdd": qdd, "jit": jit}
    Q0 = ex.inverse_dynamics(chain, **kw)
    Qf = ex.inverse_dynamics(chain, **kw, loads=[ex.Load(link, section, point=point, force=force)])
    np.testing.assert_allclose(Qf - Q0, -J.T @ force, atol=1e-7)
    couple = ex.Load(link, section, point=point, force=(0, 0, 0), moment=moment)
    Qm = ex.inverse_dynamics(chain, **kw, loads=[couple])
    np.testing.assert_allclose(Qm - Q0, -Jw.T @ moment, atol=1e-7)
    # A world point where the link point is now is the same load at this instant.
    R, r = _pose(chain, q, link, section)
    world = ex.Load(link, section, world_point=r + R @ point, force=force)
    np.testing.assert_allclose(ex.inverse_dynamics(chain, **kw, loads=[world]), Qf,
                               rtol=1e-13, atol=1e-12)


def test_loads_on_an_attachment_are_loads_on_its_section():
    chain = examples.attachments()
    i = next(k for k, link in enumerate(chain.links, start=1) if link.attachments)
    a = chain.links[i - 1].attachments[0]
    load = ex.Load.at_attachment(chain, i, 1, force=(1.0, 2.0, -3.0), offset=(0.0, 0.0, 0.01))
    assert load.section == (1 if a.section == "proximal" else 2)
    np.testing.assert_array_equal(load.point, np.array(a.position) + (0.0, 0.0, 0.01))
    with pytest.raises(LoadError, match="attachment 9"):
        ex.Load.at_attachment(chain, i, 9, force=(0, 0, 1))


def test_no_loads_is_the_plain_dynamics_bit_for_bit():
    rng = np.random.default_rng(9)
    chain = examples.random(9, 3, ("axial", "attachments"))
    q, qd, qdd = _states(rng, chain, 70)
    for jit in JITS:
        plain = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, jit=jit)
        for loads, base in ((None, None), ((), None), ([], None)):
            out = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, loads=loads, base=base, jit=jit)
            np.testing.assert_array_equal(out, plain)
        # A base at rest, unrotated, goes through the load path: the same to rounding.
        rest = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, base=ex.BaseMotion(), jit=jit)
        np.testing.assert_allclose(rest, plain, rtol=1e-14, atol=1e-12)


def test_samples_broadcast_between_state_and_loads():
    chain = examples.article(axial_inertia=1e-3)
    q = np.array([1.5, 1.6, 0.08, 0.1, 1.4, 1.7, 0.08])
    forces = np.array([[0.0, 0.0, -10.0], [0.0, 5.0, 0.0], [3.0, 0.0, 0.0]])
    load = ex.Load(2, 2, point=(0, 0, 0.1), force=forces)
    Q = ex.inverse_dynamics(chain, q=q, qd=np.zeros(7), qdd=np.zeros(7), loads=[load])
    assert Q.shape == (3, 7)
    for k in range(3):
        one = ex.Load(2, 2, point=(0, 0, 0.1), force=forces[k])
        np.testing.assert_allclose(
            Q[k], ex.inverse_dynamics(chain, q=q, qd=np.zeros(7), qdd=np.zeros(7), loads=[one]),
            rtol=1e-14, atol=1e-12)
    react = ex.base_reaction(chain, q=q, qd=np.zeros(7), qdd=np.zeros(7), loads=[load])
    assert react.shape == (3, 6)


# --- bad input --------------------------------------------------------------------------


def _one_problem(exc_info, *words):
    problems = exc_info.value.problems
    assert len(problems) == 1, problems
    for w in words:
        assert w in problems[0], problems[0]
    assert "\n" not in problems[0]


def test_bad_loads_are_named():
    with pytest.raises(LoadError) as e:
        ex.Load(0, 1, point=(0, 0, 0), force=(0, 0, 1))
    _one_problem(e, "link = 0", "link 0, section 1")
    with pytest.raises(LoadError) as e:
        ex.Load(1, 3, point=(0, 0, 0), force=(0, 0, 1))
    _one_problem(e, "section = 3")
    with pytest.raises(LoadError) as e:
        ex.Load(1, 1, point=(0, 0, 0), world_point=(0, 0, 0), force=(0, 0, 1))
    _one_problem(e, "both of point and world_point")
    with pytest.raises(LoadError) as e:
        ex.Load(1, 1, force=(0, 0, 1), name="heel strike")
    _one_problem(e, "heel strike", "neither")
    with pytest.raises(LoadError) as e:
        ex.Load(1, 2, point=(0, 0, 0), force=[[0, 0, 1], [0, 0, np.nan]])
    _one_problem(e, "force[1, 2] = nan N", "link 1, section 2")
    with pytest.raises(LoadError) as e:
        ex.Load(1, 2, world_point=np.zeros((4, 3)), force=np.zeros((5, 3)))
    _one_problem(e, "do not broadcast", "world_point (4, 3)", "force (5, 3)")
    with pytest.raises(LoadError) as e:
        ex.Load(1, 2, point=(0, 0), force=(0, 0, 1))
    _one_problem(e, "point has shape (2,)")
    with pytest.raises(LoadError) as e:
        ex.Load(1, 2, point="abc", force=(0, 0, 1))
    _one_problem(e, "point = 'abc'")


def test_loads_checked_against_the_chain_and_the_state():
    chain = examples.article()
    q = np.full((4, 7), 1.0)
    with pytest.raises(LoadError) as e:
        ex.inverse_dynamics(chain, q=q, qd=q, qdd=q,
                            loads=[ex.Load(3, 1, point=(0, 0, 0), force=(0, 0, 1))])
    _one_problem(e, "loads[0]", "link = 3", "2 links")
    with pytest.raises(LoadError) as e:
        ex.base_reaction(chain, q=q, qd=q, qdd=q,
                         loads=[ex.Load(1, 1, point=(0, 0, 0), force=np.ones((5, 3)))])
    _one_problem(e, "loads[0]", "(5,)", "(4,)")
    with pytest.raises(LoadError) as e:
        ex.inverse_dynamics(chain, q=q, qd=q, qdd=q, loads=["not a load"])
    _one_problem(e, "loads[0]")
    with pytest.raises(LoadError) as e:
        ex.inverse_dynamics(chain, q=q, qd=q, qdd=q,
                            loads=ex.Load(1, 1, point=(0, 0, 0), force=(0, 0, 1)))
    _one_problem(e, "must be a sequence of exolink.Load")
    with pytest.raises(LoadError) as e:
        ex.inverse_dynamics(chain, q=q, qd=q, qdd=q, base=ex.BaseMotion(position=np.ones((3, 3))))
    _one_problem(e, "base", "(3,)", "(4,)")
    assert issubclass(LoadError, ValueError)


def test_bad_base_is_named():
    R = np.eye(3)
    R[0, 1] = 1e-6
    with pytest.raises(LoadError) as e:
        ex.BaseMotion(rotation=R)
    _one_problem(e, "base: rotation", "not a rotation", f"{ORTHONORMAL_TOLERANCE:g}")
    with pytest.raises(LoadError) as e:
        ex.BaseMotion(rotation=np.stack([np.eye(3), np.diag([1.0, 1.0, -1.0])]))
    _one_problem(e, "rotation[1]", "det = -1")
    R = np.eye(3)
    R[0, 1] = 1e-11  # within the tolerance
    ex.BaseMotion(rotation=R)
    with pytest.raises(LoadError) as e:
        ex.BaseMotion(angular_velocity=(0.0, np.inf, 0.0))
    _one_problem(e, "base: angular_velocity[1] = inf rad/s")
    with pytest.raises(LoadError) as e:
        ex.BaseMotion(position=np.zeros((2, 3)), acceleration=np.zeros((3, 3)))
    _one_problem(e, "do not broadcast")


@pytest.mark.parametrize("jit", JITS)
def test_first_hinge_torque_is_the_reaction_moment_about_the_base_x_axis(jit):
    """M_alpha_1 is the base reaction's moment about A_0 along the base's x axis: the
    joint alpha_1 turns about x_0 at A_0 (beta_1 is not: its axis turns with alpha_1)."""
    rng = np.random.default_rng(12)
    chain = examples.random(12, 3, ("axial", "attachments"))
    q, qd, qdd = _states(rng, chain, 9)
    loads, base = _random_loads(rng, chain, 9), _random_base(rng, 9)
    kw = {"q": q, "qd": qd, "qdd": qdd, "loads": loads, "base": base, "jit": jit}
    Q = ex.inverse_dynamics(chain, **kw)
    react = ex.base_reaction(chain, **kw)
    x0 = base.rotation[:, :, 0]  # the base's x axis in the world
    k = chain.coordinates.index("alpha_1")
    np.testing.assert_allclose(Q[:, k], np.einsum("ni,ni->n", x0, react[:, 3:]),
                               rtol=1e-12, atol=1e-10 * np.abs(react).max())


@pytest.mark.parametrize("field", ["force", "moment"])
def test_a_missing_force_or_moment_is_refused_when_made(field):
    kwargs = {"force": (1.0, 0.0, 0.0), "moment": (0.0, 0.0, 0.0), field: None}
    with pytest.raises(ex.LoadError, match=f"{field} = None"):
        ex.Load(1, 1, point=(0.0, 0.0, 0.1), **kwargs)


def test_prepare_keeps_views_of_the_fields_never_their_values():
    """`prepare` keeps, per Load and BaseMotion, the flat views of their own arrays and
    their addresses (a layout); a field broadcast to the samples is copied at every
    call; what is in the arrays is read at every call."""
    from exolink.loads import prepare

    chain = examples.article(axial_inertia=1e-3)
    rng = np.random.default_rng(3)
    n = 40
    q, qd, qdd = _states(rng, chain, n)
    own = ex.Load(2, 2, point=(0.0, 0.0, 0.1), force=rng.normal(size=(n, 3)))
    spread = ex.Load(1, 1, world_point=rng.normal(size=(1, 3)), force=(0.0, 0.0, -5.0))
    base = _random_base(rng, n)
    first, again = (prepare(chain, (n,), [own, spread], base) for _ in range(2))
    for a, b, k in zip(first.fields, again.fields, range(6), strict=True):
        assert np.shares_memory(a, b) == (k != 5)  # the broadcast world point: copies
    for a, b in zip(first.base, again.base, strict=True):
        assert a is b
    assert np.shares_memory(first.base[0], base.rotation)
    assert np.shares_memory(first.fields[0], own.force)
    data = [f.__array_interface__["data"][0] for f in again.fields]
    np.testing.assert_array_equal(again.addresses[:, 2::2].reshape(-1), data)
    np.testing.assert_array_equal(again.joints[:, 2::2].reshape(-1),
                                  np.cumsum([0] + [f.size for f in again.fields])[:-1])
    before = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, loads=[own, spread], base=base)
    own.force.setflags(write=True)  # an owner changing its array in place: seen at once
    own.force[:] *= 2.0
    after = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, loads=[own, spread], base=base)
    twice = ex.Load(2, 2, point=(0.0, 0.0, 0.1), force=own.force.copy())
    np.testing.assert_array_equal(
        after, ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, loads=[twice, spread], base=base))
    assert not np.allclose(after, before)
    one = ex.Load(1, 1, point=(0.0, 0.0, 0.1), force=(1.0, 2.0, -3.0))
    for m in range(1, 9):  # other sample shapes: the same numbers; a few layouts kept
        Q = ex.inverse_dynamics(chain, q=q[:m], qd=qd[:m], qdd=qdd[:m], loads=[one])
        np.testing.assert_allclose(Q, ex.inverse_dynamics(
            chain, q=q[:m], qd=qd[:m], qdd=qdd[:m], loads=[one], jit=False),
            rtol=1e-12, atol=1e-9)
        assert 1 <= len(one._views) <= 4


@pytest.mark.parametrize("how", ["deepcopy", "pickle"])
def test_a_copied_load_reads_its_own_arrays(how):
    """A Load or BaseMotion copied with the views it kept (deepcopy, pickle) has arrays
    of its own: its table holds their addresses, not the original's."""
    import copy
    import pickle

    from exolink.loads import prepare

    chain = examples.article(axial_inertia=1e-3)
    rng = np.random.default_rng(5)
    n = 40
    q, qd, qdd = _states(rng, chain, n)
    loads = [ex.Load(1, 1, world_point=rng.normal(size=(n, 3)), force=rng.normal(size=(n, 3)))]
    base = _random_base(rng, n)
    expected = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, loads=loads, base=base)
    loads2, base2 = ((copy.deepcopy(x) for x in (loads, base)) if how == "deepcopy"
                     else (pickle.loads(pickle.dumps(x)) for x in (loads, base)))
    del loads, base
    prep = prepare(chain, (n,), loads2, base2)
    assert prep.addresses[0, 2] == loads2[0].force.__array_interface__["data"][0]
    assert np.shares_memory(prep.base[0], base2.rotation)
    np.testing.assert_array_equal(
        ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, loads=loads2, base=base2), expected)


def test_prepare_stages_the_same_objects_once_and_checks_new_ones():
    """`prepare` gives the table it made last for the very same loads, base, chain and
    state shape (its checks depend on them alone); any other object, shape or chain is
    checked and staged again; a batch of ready arrays and one that is not (strided,
    float32) give the same numbers through the lean and the general path."""
    from exolink.loads import prepare

    chain = examples.article(axial_inertia=1e-3)
    rng = np.random.default_rng(8)
    n = 50
    q, qd, qdd = _states(rng, chain, n)
    loads = [ex.Load(1, 1, world_point=rng.normal(size=(n, 3)), force=rng.normal(size=(n, 3))),
             ex.Load(2, 2, point=(0.0, 0.0, 0.1), force=(1.0, 2.0, 3.0))]
    base = _random_base(rng, n)
    first, again = (prepare(chain, (n,), loads, base) for _ in range(2))
    assert again.joints is first.joints and again.addresses is first.addresses
    for a, b in zip(first.fields + first.base, again.fields + again.base, strict=True):
        assert a is b
    other = [loads[0], ex.Load(2, 2, point=(0.0, 0.0, 0.1), force=(1.0, 2.0, 3.0))]
    for args in ((chain, (n,), other, base), (chain, (n,), loads, None),
                 (chain, (n,), loads[:1], base), (examples.article(), (n,), loads, base)):
        assert prepare(*args).joints is not first.joints
    with pytest.raises(LoadError):
        prepare(ex.Chain((ex.Link(examples.shin(), examples.thigh()),)), (n,), loads,
                base)  # a chain of one link: link 2 checked again
    with pytest.raises(LoadError):
        prepare(chain, (n + 1,), loads, base)  # sample shapes: checked again
    lean = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, loads=loads, base=base)
    general = ex.inverse_dynamics(chain, q=np.repeat(q, 2, axis=1)[:, ::2],
                                  qd=qd.astype(np.float32).astype(float), qdd=qdd,
                                  loads=loads, base=base)
    np.testing.assert_array_equal(general, ex.inverse_dynamics(
        chain, q=q, qd=qd.astype(np.float32).astype(float), qdd=qdd, loads=loads, base=base))
    assert _rel(lean, ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, loads=loads, base=base,
                                          jit=False)) < 1e-12
    react = ex.base_reaction(chain, q=q, qd=qd, qdd=qdd, loads=loads, base=base)
    assert react.shape == (n, 6)
    assert _rel(react, ex.base_reaction(chain, q=q, qd=qd, qdd=qdd, loads=loads, base=base,
                                        jit=False)) < 1e-12
    bad = q.copy()
    bad[7, 3] = np.nan
    with pytest.raises(ex.ExolinkError, match=r"q is not finite at index \(7, 3\)"):
        ex.inverse_dynamics(chain, q=bad, qd=qd, qdd=qdd, loads=loads, base=base)


@pytest.mark.parametrize("jit", [False, True])
def test_a_freed_base_is_not_taken_for_no_base(jit):
    """`prepare` reuses its last staging only for the very same objects: after a call with
    a temporary `BaseMotion` of 5 samples (freed once the call returns, its weak
    reference then giving None), the same loads and state on a fixed base give one
    state's forces, those of a fresh call, not 5 rows broadcast to the dead base's shape."""
    import gc

    chain = examples.random(7, 3, ("axial", "attachments"))
    rng = np.random.default_rng(0)
    q, qd, qdd = rng.normal(size=(3, chain.dof))
    loads = [ex.Load(1, 1, point=[0.1, 0.0, 0.0], force=[1.0, 2.0, 3.0])]
    fresh = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, jit=jit,
                                loads=[ex.Load(1, 1, point=[0.1, 0.0, 0.0],
                                               force=[1.0, 2.0, 3.0])])
    moved = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, loads=loads, jit=jit,
                                base=ex.BaseMotion(acceleration=rng.normal(size=(5, 3))))
    assert moved.shape == (5, chain.dof)
    gc.collect()
    fixed = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, loads=loads, jit=jit)
    assert fixed.shape == (chain.dof,)
    np.testing.assert_array_equal(fixed, fresh)
    into = np.empty(chain.dof)
    ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, loads=loads, jit=jit,
                        base=ex.BaseMotion(acceleration=rng.normal(size=(5, 3))))
    gc.collect()
    assert ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, loads=loads, jit=jit,
                               out=into) is into
    np.testing.assert_array_equal(into, fresh)
