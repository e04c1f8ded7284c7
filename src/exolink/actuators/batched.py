"""The lightest feasible motor of one drive for many designs at once (design sweeps).

`select` ranks every motor of a catalogue for one drive and explains the infeasible
ones; a sweep needs only the winner, for thousands of designs. `lightest_motors` takes
the drive's force over the samples of every design, ``Q`` of shape (D, S), and finds for
each design the feasible motor of least mass, its gear ratio and its motor-side RMS and
peak torque, with the same closed-form limits as `select` (`abs_below`, `rms_interval`;
``docs/sizing.md``; the one formula of `exolink.actuators.ratio_limits`): the RMS, speed
and allowed-ratio intervals as (D, M) arrays, then a compiled loop over designs, motors
lightest first (stopping at the first feasible one) and samples (stopping as soon as
the peak-torque or voltage interval is empty). No per-design Python, no (D, S, M)
temporaries, no bisection (the margin of `select` is not computed). Among motors of
equal mass the first in the catalogue wins (`select` breaks that tie by margin).

A hold drive (``hold = true``) is sized as `select_all` sizes it
(`lightest_holding_motors`): for its adjustment, holding the gait's largest load. A
brake holds it from a least ratio on, a bound of its rows' intervals (the chosen ratio
of an adjustment is the largest feasible one, so the bound decides as `select`'s check
at the chosen ratio does); the load also counts in a screw's buckling check.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike

from ..errors import ArgumentError
from ..jit import jit as _jit
from .catalogue import Catalogue
from .holding import adjustments, holding_reserve, min_holding_ratio
from .ratio_limits import cut_below
from .requirements import trapezoid_weights
from .selection import _RTOL, RESERVE, peak_rise, rms_interval, thermal_interval
from .thermal import Walk, winding_rises
from .totals import electrical_power
from .transmissions import Transmission

__all__ = ["HeldMotors", "LightestMotors", "lightest_holding_motors", "lightest_motors"]


@dataclass(frozen=True, eq=False)
class LightestMotors:
    """The lightest feasible motor of one drive per design; every array has shape (D,).

    Parameters
    ----------
    motor : ndarray of int
        Index into the catalogue; -1 where no motor is feasible.
    ratio : ndarray
        The chosen gear ratio [-] (the feasible ratio of least RMS motor torque); NaN
        where none is feasible.
    mass : ndarray
        The motor's mass [kg]; NaN where none is feasible.
    rms_torque, peak_torque : ndarray
        The motor's RMS torque over the cycle and its peak torque at that ratio [N*m];
        NaN where none is feasible.
    torque, speed : ndarray, shape (D, S)
        The motor's torque [N*m] and speed [rad/s] at every sample; NaN where none is
        feasible.
    part : ndarray of int
        The chosen candidate transmission of a drive naming several parts
        (`Transmission.candidates`, index; 0 where none is feasible); 0 without.
    transmission_mass : ndarray
        The chosen transmission's mass [kg] (that of the first candidate where none is
        feasible).
    """

    motor: np.ndarray
    ratio: np.ndarray
    mass: np.ndarray
    rms_torque: np.ndarray
    peak_torque: np.ndarray
    torque: np.ndarray
    speed: np.ndarray
    part: np.ndarray
    transmission_mass: np.ndarray

    @property
    def feasible(self) -> np.ndarray:
        """Whether some motor of the catalogue fits, shape (D,)."""
        return self.motor >= 0


def lightest_motors(Q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, weights: ArrayLike,
                    period: float, catalogue: Catalogue,
                    transmissions: Transmission | Sequence[Transmission],
                    reserve: float = RESERVE, t: ArrayLike | None = None,
                    speed: ArrayLike = 1.0, walk: Walk | None = None,
                    held_load: ArrayLike | None = None,
                    heating_period: ArrayLike | None = None) -> LightestMotors:
    """The lightest feasible motor of one drive for each of D designs.

    Parameters
    ----------
    Q : array_like, shape (D, S)
        The drive's generalized force at the S samples of each design [N*m or N].
    qd, qdd : array_like, shape (S,) or (D, S)
        The driven coordinate's velocity and acceleration [rad/s, rad/s^2 or m/s, m/s^2].
    weights : array_like, shape (S,)
        Quadrature weights of the samples [s] (`DutyCycle.weights`).
    period : float
        The cycle period [s]: ``sum(weights * f) / period`` is the cycle mean of ``f``.
    catalogue : Catalogue
        The M motors.
    transmissions : Transmission or sequence of D Transmission
        The drive's transmission, one for all designs or one per design: its load
        factor (`Transmission.load_factor`: efficiencies, Coulomb friction), unit
        ratio, inertia and allowed gear ratios.
    reserve : float
        The fraction of every rating kept in reserve [-], in [0, 1), as in `select`: the
        peak and continuous torques, the top speed and the stall torque are derated by
        ``1 - reserve`` (the voltage line's slope is not), and the ratio is chosen
        within the derated limits (the allowed winding-temperature rise too).
    t : array_like, shape (S,), optional
        The sample times of the cycle of ``weights`` [s], from 0; needed for a catalogue
        with thermal data (the winding temperature, `exolink.actuators.thermal`).
    speed : array_like, shape (D,) or scalar
        Each design's speed factor: its cycle runs in the real times ``t / speed``
        (period ``period / speed``) [-]. The cycle means do not depend on it; the
        winding's response does, so designs of different speeds are separate groups.
    walk : Walk, optional
        How long the cycle is repeated, and in what ambient (default `Walk()`).
    held_load : array_like, shape (D,) or scalar, optional
        For hold drives (``hold`` set; ``Q``, ``qd``, ``qdd`` then describe their
        adjustments, as `lightest_holding_motors` passes them): the largest load each
        design holds [N*m or N]. A
        brake must hold it with the safety factor at the chosen ratio, and it counts in
        a screw's peak force (`Transmission.parts_fit`), as in `select`.
    heating_period : array_like, shape (D,) or scalar, optional
        The real time after which each design's losses repeat [s], at least
        ``period / speed``; the winding cools over the rest (default ``period / speed``).
        A hold drive's: the time between its adjustments (`lightest_holding_motors`).

    Returns
    -------
    LightestMotors

    Raises
    ------
    ArgumentError
        A reserve outside [0, 1), or a catalogue with thermal data without ``t``.
    """
    Q = np.atleast_2d(np.asarray(Q, dtype=float))
    D = Q.shape[0]
    if not 0 <= reserve < 1:
        raise ArgumentError(f"reserve = {reserve!r} must be in [0, 1)")
    if t is None and np.any(catalogue.thermal):
        raise ArgumentError("a catalogue with thermal data needs the sample times t")
    qd, qdd = (np.broadcast_to(np.asarray(x, dtype=float), Q.shape) for x in (qd, qdd))
    trs = ([transmissions] * D if isinstance(transmissions, Transmission)
           else list(transmissions))
    # every candidate part of a design is a row of its own, evaluated in the same pass
    choices = [tr.candidates or (tr,) for tr in trs]
    flat = [c for options in choices for c in options]
    design = np.repeat(np.arange(D), [len(options) for options in choices])
    part = np.concatenate([np.arange(len(options)) for options in choices])
    if len(flat) > D:
        Q, qd, qdd = Q[design], qd[design], qdd[design]
    w = np.asarray(weights, dtype=float) / period  # cycle-mean weights, (S,)
    walk = walk or Walk()
    rate = np.broadcast_to(np.asarray(speed, dtype=float), (D,))
    repeat = (period / rate if heating_period is None
              else np.maximum(period / rate, np.broadcast_to(heating_period, (D,))))
    heat = None if t is None or not np.any(catalogue.thermal) else _Heat(
        np.asarray(t, dtype=float), rate[design], repeat[design], walk,
        catalogue.max_winding_temperature - walk.ambient)
    held = (np.zeros(len(flat)) if held_load is None
            else np.broadcast_to(np.asarray(held_load, dtype=float), (D,))[design])
    groups: dict[int, list[int]] = {}
    for r, tr in enumerate(flat):
        groups.setdefault(id(tr), []).append(r)
    # a brake holds from a least ratio on; the chosen ratio of an adjustment (no
    # acceleration: N* infinite) is the largest feasible one, so this bound decides
    # feasibility exactly as `select`'s check at the chosen ratio
    floor = np.zeros(len(flat))
    for idx in groups.values():
        if held_load is not None and flat[idx[0]].hold is not None:
            floor[idx] = min_holding_ratio(flat[idx[0]], held[idx])
    rows = _Rows(Q, qd, qdd, w, catalogue, flat, 1.0 - reserve, heat, floor)
    for idx in groups.values():
        fits = flat[idx[0]].parts_fit(Q[idx], qd[idx], weights, period, held[idx])
        rows.motor[np.array(idx)[~fits]] = -1
    mass = np.array([tr.mass for tr in flat])
    total = np.where(rows.motor >= 0, catalogue.mass[np.maximum(rows.motor, 0)] + mass, np.inf)
    # per design the lightest motor + part; equal masses: as `select`, the smaller scale
    # (a fixed ratio's: its largest utilization), else the first part listed
    scale = np.zeros(len(flat))
    if len(flat) > D:
        every = rows.result(np.arange(len(flat)))
        fixed = np.array([tr.fixed for tr in flat])
        scale = np.where(fixed & every.feasible, rows.utilization(every), 0.0)
    order = np.lexsort((part, scale, total, design))
    first = order[np.r_[True, design[order][1:] != design[order][:-1]]]      # (D,)
    got = rows.result(first)
    return replace(got, part=part[first], transmission_mass=mass[first])


@dataclass(frozen=True, eq=False)
class HeldMotors:
    """The lightest feasible motor of one hold drive per design; arrays of shape (D,).

    Parameters
    ----------
    motors : LightestMotors
        The motors, sized for the adjustment (their ``torque`` and ``speed`` at the
        adjustment's samples).
    held_load : ndarray
        The largest load held over the gait [N*m or N].
    reserve : ndarray
        The holding's reserve at the chosen ratio [-] (a brake's or the self-locking
        screw's, `exolink.actuators.holding.holding_reserve`); NaN where no motor is
        feasible.
    adjustment_energy : ndarray
        The electrical energy one adjustment draws from the supply, ``max(P, 0)``
        integrated [J] (`exolink.actuators.totals`); NaN where no motor is feasible.
    peak_power : ndarray
        The adjustment's largest electrical power [W]; NaN where no motor is feasible.
    adjustments_per_hour : ndarray
        How often the drive is adjusted while walking [1/h].
    """

    motors: LightestMotors
    held_load: np.ndarray
    reserve: np.ndarray
    adjustment_energy: np.ndarray
    peak_power: np.ndarray
    adjustments_per_hour: np.ndarray

    def energy_per_cycle(self, period: ArrayLike) -> np.ndarray:
        """The adjustments' share of the energy of a cycle of ``period`` seconds [J], (D,).

        ``adjustment_energy * adjustments_per_hour * period / 3600``, as
        `exolink.actuators.totals.design_totals`.
        """
        return self.adjustment_energy * self.adjustments_per_hour * np.asarray(period) / 3600


def lightest_holding_motors(Q: ArrayLike, catalogue: Catalogue,
                            transmissions: Transmission | Sequence[Transmission],
                            reserve: float = RESERVE, walk: Walk | None = None) -> HeldMotors:
    """The lightest feasible motor of one hold drive for each of D designs, as `select_all`.

    A hold drive is sized for its adjustment (`exolink.actuators.holding.adjustments`:
    ``adjust_time`` seconds at ``adjust_speed`` against ``adjust_load``, default the
    largest load held over the gait) and must hold the gait's largest load: a brake at
    the chosen ratio with its safety factor (a motor whose brake does not hold is
    infeasible and the next one is tried), or a self-locking screw (checked when the
    drives are read); that load counts in a screw's buckling check too. The winding
    (thermal data) heats during the adjustments only, one every
    `exolink.actuators.holding.adjustment_period` over the walk, as in `select`.

    Parameters
    ----------
    Q : array_like, shape (D, S)
        The drive's generalized force over the gait's samples of each design [N*m or N];
        only its largest magnitude matters.
    catalogue : Catalogue
        The M motors.
    transmissions : Transmission or sequence of D Transmission
        The drive's transmission (``hold`` set), one for all designs or one per design.
    reserve : float
        As in `lightest_motors` [-].
    walk : Walk, optional
        As in `lightest_motors` (default `Walk()`).

    Returns
    -------
    HeldMotors
    """
    held = np.abs(np.atleast_2d(np.asarray(Q, dtype=float))).max(axis=1)          # (D,)
    D = held.size
    trs = ([transmissions] * D if isinstance(transmissions, Transmission)
           else list(transmissions))
    adj = adjustments(trs, held)
    # every adjustment on the unit time scale, each played at speed 1 / adjust_time
    got = lightest_motors(adj.Q, adj.qd, 0.0, trapezoid_weights(adj.fraction), 1.0,
                          catalogue, trs, reserve, t=adj.fraction, speed=1 / adj.time,
                          walk=walk, held_load=held, heating_period=adj.period)
    pick, ok = np.maximum(got.motor, 0), got.feasible
    power = electrical_power(got.torque, got.speed, catalogue.resistance[pick][:, None],
                             catalogue.torque_constant[pick][:, None])       # (D, S) [W]
    weights = trapezoid_weights(adj.fraction)[None, :] * adj.time[:, None]   # (D, S) [s]
    nan = np.full(D, np.nan)
    holding = nan.copy()
    groups: dict[int, list[int]] = {}  # the designs of each chosen transmission
    chosen = [(tr.candidates or (tr,))[j] for tr, j in zip(trs, got.part, strict=True)]
    for d, tr in enumerate(chosen):
        groups.setdefault(id(tr), []).append(d)
    for idx in groups.values():
        holding[idx] = holding_reserve(chosen[idx[0]], held[idx], got.ratio[idx])
    holding[~ok] = np.nan
    return HeldMotors(
        motors=got, held_load=held, reserve=holding,
        adjustment_energy=np.where(ok, (weights * np.maximum(power, 0.0)).sum(axis=1), nan),
        peak_power=np.where(ok, power.max(axis=1), nan),
        adjustments_per_hour=np.array([tr.hold.adjustments_per_hour if tr.hold else np.nan
                                       for tr in trs]))


class _Rows:
    """The lightest motor of every row (a design with one transmission), before its parts.

    ``lo, hi`` (R, M): the ratios within the RMS, speed and allowed-ratio limits, cut
    by `_lightest` to the peak and voltage limits of the chosen motor; ``motor`` (R,).
    """

    def __init__(self, Q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, w: np.ndarray,
                 catalogue: Catalogue, trs: list[Transmission], derate: float,
                 heat: _Heat | None = None, floor: np.ndarray | None = None):
        self.catalogue, self.w = catalogue, w
        a = np.empty(Q.shape)                                                # (R, S)
        groups: dict[int, list[int]] = {}
        for r, tr in enumerate(trs):
            groups.setdefault(id(tr), []).append(r)
        for idx in groups.values():
            a[idx] = trs[idx[0]].load_factor(Q[idx], qd[idx])
        c = np.array([tr.unit_ratio for tr in trs])[:, None]                 # (R, 1)
        allowed = np.array([tr.ratio_range for tr in trs], dtype=float)      # (R, 2)
        if floor is not None:  # a hold drive's brake: the least ratio at which it holds
            allowed[:, 0] = np.maximum(allowed[:, 0], floor)
        inertia = (catalogue.rotor_inertia[None, :]
                   + np.array([tr.inertia for tr in trs])[:, None])          # (R, M)
        cqdd = np.ascontiguousarray(c * qdd)
        A = (w * a * a).sum(axis=1)[:, None]                                 # (R, 1)
        B = (w * cqdd * cqdd).sum(axis=1)[:, None] * inertia ** 2            # (R, M)
        C = (w * a * cqdd).sum(axis=1)[:, None] * inertia
        lo, hi = rms_interval(A, B, C, derate * catalogue.continuous_torque)
        for l_k, h_k in (
                (np.zeros_like(lo), _speed_limit(derate * catalogue.max_speed,
                                                 c * np.abs(qd).max(axis=1)[:, None])),
                (allowed[:, :1], allowed[:, 1:])):
            lo, hi = np.maximum(lo, l_k), np.minimum(hi, h_k)
        self.heat = heat
        if heat is not None:  # the winding-temperature interval, (R, M)
            for chunk in heat.chunks(len(catalogue)):
                l_k, h_k = thermal_interval(self._rises(chunk, a, cqdd, inertia),
                                            heat.allowed_rise, catalogue.thermal, derate)
                lo[chunk] = np.maximum(lo[chunk], l_k)
                hi[chunk] = np.minimum(hi[chunk], h_k)
        self.motor = np.full(len(trs), -1)
        cqd = np.ascontiguousarray(c * qd)
        _lightest(a, cqdd, cqd, inertia, derate * catalogue.peak_torque,
                  derate * catalogue.stall_torque, catalogue.speed_slope,
                  np.argsort(catalogue.mass, kind="stable"), _RTOL, lo, hi, self.motor)
        self.a, self.cqdd, self.cqd, self.inertia = a, cqdd, cqd, inertia
        self.A, self.B, self.lo, self.hi = A, B, lo, hi

    def _rises(self, r: np.ndarray, a: np.ndarray, cqdd: np.ndarray, inertia: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The winding rises of rows ``r`` (of one speed), (len(r), S, M) each [K]."""
        assert self.heat is not None
        v, period = self.heat.speed[r[0]], self.heat.period[r[0]]
        return winding_rises(self.catalogue, a[r, :, None],
                             inertia[r][:, None, :] * cqdd[r][:, :, None],
                             self.heat.t / v, period, self.heat.walk)

    def utilization(self, got: LightestMotors) -> np.ndarray:
        """The largest requirement / rating of each row's motor at its ratio [-], (R,).

        ``got``: every row's result. Peak and RMS torque, speed and (with electrical
        data) voltage and (with thermal data) winding rise, against the full ratings: at
        a fixed ratio this is `select`'s scale (its margin's complement).
        """
        cat, pick = self.catalogue, np.maximum(got.motor, 0)
        volt = np.abs(got.torque + cat.speed_slope[pick][:, None] * got.speed).max(axis=1)
        heat = np.zeros(len(pick))
        if self.heat is not None:
            for r in self.heat.chunks(len(cat)):
                rise = peak_rise(self._rises(r, self.a, self.cqdd, self.inertia),
                                 np.broadcast_to(got.ratio[r, None], (len(r), len(cat))))
                heat[r] = np.take_along_axis(rise, pick[r, None], axis=1)[:, 0]
            with np.errstate(invalid="ignore"):
                heat = np.where(cat.thermal[pick],
                                heat / self.heat.allowed_rise[pick], 0.0)
        return np.maximum.reduce([
            got.peak_torque / cat.peak_torque[pick], got.rms_torque / cat.continuous_torque[pick],
            np.abs(got.speed).max(axis=1) / cat.max_speed[pick],
            np.where(np.isfinite(cat.stall_torque[pick]), volt / cat.stall_torque[pick], 0.0),
            heat])

    def result(self, r: np.ndarray) -> LightestMotors:
        """The motors of rows ``r`` (one per design), with their ratios and torques."""
        cat, motor = self.catalogue, self.motor[r]
        pick = np.maximum(motor, 0)
        B = self.B[r, pick]
        with np.errstate(divide="ignore", invalid="ignore"):
            best = np.where(B > 0, (self.A[r, 0] / B) ** 0.25, np.inf)
        none = motor < 0
        ratio = np.where(none, np.nan, np.clip(best, self.lo[r, pick], self.hi[r, pick]))
        tau = (self.a[r] / ratio[:, None]
               + self.inertia[r, pick][:, None] * self.cqdd[r] * ratio[:, None])
        zero = np.zeros(len(r), dtype=int)
        return LightestMotors(motor=motor, ratio=ratio,
                              mass=np.where(none, np.nan, cat.mass[pick]),
                              rms_torque=np.sqrt((self.w * tau * tau).sum(axis=1)),
                              peak_torque=np.abs(tau).max(axis=1), torque=tau,
                              speed=self.cqd[r] * ratio[:, None], part=zero,
                              transmission_mass=np.zeros(len(r)))


@dataclass(frozen=True, eq=False)
class _Heat:
    """What the winding's response of each row needs: the cycle's times, its speed.

    ``t`` (S,) [s]: the cycle's samples at speed factor 1; ``speed`` (R,) [-] each row's
    factor (real times ``t / speed``); ``period`` (R,) [s] each row's real time after
    which its losses repeat; ``allowed_rise`` (M,) [K].
    """

    t: np.ndarray
    speed: np.ndarray
    period: np.ndarray
    walk: Walk
    allowed_rise: np.ndarray

    def chunks(self, motors: int) -> Iterator[np.ndarray]:
        """Row indices of one speed and period each, in chunks of small (rows, S, M) arrays."""
        size = max(1, _CELLS // (self.t.size * motors))
        for v, p in sorted(set(zip(self.speed.tolist(), self.period.tolist(), strict=True))):
            idx = np.flatnonzero((self.speed == v) & (self.period == p))
            for lo in range(0, idx.size, size):
                yield idx[lo:lo + size]


_CELLS = 1 << 18
"""Rows x samples x motors of one chunk of the winding's response (about 2 MB per array;
the response holds about ten such arrays)."""


def _speed_limit(max_speed: np.ndarray, peak: np.ndarray) -> np.ndarray:
    """The largest ratio within the motors' speeds ``max_speed`` (M,) at ``peak`` (D, 1)."""
    with np.errstate(divide="ignore"):
        return max_speed[None, :] / peak


@_jit
def _lightest(a, cqdd, cqd, inertia, peak, stall, slope, order, rtol, lo, hi, motor):
    """The first motor in ``order`` (lightest first) feasible for each design, into ``motor``.

    ``lo, hi`` (D, M) hold the ratios within the RMS, speed and allowed-ratio limits;
    the chosen motor's are cut, in place, to the peak-torque and voltage limits at every
    sample: ``|a / N + b N| <= tau`` (`exolink.actuators.ratio_limits.cut_below`, both
    signs) with ``b = J c qdd`` (``J``: ``inertia`` (D, M), rotor and transmission) and
    ``tau`` the peak torque, then with ``b + slope c qd`` and the stall torque (motors
    with electrical data, finite ``stall``). A motor is left as soon as its interval is
    empty. ``a, cqdd, cqd``: (D, S) [N*m, rad/s^2,
    rad/s]; ``motor`` (D,) stays -1 where none is feasible.
    """
    D, S = a.shape
    for d in range(D):
        for m in order:
            low, high = lo[d, m], hi[d, m]
            volt = math.isfinite(stall[m])
            for s in range(S):
                if low > high * (1.0 + rtol):
                    break
                x, y = a[d, s], inertia[d, m] * cqdd[d, s]
                low, high = cut_below(x, y, peak[m], low, high)
                low, high = cut_below(-x, -y, peak[m], low, high)
                if volt:
                    y += slope[m] * cqd[d, s]
                    low, high = cut_below(x, y, stall[m], low, high)
                    low, high = cut_below(-x, -y, stall[m], low, high)
            if low <= high * (1.0 + rtol):
                lo[d, m], hi[d, m] = low, high
                motor[d] = m
                break
