"""Atomic output: write to a temporary file beside the target, then rename.

A reader never sees a half-written file, and a failure leaves no partial output.
"""

from __future__ import annotations

import contextlib
import os
import secrets
from collections.abc import Iterator
from pathlib import Path

from ..errors import FileWriteError

__all__ = ["atomic_path", "atomic_write_text"]


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path in the target's folder; rename it to ``path`` on success.

    The temporary file keeps the target's suffix, so that writers which infer the
    format from it (e.g. Matplotlib's ``savefig``) work unchanged; it is created with
    the usual mode (``0o666`` less the umask). On any failure it is removed and the
    target is left as it was.

    Parameters
    ----------
    path : str or path-like
        The file to write; its folder must exist.

    Raises
    ------
    FileWriteError
        When the file cannot be written (a folder in the way, no permission, a full
        disk): one line naming the target and the reason. It is an ``OSError`` and an
        `ExolinkError`.
    """
    target = Path(path)
    try:
        tmp_path = _new_temporary(target)
    except OSError as exc:
        raise FileWriteError(f"{target}: cannot write ({exc.strerror or exc})") from None
    try:
        yield tmp_path
        os.replace(tmp_path, target)
    except BaseException as exc:
        tmp_path.unlink(missing_ok=True)
        if isinstance(exc, OSError):
            raise FileWriteError(f"{target}: cannot write ({exc.strerror or exc})") from None
        raise


def _new_temporary(target: Path) -> Path:
    """Create an empty, uniquely named file beside ``target`` (mode 0o666 less umask)."""
    folder = target.parent
    while True:
        candidate = folder / f".{target.name}.{secrets.token_hex(6)}{target.suffix}"
        try:
            os.close(os.open(candidate, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o666))
        except FileExistsError:  # pragma: no cover - 48 random bits
            continue
        return candidate


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically.

    Parameters
    ----------
    path : str or path-like
        The file to write; its folder must exist.
    text : str
        The whole content of the file.

    Raises
    ------
    FileWriteError
        As `atomic_path`.
    """
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
