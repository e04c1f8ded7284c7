"""Resampling a motion to percentages of its gait cycle."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..errors import ArgumentError
from .base import Trajectory

__all__ = ["CycleSamples", "gait_cycle"]


@dataclass(frozen=True, eq=False)
class CycleSamples:
    """A motion sampled at percentages of its cycle.

    Parameters
    ----------
    percent : ndarray, shape (N,)
        Percent of the cycle [%], 0 at ``t_start``, 100 at ``t_end``.
    t : ndarray, shape (N,)
        The times [s].
    q, qd, qdd : ndarray, shape (N, len(coordinates))
        Coordinates [rad, m] and their derivatives *with respect to time*
        [rad/s, m/s; rad/s^2, m/s^2].
    coordinates : tuple of str
    """

    percent: np.ndarray
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    coordinates: tuple[str, ...]


def gait_cycle(trajectory: Trajectory, percent: int | ArrayLike = 101) -> CycleSamples:
    """Sample ``trajectory`` at percentages of its cycle ``[t_start, t_end]``.

    Parameters
    ----------
    trajectory : Trajectory
    percent : int or array_like of float, optional
        A count of equally spaced percentages from 0 to 100 (default 101: every 1 %),
        or the percentages themselves [%], each in [0, 100].

    Returns
    -------
    CycleSamples
    """
    if isinstance(percent, (int, np.integer)) and not isinstance(percent, bool):
        if percent < 2:
            raise ArgumentError(f"percent = {percent!r} (a count must be >= 2)")
        p = np.linspace(0.0, 100.0, int(percent))
    else:
        p = np.asarray(percent, dtype=float)
        if p.ndim != 1 or p.size == 0 or not np.all((p >= 0) & (p <= 100)):
            raise ArgumentError(f"percent = {percent!r} (must be percentages in [0, 100])")
    t = trajectory.t_start + p / 100.0 * (trajectory.t_end - trajectory.t_start)
    q, qd, qdd = trajectory.evaluate(t)
    return CycleSamples(percent=p, t=t, q=q, qd=qd, qdd=qdd,
                        coordinates=tuple(trajectory.coordinates))
