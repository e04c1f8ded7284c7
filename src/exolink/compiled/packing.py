"""The chain packed for the compiled kernels."""

from __future__ import annotations

import numpy as np

from ..structure import JointKind, Mode, Structure

#: Columns of a packed joint row (see `packed`).
KIND, SHIFT, SIGN, OFFSET, HELD, SLOT, HAS_BODY, MASS = range(8)
H0 = 8  # first moment m*c: columns 8, 9, 10 [kg*m]
I0 = 11  # inertia about the frame origin: xx, yy, zz, xy, xz, yz in 11..16 [kg*m^2]
WIDTH = 17

#: Joint kind codes in the ``KIND`` column (`JointKind`), as the plain integers numba sees.
RX, RY, RZ, PZ = int(JointKind.RX), int(JointKind.RY), int(JointKind.RZ), int(JointKind.PZ)
#: Modes of `rnea_kernel` (`Mode`): Q = M qdd + h; h(q, qd) (qdd = 0); gravity only.
FULL, BIAS, GRAVITY = int(Mode.FULL), int(Mode.BIAS), int(Mode.GRAVITY)


def packed(st: Structure) -> np.ndarray:
    """The structure as one array, shape (J, 17), one row per elementary joint.

    Columns: kind code (`JointKind`: 0 RX, 1 RY, 2 RZ, 3 PZ), shift [m], sign, offset [rad],
    held value [rad, m], slot (index among the free coordinates, -1 if locked),
    has-body flag, body mass [kg], first moment (3) [kg*m], inertia about the frame
    origin ``xx, yy, zz, xy, xz, yz`` [kg*m^2].
    """
    J = st.n_joints
    P = np.zeros((J, WIDTH))
    slot = np.full(J, -1.0)
    slot[st.free] = np.arange(len(st.free))
    for j, kind in enumerate(st.kinds):
        P[j, :SLOT + 1] = (int(kind), st.shift[j], st.sign[j], st.offset[j],
                           0.0 if np.isnan(st.held[j]) else st.held[j], slot[j])
        b = st.body[j]
        if b is not None:
            inertia = st.inertia[b]
            P[j, HAS_BODY] = 1.0
            P[j, MASS] = st.mass[b]
            P[j, H0:H0 + 3] = st.first_moment[b]
            P[j, I0:I0 + 6] = (inertia[0, 0], inertia[1, 1], inertia[2, 2],
                               inertia[0, 1], inertia[0, 2], inertia[1, 2])
    P.setflags(write=False)
    return P


#: Samples per block: the angles of a block are computed together.
BLOCK = 64

#: What a kernel returns (forward kernels: ``-1 - status`` for these, else the first
#: singular sample or -1): all results written; an input read is not finite; the inputs
#: are finite but a result is not (they overflow); the arrays' sizes do not fit the
#: chain or one another (nothing read).
OK, NOT_FINITE, OVERFLOW, SIZES = 0, 1, 2, 3
