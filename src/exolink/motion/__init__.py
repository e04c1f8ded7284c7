"""Prescribed motions: trajectories ``q(t)`` with exact ``q'(t)`` and ``q''(t)``."""

from .base import Trajectory

__all__ = ["Trajectory"]
