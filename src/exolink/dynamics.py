"""Batched recursive dynamics of a chain: the public API over the kernel back ends.

The public functions take a `Chain` and the free coordinates, ``(..., dof)``, with
keyword-only state, and hand them to a back end (`exolink.backend`): the compiled
kernels of `exolink.compiled` when numba is installed (the ``fast`` extra), and the
numpy reference kernels of `exolink.reference` otherwise, or when the environment
variable ``EXOLINK_NO_JIT`` is set (not ``0``) or ``jit=False`` is passed. Both give
the same numbers to rounding. Every algorithm is a pass over the serial list of
joints, O(n) in links (the mass matrix, having n^2 entries, O(n^2)).

Equations are those of ``MODEL.md``: ``Q = M(q) qdd + h(q, qd)`` with ``Q`` the
right-hand sides of the Lagrange equations of the second kind (hinge torques [N*m]
and lengthwise forces [N]).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .backend import Mode, backend
from .checks import states
from .reference import kinetic, potential

if TYPE_CHECKING:
    from .model import Chain

__all__ = [
    "bias_forces",
    "gravity_forces",
    "inverse_dynamics",
    "kinetic_energy",
    "mass_matrix",
    "potential_energy",
]


def inverse_dynamics(chain: Chain, *, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike,
                     jit: bool | None = None) -> np.ndarray:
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
        Compiled kernels or numpy (see `exolink.backend.backend`); None chooses.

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
    return backend(jit).inverse_dynamics(chain, q, qd, qdd, Mode.FULL)


def bias_forces(chain: Chain, *, q: ArrayLike, qd: ArrayLike,
                jit: bool | None = None) -> np.ndarray:
    """Coriolis, centrifugal and gravity forces ``h(q, qd)``, shape (..., dof) [N*m, N].

    ``jit`` as in `inverse_dynamics`.
    """
    return backend(jit).inverse_dynamics(chain, q, qd, None, Mode.BIAS)


def gravity_forces(chain: Chain, *, q: ArrayLike, jit: bool | None = None) -> np.ndarray:
    """Generalized gravity forces ``dPi/dq``, shape (..., dof) [N*m, N].

    ``jit`` as in `inverse_dynamics`.
    """
    return backend(jit).inverse_dynamics(chain, q, None, None, Mode.GRAVITY)


def mass_matrix(chain: Chain, *, q: ArrayLike, jit: bool | None = None) -> np.ndarray:
    """The mass (inertia) matrix ``M(q)``, shape (..., dof, dof), symmetric.

    Units follow the coordinates: kg*m^2 between angles, kg between lengths,
    kg*m between an angle and a length. ``jit`` as in `inverse_dynamics`.
    """
    return backend(jit).mass_matrix(chain, q)


def kinetic_energy(chain: Chain, *, q: ArrayLike, qd: ArrayLike) -> np.ndarray:
    """Kinetic energy ``T`` [J], shape (...), from the velocities of the sections."""
    (q, qd), lead = states(chain, q=q, qd=qd)
    st = chain.structure
    return kinetic(st, st.full(q), st.full(qd, velocity=True)).reshape(lead)


def potential_energy(chain: Chain, *, q: ArrayLike) -> np.ndarray:
    """Gravitational potential energy ``Pi`` [J] (zero at the height of ``A_0``), shape (...)."""
    (q,), lead = states(chain, q=q)
    st = chain.structure
    return potential(st, st.full(q), chain.g).reshape(lead)
