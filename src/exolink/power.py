"""Energy and power in the world frame, with external loads and a moving base.

With a moving base (`exolink.BaseMotion`) the mechanical energy ``E = T + Pi`` is
measured in the world: the velocities of the sections include the base's, the heights
its position and rotation. Its rate is the power of everything that acts on the chain
besides gravity,

    dE/dt = Q . qd + load_power + base_power,

the drives (``Q . qd``, the two drives of hinge ``A_0`` included), the loads
(``sum F_k . v_k + M_k . omega_k``) and the base (``F . v_A0 + M . omega_base`` with
``(F, M)`` the `exolink.base_reaction`). ``docs/loads.md`` derives it; `exolink.simulate`
integrates it as the work ``W``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .checks import states
from .dynamics import base_reaction
from .errors import LoadError
from .kinematics import world_frames
from .loads import BaseMotion, Load, prepare, section_joint
from .reference import velocities

if TYPE_CHECKING:
    from .model import Chain

__all__ = ["base_power", "load_power", "world_energies"]


def _base_arrays(base: BaseMotion | None, lead: tuple[int, ...]) -> tuple[np.ndarray, ...]:
    """Rotation (N, 3, 3), position, velocity, angular velocity (N, 3), world frame."""
    n = int(np.prod(lead, dtype=np.int64))
    if base is None:
        zero = np.zeros((n, 3))
        return np.broadcast_to(np.eye(3), (n, 3, 3)), zero, zero, zero
    try:
        np.broadcast_shapes(lead, base.sample_shape)
    except ValueError:
        raise LoadError([f"base: sample shape {base.sample_shape} does not broadcast with "
                         f"the state's {lead}"]) from None
    if np.broadcast_shapes(lead, base.sample_shape) != lead:
        raise LoadError([f"base: sample shape {base.sample_shape} has more samples than the "
                         f"state's {lead}"])
    return (np.broadcast_to(base.rotation, lead + (3, 3)).reshape(n, 3, 3),
            *(np.broadcast_to(getattr(base, k), lead + (3,)).reshape(n, 3)
              for k in ("position", "velocity", "angular_velocity")))


def _world_motion(chain: Chain, q: ArrayLike, qd: ArrayLike, base: BaseMotion | None):
    """The world pose and velocity of every joint frame, and the leading axes.

    Rotation (N, J, 3, 3), origin (N, J, 3) [m], angular velocity (N, J, 3) [rad/s] and
    origin velocity (N, J, 3) [m/s].
    """
    (q, qd), lead = states(chain, q=q, qd=qd)
    st = chain.structure
    qf, qdf = st.full(q), st.full(qd, velocity=True)
    R, p0, v0, w0 = _base_arrays(base, lead)
    W, r = world_frames(st, qf)
    rel = velocities(st, qf, qdf)
    omega_rel = np.stack([np.einsum("nij,nj->ni", W[:, j], w) for j, (w, _) in enumerate(rel)], 1)
    vel_rel = np.stack([np.einsum("nij,nj->ni", W[:, j], v) for j, (_, v) in enumerate(rel)], 1)
    Wd = np.einsum("nik,njkl->njil", R, W)
    r_b = np.einsum("nik,njk->nji", R, r)  # frame origins from A_0, world axes
    origin = p0[:, None] + r_b
    omega = np.einsum("nik,njk->nji", R, omega_rel) + w0[:, None]
    vel = (v0[:, None] + np.cross(np.broadcast_to(w0[:, None], r_b.shape), r_b)
           + np.einsum("nik,njk->nji", R, vel_rel))
    return Wd, origin, omega, vel, lead


def world_energies(chain: Chain, *, q: ArrayLike, qd: ArrayLike,
                   base: BaseMotion | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Kinetic and potential energy of the chain measured in the world frame.

    With a moving base the velocities of the sections include the base's motion and the
    heights its position and rotation; with ``base=None`` these are `exolink.kinetic_energy`
    and `exolink.potential_energy` (to rounding).

    Parameters
    ----------
    chain : Chain
    q : array_like, shape (..., dof)
        Coordinates [rad, m].
    qd : array_like, shape (..., dof)
        Velocities [rad/s, m/s].
    base : BaseMotion or None
        The motion of frame 0, of the state's sample shape or one sample; None: fixed.

    Returns
    -------
    T, Pi : ndarray, shape (...)
        Kinetic energy and potential energy ``g * sum m z`` (zero at the world's
        ``z = 0``) [J].
    """
    Wd, origin, omega, vel, lead = _world_motion(chain, q, qd, base)
    st = chain.structure
    T = np.zeros(Wd.shape[0])
    Pi = np.zeros(Wd.shape[0])
    for j, b in enumerate(st.body):
        if b is None:
            continue
        m, h, inertia = st.mass[b], st.first_moment[b], st.inertia[b]
        h_w = Wd[:, j] @ h
        i_w = Wd[:, j] @ inertia @ np.swapaxes(Wd[:, j], -1, -2)
        w, v = omega[:, j], vel[:, j]
        T += 0.5 * (m * np.einsum("ni,ni->n", v, v)
                    + 2.0 * np.einsum("ni,ni->n", v, np.cross(w, h_w))
                    + np.einsum("ni,nij,nj->n", w, i_w, w))
        Pi += chain.g * (m * origin[:, j, 2] + h_w[:, 2])
    return T.reshape(lead), Pi.reshape(lead)


def load_power(chain: Chain, *, q: ArrayLike, qd: ArrayLike, loads: Sequence[Load] | None,
               base: BaseMotion | None = None) -> np.ndarray:
    """The power of the loads on the chain, ``sum_k (F_k . v_k + M_k . omega_k)``.

    ``v_k`` is the world velocity of the material point of the section where the load
    acts (for a world point: the point of the section there at that instant) and
    ``omega_k`` the section's angular velocity in the world, both with the base's motion.

    Parameters
    ----------
    chain : Chain
    q, qd : array_like, shape (..., dof)
        Coordinates [rad, m] and velocities [rad/s, m/s], as in `world_energies`.
    loads : sequence of Load or None
        The loads, each of the state's sample shape or one sample.
    base : BaseMotion or None
        The motion of frame 0; None: fixed at the origin.

    Returns
    -------
    ndarray, shape (...)
        Power [W].
    """
    Wd, origin, omega, vel, lead = _world_motion(chain, q, qd, base)
    prepare(chain, lead, loads, None)  # checks links and sample shapes
    n = Wd.shape[0]
    total = np.zeros(n)
    for load in loads or ():
        j = section_joint(chain.structure, load.link, load.section)

        def flat(a: np.ndarray) -> np.ndarray:
            return np.broadcast_to(a, lead + (3,)).reshape(n, 3)

        if load.world_point is None:
            arm = np.einsum("nij,nj->ni", Wd[:, j], flat(load.point))
        else:
            arm = flat(load.world_point) - origin[:, j]
        v = vel[:, j] + np.cross(omega[:, j], arm)
        total += (np.einsum("ni,ni->n", flat(load.force), v)
                  + np.einsum("ni,ni->n", flat(load.moment), omega[:, j]))
    return total.reshape(lead)


def base_power(chain: Chain, *, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike,
               loads: Sequence[Load] | None = None, base: BaseMotion | None = None,
               jit: bool | None = None) -> np.ndarray:
    """The power of the base on the chain, ``F . v_A0 + M . omega_base``.

    ``(F, M)`` is `exolink.base_reaction` (the wrench the base exerts on link 1, the
    moment about ``A_0``); ``v_A0`` and ``omega_base`` the base's velocity and angular
    velocity. The power through hinge ``A_0``'s own drives, ``M . (omega_1 -
    omega_base)``, is ``M_alpha_1 qd_alpha_1 + M_beta_1 qd_beta_1`` and is counted with
    the drives, so that ``dE/dt = Q . qd + load_power + base_power`` (world energies).

    Parameters
    ----------
    chain : Chain
    q, qd, qdd : array_like, shape (..., dof)
        Coordinates [rad, m], velocities [rad/s, m/s], accelerations [rad/s^2, m/s^2].
    loads : sequence of Load or None
        The loads acting at the same time.
    base : BaseMotion or None
        The motion of frame 0; None: fixed (the power is then 0).
    jit : bool or None
        As in `exolink.inverse_dynamics`.

    Returns
    -------
    ndarray, shape (...)
        Power [W].
    """
    react = base_reaction(chain, q=q, qd=qd, qdd=qdd, loads=loads, base=base, jit=jit)
    lead = react.shape[:-1]
    _, _, v0, w0 = _base_arrays(base, lead)
    flat = react.reshape(-1, 6)
    return (np.einsum("ni,ni->n", flat[:, :3], v0)
            + np.einsum("ni,ni->n", flat[:, 3:], w0)).reshape(lead)
