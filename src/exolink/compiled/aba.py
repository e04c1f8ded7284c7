"""The articulated-body algorithm (Featherstone), compiled: forward dynamics in O(n)."""

from __future__ import annotations

import numpy as np

from ..jit import jit as _jit
from .common import angles, composite_to_parent, forward_status, joint_state, n_free
from .packing import (
    BIAS,
    BLOCK,
    H0,
    HAS_BODY,
    I0,
    KIND,
    MASS,
    PZ,
    RX,
    RY,
    RZ,
    SHIFT,
    SIGN,
    SIZES,
    SLOT,
)


@_jit
def _rot(kind, c, s, x, y, z):
    """``R v`` for the rotation of a joint of ``kind`` (identity for prismatic)."""
    if kind == RX:
        return x, c * y - s * z, s * y + c * z
    if kind == RY:
        return s * z + c * x, y, c * z - s * x
    if kind == RZ:
        return c * x - s * y, s * x + c * y, z
    return x, y, z


@_jit
def _rot_back(kind, c, s, x, y, z):
    """``R^T v`` (see `_rot`)."""
    return _rot(kind, c, -s, x, y, z)


@_jit
def _force_up(kind, c, s, d, n0, n1, n2, f0, f1, f2):
    """A spatial force (moment about the origin, force) from a joint's child to its parent.

    Rotate, then move the reference point back by ``d e_z``.
    """
    n0, n1, n2 = _rot(kind, c, s, n0, n1, n2)
    f0, f1, f2 = _rot(kind, c, s, f0, f1, f2)
    return n0 - d * f1, n1 + d * f0, n2, f0, f1, f2


@_jit
def _motion_down(kind, c, s, d, w0, w1, w2, v0, v1, v2):
    """A spatial motion (angular, velocity of the origin) from a joint's parent to its child.

    Move the reference point by ``d e_z``, then rotate back.
    """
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
        x, rate, _, _ = joint_state(P, j, q, qd, qd, base, BIAS)
        d = P[j, SHIFT] + (x if kind == PZ else 0.0)
        c, s = (1.0, 0.0) if kind == PZ else (cos[cbase + j], sin[cbase + j])
        w0, w1, w2, v0, v1, v2 = _motion_down(kind, c, s, d, w0, w1, w2, v0, v1, v2)
        # The joint's own motion s * rate, and c = v x (s * rate).
        sw0 = sw1 = sw2 = sv2 = 0.0
        if kind == PZ:
            sv2 = rate
        else:
            u = P[j, SIGN] * rate
            if kind == RX:
                sw0 = u
            elif kind == RY:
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
            col = 5 if kind == PZ else kind
            sg = 1.0 if kind == PZ else P[j, SIGN]
            for a in range(6):
                S[j, 12 + a] = sg * A[j, a, col]
            D = sg * S[j, 12 + col]
            S[j, 18] = D
            S[j, 19] = tau[base + slot] - sg * S[j, 6 + col]
            diag = m if kind == PZ else (ixx, iyy, izz)[kind]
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
        c, s = (1.0, 0.0) if kind == PZ else (cos[cbase + j], sin[cbase + j])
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
        m, h0, h1, h2, ixx, iyy, izz, ixy, ixz, iyz = composite_to_parent(
            kind, c, s, d, m, h0, h1, h2, ixx, iyy, izz, ixy, ixz, iyz)
    for j in range(J):
        if int(P[j, SLOT]) >= 0 and not S[j, 18] > rtol * scale:
            return False
    # Pass 3, outwards: accelerations (gravity as an upward acceleration of the support).
    e0 = e1 = e2 = a0 = a1 = 0.0
    a2 = g
    for j in range(J):
        kind = int(P[j, KIND])
        c, s = (1.0, 0.0) if kind == PZ else (cos[cbase + j], sin[cbase + j])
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
            if kind == PZ:
                a2 += acc
            elif kind == RX:
                e0 += P[j, SIGN] * acc
            elif kind == RY:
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
    dof = n_free(P)
    size = out.size
    if q.size != size or qd.size != size or tau.size != size or size % dof:
        return -1 - SIZES
    n = size // dof
    J = P.shape[0]
    S = np.empty((J, 22))
    A = np.empty((J + 1, 6, 6))
    T = np.empty((3, min(n, BLOCK) * J))
    first = -1
    bad = overflow = 0.0
    for b in range(0, n, BLOCK):
        count = min(BLOCK, n - b)
        bad += angles(P, q, b * dof, count, dof, T[0], T[1], T[2])
        for s in range(count):
            i = b + s
            base = i * dof
            for k in range(dof):
                bad += qd[base + k] * 0.0 + tau[base + k] * 0.0
            if not _aba_sample(P, q, qd, tau, base, g, T[1], T[2], s * J, rtol, S, A, out):
                out[base:base + dof] = np.nan
                if first < 0:
                    first = i
            else:
                for k in range(dof):
                    overflow += out[base + k] * 0.0
    return forward_status(bad, overflow, first)
