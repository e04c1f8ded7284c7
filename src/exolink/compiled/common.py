"""Scalar helpers shared by the compiled kernels (`kernels`, `crba`, `aba`).

The angles pass, a joint's state, and the composite-rigid-body step.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import cast

import numpy as np
from llvmlite import ir
from numba.core import cgutils, types
from numba.extending import intrinsic

from ..jit import inline as _inline
from ..jit import jit as _jit
from .packing import (
    FULL,
    GRAVITY,
    HELD,
    KIND,
    NOT_FINITE,
    OFFSET,
    OK,
    OVERFLOW,
    PZ,
    RX,
    RY,
    RZ,
    SHIFT,
    SIGN,
    SLOT,
)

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
REDUCED = 1e5  # |x| below which the three-part reduction is exact enough (`sincos`)


@_inline
def sincos(x):
    """``(cos(x), sin(x))`` [x in rad] without branches or calls, for ``|x| < 1e5``.

    Within about 1 ulp of libm there; beyond, and for non-finite ``x``, the caller
    takes libm's (`sincos_into`). Inlined into a lane loop, the loop vectorizes.
    """
    k = math.floor(x * _TWO_OVER_PI + 0.5)
    r = ((x - k * _PIO2_1) - k * _PIO2_2) - k * _PIO2_3
    z = r * r
    sn = r + r * z * (_S1 + z * (_S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))))
    cs = 1.0 - 0.5 * z + z * z * (_C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (_C5 + z * _C6)))))
    quadrant = np.int64(k) & 3
    swap = (quadrant & 1) == 1
    a = sn if swap else cs
    b = cs if swap else sn
    return (-a if (quadrant == 1 or quadrant == 2) else a), (-b if quadrant >= 2 else b)


@_jit
def sincos_into(x, cos, sin, n):
    """``cos[i], sin[i] = cos(x[i]), sin(x[i])`` [x in rad] for ``i < n``."""
    for i in range(n):
        cos[i], sin[i] = sincos(x[i])
    for i in range(n):
        if not abs(x[i]) < REDUCED:  # large or not finite
            cos[i] = math.cos(x[i])
            sin[i] = math.sin(x[i])


@intrinsic
def _unmanaged(typingctx, array):
    """A view of ``array`` that counts no references (its memory manager pointer null).

    Every array that an inlined helper receives is a new variable, and numba counts a
    reference on it with an atomic increment and decrement, which LLVM cannot remove
    around a loop: in a kernel that calls helpers per joint and lane block, more than
    the arithmetic. On a view without a memory manager those calls test a null
    pointer and LLVM folds them away. Only for arrays that outlive the view: a
    kernel's arguments, whose caller holds them during the call.
    """
    def codegen(context, builder, signature, args):
        source = context.make_array(signature.args[0])(context, builder, value=args[0])
        view = context.make_array(signature.return_type)(context, builder)
        cgutils.copy_struct(view, source)
        view.meminfo = cgutils.get_null_value(view.meminfo.type)
        view.parent = cgutils.get_null_value(view.parent.type)
        return view._getvalue()

    return array(array), codegen


#: `_unmanaged` as the compiled code calls it (one array in, its view out).
unmanaged = cast("Callable[[np.ndarray], np.ndarray]", _unmanaged)


@intrinsic
def _prefetch(typingctx, array, index, write):
    """Ask the processor to fetch the cache line of ``array[index]`` (no wait, no fault).

    ``llvm.prefetch`` into the second-level cache (``write``, a literal bool: for a
    store). The index is not checked: a prefetch of an address outside the array is
    ignored by the processor, and reads nothing that the caller sees.
    """
    def codegen(context, builder, signature, args):
        ary = context.make_array(signature.args[0])(context, builder, value=args[0])
        at = builder.gep(ary.data, [args[1]])
        i8p = ir.IntType(8).as_pointer()
        i32 = ir.IntType(32)
        fn = cgutils.get_or_insert_function(
            builder.module, ir.FunctionType(ir.VoidType(), [i8p, i32, i32, i32]),
            "llvm.prefetch.p0")
        rw = 1 if signature.args[2].literal_value else 0
        builder.call(fn, [builder.bitcast(at, i8p), i32(rw), i32(2), i32(1)])
        return context.get_dummy_value()

    if not isinstance(write, types.BooleanLiteral):
        return None
    return types.none(array, index, write), codegen


#: `_prefetch` as the compiled code calls it: ``prefetch(array, index, write)``.
prefetch = cast("Callable[[np.ndarray, int, bool], None]", _prefetch)


@_inline
def angles(P, q, base, count, dof, theta, cos, sin):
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
def result_status(bad, out):
    """`NOT_FINITE` if ``bad`` (an input check) is not 0, `OVERFLOW` if ``out`` is not finite.

    Else `OK`. The results are checked in one pass with four accumulators (no chain
    of dependent additions).
    """
    if bad != 0.0:
        return NOT_FINITE
    s0 = s1 = s2 = s3 = 0.0
    n = out.size
    for i in range(0, n - 3, 4):
        s0 += out[i] * 0.0
        s1 += out[i + 1] * 0.0
        s2 += out[i + 2] * 0.0
        s3 += out[i + 3] * 0.0
    for i in range(n - n % 4, n):
        s0 += out[i] * 0.0
    return OK if s0 + s1 + s2 + s3 == 0.0 else OVERFLOW


@_inline
def forward_status(bad, overflow, first):
    """A forward kernel's result: ``first`` (a singular sample or -1), else ``-1 - status``."""
    if bad != 0.0:
        return -1 - NOT_FINITE
    if overflow != 0.0:
        return -1 - OVERFLOW
    return first


@_inline
def lane_values(P, q, b, count, dof, X, check):
    """Joint values of a lane block of samples ``b .. b + count``, their cosines and sines.

    ``X`` (3, J, L) receives per joint and lane the angle ``offset + sign * x`` [rad]
    (a prismatic joint: its shift plus its length [m]), its cosine and its sine; lanes
    from ``count`` on get the held value. ``check[s]`` (L,) becomes NaN where a
    coordinate read is not finite (one accumulator per lane: no chain of dependent
    additions).
    """
    J, L = X.shape[1], X.shape[2]
    for j in range(J):
        slot = int(P[j, SLOT])
        prismatic = int(P[j, KIND]) == PZ
        o = P[j, SHIFT] if prismatic else P[j, OFFSET]
        sg = 1.0 if prismatic else P[j, SIGN]
        held = o + sg * P[j, HELD]
        for s in range(L):
            X[0, j, s] = held
        if slot >= 0:
            for s in range(count):
                x = q[(b + s) * dof + slot]
                check[s] += x * 0.0
                X[0, j, s] = o + sg * x
    flat = X.reshape(3 * J * L)
    sincos_into(flat[:J * L], flat[J * L:2 * J * L], flat[2 * J * L:], J * L)


@_inline
def joint_state(P, j, q, qd, qdd, base, mode):
    """Value, rate and acceleration of joint ``j`` for the sample at ``base``; check."""
    slot = int(P[j, SLOT])
    if slot < 0:
        return P[j, HELD], 0.0, 0.0, 0.0
    x = q[base + slot]
    v = qd[base + slot] if mode < GRAVITY else 0.0
    a = qdd[base + slot] if mode == FULL else 0.0
    return x, v, a, x * 0.0 + v * 0.0 + a * 0.0


@_inline
def n_free(P):
    """The number of free coordinates of the packed structure ``P``."""
    n = 0
    for j in range(P.shape[0]):
        if P[j, SLOT] >= 0.0:
            n += 1
    return n


@_inline
def composite_to_parent(kind, c, s, d, m, h0, h1, h2, ixx, iyy, izz, ixy, ixz, iyz):
    """A composite body ``(m, h, I)`` from a joint's child frame into its parent frame.

    Rotate by the joint (``h -> R h``, ``I -> R I R^T``; ``c, s`` the cosine and sine of
    its angle, no rotation for a prismatic joint), then shift the reference point by
    ``d e_z`` [m] (parallel axes). ``m`` [kg], ``h = m c`` [kg*m] and the inertia about
    the frame origin ``I`` (``xx, yy, zz, xy, xz, yz``) [kg*m^2]; returns the 10 values
    in the parent frame.
    """
    cc, ss, cs = c * c, s * s, c * s
    if kind == RX:  # plane (y, z)
        h1, h2 = c * h1 - s * h2, s * h1 + c * h2
        ixy, ixz = c * ixy - s * ixz, s * ixy + c * ixz
        iyy, izz, iyz = (cc * iyy - 2.0 * cs * iyz + ss * izz,
                         ss * iyy + 2.0 * cs * iyz + cc * izz,
                         cs * (iyy - izz) + (cc - ss) * iyz)
    elif kind == RY:  # plane (z, x)
        h2, h0 = c * h2 - s * h0, s * h2 + c * h0
        iyz, ixy = c * iyz - s * ixy, s * iyz + c * ixy
        izz, ixx, ixz = (cc * izz - 2.0 * cs * ixz + ss * ixx,
                         ss * izz + 2.0 * cs * ixz + cc * ixx,
                         cs * (izz - ixx) + (cc - ss) * ixz)
    elif kind == RZ:  # plane (x, y)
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
    return m, h0, h1, h2, ixx, iyy, izz, ixy, ixz, iyz
