"""Memory for results: a large result's array used again once its caller has let it go.

A batched call (`exolink.inverse_dynamics`, `exolink.mass_matrix`,
`exolink.forward_dynamics`... without ``out=``) returns a new float64 array. When it
is large, a new one costs page faults: glibc hands freed memory back to the system
(any block over its mmap threshold, 32 MB at most, is mapped afresh at every call, and
so is the top of a heap that another library's frees have trimmed), and the kernel
then zeroes each page on the first write, about 1 us a fault on this project's machine
(``docs/performance.md``, "Result memory used again"). `empty` replaces ``np.empty``
for those results of the compiled kernels (the numpy reference computes into arrays
of its own), and does what numpy itself does for temporaries of 256 kB or more (its
"temporary elision", which tests the reference count):

- A result of at least `SPARE_FROM_BYTES` (256 KiB) stays referenced by this module
  after the call returns, as a *spare* (a module-level list, the most recently used
  last). At most `MAX_SPARES` (4) spares are kept, holding at most `MAX_SPARE_BYTES`
  (256 MiB) in all; a new spare pushes out the oldest ones beyond these bounds, and a
  result larger than `MAX_SPARE_BYTES` is never kept. Smaller results are plain
  ``np.empty`` arrays.
- A new result of the same shape takes a spare that nothing but this module
  references: its caller has let it go, with every view, slice, memoryview or buffer
  of it (each holds a reference to the array). The spare is first taken out of the
  list (``list.pop``, atomic under the GIL, so two threads can never take the same
  one), then its reference count (`sys.getrefcount`) is compared with that of an
  array held by one local name alone (measured so at import, `_ALONE`); a spare still
  held goes back into the list untouched. Otherwise a new array is made, and kept as a
  spare.
- The array returned is the spare itself, as ``np.empty`` gives it: a plain owning
  C-contiguous float64 ndarray (``base`` None, ``OWNDATA``), never a view. Its
  entries are those of an earlier result until the kernel writes them (the kernels
  write every entry; like ``np.empty``'s, they are not zeroed).

A result its caller still holds is never written again. The visible effects: a result
that was dropped and a later result of the same shape may be the same object (the
same ``id``, the same data address); a dropped result's memory stays allocated, within
the bounds above, until `release` or a later result pushes it out; and while a result
is a spare its reference count is one more than the caller's, so its in-place
``ndarray.resize`` refuses (use ``numpy.resize``, or a copy).

When the reference count is reliable, and where it is not:

- CPython with the GIL (3.11, the project's Python): every holder of an array counts
  in its reference count, Python names, containers, views (through ``base``),
  memoryviews, buffers (``Py_buffer.obj``), ``ctypes`` pointers from ``data_as``,
  frames of a traceback, numba's unboxed arguments, for as long as they hold it.
  The count is read while the spare is out of the list, so nothing can take a new
  reference to it meanwhile except through the two holders that do not count below.
- *Weak references do not count.* A ``weakref.ref`` to a dropped result stays alive
  (this module holds the array) and, once a later result takes the spare, returns that
  later result. Likewise a bare data address (``ctypes.data``,
  ``__array_interface__``) kept past the array's life sees later results, where with
  ``np.empty`` it would point at freed memory.
- Free-threaded builds (3.13t: ``Py_GIL_DISABLED`` in ``sysconfig``, whether or not the
  GIL was turned back on): reference counts are split between threads and
  ``sys.getrefcount`` is not exact, so no spares are kept there: every result is a
  plain ``np.empty`` array.
- A spare keeps a reference, so numpy's own temporary elision no longer applies to a
  large result used in an expression at once (``exolink.mass_matrix(...) * 2.0``
  makes a new array for the product where numpy would have written it into the
  result's memory): name the result and compute in place (``M *= 2.0``) where that
  matters.
"""

from __future__ import annotations

import math
import sys
import sysconfig

import numpy as np

__all__ = ["MAX_SPARES", "MAX_SPARE_BYTES", "SPARE_FROM_BYTES", "empty", "release"]

#: The smallest result kept as a spare [bytes] (numpy's own bound for eliding temporaries).
SPARE_FROM_BYTES = 256 * 1024
#: The most spares kept at once (a count).
MAX_SPARES = 4
#: The most memory the spares hold in all [bytes].
MAX_SPARE_BYTES = 256 * 1024 * 1024

_F64 = np.dtype(np.float64)
#: The spares, the most recently used last.
_SPARES: list[np.ndarray] = []
#: Whether spares are kept: only in a build with the GIL, whose reference counts are exact.
_REUSE = not sysconfig.get_config_var("Py_GIL_DISABLED")


def _count() -> int:
    """The reference count of an array held by one local name alone, as `empty` reads it."""
    spare = np.empty(0)
    return sys.getrefcount(spare)


def _alone() -> int:
    """`_count` with no trace or profile function running.

    A tracer that reads a frame's ``f_locals`` (a debugger stopped in `_count`, a line
    tracer) adds a reference from that dictionary; measured so, the count of an array
    its caller still holds would pass for one let go.
    """
    trace, profile = sys.gettrace(), sys.getprofile()
    sys.settrace(None)
    sys.setprofile(None)
    try:
        return _count()
    finally:
        sys.settrace(trace)
        sys.setprofile(profile)


_ALONE = _alone()


def empty(shape: tuple[int, ...]) -> np.ndarray:
    """A result array of ``shape``, as ``np.empty(shape)``, a dropped one's memory if any.

    Parameters
    ----------
    shape : tuple of int
        The result's shape (counts).

    Returns
    -------
    ndarray, shape ``shape``, float64, C-contiguous, writeable, owning its data
        Uninitialized: a new array, or a spare of that shape that nothing else
        references any more (the module's docstring).
    """
    nbytes = 8 * math.prod(shape)
    if not _REUSE or nbytes < SPARE_FROM_BYTES or nbytes > MAX_SPARE_BYTES:
        return np.empty(shape)
    spares = _SPARES
    kept = len(spares)
    for i in range(kept - 1, -1, -1):
        try:
            if spares[i].shape != shape:
                continue
            spare = spares.pop(i)  # claimed: no other thread can take it now
        except IndexError:  # another thread has shortened the list meanwhile
            continue
        if (sys.getrefcount(spare) == _ALONE and spare.shape == shape and spare.dtype == _F64
                and spare.flags.c_contiguous and spare.flags.writeable):
            spares.append(spare)  # the most recently used
            if len(spares) > kept:  # another thread added one meanwhile
                _trim(spares)
            return spare
        spares.insert(i, spare)  # still held (or reshaped by its holder): left as it was
        _trim(spares)
    new = np.empty(shape)
    spares.append(new)
    _trim(spares)
    return new


def _trim(spares: list[np.ndarray]) -> None:
    """Drop the oldest spares while they are more than `MAX_SPARES` or `MAX_SPARE_BYTES`."""
    while len(spares) > MAX_SPARES or sum(a.nbytes for a in spares) > MAX_SPARE_BYTES:
        try:
            spares.pop(0)
        except IndexError:  # emptied by another thread
            return


def release() -> None:
    """Let go of every spare (their memory is freed unless a caller still holds them).

    For a program that needs the memory back at once, and for tests; later results
    keep spares again.
    """
    _SPARES.clear()
