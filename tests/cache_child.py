"""A process of `test_jit_cache`: compiles or loads a toy kernel in ``NUMBA_CACHE_DIR``.

``python cache_child.py VARIANT ROLE FOLDER``: VARIANT ``exolink`` (`exolink.jit.jit`) or
``numba`` (numba's own ``cache=True``); ROLE one of

- ``race-C`` / ``race-A``: compile the kernel for a C-contiguous / a strided array, after
  both processes have compiled (a rendezvous through files in FOLDER), with delays in
  numba's index and data writes that make two unlocked saves end with the index of the
  strided signature and the data of the contiguous one;
- ``fill``: compile both signatures;
- ``hold``: compile the contiguous one, announcing the data write (file ``saving``) and
  taking 3 s over it;
- ``load``: call both and print the sums and the cache hits and misses as JSON.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numba
import numpy as np
from numba.core import caching

from exolink.jit import jit

RACERS = ("race-C", "race-A")
#: Seconds before each racer writes the index and the data: C index at 1 s, A index at
#: 2 s, A data at 2 s, C data at 4 s; unlocked, the index names A's key, the data is C's.
DELAYS = {"race-C": (1.0, 3.0), "race-A": (2.0, 0.0)}


def _sum(x):
    total = 0.0
    for i in range(x.shape[0]):
        total += x[i]
    return total


def _wrap(cls, name, before):
    original = getattr(cls, name)

    def wrapped(*args, **kwargs):
        before()
        return original(*args, **kwargs)

    setattr(cls, name, wrapped)


def _rendezvous(role, folder):
    (folder / f"arrived.{role}").touch()
    deadline = time.monotonic() + 120.0
    while not all((folder / f"arrived.{r}").exists() for r in RACERS):
        if time.monotonic() > deadline:
            sys.exit("the other racer never compiled")
        time.sleep(0.005)


def main(variant, role, folder):
    """Play ``role`` with the kernel of ``variant`` (see the module's docstring)."""
    kernel = (jit if variant == "exolink" else numba.njit(cache=True))(_sum)
    x = np.arange(8.0)
    if role in RACERS:
        index_delay, data_delay = DELAYS[role]
        # numba reduces a compile result just before it saves it
        _wrap(caching.CompileResultCacheImpl, "reduce", lambda: _rendezvous(role, folder))
        _wrap(caching.IndexDataCacheFile, "_save_index", lambda: time.sleep(index_delay))
        _wrap(caching.IndexDataCacheFile, "_save_data", lambda: time.sleep(data_delay))
        kernel(x if role == "race-C" else x[::2])
    elif role == "fill":
        kernel(x)
        kernel(x[::2])
    elif role == "hold":
        def _announce():
            (folder / "saving").touch()
            time.sleep(3.0)
        _wrap(caching.IndexDataCacheFile, "_save_data", _announce)
        kernel(x)
    elif role == "load":
        found = {"strided": kernel(x[::2]), "contiguous": kernel(x)}
        stats = kernel.stats
        found.update(hits=sum(stats.cache_hits.values()), misses=sum(stats.cache_misses.values()))
        print(json.dumps(found))
    else:
        sys.exit(f"unknown role {role!r}")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], Path(sys.argv[3]))
