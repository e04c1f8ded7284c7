"""Synthesis of controls: the drive torques and forces that a prescribed motion needs."""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from .checks import match_coordinates
from .dynamics import inverse_dynamics
from .errors import ArgumentError, MotionError
from .io.tables import Tabular, read_table
from .motion.base import Trajectory
from .names import is_length

__all__ = ["Controls", "synthesize"]


@dataclass(frozen=True, eq=False)
class Controls(Tabular):
    """Controls synthesized for a motion; time is the leading axis of every array.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Times [s].
    q, qd, qdd : ndarray, shape (N, dof)
        Coordinates [rad, m], velocities [rad/s, m/s], accelerations [rad/s^2, m/s^2].
    Q : ndarray, shape (N, dof)
        Generalized forces: hinge torques [N*m] and lengthwise forces [N].
    coordinates, forces : tuple of str
        Column names (``MODEL.md``).
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    Q: np.ndarray
    coordinates: tuple[str, ...]
    forces: tuple[str, ...]

    @property
    def columns(self) -> tuple[str, ...]:
        """The CSV header: ``t``, the coordinates, the forces."""
        return ("t", *self.coordinates, *self.forces)

    def table(self) -> np.ndarray:
        """``t``, ``q`` and ``Q`` side by side, shape (N, 1 + 2 dof)."""
        return np.column_stack([self.t, self.q, self.Q])


    def summary(self) -> dict[str, dict[str, float]]:
        """Per generalized force: peak ``|Q|``, the time of that peak, and the RMS.

        The RMS is the time average over ``[t_0, t_end]`` by the trapezoidal rule,
        ``sqrt(integral Q^2 dt / (t_end - t_0))``, in the force's unit (for a single
        sample, its ``|Q|``).
        """
        out = {}
        span = self.t[-1] - self.t[0]
        for k, name in enumerate(self.forces):
            col = self.Q[:, k]
            peak = int(np.argmax(np.abs(col)))
            rms = float(np.sqrt(np.trapezoid(col * col, self.t) / span) if span > 0
                        else abs(col[0]))
            out[name] = {"peak": float(abs(col[peak])), "t_peak": float(self.t[peak]), "rms": rms}
        return out

    @classmethod
    def read_csv(cls, path: str | os.PathLike) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """Read a controls table: its times [s] and its named columns.

        Only the table is stored (t, q, Q), so this returns raw columns rather than a
        `Controls`; the coordinates and forces are the columns after ``t``.
        """
        cols = read_table(path, required=("t",))
        return cols["t"], cols


def synthesize(chain, trajectory: Trajectory, t) -> Controls:
    """The generalized forces that make ``chain`` follow ``trajectory`` at times ``t``.

    Parameters
    ----------
    chain : Chain
    trajectory : Trajectory
        Must prescribe exactly ``chain.coordinates`` (any order).
    t : array_like, shape (N,)
        Times [s].

    Returns
    -------
    Controls
    """
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 1 or not np.all(np.isfinite(t)):
        raise ArgumentError(f"t must be a 1-D array of finite times, got shape {t.shape}")
    order = match_coordinates(chain.coordinates, trajectory.coordinates, what="trajectory")
    q, qd, qdd = (a[:, order] for a in trajectory.evaluate(t))
    for k, name in enumerate(chain.coordinates):
        if is_length(name) and np.any(q[:, k] < 0):
            first = int(np.argmax(q[:, k] < 0))
            value, when = float(q[first, k]), float(t[first])
            raise MotionError(f"{name} = {value!r} m at t = {when!r} s: a drive section cannot "
                             "be shorter than 0 (the rigid sections would overlap)")
    Q = inverse_dynamics(chain, q=q, qd=qd, qdd=qdd)
    return Controls(
        t=t, q=q, qd=qd, qdd=qdd, Q=Q, coordinates=chain.coordinates, forces=chain.forces
    )
