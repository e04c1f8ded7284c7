"""The numba decorators of every exolink kernel: disk cache, no GIL, numpy's errors.

Each states its fast-math flags (``tests/test_kernel_flags.py``): a compiled helper whose
``fastmath`` is left unset inherits the flags of the first kernel that compiles it in a
process (numba's flag inheritance), and that overload serves every later caller and goes
to the disk cache; after a fused-multiply-add kernel (`contract`) had compiled first, one
state's inverse dynamics differed from the batch's by an ulp.

Every kernel caches on disk through `KeyedCache`, not numba's own cache: numba saves a
new signature of a function by reading the index file, taking the first free data file
name, writing the index and then the data, with no lock, and loads whatever data file
the index names. Two processes compiling two signatures of one kernel at once (a sweep's
workers on their first task) both take ``<name>.1.nbc``, and the index can end up naming
one signature's machine code for the other: a later process then runs it on arrays it
was not compiled for (garbage numbers). `KeyedCache` reads and writes the index and the
data under an ``fcntl.flock`` of a lock file beside the index (exclusive to save, shared
to load), and stores each signature's key in its data file: data that does not carry the
key asked for is a cache miss (numba compiles and overwrites it), never another kernel.
Where no lock can be taken (a read-only or lock-less file system) nothing is cached;
where the platform has no ``fcntl`` (Windows) the files are used unlocked, the key check
still on. Where numba's cache classes are not those `KeyedCache` builds on (a later
numba that changed them), the kernels compile in every process without a disk cache,
after one warning (`NO_DISK_CACHE`), rather than fail to import.

A closure made by one function for several values of its free variables (the lane
blocks of inverse dynamics with and without a moving base, `exolink.compiled.rnea`)
gets a qualified name of its own, tagged with those values (`_own_name`), before numba
sees it. numba names a compiled function's machine code after its module, its
qualified name and a counter of the compilations in that process: two closures of one
``def``, compiled in two processes in another order, gave the same name to different
code, and a process that loaded one kernel from the disk cache (linked to one closure)
and compiled the other (linked to the other) ran one closure's code for both: the
moving-base inverse dynamics came out without the base's motion, silently (peak torque
106.5 N*m instead of 325.3 for the hung leg).

Importing this module runs `exolink.cache_guard.check_all`: every kernel module imports
it before defining a kernel, so a disk cache left by other sources of the kernels (or of
what they call) is dropped before any kernel loads from it.
"""

from __future__ import annotations

import functools
import hashlib
import os
import warnings
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

import numba
from numba.core.caching import FunctionCache, IndexDataCacheFile
from numba.core.dispatcher import Dispatcher

from . import cache_guard

try:
    import fcntl
except ImportError:  # Windows: no locks, the key check only
    _flock: Callable[[int, int], None] | None = None
else:
    _flock = fcntl.flock

# numba checks only each kernel's own file against its cache: the guard checks them all
cache_guard.check_all()

__all__ = ["LOCK_SUFFIX", "NO_DISK_CACHE", "KeyedCache", "contract", "inline", "inline_contract",
           "jit", "unmanaged"]

#: The lock file of a function's cache is its index file's name with this suffix (not a
#: ``.nbi`` or ``.nbc`` name: `exolink.cache_guard` never removes a lock in use).
LOCK_SUFFIX = ".lock"


@contextmanager
def _locked(path: str, exclusive: bool) -> Iterator[bool]:
    """Hold an exclusive or shared ``flock`` of the file ``path`` (created if missing).

    Yields whether the cache may be used: False when the lock file cannot be opened
    (a read-only folder, or none yet) or the file system refuses locks; True unlocked
    where there is no ``fcntl``.
    """
    if _flock is None:
        yield True
        return
    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
    except OSError:
        fd = -1
    if fd < 0:
        yield False
        return
    try:
        try:
            _flock(fd, fcntl.LOCK_EX if exclusive else fcntl.LOCK_SH)
            usable = True
        except OSError:  # e.g. ENOLCK on a network file system
            usable = False
        yield usable
    finally:
        os.close(fd)  # releases the lock


class _KeyedIndexDataFile(IndexDataCacheFile):
    """numba's index and data files of one function, locked, each data file with its key."""

    def __init__(self, cache_path: str, filename_base: str, source_stamp: Any) -> None:
        super().__init__(cache_path, filename_base, source_stamp)
        self.lock_path = self._index_path + LOCK_SUFFIX

    def save(self, key: Any, data: Any) -> None:
        """Save ``data`` and the index entry of ``key`` under an exclusive lock."""
        with _locked(self.lock_path, exclusive=True) as usable:
            if usable:
                super().save(key, (key, data))

    def load(self, key: Any) -> Any:
        """The data saved for ``key``; None if there is none or it carries another key."""
        with _locked(self.lock_path, exclusive=False) as usable:
            found = super().load(key) if usable else None
        if isinstance(found, tuple) and len(found) == 2 and found[0] == key:
            return found[1]
        return None  # missing, numba's own format, or another signature's data

    def flush(self) -> None:
        """Empty the index under an exclusive lock."""
        with _locked(self.lock_path, exclusive=True) as usable:
            if usable:
                super().flush()


class KeyedCache(FunctionCache):
    """numba's disk cache of one function, locked and checked against each entry's key.

    Parameters
    ----------
    py_func : function
        The Python function that numba compiles.
    """

    def __init__(self, py_func: Callable[..., Any]) -> None:
        super().__init__(py_func)
        self._cache_file = _KeyedIndexDataFile(
            self._cache_path, self._impl.filename_base, self._impl.locator.get_source_stamp())


#: The warning when numba's cache classes are not those `KeyedCache` builds on.
NO_DISK_CACHE = ("numba {version}'s disk cache is not the one exolink's kernels were written "
                 "for ({why}): the kernels are compiled in every process, not cached (the "
                 "first call of each takes seconds)")


@functools.cache
def _no_disk_cache(why: str) -> None:
    """Warn, once for each ``why``, that kernels compile without a disk cache.

    A numba this module does not know: `KeyedCache` builds on numba's ``FunctionCache``
    and ``IndexDataCacheFile``.
    """
    warnings.warn(NO_DISK_CACHE.format(version=numba.__version__, why=why), RuntimeWarning,
                  stacklevel=4)


_TAGGED = (bool, int, float, str)  # the free variables a closure's tag can name


def _own_name(func: Callable[..., Any]) -> None:
    """Tag a closure's ``__qualname__`` with its free variables' values (the docstring).

    ``f.<locals>.g`` closing over ``moving = True`` becomes ``f.<locals>.g_<digest>``, the
    digest of the values' ``repr`` (the same in every process); a function that is not a
    closure is left alone.

    Raises
    ------
    TypeError
        A free variable that is not a bool, int, float or str (whose ``repr`` could
        differ between processes or hold a memory address).
    """
    if not func.__closure__:
        return
    values = tuple(cell.cell_contents for cell in func.__closure__)
    if not all(type(v) in _TAGGED for v in values):
        raise TypeError(f"{func.__qualname__}: a compiled closure may close over bool, int, "
                        f"float or str values only, not {[type(v).__name__ for v in values]}")
    digest = hashlib.sha256(repr((func.__code__.co_freevars, values)).encode()).hexdigest()
    func.__qualname__ = f"{func.__qualname__}_{digest[:16]}"


def _decorator(**options: Any) -> Callable[[Callable[..., Any]], Any]:
    """A decorator: numba's ``njit`` with ``options``, numpy's errors, `KeyedCache` on disk.

    A closure is named after its free variables first (`_own_name`).
    """
    compile_ = numba.njit(cache=False, error_model="numpy", **options)

    def decorate(func: Callable[..., Any]) -> Any:
        _own_name(func)
        dispatcher = compile_(func)
        if isinstance(dispatcher, Dispatcher):  # not the plain function of NUMBA_DISABLE_JIT
            try:
                dispatcher._cache = KeyedCache(func)  # type: ignore[attr-defined]
            except RuntimeError:  # no writable folder (numba's locators test that): no cache
                pass
            except (AttributeError, TypeError) as error:  # a numba whose cache differs
                _no_disk_cache(f"{type(error).__name__}: {error}")
        return dispatcher

    return decorate


#: A kernel or a helper called by kernels.
jit = _decorator(nogil=True, fastmath=False)
#: A helper inlined into its callers: a call between compiled functions passes every
#: array as a struct and counts references on it, which costs as much as the arithmetic
#: of a short chain. (The articulated-body pass of `exolink.compiled.aba` is not inlined:
#: it serves long chains only, where a call costs little, and inlining it triples its
#: compile time.)
inline = _decorator(nogil=True, fastmath=False, inline="always")
#: Fused multiply-adds allowed (no other fast-math: NaN and inf keep their meaning,
#: which the kernels' finiteness checks rely on).
contract = _decorator(nogil=True, fastmath={"contract"})
#: `inline` with fused multiply-adds.
inline_contract = _decorator(nogil=True, fastmath={"contract"}, inline="always")
#: A kernel that keeps the GIL and runs without numba's reference counting (``_nrt``, a
#: flag numba's own tests use): it allocates nothing (`exolink.compiled.single`).
unmanaged = _decorator(nogil=False, fastmath=False, _nrt=False)
