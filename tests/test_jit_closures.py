"""exolink.jit: closures of one ``def`` keep their own machine code across processes; a numba
whose cache exolink does not know compiles without one.

numba names compiled code after the module, the qualified name and a count of the
compilations in the process. The lane blocks of inverse dynamics are two closures of one
``def`` (`exolink.compiled.rnea._lanes_blocks`, with and without a moving base): a
process that compiled the plain kernel first and then loaded the moving-base kernel from
the disk cache (saved by a process that had compiled it first) got one name for the two
codes, and ran the plain blocks for both: the hung leg's inverse dynamics without the
base's motion (peak 106.5 N*m where it is 325.3). `exolink.jit._own_name` names each
closure after its free variables.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("numba")

from exolink import jit as jit_module  # noqa: E402

CHILD = Path(__file__).with_name("closure_child.py")
SRC = str(Path(jit_module.__file__).resolve().parents[1])


@pytest.mark.slow
def test_a_kernel_loaded_from_the_cache_runs_its_own_closure(tmp_path):
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path), "PYTHONPATH": SRC}
    for role in ("moving", "both"):
        done = subprocess.run([sys.executable, str(CHILD), role], env=env,
                              capture_output=True, text=True, timeout=600)
        assert done.returncode == 0, done.stderr
    found = json.loads(done.stdout)
    assert np.allclose(found["compiled"], found["numpy"], rtol=1e-12, atol=0.0), found
    assert found["numpy"][2] == pytest.approx(325.346, abs=1e-3)  # the hung leg's peak


def test_a_closure_is_named_after_its_free_variables():
    def make(flag):
        def f(x):
            return x if flag else -x

        return f

    a, b, c = make(True), make(False), make(True)
    for f in (a, b, c):
        jit_module._own_name(f)
    assert a.__qualname__ == c.__qualname__ != b.__qualname__
    assert a.__qualname__.startswith(make(True).__qualname__ + "_")

    def plain(x):
        return x

    jit_module._own_name(plain)
    assert plain.__qualname__.endswith("<locals>.plain")

    def holding(obj):
        def g(x):
            return obj

        return g

    with pytest.raises(TypeError, match="may close over bool, int, float or str"):
        jit_module._own_name(holding(object()))


def test_the_kernels_closures_have_names_of_their_own():
    from exolink.compiled import rnea

    names = {rnea._plain_blocks.py_func.__qualname__, rnea._moving_blocks.py_func.__qualname__}
    assert len(names) == 2 and all("blocks_" in n for n in names)


def test_a_numba_whose_cache_differs_compiles_without_one(monkeypatch):
    """If numba's cache classes are not those `KeyedCache` builds on (a later numba), the
    kernels still compile and run, without a disk cache, after one warning."""
    def changed(self, py_func):
        raise AttributeError("'FunctionCache' object has no attribute '_impl'")

    monkeypatch.setattr(jit_module.KeyedCache, "__init__", changed)
    jit_module._no_disk_cache.cache_clear()

    def twice(x):
        return 2.0 * x

    with pytest.warns(RuntimeWarning, match=r"disk cache is not the one .* compiled in every "
                      r"process, not cached") as caught:
        kernel = jit_module.jit(twice)
        other = jit_module.jit(lambda x: x + 1.0)
    assert len(caught) == 1  # once
    assert kernel(3.0) == 6.0 and other(1.0) == 2.0
    assert not isinstance(kernel._cache, jit_module.KeyedCache)
    jit_module._no_disk_cache.cache_clear()
