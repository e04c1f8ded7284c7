"""numba's disk cache is dropped when any source of the compiled package changes."""

from __future__ import annotations

import pytest

pytest.importorskip("numba")

from exolink.compiled import cache_guard  # noqa: E402


def _touch(folder, *names):
    for name in names:
        (folder / name).write_bytes(b"cached")


def test_a_folder_without_the_digest_loses_exolinks_cache_files_only(tmp_path):
    _touch(tmp_path, "kernels.rnea_kernel-150.py311.nbi", "common.angles-20.py311.1.nbc",
           "othermodule.f-1.py311.nbi")
    assert cache_guard.check(tmp_path)
    left = sorted(p.name for p in tmp_path.iterdir())
    assert left == [cache_guard.STAMP, "othermodule.f-1.py311.nbi"]
    assert (tmp_path / cache_guard.STAMP).read_text() == cache_guard.sources_digest()


def test_a_current_digest_keeps_the_cache(tmp_path):
    cache_guard.check(tmp_path)
    _touch(tmp_path, "kernels.rnea_kernel-150.py311.nbi")
    assert not cache_guard.check(tmp_path)
    assert (tmp_path / "kernels.rnea_kernel-150.py311.nbi").exists()


def test_a_stale_digest_drops_the_cache(tmp_path):
    (tmp_path / cache_guard.STAMP).write_text("0" * 64)  # written by other sources
    _touch(tmp_path, "crba.crba_kernel-80.py311.nbi")
    assert cache_guard.check(tmp_path)
    assert not (tmp_path / "crba.crba_kernel-80.py311.nbi").exists()


def test_the_digest_covers_every_source_of_the_package_and_the_decorators():
    import hashlib

    names = sorted(p.name for p in cache_guard._PACKAGE.glob("*.py"))
    assert {"common.py", "packing.py", "kernels.py", "crba.py", "aba.py"} <= set(names)
    paths = [cache_guard._PACKAGE / name for name in names]
    paths.append(cache_guard._PACKAGE.parent / "jit.py")  # the kernels' decorators
    digest = hashlib.sha256()
    for path in paths:
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    assert cache_guard.sources_digest() == digest.hexdigest()


def test_importing_the_kernels_leaves_a_current_digest_in_numbas_folder():
    import exolink.compiled  # noqa: F401  (its import runs the check)

    folder = cache_guard.cache_dir()
    assert folder is not None
    assert (folder / cache_guard.STAMP).read_text() == cache_guard.sources_digest()
    assert not cache_guard.check(folder)  # current: nothing to drop
