"""numba's disk cache of exolink's kernels, checked against the package's own sources.

numba keys a cached kernel on the time stamp and size of the kernel's own file only, so
a change in a helper it calls or inlines from another file (``compiled/common.py``,
``actuators/ratio_limits.py``), or in a module whose constants it reads
(``compiled/packing.py``), would leave a stale kernel on disk that prints other numbers.
The guard therefore digests (`STAMP`, `sources_digest`) every *kernel module* (a module
that imports the decorators of `exolink.jit`, found by reading the package's sources:
`kernel_modules`), every module of the package that a kernel module imports and every
module that one imports (`sources`), and ``exolink/jit.py``; in each folder where numba
caches a kernel module's functions (`cache_dirs`), the kernel modules' cache files are
removed unless that folder holds the current digest. `exolink.jit` runs `check_all` on
its import, i.e. before any kernel module has defined (let alone loaded) a kernel; numba
then compiles and caches afresh.
"""

from __future__ import annotations

import hashlib
import os
import re
from pathlib import Path
from typing import cast

__all__ = ["STAMP", "cache_dirs", "check", "check_all", "kernel_modules", "sources",
           "sources_digest"]

_PACKAGE = Path(__file__).resolve().parent

#: The name of the digest file in a cache folder.
STAMP = "exolink-kernels.sha256"

_DECORATORS = "exolink.jit"
# ``from .x import a, b`` / ``from ..x import (a,\n b)`` / ``from exolink.x import a`` /
# ``import exolink.x``, at the start of a line (the package imports nothing otherwise)
_FROM = re.compile(r"^[ \t]*from[ \t]+(\.*)([\w.]*)[ \t]+import[ \t]+(\([^)]*\)|[^\n]*)",
                   re.MULTILINE)
_IMPORT = re.compile(r"^[ \t]*import[ \t]+([\w., \t]+)", re.MULTILINE)


def _module_name(path: Path) -> str:
    """``exolink.compiled.kernels`` for ``.../exolink/compiled/kernels.py``."""
    parts = path.relative_to(_PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _modules() -> dict[str, Path]:
    """Every module of the package by its dotted name."""
    return {_module_name(p): p for p in sorted(_PACKAGE.rglob("*.py"))}


def _imports(path: Path, modules: dict[str, Path]) -> set[str]:
    """The package's modules that the source of ``path`` imports (by dotted name)."""
    name = _module_name(path)
    here = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
    text = path.read_text(encoding="utf-8")
    found: set[str] = set()
    for dots, module, names in _FROM.findall(text):
        base = ".".join(here[:len(here) - len(dots) + 1] + ([module] if module else [])
                        ) if dots else module
        items = (item.strip().split(" ")[0]
                 for item in re.sub(r"#[^\n]*", "", names).strip("()").split(","))
        submodules = {f"{base}.{item}" for item in items if item} & modules.keys()
        found |= submodules or {base}  # ``from . import x``: x, not the package's init
    for group in _IMPORT.findall(text):
        found.update(item.strip().split(" ")[0] for item in group.split(","))
    return found & modules.keys()


def kernel_modules() -> list[Path]:
    """The package's modules that import `exolink.jit` (and so define compiled functions)."""
    modules = _modules()
    return [p for name, p in modules.items() if name != _DECORATORS
            and b"jit" in p.read_bytes() and _DECORATORS in _imports(p, modules)]


def sources(kernels: list[Path] | None = None) -> list[Path]:
    """The files digested: ``jit.py``, the kernel modules and two levels of their imports.

    What a kernel module imports, and what that imports (the values of the constants a
    kernel reads: ``compiled/packing.py``'s joint codes come from ``structure.py``).

    Parameters
    ----------
    kernels : list of Path, optional
        The kernel modules (default `kernel_modules`).
    """
    modules = _modules()
    kernels = kernel_modules() if kernels is None else kernels
    names = {_DECORATORS, *(_module_name(p) for p in kernels)}
    for path in kernels:
        names |= _imports(path, modules)
    for name in list(names):
        names |= _imports(modules[name], modules)
    return sorted((modules[n] for n in names), key=lambda p: p.relative_to(_PACKAGE).as_posix())


def sources_digest(paths: list[Path] | None = None) -> str:
    """The SHA-256 of the sources (default `sources`), their names relative to the package."""
    digest = hashlib.sha256()
    for path in sources() if paths is None else paths:
        digest.update(path.relative_to(_PACKAGE).as_posix().encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


def cache_dirs(kernels: list[Path] | None = None) -> dict[Path, set[str]]:
    """The folders where numba caches the kernel modules' functions.

    Parameters
    ----------
    kernels : list of Path, optional
        The kernel modules (default `kernel_modules`).

    Returns
    -------
    dict of Path to set of str
        Each folder and the file stems of the kernel modules cached there (numba names
        a cache file ``<stem>.<function>-<line>.<python>.nbi`` or ``.nbc``, in a folder
        chosen from the module's own folder); a folder for which numba caches nothing
        (none writable) is left out.
    """
    from numba.core.caching import CacheImpl, _CacheLocator  # numba's own choice of folder

    locators = cast("list[type[_CacheLocator]]", CacheImpl._locator_classes)
    by_folder: dict[Path, list[Path]] = {}
    for path in kernel_modules() if kernels is None else kernels:
        by_folder.setdefault(path.parent, []).append(path)
    out: dict[Path, set[str]] = {}
    for paths in by_folder.values():
        for locator in locators:
            found = locator.from_function(sources_digest, str(paths[0]))
            if found is not None:
                out.setdefault(Path(found.get_cache_path()), set()).update(
                    p.stem for p in paths)
                break
    return out


def check(directory: Path | None, stems: set[str], digest: str | None = None) -> bool:
    """Remove the cache files of modules ``stems`` from ``directory`` unless it is current.

    Parameters
    ----------
    directory : Path or None
        A numba cache folder (`cache_dirs`); None: nothing to do.
    stems : set of str
        The file stems of the kernel modules cached there.
    digest : str, optional
        The sources' digest (default `sources_digest`).

    Returns
    -------
    bool
        Whether stale files were removed (or the folder had no digest yet).
    """
    if directory is None:
        return False
    digest = sources_digest() if digest is None else digest
    stamp = directory / STAMP
    try:
        if stamp.read_text(encoding="ascii") == digest:
            return False
    except (OSError, UnicodeDecodeError):
        pass
    try:
        for path in directory.glob("*.nb[ic]"):
            if path.name.split(".", 1)[0] in stems:
                path.unlink(missing_ok=True)
        directory.mkdir(parents=True, exist_ok=True)
        partial = directory / f".{STAMP}.{os.getpid()}"
        partial.write_text(digest, encoding="ascii")
        partial.replace(stamp)
    except OSError:  # a read-only install: numba then caches elsewhere or not at all
        return False
    return True


def check_all() -> list[Path]:
    """`check` every cache folder of the kernel modules; the folders that were dropped."""
    kernels = kernel_modules()
    digest = sources_digest(sources(kernels))
    return [folder for folder, stems in cache_dirs(kernels).items()
            if check(folder, stems, digest)]
