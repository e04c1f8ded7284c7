"""The numpy reference back end: recursive dynamics as vectorized passes over the joints.

The kernels (``rnea``, ``crba``, ``velocities``, ``kinetic``, ``potential``) take a
compiled `Structure` and plain arrays over all joints, ``(N, J)``. Every algorithm is a
pass over the serial list of joints, so the cost is O(n) in links (the mass matrix,
having n^2 entries, is O(n^2)), and every pass is vectorized over the samples.

The module is a `exolink.backend.Backend`: `inverse_dynamics`, `mass_matrix` and
`forward_dynamics` take a `Chain` and its free coordinates, ``(..., dof)``, checked
here; `exolink.compiled` is the other implementation of the same contract and is
tested against this one. Equations are those of ``docs/conventions.md``:
``Q = M(q) qdd + h(q, qd)``.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import ArrayLike

from .checks import finite_result, require_type, result_into, states, thread_count
from .kinematics import joint_angles, joint_shift, rotate, rotate_back, world_frames
from .loads import (
    BaseMotion,
    Load,
    Prepared,
    broadcast_states,
    in_frame0,
    prepare,
    to_world,
)
from .model import Chain
from .structure import Mode, Structure

__all__ = [
    "base_reaction",
    "crba",
    "forward_dynamics",
    "inverse_dynamics",
    "kinetic",
    "mass_matrix",
    "potential",
    "rnea",
    "solve",
    "state_function",
    "velocities",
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


def _load_wrenches(st: Structure, q: np.ndarray, joints: np.ndarray,
                   values: np.ndarray) -> dict:
    """``{joint: (force, moment)}``: the loads on the body of each joint, in its child frame.

    The moment is about the frame's origin, summed per joint, shapes (N, 3); from the
    loads in frame 0 (`exolink.loads.in_frame0`).
    """
    W, r = world_frames(st, q)
    out: dict = {}
    for k, (j, world) in enumerate(joints[:, :2]):
        Wj = W[:, j]
        f0, m0, p = (values[:, k, 3 * i:3 * i + 3] for i in range(3))
        f = np.einsum("nji,nj->ni", Wj, f0)
        p = np.einsum("nji,nj->ni", Wj, p - r[:, j]) if world else p
        moment = _cross(p, f) + np.einsum("nji,nj->ni", Wj, m0)
        if j in out:
            f, moment = out[j][0] + f, out[j][1] + moment
        out[j] = (f, moment)
    return out


def rnea(st: Structure, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, g: float,
         prep: Prepared | None = None, reaction: bool = False):
    """Recursive Newton-Euler inverse dynamics over all joints.

    Parameters
    ----------
    st : Structure
    q, qd, qdd : ndarray, shape (N, J)
        Joint values, velocities and accelerations (locked joints held: 0 rates).
    g : float
        Gravity along ``-z`` [m/s^2].
    prep : Prepared or None
        Loads and a moving base (`exolink.loads.prepare`, N samples); None:
        none and a fixed base (``g`` is then the support's upward acceleration; with a
        base, ``prep.base`` carries it).
    reaction : bool
        Also return the base reaction in frame 0.

    Returns
    -------
    tau : ndarray, shape (N, J)
        The generalized force of every joint [N*m or N].
    reaction : ndarray, shape (N, 6)
        Only with ``reaction=True``: the force [N] and the moment about ``A_0`` [N*m] that
        frame 0 exerts on link 1, in frame 0.
    """
    n, n_joints = q.shape
    c, s = joint_angles(st, q)
    omega = np.zeros((n, 3))
    domega = np.zeros((n, 3))
    acc = np.zeros((n, 3))
    acc[:, 2] = g  # the support accelerates upwards: gravity on every body
    ext = {}
    if prep is not None:
        base, values = in_frame0(prep, g)
        if base is not None:
            omega, domega, acc = (base[:, 3 * i:3 * i + 3].copy() for i in range(3))
        if len(prep.joints):
            ext = _load_wrenches(st, q, prep.joints, values)
    frames = []
    for j, kind in enumerate(st.kinds):
        d = np.asarray(joint_shift(st, q, j))[..., None]
        acc = acc + d * (_cross_z(domega) + _cross(omega, _cross_z(omega)))
        if kind.prismatic:
            acc = acc + 2.0 * qd[:, j, None] * _cross_z(omega)
            acc[:, 2] += qdd[:, j]
        else:
            k, sg = kind.axis, st.sign[j]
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
            if j in ext:
                force = force - ext[j][0]
                moment = moment - ext[j][1]
        kind = st.kinds[j]
        if kind.prismatic:
            tau[:, j] = force[:, 2]
        else:
            k = kind.axis
            tau[:, j] = st.sign[j] * moment[:, k]
            force = rotate(k, c[:, j], s[:, j], force)
            moment = rotate(k, c[:, j], s[:, j], moment)
        d = np.asarray(joint_shift(st, q, j))[..., None]
        moment = moment + d * _z_cross(force)
    if reaction:
        return tau, np.concatenate([force, moment], axis=1)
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
        if kind.prismatic:
            new_m = _cross(h_c, _unit(2, n))
            new_f = m_c[:, None] * _unit(2, n)
        else:
            k, sg = kind.axis, st.sign[j]
            new_m = sg * i_c[:, :, k]
            new_f = sg * _cross(_unit(k, n), h_c)
        cols_m = np.concatenate([new_m[:, None], cols_m], axis=1)
        cols_f = np.concatenate([new_f[:, None], cols_f], axis=1)
        # Row j of M: the joint's motion axis against every column's force.
        if kind.prismatic:
            M[:, j, j:] = cols_f[:, :, 2]
        else:
            M[:, j, j:] = st.sign[j] * cols_m[:, :, kind.axis]
        # Carry the composite inertia and the column forces into the parent frame.
        if not kind.prismatic:
            k = kind.axis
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
        if kind.prismatic:
            vel[:, 2] += qd[:, j]
        else:
            k = kind.axis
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


# --- the Backend contract over a chain's free coordinates -----------------------------


def inverse_dynamics(chain: Chain, q: ArrayLike, qd: ArrayLike | None, qdd: ArrayLike | None,
                     mode: Mode = Mode.FULL, *, loads: Sequence[Load] | None = None,
                     base: BaseMotion | None = None, threads: int = 1,
                     out: np.ndarray | None = None) -> np.ndarray:
    """Inverse dynamics, bias or gravity forces, with external loads and a moving base.

    `exolink.inverse_dynamics` (``mode`` `Mode.FULL`), `exolink.bias_forces`
    (`Mode.BIAS`, ``qdd`` ignored) or `exolink.gravity_forces` (`Mode.GRAVITY`, ``qd``
    and ``qdd`` ignored), with external ``loads`` and a moving ``base``
    (`exolink.loads`; none and a fixed base by default).

    Shapes and units as there: ``(..., dof)`` [rad, m, /s, /s^2] -> ``(..., dof)`` [N*m, N].
    ``threads`` is checked; numpy runs in the calling thread. The result is copied into
    ``out`` if given (`exolink.checks.result_into`).
    """
    thread_count(threads)
    return _rnea_free(chain, q, qd, qdd, mode, loads, base, reaction=False, out=out)


def state_function(chain: Chain) -> Callable[[ArrayLike, ArrayLike, ArrayLike], np.ndarray]:
    """``inverse_dynamics(chain, q, qd, qdd)`` as a function of the state alone.

    `exolink.inverse_dynamics_function` on the numpy kernels: shapes and units as in
    `inverse_dynamics`.

    Raises
    ------
    ArgumentTypeError
        If ``chain`` is not a `Chain`.
    """
    require_type(chain, Chain, "chain", "an exolink Chain")
    return functools.partial(inverse_dynamics, chain)


def base_reaction(chain: Chain, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, *,
                  loads: Sequence[Load] | None = None, base: BaseMotion | None = None,
                  threads: int = 1, out: np.ndarray | None = None) -> np.ndarray:
    """`exolink.base_reaction`: ``(..., dof)`` states -> ``(..., 6)``, copied into ``out``.

    The force [N] and the moment about ``A_0`` [N*m], world frame, that the base exerts
    on link 1. ``threads`` is checked; numpy runs in the calling thread.
    """
    thread_count(threads)
    return _rnea_free(chain, q, qd, qdd, Mode.FULL, loads, base, reaction=True, out=out)


def _rnea_free(chain: Chain, q: ArrayLike, qd: ArrayLike | None, qdd: ArrayLike | None,
               mode: Mode, loads: Sequence[Load] | None, base: BaseMotion | None,
               reaction: bool, out: np.ndarray | None) -> np.ndarray:
    named: dict[str, ArrayLike | None] = {"q": q}
    if mode < Mode.GRAVITY:
        named["qd"] = qd
    if mode == Mode.FULL:
        named["qdd"] = qdd
    require_type(chain, Chain, "chain", "an exolink Chain")
    arrays, lead = states(chain, **named)
    prep = None
    if loads or base is not None or reaction:
        prep = prepare(chain, lead, loads, base)
        arrays = broadcast_states(arrays, lead, prep.lead)
        lead = prep.lead
    zero = np.zeros_like(arrays[0])
    q, qd, qdd = arrays + [zero] * (3 - len(arrays))
    st = chain.structure
    Q = rnea(st, st.full(q), st.full(qd, velocity=True), st.full(qdd, velocity=True),
             chain.g, prep, reaction)
    if reaction:
        assert prep is not None, "a reaction is always prepared"
        return result_into(out, finite_result(chain, to_world(prep, Q[1]).reshape(lead + (6,)),
                                              named, "base reaction"), named)
    return result_into(out, finite_result(chain, Q[:, st.free].reshape(lead + (chain.dof,)),
                                          named), named)


def mass_matrix(chain: Chain, q: ArrayLike, *, threads: int = 1,
                out: np.ndarray | None = None) -> np.ndarray:
    """`exolink.mass_matrix`: ``(..., dof)`` [rad, m] -> ``(..., dof, dof)`` [kg*m^2, kg*m, kg].

    ``threads`` is checked; numpy runs in the calling thread. Copied into ``out`` if given.
    """
    thread_count(threads)
    require_type(chain, Chain, "chain", "an exolink Chain")
    named = {"q": q}
    (q,), lead = states(chain, q=q)
    st = chain.structure
    full = crba(st, st.full(q))
    free = st.free
    M = full[:, free[:, None], free[None, :]].reshape(lead + (chain.dof, chain.dof))
    return result_into(out, finite_result(chain, M, named, "M"), named)


def _cholesky_solve(L: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Solve ``L L^T x = b`` for every sample: L (N, n, n) lower, b (N, n).

    LAPACK's ``potrs`` per sample: about 1 us each, so the single states of a
    simulation pay no batching overhead.
    """
    from scipy.linalg import lapack  # imported on the first solve: 0.3-0.5 s

    x = np.empty_like(b)
    for k in range(b.shape[0]):
        x[k], info = lapack.dpotrs(L[k], b[k], lower=1)
        if info != 0:  # pragma: no cover - potrs fails only on bad arguments
            raise RuntimeError(f"LAPACK dpotrs failed with info = {info}")
    return x


def solve(M: np.ndarray, b: np.ndarray, rtol: float) -> tuple[np.ndarray, int]:
    """Solve ``M x = b`` per sample where ``M`` passes the eigenvalue test, by Cholesky.

    Parameters
    ----------
    M : ndarray, shape (N, dof, dof)
        Symmetric mass matrices [kg*m^2, kg*m, kg].
    b : ndarray, shape (N, dof)
        Right-hand sides ``Q - h`` [N*m, N].
    rtol : float
        A sample whose ``M`` is not positive definite, or whose 2-norm condition number
        ``lambda_max / lambda_min`` exceeds ``1 / rtol``, is singular (dimensionless).

    Returns
    -------
    x : ndarray, shape (N, dof)
        The solutions [rad/s^2, m/s^2]; NaN in singular samples.
    first_singular : int
        Index of the first singular sample, or -1.
    """
    w = np.linalg.eigvalsh(M)
    limit = 1.0 / rtol
    bad = np.flatnonzero(~(w[:, 0] > 0) | (w[:, -1] > limit * w[:, 0]))
    if not bad.size:
        return _cholesky_solve(np.linalg.cholesky(M), b), -1
    x = np.full(b.shape, np.nan)
    ok = np.ones(len(b), dtype=bool)
    ok[bad] = False
    x[ok] = _cholesky_solve(np.linalg.cholesky(M[ok]), b[ok])
    return x, int(bad[0])


def forward_dynamics(chain: Chain, q: ArrayLike, qd: ArrayLike, Q: ArrayLike,
                     rtol: float, *, loads: Sequence[Load] | None = None,
                     base: BaseMotion | None = None, threads: int = 1,
                     out: np.ndarray | None = None) -> tuple[np.ndarray, int]:
    """Accelerations ``M(q)^-1 (Q - h(q, qd))`` [rad/s^2, m/s^2] and the first singular sample.

    As `exolink.backend.Backend.forward_dynamics` says.

    The mass matrix (`crba`), the bias forces (`rnea` with ``qdd = 0``, with the
    ``loads`` and the ``base``), then `solve`, whose singularity test ``rtol`` is
    (dimensionless). ``threads`` is checked; numpy runs in the calling thread. The
    accelerations are copied into ``out`` if given.
    """
    thread_count(threads)
    require_type(chain, Chain, "chain", "an exolink Chain")
    named = {"q": q, "qd": qd, "Q": Q}
    (q, qd, Q), lead = states(chain, q=q, qd=qd, Q=Q)
    if loads or base is not None:
        prep = prepare(chain, lead, loads, base)
        q, qd, Q = broadcast_states([q, qd, Q], lead, prep.lead)
        lead = prep.lead
    q, qd, Q = (a.reshape(lead + (chain.dof,)) for a in (q, qd, Q))  # errors name samples
    M = mass_matrix(chain, q)
    h = inverse_dynamics(chain, q, qd, None, Mode.BIAS, loads=loads, base=base)
    qdd, first = solve(M.reshape(-1, chain.dof, chain.dof), (Q - h).reshape(-1, chain.dof),
                       rtol)
    regular = np.ones(len(qdd), dtype=bool)
    regular[np.flatnonzero(np.isnan(qdd).all(axis=-1)) if first >= 0 else []] = False
    finite_result(chain, qdd[regular], named, "accelerations")
    return result_into(out, qdd.reshape(lead + (chain.dof,)), named), first
