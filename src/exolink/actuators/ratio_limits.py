"""The gear ratios within one torque limit: ``a / N + b N <= tau``, one formula.

`cut_below` is the scalar form, compiled (numba), called by the compiled loops of
`exolink.actuators.batched` and, through `below`, by `exolink.actuators.selection`:
both choices of a motor use the same roots (``docs/sizing.md``).

For ``N > 0``, ``a / N + b N <= tau`` (``tau > 0``) holds on an interval: with
``a, b > 0`` between the roots of ``b N^2 - tau N + a`` (empty if they are complex),
with ``a > 0 >= b`` above the smaller root, with ``b > 0 >= a`` below the larger one,
and for every ``N`` when ``a, b <= 0``. The roots are written in the forms that do not
cancel: ``2 a / (tau + r)`` and ``(tau + r) / (2 b)``, ``r = sqrt(tau^2 - 4 a b)``.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from ..jit import jit as _jit

__all__ = ["below", "cut_below"]


@_jit
def cut_below(a: float, b: float, tau: float, lo: float, hi: float) -> tuple[float, float]:
    """``[lo, hi]`` cut to the ratios ``N > 0`` with ``a / N + b N <= tau``.

    Parameters
    ----------
    a : float
        Load torque at ``N = 1``, ``Q e / c`` [N*m].
    b : float
        Rotor torque per unit ratio, ``J_m c qdd`` (for the voltage limit plus
        ``(k_t^2 / R) c qd``) [N*m].
    tau : float
        The torque limit [N*m], > 0.
    lo, hi : float
        The interval of ratios to cut [-].

    Returns
    -------
    lo, hi : float
        The cut interval [-]; empty (``lo = inf``, ``hi = 0``) where no ratio satisfies
        the limit, or an argument is NaN.
    """
    disc = tau * tau - 4.0 * a * b
    if not (disc >= 0.0 or a <= 0.0 or b <= 0.0):  # complex roots with a, b > 0, or NaN
        return math.inf, 0.0
    root = math.sqrt(disc) if disc > 0.0 else 0.0
    if a > 0.0:
        lo = max(lo, 2.0 * a / (tau + root))
    if b > 0.0:
        hi = min(hi, (tau + root) / (2.0 * b))
    return lo, hi


@_jit
def _below_into(a, b, tau, lo, hi):
    for i in range(a.size):
        lo[i], hi[i] = cut_below(a[i], b[i], tau[i], 0.0, math.inf)


def below(a: ArrayLike, b: ArrayLike, tau: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """The ratios ``N > 0`` with ``a / N + b N <= tau``, elementwise (`cut_below`).

    Parameters
    ----------
    a : array_like
        Load torque at ``N = 1``, ``Q e / c`` [N*m].
    b : array_like
        Rotor torque per unit ratio, ``J_m c qdd`` (for the voltage limit plus
        ``(k_t^2 / R) c qd``) [N*m].
    tau : array_like
        The torque limit [N*m], > 0.

    Returns
    -------
    lo, hi : ndarray
        Gear ratios [-], in the broadcast shape of the arguments: the interval
        ``[lo, hi]`` (``hi`` may be inf); empty (``lo = inf``, ``hi = 0``) where no ratio
        satisfies the limit.
    """
    arrays = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (a, b, tau)))
    flat = [np.ascontiguousarray(x).reshape(-1) for x in arrays]
    lo, hi = np.empty(flat[0].size), np.empty(flat[0].size)
    _below_into(flat[0], flat[1], flat[2], lo, hi)
    return lo.reshape(arrays[0].shape), hi.reshape(arrays[0].shape)
