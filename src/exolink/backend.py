"""The kernel contract: a `Backend` of batched dynamics, and the one place that picks it.

A back end computes inverse dynamics (in the modes of `Mode`), the mass matrix and
forward dynamics of a `Chain` over its free coordinates, ``(..., dof)``, checking the
state arguments and naming a bad entry. Two modules implement the contract:
`exolink.reference` (numpy, the reference) and `exolink.compiled` (numba, the
``fast`` extra); the tests hold them to the same numbers to rounding.

`backend` chooses: the compiled kernels when numba imports and the environment
variable ``EXOLINK_NO_JIT`` is unset or ``0`` (read on every call), the reference
otherwise; ``jit=True`` or ``jit=False`` decides for one call. When numba cannot be
imported, the first call that would have used it warns once (`NO_NUMBA`).
"""

from __future__ import annotations

import functools
import os
import warnings
from types import ModuleType
from typing import TYPE_CHECKING, Protocol

import numpy as np
from numpy.typing import ArrayLike

from . import reference
from .structure import Mode

if TYPE_CHECKING:
    from collections.abc import Callable, Sequence

    from .loads import BaseMotion, Load
    from .model import Chain

__all__ = ["NO_NUMBA", "Backend", "Mode", "backend"]

#: The warning when numba does not import (``{why}``: its error); the factor is measured
#: in ``docs/performance.md`` (article chain, batches).
NO_NUMBA = ("exolink: numba cannot be imported ({why}), so the numpy kernels run, about 20x "
            "slower on batches (pip install numba; EXOLINK_NO_JIT=1 chooses them silently)")

# ``os.environ.get`` encodes the key on every call (0.6 us, a third of a single state's
# inverse dynamics); the mapping behind it is read directly where it exists (CPython).
_DATA = getattr(os.environ, "_data", None)
#: The mapping that holds ``EXOLINK_NO_JIT`` and its key in it: ``ENVIRON.get(NO_JIT_KEY)
#: in NO_JIT_OFF`` is the test that the compiled kernels are the default, in ~40 ns
#: (`exolink.dynamics` makes it inline for one state).
ENVIRON, NO_JIT_KEY = ((os.environ, "EXOLINK_NO_JIT") if _DATA is None  # not CPython
                       else (_DATA, os.environ.encodekey("EXOLINK_NO_JIT")))
#: The values of ``EXOLINK_NO_JIT`` that leave the compiled kernels on (None: unset).
NO_JIT_OFF = frozenset({b"", b"0", "", "0", None})


class Backend(Protocol):
    """Batched dynamics of a chain over its free coordinates (a module implements it).

    Every method takes the state as array_like of shape ``(..., dof)`` in
    ``chain.coordinates`` order, checks it (``ValueError`` naming the argument and the
    index of a bad entry) and returns arrays with the same leading axes.
    """

    def inverse_dynamics(self, chain: Chain, q: ArrayLike, qd: ArrayLike | None,
                         qdd: ArrayLike | None, mode: Mode = Mode.FULL, *,
                         loads: Sequence[Load] | None = None,
                         base: BaseMotion | None = None, threads: int = 1,
                         out: np.ndarray | None = None) -> np.ndarray:
        """Generalized forces, shape (..., dof) [N*m, N].

        ``mode`` `Mode.FULL`: ``M(q) qdd + h(q, qd)`` from coordinates [rad, m],
        velocities [rad/s, m/s] and accelerations [rad/s^2, m/s^2]; `Mode.BIAS`:
        ``h(q, qd)`` (``qdd`` not read); `Mode.GRAVITY`: the gravity forces (``qd`` and
        ``qdd`` not read). ``loads`` and ``base`` (`exolink.loads`, checked) enter ``h``;
        without them the numbers are those of the plain chain, bit for bit. The leading
        shape is the state's broadcast with the loads' and the base's. ``threads``
        worker threads may share a batch (same numbers); a back end may run one.
        ``out``: an array checked by `exolink.checks.result_array` that receives the
        result and is returned (None: a new array).
        """
        ...

    def state_function(self, chain: Chain
                       ) -> Callable[[ArrayLike, ArrayLike, ArrayLike], np.ndarray]:
        """``inverse_dynamics(chain, q, qd, qdd)`` (`Mode.FULL`) as a function of the state.

        The chain's arguments are bound once, so that a caller of many single states
        (a controller) pays the least per call; it takes every shape that
        `inverse_dynamics` takes and returns a new array on each call.
        """
        ...

    def base_reaction(self, chain: Chain, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, *,
                      loads: Sequence[Load] | None = None, base: BaseMotion | None = None,
                      threads: int = 1, out: np.ndarray | None = None) -> np.ndarray:
        """The force and moment that the base exerts on link 1, shape (..., 6).

        The force [N] and the moment about ``A_0`` [N*m], in the world frame; ``threads``
        and ``out`` as in `inverse_dynamics`.
        """
        ...

    def mass_matrix(self, chain: Chain, q: ArrayLike, *, threads: int = 1,
                    out: np.ndarray | None = None) -> np.ndarray:
        """``M(q)`` from coordinates (..., dof) [rad, m], shape (..., dof, dof).

        Symmetric; its entries are in [kg*m^2, kg*m, kg]. ``threads`` and ``out`` as in
        `inverse_dynamics`.
        """
        ...

    def forward_dynamics(self, chain: Chain, q: ArrayLike, qd: ArrayLike, Q: ArrayLike,
                         rtol: float, *, loads: Sequence[Load] | None = None,
                         base: BaseMotion | None = None,
                         threads: int = 1, out: np.ndarray | None = None
                         ) -> tuple[np.ndarray, int]:
        """Accelerations ``M(q)^-1 (Q - h(q, qd))`` and the first singular sample.

        ``q, qd, Q`` (..., dof): coordinates [rad, m], velocities [rad/s, m/s],
        generalized forces [N*m, N]. A sample is singular when its mass matrix fails
        the test of relative tolerance ``rtol`` (dimensionless; its condition number
        then exceeds ``1 / rtol``). Returns ``qdd`` (..., dof) [rad/s^2, m/s^2], NaN in
        singular samples, and the flat index of the first singular sample (C order
        over the leading axes), or -1. ``loads``, ``base``, ``threads`` and ``out`` (for
        ``qdd``) as in `inverse_dynamics`.
        """
        ...


@functools.cache
def _compiled() -> ModuleType | ImportError:
    """`exolink.compiled`, or the ImportError of numba (asked once)."""
    try:
        from . import compiled
    except ImportError as exc:  # numba is not installed, or does not load here
        return exc
    return compiled


def _default() -> Backend:
    """The compiled kernels, or the reference with the `NO_NUMBA` warning (asked once)."""
    global _DEFAULT
    if _DEFAULT is None:
        compiled = _compiled()
        if isinstance(compiled, ImportError):
            why = str(compiled).splitlines()[0] if str(compiled) else type(compiled).__name__
            warnings.warn(NO_NUMBA.format(why=why), RuntimeWarning, stacklevel=4)
            _DEFAULT = reference
        else:
            _DEFAULT = compiled
    return _DEFAULT


_DEFAULT: Backend | None = None  # what `_default` found


def backend(jit: bool | None = None) -> Backend:
    """The kernels to run: `exolink.compiled` (numba) or `exolink.reference` (numpy).

    Parameters
    ----------
    jit : bool or None
        None: compiled if numba imports and ``EXOLINK_NO_JIT`` is unset (or ``0``),
        read on each call. True: compiled, or ImportError. False: the numpy reference.

    Raises
    ------
    ImportError
        ``jit=True`` without numba.
    """
    if jit is None:  # the environment read inline: a single state's call pays for it
        if ENVIRON.get(NO_JIT_KEY) in NO_JIT_OFF:
            return _DEFAULT or _default()
        return reference
    if not jit:
        return reference
    compiled = _compiled()
    if isinstance(compiled, ImportError):
        raise ImportError(f"jit=True needs numba, which does not import ({compiled})") \
            from compiled
    return compiled
