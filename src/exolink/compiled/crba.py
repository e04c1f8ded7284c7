"""The batched mass matrix: the composite-rigid-body recursion on `LANES` samples at once.

One sample per SIMD lane (see `exolink.compiled`).

Every sample of a chain takes the same branches (a joint's kind, slot and body do not
depend on the state), so the recursion is written joint by joint with the samples of a
lane block as the innermost loop: scratch arrays ``(quantity, lanes)`` and loops without
branches, which the compiler turns into vector instructions (four samples per 256-bit
instruction here). Only the matrix entries are written sample by sample, each entry
once in the upper and once in the lower triangle, into a block buffer of ``LANES``
matrices that stays in the first-level cache; the block's matrices are then copied to
the output in one sequential pass and checked for finiteness in the buffer. (Written
straight into a large output, the entries of a block were stores 392 bytes apart
spread over the whole pass, each missing the caches, and a last pass re-read the whole
output for the check: from about 5 MB of output on, past the second-level cache, the
kernel took twice its time per sample, and two threads shared the memory traffic.)
Long chains (`LANES_BELOW_DOF`) are
faster sample by sample (`kernels.crba_serial_kernel`, the recursion of `_crba_sample`,
which the forward kernel shares).
"""

from __future__ import annotations

import numpy as np

from ..jit import inline as _inline
from ..jit import jit as _jit
from .common import composite_to_parent, lane_values, n_free
from .packing import (
    HAS_BODY,
    KIND,
    MASS,
    NOT_FINITE,
    OK,
    OVERFLOW,
    PZ,
    RX,
    RY,
    SHIFT,
    SIGN,
    SLOT,
)

#: Samples per lane block.
LANES = 32
#: From this many free coordinates on, the scratch columns of a lane block (``6 * dof *
#: LANES`` floats) and the matrices it writes no longer stay in the caches: going sample
#: by sample (`kernels.crba_serial_kernel`) is faster (measured: from about 50 on).
LANES_BELOW_DOF = 48


# The lane loops index the scratch arrays by (row, lane) with the lane count known at
# run time only: with a constant count the compiler unrolls the loops and then cannot
# vectorize them (it cannot tell that two rows of one array do not overlap); with a
# count known at run time it vectorizes them behind a check of the addresses. (Views of
# the rows would count references, which costs more than the arithmetic.)


@_inline
def _rotate_column(K, ra, rb, k, X, j, L):
    """Rotate rows ``ra, rb`` of force column ``k`` by joint ``j``'s angle, lane by lane.

    ``K`` is (6, dof, L); ``a, b = c a - s b, s a + c b``.
    """
    for i in range(L):
        c, s = X[1, j, i], X[2, j, i]
        x, y = K[ra, k, i], K[rb, k, i]
        K[ra, k, i] = c * x - s * y
        K[rb, k, i] = s * x + c * y


@_jit
def crba_kernel(P, q, out):
    """The mass matrix of the free coordinates, batched, into ``out``.

    Parameters
    ----------
    P : ndarray, shape (J, 17)
        The packed structure (`packed`).
    q : ndarray, shape (N * dof,), C-contiguous float64
        Coordinates [rad, m] of N samples, one after the other.
    out : ndarray, shape (N * dof * dof,), C-contiguous float64
        Receives ``M(q)`` of each sample, row-major, symmetric [kg*m^2, kg*m, kg].

    Returns
    -------
    int
        `OK`, `NOT_FINITE` (``q``) or `OVERFLOW` (an entry of ``M``).

    Notes
    -----
    Any chain; from `LANES_BELOW_DOF` free coordinates on `crba_serial_kernel` is
    faster (`exolink.compiled.mass_matrix` chooses).
    """
    dof = n_free(P)
    J, n = P.shape[0], q.size // dof
    dd = dof * dof
    L = max(1, min(LANES, n))  # known at run time only (see above)
    X = np.empty((3, J, L))  # per joint and lane: angle (a shift's length), cos, sin
    Z = np.empty((10, L))  # the composite body: m, h (3), I (xx, yy, zz, xy, xz, yz)
    K = np.empty((6, dof, L))  # force columns: moment (3), force (3)
    D = np.empty(L)  # per lane: the finiteness check of q, then the shift of a joint [m]
    W = np.empty(L * dd)  # the block's matrices, one after the other, row-major
    bad = 0.0
    over = 0  # entries of M that are not finite
    for b in range(0, n, L):
        count = min(L, n - b)
        for s in range(L):
            D[s] = 0.0
        lane_values(P, q, b, count, dof, X, D)  # unused lanes: the held value
        for s in range(count):
            bad += D[s]
        for r in range(10):
            for s in range(L):
                Z[r, s] = 0.0
        lo = dof  # the columns of the free joints from j on
        for j in range(J - 1, -1, -1):
            kind = int(P[j, KIND])
            if P[j, HAS_BODY] != 0.0:
                for r in range(10):
                    v = P[j, MASS + r]
                    for s in range(L):
                        Z[r, s] += v
            col = int(P[j, SLOT])
            if col >= 0:
                # Column col: the spatial force (moment n, force f) the composite needs
                # for a unit rate of joint j; the columns lo.. are in joint j's frame.
                lo = col
                sg = P[j, SIGN]
                if kind == PZ:
                    for s in range(L):
                        K[0, col, s] = Z[2, s]
                        K[1, col, s] = -Z[1, s]
                        K[2, col, s] = 0.0
                        K[3, col, s] = 0.0
                        K[4, col, s] = 0.0
                        K[5, col, s] = Z[0, s]
                elif kind == RX:
                    for s in range(L):
                        K[0, col, s] = sg * Z[4, s]
                        K[1, col, s] = sg * Z[7, s]
                        K[2, col, s] = sg * Z[8, s]
                        K[3, col, s] = 0.0
                        K[4, col, s] = -sg * Z[3, s]
                        K[5, col, s] = sg * Z[2, s]
                elif kind == RY:
                    for s in range(L):
                        K[0, col, s] = sg * Z[7, s]
                        K[1, col, s] = sg * Z[5, s]
                        K[2, col, s] = sg * Z[9, s]
                        K[3, col, s] = sg * Z[3, s]
                        K[4, col, s] = 0.0
                        K[5, col, s] = -sg * Z[1, s]
                else:
                    for s in range(L):
                        K[0, col, s] = sg * Z[8, s]
                        K[1, col, s] = sg * Z[9, s]
                        K[2, col, s] = sg * Z[6, s]
                        K[3, col, s] = -sg * Z[2, s]
                        K[4, col, s] = sg * Z[1, s]
                        K[5, col, s] = 0.0
                # Row and column col: joint j's motion axis against the columns col..
                axis = 5 if kind == PZ else kind
                rs = 1.0 if kind == PZ else sg
                for c in range(col, dof):
                    for s in range(count):
                        x = rs * K[axis, c, s]
                        W[s * dd + col * dof + c] = x
                        W[s * dd + c * dof + col] = x
            if j == 0:  # every entry written: the block to the output, checked
                first = b * dd
                m = count * dd
                out[first:first + m] = W[:m]  # a copy loop the compiler vectorizes
                for i in range(m):  # (fused with the check, it was slower)
                    over += W[i] - W[i] != 0.0  # NaN for an infinite or NaN entry
                break
            if kind != PZ:
                # Rotate the columns into the parent frame: in the plane (a, b) of the two
                # axes the rotation mixes.
                ia, ib = (kind + 1) % 3, (kind + 2) % 3
                for k in range(lo, dof):
                    _rotate_column(K, 3 + ia, 3 + ib, k, X, j, L)
                    _rotate_column(K, ia, ib, k, X, j, L)
            # Shift the columns by d e_z into the parent frame.
            if kind == PZ or P[j, SHIFT] != 0.0:
                for s in range(L):
                    D[s] = X[0, j, s] if kind == PZ else P[j, SHIFT]
                for k in range(lo, dof):
                    for s in range(L):
                        K[0, k, s] -= D[s] * K[4, k, s]
                        K[1, k, s] += D[s] * K[3, k, s]
            # The composite into the parent frame: the step every kernel shares.
            prismatic = kind == PZ
            for s in range(L):
                (Z[0, s], Z[1, s], Z[2, s], Z[3, s], Z[4, s], Z[5, s], Z[6, s], Z[7, s],
                 Z[8, s], Z[9, s]) = composite_to_parent(
                    kind, 1.0 if prismatic else X[1, j, s], 0.0 if prismatic else X[2, j, s],
                    X[0, j, s] if prismatic else P[j, SHIFT], Z[0, s], Z[1, s], Z[2, s],
                    Z[3, s], Z[4, s], Z[5, s], Z[6, s], Z[7, s], Z[8, s], Z[9, s])
    return NOT_FINITE if bad != 0.0 else (OK if over == 0 else OVERFLOW)
