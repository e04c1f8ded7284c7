"""One state per call: inverse dynamics and a simulation's right-hand side.

A call with one state is priced by what surrounds the arithmetic (numba's dispatcher
types and unboxes every argument, ~0.05 us each), so these kernels take as few
arguments as the state needs: the packed chain with its gravity in one more column
(`with_gravity`) instead of the chain, ``g`` and a mode. They run the per-sample
passes of `exolink.compiled.kernels` (`_rnea_sample`, `_crba_sample`, `_cholesky_solve`)
unchanged, so their numbers are those of the batched kernels bit for bit.

- `rnea_state_kernel`: ``Q = M(q) qdd + h(q, qd)`` of one state, the lean path of
  `exolink.inverse_dynamics` (`exolink.lean`) and of `exolink.inverse_dynamics_function`;
  it holds the GIL and its scratch comes in (no allocation, no reference counting).
- `rhs_kernel`: the derivative of a simulation's state ``y = (q, qd, W)`` under
  generalized forces ``Q``, written into a buffer with its scratch passed in: a call
  allocates nothing.
"""

from __future__ import annotations

import numpy as np

from ..jit import jit as _jit
from ..jit import unmanaged as _unmanaged
from .common import angles, forward_status, n_free, result_status
from .kernels import _cholesky_solve, _crba_sample, _rnea_sample
from .packing import BIAS, FULL, SIZES, SLOT, WIDTH

__all__ = ["GRAVITY_COLUMN", "rhs_kernel", "rhs_scratch", "rnea_state_kernel", "state_scratch",
           "with_gravity"]

#: The column of `with_gravity`'s array that holds g [m/s^2] (in every row).
GRAVITY_COLUMN = WIDTH

# One state keeps the GIL, and runs without numba's reference counting (`_unmanaged`,
# ``_nrt=False``: nothing is allocated, the scratch comes in): releasing the GIL and
# taking it back cost ~0.05 us, the counted arrays (a record per argument, atomic counts
# around the calls of compiled helpers, the scratch allocation) ~0.22 us of a 0.64 us
# call (measured).


def with_gravity(P: np.ndarray, g: float, *, writeable: bool = False) -> np.ndarray:
    """The packed chain ``P`` (J, 17) with gravity ``g`` [m/s^2] as column 17.

    The kernels that take ``P`` read its first 17 columns only, so the read-only array
    serves them too (with the same compiled signature: numba's array type has no
    shape). A ``writeable`` one is for `rnea_state_kernel` alone: numba's dispatcher
    types a writeable array from a cache and a read-only one by a slower path (0.04 us
    of a 1 us call); no kernel writes it.
    """
    Pg = np.empty((P.shape[0], WIDTH + 1))
    Pg[:, :WIDTH] = P
    Pg[:, GRAVITY_COLUMN] = g
    Pg.setflags(write=writeable)
    return Pg


def state_scratch(Pg: np.ndarray) -> np.ndarray:
    """The scratch array of `rnea_state_kernel` for the chain ``Pg``, (12 J,) float64."""
    return np.empty(12 * Pg.shape[0])


@_unmanaged
def rnea_state_kernel(Pg, S, q, qd, qdd, out):
    """Inverse dynamics of one state into ``out``: ``M(q) qdd + h(q, qd)``.

    It holds the GIL, so that one scratch array ``S`` per chain serves every call: no
    two calls can run at once (the kernel calls no Python code), and every entry of
    ``S`` is written before it is read.

    Parameters
    ----------
    Pg : ndarray, shape (J, 18)
        The packed chain with gravity (`with_gravity`, writeable).
    S : ndarray, shape (12 J,), C-contiguous float64
        Scratch (`state_scratch`), overwritten: angles, cosines, sines, body wrenches.
    q, qd, qdd : ndarray, shape (dof,), C-contiguous float64
        Coordinates [rad, m], velocities [rad/s, m/s], accelerations [rad/s^2, m/s^2].
    out : ndarray, shape (dof,), C-contiguous float64
        Receives the generalized forces [N*m, N].

    Returns
    -------
    int
        `OK`, `NOT_FINITE` (an input), `OVERFLOW` (a result) or `SIZES` (an array
        not of ``dof`` entries, or ``S`` not of 12 J; nothing is read), as `rnea_kernel`.
    """
    dof, J = n_free(Pg), Pg.shape[0]
    if (out.size != dof or q.size != dof or qd.size != dof or qdd.size != dof
            or S.size != 12 * J):
        return SIZES
    theta, cos, sin, W = S[:J], S[J:2 * J], S[2 * J:3 * J], S[3 * J:].reshape((J, 9))
    bad = angles(Pg, q, 0, 1, dof, theta, cos, sin)
    bad += _rnea_sample(Pg, q, qd, qdd, 0, FULL, Pg[0, GRAVITY_COLUMN], cos, sin, 0, W, out, 0)
    return result_status(bad, out)


def rhs_scratch(Pg: np.ndarray) -> np.ndarray:
    """The scratch array of `rhs_kernel` for the chain ``Pg``: one per simulation run."""
    J, dof = Pg.shape[0], int((Pg[:, SLOT] >= 0).sum())
    return np.empty(15 * J + 6 * dof + dof * dof)


@_jit
def rhs_kernel(Pg, y, Q, rtol, S, out):
    """A simulation's state derivative ``(qd, qdd, Q . qd)`` of ``y = (q, qd, W)``.

    The accelerations as `forward_kernel` computes them for one sample (the same
    operations: the numbers bit for bit), with its scratch arrays in ``S``, so that a
    call allocates nothing.

    Parameters
    ----------
    Pg : ndarray, shape (J, 18)
        The packed chain with gravity (`with_gravity`).
    y : ndarray, shape (2 dof + 1,), C-contiguous float64
        Coordinates [rad, m], velocities [rad/s, m/s] and the inputs' work [J].
    Q : ndarray, shape (dof,), C-contiguous float64
        Generalized forces of the inputs [N*m, N].
    rtol : float
        Singularity threshold, as in `forward_kernel` (dimensionless).
    S : ndarray, C-contiguous float64
        Scratch (`rhs_scratch`).
    out : ndarray, shape (2 dof + 1,), C-contiguous float64
        Receives the velocities, the accelerations [rad/s^2, m/s^2] and the inputs'
        power ``Q . qd`` [W].

    Returns
    -------
    int
        -1; 0 if the mass matrix is singular at that threshold (the accelerations are
        then NaN); ``-1 - status`` for `NOT_FINITE`, `OVERFLOW` or `SIZES` (nothing
        read), as `forward_kernel`.
    """
    dof, J = Q.size, Pg.shape[0]
    if (y.size != 2 * dof + 1 or out.size != y.size or n_free(Pg) != dof
            or S.size != 15 * J + 6 * dof + dof * dof):
        return -1 - SIZES
    W = S[:9 * J].reshape((J, 9))
    C = S[9 * J:12 * J].reshape((J, 3))
    T = S[12 * J:15 * J].reshape((3, J))
    K = S[15 * J:15 * J + 6 * dof].reshape((6, dof))
    M = S[15 * J + 6 * dof:]
    q, qd, qdd = y[:dof], y[dof:2 * dof], out[dof:2 * dof]
    bad = angles(Pg, q, 0, 1, dof, T[0], T[1], T[2])
    bad += _rnea_sample(Pg, q, qd, qd, 0, BIAS, Pg[0, GRAVITY_COLUMN], T[1], T[2], 0, W, qdd, 0)
    _crba_sample(Pg, q, 0, T[1], T[2], 0, C, K, M, 0, dof)
    power = 0.0
    for k in range(dof):
        x, v = Q[k], qd[k]
        bad += x * 0.0
        qdd[k] = x - qdd[k]
        out[k] = v
        power += x * v
    out[2 * dof] = power
    first = -1
    overflow = 0.0
    if not _cholesky_solve(M, qdd, dof, rtol):
        qdd[:] = np.nan
        first = 0
    else:
        for k in range(dof):
            overflow += qdd[k] * 0.0
    return forward_status(bad, overflow, first)
