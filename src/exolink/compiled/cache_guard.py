"""numba's disk cache of the kernels, checked against this package's own sources.

numba keys a cached kernel on the time stamp and size of the kernel's own file only, so
a change in a helper it inlines from another file of this package (``common.py``,
``packing.py``) would leave a stale kernel on disk that prints other numbers. The cache
folder therefore carries a digest of every source file of ``exolink.compiled`` and
of the decorators' module ``exolink/jit.py`` (`STAMP`); when the digest differs,
exolink's cache files there are removed before any kernel loads, and numba compiles and
caches them afresh.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path
from typing import cast

__all__ = ["STAMP", "cache_dir", "check", "sources_digest"]

_PACKAGE = Path(__file__).resolve().parent

#: The name of the digest file in the cache folder.
STAMP = "exolink-compiled.sha256"


def sources_digest() -> str:
    """The SHA-256 of ``exolink.compiled``'s source files and ``exolink/jit.py``."""
    digest = hashlib.sha256()
    for path in [*sorted(_PACKAGE.glob("*.py")), _PACKAGE.parent / "jit.py"]:
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


def cache_dir() -> Path | None:
    """The folder where numba caches this package's kernels, or None if it caches none."""
    from numba.core.caching import CacheImpl, _CacheLocator  # numba's own choice of folder

    locators = cast("list[type[_CacheLocator]]", CacheImpl._locator_classes)
    for locator in locators:
        found = locator.from_function(sources_digest, str(_PACKAGE / "kernels.py"))
        if found is not None:
            return Path(found.get_cache_path())
    return None


def check(directory: Path | None) -> bool:
    """Remove this package's cache files from ``directory`` unless its digest is current.

    Parameters
    ----------
    directory : Path or None
        numba's cache folder for this package (`cache_dir`); None: nothing to do.

    Returns
    -------
    bool
        Whether stale files were removed (or the folder had no digest yet).
    """
    if directory is None:
        return False
    digest = sources_digest()
    stamp = directory / STAMP
    try:
        if stamp.read_text(encoding="ascii") == digest:
            return False
    except (OSError, UnicodeDecodeError):
        pass
    modules = {path.stem for path in _PACKAGE.glob("*.py")}
    try:
        for path in directory.glob("*.nb[ic]"):
            if path.name.split(".", 1)[0] in modules:
                path.unlink(missing_ok=True)
        directory.mkdir(parents=True, exist_ok=True)
        partial = directory / f".{STAMP}.{os.getpid()}"
        partial.write_text(digest, encoding="ascii")
        partial.replace(stamp)
    except OSError:  # a read-only install: numba then caches elsewhere or not at all
        return False
    return True
