"""The trajectory interface every prescribed motion implements."""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ..errors import ArgumentError

if TYPE_CHECKING:
    from ..loads import BaseMotion

__all__ = ["Trajectory"]


class Trajectory(ABC):
    """A prescribed motion of named coordinates.

    Attributes
    ----------
    coordinates : tuple of str
        The coordinates it prescribes, in the order of its arrays (``docs/conventions.md`` names).
    t_start, t_end : float
        The interval on which it is defined [s].
    base_channels : tuple of str
        The base channels it prescribes beside the coordinates (``base_x_m``, ...,
        `exolink.names.BASE_CHANNELS`; ``docs/motion-files.md``); empty: none, `base`
        is None.
    """

    coordinates: tuple[str, ...]
    t_start: float
    t_end: float
    base_channels: tuple[str, ...] = ()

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

    def base_values(self, t: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The base channels and their first and second derivatives at times ``t``.

        Parameters
        ----------
        t : array_like, shape (...)
            Times [s].

        Returns
        -------
        x, xd, xdd : ndarray, each of shape (..., len(base_channels))
            [m, rad], [m/s, rad/s], [m/s^2, rad/s^2].
        """
        shape = np.shape(t) + (0,)
        return np.zeros(shape), np.zeros(shape), np.zeros(shape)

    def base(self, t: ArrayLike) -> BaseMotion | None:
        """The motion of frame 0 at times ``t``, or None if the motion prescribes none.

        Parameters
        ----------
        t : array_like, shape (...)
            Times [s].

        Returns
        -------
        BaseMotion or None
            Position, rotation (world <- base), velocity, angular velocity, acceleration
            and angular acceleration in the world frame, sample shape ``t.shape``: exact
            for analytic motions, the splines' derivatives for sampled ones (the angular
            rates through the orientation's Jacobian, `exolink.motion.pose`).
        """
        if not self.base_channels:
            return None
        from .pose import base_motion

        return base_motion(self.base_channels, self.base_values(t))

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
