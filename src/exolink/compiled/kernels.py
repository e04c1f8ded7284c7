"""Compiled kernels: angles, inverse dynamics, mass matrix and forward dynamics.

The angles pass, inverse dynamics (with loads and a moving base: `rnea_loads_kernel`),
the mass matrix, and forward dynamics by the mass matrix and a Cholesky solve (see
`exolink.compiled`).
"""

from __future__ import annotations

import math

import numpy as np

from ..jit import contract as _contract
from ..jit import inline as _inline
from ..jit import jit as _jit
from .common import (
    angles,
    composite_to_parent,
    forward_status,
    joint_state,
    n_free,
    result_status,
)
from .packing import (
    BIAS,
    BLOCK,
    H0,
    HAS_BODY,
    HELD,
    I0,
    KIND,
    MASS,
    OK,
    PZ,
    RX,
    RY,
    SHIFT,
    SIGN,
    SIZES,
    SLOT,
)


@_inline
def _rotate_motion(kind, c, s, u, ua, w0, w1, w2, e0, e1, e2, a0, a1, a2):
    """Carry ``w``, ``e`` and ``a`` through a rotation joint into its child frame.

    The angular velocity ``w`` [rad/s], angular acceleration ``e`` [rad/s^2] and origin
    acceleration ``a`` [m/s^2] through a joint of kind ``kind`` (cosine ``c``, sine ``s``)
    with rate ``u`` [rad/s] and acceleration ``ua`` [rad/s^2] (signed): the nine values in
    the child frame.
    """
    if kind == RX:  # about x: mixes y, z
        a1, a2 = c * a1 + s * a2, c * a2 - s * a1
        w1, w2 = c * w1 + s * w2, c * w2 - s * w1
        e1, e2 = c * e1 + s * e2, c * e2 - s * e1
        w0 += u
        e0 += ua
        e1 += u * w2
        e2 -= u * w1
    elif kind == RY:  # about y: mixes z, x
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
    return w0, w1, w2, e0, e1, e2, a0, a1, a2


@_inline
def _outward_step(P, j, kind, q, qd, qdd, base, mode, cos, sin, cbase,
                  w0, w1, w2, e0, e1, e2, a0, a1, a2):
    """Carry one sample's motion across joint ``j`` (of kind ``kind``) outwards.

    The angular velocity ``w`` [rad/s], angular acceleration ``e`` [rad/s^2] and origin
    acceleration ``a`` [m/s^2] of the parent frame are shifted along ``z`` by the joint's
    shift (a prismatic joint: plus its length [m], then its rate and acceleration), and
    a rotation joint turns them into the child frame (`_rotate_motion`, with the angle's
    ``cos[cbase + j], sin[cbase + j]``). Returns the input check (0.0, or NaN if a value
    read is not finite), the joint's cosine, sine and shift ``d`` (1, 0 and ``d`` for a
    prismatic joint), and the nine values in the child frame.

    The caller records ``c, s, d`` for the inward pass: written here, through the
    inlined call, the store kept the nine values out of registers (the per-sample
    kernels ran 3x slower).
    """
    x, v, acc, chk = joint_state(P, j, q, qd, qdd, base, mode)
    d = P[j, SHIFT]
    if kind == PZ:
        d += x
    if d != 0.0:
        a0 += d * (e1 + w0 * w2)
        a1 += d * (w1 * w2 - e0)
        a2 -= d * (w0 * w0 + w1 * w1)
    c, s = 1.0, 0.0
    if kind == PZ:
        a0 += 2.0 * v * w1
        a1 -= 2.0 * v * w0
        a2 += acc
    else:
        sg = P[j, SIGN]
        c, s = cos[cbase + j], sin[cbase + j]
        w0, w1, w2, e0, e1, e2, a0, a1, a2 = _rotate_motion(
            kind, c, s, sg * v, sg * acc, w0, w1, w2, e0, e1, e2, a0, a1, a2)
    return chk, c, s, d, w0, w1, w2, e0, e1, e2, a0, a1, a2


@_inline
def _body_wrench(P, j, W, w0, w1, w2, e0, e1, e2, a0, a1, a2):
    """Write into ``W[j, 3:9]`` the wrench that joint ``j``'s body needs.

    The force ``m a + e x h + w x (w x h)`` [N] and the moment about the frame origin
    ``I e + w x (I w) + h x a`` [N*m].
    """
    m = P[j, MASS]
    h0, h1, h2 = P[j, H0], P[j, H0 + 1], P[j, H0 + 2]
    ixx, iyy, izz = P[j, I0], P[j, I0 + 1], P[j, I0 + 2]
    ixy, ixz, iyz = P[j, I0 + 3], P[j, I0 + 4], P[j, I0 + 5]
    t0 = w1 * h2 - w2 * h1
    t1 = w2 * h0 - w0 * h2
    t2 = w0 * h1 - w1 * h0
    W[j, 3] = m * a0 + e1 * h2 - e2 * h1 + w1 * t2 - w2 * t1
    W[j, 4] = m * a1 + e2 * h0 - e0 * h2 + w2 * t0 - w0 * t2
    W[j, 5] = m * a2 + e0 * h1 - e1 * h0 + w0 * t1 - w1 * t0
    l0 = ixx * w0 + ixy * w1 + ixz * w2
    l1 = ixy * w0 + iyy * w1 + iyz * w2
    l2 = ixz * w0 + iyz * w1 + izz * w2
    W[j, 6] = ixx * e0 + ixy * e1 + ixz * e2 + w1 * l2 - w2 * l1 + h1 * a2 - h2 * a1
    W[j, 7] = ixy * e0 + iyy * e1 + iyz * e2 + w2 * l0 - w0 * l2 + h2 * a0 - h0 * a2
    W[j, 8] = ixz * e0 + iyz * e1 + izz * e2 + w0 * l1 - w1 * l0 + h0 * a1 - h1 * a0


@_inline
def _inward_pass(P, W, out, obase):
    """The inward pass of inverse dynamics over the body wrenches ``W[:, 3:9]``.

    Each free joint's generalized force goes into ``out[obase + slot]`` [N*m, N]; returns
    the force [N] and the moment about ``A_0`` [N*m], frame 0, that the base exerts on
    link 1.
    """
    J = P.shape[0]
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
        if kind == PZ:
            tau = f2
        elif kind == RX:
            tau = P[j, SIGN] * n0
            f1, f2 = c * f1 - s * f2, s * f1 + c * f2
            n1, n2 = c * n1 - s * n2, s * n1 + c * n2
        elif kind == RY:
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
    return f0, f1, f2, n0, n1, n2


@_inline
def _rnea_sample(P, q, qd, qdd, base, mode, g, cos, sin, cbase, W, out, obase):
    """One sample of inverse dynamics; returns 0.0, or NaN if an input is not finite.

    ``cos[cbase + j], sin[cbase + j]``: joint ``j``'s angle (`angles`).
    """
    J = P.shape[0]
    bad = 0.0
    w0 = w1 = w2 = 0.0  # angular velocity
    e0 = e1 = e2 = 0.0  # angular acceleration
    a0 = a1 = 0.0  # acceleration of the origin (gravity as a support acceleration)
    a2 = g
    for j in range(J):
        kind = int(P[j, KIND])
        chk, c, s, d, w0, w1, w2, e0, e1, e2, a0, a1, a2 = _outward_step(
            P, j, kind, q, qd, qdd, base, mode, cos, sin, cbase,
            w0, w1, w2, e0, e1, e2, a0, a1, a2)
        bad += chk
        W[j, 0] = c
        W[j, 1] = s
        W[j, 2] = d
        if P[j, HAS_BODY] != 0.0:
            _body_wrench(P, j, W, w0, w1, w2, e0, e1, e2, a0, a1, a2)
    f0, f1, f2, n0, n1, n2 = _inward_pass(P, W, out, obase)
    return bad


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

    Returns
    -------
    int
        `OK`, `NOT_FINITE` (an input read), `OVERFLOW` (a result) or `SIZES` (the
        arrays are not all of ``N * dof`` entries; nothing is read).

    Notes
    -----
    The numbers are those of `rnea.rnea_lanes_kernel` bit for bit (the same operations
    in the same order; no fused multiply-adds), which batches run.
    """
    dof = n_free(P)
    size = out.size
    if q.size != size or qd.size != size or qdd.size != size or size % dof:
        return SIZES
    J, n = P.shape[0], size // dof
    m = min(n, BLOCK) * J
    T = np.empty(3 * m + 9 * J)  # one allocation: angles, cosines, sines, body wrenches
    theta, cos, sin, W = T[:m], T[m:2 * m], T[2 * m:3 * m], T[3 * m:].reshape((J, 9))
    bad = 0.0
    for b in range(0, n, BLOCK):
        count = min(BLOCK, n - b)
        bad += angles(P, q, b * dof, count, dof, theta, cos, sin)
        for s in range(count):
            i = (b + s) * dof
            bad += _rnea_sample(P, q, qd, qdd, i, mode, g, cos, sin, s * J, W, out, i)
    return result_status(bad, out)


@_inline
def _rnea_loads_sample(P, q, qd, qdd, base, mode, g, B, bbase, cos, sin, cbase, W, out, obase,
                 LJ, L, lbase, react, rbase):
    """`_rnea_sample` with a moving base, loads and the base reaction.

    Returns 0.0, or NaN if an input is not finite. With loads, the world pose of the
    frame is carried along the joints.

    ``cos[cbase + j], sin[cbase + j]``: joint ``j``'s angle (`angles`). ``B``: the
    base's motion in the world (`exolink.loads.Prepared.base`: rotation world <- base,
    position, angular velocity, angular acceleration, origin acceleration), sample
    ``bbase`` of those fields that have one per sample, brought into frame 0 here with
    gravity ``g`` (a fixed base gives exactly ``0, 0, (0, 0, g)``). ``LJ`` (K, 8) and
    ``L``: the loads in the world (`exolink.loads.Prepared`), sample ``lbase``; none
    when K = 0.
    ``react[rbase:]`` receives the base reaction in the world (6 values) unless
    ``react`` is empty.
    """
    J = P.shape[0]
    K = LJ.shape[0]
    bad = 0.0
    BR, BP, BW, BE, BA = B
    o = 9 * bbase if BR.size > 9 else 0
    b00, b01, b02 = BR[o], BR[o + 1], BR[o + 2]  # world <- base, by rows
    b10, b11, b12 = BR[o + 3], BR[o + 4], BR[o + 5]
    b20, b21, b22 = BR[o + 6], BR[o + 7], BR[o + 8]
    o = 3 * bbase if BP.size > 3 else 0
    p0, p1, p2 = BP[o], BP[o + 1], BP[o + 2]  # A_0; then the current frame's origin
    o = 3 * bbase if BW.size > 3 else 0
    x0, x1, x2 = BW[o], BW[o + 1], BW[o + 2]  # angular velocity
    w0, w1, w2 = (b00 * x0 + b10 * x1 + b20 * x2, b01 * x0 + b11 * x1 + b21 * x2,
                  b02 * x0 + b12 * x1 + b22 * x2)
    o = 3 * bbase if BE.size > 3 else 0
    x0, x1, x2 = BE[o], BE[o + 1], BE[o + 2]  # angular acceleration
    e0, e1, e2 = (b00 * x0 + b10 * x1 + b20 * x2, b01 * x0 + b11 * x1 + b21 * x2,
                  b02 * x0 + b12 * x1 + b22 * x2)
    # acceleration of the origin, with gravity as a support acceleration: R^T (a + g e_z)
    o = 3 * bbase if BA.size > 3 else 0
    x0, x1, x2 = BA[o], BA[o + 1], BA[o + 2]
    a0 = b00 * x0 + b10 * x1 + b20 * x2 + g * b20
    a1 = b01 * x0 + b11 * x1 + b21 * x2 + g * b21
    a2 = b02 * x0 + b12 * x1 + b22 * x2 + g * b22
    # World pose of the current frame (rows r0., r1., r2.; origin p), for the loads.
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = b00, b01, b02, b10, b11, b12, b20, b21, b22
    for j in range(J):
        kind = int(P[j, KIND])
        chk, c, s, d, w0, w1, w2, e0, e1, e2, a0, a1, a2 = _outward_step(
            P, j, kind, q, qd, qdd, base, mode, cos, sin, cbase,
            w0, w1, w2, e0, e1, e2, a0, a1, a2)
        bad += chk
        W[j, 0] = c
        W[j, 1] = s
        W[j, 2] = d
        if K > 0:  # R <- R Rk, p <- p + d R e_z (before the rotation)
            p0 += d * r02
            p1 += d * r12
            p2 += d * r22
            if kind == RX:  # columns y, z
                r01, r02 = c * r01 + s * r02, c * r02 - s * r01
                r11, r12 = c * r11 + s * r12, c * r12 - s * r11
                r21, r22 = c * r21 + s * r22, c * r22 - s * r21
            elif kind == RY:  # columns z, x
                r02, r00 = c * r02 + s * r00, c * r00 - s * r02
                r12, r10 = c * r12 + s * r10, c * r10 - s * r12
                r22, r20 = c * r22 + s * r20, c * r20 - s * r22
            elif kind != PZ:  # columns x, y
                r00, r01 = c * r00 + s * r01, c * r01 - s * r00
                r10, r11 = c * r10 + s * r11, c * r11 - s * r10
                r20, r21 = c * r20 + s * r21, c * r21 - s * r20
        if P[j, HAS_BODY] != 0.0:
            _body_wrench(P, j, W, w0, w1, w2, e0, e1, e2, a0, a1, a2)
            for k in range(K):
                if LJ[k, 0] != j:
                    continue
                o = LJ[k, 2] + LJ[k, 3] * lbase
                x0, x1, x2 = L[o], L[o + 1], L[o + 2]  # the force, world -> this frame
                fx = r00 * x0 + r10 * x1 + r20 * x2
                fy = r01 * x0 + r11 * x1 + r21 * x2
                fz = r02 * x0 + r12 * x1 + r22 * x2
                o = LJ[k, 4] + LJ[k, 5] * lbase
                y0, y1, y2 = L[o], L[o + 1], L[o + 2]  # the free moment
                o = LJ[k, 6] + LJ[k, 7] * lbase
                x0, x1, x2 = L[o], L[o + 1], L[o + 2]  # the point
                if LJ[k, 1] != 0:  # a world point: from this origin, in this frame
                    x0, x1, x2 = x0 - p0, x1 - p1, x2 - p2
                    x0, x1, x2 = (r00 * x0 + r10 * x1 + r20 * x2,
                                  r01 * x0 + r11 * x1 + r21 * x2,
                                  r02 * x0 + r12 * x1 + r22 * x2)
                W[j, 3] -= fx
                W[j, 4] -= fy
                W[j, 5] -= fz
                W[j, 6] -= x1 * fz - x2 * fy + r00 * y0 + r10 * y1 + r20 * y2
                W[j, 7] -= x2 * fx - x0 * fz + r01 * y0 + r11 * y1 + r21 * y2
                W[j, 8] -= x0 * fy - x1 * fx + r02 * y0 + r12 * y1 + r22 * y2
    f0, f1, f2, n0, n1, n2 = _inward_pass(P, W, out, obase)
    if react.size:  # frame 0 -> world
        react[rbase] = b00 * f0 + b01 * f1 + b02 * f2
        react[rbase + 1] = b10 * f0 + b11 * f1 + b12 * f2
        react[rbase + 2] = b20 * f0 + b21 * f1 + b22 * f2
        react[rbase + 3] = b00 * n0 + b01 * n1 + b02 * n2
        react[rbase + 4] = b10 * n0 + b11 * n1 + b12 * n2
        react[rbase + 5] = b20 * n0 + b21 * n1 + b22 * n2
    return bad


@_contract
def rnea_loads_kernel(P, q, qd, qdd, g, mode, B, LJ, L, out, react):
    """`rnea_kernel` with a moving base, external loads and the base reaction.

    A kernel of its own, so that `rnea_kernel` (no loads, a fixed base) keeps its
    speed and its numbers: the two agree to rounding on a fixed base without loads.

    Parameters
    ----------
    P : ndarray, shape (J, 17)
        The packed structure (`packed`).
    q, qd, qdd : ndarray, shape (N * dof,), C-contiguous float64
        Coordinates [rad, m], velocities [rad/s, m/s], accelerations [rad/s^2, m/s^2]
        of N samples, one after the other.
        With ``mode`` `BIAS`, ``qdd`` is not read; with `GRAVITY`, neither ``qd`` nor
        ``qdd`` (pass ``q``).
    mode : int
        `FULL` (``M qdd + h``), `BIAS` (``h``) or `GRAVITY` (gravity forces).
    g : float
        Gravity along the world's ``-z`` [m/s^2].
    B : tuple of 5 read-only float64 arrays
        The base's motion in the world (`exolink.loads.Prepared.base`): rotation
        world <- base (row-major, 9 per sample), position [m], angular velocity [rad/s],
        angular acceleration [rad/s^2], the origin's acceleration [m/s^2] (3 per
        sample); each of one sample (for all) or of N. A fixed base:
        `exolink.loads.fixed_base`.
    LJ : ndarray of int64, shape (K, 8)
        Per load: the joint carrying it, 1 for a world point, and where its force,
        moment and point are in ``L`` (offset, step per sample: 3 or 0)
        (`exolink.loads.Prepared.joints`).
    L : ndarray, shape (M,)
        The loads' force [N] and moment [N*m] in the world, point [m] in the link frame
        or the world (`exolink.loads.Prepared.values`).
    out : ndarray, shape (N * dof,), C-contiguous float64
        Receives the generalized forces [N*m, N].
    react : ndarray, shape (N * 6,) or (0,)
        Receives the base reaction in the world (force [N], moment about ``A_0``
        [N*m]), unless empty.

    Returns
    -------
    int
        `OK`, `NOT_FINITE` (an input read) or `OVERFLOW` (a result).
    """
    dof = n_free(P)
    J, n = P.shape[0], q.size // dof
    m = min(n, BLOCK) * J
    T = np.empty(3 * m + 9 * J)  # one allocation: angles, cosines, sines, body wrenches
    theta, cos, sin, W = T[:m], T[m:2 * m], T[2 * m:3 * m], T[3 * m:].reshape((J, 9))
    bad = 0.0
    for b in range(0, n, BLOCK):
        count = min(BLOCK, n - b)
        bad += angles(P, q, b * dof, count, dof, theta, cos, sin)
        for s in range(count):
            k = b + s
            i = k * dof
            bad += _rnea_loads_sample(P, q, qd, qdd, i, mode, g, B, k, cos, sin, s * J, W, out, i,
                                LJ, L, k, react, k * 6)
    status = result_status(bad, out)
    return status if status != OK else result_status(0.0, react)


@_inline
def _crba_sample(P, q, base, cos, sin, cbase, C, K, M, mbase, dof):
    """One sample of the mass matrix (free rows and columns) into ``M[mbase:]``.

    ``cos[cbase + j], sin[cbase + j]``: joint ``j``'s angle (`angles`); ``C`` (J, 3)
    and ``K`` (6, dof): scratch.
    """
    J = P.shape[0]
    for j in range(J):
        d = P[j, SHIFT]
        c, s = 1.0, 0.0
        if int(P[j, KIND]) == PZ:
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
            if kind == PZ:
                K[0, col], K[1, col], K[2, col] = h1, -h0, 0.0
                K[3, col], K[4, col], K[5, col] = 0.0, 0.0, m
            elif kind == RX:
                K[0, col], K[1, col], K[2, col] = sg * ixx, sg * ixy, sg * ixz
                K[3, col], K[4, col], K[5, col] = 0.0, -sg * h2, sg * h1
            elif kind == RY:
                K[0, col], K[1, col], K[2, col] = sg * ixy, sg * iyy, sg * iyz
                K[3, col], K[4, col], K[5, col] = sg * h2, 0.0, -sg * h0
            else:
                K[0, col], K[1, col], K[2, col] = sg * ixz, sg * iyz, sg * izz
                K[3, col], K[4, col], K[5, col] = -sg * h1, sg * h0, 0.0
            # Row col: joint j's motion axis against every column.
            comp = 5 if kind == PZ else kind
            rs = 1.0 if kind == PZ else sg
            for c in range(col, dof):
                val = rs * K[comp, c]
                M[mbase + col * dof + c] = val
                M[mbase + c * dof + col] = val
        if j == 0:
            break
        # Carry the columns into the parent frame: rotate, then shift by d e_z (independent
        # columns: no chain of dependent operations).
        c, s = C[j, 0], C[j, 1]
        if kind != PZ:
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
        m, h0, h1, h2, ixx, iyy, izz, ixy, ixz, iyz = composite_to_parent(
            kind, C[j, 0], C[j, 1], C[j, 2], m, h0, h1, h2, ixx, iyy, izz, ixy, ixz, iyz)


@_jit
def crba_serial_kernel(P, q, out):
    """The mass matrix of the free coordinates, batched, into ``out``, sample by sample.

    `exolink.compiled.mass_matrix` runs it for long chains, `crba.crba_kernel` otherwise;
    the arguments ``P``, ``q``, ``out`` and the result are those of `crba.crba_kernel`.
    """
    dof = n_free(P)
    J, n = P.shape[0], q.size // dof
    C = np.empty((J, 3))
    K = np.empty((6, dof))
    T = np.empty((3, min(n, BLOCK) * J))
    bad = 0.0
    for b in range(0, n, BLOCK):
        count = min(BLOCK, n - b)
        bad += angles(P, q, b * dof, count, dof, T[0], T[1], T[2])
        for s in range(count):
            i = b + s
            _crba_sample(P, q, i * dof, T[1], T[2], s * J, C, K, out, i * dof * dof, dof)
    return result_status(bad, out)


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
        at that threshold, or -1; ``-1 - status`` for `NOT_FINITE` (an input),
        `OVERFLOW` (the accelerations of a regular sample) or `SIZES` (the arrays are
        not all of ``N * dof`` entries; nothing is read).
    """
    dof = n_free(P)
    size = out.size
    if q.size != size or qd.size != size or tau.size != size or size % dof:
        return -1 - SIZES
    n = size // dof
    J = P.shape[0]
    W = np.empty((J, 9))
    C = np.empty((J, 3))
    K = np.empty((6, dof))
    T = np.empty((3, min(n, BLOCK) * J))
    M = np.empty(dof * dof)
    first = -1
    bad = overflow = 0.0
    for b in range(0, n, BLOCK):
        count = min(BLOCK, n - b)
        bad += angles(P, q, b * dof, count, dof, T[0], T[1], T[2])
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
            else:
                for k in range(dof):
                    overflow += out[base + k] * 0.0
    return forward_status(bad, overflow, first)
