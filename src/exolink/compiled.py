"""Compiled batched kernels (numba): inverse dynamics, mass matrix, forward dynamics.

The same recursions as the reference kernels of `exolink.dynamics` (``rnea``,
``crba``), written as scalar loops over samples and joints. Every joint of a
`Structure` is elementary: a rotation about one axis mixes only two components of a
vector, and a shift is along ``z`` alone, so a joint costs a handful of operations and
a pass is O(J) per sample (the mass matrix, with J^2 entries, O(J^2)).

The kernels (``*_kernel``) take the chain packed into one array (`packed`) and the
*free* coordinates of N samples as flat C-contiguous float64 arrays, ``(N * dof,)``;
locked joints are held inside the kernel. Inputs are checked for finiteness while
they are read; a non-finite entry raises ``ValueError`` (the wrappers below then name
the argument and the index). The joint angles of a block of samples are turned into
cosines and sines together, in a loop the compiler vectorizes; the recursions run
per sample. Compiled code is cached on disk (``cache=True``); each kernel compiles on
its first call only, with one signature.

The wrappers (`inverse_dynamics`, `mass_matrix`, `forward_dynamics`) take a `Chain`
and arrays ``(..., dof)`` like the public functions, with a short path for arrays
that need no conversion (a controller's single state). This module imports numba;
`exolink.dynamics` imports it only when numba is installed and ``EXOLINK_NO_JIT`` is
not set.
"""

from __future__ import annotations

import math
import weakref

import numba
import numpy as np

from .structure import Structure
from .validation import states

__all__ = [
    "aba_kernel",
    "crba_kernel",
    "forward_dynamics",
    "forward_kernel",
    "inverse_dynamics",
    "mass_matrix",
    "packed",
    "rnea_kernel",
]

#: Columns of a packed joint row (see `packed`).
KIND, SHIFT, SIGN, OFFSET, HELD, SLOT, HAS_BODY, MASS = range(8)
H0 = 8  # first moment m*c: columns 8, 9, 10 [kg*m]
I0 = 11  # inertia about the frame origin: xx, yy, zz, xy, xz, yz in 11..16 [kg*m^2]
WIDTH = 17
_KIND_CODE = {"rx": 0, "ry": 1, "rz": 2, "pz": 3}

#: Modes of `rnea_kernel`: Q = M qdd + h; h(q, qd) (qdd = 0); gravity only (qd = qdd = 0).
FULL, BIAS, GRAVITY = 0, 1, 2


def packed(st: Structure) -> np.ndarray:
    """The structure as one array, shape (J, 17), one row per elementary joint.

    Columns: kind code (0 rx, 1 ry, 2 rz, 3 pz), shift [m], sign, offset [rad],
    held value [rad, m], slot (index among the free coordinates, -1 if locked),
    has-body flag, body mass [kg], first moment (3) [kg*m], inertia about the frame
    origin ``xx, yy, zz, xy, xz, yz`` [kg*m^2].
    """
    J = st.n_joints
    P = np.zeros((J, WIDTH))
    slot = np.full(J, -1.0)
    slot[st.free] = np.arange(len(st.free))
    for j, kind in enumerate(st.kinds):
        P[j, :SLOT + 1] = (_KIND_CODE[kind], st.shift[j], st.sign[j], st.offset[j],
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


_jit = numba.njit(cache=True, error_model="numpy", nogil=True)
# The per-sample passes are inlined into the kernels: a call between compiled functions
# passes every array as a struct and counts references on it, which costs as much as
# the arithmetic of a short chain. (The articulated-body pass is not: it is used for
# long chains only, where that cost is small, and inlining it triples its compile time.)
_inline = numba.njit(cache=True, error_model="numpy", nogil=True, inline="always")

# Cosines and sines of a block of joint angles at once, in a loop without branches or
# calls that the compiler vectorizes (libm's sin and cos are scalar calls, most of the
# cost of a pass otherwise): Cody-Waite reduction by pi/2 in three parts, then fdlibm's
# minimax polynomials on [-pi/4, pi/4], errors of about 1 ulp; libm beyond |x| = 1e5.
_TWO_OVER_PI = 6.36619772367581382433e-01
_PIO2_1 = 1.57079632673412561417e+00  # pi/2 in three parts of 33 bits
_PIO2_2 = 6.07710050630396597660e-11
_PIO2_3 = 2.02226624871116645580e-21
_S1, _S2, _S3 = -1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04
_S4, _S5, _S6 = 2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10
_C1, _C2, _C3 = 4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05
_C4, _C5, _C6 = -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11
_REDUCED = 1e5  # |x| below which the three-part reduction is exact enough

#: Samples per block: the angles of a block are computed together.
BLOCK = 64

#: From this many free coordinates on, forward dynamics uses the articulated-body
#: algorithm (O(n)) instead of the mass matrix and Cholesky (O(n^3), cheaper for short
#: chains): measured crossover at about 20-30 coordinates.
ABA_FROM_DOF = 24


@_jit
def sincos_into(x, cos, sin, n):
    """``cos[i], sin[i] = cos(x[i]), sin(x[i])`` [x in rad] for ``i < n``."""
    for i in range(n):
        xi = x[i]
        k = math.floor(xi * _TWO_OVER_PI + 0.5)
        r = ((xi - k * _PIO2_1) - k * _PIO2_2) - k * _PIO2_3
        z = r * r
        sn = r + r * z * (_S1 + z * (_S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))))
        cs = 1.0 - 0.5 * z + z * z * (_C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (_C5 + z * _C6)))))
        quadrant = np.int64(k) & 3
        swap = (quadrant & 1) == 1
        a = sn if swap else cs
        b = cs if swap else sn
        cos[i] = -a if (quadrant == 1 or quadrant == 2) else a
        sin[i] = -b if quadrant >= 2 else b
    for i in range(n):
        if not abs(x[i]) < _REDUCED:  # large or not finite
            cos[i] = math.cos(x[i])
            sin[i] = math.sin(x[i])


@_inline
def _angles(P, q, base, count, dof, theta, cos, sin):
    """Cosines and sines of the joint angles of ``count`` samples from ``q[base:]``.

    Entry ``s * J + j`` is joint ``j`` of sample ``s`` (a prismatic joint's entry is
    not used). Returns 0.0, or NaN if a coordinate is not finite.
    """
    J = P.shape[0]
    bad = 0.0
    for s in range(count):
        for j in range(J):
            slot = int(P[j, SLOT])
            if slot >= 0:
                x = q[base + s * dof + slot]
                bad += x * 0.0
            else:
                x = P[j, HELD]
            theta[s * J + j] = P[j, OFFSET] + P[j, SIGN] * x
    sincos_into(theta, cos, sin, count * J)
    return bad


@_inline
def _joint_state(P, j, q, qd, qdd, base, mode):
    """Value, rate and acceleration of joint ``j`` for the sample at ``base``; check."""
    slot = int(P[j, SLOT])
    if slot < 0:
        return P[j, HELD], 0.0, 0.0, 0.0
    x = q[base + slot]
    v = qd[base + slot] if mode < GRAVITY else 0.0
    a = qdd[base + slot] if mode == FULL else 0.0
    return x, v, a, x * 0.0 + v * 0.0 + a * 0.0


@_inline
def _rnea_sample(P, q, qd, qdd, base, mode, g, cos, sin, cbase, W, out, obase):
    """One sample of inverse dynamics; returns 0.0, or NaN if an input is not finite.

    ``cos[cbase + j], sin[cbase + j]``: joint ``j``'s angle (`_angles`).
    """
    J = P.shape[0]
    bad = 0.0
    w0 = w1 = w2 = 0.0  # angular velocity
    e0 = e1 = e2 = 0.0  # angular acceleration
    a0 = a1 = 0.0  # acceleration of the origin (gravity as a support acceleration)
    a2 = g
    for j in range(J):
        kind = int(P[j, KIND])
        x, v, acc, chk = _joint_state(P, j, q, qd, qdd, base, mode)
        bad += chk
        d = P[j, SHIFT]
        if kind == 3:
            d += x
        if d != 0.0:
            a0 += d * (e1 + w0 * w2)
            a1 += d * (w1 * w2 - e0)
            a2 -= d * (w0 * w0 + w1 * w1)
        c, s = 1.0, 0.0
        if kind == 3:
            a0 += 2.0 * v * w1
            a1 -= 2.0 * v * w0
            a2 += acc
        else:
            sg = P[j, SIGN]
            c, s = cos[cbase + j], sin[cbase + j]
            u, ua = sg * v, sg * acc
            if kind == 0:  # about x: mixes y, z
                a1, a2 = c * a1 + s * a2, c * a2 - s * a1
                w1, w2 = c * w1 + s * w2, c * w2 - s * w1
                e1, e2 = c * e1 + s * e2, c * e2 - s * e1
                w0 += u
                e0 += ua
                e1 += u * w2
                e2 -= u * w1
            elif kind == 1:  # about y: mixes z, x
                a2, a0 = c * a2 + s * a0, c * a0 - s * a2
                w2, w0 = c * w2 + s * w0, c * w0 - s * w2
                e2, e0 = c * e2 + s * e0, c * e0 - s * e2
                w1 += u
                e1 += ua
                e2 += u * w0
                e0 -= u * w2
            else:  # about z: mixes x, y
                a0, a1 = c * a0 + s * a1, c * a1 - s * a0
                w0, w1 = c * w0 + s * w1, c * w1 - s * w0
                e0, e1 = c * e0 + s * e1, c * e1 - s * e0
                w2 += u
                e2 += ua
                e0 += u * w1
                e1 -= u * w0
        W[j, 0] = c
        W[j, 1] = s
        W[j, 2] = d
        if P[j, HAS_BODY] != 0.0:
            m = P[j, MASS]
            h0, h1, h2 = P[j, H0], P[j, H0 + 1], P[j, H0 + 2]
            ixx, iyy, izz = P[j, I0], P[j, I0 + 1], P[j, I0 + 2]
            ixy, ixz, iyz = P[j, I0 + 3], P[j, I0 + 4], P[j, I0 + 5]
            # f = m a + e x h + w x (w x h)
            t0 = w1 * h2 - w2 * h1
            t1 = w2 * h0 - w0 * h2
            t2 = w0 * h1 - w1 * h0
            W[j, 3] = m * a0 + e1 * h2 - e2 * h1 + w1 * t2 - w2 * t1
            W[j, 4] = m * a1 + e2 * h0 - e0 * h2 + w2 * t0 - w0 * t2
            W[j, 5] = m * a2 + e0 * h1 - e1 * h0 + w0 * t1 - w1 * t0
            # n = I e + w x (I w) + h x a
            l0 = ixx * w0 + ixy * w1 + ixz * w2
            l1 = ixy * w0 + iyy * w1 + iyz * w2
            l2 = ixz * w0 + iyz * w1 + izz * w2
            W[j, 6] = ixx * e0 + ixy * e1 + ixz * e2 + w1 * l2 - w2 * l1 + h1 * a2 - h2 * a1
            W[j, 7] = ixy * e0 + iyy * e1 + iyz * e2 + w2 * l0 - w0 * l2 + h2 * a0 - h0 * a2
            W[j, 8] = ixz * e0 + iyz * e1 + izz * e2 + w0 * l1 - w1 * l0 + h0 * a1 - h1 * a0
    f0 = f1 = f2 = 0.0
    n0 = n1 = n2 = 0.0
    for j in range(J - 1, -1, -1):
        if P[j, HAS_BODY] != 0.0:
            f0 += W[j, 3]
            f1 += W[j, 4]
            f2 += W[j, 5]
            n0 += W[j, 6]
            n1 += W[j, 7]
            n2 += W[j, 8]
        kind = int(P[j, KIND])
        c, s = W[j, 0], W[j, 1]
        if kind == 3:
            tau = f2
        elif kind == 0:
            tau = P[j, SIGN] * n0
            f1, f2 = c * f1 - s * f2, s * f1 + c * f2
            n1, n2 = c * n1 - s * n2, s * n1 + c * n2
        elif kind == 1:
            tau = P[j, SIGN] * n1
            f2, f0 = c * f2 - s * f0, s * f2 + c * f0
            n2, n0 = c * n2 - s * n0, s * n2 + c * n0
        else:
            tau = P[j, SIGN] * n2
            f0, f1 = c * f0 - s * f1, s * f0 + c * f1
            n0, n1 = c * n0 - s * n1, s * n0 + c * n1
        slot = int(P[j, SLOT])
        if slot >= 0:
            out[obase + slot] = tau
        d = W[j, 2]
        n0 -= d * f1
        n1 += d * f0
    return bad


@_inline
def _dof(P):
    n = 0
    for j in range(P.shape[0]):
        if P[j, SLOT] >= 0.0:
            n += 1
    return n


@_jit
def rnea_kernel(P, q, qd, qdd, g, mode, out):
    """Inverse dynamics of the free coordinates, batched, into ``out``.

    Parameters
    ----------
    P : ndarray, shape (J, 17)
        The packed structure (`packed`).
    q, qd, qdd : ndarray, shape (N * dof,), C-contiguous float64
        Coordinates [rad, m], velocities [rad/s, m/s], accelerations [rad/s^2, m/s^2]
        of N samples, one after the other.
        With ``mode`` `BIAS`, ``qdd`` is not read; with `GRAVITY`, neither ``qd`` nor
        ``qdd`` (pass ``q``).
    g : float
        Gravity along ``-z`` [m/s^2].
    mode : int
        `FULL` (``M qdd + h``), `BIAS` (``h``) or `GRAVITY` (gravity forces).
    out : ndarray, shape (N * dof,), C-contiguous float64
        Receives the generalized forces [N*m, N].

    Raises
    ------
    ValueError
        If an input read is not finite.
    """
    dof = _dof(P)
    J, n = P.shape[0], q.size // dof
    m = min(n, BLOCK) * J
    T = np.empty(3 * m + 9 * J)  # one allocation: angles, cosines, sines, body wrenches
    theta, cos, sin, W = T[:m], T[m:2 * m], T[2 * m:3 * m], T[3 * m:].reshape((J, 9))
    bad = 0.0
    for b in range(0, n, BLOCK):
        count = min(BLOCK, n - b)
        bad += _angles(P, q, b * dof, count, dof, theta, cos, sin)
        for s in range(count):
            i = (b + s) * dof
            bad += _rnea_sample(P, q, qd, qdd, i, mode, g, cos, sin, s * J, W, out, i)
    if bad != 0.0:
        raise ValueError("a state argument is not finite")


@_inline
def _crba_sample(P, q, base, cos, sin, cbase, C, K, M, mbase, dof):
    """One sample of the mass matrix (free rows and columns) into ``M[mbase:]``.

    ``cos[cbase + j], sin[cbase + j]``: joint ``j``'s angle (`_angles`); ``C`` (J, 3)
    and ``K`` (6, dof): scratch.
    """
    J = P.shape[0]
    for j in range(J):
        d = P[j, SHIFT]
        c, s = 1.0, 0.0
        if int(P[j, KIND]) == 3:
            slot = int(P[j, SLOT])
            d += q[base + slot] if slot >= 0 else P[j, HELD]
        else:
            c, s = cos[cbase + j], sin[cbase + j]
        C[j, 0] = c
        C[j, 1] = s
        C[j, 2] = d
    # Composite body of the joints j.. in joint j's child frame.
    m = h0 = h1 = h2 = 0.0
    ixx = iyy = izz = ixy = ixz = iyz = 0.0
    lo = dof  # the columns of the free joints from j on
    for j in range(J - 1, -1, -1):
        if P[j, HAS_BODY] != 0.0:
            m += P[j, MASS]
            h0 += P[j, H0]
            h1 += P[j, H0 + 1]
            h2 += P[j, H0 + 2]
            ixx += P[j, I0]
            iyy += P[j, I0 + 1]
            izz += P[j, I0 + 2]
            ixy += P[j, I0 + 3]
            ixz += P[j, I0 + 4]
            iyz += P[j, I0 + 5]
        kind = int(P[j, KIND])
        col = int(P[j, SLOT])
        if col >= 0:
            # Column col: the spatial force (moment n, force f) the composite needs for a
            # unit rate of joint j; the columns lo.. are kept in joint j's child frame.
            lo = col
            sg = P[j, SIGN]
            if kind == 3:
                K[0, col], K[1, col], K[2, col] = h1, -h0, 0.0
                K[3, col], K[4, col], K[5, col] = 0.0, 0.0, m
            elif kind == 0:
                K[0, col], K[1, col], K[2, col] = sg * ixx, sg * ixy, sg * ixz
                K[3, col], K[4, col], K[5, col] = 0.0, -sg * h2, sg * h1
            elif kind == 1:
                K[0, col], K[1, col], K[2, col] = sg * ixy, sg * iyy, sg * iyz
                K[3, col], K[4, col], K[5, col] = sg * h2, 0.0, -sg * h0
            else:
                K[0, col], K[1, col], K[2, col] = sg * ixz, sg * iyz, sg * izz
                K[3, col], K[4, col], K[5, col] = -sg * h1, sg * h0, 0.0
            # Row col: joint j's motion axis against every column.
            comp = 5 if kind == 3 else kind
            rs = 1.0 if kind == 3 else sg
            for c in range(col, dof):
                val = rs * K[comp, c]
                M[mbase + col * dof + c] = val
                M[mbase + c * dof + col] = val
        if j == 0:
            break
        # Carry the columns into the parent frame: rotate, then shift by d e_z (independent
        # columns: no chain of dependent operations).
        c, s = C[j, 0], C[j, 1]
        if kind != 3:
            ia, ib = (kind + 1) % 3, (kind + 2) % 3
            for k in range(lo, dof):
                fa, fb = K[3 + ia, k], K[3 + ib, k]
                K[3 + ia, k], K[3 + ib, k] = c * fa - s * fb, s * fa + c * fb
                na, nb = K[ia, k], K[ib, k]
                K[ia, k], K[ib, k] = c * na - s * nb, s * na + c * nb
        d = C[j, 2]
        if d != 0.0:
            for k in range(lo, dof):
                K[0, k] -= d * K[4, k]
                K[1, k] += d * K[3, k]
        # Carry the composite into the parent frame: rotate (R I R^T), then shift by d e_z.
        c, s = C[j, 0], C[j, 1]
        cc, ss, cs = c * c, s * s, c * s
        if kind == 0:  # plane (y, z)
            h1, h2 = c * h1 - s * h2, s * h1 + c * h2
            ixy, ixz = c * ixy - s * ixz, s * ixy + c * ixz
            iyy, izz, iyz = (cc * iyy - 2.0 * cs * iyz + ss * izz,
                             ss * iyy + 2.0 * cs * iyz + cc * izz,
                             cs * (iyy - izz) + (cc - ss) * iyz)
        elif kind == 1:  # plane (z, x)
            h2, h0 = c * h2 - s * h0, s * h2 + c * h0
            iyz, ixy = c * iyz - s * ixy, s * iyz + c * ixy
            izz, ixx, ixz = (cc * izz - 2.0 * cs * ixz + ss * ixx,
                             ss * izz + 2.0 * cs * ixz + cc * ixx,
                             cs * (izz - ixx) + (cc - ss) * ixz)
        elif kind == 2:  # plane (x, y)
            h0, h1 = c * h0 - s * h1, s * h0 + c * h1
            ixz, iyz = c * ixz - s * iyz, s * ixz + c * iyz
            ixx, iyy, ixy = (cc * ixx - 2.0 * cs * ixy + ss * iyy,
                             ss * ixx + 2.0 * cs * ixy + cc * iyy,
                             cs * (ixx - iyy) + (cc - ss) * ixy)
        d = C[j, 2]
        if d != 0.0:
            t = m * d * d + 2.0 * d * h2
            ixx += t
            iyy += t
            ixz -= d * h0
            iyz -= d * h1
            h2 += m * d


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

    Raises
    ------
    ValueError
        If ``q`` is not finite.
    """
    dof = _dof(P)
    J, n = P.shape[0], q.size // dof
    C = np.empty((J, 3))
    K = np.empty((6, dof))
    T = np.empty((3, min(n, BLOCK) * J))
    bad = 0.0
    for b in range(0, n, BLOCK):
        count = min(BLOCK, n - b)
        bad += _angles(P, q, b * dof, count, dof, T[0], T[1], T[2])
        for s in range(count):
            i = b + s
            _crba_sample(P, q, i * dof, T[1], T[2], s * J, C, K, out, i * dof * dof, dof)
    if bad != 0.0:
        raise ValueError("q is not finite")


@_inline
def _cholesky_solve(M, b, dof, rtol):
    """Solve ``M x = b`` in place (``b`` becomes ``x``) by Cholesky; False if singular.

    ``M`` (dof x dof, flat) is overwritten by its factor. A pivot at or below ``rtol``
    times the largest diagonal entry of ``M`` means singular: then the condition number
    exceeds ``1 / rtol`` (every pivot is at least the smallest eigenvalue, and the
    largest eigenvalue at least the largest diagonal entry).
    """
    scale = 0.0
    for k in range(dof):
        scale = max(scale, M[k * dof + k])
    for k in range(dof):
        p = M[k * dof + k]
        for r in range(k):
            p -= M[k * dof + r] * M[k * dof + r]
        if not p > rtol * scale:
            return False
        p = math.sqrt(p)
        M[k * dof + k] = p
        for i in range(k + 1, dof):
            t = M[i * dof + k]
            for r in range(k):
                t -= M[i * dof + r] * M[k * dof + r]
            M[i * dof + k] = t / p
    for i in range(dof):  # L y = b
        t = b[i]
        for r in range(i):
            t -= M[i * dof + r] * b[r]
        b[i] = t / M[i * dof + i]
    for i in range(dof - 1, -1, -1):  # L^T x = y
        t = b[i]
        for r in range(i + 1, dof):
            t -= M[r * dof + i] * b[r]
        b[i] = t / M[i * dof + i]
    return True


@_jit
def forward_kernel(P, q, qd, tau, g, rtol, out):
    """Accelerations from forces, ``qdd = M(q)^-1 (tau - h(q, qd))``, batched.

    The mass matrix (composite-rigid-body recursion) and the bias forces (Newton-Euler
    with ``qdd = 0``) of each sample, then a Cholesky solve.

    Parameters
    ----------
    P : ndarray, shape (J, 17)
        The packed structure (`packed`).
    q, qd, tau : ndarray, shape (N * dof,), C-contiguous float64
        Coordinates [rad, m], velocities [rad/s, m/s], generalized forces [N*m, N] of N
        samples, one after the other.
    g : float
        Gravity along ``-z`` [m/s^2].
    rtol : float
        Singularity threshold: a Cholesky pivot ``<= rtol * max_k M_kk`` fails the
        sample (its condition number then exceeds ``1 / rtol``).
    out : ndarray, shape (N * dof,), C-contiguous float64
        Receives the accelerations [rad/s^2, m/s^2]; rows of failed samples are NaN.

    Returns
    -------
    int
        The flat index of the first sample whose mass matrix is not positive definite
        at that threshold, or -1.

    Raises
    ------
    ValueError
        If an input is not finite.
    """
    dof = _dof(P)
    n = q.size // dof
    J = P.shape[0]
    W = np.empty((J, 9))
    C = np.empty((J, 3))
    K = np.empty((6, dof))
    T = np.empty((3, min(n, BLOCK) * J))
    M = np.empty(dof * dof)
    first = -1
    bad = 0.0
    for b in range(0, n, BLOCK):
        count = min(BLOCK, n - b)
        bad += _angles(P, q, b * dof, count, dof, T[0], T[1], T[2])
        for s in range(count):
            i = b + s
            base = i * dof
            bad += _rnea_sample(P, q, qd, qd, base, BIAS, g, T[1], T[2], s * J, W, out, base)
            _crba_sample(P, q, base, T[1], T[2], s * J, C, K, M, 0, dof)
            for k in range(dof):
                x = tau[base + k]
                bad += x * 0.0
                out[base + k] = x - out[base + k]
            if not _cholesky_solve(M, out[base:base + dof], dof, rtol):
                out[base:base + dof] = np.nan
                if first < 0:
                    first = i
    if bad != 0.0:
        raise ValueError("a state argument is not finite")
    return first


@_jit
def _rot(kind, c, s, x, y, z):
    """``R v`` for the rotation of a joint of ``kind`` (identity for prismatic)."""
    if kind == 0:
        return x, c * y - s * z, s * y + c * z
    if kind == 1:
        return s * z + c * x, y, c * z - s * x
    if kind == 2:
        return c * x - s * y, s * x + c * y, z
    return x, y, z


@_jit
def _rot_back(kind, c, s, x, y, z):
    """``R^T v`` (see `_rot`)."""
    return _rot(kind, c, -s, x, y, z)


@_jit
def _force_up(kind, c, s, d, n0, n1, n2, f0, f1, f2):
    """A spatial force (moment about the origin, force) from a joint's child frame to
    its parent frame: rotate, then move the reference point back by ``d e_z``."""
    n0, n1, n2 = _rot(kind, c, s, n0, n1, n2)
    f0, f1, f2 = _rot(kind, c, s, f0, f1, f2)
    return n0 - d * f1, n1 + d * f0, n2, f0, f1, f2


@_jit
def _motion_down(kind, c, s, d, w0, w1, w2, v0, v1, v2):
    """A spatial motion (angular, velocity of the origin) from a joint's parent frame to
    its child frame: move the reference point by ``d e_z``, then rotate back."""
    v0, v1 = v0 + d * w1, v1 - d * w0
    w0, w1, w2 = _rot_back(kind, c, s, w0, w1, w2)
    v0, v1, v2 = _rot_back(kind, c, s, v0, v1, v2)
    return w0, w1, w2, v0, v1, v2


@_jit
def _aba_sample(P, q, qd, tau, base, g, cos, sin, cbase, rtol, S, A, out):
    """One sample of the articulated-body algorithm into ``out[base:]``; False if singular.

    Featherstone's three passes in the joints' child frames, spatial vectors as
    (angular, linear) about the frame origin. ``S`` (J, 22) and ``A`` (J + 1, 6, 6):
    scratch. Per joint, ``S`` holds: 0-5 the bias acceleration c, 6-11 the bias force
    pA, 12-17 U = IA s, 18 D, 19 u, 20 the shift d, 21 the diagonal entry of M
    (composite rigid body); ``A[j]`` the articulated inertia, ``A[J]`` a product.
    """
    J = P.shape[0]
    # Pass 1, outwards: velocities, bias accelerations, body inertias and bias forces.
    w0 = w1 = w2 = v0 = v1 = v2 = 0.0
    for j in range(J):
        kind = int(P[j, KIND])
        x, rate, _, _ = _joint_state(P, j, q, qd, qd, base, BIAS)
        d = P[j, SHIFT] + (x if kind == 3 else 0.0)
        c, s = (1.0, 0.0) if kind == 3 else (cos[cbase + j], sin[cbase + j])
        w0, w1, w2, v0, v1, v2 = _motion_down(kind, c, s, d, w0, w1, w2, v0, v1, v2)
        # The joint's own motion s * rate, and c = v x (s * rate).
        sw0 = sw1 = sw2 = sv2 = 0.0
        if kind == 3:
            sv2 = rate
        else:
            u = P[j, SIGN] * rate
            if kind == 0:
                sw0 = u
            elif kind == 1:
                sw1 = u
            else:
                sw2 = u
        w0 += sw0
        w1 += sw1
        w2 += sw2
        v2 += sv2
        S[j, 0] = w1 * sw2 - w2 * sw1
        S[j, 1] = w2 * sw0 - w0 * sw2
        S[j, 2] = w0 * sw1 - w1 * sw0
        S[j, 3] = w1 * sv2 + (v1 * sw2 - v2 * sw1)
        S[j, 4] = -w0 * sv2 + (v2 * sw0 - v0 * sw2)
        S[j, 5] = v0 * sw1 - v1 * sw0
        S[j, 20] = d
        for a in range(6):
            for b in range(6):
                A[j, a, b] = 0.0
        for k in range(6, 12):
            S[j, k] = 0.0
        if P[j, HAS_BODY] != 0.0:
            m = P[j, MASS]
            h0, h1, h2 = P[j, H0], P[j, H0 + 1], P[j, H0 + 2]
            ixx, iyy, izz = P[j, I0], P[j, I0 + 1], P[j, I0 + 2]
            ixy, ixz, iyz = P[j, I0 + 3], P[j, I0 + 4], P[j, I0 + 5]
            # [[I_o, [h]x], [[h]x^T, m E]]: n = I_o w + h x v, f = m v + w x h.
            A[j, 0, 0], A[j, 1, 1], A[j, 2, 2] = ixx, iyy, izz
            A[j, 0, 1] = A[j, 1, 0] = ixy
            A[j, 0, 2] = A[j, 2, 0] = ixz
            A[j, 1, 2] = A[j, 2, 1] = iyz
            A[j, 3, 3] = A[j, 4, 4] = A[j, 5, 5] = m
            A[j, 0, 4] = A[j, 4, 0] = -h2
            A[j, 0, 5] = A[j, 5, 0] = h1
            A[j, 1, 3] = A[j, 3, 1] = h2
            A[j, 1, 5] = A[j, 5, 1] = -h0
            A[j, 2, 3] = A[j, 3, 2] = -h1
            A[j, 2, 4] = A[j, 4, 2] = h0
            # Its momentum (L, p) = I (w, v), then pA = (w x L + v x p, w x p).
            L0 = ixx * w0 + ixy * w1 + ixz * w2 + h1 * v2 - h2 * v1
            L1 = ixy * w0 + iyy * w1 + iyz * w2 + h2 * v0 - h0 * v2
            L2 = ixz * w0 + iyz * w1 + izz * w2 + h0 * v1 - h1 * v0
            p0 = m * v0 + w1 * h2 - w2 * h1
            p1 = m * v1 + w2 * h0 - w0 * h2
            p2 = m * v2 + w0 * h1 - w1 * h0
            S[j, 6] = w1 * L2 - w2 * L1 + v1 * p2 - v2 * p1
            S[j, 7] = w2 * L0 - w0 * L2 + v2 * p0 - v0 * p2
            S[j, 8] = w0 * L1 - w1 * L0 + v0 * p1 - v1 * p0
            S[j, 9] = w1 * p2 - w2 * p1
            S[j, 10] = w2 * p0 - w0 * p2
            S[j, 11] = w0 * p1 - w1 * p0
    # Pass 2, inwards: articulated inertias and bias forces; the composite rigid body
    # gives the diagonal of M for the singularity test.
    m = h0 = h1 = h2 = 0.0
    ixx = iyy = izz = ixy = ixz = iyz = 0.0
    scale = 0.0
    for j in range(J - 1, -1, -1):
        kind = int(P[j, KIND])
        slot = int(P[j, SLOT])
        if P[j, HAS_BODY] != 0.0:
            m += P[j, MASS]
            h0 += P[j, H0]
            h1 += P[j, H0 + 1]
            h2 += P[j, H0 + 2]
            ixx += P[j, I0]
            iyy += P[j, I0 + 1]
            izz += P[j, I0 + 2]
            ixy += P[j, I0 + 3]
            ixz += P[j, I0 + 4]
            iyz += P[j, I0 + 5]
        if slot >= 0:
            col = 5 if kind == 3 else kind
            sg = 1.0 if kind == 3 else P[j, SIGN]
            for a in range(6):
                S[j, 12 + a] = sg * A[j, a, col]
            D = sg * S[j, 12 + col]
            S[j, 18] = D
            S[j, 19] = tau[base + slot] - sg * S[j, 6 + col]
            diag = m if kind == 3 else (ixx, iyy, izz)[kind]
            S[j, 21] = diag
            scale = max(scale, diag)
            if not D > 0.0:
                return False
            # Ia = IA - U U^T / D, pa = pA + Ia c + U u / D (in place).
            for a in range(6):
                for b in range(6):
                    A[j, a, b] -= S[j, 12 + a] * S[j, 12 + b] / D
            for a in range(6):
                t = S[j, 12 + a] * S[j, 19] / D
                for b in range(6):
                    t += A[j, a, b] * S[j, b]
                S[j, 6 + a] += t
        if j == 0:
            break
        # Into the parent's frame: IA_parent += T Ia T^T, pA_parent += T pa.
        c, s = (1.0, 0.0) if kind == 3 else (cos[cbase + j], sin[cbase + j])
        d = S[j, 20]
        for b in range(6):  # the columns of T Ia
            r = _force_up(kind, c, s, d, A[j, 0, b], A[j, 1, b], A[j, 2, b],
                          A[j, 3, b], A[j, 4, b], A[j, 5, b])
            for a in range(6):
                A[J, a, b] = r[a]
        for a in range(6):  # T (T Ia)^T, symmetric: add its columns as rows
            r = _force_up(kind, c, s, d, A[J, a, 0], A[J, a, 1], A[J, a, 2],
                          A[J, a, 3], A[J, a, 4], A[J, a, 5])
            for b in range(6):
                A[j - 1, a, b] += r[b]
        r = _force_up(kind, c, s, d, S[j, 6], S[j, 7], S[j, 8], S[j, 9], S[j, 10], S[j, 11])
        for a in range(6):
            S[j - 1, 6 + a] += r[a]
        # The composite rigid body, as in `_crba_sample`.
        cc, ss, cs = c * c, s * s, c * s
        if kind == 0:
            h1, h2 = c * h1 - s * h2, s * h1 + c * h2
            ixy, ixz = c * ixy - s * ixz, s * ixy + c * ixz
            iyy, izz, iyz = (cc * iyy - 2.0 * cs * iyz + ss * izz,
                             ss * iyy + 2.0 * cs * iyz + cc * izz,
                             cs * (iyy - izz) + (cc - ss) * iyz)
        elif kind == 1:
            h2, h0 = c * h2 - s * h0, s * h2 + c * h0
            iyz, ixy = c * iyz - s * ixy, s * iyz + c * ixy
            izz, ixx, ixz = (cc * izz - 2.0 * cs * ixz + ss * ixx,
                             ss * izz + 2.0 * cs * ixz + cc * ixx,
                             cs * (izz - ixx) + (cc - ss) * ixz)
        elif kind == 2:
            h0, h1 = c * h0 - s * h1, s * h0 + c * h1
            ixz, iyz = c * ixz - s * iyz, s * ixz + c * iyz
            ixx, iyy, ixy = (cc * ixx - 2.0 * cs * ixy + ss * iyy,
                             ss * ixx + 2.0 * cs * ixy + cc * iyy,
                             cs * (ixx - iyy) + (cc - ss) * ixy)
        if d != 0.0:
            t = m * d * d + 2.0 * d * h2
            ixx += t
            iyy += t
            ixz -= d * h0
            iyz -= d * h1
            h2 += m * d
    for j in range(J):
        if int(P[j, SLOT]) >= 0 and not S[j, 18] > rtol * scale:
            return False
    # Pass 3, outwards: accelerations (gravity as an upward acceleration of the support).
    e0 = e1 = e2 = a0 = a1 = 0.0
    a2 = g
    for j in range(J):
        kind = int(P[j, KIND])
        c, s = (1.0, 0.0) if kind == 3 else (cos[cbase + j], sin[cbase + j])
        e0, e1, e2, a0, a1, a2 = _motion_down(kind, c, s, S[j, 20], e0, e1, e2, a0, a1, a2)
        e0 += S[j, 0]
        e1 += S[j, 1]
        e2 += S[j, 2]
        a0 += S[j, 3]
        a1 += S[j, 4]
        a2 += S[j, 5]
        slot = int(P[j, SLOT])
        if slot >= 0:
            acc = (S[j, 19] - (S[j, 12] * e0 + S[j, 13] * e1 + S[j, 14] * e2
                               + S[j, 15] * a0 + S[j, 16] * a1 + S[j, 17] * a2)) / S[j, 18]
            out[base + slot] = acc
            if kind == 3:
                a2 += acc
            elif kind == 0:
                e0 += P[j, SIGN] * acc
            elif kind == 1:
                e1 += P[j, SIGN] * acc
            else:
                e2 += P[j, SIGN] * acc
    return True


@_jit
def aba_kernel(P, q, qd, tau, g, rtol, out):
    """`forward_kernel` by the articulated-body algorithm: O(J) per sample.

    Same arguments, result and singularity test (the pivots ``D`` of the algorithm
    are those of a factorization of ``M``, against its largest diagonal entry).
    """
    dof = _dof(P)
    n = q.size // dof
    J = P.shape[0]
    S = np.empty((J, 22))
    A = np.empty((J + 1, 6, 6))
    T = np.empty((3, min(n, BLOCK) * J))
    first = -1
    bad = 0.0
    for b in range(0, n, BLOCK):
        count = min(BLOCK, n - b)
        bad += _angles(P, q, b * dof, count, dof, T[0], T[1], T[2])
        for s in range(count):
            i = b + s
            base = i * dof
            for k in range(dof):
                bad += qd[base + k] * 0.0 + tau[base + k] * 0.0
            if not _aba_sample(P, q, qd, tau, base, g, T[1], T[2], s * J, rtol, S, A, out):
                out[base:base + dof] = np.nan
                if first < 0:
                    first = i
    if bad != 0.0:
        raise ValueError("a state argument is not finite")
    return first


# --- over a Chain: the free coordinates, checked -------------------------------------
#
# The kernels see flat 1-D arrays only (one compiled signature each). A call whose
# arrays are already float64, C-contiguous, of one shape (dof,) or (N, dof), goes
# straight to the kernel, which checks finiteness; anything else (lists, broadcasting,
# other dtypes or layouts, more leading axes) goes through `exolink.validation.states`.

_F64 = np.dtype(np.float64)
_ND = np.ndarray
_CHAINS: dict[int, tuple[np.ndarray, int, float]] = {}  # id(chain) -> (P, dof, g)


def _args(chain) -> tuple[np.ndarray, int, float]:
    """The packed structure, the number of free coordinates and g, kept per chain."""
    key = id(chain)
    hit = _CHAINS.get(key)
    if hit is None:
        hit = _CHAINS[key] = (packed(chain.structure), chain.dof, float(chain.g))
        weakref.finalize(chain, _CHAINS.pop, key, None)  # before the id can be reused
    return hit


def _one_state(dof: int, q, qd, qdd) -> bool:
    """Three float64 arrays of shape (dof,): they go to the kernel as they are (a strided
    or read-only one gets a compiled signature of its own, on first use)."""
    return (type(q) is _ND and type(qd) is _ND and type(qdd) is _ND and q.dtype is _F64
            and qd.dtype is _F64 and qdd.dtype is _F64 and q.shape == qd.shape == qdd.shape
            and q.shape == (dof,))


def _flat(chain, dof: int, named: dict) -> tuple[list[np.ndarray], tuple[int, ...]]:
    """The arrays as flat C-contiguous writeable float64 arrays, and their leading shape.

    Float64 arrays of one shape ``(..., dof)`` are copied only if they must be (the
    kernel checks finiteness); anything else goes through `exolink.validation.states`.
    """
    arrays = list(named.values())
    shape = getattr(arrays[0], "shape", ())
    if not (shape and shape[-1] == dof and all(
            type(a) is _ND and a.dtype is _F64 and a.shape == shape for a in arrays)):
        arrays, lead = states(chain, **named)
        shape = lead + (dof,)
    flat = [a.reshape(-1) for a in arrays]
    return [a if a.flags.carray else np.require(a, requirements=("C", "A", "W"))
            for a in flat], shape[:-1]


def _checked(chain, named: dict, kernel, *args):
    """``kernel(*args)``; a non-finite input is reported by `states`, naming the entry."""
    try:
        return kernel(*args)
    except ValueError:
        states(chain, **named)
        raise


def _named(mode: int, q, qd, qdd) -> dict:
    if mode == GRAVITY:
        return {"q": q}
    if mode == BIAS:
        return {"q": q, "qd": qd}
    return {"q": q, "qd": qd, "qdd": qdd}


def inverse_dynamics(chain, q, qd, qdd, mode: int = FULL) -> np.ndarray:
    """`exolink.inverse_dynamics` (``mode`` `FULL`), `exolink.bias_forces` (`BIAS`, ``qdd``
    ignored) or `exolink.gravity_forces` (`GRAVITY`, ``qd`` and ``qdd`` ignored).

    Shapes and units as there: ``(..., dof)`` [rad, m, /s, /s^2] -> ``(..., dof)`` [N*m, N].
    """
    P, dof, g = _CHAINS.get(id(chain)) or _args(chain)
    if mode:
        qdd = q
        if mode == GRAVITY:
            qd = q
    if _one_state(dof, q, qd, qdd):  # the short path of a controller's call
        out = np.empty(dof)
        try:
            rnea_kernel(P, q, qd, qdd, g, mode, out)
        except ValueError:
            states(chain, **_named(mode, q, qd, qdd))  # raises, naming the entry
            raise
        return out
    named = _named(mode, q, qd, qdd)
    arrays, lead = _flat(chain, dof, named)
    q = arrays[0]
    qd = arrays[1] if mode < GRAVITY else q
    qdd = arrays[2] if mode == FULL else q
    out = np.empty(q.shape)
    _checked(chain, named, rnea_kernel, P, q, qd, qdd, g, mode, out)
    return out.reshape(lead + (dof,))


def mass_matrix(chain, q) -> np.ndarray:
    """`exolink.mass_matrix`: ``(..., dof)`` [rad, m] -> ``(..., dof, dof)`` [kg*m^2, kg*m, kg]."""
    P, dof, _ = _CHAINS.get(id(chain)) or _args(chain)
    (flat,), lead = _flat(chain, dof, {"q": q})
    out = np.empty(flat.size * dof)
    _checked(chain, {"q": q}, crba_kernel, P, flat, out)
    return out.reshape(lead + (dof, dof))


def forward_dynamics(chain, q, qd, Q, rtol: float) -> tuple[np.ndarray, int]:
    """Accelerations ``M(q)^-1 (Q - h(q, qd))`` and the first singular sample.

    Mass matrix and Cholesky (`forward_kernel`) below `ABA_FROM_DOF` coordinates, the
    articulated-body algorithm (`aba_kernel`, O(n)) from there on.

    Parameters
    ----------
    chain : Chain
    q, qd, Q : array_like, shape (..., dof)
        Coordinates [rad, m], velocities [rad/s, m/s], generalized forces [N*m, N].
    rtol : float
        A Cholesky pivot of ``M`` at or below ``rtol`` times the largest diagonal entry
        of ``M`` makes the sample singular; its 2-norm condition number then exceeds
        ``1 / rtol`` (the converse holds up to a factor of order dof).

    Returns
    -------
    qdd : ndarray, shape (..., dof)
        Accelerations [rad/s^2, m/s^2]; NaN in singular samples.
    first_singular : int
        Flat index (over the leading axes, C order) of the first singular sample, or -1.

    Raises
    ------
    ValueError
        A state argument of the wrong shape or not finite (named).
    """
    P, dof, g = _CHAINS.get(id(chain)) or _args(chain)
    named = {"q": q, "qd": qd, "Q": Q}
    kernel = aba_kernel if dof >= ABA_FROM_DOF else forward_kernel
    if _one_state(dof, q, qd, Q):  # a simulation's step
        out = np.empty(dof)
        return out, _checked(chain, named, kernel, P, q, qd, Q, g, rtol, out)
    (q, qd, Q), lead = _flat(chain, dof, named)
    out = np.empty(q.shape)
    first = _checked(chain, named, kernel, P, q, qd, Q, g, rtol, out)
    return out.reshape(lead + (dof,)), first
