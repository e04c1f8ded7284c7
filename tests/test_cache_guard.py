"""numba's disk cache is dropped when any source of the kernels or of what they use changes."""

from __future__ import annotations

import ast
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("numba")

from exolink import cache_guard  # noqa: E402

KERNELS = {"kernels", "common"}


def _touch(folder, *names):
    for name in names:
        (folder / name).write_bytes(b"cached")


def test_a_folder_without_the_digest_loses_its_kernel_modules_cache_files_only(tmp_path):
    _touch(tmp_path, "kernels.rnea_kernel-150.py311.nbi", "common.angles-20.py311.1.nbc",
           "othermodule.f-1.py311.nbi")
    assert cache_guard.check(tmp_path, KERNELS)
    left = sorted(p.name for p in tmp_path.iterdir())
    assert left == [cache_guard.STAMP, "othermodule.f-1.py311.nbi"]
    assert (tmp_path / cache_guard.STAMP).read_text() == cache_guard.sources_digest()


def test_a_current_digest_keeps_the_cache(tmp_path):
    cache_guard.check(tmp_path, KERNELS)
    _touch(tmp_path, "kernels.rnea_kernel-150.py311.nbi")
    assert not cache_guard.check(tmp_path, KERNELS)
    assert (tmp_path / "kernels.rnea_kernel-150.py311.nbi").exists()


def test_a_stale_digest_drops_the_cache(tmp_path):
    (tmp_path / cache_guard.STAMP).write_text("0" * 64)  # written by other sources
    _touch(tmp_path, "batched._lightest-420.py311.nbi")
    assert cache_guard.check(tmp_path, {"batched"})
    assert not (tmp_path / "batched._lightest-420.py311.nbi").exists()


def _ast_imports(path: Path, package: Path, modules: set[str]) -> set[str]:
    """The dotted names a module's source imports, read with `ast` (the guard reads text)."""
    parts = path.relative_to(package.parent).with_suffix("").parts
    name = parts[:-1] if parts[-1] == "__init__" else parts
    here = list(name) if path.name == "__init__.py" else list(name[:-1])
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            base = (".".join(here[:len(here) - node.level + 1] + [node.module or ""]).rstrip(".")
                    if node.level else node.module or "")
            names = {f"{base}.{a.name}" for a in node.names}
            out |= names if names & modules else {base}
        elif isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
    return out


def test_the_digest_covers_every_kernel_module_and_what_it_imports():
    """Found independently (Python's own parser, every module of the package): the
    modules that import ``exolink.jit``, the package's modules they import, and what
    those import (``from . import x`` imports x)."""
    package = cache_guard._PACKAGE
    modules = {}
    for p in package.rglob("*.py"):
        parts = p.relative_to(package.parent).with_suffix("").parts
        modules[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = p
    imports = {n: _ast_imports(p, package, set(modules)) & modules.keys()
               for n, p in modules.items()}
    kernels = {n for n, found in imports.items() if "exolink.jit" in found}
    assert {"exolink.actuators.batched", "exolink.actuators.ratio_limits",
            "exolink.actuators.thermal_kernel", "exolink.compiled.kernels",
            "exolink.compiled.rnea"} <= kernels
    assert sorted(cache_guard.kernel_modules()) == sorted(modules[n] for n in kernels)
    direct = {"exolink.jit", *kernels}.union(*(imports[n] for n in kernels))
    digested = direct.union(*(imports[n] for n in direct))
    assert {"exolink.compiled.packing", "exolink.actuators.selection",
            "exolink.structure"} <= digested
    assert "exolink" not in digested  # the package's init: what everything imports
    assert set(cache_guard.sources()) == {modules[n] for n in digested}
    paths = sorted((modules[n] for n in digested), key=lambda p: p.relative_to(package).as_posix())
    import hashlib
    digest = hashlib.sha256()
    for path in paths:
        digest.update(path.relative_to(package).as_posix().encode())
        digest.update(path.read_bytes())
    assert cache_guard.sources_digest() == digest.hexdigest()


def test_importing_the_decorators_leaves_a_current_digest_in_every_cache_folder():
    import exolink.jit  # noqa: F401  (its import runs the check)

    folders = cache_guard.cache_dirs()
    stems = set().union(*folders.values())
    assert {"batched", "ratio_limits", "thermal_kernel", "kernels", "rnea"} <= stems
    for folder in folders:
        assert (folder / cache_guard.STAMP).read_text() == cache_guard.sources_digest()
    assert cache_guard.check_all() == []  # current: nothing to drop


_LIGHTEST = """
import numpy as np
from exolink.actuators.batched import _lightest
one = np.ones((1, 1))
lo, hi, motor = np.zeros((1, 1)), np.full((1, 1), np.inf), np.full(1, -1)
# |1 / N| <= 2 from N = 2 / (2 + 2) = 0.5 on (ratio_limits.cut_below, called from batched)
_lightest(one, 0 * one, 0 * one, one, np.full(1, 2.0), np.full(1, np.inf), np.zeros(1),
          np.zeros(1, dtype=np.int64), 1e-9, lo, hi, motor)
print(lo[0, 0], sum(_lightest.stats.cache_hits.values()))
"""


@pytest.mark.slow
def test_editing_a_helper_in_another_file_recompiles_the_kernel_calling_it(tmp_path):
    """numba itself would load ``batched._lightest`` from its cache after an edit of
    ``ratio_limits.cut_below`` (it checks batched.py only) and print the old number."""
    import exolink

    copy = tmp_path / "exolink"
    shutil.copytree(Path(exolink.__file__).parent, copy,
                    ignore=shutil.ignore_patterns("__pycache__"))
    env = {**os.environ, "PYTHONPATH": str(tmp_path), "NUMBA_CACHE_DIR": str(tmp_path / "nb")}

    def run() -> list[str]:
        done = subprocess.run([sys.executable, "-c", _LIGHTEST], env=env, cwd=tmp_path,
                              capture_output=True, text=True, check=True)
        return done.stdout.split()

    assert run()[0] == "0.5"
    assert run() == ["0.5", "1"]  # the second run loads the kernel from the cache
    helper = copy / "actuators" / "ratio_limits.py"
    text = helper.read_text()
    assert text.count("2.0 * a / (tau + root)") == 1
    helper.write_text(text.replace("2.0 * a / (tau + root)", "4.0 * a / (tau + root)"))
    assert run() == ["1.0", "0"]  # compiled afresh from the edited helper
