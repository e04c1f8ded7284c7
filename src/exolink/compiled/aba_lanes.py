"""Batched forward dynamics: the articulated-body algorithm on `crba.LANES` samples at once.

One sample per SIMD lane, as the batched mass matrix and inverse dynamics
(`exolink.compiled.crba`, `exolink.compiled.rnea`): every sample of a chain takes the
same branches, so Featherstone's three passes run joint by joint with the samples of a
lane block as the innermost loop over scratch arrays ``(quantity, lanes)``.

The chain is serial, so the articulated inertia is one running symmetric 6x6 matrix
carried inwards (its 21 entries of the upper triangle, rows of `_IX`), not one per
joint. Every joint is elementary (a rotation about ``x``, ``y`` or ``z``, or a shift
along ``z``): its motion axis picks one column of that matrix (``U = IA s``,
``D = s^T IA s``), the update ``IA - U U^T / D`` is a rank-one update, and carrying the
matrix into the parent's frame mixes two pairs of rows and columns (a rotation) or adds
multiples of two rows and columns (a shift). The numbers are those of
`aba.aba_kernel` (the per-sample algorithm) to rounding, with the same singularity test.
"""

from __future__ import annotations

import numpy as np

from ..jit import contract as _contract
from ..jit import inline_contract as _inline_contract
from .common import composite_to_parent, forward_status, lane_values, n_free
from .crba import LANES
from .packing import (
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

# Fused multiply-adds allowed (`exolink.jit.contract`): 0.83-0.89 of the time without them.
# The numbers differ from `aba.aba_kernel`'s by rounding; a lane's do not depend on the
# lane count or the block (tested bit for bit), so threads give those of one call.
_jit, _inline = _contract, _inline_contract

# Scratch layout. Two flat arrays whose rows are `LANES` apart whatever the lane count
# (known at run time only, as in `crba`): the compiler then sees that two rows of one
# array never overlap and vectorizes the lane loops without checking addresses. ``S``
# holds what a block carries from joint to joint, ``G`` what each joint keeps for the
# next pass; ``X`` (the joints' angles, cosines and sines of `lane_values`) is only read.
# The three are carved from one allocation (`_scratch`).
_W = LANES
_V = 0  # S rows 0-5: a frame's velocity (angular, linear), then its acceleration
_A = 6  # 6-26: the articulated inertia, upper triangle (`_IX`)
_B = 27  # 27-32: the articulated bias force (moment, force)
_Z = 33  # 33-42: the composite rigid body: m, h (3), I (xx, yy, zz, xy, xz, yz)
_T = 43  # a joint's rate [rad/s, m/s] or force [N*m, N], then its acceleration
_SCALE = 44  # the largest diagonal entry of M so far
_PIVOT = 45  # the smallest pivot D so far (NaN once one is NaN)
_OVER = 46  # the results' finiteness check (NaN where not finite)
_CHECK = 47  # the inputs' finiteness check
_BIAS = 48  # 48-53: a body's bias force, before it goes to ``G``
_ROWS = 54
# G rows per joint: only what a later pass reads (11 rows; there were 15, with c's two
# zero rows, U, D, u and 1 / D, and a fourth pass over G for the singularity test).
_C = 0  # 0-3: the bias acceleration c = v x (s rate) in its four rows that can be nonzero
_UD = 4  # 4-9: the body's bias force v x* I v, then U / D (U = IA s)
_E = 10  # u / D (u = tau - s^T pA)
_PER_JOINT = 11


def _triangle_row(p, q):
    """The row (from `_A`) of entry ``(p, q)`` of the symmetric articulated inertia."""
    p, q = min(p, q), max(p, q)
    return _A + p * 6 - (p * (p - 1)) // 2 + q - p


#: `_triangle_row` as a constant table, ``_IX[p][q]``: a lookup with constant indices
#: folds to a constant, where a compiled function called with literal indices was
#: compiled once per pair (45 small functions, 2 s of CPU).
_IX = tuple(tuple(_triangle_row(p, q) for q in range(6)) for p in range(6))


@_inline
def _turn(S, r, t, c, sn, s):
    """Rows ``r, t`` of lane ``s`` of ``S``: ``a, b = c a - s b, s a + c b``."""
    x, y = S[r * _W + s], S[t * _W + s]
    S[r * _W + s] = c * x - sn * y
    S[t * _W + s] = sn * x + c * y


@_inline
def _motion_into_child(S, X, j, L, J, d0, prismatic, ia, ib, s):
    """Lane ``s``'s motion (rows `_V`) from joint ``j``'s parent frame into its child.

    Move the reference point by ``d e_z`` (``d0``, or a prismatic joint's length from
    ``X``), then turn back by the joint's angle (plane ``ia, ib``).
    """
    d = X[j * L + s] if prismatic else d0
    S[(_V + 3) * _W + s] += d * S[(_V + 1) * _W + s]
    S[(_V + 4) * _W + s] -= d * S[_V * _W + s]
    if not prismatic:
        c, sn = X[(J + j) * L + s], X[(2 * J + j) * L + s]
        a, b = (_V + ia) * _W + s, (_V + ib) * _W + s
        x, y = S[a], S[b]
        S[a], S[b] = c * x + sn * y, c * y - sn * x
        a, b = a + 3 * _W, b + 3 * _W
        x, y = S[a], S[b]
        S[a], S[b] = c * x + sn * y, c * y - sn * x


@_inline
def _velocity_step(S, G, X, j, L, J, d0, prismatic, k, ia, ib):
    """Pass 1 at joint ``j``: the velocity of its frame and ``c = v x (s rate)`` into ``G``.

    The rate (row `_T`) adds about axis ``k`` (along ``z`` for a prismatic joint). ``c``
    is zero but in rows ``ia, ib, 3 + ia, 3 + ib`` (a rotation) or ``3, 4`` (a shift),
    which go to the four rows `_C` in that order (a shift's last two are zeros).
    """
    g = (j * _PER_JOINT + _C) * _W
    for s in range(L):
        _motion_into_child(S, X, j, L, J, d0, prismatic, ia, ib, s)
        u = S[_T * _W + s]
        if prismatic:
            S[(_V + 5) * _W + s] += u
            G[g + s] = u * S[(_V + 1) * _W + s]
            G[g + _W + s] = -u * S[_V * _W + s]
            G[g + 2 * _W + s] = 0.0
            G[g + 3 * _W + s] = 0.0
        else:
            S[(_V + k) * _W + s] += u
            G[g + s] = u * S[(_V + ib) * _W + s]
            G[g + _W + s] = -u * S[(_V + ia) * _W + s]
            G[g + 2 * _W + s] = u * S[(_V + 3 + ib) * _W + s]
            G[g + 3 * _W + s] = -u * S[(_V + 3 + ia) * _W + s]


@_jit
def _body_bias(P, S, G, j, L):
    """The body's bias force ``v x* I v`` (moment, force) of every lane into ``G``.

    Computed into rows `_BIAS` of ``S``, then copied (a loop that writes one array
    only is vectorized; writing ``G`` there left it scalar).
    """
    m = P[j, MASS]
    h0, h1, h2 = P[j, H0], P[j, H0 + 1], P[j, H0 + 2]
    ixx, iyy, izz = P[j, I0], P[j, I0 + 1], P[j, I0 + 2]
    ixy, ixz, iyz = P[j, I0 + 3], P[j, I0 + 4], P[j, I0 + 5]
    for s in range(L):
        w0, w1, w2 = S[_V * _W + s], S[(_V + 1) * _W + s], S[(_V + 2) * _W + s]
        v0, v1, v2 = S[(_V + 3) * _W + s], S[(_V + 4) * _W + s], S[(_V + 5) * _W + s]
        L0 = ixx * w0 + ixy * w1 + ixz * w2 + h1 * v2 - h2 * v1
        L1 = ixy * w0 + iyy * w1 + iyz * w2 + h2 * v0 - h0 * v2
        L2 = ixz * w0 + iyz * w1 + izz * w2 + h0 * v1 - h1 * v0
        p0 = m * v0 + w1 * h2 - w2 * h1
        p1 = m * v1 + w2 * h0 - w0 * h2
        p2 = m * v2 + w0 * h1 - w1 * h0
        S[(_BIAS + 0) * _W + s] = w1 * L2 - w2 * L1 + v1 * p2 - v2 * p1
        S[(_BIAS + 1) * _W + s] = w2 * L0 - w0 * L2 + v2 * p0 - v0 * p2
        S[(_BIAS + 2) * _W + s] = w0 * L1 - w1 * L0 + v0 * p1 - v1 * p0
        S[(_BIAS + 3) * _W + s] = w1 * p2 - w2 * p1
        S[(_BIAS + 4) * _W + s] = w2 * p0 - w0 * p2
        S[(_BIAS + 5) * _W + s] = w0 * p1 - w1 * p0
    g = (j * _PER_JOINT + _UD) * _W
    for r in range(6):
        for s in range(L):
            G[g + r * _W + s] = S[(_BIAS + r) * _W + s]


@_inline
def _add_body(P, S, G, j, L):
    """Add joint ``j``'s body to every lane's articulated inertia, bias force and composite.

    The spatial inertia ``[[I_o, [h]x], [[h]x^T, m E]]`` about the frame origin.
    """
    m, h0, h1, h2 = P[j, MASS], P[j, H0], P[j, H0 + 1], P[j, H0 + 2]
    ixx, iyy, izz = P[j, I0], P[j, I0 + 1], P[j, I0 + 2]
    ixy, ixz, iyz = P[j, I0 + 3], P[j, I0 + 4], P[j, I0 + 5]
    g = (j * _PER_JOINT + _UD) * _W
    for s in range(L):
        S[_IX[0][0] * _W + s] += ixx
        S[_IX[0][1] * _W + s] += ixy
        S[_IX[0][2] * _W + s] += ixz
        S[_IX[0][4] * _W + s] -= h2
        S[_IX[0][5] * _W + s] += h1
        S[_IX[1][1] * _W + s] += iyy
        S[_IX[1][2] * _W + s] += iyz
        S[_IX[1][3] * _W + s] += h2
        S[_IX[1][5] * _W + s] -= h0
        S[_IX[2][2] * _W + s] += izz
        S[_IX[2][3] * _W + s] -= h1
        S[_IX[2][4] * _W + s] += h0
        S[_IX[3][3] * _W + s] += m
        S[_IX[4][4] * _W + s] += m
        S[_IX[5][5] * _W + s] += m
        S[_B * _W + s] += G[g + s]
        S[(_B + 1) * _W + s] += G[g + _W + s]
        S[(_B + 2) * _W + s] += G[g + 2 * _W + s]
        S[(_B + 3) * _W + s] += G[g + 3 * _W + s]
        S[(_B + 4) * _W + s] += G[g + 4 * _W + s]
        S[(_B + 5) * _W + s] += G[g + 5 * _W + s]
        S[_Z * _W + s] += m
        S[(_Z + 1) * _W + s] += h0
        S[(_Z + 2) * _W + s] += h1
        S[(_Z + 3) * _W + s] += h2
        S[(_Z + 4) * _W + s] += ixx
        S[(_Z + 5) * _W + s] += iyy
        S[(_Z + 6) * _W + s] += izz
        S[(_Z + 7) * _W + s] += ixy
        S[(_Z + 8) * _W + s] += ixz
        S[(_Z + 9) * _W + s] += iyz


@_inline
def _articulate(S, G, j, L, col, sg, c0, c1, c2, c3):
    """Joint ``j``'s pivot, and the articulated inertia and bias force it passes on.

    ``U = IA s``, ``D = s^T IA s``, ``u = tau - s^T pA`` (tau in row `_T`); ``U / D``
    and ``u / D`` into ``G``, ``D`` into the lanes' smallest pivot (row `_PIVOT`, NaN
    once a pivot is NaN); then ``IA -= U U^T / D`` and ``pA += IA c + U u / D`` with the
    updated ``IA``. ``s`` is ``sg`` times unit vector ``col``; ``c`` is zero outside rows
    ``c0 .. c3``, which `_velocity_step` wrote to `_C` in that order.
    """
    g = j * _PER_JOINT * _W
    for s in range(L):
        D = S[_IX[col][col] * _W + s]
        u = S[_T * _W + s] - sg * S[(_B + col) * _W + s]
        e = 1.0 / D
        smallest = S[_PIVOT * _W + s]
        S[_PIVOT * _W + s] = D if (D < smallest or D != D) else smallest
        G[g + _E * _W + s] = u * e
        U0 = sg * S[_IX[0][col] * _W + s]
        U1 = sg * S[_IX[1][col] * _W + s]
        U2 = sg * S[_IX[2][col] * _W + s]
        U3 = sg * S[_IX[3][col] * _W + s]
        U4 = sg * S[_IX[4][col] * _W + s]
        U5 = sg * S[_IX[5][col] * _W + s]
        V0, V1, V2, V3, V4, V5 = U0 * e, U1 * e, U2 * e, U3 * e, U4 * e, U5 * e
        G[g + _UD * _W + s] = V0
        G[g + (_UD + 1) * _W + s] = V1
        G[g + (_UD + 2) * _W + s] = V2
        G[g + (_UD + 3) * _W + s] = V3
        G[g + (_UD + 4) * _W + s] = V4
        G[g + (_UD + 5) * _W + s] = V5
        S[_IX[0][0] * _W + s] -= U0 * V0
        S[_IX[0][1] * _W + s] -= U0 * V1
        S[_IX[0][2] * _W + s] -= U0 * V2
        S[_IX[0][3] * _W + s] -= U0 * V3
        S[_IX[0][4] * _W + s] -= U0 * V4
        S[_IX[0][5] * _W + s] -= U0 * V5
        S[_IX[1][1] * _W + s] -= U1 * V1
        S[_IX[1][2] * _W + s] -= U1 * V2
        S[_IX[1][3] * _W + s] -= U1 * V3
        S[_IX[1][4] * _W + s] -= U1 * V4
        S[_IX[1][5] * _W + s] -= U1 * V5
        S[_IX[2][2] * _W + s] -= U2 * V2
        S[_IX[2][3] * _W + s] -= U2 * V3
        S[_IX[2][4] * _W + s] -= U2 * V4
        S[_IX[2][5] * _W + s] -= U2 * V5
        S[_IX[3][3] * _W + s] -= U3 * V3
        S[_IX[3][4] * _W + s] -= U3 * V4
        S[_IX[3][5] * _W + s] -= U3 * V5
        S[_IX[4][4] * _W + s] -= U4 * V4
        S[_IX[4][5] * _W + s] -= U4 * V5
        S[_IX[5][5] * _W + s] -= U5 * V5
        x0 = G[g + _C * _W + s]
        x1 = G[g + (_C + 1) * _W + s]
        x2 = G[g + (_C + 2) * _W + s]
        x3 = G[g + (_C + 3) * _W + s]
        # pA += IA c + U u / D (c in rows c0 .. c3), written out: a compiled helper
        # called with literal rows was compiled once per row and kind (24 functions, 3 s)
        S[(_B + 0) * _W + s] += (S[_IX[0][c0] * _W + s] * x0 + S[_IX[0][c1] * _W + s] * x1
                                 + S[_IX[0][c2] * _W + s] * x2 + S[_IX[0][c3] * _W + s] * x3
                                 + V0 * u)
        S[(_B + 1) * _W + s] += (S[_IX[1][c0] * _W + s] * x0 + S[_IX[1][c1] * _W + s] * x1
                                 + S[_IX[1][c2] * _W + s] * x2 + S[_IX[1][c3] * _W + s] * x3
                                 + V1 * u)
        S[(_B + 2) * _W + s] += (S[_IX[2][c0] * _W + s] * x0 + S[_IX[2][c1] * _W + s] * x1
                                 + S[_IX[2][c2] * _W + s] * x2 + S[_IX[2][c3] * _W + s] * x3
                                 + V2 * u)
        S[(_B + 3) * _W + s] += (S[_IX[3][c0] * _W + s] * x0 + S[_IX[3][c1] * _W + s] * x1
                                 + S[_IX[3][c2] * _W + s] * x2 + S[_IX[3][c3] * _W + s] * x3
                                 + V3 * u)
        S[(_B + 4) * _W + s] += (S[_IX[4][c0] * _W + s] * x0 + S[_IX[4][c1] * _W + s] * x1
                                 + S[_IX[4][c2] * _W + s] * x2 + S[_IX[4][c3] * _W + s] * x3
                                 + V4 * u)
        S[(_B + 5) * _W + s] += (S[_IX[5][c0] * _W + s] * x0 + S[_IX[5][c1] * _W + s] * x1
                                 + S[_IX[5][c2] * _W + s] * x2 + S[_IX[5][c3] * _W + s] * x3
                                 + V5 * u)


@_inline
def _turn_symmetric(S, ra, rab, rb, cc, ss, cs, s):
    """``R S R^T`` for the symmetric 2x2 in rows ``ra, rab, rb`` (``R`` turns by c, s)."""
    a, b, d = S[ra * _W + s], S[rab * _W + s], S[rb * _W + s]
    S[ra * _W + s] = cc * a - 2.0 * cs * b + ss * d
    S[rb * _W + s] = ss * a + 2.0 * cs * b + cc * d
    S[rab * _W + s] = cs * (a - d) + (cc - ss) * b


def _to_parent_of(kind, k, ia, ib):
    """The step of `_inwards` into the parent's frame for joints of one ``kind``.

    Parameters
    ----------
    kind : int
        `RX`, `RY`, `RZ` or `PZ`.
    k, ia, ib : int
        The joint's axis and the plane it turns (``2, 0, 1`` for a shift along ``z``).

    Returns
    -------
    numba function (inlined)
        ``to_parent(S, X, j, L, J, d0)``: every lane's articulated inertia, bias force
        and composite into joint ``j``'s parent. Turn by the joint's rotation (plane
        ``ia, ib`` of both halves: ``G IA G^T``, ``G pA``), then shift the reference
        point by ``d e_z`` (``S IA S^T``, ``S pA``, ``n += d e_z x f``); ``d`` is ``d0``,
        or a prismatic joint's length from ``X``. The kind and its rows are constants of
        the closure, so numba prunes the other kinds' code before typing it (one copy per
        kind instead of four: the compile time of `_inwards`).
    """
    prismatic = kind == PZ
    qa, qb, qk = 3 + ia, 3 + ib, 3 + k

    @_inline
    def to_parent(S, X, j, L, J, d0):
        for s in range(L):
            c, sn = 1.0, 0.0
            if not prismatic:
                c, sn = X[(J + j) * L + s], X[(2 * J + j) * L + s]
                _turn(S, _IX[k][ia], _IX[k][ib], c, sn, s)
                _turn(S, _IX[k][qa], _IX[k][qb], c, sn, s)
                _turn(S, _IX[qk][ia], _IX[qk][ib], c, sn, s)
                _turn(S, _IX[qk][qa], _IX[qk][qb], c, sn, s)
                cc, ss, cs = c * c, sn * sn, c * sn
                _turn_symmetric(S, _IX[ia][ia], _IX[ia][ib], _IX[ib][ib], cc, ss, cs, s)
                _turn_symmetric(S, _IX[qa][qa], _IX[qa][qb], _IX[qb][qb], cc, ss, cs, s)
                # the 2x2 block (ia, ib) x (qa, qb): rows, then columns
                _turn(S, _IX[ia][qa], _IX[ib][qa], c, sn, s)
                _turn(S, _IX[ia][qb], _IX[ib][qb], c, sn, s)
                _turn(S, _IX[ia][qa], _IX[ia][qb], c, sn, s)
                _turn(S, _IX[ib][qa], _IX[ib][qb], c, sn, s)
                _turn(S, _B + ia, _B + ib, c, sn, s)
                _turn(S, _B + qa, _B + qb, c, sn, s)
            d = X[j * L + s] if prismatic else d0
            m03, m04 = S[_IX[0][3] * _W + s], S[_IX[0][4] * _W + s]
            m13, m14 = S[_IX[1][3] * _W + s], S[_IX[1][4] * _W + s]
            S[_IX[0][0] * _W + s] += d * (d * S[_IX[4][4] * _W + s] - 2.0 * m04)
            S[_IX[1][1] * _W + s] += d * (d * S[_IX[3][3] * _W + s] + 2.0 * m13)
            S[_IX[0][1] * _W + s] += d * (m03 - m14 - d * S[_IX[3][4] * _W + s])
            for r in range(2, 6):  # rows 0, 1 of columns 2-5: -= d row 4, += d row 3
                S[_IX[0][r] * _W + s] -= d * S[_IX[4][r] * _W + s]
                S[_IX[1][r] * _W + s] += d * S[_IX[3][r] * _W + s]
            S[_B * _W + s] -= d * S[(_B + 4) * _W + s]
            S[(_B + 1) * _W + s] += d * S[(_B + 3) * _W + s]
            z = _Z * _W + s
            (S[z], S[z + _W], S[z + 2 * _W], S[z + 3 * _W], S[z + 4 * _W], S[z + 5 * _W],
             S[z + 6 * _W], S[z + 7 * _W], S[z + 8 * _W], S[z + 9 * _W]) = composite_to_parent(
                kind, c, sn, d, S[z], S[z + _W], S[z + 2 * _W], S[z + 3 * _W], S[z + 4 * _W],
                S[z + 5 * _W], S[z + 6 * _W], S[z + 7 * _W], S[z + 8 * _W], S[z + 9 * _W])

    return to_parent


_to_parent_pz = _to_parent_of(PZ, 2, 0, 1)
_to_parent_rx = _to_parent_of(RX, 0, 1, 2)
_to_parent_ry = _to_parent_of(RY, 1, 2, 0)
_to_parent_rz = _to_parent_of(RZ, 2, 0, 1)


@_inline
def _acceleration_step(S, G, X, j, L, J, d0, prismatic, free, col, sg, k, ia, ib, c0, c1,
                       c2, c3):
    """Pass 3 at joint ``j``: the acceleration of its frame, and of a free joint into `_T`.

    ``a = X a_parent + c``, ``qdd = u / D - (U / D) . a``, ``a += s qdd``.
    """
    g = j * _PER_JOINT * _W
    for s in range(L):
        _motion_into_child(S, X, j, L, J, d0, prismatic, ia, ib, s)
        if free:
            S[(_V + c0) * _W + s] += G[g + _C * _W + s]
            S[(_V + c1) * _W + s] += G[g + (_C + 1) * _W + s]
            S[(_V + c2) * _W + s] += G[g + (_C + 2) * _W + s]
            S[(_V + c3) * _W + s] += G[g + (_C + 3) * _W + s]
            u = g + _UD * _W + s
            t = G[g + _E * _W + s] - (
                G[u] * S[_V * _W + s] + G[u + _W] * S[(_V + 1) * _W + s]
                + G[u + 2 * _W] * S[(_V + 2) * _W + s] + G[u + 3 * _W] * S[(_V + 3) * _W + s]
                + G[u + 4 * _W] * S[(_V + 4) * _W + s] + G[u + 5 * _W] * S[(_V + 5) * _W + s])
            S[_T * _W + s] = t
            S[(_V + col) * _W + s] += sg * t


@_jit
def _outwards(P, S, G, X, qd, b, count, L, dof):
    """Pass 1 on a lane block (samples ``b .. b + count``): velocities, c, bias forces."""
    J = P.shape[0]
    # Pass 1, outwards: velocities, bias accelerations c and the bodies' bias forces.
    for j in range(J):
        kind = int(P[j, KIND])
        slot = int(P[j, SLOT])
        if slot >= 0:
            sg = 1.0 if kind == PZ else P[j, SIGN]
            for s in range(count):
                x = qd[(b + s) * dof + slot]
                S[_CHECK * _W + s] += x * 0.0
                S[_T * _W + s] = sg * x
        else:
            for s in range(L):
                S[_T * _W + s] = 0.0
        d = P[j, SHIFT]
        if kind == PZ:
            _velocity_step(S, G, X, j, L, J, d, True, 2, 0, 1)
        elif kind == RX:
            _velocity_step(S, G, X, j, L, J, d, False, 0, 1, 2)
        elif kind == RY:
            _velocity_step(S, G, X, j, L, J, d, False, 1, 2, 0)
        else:
            _velocity_step(S, G, X, j, L, J, d, False, 2, 0, 1)
        if P[j, HAS_BODY] != 0.0:
            _body_bias(P, S, G, j, L)


@_jit
def _inwards(P, S, G, X, tau, b, count, L, dof):
    """Pass 2 on a lane block: pivots, articulated inertias and bias forces, M's diagonal."""
    J = P.shape[0]
    # Pass 2, inwards: pivots, articulated inertias and bias forces; the composite
    # rigid body gives the diagonal of M for the singularity test.
    for r in range(_A, _T):
        for s in range(L):
            S[r * _W + s] = 0.0
    for s in range(L):
        S[_PIVOT * _W + s] = np.inf
    for j in range(J - 1, -1, -1):
        kind = int(P[j, KIND])
        slot = int(P[j, SLOT])
        if P[j, HAS_BODY] != 0.0:
            _add_body(P, S, G, j, L)
        if slot >= 0:
            for s in range(count):
                x = tau[(b + s) * dof + slot]
                S[_CHECK * _W + s] += x * 0.0
                S[_T * _W + s] = x
            diag = _Z if kind == PZ else _Z + 4 + kind  # M's diagonal entry: m or I_kk
            for s in range(L):
                S[_SCALE * _W + s] = max(S[_SCALE * _W + s], S[diag * _W + s])
            sg = P[j, SIGN]
            if kind == PZ:
                _articulate(S, G, j, L, 5, 1.0, 3, 4, 0, 1)
            elif kind == RX:
                _articulate(S, G, j, L, 0, sg, 1, 2, 4, 5)
            elif kind == RY:
                _articulate(S, G, j, L, 1, sg, 2, 0, 5, 3)
            else:
                _articulate(S, G, j, L, 2, sg, 0, 1, 3, 4)
        if j == 0:
            break
        d = P[j, SHIFT]
        if kind == PZ:
            _to_parent_pz(S, X, j, L, J, d)
        elif kind == RX:
            _to_parent_rx(S, X, j, L, J, d)
        elif kind == RY:
            _to_parent_ry(S, X, j, L, J, d)
        else:
            _to_parent_rz(S, X, j, L, J, d)


@_jit
def _accelerations(P, S, G, X, out, b, count, L, dof, g):
    """Pass 3 on a lane block: the accelerations of the free joints into ``out``."""
    J = P.shape[0]
    # Pass 3, outwards: accelerations (gravity as an upward acceleration of the support).
    for r in range(6):
        for s in range(L):
            S[(_V + r) * _W + s] = g if r == 5 else 0.0
    for j in range(J):
        kind = int(P[j, KIND])
        slot = int(P[j, SLOT])
        d = P[j, SHIFT]
        sg = P[j, SIGN]
        if slot < 0:
            if kind == PZ:
                _acceleration_step(S, G, X, j, L, J, d, True, False, 5, 1.0, 2, 0, 1,
                                   3, 4, 0, 1)
            else:
                ia, ib = (kind + 1) % 3, (kind + 2) % 3
                for s in range(L):
                    _motion_into_child(S, X, j, L, J, d, False, ia, ib, s)
            continue
        if kind == PZ:
            _acceleration_step(S, G, X, j, L, J, d, True, True, 5, 1.0, 2, 0, 1,
                               3, 4, 0, 1)
        elif kind == RX:
            _acceleration_step(S, G, X, j, L, J, d, False, True, 0, sg, 0, 1, 2,
                               1, 2, 4, 5)
        elif kind == RY:
            _acceleration_step(S, G, X, j, L, J, d, False, True, 1, sg, 1, 2, 0,
                               2, 0, 5, 3)
        else:
            _acceleration_step(S, G, X, j, L, J, d, False, True, 2, sg, 2, 0, 1,
                               0, 1, 3, 4)
        for s in range(count):
            x = S[_T * _W + s]
            S[_OVER * _W + s] += x * 0.0
            out[(b + s) * dof + slot] = x


#: Where the scratch arrays start, in bytes modulo the `_W` lanes of a row: S's rows, G's
#: and X's are all `_W` lanes apart, so two arrays whose starts differ by a multiple of
#: a row have rows 4,096 bytes apart, and a load from one waits for an earlier store to
#: the other (the processor compares 12 address bits). With separate allocations that
#: depended on where malloc put them: 1.3x the time in a worker thread against the
#: main thread, or from one process to the next.
_S_AT, _G_AT, _X_AT = 0, 64, 96


@_inline
def _scratch(nx, ng):
    """``X`` (``nx``), ``S`` (zeros) and ``G`` (``ng``) in one allocation, placed by `_S_AT`."""
    row = _W * 8
    buf = np.empty(nx + _ROWS * _W + ng + 3 * _W)
    base = buf.ctypes.data
    o = ((_S_AT - base) % row) // 8
    S = buf[o:o + _ROWS * _W]
    S[:] = 0.0
    o += _ROWS * _W
    o += ((_G_AT - base - 8 * o) % row) // 8
    G = buf[o:o + ng]
    o += ng
    o += ((_X_AT - base - 8 * o) % row) // 8
    return buf[o:o + nx], S, G


@_jit
def aba_lanes_kernel(P, q, qd, tau, g, rtol, out):
    """Forward dynamics of the free coordinates, batched, samples in SIMD lanes.

    The articulated-body algorithm (O(J) per sample) with the arguments, result and
    singularity test of `aba.aba_kernel`.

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
        A pivot ``D <= rtol * max_k M_kk`` (or ``D <= 0``) makes the sample singular.
    out : ndarray, shape (N * dof,), C-contiguous float64
        Receives the accelerations [rad/s^2, m/s^2]; rows of singular samples are NaN.

    Returns
    -------
    int
        The flat index of the first singular sample, or -1; ``-1 - status`` for
        `NOT_FINITE` (an input), `OVERFLOW` (the accelerations of a regular sample) or
        `SIZES` (the arrays are not all of ``N * dof`` entries; nothing is read).
    """
    # int64, not the literal 0 that type inference first sees in `n_free`'s count:
    # with that literal each pass compiled twice, once for it.
    dof = np.int64(n_free(P))
    size = out.size
    if q.size != size or qd.size != size or tau.size != size or size % dof:
        return -1 - SIZES
    n = size // dof
    J = P.shape[0]
    L = max(1, min(_W, n))  # the lane count: known at run time only
    values, S, G = _scratch(3 * J * L, J * _PER_JOINT * _W)
    check = S[_CHECK * _W:_CHECK * _W + L]  # the row the passes add to
    first = -1
    overflow = 0.0
    for b in range(0, n, L):
        count = min(L, n - b)
        # a last, partial block runs as many lanes as its samples, rounded up to whole
        # vectors of 4 (a lane's numbers do not depend on the lane count)
        lanes = min(L, -(-count // 4) * 4)
        X = values[:3 * J * lanes]
        lane_values(P, q, b, count, dof, X.reshape((3, J, lanes)), check)
        for r in range(_CHECK):  # all but the inputs' check
            for s in range(lanes):
                S[r * _W + s] = 0.0
        _outwards(P, S, G, X, qd, b, count, lanes, dof)
        _inwards(P, S, G, X, tau, b, count, lanes, dof)
        _accelerations(P, S, G, X, out, b, count, lanes, dof, g)
        for s in range(count):
            D = S[_PIVOT * _W + s]
            if not (D > 0.0 and D > rtol * S[_SCALE * _W + s]):
                i = (b + s) * dof
                out[i:i + dof] = np.nan
                if first < 0:
                    first = b + s
            else:
                overflow += S[_OVER * _W + s]
    bad = 0.0
    for s in range(L):
        bad += S[_CHECK * _W + s]
    return forward_status(bad, overflow, first)
