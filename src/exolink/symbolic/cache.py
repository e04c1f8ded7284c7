"""The disk cache of derived equations.

One JSON file per derivation in the user's cache directory (``$EXOLINK_CACHE_DIR``,
else ``$XDG_CACHE_HOME/exolink`` or ``~/.cache/exolink``; ``~/Library/Caches/exolink``
on macOS, ``%LOCALAPPDATA%\\exolink`` on Windows), keyed by the number of links or the
chain's numbers, the options and the exolink version. Files are written atomically and
read through `exolink.symbolic.serialize` (no ``eval``); a file that does not parse, or
whose key differs, is ignored and the equations are derived again.
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
from pathlib import Path

import sympy as sp

from .equations import Equations
from .serialize import Reader, Writer

__all__ = ["cache_dir", "key", "load", "store"]

FORMAT = 1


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


def key(source, *, simplify: bool) -> str:
    """The cache key text of a derivation: version, format, source and options."""
    from .. import __version__

    what = f"n={source}" if isinstance(source, int) else f"chain={source!r}"
    return json.dumps({"exolink": __version__, "format": FORMAT, "source": what,
                       "simplify": simplify}, sort_keys=True)


def _path(key_text: str) -> Path:
    digest = hashlib.sha256(key_text.encode()).hexdigest()[:32]
    return cache_dir() / f"equations-{digest}.json"


def _encode(eqs: Equations) -> dict:
    w = Writer()
    n = eqs.dof
    return {
        "n_links": eqs.n_links,
        "coordinates": list(eqs.coordinates),
        "symbols": {name: [w.add(s) for s in getattr(eqs, name)]
                    for name in ("q", "qd", "qdd", "Q", "parameters")},
        "g": w.add(eqs.g), "T": w.add(eqs.T), "Pi": w.add(eqs.Pi),
        "M": [w.add(eqs.M[a, c]) for a in range(n) for c in range(a, n)],
        "Gamma": [w.add(eqs.Gamma[k, i, j]) for k in range(n) for i in range(n)
                  for j in range(i, n)],
        "R": [w.add(r) for r in eqs.R],
        "simplified": eqs.simplified,
        "seconds": eqs.seconds,
        "nodes": w.nodes,
    }


def _decode(data: dict) -> Equations:
    r = Reader(data["nodes"])
    n = len(data["coordinates"])
    sym = {name: tuple(r[i] for i in data["symbols"][name])
           for name in ("q", "qd", "qdd", "Q", "parameters")}
    upper = iter(data["M"])
    M = [[None] * n for _ in range(n)]
    for a in range(n):
        for c in range(a, n):
            M[a][c] = M[c][a] = r[next(upper)]
    flat = iter(data["Gamma"])
    gamma = [[[None] * n for _ in range(n)] for _ in range(n)]
    for k in range(n):
        for i in range(n):
            for j in range(i, n):
                gamma[k][i][j] = gamma[k][j][i] = r[next(flat)]
    return Equations(
        n_links=int(data["n_links"]), coordinates=tuple(data["coordinates"]), **sym,
        g=r[data["g"]], T=r[data["T"]], Pi=r[data["Pi"]], M=sp.ImmutableMatrix(M),
        Gamma=sp.ImmutableDenseNDimArray(gamma), R=sp.ImmutableMatrix([r[i] for i in data["R"]]),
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
