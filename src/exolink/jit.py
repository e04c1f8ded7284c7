"""The numba decorators of every exolink kernel: disk cache, no GIL, numpy's errors.

Each states its fast-math flags (``tests/test_kernel_flags.py``): a compiled helper whose
``fastmath`` is left unset inherits the flags of the first kernel that compiles it in a
process (numba's flag inheritance), and that overload serves every later caller and goes
to the disk cache; after a fused-multiply-add kernel (`contract`) had compiled first, one
state's inverse dynamics differed from the batch's by an ulp.

Importing this module runs `exolink.cache_guard.check_all`: every kernel module imports
it before defining a kernel, so a disk cache left by other sources of the kernels (or of
what they call) is dropped before any kernel loads from it.
"""

from __future__ import annotations

import numba

from . import cache_guard

# numba checks only each kernel's own file against its cache: the guard checks them all
cache_guard.check_all()

__all__ = ["contract", "inline", "inline_contract", "jit"]

#: A kernel or a helper called by kernels.
jit = numba.njit(cache=True, error_model="numpy", nogil=True, fastmath=False)
#: A helper inlined into its callers: a call between compiled functions passes every
#: array as a struct and counts references on it, which costs as much as the arithmetic
#: of a short chain. (The articulated-body pass of `exolink.compiled.aba` is not inlined:
#: it serves long chains only, where a call costs little, and inlining it triples its
#: compile time.)
inline = numba.njit(cache=True, error_model="numpy", nogil=True, fastmath=False,
                    inline="always")
#: Fused multiply-adds allowed (no other fast-math: NaN and inf keep their meaning,
#: which the kernels' finiteness checks rely on).
contract = numba.njit(cache=True, error_model="numpy", nogil=True, fastmath={"contract"})
#: `inline` with fused multiply-adds.
inline_contract = numba.njit(cache=True, error_model="numpy", nogil=True,
                             fastmath={"contract"}, inline="always")
