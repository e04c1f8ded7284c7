"""Batched inverse dynamics: the Newton-Euler recursion on `crba.LANES` samples at once.

One sample per SIMD lane, as the batched mass matrix (`exolink.compiled.crba`): every
sample of a chain takes the same branches, so the recursion runs joint by joint with the
samples of a lane block as the innermost loop, which the compiler turns into vector
instructions. The numbers are those of `kernels.rnea_kernel` (the per-sample recursion),
bit for bit; a single state goes there, since a block of one lane costs the loop
overhead without the vector gain.

Layout (what makes the loops vectorize without address checks, as in `aba_lanes`): two
flat scratch arrays whose rows are `LANES` floats apart whatever the lane count of the
block, so the compiler sees that the rows a lane loop reads and writes never overlap:
``S``, the rows a block carries from joint to joint, and ``G``, `_PER_JOINT` rows per
joint. Each joint is one lane loop outwards for its motion (its shift and its rotation,
with the rows as constants in each branch of its kind), one for its body's wrench (the
same code for every kind) and one inwards, so the motion stays in registers within a
joint. The loops run on views that count no references (`common.unmanaged`).
``docs/performance.md`` has the figures.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import cast

import numpy as np
from numba.core import cgutils, types
from numba.extending import intrinsic

from ..jit import inline as _inline
from ..jit import jit as _jit
from .common import REDUCED, n_free, prefetch, result_status, sincos, unmanaged
from .crba import LANES
from .packing import (
    FULL,
    GRAVITY,
    H0,
    HAS_BODY,
    HELD,
    I0,
    KIND,
    MASS,
    NOT_FINITE,
    OFFSET,
    OVERFLOW,
    PZ,
    RX,
    RY,
    SHIFT,
    SIGN,
    SLOT,
)

_L = LANES  # the distance between two rows of the scratch ``S`` and ``G``
# Rows carried from joint to joint: the motion, angular velocity w, angular acceleration
# e, the origin's acceleration a (gravity as a support acceleration), each (x, y, z); the
# inward pass's force f (9-11) and moment n about the origin (12-14); per lane NaN where
# an input read is not finite; with a moving base, the frame's world pose (rotation
# entry ``3 r + c`` in 17-25, origin 26-28).
_W, _E, _A = 0, 3, 6
_F = 9
_CHECK = 15
_OVER = 16  # per lane: NaN where a generalized force is not finite
_R = 17
_LOAD = 29  # a load's force, free moment and point (world frame), 29-37
_RATE, _ACC = 38, 39  # the current joint's signed rate and acceleration
_OUT = 40  # the current joint's generalized force
_ROWS = 41
# Per joint, in a second array ``G`` (joint j's rows from ``_PER_JOINT * j * _L`` on):
# its angle (a shift's length), cosine and sine, and the wrench its body needs (force
# 3-5, moment 6-8).
_ANGLE, _COS, _SIN, _WRENCH = 0, 1, 2, 3
_PER_JOINT = 9
_LINE = 8  # float64 values per cache line (64 bytes)
assert _ROWS * _L % _LINE == 0  # so that G starts on a line as S does



@intrinsic
def _floats_at(typingctx, address, size):
    """The ``size`` float64 values at ``address`` as a C-contiguous array, unmanaged.

    A kernel reads a caller's arrays through a table of their data addresses (an
    integer each, `exolink.loads.Prepared.addresses`) rather than through one
    concatenated copy of them. As for `_unmanaged`, only for memory that outlives the
    view: arrays that the caller holds during the call.
    """
    result = types.Array(types.float64, 1, "C")

    def codegen(context, builder, signature, args):
        at, n = args
        view = context.make_array(result)(context, builder)
        data = builder.inttoptr(at, context.get_value_type(types.CPointer(types.float64)))
        item = context.get_constant(types.intp, 8)
        context.populate_array(view, data=data, shape=cgutils.pack_array(builder, [n]),
                               strides=cgutils.pack_array(builder, [item]), itemsize=item,
                               meminfo=None)
        return view._getvalue()

    return result(types.int64, types.int64), codegen


#: `_floats_at` as the compiled code calls it (an address and a count in, a view out).
floats_at = cast("Callable[[int, int], np.ndarray]", _floats_at)


@_inline
def _joint_values(P, j, jb, q, qd, qdd, mode, b, count, dof, L, S, G):
    """Joint ``j``'s value, cosine and sine (its rows from ``jb``), rate and acceleration.

    Read just before the joint's outward step: the rate and acceleration go to the
    carried rows `_RATE`, `_ACC`. Lanes from ``count`` on get the held value and no
    motion. The value is ``offset + sign * x`` [rad] (a prismatic joint: its shift plus
    its length [m], no cosine); rate and acceleration carry the sign. The check row
    becomes NaN where a coordinate read is not finite (one accumulator per lane: no
    chain of dependent additions). The samples' entries are first copied as they are
    (a strided read, which the compiler leaves scalar), then turned into values lane by
    lane (vectorized).
    """
    slot = int(P[j, SLOT])
    prismatic = int(P[j, KIND]) == PZ
    o = P[j, SHIFT] if prismatic else P[j, OFFSET]
    sg = 1.0 if prismatic else P[j, SIGN]
    held = P[j, HELD]
    first = count if slot >= 0 else 0
    for s in range(first, L):
        G[jb + _ANGLE * _L + s] = held
        S[_RATE * _L + s] = 0.0
        S[_ACC * _L + s] = 0.0
    if slot >= 0:  # unsigned indices: no test for negative ones
        i, step = np.uint64(b * dof + slot), np.uint64(dof)
        for s in range(count):
            G[jb + _ANGLE * _L + s] = q[i + np.uint64(s) * step]
        if mode < GRAVITY:
            for s in range(count):
                S[_RATE * _L + s] = qd[i + np.uint64(s) * step]
        else:
            for s in range(count):
                S[_RATE * _L + s] = 0.0
        if mode == FULL:
            for s in range(count):
                S[_ACC * _L + s] = qdd[i + np.uint64(s) * step]
        else:
            for s in range(count):
                S[_ACC * _L + s] = 0.0
    for s in range(L):
        x, v, a = G[jb + _ANGLE * _L + s], S[_RATE * _L + s], S[_ACC * _L + s]
        S[_CHECK * _L + s] += x * 0.0 + v * 0.0 + a * 0.0
        G[jb + _ANGLE * _L + s] = o + sg * x
        S[_RATE * _L + s] = sg * v
        S[_ACC * _L + s] = sg * a
    if not prismatic:
        large = 0
        for s in range(L):
            x = G[jb + _ANGLE * _L + s]
            c, sn = sincos(x)
            G[jb + _COS * _L + s] = c
            G[jb + _SIN * _L + s] = sn
            large += 0 if abs(x) < REDUCED else 1
        if large:  # libm's where the reduction is not exact enough, or not finite
            for s in range(L):
                x = G[jb + _ANGLE * _L + s]
                if not abs(x) < REDUCED:
                    G[jb + _COS * _L + s] = math.cos(x)
                    G[jb + _SIN * _L + s] = math.sin(x)


@_inline
def _fetch_next(q, qd, qdd, out, mode, b, L, n, dof, j, J):
    """Prefetch joint ``j``'s share (of ``J``) of the samples of the block after ``b``.

    Its inputs to read, its output to write. The block reads them joint by joint, a
    column at a time: without the prefetch the first joint's reads wait for their cache
    lines one after another (the inputs of a large batch are in the third-level cache
    or memory). Spread over the joints, so that a few lines are in flight at a time.
    """
    start, stop = (b + L) * dof, min(n, b + 2 * L) * dof
    if start >= stop:
        return
    first, last = start + (stop - start) * j // J, start + (stop - start) * (j + 1) // J
    for i in range(first, last + 7, 8):
        k = min(i, last - 1)
        prefetch(q, k, False)
        if mode < GRAVITY:
            prefetch(qd, k, False)
        if mode == FULL:
            prefetch(qdd, k, False)
        prefetch(out, k, True)


@_inline
def _wrench(S, G, P, j, jb, L):
    """The wrench joint ``j``'s body needs for the motion in ``S``, every lane, into its rows.

    ``m`` [kg], first moment ``h`` [kg*m], inertia about the frame origin [kg*m^2]:
    force ``m a + e x h + w x (w x h)``, moment ``I e + w x I w + h x a``. One loop for
    every kind of joint, after the joint's motion step (the motion rows are in the
    first-level cache), so that its code is compiled once.
    """
    m, h0, h1, h2, ixx, iyy, izz, ixy, ixz, iyz = _body(P, j)
    for s in range(L):
        w0, w1, w2 = S[_W * _L + s], S[(_W + 1) * _L + s], S[(_W + 2) * _L + s]
        e0, e1, e2 = S[_E * _L + s], S[(_E + 1) * _L + s], S[(_E + 2) * _L + s]
        a0, a1, a2 = S[_A * _L + s], S[(_A + 1) * _L + s], S[(_A + 2) * _L + s]
        t0 = w1 * h2 - w2 * h1
        t1 = w2 * h0 - w0 * h2
        t2 = w0 * h1 - w1 * h0
        o = jb + _WRENCH * _L + s
        G[o] = m * a0 + e1 * h2 - e2 * h1 + w1 * t2 - w2 * t1
        G[o + _L] = m * a1 + e2 * h0 - e0 * h2 + w2 * t0 - w0 * t2
        G[o + 2 * _L] = m * a2 + e0 * h1 - e1 * h0 + w0 * t1 - w1 * t0
        l0 = ixx * w0 + ixy * w1 + ixz * w2
        l1 = ixy * w0 + iyy * w1 + iyz * w2
        l2 = ixz * w0 + iyz * w1 + izz * w2
        G[o + 3 * _L] = ixx * e0 + ixy * e1 + ixz * e2 + w1 * l2 - w2 * l1 + h1 * a2 - h2 * a1
        G[o + 4 * _L] = ixy * e0 + iyy * e1 + iyz * e2 + w2 * l0 - w0 * l2 + h2 * a0 - h0 * a2
        G[o + 5 * _L] = ixz * e0 + iyz * e1 + izz * e2 + w0 * l1 - w1 * l0 + h0 * a1 - h1 * a0


@_inline
def _body(P, j):
    """Joint ``j``'s body: mass [kg], first moment (3) [kg*m], inertia (6) [kg*m^2]."""
    return (P[j, MASS], P[j, H0], P[j, H0 + 1], P[j, H0 + 2], P[j, I0], P[j, I0 + 1],
            P[j, I0 + 2], P[j, I0 + 3], P[j, I0 + 4], P[j, I0 + 5])


@_inline
def _turn_out(S, G, P, j, jb, L, k, ia, ib):
    """Carry ``w, e, a`` of every lane through rotation joint ``j`` about axis ``k``.

    First the joint's shift ``d`` along ``z`` [m] (``a += e x d + w x (w x d)``; with
    ``d = 0`` this adds exact zeros), then rows ``ia, ib`` (the plane of the rotation)
    turn by the joint's angle, and its rate [rad/s] and acceleration [rad/s^2] add about
    ``k``, with the rate's cross term in ``e``.
    """
    d = P[j, SHIFT]
    for s in range(L):
        c, sn = G[jb + _COS * _L + s], G[jb + _SIN * _L + s]
        u = S[_RATE * _L + s]
        w0, w1, w2 = S[_W * _L + s], S[(_W + 1) * _L + s], S[(_W + 2) * _L + s]
        S[_A * _L + s] += d * (S[(_E + 1) * _L + s] + w0 * w2)
        S[(_A + 1) * _L + s] += d * (w1 * w2 - S[_E * _L + s])
        S[(_A + 2) * _L + s] -= d * (w0 * w0 + w1 * w1)
        x, y = S[(_A + ia) * _L + s], S[(_A + ib) * _L + s]
        S[(_A + ia) * _L + s] = c * x + sn * y
        S[(_A + ib) * _L + s] = c * y - sn * x
        x, y = S[(_W + ia) * _L + s], S[(_W + ib) * _L + s]
        wa = c * x + sn * y
        wb = c * y - sn * x
        S[(_W + ia) * _L + s] = wa
        S[(_W + ib) * _L + s] = wb
        x, y = S[(_E + ia) * _L + s], S[(_E + ib) * _L + s]
        S[(_E + ia) * _L + s] = c * x + sn * y + u * wb
        S[(_E + ib) * _L + s] = c * y - sn * x - u * wa
        S[(_W + k) * _L + s] += u
        S[(_E + k) * _L + s] += S[_ACC * _L + s]


@_inline
def _slide_out(S, G, P, j, jb, L):
    """Carry ``w, e, a`` of every lane through prismatic joint ``j`` (along ``z``).

    The shift by the drive's length ``d`` [m], then its rate [m/s] (Coriolis ``2 w x
    v``) and acceleration [m/s^2].
    """
    for s in range(L):
        d = G[jb + _ANGLE * _L + s]
        v = S[_RATE * _L + s]
        w0, w1, w2 = S[_W * _L + s], S[(_W + 1) * _L + s], S[(_W + 2) * _L + s]
        S[_A * _L + s] = S[_A * _L + s] + d * (S[(_E + 1) * _L + s] + w0 * w2) + 2.0 * v * w1
        S[(_A + 1) * _L + s] = S[(_A + 1) * _L + s] + d * (w1 * w2 - S[_E * _L + s]) - 2.0 * v * w0
        S[(_A + 2) * _L + s] = (S[(_A + 2) * _L + s] - d * (w0 * w0 + w1 * w1)
                               + S[_ACC * _L + s])


@_inline
def _inwards(S, G, P, j, jb, L, row, ia, ib, prismatic):
    """Joint ``j`` inwards, every lane: add its body's wrench, take its generalized force.

    The carried wrench gains the body's (zero rows for a joint without one); the
    component along the joint's axis, moment ``row`` (a rotation) or force 2 (a shift),
    signed, goes to the joint's output row; then the wrench turns into the parent frame
    (rows ``ia, ib``: ``a, b = c a - s b, s a + c b``) and its moment moves by the
    shift ``d`` along ``z`` [m] (the drive's length for a prismatic joint).
    """
    sg = 1.0 if prismatic else P[j, SIGN]
    fixed = P[j, SHIFT]
    for s in range(L):
        o = jb + _WRENCH * _L + s  # the six rows written out: a loop over them here
        S[_F * _L + s] += G[o]  # would be the innermost loop, and stay scalar
        S[(_F + 1) * _L + s] += G[o + _L]
        S[(_F + 2) * _L + s] += G[o + 2 * _L]
        S[(_F + 3) * _L + s] += G[o + 3 * _L]
        S[(_F + 4) * _L + s] += G[o + 4 * _L]
        S[(_F + 5) * _L + s] += G[o + 5 * _L]
        S[_OUT * _L + s] = sg * S[(_F + row) * _L + s]
        if prismatic:
            d = G[jb + _ANGLE * _L + s]
        else:
            d = fixed
            c, sn = G[jb + _COS * _L + s], G[jb + _SIN * _L + s]
            x, y = S[(_F + ia) * _L + s], S[(_F + ib) * _L + s]
            S[(_F + ia) * _L + s] = c * x - sn * y
            S[(_F + ib) * _L + s] = sn * x + c * y
            x, y = S[(_F + 3 + ia) * _L + s], S[(_F + 3 + ib) * _L + s]
            S[(_F + 3 + ia) * _L + s] = c * x - sn * y
            S[(_F + 3 + ib) * _L + s] = sn * x + c * y
        S[(_F + 3) * _L + s] -= d * S[(_F + 1) * _L + s]
        S[(_F + 4) * _L + s] += d * S[_F * _L + s]


@_inline
def _shift_pose(S, d, s):
    """``p <- p + d R e_z`` in lane ``s`` of the world pose: a shift by ``d`` [m] along z."""
    S[(_R + 9) * _L + s] += d * S[(_R + 2) * _L + s]
    S[(_R + 10) * _L + s] += d * S[(_R + 5) * _L + s]
    S[(_R + 11) * _L + s] += d * S[(_R + 8) * _L + s]


@_inline
def _turn_pose(S, G, jb, L, ca, cb, d, shift):
    """The world pose of every lane through a rotation joint, in one lane loop.

    ``p += d R e_z`` first if ``shift`` (the joint's fixed shift ``d`` [m]), then
    ``R <- R Rk``: columns ``ca, cb`` of ``R`` (entry ``3 r + c`` is row ``r``, column
    ``c``) turn by the joint's cosine and sine, in its rows from ``jb``.
    """
    for s in range(L):
        c, sn = G[jb + _COS * _L + s], G[jb + _SIN * _L + s]
        if shift:
            _shift_pose(S, d, s)
        for r in range(3):
            x, y = S[(_R + 3 * r + ca) * _L + s], S[(_R + 3 * r + cb) * _L + s]
            S[(_R + 3 * r + ca) * _L + s] = c * x + sn * y
            S[(_R + 3 * r + cb) * _L + s] = c * y - sn * x


@_inline
def _carry_pose(S, G, P, j, jb, L, kind, position):
    """The world pose of every lane through joint ``j``: ``p += d R e_z``, ``R <- R Rk``.

    The origin ``p`` only if ``position`` (a world point is read at this joint's body
    or beyond; a link point needs the rotation alone). The columns are constants in
    each branch of the joint's kind (`_turn_pose`), so that the compiler sees which
    rows a lane loop reads and writes.
    """
    if kind == PZ:
        if position:
            for s in range(L):
                _shift_pose(S, G[jb + _ANGLE * _L + s], s)
        return
    d = P[j, SHIFT]
    shift = position and d != 0.0
    if kind == RX:
        if shift:
            _turn_pose(S, G, jb, L, 1, 2, d, True)
        else:
            _turn_pose(S, G, jb, L, 1, 2, d, False)
    elif kind == RY:
        if shift:
            _turn_pose(S, G, jb, L, 2, 0, d, True)
        else:
            _turn_pose(S, G, jb, L, 2, 0, d, False)
    elif shift:
        _turn_pose(S, G, jb, L, 0, 1, d, True)
    else:
        _turn_pose(S, G, jb, L, 0, 1, d, False)


@_inline
def _pose(S, s):
    """The rotation (9 entries, row by row) of lane ``s``'s world pose."""
    return (S[_R * _L + s], S[(_R + 1) * _L + s], S[(_R + 2) * _L + s],
            S[(_R + 3) * _L + s], S[(_R + 4) * _L + s], S[(_R + 5) * _L + s],
            S[(_R + 6) * _L + s], S[(_R + 7) * _L + s], S[(_R + 8) * _L + s])


@_jit
def _load_wrench(S, G, jb, LJ, k, b, count):
    """Subtract load ``k`` from the wrench in the rows from ``jb``, lanes of samples ``b ..``.

    Its force, free moment and point are read in place (``LJ`` holds their addresses,
    `exolink.loads.Prepared.addresses`) and first copied into lanes (a strided read, left
    scalar; a value for all samples is spread), then the arithmetic runs lane by lane
    (`_apply_load`, vectorized).
    """
    for f in range(3):  # force [N], free moment [N*m], point [m]
        row, step = (_LOAD + 3 * f) * _L, LJ[k, 3 + 2 * f]
        LV = floats_at(LJ[k, 2 + 2 * f], 3 + step * (b + count - 1))
        o = np.uint64(_offset(step * b))
        if step == 0:
            for r in range(3):
                x = LV[o + np.uint64(r)]
                for s in range(count):
                    S[row + r * _L + s] = x
        else:
            for s in range(count):
                i = o + np.uint64(s) * np.uint64(step)
                S[row + s] = LV[i]
                S[row + _L + s] = LV[i + np.uint64(1)]
                S[row + 2 * _L + s] = LV[i + np.uint64(2)]
    if LJ[k, 1] != 0:
        _apply_load(S, G, _offset(jb), count, True)
    else:
        _apply_load(S, G, _offset(jb), count, False)


@_inline
def _apply_load(S, G, jb, count, world):
    """Subtract the load in the load rows from the wrench in the rows from ``jb``.

    Its force [N] and moment [N*m] turn from the world into the frame (``R^T``); a
    ``world`` point [m] is taken from the frame's origin and turned too; the moment
    about the origin gains ``x cross f``.
    """
    for s in range(count):
        R0, R1, R2, R3, R4, R5, R6, R7, R8 = _pose(S, s)
        x0, x1, x2 = S[_LOAD * _L + s], S[(_LOAD + 1) * _L + s], S[(_LOAD + 2) * _L + s]
        fx = R0 * x0 + R3 * x1 + R6 * x2  # the force, world -> this frame
        fy = R1 * x0 + R4 * x1 + R7 * x2
        fz = R2 * x0 + R5 * x1 + R8 * x2
        y0, y1, y2 = (S[(_LOAD + 3) * _L + s], S[(_LOAD + 4) * _L + s],
                      S[(_LOAD + 5) * _L + s])  # the free moment
        x0, x1, x2 = (S[(_LOAD + 6) * _L + s], S[(_LOAD + 7) * _L + s],
                      S[(_LOAD + 8) * _L + s])  # the point
        if world:  # a world point: from this origin, in this frame
            x0 -= S[(_R + 9) * _L + s]
            x1 -= S[(_R + 10) * _L + s]
            x2 -= S[(_R + 11) * _L + s]
            x0, x1, x2 = (R0 * x0 + R3 * x1 + R6 * x2,
                          R1 * x0 + R4 * x1 + R7 * x2,
                          R2 * x0 + R5 * x1 + R8 * x2)
        o = jb + _WRENCH * _L + s
        G[o] -= fx
        G[o + _L] -= fy
        G[o + 2 * _L] -= fz
        G[o + 3 * _L] -= x1 * fz - x2 * fy + R0 * y0 + R3 * y1 + R6 * y2
        G[o + 4 * _L] -= x2 * fx - x0 * fz + R1 * y0 + R4 * y1 + R7 * y2
        G[o + 5 * _L] -= x0 * fy - x1 * fx + R2 * y0 + R5 * y1 + R8 * y2


@_jit
def _frame_zero(B, g, b, count, L, S):
    """The motion of frame 0 in its own frame, lane by lane, and its world pose.

    The motion rows of ``S`` receive ``w, e`` and ``a`` (gravity ``g`` [m/s^2] as a
    support acceleration) from the base's motion ``B`` of samples ``b ..`` (unused
    lanes: the last sample's), the pose rows its rotation and origin. A fixed base gives
    exactly ``w = e = 0, a = (0, 0, g)``. The rotation and the origin are copied into
    lanes (`_lanes_of`); the three vectors, when each has a value per sample, are read
    in the lane loop that turns them into frame 0 (`_vector_into`), else copied into
    lanes and turned there (`_into_frame`). A call per block, not inlined: the kernel
    compiles faster.
    """
    BR, BP, BW, BE, BA = B
    _lanes_of(BR, 9, _R, b, count, L, S)
    _lanes_of(BP, 3, _R + 9, b, count, L, S)
    if BW.size > 3 and BE.size > 3 and BA.size > 3:
        o = np.uint64(_offset(3 * b))
        _vector_into(BW, _W, 0.0, o, count, S)
        _vector_into(BE, _E, 0.0, o, count, S)
        _vector_into(BA, _A, g, o, count, S)
        for r in range(9):
            for s in range(count, L):
                S[r * _L + s] = S[r * _L + count - 1]
        return
    _lanes_of(BW, 3, _W, b, count, L, S)
    _lanes_of(BE, 3, _E, b, count, L, S)
    _lanes_of(BA, 3, _A, b, count, L, S)
    for s in range(L):
        _into_frame(S, _W, 0.0, s)
        _into_frame(S, _E, 0.0, s)
        _into_frame(S, _A, g, s)


@_inline
def _fetch_next_motion(B, LJ, b, L, n, j, J):
    """Prefetch joint ``j``'s share (of ``J``) of the next block's base and load values.

    As `_fetch_next` does for the states: the fields with a value per sample (the
    base's rotation, 9 per sample, and its vectors, 3; each load's, 3), the samples of
    the block after ``b`` (``L`` lanes, ``n`` samples), spread over the joints so that
    a few lines are in flight at a time. After other work has left the caches cold (a
    benchmark's turns with Pinocchio) the loads kernel took 1.57-1.60x the plain one's
    time without it, 1.40x with it.
    """
    start, stop = b + L, min(n, b + 2 * L)
    first, last = start + (stop - start) * j // J, start + (stop - start) * (j + 1) // J
    if first >= last:
        return
    BR, BP, BW, BE, BA = B
    if BR.size > 9:
        for e in range(9 * first, 9 * last + 7, 8):
            prefetch(BR, min(e, 9 * last - 1), False)
    for field in (BP, BW, BE, BA):
        if field.size > 3:
            for e in range(3 * first, 3 * last + 7, 8):
                prefetch(field, min(e, 3 * last - 1), False)
    for k in range(LJ.shape[0]):
        for f in range(3):
            if LJ[k, 3 + 2 * f] != 0:  # 3 per sample
                values = floats_at(LJ[k, 2 + 2 * f], 3 * n)
                for e in range(3 * first, 3 * last + 7, 8):
                    prefetch(values, min(e, 3 * last - 1), False)


@_inline
def _lanes_of(field, width, row, b, count, L, S):
    """Rows ``row ..`` of ``S``: a base field's ``width`` entries of samples ``b ..``.

    Its one value for all spread over the lanes (vectorized), or its samples copied
    four at a time (each group's ``4 width`` entries read in order, unsigned indices);
    unused lanes (from ``count``) get the last sample's.
    """
    if field.size == width:
        for r in range(width):
            x = field[r]
            for s in range(L):
                S[(row + r) * _L + s] = x
        return
    o, w = np.uint64(_offset(width * b)), np.uint64(width)
    top = np.uint64(_offset(row * _L))
    full = count - count % 4
    for s0 in range(0, full, 4):
        for r in range(width):
            for t in range(4):
                u = np.uint64(s0 + t)
                S[top + np.uint64(r * _L) + u] = field[o + w * u + np.uint64(r)]
    for s in range(full, count):
        u = np.uint64(s)
        for r in range(width):
            S[top + np.uint64(r * _L) + u] = field[o + w * u + np.uint64(r)]
    for r in range(width):
        for s in range(count, L):
            S[(row + r) * _L + s] = S[(row + r) * _L + count - 1]


@_inline
def _vector_into(field, row, gz, o, count, S):
    """Rows ``row .. row + 3``, lanes up to ``count``: ``R^T (x + gz e_z)`` of a field.

    ``x`` is the field's vector of each sample from entry ``o`` on (3 per sample), read
    in the lane loop; ``R`` the lane's world pose, in ``S`` already.
    """
    for s in range(count):
        u = o + np.uint64(3) * np.uint64(s)
        x0, x1, x2 = field[u], field[u + np.uint64(1)], field[u + np.uint64(2)]
        R0, R1, R2, R3, R4, R5, R6, R7, R8 = _pose(S, s)
        S[row * _L + s] = R0 * x0 + R3 * x1 + R6 * x2 + gz * R6
        S[(row + 1) * _L + s] = R1 * x0 + R4 * x1 + R7 * x2 + gz * R7
        S[(row + 2) * _L + s] = R2 * x0 + R5 * x1 + R8 * x2 + gz * R8


@_inline
def _into_frame(S, row, gz, s):
    """Rows ``row .. row + 3`` of lane ``s``, a world vector ``x``: ``R^T (x + gz e_z)``.

    ``R`` is the lane's world pose.
    """
    x0, x1, x2 = S[row * _L + s], S[(row + 1) * _L + s], S[(row + 2) * _L + s]
    R0, R1, R2, R3, R4, R5, R6, R7, R8 = _pose(S, s)
    S[row * _L + s] = R0 * x0 + R3 * x1 + R6 * x2 + gz * R6
    S[(row + 1) * _L + s] = R1 * x0 + R4 * x1 + R7 * x2 + gz * R7
    S[(row + 2) * _L + s] = R2 * x0 + R5 * x1 + R8 * x2 + gz * R8


@_inline
def _base_of(field, width, k):
    """Where sample ``k`` of a base field is: its own entries, or the one for all."""
    return _offset(width * k) if field.size > width else 0


@_inline
def _offset(o):
    """An index ``o >= 0`` into a flat array, as the compiler can see it is one.

    Without it every entry read at ``o + r`` carries numba's test for a negative index
    (from the end); an index known non-negative (``max``) lets LLVM drop them all.
    """
    return max(o, 0)


def _lanes_blocks(moving: bool):
    """The lane blocks of inverse dynamics, with (``moving``) or without the loads code.

    One body for both: ``moving`` is a constant of the closure, so numba prunes the
    branches it decides before typing them, and the plain kernel compiles without
    the code of a moving base, the loads and the base reaction (and without the helpers
    that only it calls).

    Parameters
    ----------
    moving : bool
        Whether the blocks read the base's motion ``B``, the loads ``LJ`` and write
        ``react``; without, they run a fixed base and no loads (and ignore them).

    Returns
    -------
    numba dispatcher
        ``blocks(P, q, qd, qdd, g, mode, B, LJ, out, react, S, G) -> status``, with
        the kernel's scratch ``S, G`` (`_scratch`).
    """

    @_jit
    def blocks(P, q, qd, qdd, g, mode, B, LJ, out, react, S, G):
        """The kernel's lane blocks, on views of its arrays that count no references."""
        P, q, qd, qdd, out, S, G = (unmanaged(P), unmanaged(q), unmanaged(qd), unmanaged(qdd),
                                    unmanaged(out), unmanaged(S), unmanaged(G))
        if moving:
            LJ, react = unmanaged(LJ), unmanaged(react)
            B = (unmanaged(B[0]), unmanaged(B[1]), unmanaged(B[2]), unmanaged(B[3]),
                 unmanaged(B[4]))
        dof = n_free(P)
        J, n = P.shape[0], q.size // dof
        L = max(1, min(LANES, n))  # lanes of a block (the rows stay `LANES` apart)
        K = LJ.shape[0]
        last = world = -1  # the last body with a load, with a world point: the world
        for k in range(K):  # pose is carried that far, its origin that far
            last = max(last, LJ[k, 0])
            world = max(world, LJ[k, 0] if LJ[k, 1] != 0 else -1)
        for b in range(0, n, L):
            count = min(L, n - b)
            if moving:
                _frame_zero(B, g, b, count, L, S)
            else:  # a fixed base: w = e = 0, a = (0, 0, g), as `_frame_zero` gives it
                for r in range(9):
                    for s in range(L):
                        S[r * _L + s] = 0.0
                for s in range(L):
                    S[(_A + 2) * _L + s] = g
            for j in range(J):
                jb = _PER_JOINT * j * _L
                _fetch_next(q, qd, qdd, out, mode, b, L, n, dof, j, J)
                if moving:  # the base's and the loads' values too
                    _fetch_next_motion(B, LJ, b, L, n, j, J)
                _joint_values(P, j, jb, q, qd, qdd, mode, b, count, dof, L, S, G)
                kind = int(P[j, KIND])
                body = P[j, HAS_BODY] != 0.0
                # the rows as constants in each branch, so that the compiler sees which
                # rows a lane loop reads and writes
                if kind == PZ:
                    _slide_out(S, G, P, j, jb, L)
                elif kind == RX:
                    _turn_out(S, G, P, j, jb, L, 0, 1, 2)
                elif kind == RY:
                    _turn_out(S, G, P, j, jb, L, 1, 2, 0)
                else:
                    _turn_out(S, G, P, j, jb, L, 2, 0, 1)
                if body:  # zero rows of G otherwise
                    _wrench(S, G, P, j, jb, L)
                if moving and j <= last:  # the world pose, up to the last loaded body
                    _carry_pose(S, G, P, j, jb, L, kind, j <= world)
                if moving and body:
                    for k in range(K):
                        if LJ[k, 0] == j:
                            _load_wrench(S, G, jb, LJ, k, b, count)
            # Inwards: the wrench carried by each joint, its component along the joint's axis.
            for r in range(6):
                for s in range(L):
                    S[(_F + r) * _L + s] = 0.0
            for j in range(J - 1, -1, -1):
                jb = _offset(_PER_JOINT * j * _L)  # known >= 0: no test for negative indices
                kind = int(P[j, KIND])
                if kind == PZ:
                    _inwards(S, G, P, j, jb, L, 2, 0, 1, True)
                elif kind == RX:
                    _inwards(S, G, P, j, jb, L, 3, 1, 2, False)
                elif kind == RY:
                    _inwards(S, G, P, j, jb, L, 4, 2, 0, False)
                else:
                    _inwards(S, G, P, j, jb, L, 5, 0, 1, False)
                slot = int(P[j, SLOT])
                if slot >= 0:  # the generalized force out, and its check
                    i, step = np.uint64(b * dof + slot), np.uint64(dof)
                    for s in range(count):  # vectorized
                        S[_OVER * _L + s] += S[_OUT * _L + s] * 0.0
                    for s in range(count):  # a strided write: scalar
                        out[i + np.uint64(s) * step] = S[_OUT * _L + s]
            if moving and react.size:  # frame 0 -> world: R_base (f, n)
                BR = B[0]
                for s in range(count):
                    o = _base_of(BR, 9, b + s)
                    t = _offset((b + s) * 6)
                    for r in range(3):
                        r0, r1, r2 = BR[o + 3 * r], BR[o + 3 * r + 1], BR[o + 3 * r + 2]
                        react[t + r] = (r0 * S[_F * _L + s] + r1 * S[(_F + 1) * _L + s]
                                        + r2 * S[(_F + 2) * _L + s])
                        react[t + 3 + r] = (r0 * S[(_F + 3) * _L + s] + r1 * S[(_F + 4) * _L + s]
                                            + r2 * S[(_F + 5) * _L + s])
        bad = over = 0.0
        for s in range(L):
            bad += S[_CHECK * _L + s]
            over += S[_OVER * _L + s]
        if bad != 0.0:
            return NOT_FINITE
        return OVERFLOW if over != 0.0 else result_status(0.0, react)

    return blocks


_plain_blocks = _lanes_blocks(False)
_moving_blocks = _lanes_blocks(True)


@_inline
def _scratch(P):
    """The scratch of a lane kernel: ``S`` and ``G``, each on a 64-byte boundary.

    ``S``: the rows carried from joint to joint (the checks 0); ``G``: the rows per
    joint (zeros: a bodiless joint's wrench). One allocation, placed so that both start
    on a cache line (``S`` is a whole number of lines long): malloc gives 16 bytes, and a
    block of lanes that starts in the middle of a line splits every second 32-byte
    load and store across two lines (the kernels took 1.12-1.14x the time; which one a
    call got depended on the heap).
    """
    ns, ng = _ROWS * _L, _PER_JOINT * P.shape[0] * _L
    buf = np.zeros(ns + ng + _LINE)
    o = ((-buf.ctypes.data) % (8 * _LINE)) // 8
    return buf[o:o + ns], buf[o + ns:o + ns + ng]


# The kernels hold the scratch while their blocks run on views of it that count no
# references. Module-level functions calling module-level dispatchers: numba's disk
# cache keys a closure by its cells, and a dispatcher in a cell pickles differently in
# every process, so a kernel closing over its blocks was compiled again on every run.
@_jit
def rnea_lanes_kernel(P, q, qd, qdd, g, mode, B, LJ, out, react):
    """Inverse dynamics of the free coordinates, batched, samples in SIMD lanes.

    A fixed base and no loads: ``B, LJ, react`` are ignored (pass the fixed base and
    empty arrays); the numbers of `kernels.rnea_kernel`, bit for bit. Parameters, units
    and status: those of `kernels.rnea_loads_kernel`, but for the loads: ``LJ`` is their
    table with the data address of each field in place of its offset into ``L``
    (`exolink.loads.Prepared.addresses`), so that the loads' arrays are read in place.
    """
    S, G = _scratch(P)
    return _plain_blocks(P, q, qd, qdd, g, mode, B, LJ, out, react, S, G)


@_jit
def rnea_lanes_loads_kernel(P, q, qd, qdd, g, mode, B, LJ, out, react):
    """`rnea_lanes_kernel` with a moving base, external loads and the base reaction.

    The base's motion ``B``, the loads' table of addresses ``LJ``, the reaction ``react``;
    `kernels.rnea_loads_kernel` computes the same for one state, with fused
    multiply-adds; on a fixed base without loads the numbers of `rnea_lanes_kernel`.
    """
    S, G = _scratch(P)
    return _moving_blocks(P, q, qd, qdd, g, mode, B, LJ, out, react, S, G)
