"""Two-node thermal model of a motor: winding and housing, driven by the copper losses.

The datasheet model (maxon's, for one): the winding (temperature ``T_w``) is coupled to
the housing (``T_h``) through the thermal resistance ``R_wh`` [K/W], the housing to the
ambient (``T_a``) through ``R_ha`` [K/W]; the winding's time constant ``tau_w`` [s] and
the motor's ``tau_m`` [s] give the heat capacities ``C_w = tau_w / R_wh`` and
``C_h = tau_m / R_ha`` [J/K]. With the rises ``x = (T_w - T_a, T_h - T_a)`` and the
copper losses ``P = R i^2 = (R / k_t^2) tau^2`` [W]::

    C_w x_w' = P - (x_w - x_h) / R_wh
    C_h x_h' = (x_w - x_h) / R_wh - x_h / R_ha

i.e. ``x' = A x + b P``; in steady state ``x_w = (R_wh + R_ha) P``, ``x_h = R_ha P``. The
two eigenvalues of ``A`` are real and negative; in its modal coordinates the model is
two first-order lags, integrated exactly for losses held constant over each sample
interval (the mean of its two end samples). A walk repeats the duty cycle; the rise at
the start of the ``n``-th cycle is the geometric sum of the cycle's response, in closed
form. Iron and friction losses, and the rise of ``R`` with temperature, are neglected.
The recursion over the samples is compiled (numba,
`exolink.actuators.thermal_kernel`): a sweep runs it for every design, drive and motor.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..errors import ArgumentError
from .catalogue import Catalogue

__all__ = ["AMBIENT_C", "WALK_S", "ThermalModel", "Walk", "winding_rises"]

AMBIENT_C = 25.0
"""The default ambient temperature [degree Celsius] (maxon's datasheet condition)."""
WALK_S = 3600.0
"""The default duration of a walk [s]: one hour."""


@dataclass(frozen=True)
class Walk:
    """How long the duty cycle is repeated, and in what ambient.

    Parameters
    ----------
    duration : float
        The walk's duration [s], > 0: ``ceil(duration / period)`` cycles.
    ambient : float
        The ambient temperature [degree Celsius].
    """

    duration: float = WALK_S
    ambient: float = AMBIENT_C

    def __post_init__(self) -> None:
        if not (np.isfinite(self.duration) and self.duration > 0):
            raise ArgumentError(f"walk duration {self.duration!r} s must be a finite number > 0")
        if not np.isfinite(self.ambient):
            raise ArgumentError(f"ambient temperature {self.ambient!r} must be finite [°C]")

    def cycles(self, period: float) -> int:
        """The number of duty cycles in the walk (a count, at least 1).

        Parameters
        ----------
        period : float
            The duty cycle's period [s], > 0.
        """
        return max(1, int(np.ceil(self.duration / period - 1e-9)))


@dataclass(frozen=True, eq=False)
class ThermalModel:
    """The two-node thermal model of ``M`` motors; every array has shape (M,).

    Parameters
    ----------
    r_wh, r_ha : array_like
        Thermal resistances winding-housing and housing-ambient [K/W], > 0.
    tau_w, tau_m : array_like
        Thermal time constants of the winding and of the motor [s], > 0.
    """

    r_wh: np.ndarray
    r_ha: np.ndarray
    tau_w: np.ndarray
    tau_m: np.ndarray

    @classmethod
    def of(cls, catalogue: Catalogue) -> ThermalModel:
        """The models of a catalogue's motors (NaN rows for motors without thermal data)."""
        return cls(r_wh=catalogue.thermal_resistance_winding_housing,
                   r_ha=catalogue.thermal_resistance_housing_ambient,
                   tau_w=catalogue.thermal_time_constant_winding,
                   tau_m=catalogue.thermal_time_constant_motor)

    def _modes(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The modes: eigenvalues, winding row of the eigenvectors, modal inputs.

        ``lam`` (M, 2) [1/s], ``v`` (M, 2), ``beta`` (M, 2) [K/J], so that
        ``x_w = sum(v * z)`` with ``z' = lam z + beta P``.
        """
        r_wh, r_ha, tau_w, tau_m = (np.nan_to_num(np.asarray(x, float), nan=1.0)
                                    for x in (self.r_wh, self.r_ha, self.tau_w, self.tau_m))
        a21 = r_ha / (r_wh * tau_m)
        A = np.zeros(r_wh.shape + (2, 2))
        A[..., 0, 0], A[..., 0, 1] = -1 / tau_w, 1 / tau_w
        A[..., 1, 0], A[..., 1, 1] = a21, -a21 - 1 / tau_m
        lam, V = np.linalg.eig(A)
        lam, V = lam.real, V.real  # A is similar to a symmetric matrix: real eigenvalues
        b = np.stack([r_wh / tau_w, np.zeros_like(r_wh)], axis=-1)
        beta = np.linalg.solve(V, b[..., None])[..., 0]
        return lam, V[..., 0, :], beta

    def steady_rise(self, power: ArrayLike) -> np.ndarray:
        """``(R_wh + R_ha) P``: the winding's steady rise over ambient [K] at losses ``P`` [W]."""
        return (self.r_wh + self.r_ha) * np.asarray(power)

    def cycle_rise(self, t: ArrayLike, power: ArrayLike, period: float,
                   cycles: int) -> np.ndarray:
        """The winding's rise over ambient during the ``cycles``-th repetition of a cycle.

        Parameters
        ----------
        t : array_like, shape (S,)
            Sample times in the cycle [s], non-decreasing, from 0; the losses are zero
            from ``t[-1]`` to ``period`` (an idle rest).
        power : array_like, shape (..., S, M)
            Copper losses at the samples [W], per motor (broadcast); leading axes (e.g.
            designs, all on the same times) are carried through.
        period : float
            The cycle's period [s], >= ``t[-1]``.
        cycles : int
            Which repetition (1: the first, from ambient).

        Returns
        -------
        ndarray, shape (..., S, M)
            ``T_w - T_a`` at the samples of that repetition [K].
        """
        from .thermal_kernel import walk_rise_kernel

        t = np.asarray(t, float)
        m = np.broadcast_shapes(np.shape(self.r_wh))
        power = np.asarray(power, float)
        lead = power.shape[:-2] if power.ndim > 2 else ()
        P = np.ascontiguousarray(np.broadcast_to(power, lead + t.shape + m)
                                 ).reshape((-1,) + t.shape + m)          # (L, S, M)
        lam, v, beta = self._modes()                                    # (M, 2) each
        h = np.diff(t)[:, None, None]                                   # (S-1, 1, 1)
        decay = np.exp(lam[None] * h)                                   # (S-1, M, 2)
        gain = beta[None] * np.expm1(lam[None] * h) / lam[None]
        rest = np.exp(lam * (period - t[-1] + t[0]))                    # the idle rest
        ratio = np.exp(lam * period)                                    # < 1: a cycle
        free = np.exp(lam[None] * (t - t[0])[:, None, None])            # (S, M, 2)
        out = np.empty(P.shape)
        walk_rise_kernel(P, decay, gain, np.ascontiguousarray(v), rest,
                         1 - ratio ** (cycles - 1), 1 - ratio, free, out)
        return out.reshape(lead + t.shape + m)


def winding_rises(catalogue: Catalogue, a: ArrayLike, b: ArrayLike, t: ArrayLike,
                  period: float, walk: Walk) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The winding's rise over the walk's last cycle per part of the motor torque squared.

    The copper losses ``(R / k_t^2) tau^2`` with ``tau = a / N + b N`` are
    ``(R / k_t^2)(a^2 / N^2 + 2 a b + b^2 N^2)``; the rise is linear in the losses, so
    at every sample it is ``r_a / N^2 + 2 r_c + r_b N^2`` with the rises due to the
    three parts (`ThermalModel.cycle_rise` of ``a^2``, ``a b``, ``b^2`` times
    ``R / k_t^2``). Zero for motors without thermal data.

    Parameters
    ----------
    catalogue : Catalogue
        The M motors.
    a : array_like, shape (..., S, 1) or (..., S, M)
        The load torque at unit gear ratio [N*m].
    b : array_like, shape (..., S, M)
        The rotor (and transmission) torque per unit gear ratio [N*m].
    t : array_like, shape (S,)
        Sample times of the cycle [s], from 0.
    period : float
        The cycle's period [s].
    walk : Walk
        How many cycles are repeated (the last one's rise is returned).

    Returns
    -------
    r_a, r_c, r_b : ndarray, shape (..., S, M)
        The rises [K] at unit ``a^2 / N^2``, ``a b`` and ``b^2 N^2`` parts.
    """
    a, b = np.asarray(a, float), np.asarray(b, float)
    shape = np.broadcast_shapes(a.shape, b.shape)
    if not np.any(catalogue.thermal):
        zero = np.zeros(shape)
        return zero, zero, zero
    model, n = ThermalModel.of(catalogue), walk.cycles(period)
    loss = np.where(catalogue.thermal, catalogue.resistance / catalogue.torque_constant ** 2,
                    0.0)                                       # (M,) [W/(N*m)^2]
    r_a, r_c, r_b = (model.cycle_rise(t, loss * x, period, n)
                     for x in (np.broadcast_to(a * a, shape), a * b, b * b))
    return r_a, r_c, r_b
