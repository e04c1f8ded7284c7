"""exolink's disk cache of kernels (`exolink.jit.KeyedCache`): locked, each entry keyed.

Real processes (``tests/cache_child.py``) compile a toy kernel for a C-contiguous and for
a strided array into one ``NUMBA_CACHE_DIR``; the kernel compiled for the contiguous
array, run on the strided one, sums the first half of the buffer (6) instead of every
other element (12).
"""

from __future__ import annotations

import errno
import fcntl
import json
import os
import pickle
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("numba")

import numba  # noqa: E402
from numba.core import caching, config  # noqa: E402

from exolink import jit as jit_module  # noqa: E402

CHILD = Path(__file__).with_name("cache_child.py")
SRC = str(Path(jit_module.__file__).resolve().parents[1])
RIGHT = {"strided": 12.0, "contiguous": 28.0}


def _env(folder: Path) -> dict[str, str]:
    return {**os.environ, "NUMBA_CACHE_DIR": str(folder / "cache"), "PYTHONPATH": SRC}


def _start(variant: str, role: str, folder: Path) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, str(CHILD), variant, role, str(folder)],
                            env=_env(folder), stdout=subprocess.PIPE, text=True)


def _run(variant: str, role: str, folder: Path) -> dict:
    child = _start(variant, role, folder)
    out, _ = child.communicate(timeout=300)
    assert child.returncode == 0, (role, out)
    return json.loads(out) if role == "load" else {}


def _race(variant: str, folder: Path) -> dict:
    """Two processes save the two signatures at once; then a third loads both."""
    racers = [_start(variant, role, folder) for role in ("race-C", "race-A")]
    for racer in racers:
        racer.communicate(timeout=300)
        assert racer.returncode == 0
    return _run(variant, "load", folder)


def _index(folder: Path) -> Path:
    (index,) = (folder / "cache").rglob("cache_child._sum-*.nbi")
    return index


def test_numbas_own_cache_serves_one_signature_the_others_kernel(tmp_path):
    """The reproduction reproduces: numba 0.68's unlocked save mixes the entries up."""
    found = _race("numba", tmp_path)
    if found["strided"] == RIGHT["strided"]:  # a numba whose save is safe: nothing to show
        pytest.skip(f"numba {numba.__version__}'s own cache no longer mixes up two signatures "
                    "saved at once")
    assert found["strided"] == 6.0, found


def test_two_processes_saving_at_once_leave_a_correct_cache(tmp_path):
    found = _race("exolink", tmp_path)
    assert {k: found[k] for k in RIGHT} == RIGHT
    assert (found["hits"], found["misses"]) == (2, 0)  # both were saved, both load
    assert len(list(_index(tmp_path).parent.glob("cache_child._sum-*.nbc"))) == 2


def test_an_index_naming_the_other_keys_data_is_a_miss_and_is_repaired(tmp_path):
    _run("exolink", "fill", tmp_path)
    index = _index(tmp_path)
    with index.open("rb") as f:  # numba's format: its version, then (stamp, {key: file})
        version = pickle.load(f)
        stamp, overloads = pickle.loads(f.read())
    assert len(overloads) == 2
    first, second = overloads
    overloads[first], overloads[second] = overloads[second], overloads[first]
    with index.open("wb") as f:
        pickle.dump(version, f, protocol=-1)
        f.write(pickle.dumps((stamp, overloads), protocol=-1))

    found = _run("exolink", "load", tmp_path)
    assert {k: found[k] for k in RIGHT} == RIGHT
    assert (found["hits"], found["misses"]) == (0, 2)  # both compiled again
    found = _run("exolink", "load", tmp_path)  # and their files overwritten
    assert {k: found[k] for k in RIGHT} == RIGHT
    assert (found["hits"], found["misses"]) == (2, 0)


def _try_lock(path: Path, how: int) -> bool:
    fd = os.open(path, os.O_RDONLY)
    try:
        fcntl.flock(fd, how | fcntl.LOCK_NB)
    except BlockingIOError:
        return False
    finally:
        os.close(fd)
    return True


def test_a_save_holds_the_lock_beside_the_index(tmp_path):
    child = _start("exolink", "hold", tmp_path)
    try:
        while not (tmp_path / "saving").exists():
            assert child.poll() is None, "the child ended before saving"
            time.sleep(0.01)
        (lock,) = (tmp_path / "cache").rglob("cache_child._sum-*.nbi" + jit_module.LOCK_SUFFIX)
        assert not _try_lock(lock, fcntl.LOCK_SH)  # a load would wait
        assert not _try_lock(lock, fcntl.LOCK_EX)  # so would another save
    finally:
        child.communicate(timeout=300)
    assert child.returncode == 0
    assert _try_lock(lock, fcntl.LOCK_EX)


def _sum(x):
    total = 0.0
    for i in range(x.shape[0]):
        total += x[i]
    return total


def _cached_sum(folder: Path, monkeypatch):
    monkeypatch.setattr(config, "CACHE_DIR", str(folder))  # read when a cache is made
    return jit_module.jit(_sum)


def test_no_lock_no_cache(tmp_path, monkeypatch):
    """A file system that refuses locks: the kernel compiles, nothing is cached."""
    def refuse(fd, how):
        raise OSError(errno.ENOLCK, "no locks")

    monkeypatch.setattr(jit_module, "_flock", refuse)
    kernel = _cached_sum(tmp_path, monkeypatch)
    assert kernel(np.arange(8.0)[::2]) == 12.0
    assert not list(tmp_path.rglob("*.nb[ic]"))
    again = _cached_sum(tmp_path, monkeypatch)
    assert again(np.arange(8.0)[::2]) == 12.0
    assert sum(again.stats.cache_misses.values()) == 1


def test_no_writable_cache_folder_is_no_cache(tmp_path, monkeypatch):
    """As on a read-only file system (as root, a folder's permissions do not stop it)."""
    (tmp_path / "file").write_text("")
    monkeypatch.setattr(caching.CacheImpl, "_locator_classes",
                        [caching.UserProvidedCacheLocator])  # not the tests' own folder
    kernel = _cached_sum(tmp_path / "file" / "cache", monkeypatch)
    assert kernel(np.arange(8.0)[::2]) == 12.0
    assert kernel.stats.cache_path is None
    assert sum(kernel.stats.cache_misses.values()) == 1


def test_without_fcntl_the_cache_works_unlocked(tmp_path, monkeypatch):
    """Windows: no lock file, the entries still carry and check their keys."""
    monkeypatch.setattr(jit_module, "_flock", None)
    assert _cached_sum(tmp_path, monkeypatch)(np.arange(8.0)) == 28.0
    assert not list(tmp_path.rglob("*" + jit_module.LOCK_SUFFIX))
    again = _cached_sum(tmp_path, monkeypatch)
    assert again(np.arange(8.0)) == 28.0
    assert sum(again.stats.cache_hits.values()) == 1


_THERMAL = """
import json, time, numpy as np
start = time.process_time()
from exolink.actuators.thermal_kernel import walk_rise_kernel as k
one = np.ones((3, 1, 2))
out = np.zeros((1, 3, 1))
k(np.ones((1, 3, 1)), 0.5 * one[:2], one[:2], one[0], one[0], one[0], 2.0 * one[0], one, out)
stats = k.stats
print(json.dumps({"hits": sum(stats.cache_hits.values()),
                  "misses": sum(stats.cache_misses.values()),
                  "out": out.ravel().tolist(), "cpu": time.process_time() - start}))
"""


def test_a_real_kernel_loads_from_the_cache_in_the_next_process(tmp_path):
    runs = [json.loads(subprocess.run([sys.executable, "-c", _THERMAL], env=_env(tmp_path),
                                      capture_output=True, text=True, check=True).stdout)
            for _ in range(2)]
    assert (runs[0]["hits"], runs[0]["misses"]) == (0, 1)
    assert (runs[1]["hits"], runs[1]["misses"]) == (1, 0)
    assert runs[1]["out"] == runs[0]["out"]
    print("CPU of the first and second process:", runs[0]["cpu"], runs[1]["cpu"])


def test_the_package_imports_without_fcntl(tmp_path):
    """Windows has no ``fcntl``: exolink's kernels still compile, cache and load."""
    code = ("import sys; sys.modules['fcntl'] = None\n"  # an import of it now fails
            "import numpy as np, exolink.jit as j\n"
            "from exolink.compiled.common import n_free\n"
            "assert j._flock is None\n"
            "n = n_free(np.zeros((3, 17)))\n"
            "print(n, sum(n_free.stats.cache_hits.values()))\n")
    runs = [subprocess.run([sys.executable, "-c", code], env=_env(tmp_path),
                           capture_output=True, text=True, check=True).stdout.split()
            for _ in range(2)]
    assert runs[0][1] == "0" and runs[1] == [runs[0][0], "1"]
    assert not list((tmp_path / "cache").rglob("*" + jit_module.LOCK_SUFFIX))
