"""Batched recursive dynamics of a chain: the numeric kernels and their public API.

The kernels (``rnea``, ``crba``, ``energies``) take a compiled `Structure` and plain
arrays over all joints, ``(N, J)``; the public functions take a `Chain` and the free
coordinates, ``(..., dof)``, with keyword-only state. Every algorithm is a pass over
the serial list of joints, so the cost is O(n) in links (the mass matrix, having
n^2 entries, is O(n^2)), and every pass is vectorized over the samples.

Equations are those of ``MODEL.md``: ``Q = M(q) qdd + h(q, qd)`` with ``Q`` the
right-hand sides of the Lagrange equations of the second kind (hinge torques [N*m]
and lengthwise forces [N]).

The public functions run the compiled kernels of `exolink.compiled` when numba is
installed (the ``fast`` extra), and these numpy kernels otherwise, or when the
environment variable ``EXOLINK_NO_JIT`` is set (not ``0``) or ``jit=False`` is passed.
Both give the same numbers to rounding.
"""

from __future__ import annotations

import os

import numpy as np

from .kinematics import joint_angles, joint_shift, rotate, rotate_back, world_frames
from .structure import AXIS, Structure
from .validation import states

__all__ = [
    "bias_forces",
    "compiled_kernels",
    "gravity_forces",
    "inverse_dynamics",
    "kinetic_energy",
    "mass_matrix",
    "potential_energy",
]


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    out[..., 1] = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    out[..., 2] = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out


def _cross_z(v: np.ndarray) -> np.ndarray:
    """``v x e_z``."""
    out = np.zeros_like(v)
    out[..., 0] = v[..., 1]
    out[..., 1] = -v[..., 0]
    return out


def _z_cross(v: np.ndarray) -> np.ndarray:
    """``e_z x v``."""
    return -_cross_z(v)


def _unit(k: int, n: int) -> np.ndarray:
    e = np.zeros((n, 3))
    e[:, k] = 1.0
    return e


def rnea(st: Structure, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, g: float) -> np.ndarray:
    """Recursive Newton-Euler inverse dynamics over all joints.

    Parameters
    ----------
    st : Structure
    q, qd, qdd : ndarray, shape (N, J)
        Joint values, velocities and accelerations (locked joints held: 0 rates).
    g : float
        Gravity along ``-z`` [m/s^2].

    Returns
    -------
    ndarray, shape (N, J)
        The generalized force of every joint [N*m or N].
    """
    n, n_joints = q.shape
    c, s = joint_angles(st, q)
    omega = np.zeros((n, 3))
    domega = np.zeros((n, 3))
    acc = np.zeros((n, 3))
    acc[:, 2] = g  # the support accelerates upwards: gravity on every body
    frames = []
    for j, kind in enumerate(st.kinds):
        d = np.asarray(joint_shift(st, q, j))[..., None]
        acc = acc + d * (_cross_z(domega) + _cross(omega, _cross_z(omega)))
        if kind == "pz":
            acc = acc + 2.0 * qd[:, j, None] * _cross_z(omega)
            acc[:, 2] += qdd[:, j]
        else:
            k, sg = AXIS[kind], st.sign[j]
            acc = rotate_back(k, c[:, j], s[:, j], acc)
            omega = rotate_back(k, c[:, j], s[:, j], omega)
            domega = rotate_back(k, c[:, j], s[:, j], domega)
            omega[:, k] += sg * qd[:, j]
            domega = domega + sg * qd[:, j, None] * _cross(omega, _unit(k, n))
            domega[:, k] += sg * qdd[:, j]
        frames.append((omega, domega, acc))

    force = np.zeros((n, 3))
    moment = np.zeros((n, 3))
    tau = np.empty((n, n_joints))
    for j in range(n_joints - 1, -1, -1):
        b = st.body[j]
        if b is not None:
            omega, domega, acc = frames[j]
            m, h, inertia = st.mass[b], st.first_moment[b], st.inertia[b]
            force = force + m * acc + _cross(domega, h) + _cross(omega, _cross(omega, h))
            moment = moment + domega @ inertia.T + _cross(omega, omega @ inertia.T) + _cross(h, acc)
        kind = st.kinds[j]
        if kind == "pz":
            tau[:, j] = force[:, 2]
        else:
            k = AXIS[kind]
            tau[:, j] = st.sign[j] * moment[:, k]
            force = rotate(k, c[:, j], s[:, j], force)
            moment = rotate(k, c[:, j], s[:, j], moment)
        d = np.asarray(joint_shift(st, q, j))[..., None]
        moment = moment + d * _z_cross(force)
    return tau


def crba(st: Structure, q: np.ndarray) -> np.ndarray:
    """Composite-rigid-body mass matrix over all joints, shape (N, J, J)."""
    n, n_joints = q.shape
    c, s = joint_angles(st, q)
    m_c = np.zeros(n)
    h_c = np.zeros((n, 3))
    i_c = np.zeros((n, 3, 3))
    eye = np.eye(3)
    M = np.zeros((n, n_joints, n_joints))
    # Spatial forces (moment about the origin, force) of columns j >= current joint,
    # expressed in the current joint's child frame.
    cols_m = np.zeros((n, 0, 3))
    cols_f = np.zeros((n, 0, 3))
    for j in range(n_joints - 1, -1, -1):
        b = st.body[j]
        if b is not None:
            m_c = m_c + st.mass[b]
            h_c = h_c + st.first_moment[b]
            i_c = i_c + st.inertia[b]
        kind = st.kinds[j]
        if kind == "pz":
            new_m = _cross(h_c, _unit(2, n))
            new_f = m_c[:, None] * _unit(2, n)
        else:
            k, sg = AXIS[kind], st.sign[j]
            new_m = sg * i_c[:, :, k]
            new_f = sg * _cross(_unit(k, n), h_c)
        cols_m = np.concatenate([new_m[:, None], cols_m], axis=1)
        cols_f = np.concatenate([new_f[:, None], cols_f], axis=1)
        # Row j of M: the joint's motion axis against every column's force.
        if kind == "pz":
            M[:, j, j:] = cols_f[:, :, 2]
        else:
            M[:, j, j:] = st.sign[j] * cols_m[:, :, AXIS[kind]]
        # Carry the composite inertia and the column forces into the parent frame.
        if kind != "pz":
            k = AXIS[kind]
            cols_m = rotate(k, c[:, j], s[:, j], cols_m)
            cols_f = rotate(k, c[:, j], s[:, j], cols_f)
            h_c = rotate(k, c[:, j], s[:, j], h_c)
            # rotate() turns each row: I -> I R^T; on the transpose again -> R I R^T.
            i_c = rotate(k, c[:, j], s[:, j], rotate(k, c[:, j], s[:, j], i_c).transpose(0, 2, 1))
        d = np.broadcast_to(joint_shift(st, q, j), (n,))
        cols_m = cols_m + d[:, None, None] * _z_cross(cols_f)
        p = np.zeros((n, 3))
        p[:, 2] = d
        i_c = (
            i_c
            + (m_c * d * d + 2.0 * d * h_c[:, 2])[:, None, None] * eye
            - m_c[:, None, None] * p[:, :, None] * p[:, None, :]
            - h_c[:, :, None] * p[:, None, :]
            - p[:, :, None] * h_c[:, None, :]
        )
        h_c = h_c + m_c[:, None] * p
    upper = np.triu(M, 1)
    return M + upper.transpose(0, 2, 1)


def velocities(st: Structure, q: np.ndarray, qd: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    """Angular velocity and origin velocity of every joint's child frame, in that frame."""
    n = q.shape[0]
    c, s = joint_angles(st, q)
    omega = np.zeros((n, 3))
    vel = np.zeros((n, 3))
    out = []
    for j, kind in enumerate(st.kinds):
        d = np.asarray(joint_shift(st, q, j))[..., None]
        vel = vel + d * _cross_z(omega)
        if kind == "pz":
            vel[:, 2] += qd[:, j]
        else:
            k = AXIS[kind]
            vel = rotate_back(k, c[:, j], s[:, j], vel)
            omega = rotate_back(k, c[:, j], s[:, j], omega)
            omega[:, k] += st.sign[j] * qd[:, j]
        out.append((omega, vel))
    return out


def kinetic(st: Structure, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """Kinetic energy from the body velocities, shape (N,) [J]."""
    total = np.zeros(q.shape[0])
    for j, (omega, vel) in enumerate(velocities(st, q, qd)):
        b = st.body[j]
        if b is None:
            continue
        m, h, inertia = st.mass[b], st.first_moment[b], st.inertia[b]
        total += 0.5 * (
            m * np.einsum("ni,ni->n", vel, vel)
            + 2.0 * np.einsum("ni,ni->n", vel, _cross(omega, h))
            + np.einsum("ni,ni->n", omega, omega @ inertia.T)
        )
    return total


def potential(st: Structure, q: np.ndarray, g: float) -> np.ndarray:
    """Gravitational potential energy from the world positions, shape (N,) [J]."""
    W, r = world_frames(st, q)
    total = np.zeros(q.shape[0])
    for j, b in enumerate(st.body):
        if b is not None:
            total += g * (st.mass[b] * r[:, j, 2] + W[:, j, 2, :] @ st.first_moment[b])
    return total


# --- public API over free coordinates -------------------------------------------------

_DEFAULT = None  # the compiled module, or False; resolved on the first call


def _import_compiled():
    try:
        from . import compiled
    except ImportError:  # numba is not installed
        return False
    return compiled


def compiled_kernels(jit: bool | None = None):
    """The module of compiled kernels (`exolink.compiled`), or None for numpy.

    Parameters
    ----------
    jit : bool or None
        None: compiled if numba imports and ``EXOLINK_NO_JIT`` is unset (or ``0``).
        True: compiled, or ImportError. False: None (the numpy reference).
    """
    global _DEFAULT
    if jit is None:
        if _DEFAULT is None:
            off = os.environ.get("EXOLINK_NO_JIT", "") not in ("", "0")
            _DEFAULT = False if off else _import_compiled()
        return _DEFAULT or None
    if not jit:
        return None
    module = _import_compiled()
    if not module:
        raise ImportError("jit=True needs numba: pip install 'exolink[fast]'")
    return module



def _free(chain, tau_full: np.ndarray, lead: tuple[int, ...]) -> np.ndarray:
    return tau_full[:, chain.structure.free].reshape(lead + (chain.dof,))


def inverse_dynamics(chain, *, q, qd, qdd, jit: bool | None = None) -> np.ndarray:
    """Generalized forces that produce a motion: ``Q = M(q) qdd + h(q, qd)``.

    Parameters
    ----------
    chain : Chain
    q : array_like, shape (..., dof)
        Generalized coordinates [rad, m], in ``chain.coordinates`` order.
    qd : array_like, shape (..., dof)
        Their velocities [rad/s, m/s].
    qdd : array_like, shape (..., dof)
        Their accelerations [rad/s^2, m/s^2].
    jit : bool or None
        Compiled kernels or numpy (see `compiled_kernels`); None chooses.

    Returns
    -------
    ndarray, shape (..., dof)
        Generalized forces in ``chain.forces`` order: hinge torques [N*m] and
        lengthwise forces [N].

    Examples
    --------
    The article's leg standing straight up, at rest: no torques, and each drive
    carries the weight above it: ``F_2`` the thigh's distal section (4.465 kg * g),
    ``F_1`` the shin's distal section and the whole thigh ((1.455 + 8.93) kg * g).

    >>> import numpy as np
    >>> from exolink import examples, inverse_dynamics
    >>> q = [np.pi / 2, np.pi / 2, 0.08, 0.0, np.pi / 2, np.pi / 2, 0.08]
    >>> Q = inverse_dynamics(examples.article(), q=q, qd=np.zeros(7), qdd=np.zeros(7))
    >>> np.round(Q, 4) + 0.0  # + 0.0 turns -0.0 into 0.0
    array([  0.    ,   0.    , 101.8768,   0.    ,   0.    ,   0.    ,
            43.8016])
    """
    fast = compiled_kernels(jit)
    if fast is not None:
        return fast.inverse_dynamics(chain, q, qd, qdd)
    (q, qd, qdd), lead = states(chain, q=q, qd=qd, qdd=qdd)
    st = chain.structure
    tau = rnea(st, st.full(q), st.full(qd, velocity=True), st.full(qdd, velocity=True), chain.g)
    return _free(chain, tau, lead)


def bias_forces(chain, *, q, qd, jit: bool | None = None) -> np.ndarray:
    """Coriolis, centrifugal and gravity forces ``h(q, qd)``, shape (..., dof) [N*m, N].

    ``jit`` as in `inverse_dynamics`.
    """
    fast = compiled_kernels(jit)
    if fast is not None:
        return fast.inverse_dynamics(chain, q, qd, None, fast.BIAS)
    (q, qd), lead = states(chain, q=q, qd=qd)
    st = chain.structure
    zero = np.zeros_like(q)
    tau = rnea(st, st.full(q), st.full(qd, velocity=True), st.full(zero, velocity=True), chain.g)
    return _free(chain, tau, lead)


def gravity_forces(chain, *, q, jit: bool | None = None) -> np.ndarray:
    """Generalized gravity forces ``dPi/dq``, shape (..., dof) [N*m, N].

    ``jit`` as in `inverse_dynamics`.
    """
    fast = compiled_kernels(jit)
    if fast is not None:
        return fast.inverse_dynamics(chain, q, None, None, fast.GRAVITY)
    (q,), lead = states(chain, q=q)
    st = chain.structure
    zero = st.full(np.zeros_like(q), velocity=True)
    return _free(chain, rnea(st, st.full(q), zero, zero, chain.g), lead)


def mass_matrix(chain, *, q, jit: bool | None = None) -> np.ndarray:
    """The mass (inertia) matrix ``M(q)``, shape (..., dof, dof), symmetric.

    Units follow the coordinates: kg*m^2 between angles, kg between lengths,
    kg*m between an angle and a length. ``jit`` as in `inverse_dynamics`.
    """
    fast = compiled_kernels(jit)
    if fast is not None:
        return fast.mass_matrix(chain, q)
    (q,), lead = states(chain, q=q)
    st = chain.structure
    full = crba(st, st.full(q))
    free = st.free
    return full[:, free[:, None], free[None, :]].reshape(lead + (chain.dof, chain.dof))


def kinetic_energy(chain, *, q, qd) -> np.ndarray:
    """Kinetic energy ``T`` [J], shape (...), from the velocities of the sections."""
    (q, qd), lead = states(chain, q=q, qd=qd)
    st = chain.structure
    return kinetic(st, st.full(q), st.full(qd, velocity=True)).reshape(lead)


def potential_energy(chain, *, q) -> np.ndarray:
    """Gravitational potential energy ``Pi`` [J] (zero at the height of ``A_0``), shape (...)."""
    (q,), lead = states(chain, q=q)
    st = chain.structure
    return potential(st, st.full(q), chain.g).reshape(lead)
