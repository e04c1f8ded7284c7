"""The trajectory interface every prescribed motion implements."""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np
from numpy.typing import ArrayLike

from ..errors import ArgumentError

__all__ = ["Trajectory"]


class Trajectory(ABC):
    """A prescribed motion of named coordinates.

    Attributes
    ----------
    coordinates : tuple of str
        The coordinates it prescribes, in the order of its arrays (``docs/conventions.md`` names).
    t_start, t_end : float
        The interval on which it is defined [s].
    """

    coordinates: tuple[str, ...]
    t_start: float
    t_end: float

    @abstractmethod
    def evaluate(self, t: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Coordinates, velocities and accelerations at times ``t``.

        Parameters
        ----------
        t : array_like, shape (...)
            Times [s].

        Returns
        -------
        q, qd, qdd : ndarray, each of shape (..., len(coordinates))
            [rad, m], [rad/s, m/s], [rad/s^2, m/s^2].
        """

    def times(self, samples: int) -> np.ndarray:
        """``samples`` equally spaced times on ``[t_start, t_end]``, both ends included [s].

        Parameters
        ----------
        samples : int
            How many times, a count (>= 2).

        Raises
        ------
        ArgumentError
            If ``samples < 2``.
        """
        if samples < 2:
            raise ArgumentError(f"samples = {samples!r} (must be >= 2)")
        return np.linspace(self.t_start, self.t_end, samples)
