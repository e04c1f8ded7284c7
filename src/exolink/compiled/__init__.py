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
dynamics), `single` (one state per call), `threads` (worker threads sharing a batch).
``docs/performance.md`` has the figures.
"""

from __future__ import annotations

import contextlib
import gc
import math
import weakref
from collections.abc import Callable, Iterator, Sequence
from typing import TYPE_CHECKING

import numpy as np
from numba import types as nb_types
from numpy.typing import ArrayLike

from .. import lean, result_memory
from ..checks import finite_result, require_type, result_array, states, thread_count
from ..loads import broadcast_states, fixed_base, prepare
from ..model import Chain
from ..structure import Mode
from .aba import aba_kernel
from .aba_lanes import aba_lanes_kernel
from .common import sincos_into
from .crba import LANES_BELOW_DOF, crba_kernel
from .kernels import crba_serial_kernel, forward_kernel, rnea_kernel, rnea_loads_kernel
from .packing import BIAS, BLOCK, FULL, GRAVITY, NOT_FINITE, OK, packed
from .rnea import rnea_lanes_kernel, rnea_lanes_loads_kernel
from .single import rhs_kernel, rhs_scratch, rnea_state_kernel, state_scratch, with_gravity
from .threads import in_threads

if TYPE_CHECKING:
    from ..loads import BaseMotion, Load

__all__ = [
    "ABA_FROM_DOF",
    "BIAS",
    "BLOCK",
    "FULL",
    "GRAVITY",
    "LANES_BELOW_DOF",
    "OK",
    "aba_kernel",
    "aba_lanes_kernel",
    "base_reaction",
    "crba_kernel",
    "crba_serial_kernel",
    "forward_dynamics",
    "forward_kernel",
    "inverse_dynamics",
    "mass_matrix",
    "packed",
    "rnea_kernel",
    "rnea_lanes_kernel",
    "rnea_lanes_loads_kernel",
    "rnea_loads_kernel",
    "rnea_state_kernel",
    "simulation_rhs",
    "sincos_into",
    "state_function",
]

#: From this many free coordinates on, forward dynamics of a single state uses the
#: articulated-body algorithm (`aba_kernel`, O(n)) instead of the mass matrix and
#: Cholesky (`forward_kernel`, O(n^3), cheaper for short chains): measured crossover at
#: about 20-30 coordinates. Batches run `aba_lanes_kernel` at every size.
ABA_FROM_DOF = 24


def _forward_kernel(dof: int, samples: int):
    """The forward kernel for ``samples`` states of ``dof`` coordinates, pinned.

    A batch: samples in lanes; a single state: the per-sample kernels (the lane
    kernel's block scratch costs more than one state's arithmetic).
    """
    if samples > 1:
        return _pinned(aba_lanes_kernel)
    return _pinned(aba_kernel if dof >= ABA_FROM_DOF else forward_kernel)


# --- over a Chain: the free coordinates, checked -------------------------------------
#
# The kernels see flat 1-D arrays only, with one compiled signature each (`_pinned`:
# further compilation is disabled, so that an array of another type is refused by
# numba's dispatcher with a TypeError instead of compiling a variant). One state of
# inverse dynamics goes straight to the kernel, which checks the sizes and the
# finiteness itself (the lean path of a controller's call); anything else (lists,
# broadcasting, other dtypes or layouts, more leading axes) goes through
# `exolink.checks.states` and is flattened.

_F64 = np.dtype(np.float64)
_ND = np.ndarray
_FULL = Mode.FULL
_ONE = 1  # the default of ``threads``, tested by identity (``True == 1`` must be checked)
# id(chain) -> (chain.structure, (P, dof, g)): the structure it was packed from
_CHAINS: dict[int, tuple[object, tuple[np.ndarray, int, float]]] = {}
# The kernels' "no loads", "no reaction" and fixed base (`rnea_lanes_kernel`, and
# `rnea_loads_kernel` in a simulation's step). Its arrays are writeable but for the
# base's, which are read-only as the fields of a BaseMotion are: one compiled signature
# serves every call.
_NO_LOADS = np.zeros((0, 8), dtype=np.int64)
_NO_VALUES = np.zeros(0)
_FIXED_BASE = fixed_base()

_PACKED = nb_types.Array(nb_types.float64, 2, "C", readonly=True)
_FLAT = nb_types.Array(nb_types.float64, 1, "C")
_FIELD = nb_types.Array(nb_types.float64, 1, "C", readonly=True)  # of a BaseMotion
_LANES = (_PACKED, _FLAT, _FLAT, _FLAT, nb_types.float64, nb_types.int64,
          nb_types.UniTuple(_FIELD, 5), nb_types.Array(nb_types.int64, 2, "C"), _FLAT, _FLAT)
_SIGNATURES = {
    rnea_kernel: (_PACKED, _FLAT, _FLAT, _FLAT, nb_types.float64, nb_types.int64, _FLAT),
    rnea_lanes_kernel: _LANES,
    rnea_lanes_loads_kernel: _LANES,
    crba_kernel: (_PACKED, _FLAT, _FLAT),
    crba_serial_kernel: (_PACKED, _FLAT, _FLAT),
    forward_kernel: (_PACKED, _FLAT, _FLAT, _FLAT, nb_types.float64, nb_types.float64, _FLAT),
    aba_kernel: (_PACKED, _FLAT, _FLAT, _FLAT, nb_types.float64, nb_types.float64, _FLAT),
    rnea_state_kernel: (nb_types.Array(nb_types.float64, 2, "C"), _FLAT, _FLAT, _FLAT, _FLAT,
                        _FLAT),
    rhs_kernel: (_PACKED, _FLAT, _FLAT, nb_types.float64, _FLAT, _FLAT),
    aba_lanes_kernel: (_PACKED, _FLAT, _FLAT, _FLAT, nb_types.float64, nb_types.float64, _FLAT),
}


def _pinned(kernel):
    """``kernel`` with its one signature (`_SIGNATURES`) compiled and no other allowed.

    Compiled on first use only (loaded from numba's disk cache when it is there); later
    calls cost a set lookup.
    """
    if kernel not in _PINNED:
        signature = _SIGNATURES[kernel]
        if signature not in kernel.overloads:
            kernel.disable_compile(False)
            with _collector_paused():
                kernel.compile(signature)
        kernel.disable_compile()
        _PINNED.add(kernel)
    return kernel


_PINNED: set = set()  # the kernels `_pinned` has closed


@contextlib.contextmanager
def _collector_paused() -> Iterator[None]:
    """Pause Python's cyclic garbage collector for the block (if it is running).

    numba's compiler (and its loading of a cached kernel) makes a great many objects, so
    the collector runs hundreds of times, its full collections walking every object of
    the process (numba's and matplotlib's modules included): 0.55 s of the 6.5 s CPU
    of the first ``exolink paper``. Paused, the compile's garbage (about 16 MB) waits
    for the next collection after the block.
    """
    if not gc.isenabled():
        yield
        return
    gc.disable()
    try:
        yield
    finally:
        gc.enable()


def _not_compiled(*args):
    """Stands for a kernel on the lean path until its first call has compiled it."""
    raise TypeError("not compiled yet")


_rnea_one = _not_compiled  # `rnea_kernel` once pinned: the lean path of one state


def _args(chain: Chain) -> tuple[np.ndarray, int, float]:
    """The packed structure, the number of free coordinates and g, kept per chain.

    A kept entry is used only while the chain has the structure and g it was packed
    from (a chain changed behind its frozen dataclass is packed again).

    Raises
    ------
    ArgumentTypeError
        If ``chain`` is not a `Chain` (checked once per chain: a hit in the cache is
        a chain that is alive, since its entry goes when it does).
    """
    key = id(chain)
    hit = _CHAINS.get(key)
    if hit is not None and hit[0] is chain.structure and hit[1][2] == chain.g:
        return hit[1]
    require_type(chain, Chain, "chain", "an exolink Chain")
    if hit is None:
        weakref.finalize(chain, _CHAINS.pop, key, None)  # before the id can be reused
    args = (packed(chain.structure), chain.dof, float(chain.g))
    _CHAINS[key] = (chain.structure, args)
    return args


def _state_args(chain: Chain) -> lean.Entry:
    """The lean path's entry of ``chain`` (`exolink.lean`): `rnea_state_kernel`, pinned.

    Its arguments are the packed chain with gravity (`with_gravity`, writeable) and the
    kernel's scratch (`state_scratch`); made on the chain's first single state (the kernel's
    first call compiles it, or loads it from the disk cache), again if the chain changed.

    Raises
    ------
    ArgumentTypeError
        If ``chain`` is not a `Chain`.
    """
    entry = lean.STATES.get(id(chain))
    if lean.valid(entry, chain):
        return entry
    P, dof, g = _args(chain)
    Pg = with_gravity(P, g, writeable=True)
    return lean.register(chain, _pinned(rnea_state_kernel), Pg, state_scratch(Pg), dof)


def _one_state(q: object, qd: object, qdd: object) -> bool:
    """Whether ``q, qd, qdd`` are 1-D arrays, for a one-state kernel to try.

    A batch (or one state's ``q`` with a batch of ``qd``, broadcast by `_flat`) or a list
    is not tried: numba's dispatcher takes ~120 us to refuse it.
    """
    return (type(q) is _ND and type(qd) is _ND and type(qdd) is _ND  # no generator: a frame
            and q.ndim == 1 and qd.ndim == 1 and qdd.ndim == 1)


def _spread(a: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    """A new array of ``shape`` holding ``a`` broadcast (numpy's broadcast_to is slower)."""
    out = np.empty(shape)
    out[...] = a
    return out


def _flat(chain: Chain, dof: int, named: dict,
          threads: object = None) -> tuple[list[np.ndarray], tuple[int, ...]]:
    """The arrays as flat C-contiguous writeable float64 arrays, and their leading shape.

    Float64 arrays of one shape ``(..., dof)`` are copied only if they must be (the
    kernel checks finiteness); anything else goes through `exolink.checks.states`.
    A batch of more than one block whose arrays have one shape and a real dtype but
    need a copy is returned as ``(N, dof)`` views instead when ``threads`` (an int) is
    given, for `_in_threads`, which converts each chunk in its thread, a cast alone
    (through `states`, which checks finiteness and broadcasts into read-only views
    that must be copied again, a float32 ``q`` cost 1.7 times the kernel, serial in
    the calling thread).
    """
    arrays = list(named.values())
    shape: tuple[int, ...] = getattr(arrays[0], "shape", ())
    same = bool(shape) and shape[-1] == dof and all(
        type(a) is _ND and a.shape == shape for a in arrays)
    if (same and type(threads) is int and math.prod(shape) > BLOCK * dof
            and all(a.dtype.kind in "biuf" for a in arrays)
            and not all(a.dtype is _F64 and a.flags.carray and a.flags.writeable
                        for a in arrays)):
        return [a.reshape(-1, dof) for a in arrays], shape[:-1]  # converted in the threads
    if not (same and all(a.dtype is _F64 for a in arrays)):
        try:  # float64 arrays (..., dof) of other leading shapes: broadcast (copied)
            if not all(type(a) is _ND and a.dtype is _F64 and a.ndim and a.shape[-1] == dof
                       for a in arrays):
                raise ValueError
            shape = np.broadcast_shapes(*(a.shape for a in arrays))
            arrays = [a if a.shape == shape else _spread(a, shape) for a in arrays]
        except ValueError:  # anything else is checked, and named if bad
            arrays, lead = states(chain, **named)
            shape = lead + (dof,)
    flat = [a.reshape(-1) for a in arrays]
    return [a if a.flags.carray and a.flags.writeable
            else np.require(a, requirements=("C", "A", "W")) for a in flat], shape[:-1]


def _batch(chain: Chain, q: np.ndarray, qd: ArrayLike | None,
           qdd: ArrayLike | None) -> np.ndarray | None:
    """A batch's inverse dynamics in one call of the lane kernel, or None to check it.

    The batched path without its general steps (`_flat`, `_in_threads`, the statuses of
    chunks; ~4 us of Python, and up to ~60 us when a call of other code has left the
    caches cold, as `benchmarks/run.py`'s turns with Pinocchio do): for ``q, qd, qdd``
    float64 arrays of one shape ``(..., dof)``, C-contiguous and writeable (numpy's
    ``carray``), of more than one sample.
    Anything else, or a status other than `OK` (a bad entry, an overflow), returns
    None, and the general path computes again and names what is wrong.
    """
    P, dof, g = _args(chain)
    ready = _ready(q, qd, qdd, dof)
    if ready is None:
        return None
    q, qd, qdd = ready
    out = result_memory.empty(q.shape)
    if _pinned(rnea_lanes_kernel)(P, q.reshape(-1), qd.reshape(-1), qdd.reshape(-1), g, FULL,
                                  _FIXED_BASE, _NO_LOADS, out.reshape(-1), _NO_VALUES) == OK:
        return out
    return None


def _ready(q: np.ndarray, qd: ArrayLike | None, qdd: ArrayLike | None, dof: int
           ) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """``(q, qd, qdd)`` if a batch goes to a lane kernel as it is (without `_flat`), or None.

    ``q`` (an ndarray of at least one dimension), ``qd`` and ``qdd``: float64 arrays of
    one shape ``(..., dof)``, C-contiguous and writeable (numpy's ``carray``), of more
    than one sample.
    """
    shape = q.shape
    if (shape[-1] == dof and q.size > dof and type(qd) is _ND and type(qdd) is _ND
            and q.dtype is _F64 and qd.dtype is _F64 and qdd.dtype is _F64
            and qd.shape == shape and qdd.shape == shape
            and q.flags.carray and qd.flags.carray and qdd.flags.carray):
        return q, qd, qdd
    return None


def _report(chain: Chain, named: dict, status: int, out: np.ndarray,
            what: str = "forces") -> None:
    """Raise for a kernel's ``status`` other than `OK`, naming the entry.

    `NOT_FINITE`: `states` names the input. `OVERFLOW` (finite inputs, a result that is
    not): `exolink.checks.finite_result` names the sample and the entry of ``out``
    (shaped as returned).
    """
    if status == OK:
        return
    finite_result(chain, out, named, what)  # raises for a non-finite input or result
    raise AssertionError(f"kernel status {status} with checked arrays and results")  # a bug


def _named(mode: int, q, qd, qdd) -> dict:
    if mode == GRAVITY:
        return {"q": q}
    if mode == BIAS:
        return {"q": q, "qd": qd}
    return {"q": q, "qd": qd, "qdd": qdd}


def _in_threads(threads: int, kernel, P: np.ndarray, arrays: list[np.ndarray], out: np.ndarray,
                width: int, *scalars, tail: tuple = ()) -> list[tuple[int, int]]:
    """``kernel(P, *arrays, *scalars, out, *tail)`` on chunks of the samples, in threads.

    ``arrays`` hold ``dof`` entries per sample (``P``'s free joints): flat C-contiguous
    writeable float64 arrays, or ``(N, dof)`` arrays of a real dtype, which each chunk
    converts to those (numpy's copy releases the GIL); ``out`` holds ``width`` entries
    per sample; ``scalars`` and ``tail`` are the same for every chunk. The chunks are
    whole numbers of `BLOCK` samples (`exolink.compiled.threads`), so every sample is
    computed as in one call. Returns each chunk's first sample and the kernel's result
    on it.
    """
    if type(threads) is not int or threads != 1:
        threads = thread_count(threads)
    n = out.size // width
    dof = arrays[0].size // n if n else 0
    if threads == 1:
        return [(0, kernel(P, *(_rows(a, 0, n, dof) for a in arrays), *scalars, out, *tail))]

    def chunk(first: int, stop: int) -> int:
        return kernel(P, *(_rows(a, first, stop, dof) for a in arrays), *scalars,
                      out[first * width:stop * width], *tail)

    return in_threads(threads, chunk, n)


def _rows(a: np.ndarray, first: int, stop: int, dof: int) -> np.ndarray:
    """Samples ``first .. stop`` of ``a`` (`_in_threads`) as a flat writeable float64 array."""
    if a.ndim == 1:  # flat, already float64: a view
        return a[first * dof:stop * dof]
    return np.require(a[first:stop], _F64, ("C", "A", "W")).reshape(-1)


def _status(results: list[tuple[int, int]]) -> int:
    """The worst status of the chunks (`NOT_FINITE` before `OVERFLOW`)."""
    codes = {code for _, code in results}
    return NOT_FINITE if NOT_FINITE in codes else max(codes)


def _first(results: list[tuple[int, int]]) -> int:
    """A forward kernel's result over the chunks: ``-1 - status`` or the first singular."""
    worst = min(code for _, code in results)
    if worst < -1:
        return -1 - NOT_FINITE if -1 - NOT_FINITE in {c for _, c in results} else worst
    return min((b + code for b, code in results if code >= 0), default=-1)


def inverse_dynamics(chain: Chain, q: ArrayLike, qd: ArrayLike | None, qdd: ArrayLike | None,
                     mode: Mode = Mode.FULL, *, loads: Sequence[Load] | None = None,
                     base: BaseMotion | None = None, threads: int = 1,
                     out: np.ndarray | None = None) -> np.ndarray:
    """Inverse dynamics, bias or gravity forces, with external loads and a moving base.

    `exolink.inverse_dynamics` (``mode`` `FULL`), `exolink.bias_forces` (`BIAS`, ``qdd``
    ignored) or `exolink.gravity_forces` (`GRAVITY`, ``qd`` and ``qdd`` ignored), with
    external ``loads`` and a moving ``base`` (`exolink.loads`); ``threads`` worker
    threads share a batch (the same numbers as one); the result goes into ``out`` if
    given (`exolink.checks.result_array`), which is returned.

    Shapes and units as there: ``(..., dof)`` [rad, m, /s, /s^2] -> ``(..., dof)`` [N*m, N].
    """
    global _rnea_one
    if mode is _FULL and loads is None and base is None and out is None and type(q) is _ND:
        if q.ndim == 1 and _one_state(q, qd, qdd):
            _, _, kernel, Pg, S, dof = _state_args(chain)  # one state: the lean path's kernel
            one = np.empty(dof)
            try:  # the kernel checks the sizes; numba's dispatcher refuses other types
                if not kernel(Pg, S, q, qd, qdd, one):  # OK
                    return one
            except TypeError:
                pass
        elif threads is _ONE and q.ndim > 1:
            batch = _batch(chain, q, qd, qdd)
            if batch is not None:
                return batch
    if loads or base is not None:
        return _with_loads(chain, q, qd, qdd, int(mode), loads, base, False, out, threads)
    P, dof, g = _args(chain)
    code = int(mode)  # the kernel's one signature takes a plain int
    if code:
        qdd = q
        if code == GRAVITY:
            qd = q
    if code and out is None and _one_state(q, qd, qdd):  # one state: bias, gravity
        one = np.empty(dof)
        try:  # the kernel checks the sizes; numba's dispatcher refuses other types (slowly:
            if not _rnea_one(P, q, qd, qdd, g, code, one):  # ~120 us, hence the test above)
                return one
        except TypeError:
            pass
    named = _named(code, q, qd, qdd)
    arrays, lead = _flat(chain, dof, named, threads)
    q = arrays[0]
    qd = arrays[1] if code < GRAVITY else q
    qdd = arrays[2] if code == FULL else q
    out = result_array(out, lead + (dof,), named)
    if q.size == dof and code == FULL:  # one state (`exolink.dynamics` takes later ones)
        _, _, kernel, Pg, S, _ = _state_args(chain)
        status = [(0, kernel(Pg, S, q, qd, qdd, out.reshape(-1)))]
    elif q.size == dof:  # one state of the bias or gravity forces: the per-sample kernel
        _rnea_one = _pinned(rnea_kernel)
        status = [(0, rnea_kernel(P, q, qd, qdd, g, code, out.reshape(-1)))]
    else:
        status = _in_threads(threads, _pinned(rnea_lanes_kernel), P, [q, qd, qdd],
                             out.reshape(-1), dof, g, code, _FIXED_BASE, _NO_LOADS,
                             tail=(_NO_VALUES,))
    _report(chain, named, _status(status), out)
    return out


def state_function(chain: Chain) -> Callable[[ArrayLike, ArrayLike, ArrayLike], np.ndarray]:
    """``inverse_dynamics(chain, q, qd, qdd)`` as a function of the state alone.

    `exolink.inverse_dynamics_function` on the compiled kernels: one state of C-contiguous
    writeable float64 arrays (dof,) goes straight to `rnea_state_kernel`; anything else
    (other types, batches, a bad entry) to `inverse_dynamics`, which checks and names.
    Every call returns a new array.
    """
    _, _, kernel, Pg, S, dof = _state_args(chain)
    empty = np.empty

    def inverse_dynamics_of(q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> np.ndarray:
        out = empty(dof)
        try:  # a batch is not tried (numba's dispatcher takes ~120 us to refuse it)
            if q.ndim == 1 and not kernel(Pg, S, q, qd, qdd, out):  # type: ignore[union-attr]
                return out
        except (TypeError, AttributeError):  # refused by the dispatcher; a list
            pass
        return inverse_dynamics(chain, q, qd, qdd)

    return inverse_dynamics_of


def simulation_rhs(chain: Chain):
    """`rhs_kernel`, pinned, its packed chain with gravity and a new scratch array.

    A simulation's right-hand side without loads (`exolink.simulation`) calls it with
    its own buffers: ``kernel(Pg, y, Q, rtol, scratch, out)``.
    """
    P, _, g = _args(chain)
    Pg = with_gravity(P, g)
    return _pinned(rhs_kernel), Pg, rhs_scratch(Pg)


def _with_loads(chain: Chain, q: ArrayLike, qd: ArrayLike | None, qdd: ArrayLike | None,
                mode: int, loads: Sequence[Load] | None, base: BaseMotion | None,
                reaction: bool, out: np.ndarray | None = None, threads: int = 1) -> np.ndarray:
    """`inverse_dynamics` or `base_reaction` with loads and a base.

    The states and loads are checked, broadcast together, then go to
    `rnea_lanes_loads_kernel`; the forces (or the reaction) into ``out`` if given. A
    batch of ready arrays (`_ready`) on one thread without ``out`` whose loads and base
    have no more samples than it goes there at once (as `_batch`: up to ~60 us of
    Python less when other code has left the caches cold); a status other than `OK`
    takes the general path, which computes again and names what is wrong. There
    ``threads`` threads share the samples in chunks of whole blocks
    (`exolink.compiled.threads`), each chunk reading its own samples of the loads and
    the base (`exolink.loads.Prepared.chunk`): the numbers of one thread, bit for bit.
    """
    P, dof, g = _args(chain)
    ready = (_ready(q, qd, qdd, dof) if out is None and mode == FULL and threads is _ONE
             and type(q) is _ND and q.ndim > 1 else None)
    if ready is not None:
        lead = ready[0].shape[:-1]
        prep = prepare(chain, lead, loads, base)
        if prep.lead == lead:
            tau = result_memory.empty(ready[0].shape)
            wrench = result_memory.empty(lead + (6,)) if reaction else _NO_VALUES
            if _pinned(rnea_lanes_loads_kernel)(
                    P, ready[0].reshape(-1), ready[1].reshape(-1), ready[2].reshape(-1), g, FULL,
                    _FIXED_BASE if prep.base is None else prep.base, prep.addresses,
                    tau.reshape(-1), wrench.reshape(-1)) == OK:
                return wrench if reaction else tau
    named = _named(mode, q, qd, qdd)
    threads = threads if threads is _ONE else thread_count(threads)
    arrays, lead = _flat(chain, dof, named, None if threads == 1 else threads)
    prep = prepare(chain, lead, loads, base)
    if prep.lead != lead:  # the loads or the base have more samples than the state
        arrays = [np.require(a, requirements=("C", "W"))
                  for a in broadcast_states([a.reshape(-1, dof) for a in arrays], lead,
                                            prep.lead)]
    q = arrays[0]
    qd = arrays[1] if mode < GRAVITY else q
    qdd = arrays[2] if mode == FULL else q
    # (the loads' and the base's arrays are read-only copies: out cannot share them)
    result = result_array(out, prep.lead + ((6,) if reaction else (dof,)), named)
    forces = np.empty(q.size) if reaction else result.reshape(-1)
    react = result.reshape(-1) if reaction else _NO_VALUES
    kernel = _pinned(rnea_lanes_loads_kernel)
    if threads == 1:  # the whole batch in one call (~2 us less than a chunk's steps)
        status = kernel(P, q.reshape(-1), qd.reshape(-1), qdd.reshape(-1), g, mode,
                        _FIXED_BASE if prep.base is None else prep.base, prep.addresses,
                        forces, react)
    else:  # each chunk its samples of the states, the loads, the base and the results

        def chunk(first: int, stop: int) -> int:
            B, LJ = prep.chunk(first, stop)
            return kernel(P, _rows(q, first, stop, dof), _rows(qd, first, stop, dof),
                          _rows(qdd, first, stop, dof), g, mode,
                          _FIXED_BASE if B is None else B, LJ,
                          forces[first * dof:stop * dof], react[first * 6:stop * 6])

        status = _status(in_threads(threads, chunk, prep.n))
    _report(chain, named, status, result, "base reaction" if reaction else "forces")
    return result


def base_reaction(chain: Chain, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, *,
                  loads: Sequence[Load] | None = None, base: BaseMotion | None = None,
                  threads: int = 1, out: np.ndarray | None = None) -> np.ndarray:
    """`exolink.base_reaction`: ``(..., dof)`` states -> ``(..., 6)``, into ``out`` if given.

    The force [N] and the moment about ``A_0`` [N*m], world frame, that the base exerts
    on link 1; ``threads`` worker threads share a batch (the same numbers as one).
    """
    return _with_loads(chain, q, qd, qdd, FULL, loads, base, True, out, threads)


def mass_matrix(chain: Chain, q: ArrayLike, *, threads: int = 1,
                out: np.ndarray | None = None) -> np.ndarray:
    """`exolink.mass_matrix`: ``(..., dof)`` [rad, m] -> ``(..., dof, dof)`` [kg*m^2, kg*m, kg].

    Samples in SIMD lanes (`crba_kernel`) below `LANES_BELOW_DOF` coordinates, one by one
    (`crba_serial_kernel`) from there on; ``threads`` worker threads share a batch; the
    result goes into ``out`` if given.
    """
    P, dof, _ = _args(chain)
    kernel = _pinned(crba_kernel if dof < LANES_BELOW_DOF else crba_serial_kernel)
    if type(q) is _ND and q.ndim == 1 and q.size == dof and threads is _ONE and out is None:
        one = np.empty((dof, dof))
        try:  # the batch's kernel, straight (numba's dispatcher refuses other types)
            if not kernel(P, q, one.reshape(-1)):  # OK
                return one
        except TypeError:
            pass
    (flat,), lead = _flat(chain, dof, {"q": q}, threads)
    out = result_array(out, lead + (dof, dof), {"q": q})
    _report(chain, {"q": q}, _status(_in_threads(threads, kernel, P, [flat], out.reshape(-1),
                                                 dof * dof)), out, "M")
    return out


def forward_dynamics(chain: Chain, q: ArrayLike, qd: ArrayLike, Q: ArrayLike,
                     rtol: float, *, loads: Sequence[Load] | None = None,
                     base: BaseMotion | None = None, threads: int = 1,
                     out: np.ndarray | None = None) -> tuple[np.ndarray, int]:
    """Accelerations ``M(q)^-1 (Q - h(q, qd))`` and the first singular sample.

    A batch: the articulated-body algorithm with samples in SIMD lanes
    (`aba_lanes_kernel`, O(n)); a single state: mass matrix and Cholesky
    (`forward_kernel`) below `ABA_FROM_DOF` coordinates, the articulated-body algorithm
    (`aba_kernel`) from there on (the same numbers as a batch's to within the
    conditioning of ``M``).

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
    threads : int
        Worker threads that share a batch (the same numbers as one).
    out : ndarray or None
        Receives ``qdd`` if given (`exolink.checks.result_array`: the result's shape,
        float64, C-contiguous, writeable, sharing no memory with an input).

    Returns
    -------
    qdd : ndarray, shape (..., dof)
        Accelerations [rad/s^2, m/s^2]; NaN in singular samples; ``out`` if given.
    first_singular : int
        Flat index (over the leading axes, C order) of the first singular sample, or -1.

    Raises
    ------
    ArgumentError
        A state argument of the wrong shape or not finite, or accelerations that
        overflow (named).
    """
    P, dof, g = _args(chain)
    if (loads is None and base is None and threads is _ONE and out is None and type(q) is _ND
            and q.ndim == 1):
        one = np.empty(dof)  # one state: the per-sample kernel, which checks the sizes
        try:  # numba's dispatcher refuses other types
            first = _forward_kernel(dof, 1)(P, q, qd, Q, g, rtol, one)
            if first >= -1:  # solved, or singular (NaN)
                return one, first
        except TypeError:
            pass
    if loads or base is not None:
        # qdd = M^-1 (Q - h) with h from Newton-Euler with the loads and the base; the
        # kernel then solves with qd = 0 and g = 0, where its own bias forces are 0.
        q_in, Q_in = q, Q
        threads = threads if threads is _ONE else thread_count(threads)
        (q, Q), lead = states(chain, q=q, Q=Q)
        h = _with_loads(chain, q.reshape(lead + (dof,)), qd, None, BIAS, loads, base, False,
                        None, threads)
        q, Q = (np.require(a, requirements=("C", "W")).reshape(-1)
                for a in broadcast_states([q, Q], lead, h.shape[:-1]))
        rhs = Q - h.reshape(-1)
        qdd = result_array(out, h.shape, {"q": q_in, "qd": qd, "Q": Q_in})
        first = _first(_in_threads(threads, _forward_kernel(dof, q.size // dof), P,
                                   [q, np.zeros_like(q), rhs], qdd.reshape(-1), dof, 0.0, rtol))
        _report(chain, {"q": q.reshape(h.shape), "Q": Q.reshape(h.shape)},
                -1 - first if first < -1 else OK, qdd, "accelerations")
        return qdd, first
    named = {"q": q, "qd": qd, "Q": Q}
    arrays, lead = _flat(chain, dof, named, threads)
    shape = lead + (dof,)
    result = result_array(out, shape, named)
    first = _first(_in_threads(threads, _forward_kernel(dof, arrays[0].size // dof), P, arrays,
                               result.reshape(-1), dof, g, rtol))
    if first < -1:
        _report(chain, named, -1 - first, result, "accelerations")
    return result, first
