"""The lean path of one state: a registry of prepared inverse-dynamics kernels per chain.

A call of `exolink.inverse_dynamics` with one state is priced by what surrounds the
arithmetic (a Python frame, keyword arguments, a lookup: each some tens of
nanoseconds, where the kernel's arithmetic is about 0.3 us). A back end with a kernel
for one state registers it here for a chain (`register`, on the chain's first single
state), and the public function looks the chain up and calls the kernel itself,
without another Python frame (`exolink.dynamics.inverse_dynamics`).

An entry of `STATES`, keyed by ``id(chain)``, is the tuple
``(structure, g, kernel, data, scratch, dof)``:

- ``structure`` and ``g``: what the entry was made from, ``chain.structure`` (the
  object) and ``chain.g`` [m/s^2]. The entry is used only while the chain still has
  both (``entry[0] is chain.structure and entry[1] == chain.g``): a chain changed
  behind its frozen dataclass does not get a stale kernel;
- ``kernel(data, scratch, q, qd, qdd, out) -> int``: writes ``M(q) qdd + h(q, qd)``
  [N*m, N] of one state, coordinates [rad, m], velocities [rad/s, m/s] and
  accelerations [rad/s^2, m/s^2], each of shape ``(dof,)``, into the new array ``out``
  (dof,) and returns 0; any other result, or a TypeError for arguments it does not
  take, sends the call to the back end's checked path, which names the bad argument.
  ``data`` is the chain prepared for it, ``scratch`` an array it overwrites: the kernel
  holds the GIL, so the calls of one entry run one at a time;
- ``dof``: the number of free coordinates.

The entry goes when the chain does (`weakref.finalize`, before its ``id`` can be
reused). Nothing here imports numba: the registry is filled by `exolink.compiled`.
"""

from __future__ import annotations

import weakref
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, TypeGuard

if TYPE_CHECKING:
    from .model import Chain
    from .structure import Structure

__all__ = ["STATES", "Entry", "register", "valid"]

#: ``(structure, g [m/s^2], kernel, data, scratch, dof)``, as the module docstring says.
Entry = tuple["Structure", float, Callable[..., int], Any, Any, int]

#: id(chain) -> its `Entry`, for chains alive.
STATES: dict[int, Entry] = {}


def register(chain: Chain, kernel: Callable[..., int], data: Any, scratch: Any,
             dof: int) -> Entry:
    """Make and keep the entry of ``chain``: ``kernel(data, scratch, q, qd, qdd, out)``.

    Parameters
    ----------
    chain : Chain
        The chain, alive (its entry goes with it).
    kernel : callable
        ``kernel(data, scratch, q, qd, qdd, out) -> int``, 0 when it wrote the forces
        into ``out``; it holds the GIL.
    data : object
        The kernel's first argument: the chain's data, prepared.
    scratch : object
        Its second: an array it overwrites.
    dof : int
        The chain's number of free coordinates, the size of ``out``.

    Returns
    -------
    tuple
        The entry, ``(chain.structure, chain.g, kernel, data, scratch, dof)``.
    """
    key = id(chain)
    entry: Entry = (chain.structure, chain.g, kernel, data, scratch, dof)
    if key not in STATES:
        weakref.finalize(chain, STATES.pop, key, None)
    STATES[key] = entry
    return entry


def valid(entry: Entry | None, chain: Chain) -> TypeGuard[Entry]:
    """Whether ``entry`` exists and was made from ``chain``'s structure and gravity."""
    return entry is not None and entry[0] is chain.structure and entry[1] == chain.g

