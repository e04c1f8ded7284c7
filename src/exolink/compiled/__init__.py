"""Compiled batched kernels (numba): inverse dynamics, mass matrix, forward dynamics.

The same recursions as the reference kernels of `exolink.reference` (``rnea``,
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

The wrappers here (`inverse_dynamics`, `mass_matrix`, `forward_dynamics`) take a
`Chain` and arrays ``(..., dof)`` like the public functions, with a short path for
arrays that need no conversion (a controller's single state). The package imports
numba; `exolink.backend.backend` imports it only when numba is installed and
``EXOLINK_NO_JIT`` is not set. The wrappers implement the `exolink.backend.Backend`
protocol, as `exolink.reference` does. Modules: `packing` (the packed chain, the
joint-kind and mode constants, the decorators), `common` (the angles pass, a joint's
state and the composite-rigid-body step, shared by the kernels), `kernels`
(Newton-Euler, composite rigid body per sample, Cholesky forward dynamics), `crba`
(the batched mass matrix, samples in SIMD lanes), `aba` (articulated-body forward
dynamics). ``docs/performance.md`` has the figures.
"""

from __future__ import annotations

import weakref
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ..checks import states
from ..loads import broadcast_states, fixed_base, prepare
from ..structure import Mode
from .aba import aba_kernel
from .common import sincos_into
from .crba import LANES_BELOW_DOF, crba_kernel
from .kernels import crba_serial_kernel, forward_kernel, rnea_kernel, rnea_loads_kernel
from .packing import BIAS, BLOCK, FULL, GRAVITY, packed

if TYPE_CHECKING:
    from ..loads import BaseMotion, Load
    from ..model import Chain

__all__ = [
    "ABA_FROM_DOF",
    "BIAS",
    "BLOCK",
    "FULL",
    "GRAVITY",
    "LANES_BELOW_DOF",
    "aba_kernel",
    "base_reaction",
    "crba_kernel",
    "crba_serial_kernel",
    "forward_dynamics",
    "forward_kernel",
    "inverse_dynamics",
    "mass_matrix",
    "packed",
    "rnea_kernel",
    "rnea_loads_kernel",
    "sincos_into",
]

#: From this many free coordinates on, forward dynamics uses the articulated-body
#: algorithm (O(n)) instead of the mass matrix and Cholesky (O(n^3), cheaper for short
#: chains): measured crossover at about 20-30 coordinates.
ABA_FROM_DOF = 24


# --- over a Chain: the free coordinates, checked -------------------------------------
#
# The kernels see flat 1-D arrays only (one compiled signature each). A call whose
# arrays are already float64, C-contiguous, of one shape (dof,) or (N, dof), goes
# straight to the kernel, which checks finiteness; anything else (lists, broadcasting,
# other dtypes or layouts, more leading axes) goes through `exolink.checks.states`.

_F64 = np.dtype(np.float64)
_ND = np.ndarray
_CHAINS: dict[int, tuple[np.ndarray, int, float]] = {}  # id(chain) -> (P, dof, g)
# `rnea_loads_kernel`'s "no loads", "no reaction" and fixed base. Its arrays are
# writeable but for the base's, which are read-only as the fields of a BaseMotion are:
# one compiled signature serves every call.
_NO_LOADS = np.zeros((0, 8), dtype=np.int64)
_NO_VALUES = np.zeros(0)
_FIXED_BASE = fixed_base()


def _args(chain: Chain) -> tuple[np.ndarray, int, float]:
    """The packed structure, the number of free coordinates and g, kept per chain."""
    key = id(chain)
    hit = _CHAINS.get(key)
    if hit is None:
        hit = _CHAINS[key] = (packed(chain.structure), chain.dof, float(chain.g))
        weakref.finalize(chain, _CHAINS.pop, key, None)  # before the id can be reused
    return hit


def _one_state(dof: int, q, qd, qdd) -> bool:
    """Whether ``q, qd, qdd`` are three float64 arrays of shape (dof,).

    Those go to the kernel as they are (a strided or read-only one gets a compiled
    signature of its own, on first use).
    """
    return (type(q) is _ND and type(qd) is _ND and type(qdd) is _ND and q.dtype is _F64
            and qd.dtype is _F64 and qdd.dtype is _F64 and q.shape == qd.shape == qdd.shape
            and q.shape == (dof,))


def _flat(chain: Chain, dof: int, named: dict) -> tuple[list[np.ndarray], tuple[int, ...]]:
    """The arrays as flat C-contiguous writeable float64 arrays, and their leading shape.

    Float64 arrays of one shape ``(..., dof)`` are copied only if they must be (the
    kernel checks finiteness); anything else goes through `exolink.checks.states`.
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


def _checked(chain: Chain, named: dict, kernel, *args):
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


def inverse_dynamics(chain: Chain, q: ArrayLike, qd: ArrayLike | None, qdd: ArrayLike | None,
                     mode: Mode = Mode.FULL, *, loads: Sequence[Load] | None = None,
                     base: BaseMotion | None = None) -> np.ndarray:
    """Inverse dynamics, bias or gravity forces, with external loads and a moving base.

    `exolink.inverse_dynamics` (``mode`` `FULL`), `exolink.bias_forces` (`BIAS`, ``qdd``
    ignored) or `exolink.gravity_forces` (`GRAVITY`, ``qd`` and ``qdd`` ignored), with
    external ``loads`` and a moving ``base`` (`exolink.loads`).

    Shapes and units as there: ``(..., dof)`` [rad, m, /s, /s^2] -> ``(..., dof)`` [N*m, N].
    """
    if loads or base is not None:
        return _with_loads(chain, q, qd, qdd, int(mode), loads, base, False)
    P, dof, g = _CHAINS.get(id(chain)) or _args(chain)
    code = int(mode)  # the kernel's one signature takes a plain int
    if code:
        qdd = q
        if code == GRAVITY:
            qd = q
    if _one_state(dof, q, qd, qdd):  # the short path of a controller's call
        out = np.empty(dof)
        try:
            rnea_kernel(P, q, qd, qdd, g, code, out)
        except ValueError:
            states(chain, **_named(code, q, qd, qdd))  # raises, naming the entry
            raise
        return out
    named = _named(code, q, qd, qdd)
    arrays, lead = _flat(chain, dof, named)
    q = arrays[0]
    qd = arrays[1] if code < GRAVITY else q
    qdd = arrays[2] if code == FULL else q
    out = np.empty(q.shape)
    _checked(chain, named, rnea_kernel, P, q, qd, qdd, g, code, out)
    return out.reshape(lead + (dof,))


def _with_loads(chain: Chain, q: ArrayLike, qd: ArrayLike | None, qdd: ArrayLike | None,
                mode: int, loads: Sequence[Load] | None, base: BaseMotion | None,
                reaction: bool) -> np.ndarray:
    """`inverse_dynamics` or `base_reaction` with loads and a base.

    The states and loads are checked, broadcast together, then go to `rnea_loads_kernel`.
    """
    P, dof, g = _CHAINS.get(id(chain)) or _args(chain)
    named = _named(mode, q, qd, qdd)
    arrays, lead = _flat(chain, dof, named)
    prep = prepare(chain, lead, loads, base)
    if prep.lead != lead:  # the loads or the base have more samples than the state
        arrays = [np.require(a, requirements=("C", "W"))
                  for a in broadcast_states([a.reshape(-1, dof) for a in arrays], lead,
                                            prep.lead)]
    q = arrays[0]
    qd = arrays[1] if mode < GRAVITY else q
    qdd = arrays[2] if mode == FULL else q
    out = np.empty(q.size)
    react = np.empty(q.size // dof * 6) if reaction else _NO_VALUES
    _checked(chain, named, rnea_loads_kernel, P, q.reshape(-1), qd.reshape(-1),
             qdd.reshape(-1), g, mode, _FIXED_BASE if prep.base is None else prep.base,
             prep.joints, prep.values, out, react)
    if reaction:
        return react.reshape(prep.lead + (6,))
    return out.reshape(prep.lead + (dof,))


def base_reaction(chain: Chain, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, *,
                  loads: Sequence[Load] | None = None,
                  base: BaseMotion | None = None) -> np.ndarray:
    """`exolink.base_reaction`: ``(..., dof)`` states -> ``(..., 6)``.

    The force [N] and the moment about ``A_0`` [N*m], world frame, that the base exerts
    on link 1.
    """
    return _with_loads(chain, q, qd, qdd, FULL, loads, base, True)


def mass_matrix(chain: Chain, q: ArrayLike) -> np.ndarray:
    """`exolink.mass_matrix`: ``(..., dof)`` [rad, m] -> ``(..., dof, dof)`` [kg*m^2, kg*m, kg].

    Samples in SIMD lanes (`crba_kernel`) below `LANES_BELOW_DOF` coordinates, one by one
    (`crba_serial_kernel`) from there on.
    """
    P, dof, _ = _CHAINS.get(id(chain)) or _args(chain)
    (flat,), lead = _flat(chain, dof, {"q": q})
    out = np.empty(flat.size * dof)
    kernel = crba_kernel if dof < LANES_BELOW_DOF else crba_serial_kernel
    _checked(chain, {"q": q}, kernel, P, flat, out)
    return out.reshape(lead + (dof, dof))


def forward_dynamics(chain: Chain, q: ArrayLike, qd: ArrayLike, Q: ArrayLike,
                     rtol: float, *, loads: Sequence[Load] | None = None,
                     base: BaseMotion | None = None) -> tuple[np.ndarray, int]:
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
    loads : sequence of Load, optional
    base : BaseMotion, optional
        External loads and a moving base (`exolink.loads`): ``h`` then comes from
        Newton-Euler with them, and the kernel solves ``M qdd = Q - h``.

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
    kernel = aba_kernel if dof >= ABA_FROM_DOF else forward_kernel
    if loads or base is not None:
        # qdd = M^-1 (Q - h) with h from Newton-Euler with the loads and the base; the
        # kernel then solves with qd = 0 and g = 0, where its own bias forces are 0.
        (q, Q), lead = states(chain, q=q, Q=Q)
        h = _with_loads(chain, q.reshape(lead + (dof,)), qd, None, BIAS, loads, base, False)
        q, Q = (np.ascontiguousarray(a).reshape(-1)
                for a in broadcast_states([q, Q], lead, h.shape[:-1]))
        rhs = Q - h.reshape(-1)
        out = np.empty(q.shape)
        first = kernel(P, q, np.zeros_like(q), rhs, 0.0, rtol, out)
        return out.reshape(h.shape), first
    named = {"q": q, "qd": qd, "Q": Q}
    if _one_state(dof, q, qd, Q):  # a simulation's step
        out = np.empty(dof)
        return out, _checked(chain, named, kernel, P, q, qd, Q, g, rtol, out)
    (q, qd, Q), lead = _flat(chain, dof, named)
    out = np.empty(q.shape)
    first = _checked(chain, named, kernel, P, q, qd, Q, g, rtol, out)
    return out.reshape(lead + (dof,)), first
