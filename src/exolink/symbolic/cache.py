r"""The disk cache of derived equations.

One JSON file per derivation in the user's cache directory (``$EXOLINK_CACHE_DIR``,
else ``$XDG_CACHE_HOME/exolink`` or ``~/.cache/exolink``; ``~/Library/Caches/exolink``
on macOS, ``%LOCALAPPDATA%\exolink`` on Windows), keyed by the number of links or the
chain's numbers, the options and the exolink version. Files are written atomically and
read through `exolink.symbolic.serialize` (no ``eval``); a file that does not parse, or
whose key differs, is ignored and the equations are derived again.
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING, Any

import sympy as sp

from .. import _version
from .equations import Equations
from .serialize import Reader, Writer

if TYPE_CHECKING:
    from ..model import Chain

__all__ = ["CachedEquations", "cache_dir", "key", "load", "store"]

FORMAT = 2


def cache_dir() -> Path:
    """The folder of the cache files (not created here)."""
    if os.environ.get("EXOLINK_CACHE_DIR"):
        return Path(os.environ["EXOLINK_CACHE_DIR"])
    if sys.platform == "win32":
        base = Path(os.environ.get("LOCALAPPDATA", Path.home() / "AppData" / "Local"))
        return base / "exolink" / "symbolic"
    if sys.platform == "darwin":
        return Path.home() / "Library" / "Caches" / "exolink" / "symbolic"
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "exolink" / "symbolic"


def key(source: int | Chain, *, simplify: bool) -> str:
    """The cache key text of a derivation: version, format, source and options."""
    what = f"n={source}" if isinstance(source, int) else f"chain={source!r}"
    return json.dumps({"exolink": _version.__version__, "format": FORMAT, "source": what,
                       "simplify": simplify}, sort_keys=True)


def _path(key_text: str) -> Path:
    digest = hashlib.sha256(key_text.encode()).hexdigest()[:32]
    return cache_dir() / f"equations-{digest}.json"


def _encode(eqs: Equations) -> dict:
    w = Writer()
    n = eqs.dof
    data = {
        "n_links": eqs.n_links,
        "coordinates": list(eqs.coordinates),
        "symbols": {name: [w.add(s) for s in getattr(eqs, name)]
                    for name in ("q", "qd", "qdd", "Q", "parameters")},
        "g": w.add(eqs.g), "T": w.add(eqs.T), "Pi": w.add(eqs.Pi),
        "M": [w.add(eqs.M[a, c]) for a in range(n) for c in range(a, n)],
        "R": [w.add(r) for r in eqs.R],
        # Last, so that its nodes (most of the table) come after all the others'.
        "Gamma": [w.add(eqs.Gamma[k, i, j]) for k in range(n) for i in range(n)
                  for j in range(i, n)],
        "simplified": eqs.simplified,
        "seconds": eqs.seconds,
    }
    return data | {"nodes": w.table()}


def _indices(values, count: int, r: Reader, what: str) -> list[int]:
    """The node indices of a field, checked: ``count`` of them, each in the table."""
    if not isinstance(values, list) or len(values) != count:
        raise ValueError(f"cache file: {what} must be a list of {count} node indices")
    if not all(type(i) is int and 0 <= i < len(r) for i in values):
        raise ValueError(f"cache file: {what} holds an index outside the node table")
    return values


def _symmetric(n: int, upper: list[sp.Basic]) -> sp.ImmutableMatrix:
    """The symmetric n x n matrix of the upper triangle ``upper`` (row by row)."""
    entries = iter(upper)
    rows = [[None] * n for _ in range(n)]
    for a in range(n):
        for c in range(a, n):
            rows[a][c] = rows[c][a] = next(entries)
    return sp.ImmutableMatrix(n, n, [e for row in rows for e in row])


class _Christoffel:
    """Builds ``Gamma`` of a cache file from its (checked) node indices, when asked."""

    def __init__(self, r: Reader, n: int, upper: list[int]) -> None:
        self._reader, self._n, self._upper = r, n, upper

    def __call__(self) -> sp.ImmutableDenseNDimArray:
        r, n = self._reader, self._n
        r[max(self._upper, default=0)]  # build every node needed at once
        flat = iter(self._upper)
        gamma = [[[None] * n for _ in range(n)] for _ in range(n)]
        for k in range(n):
            for i in range(n):
                for j in range(i, n):
                    gamma[k][i][j] = gamma[k][j][i] = r[next(flat)]
        return sp.ImmutableDenseNDimArray(
            [e for plane in gamma for row in plane for e in row], (n, n, n))


class CachedEquations(Equations):
    """`Equations` read from the cache file.

    Complete from the caller's view, but ``Gamma`` (most of a file's nodes) is built on
    first access.
    """

    def __init__(self, *args: Any, christoffel: _Christoffel | None = None, **fields: Any) -> None:
        if christoffel is not None:
            fields["Gamma"] = None
        super().__init__(*args, **fields)
        if christoffel is not None:
            del self.__dict__["Gamma"]  # now the cached property below answers
            self.__dict__["_christoffel"] = christoffel

    @cached_property
    def Gamma(self) -> sp.ImmutableDenseNDimArray:  # noqa: N802 (the field's name)
        """Christoffel symbols ``Gamma[k, i, j]`` (see `Equations`)."""
        return self.__dict__.pop("_christoffel")()


def _decode(data: dict) -> Equations:
    r = Reader(data["nodes"])
    n = len(data["coordinates"])
    sym = {name: tuple(r[i] for i in data["symbols"][name])
           for name in ("q", "qd", "qdd", "Q", "parameters")}
    upper_m = _indices(data["M"], n * (n + 1) // 2, r, "M")
    upper_gamma = _indices(data["Gamma"], n * n * (n + 1) // 2, r, "Gamma")
    rows_r = _indices(data["R"], n, r, "R")
    r[max(upper_m + rows_r)]  # build all nodes but Gamma's at once (written in this order)
    return CachedEquations(
        n_links=int(data["n_links"]), coordinates=tuple(data["coordinates"]), **sym,
        g=r[data["g"]], T=r[data["T"]], Pi=r[data["Pi"]],
        M=_symmetric(n, [r[i] for i in upper_m]),
        R=sp.ImmutableMatrix(n, 1, [r[i] for i in rows_r]),
        christoffel=_Christoffel(r, n, upper_gamma),
        simplified=bool(data["simplified"]), seconds=float(data["seconds"]), from_cache=True,
    )


def load(key_text: str) -> Equations | None:
    """The cached equations of ``key_text``, or None (missing, unreadable or stale)."""
    try:
        data = json.loads(_path(key_text).read_text(encoding="utf-8"))
        if data.get("key") != key_text:
            return None
        return _decode(data["equations"])
    except (OSError, ValueError, KeyError, TypeError, IndexError, StopIteration):
        return None


def store(key_text: str, eqs: Equations) -> Path | None:
    """Write the equations to the cache; returns the file, or None if it cannot be written."""
    from ..io.atomic import atomic_write_text

    path = _path(key_text)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_text(path, json.dumps({"key": key_text, "equations": _encode(eqs)},
                                           separators=(",", ":")))
    except OSError:
        return None
    return path
