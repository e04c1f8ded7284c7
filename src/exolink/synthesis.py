"""Synthesis of controls: the drive torques and forces that a prescribed motion needs."""

from __future__ import annotations

import os
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .checks import match_coordinates
from .dynamics import inverse_dynamics
from .errors import ArgumentError, MotionError, TableError
from .io.tables import Tabular, read_table
from .motion.base import Trajectory
from .names import acceleration_name, force_name, is_coordinate, is_length, velocity_name

if TYPE_CHECKING:
    from .model import Chain

__all__ = ["Controls", "ForceSummary", "synthesize"]


@dataclass(frozen=True)
class ForceSummary:
    """Peak and RMS of one generalized force over a run, in the force's unit.

    Attributes
    ----------
    peak : float
        The largest ``|Q|`` [N*m for a torque, N for a lengthwise force].
    t_peak : float
        The time of that peak [s] (the first, if it repeats).
    rms : float
        The time average ``sqrt(integral Q^2 dt / (t_end - t_0))`` by the trapezoidal
        rule [N*m or N]; for a single sample, its ``|Q|``.
    """

    peak: float
    t_peak: float
    rms: float

    def as_dict(self) -> dict[str, float]:
        """``{"peak": ..., "t_peak": ..., "rms": ...}``, as ``summary.json`` writes it."""
        return asdict(self)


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
        Column names (``docs/conventions.md``).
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


    def summary(self) -> dict[str, ForceSummary]:
        """Per generalized force (``forces`` order): its peak ``|Q|``, time and RMS.

        Returns
        -------
        dict of str to ForceSummary
            The RMS is the time average over ``[t_0, t_end]`` by the trapezoidal rule,
            in the force's unit [N*m, N] (for a single sample, its ``|Q|``).
        """
        out = {}
        span = self.t[-1] - self.t[0]
        for k, name in enumerate(self.forces):
            col = self.Q[:, k]
            peak = int(np.argmax(np.abs(col)))
            rms = float(np.sqrt(np.trapezoid(col * col, self.t) / span) if span > 0
                        else abs(col[0]))
            out[name] = ForceSummary(peak=float(abs(col[peak])), t_peak=float(self.t[peak]),
                                     rms=rms)
        return out

    @classmethod
    def read_csv(cls, path: str | os.PathLike) -> Controls:
        """Read a controls table (as `to_csv` writes it) back into a `Controls`.

        Parameters
        ----------
        path : path-like
            A CSV with a ``t`` column [s], the coordinate columns (``docs/conventions.md`` names,
            [rad, m]) and the force column of each ([N*m, N]); optional
            ``qd_<coordinate>`` [rad/s, m/s] and ``qdd_<coordinate>`` [rad/s^2, m/s^2]
            columns; other columns (e.g. ``T``, ``Pi``, ``E``, ``W``) are ignored.

        Returns
        -------
        Controls
            Coordinates in the file's column order; ``qd`` and ``qdd`` are NaN where
            the file has no such column (the table stores only ``t``, ``q``, ``Q``).

        Raises
        ------
        TableError
            Naming the file: unreadable, no coordinate column, or a missing force column.
        """
        cols = read_table(path, required=("t",))
        coordinates = tuple(c for c in cols if is_coordinate(c))
        if not coordinates:
            raise TableError(f"{path}: no coordinate column (alpha_i, beta_i, gamma_i, xi_i)")
        forces = tuple(force_name(c) for c in coordinates)
        missing = [f for f in forces if f not in cols]
        if missing:
            raise TableError(f"{path}: missing column(s) {', '.join(missing)}")
        t = cols["t"]

        def stack(names):
            return np.column_stack([cols.get(c, np.full(t.shape, np.nan)) for c in names])

        return cls(t=t, q=stack(coordinates), qd=stack(map(velocity_name, coordinates)),
                   qdd=stack(map(acceleration_name, coordinates)), Q=stack(forces),
                   coordinates=coordinates, forces=forces)


def synthesize(chain: Chain, trajectory: Trajectory, t: ArrayLike) -> Controls:
    """The generalized forces that make ``chain`` follow ``trajectory`` at times ``t``.

    Parameters
    ----------
    chain : Chain
        The model.
    trajectory : Trajectory
        Must prescribe exactly ``chain.coordinates`` (any order).
    t : array_like, shape (N,)
        Times [s].

    Returns
    -------
    Controls
        The motion and its generalized forces at ``t``.

    Raises
    ------
    ArgumentError
        If ``t`` is not a 1-D array of finite times.
    MotionError
        If the trajectory does not prescribe the chain's coordinates, or makes a drive
        section shorter than 0.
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
