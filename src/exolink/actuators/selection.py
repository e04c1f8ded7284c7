"""Motor and gear-ratio selection: feasible ratio intervals in closed form.

For a drive with transmission unit ratio ``c``, gear ratio ``N > 0`` and a motor of
rotor inertia ``J``, the motor torque at each sample is (``transmissions``)::

    tau(N) = a / N + b N,      a = Q e / c,   b = J c qdd,

and the motor speed ``w = c N qd``. Each limit gives an interval of ``N``:

- peak torque ``|tau| <= tau_peak`` at every sample: per sample ``a/N + bN`` is monotone
  or of one sign and convex, so ``|a/N + bN| <= tau`` is an interval, found from the
  roots of ``b N^2 -+ tau N + a``; the intersection over samples is an interval;
- RMS torque ``<tau^2> = A/N^2 + 2C + B N^2 <= tau_cont^2`` (``A = <a^2>``,
  ``B = <b^2>``, ``C = <ab>``, cycle averages) is a quadratic in ``u = N^2``; the RMS
  is smallest at ``N* = (A/B)^(1/4)``;
- peak speed ``c N max|qd| <= w_max``;
- with electrical data, the voltage limit ``|tau + (k_t^2/R) w| <= k_t U / R`` at every
  sample: of the peak form with ``b + (k_t^2/R) c qd`` for ``b``.
- with thermal data, the winding temperature over the last cycle of a walk
  (`exolink.actuators.thermal`): the rise is linear in the losses
  ``(R/k_t^2) tau^2 = (R/k_t^2)(a^2/N^2 + 2ab + b^2 N^2)``, so at every sample it is
  ``r_A/N^2 + 2 r_C + r_B N^2`` with the responses to the three parts: of the RMS form
  per sample, an interval. A hold drive's cycle is one adjustment, after which its
  winding cools, held with the motor off, until the next
  (`exolink.actuators.holding.adjustment_period`).

The feasible interval is their intersection; the chosen ratio is ``N*`` clipped to it
(and to the drive's allowed ratios). The smallest common scale ``s`` of all ratings
for which the interval is non-empty (bisection) measures the margin ``1 - s`` of a
feasible motor; for an infeasible one (``s > 1``) it gives the best compromise ratio
and by how much each limit fails there.
"""

from __future__ import annotations

from dataclasses import astuple, dataclass, replace
from enum import StrEnum
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from ..errors import ArgumentError, TableError
from ..names import unit_of
from .catalogue import Catalogue
from .holding import adjustment_period, check_holding, sizing_cycle
from .requirements import DutyCycle
from .thermal import Walk, winding_rises
from .transmissions import Transmission

__all__ = ["LIMITS", "RESERVE", "DriveSelection", "Limit", "Option", "Utilization",
           "abs_below", "check_drives", "peak_rise", "rms_interval", "select", "select_all",
           "thermal_interval"]


class Limit(StrEnum):
    """A motor rating a drive is checked against (its values compare equal to the strings)."""

    PEAK = "peak"
    """Peak torque [N*m]."""
    RMS = "rms"
    """RMS (continuous) torque over the cycle [N*m]."""
    SPEED = "speed"
    """Peak speed [rad/s]."""
    VOLTAGE = "voltage"
    """Supply voltage [V] (with electrical data)."""
    THERMAL = "thermal"
    """Winding temperature at the end of the walk [degree Celsius] (with thermal data)."""


LIMITS = tuple(Limit)
"""The limits, in report order: peak torque, RMS (continuous) torque, speed, voltage,
winding temperature."""

_LABEL = {Limit.PEAK: "peak torque", Limit.RMS: "RMS torque", Limit.SPEED: "peak speed",
          Limit.VOLTAGE: "voltage", Limit.THERMAL: "winding temperature"}
LABELS = {Limit.PEAK: "peak", Limit.RMS: "RMS", Limit.SPEED: "speed", Limit.VOLTAGE: "voltage",
          Limit.THERMAL: "thermal"}
"""Short names of the limits in report text."""
_RTOL = 1e-9
RESERVE = 0.1
"""The default rating reserve [-]: a motor is feasible, and its ratio chosen, with every
rating reduced by this fraction (peak and continuous torque, speed, voltage, allowed
temperature rise), so that a closed loop tracking the gait has room to correct."""
TORQUE_UNIT = unit_of("M_")
"""The unit of a motor torque in report text: ``N·m`` (`exolink.names.unit_of`)."""


def abs_below(a: ArrayLike, b: ArrayLike, tau: ArrayLike,
              axis: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """The ratios ``N > 0`` with ``|a / N + b N| <= tau`` at every sample along ``axis``.

    Parameters
    ----------
    a, b : array_like
        As in `below` (`exolink.actuators.ratio_limits`) [N*m], samples along
        ``axis`` (e.g. shapes (S, 1) and (S, M)).
    tau : array_like
        The torque limit [N*m], > 0, broadcast against ``a`` and ``b``.
    axis : int
        The samples' axis, reduced.

    Returns
    -------
    lo, hi : ndarray
        Gear ratios [-], in the broadcast shape without ``axis`` (e.g. (M,)): the
        interval in which the limit holds at every sample; empty where ``lo > hi``.
    """
    from .ratio_limits import below  # compiled: numba loads when a selection runs

    lo1, hi1 = below(a, b, tau)
    lo2, hi2 = below(-np.asarray(a), -np.asarray(b), tau)
    return (np.maximum(lo1, lo2).max(axis=axis), np.minimum(hi1, hi2).min(axis=axis))


def rms_interval(A: ArrayLike, B: ArrayLike, C: ArrayLike,
                 tau: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """The ratios ``N > 0`` with ``A / N^2 + 2 C + B N^2 <= tau^2``, elementwise.

    With the cycle means below this is the RMS limit ``<(a / N + b N)^2> <= tau^2``.

    Parameters
    ----------
    A : array_like
        ``<a^2>``: cycle mean of the squared load torque at ``N = 1`` [N^2*m^2], >= 0.
    B : array_like
        ``<b^2>``: cycle mean of the squared rotor torque per unit ratio [N^2*m^2], >= 0.
    C : array_like
        ``<a b>`` [N^2*m^2].
    tau : array_like
        The continuous (RMS) torque limit [N*m], > 0.

    Returns
    -------
    lo, hi : ndarray
        Gear ratios [-], as in `below`.
    """
    A, B, C, tau = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (A, B, C, tau)))
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        kappa = tau * tau - 2 * C
        disc = kappa * kappa - 4 * A * B
        ok = (kappa > 0) & (disc >= 0)
        root = np.sqrt(np.where(ok, disc, 0.0))
        u_lo = np.where(A > 0, 2 * A / (kappa + root), 0.0)
        u_hi = np.where(B > 0, (kappa + root) / (2 * np.where(B > 0, B, 1.0)), np.inf)
        return np.where(ok, np.sqrt(u_lo), np.inf), np.where(ok, np.sqrt(u_hi), 0.0)


def thermal_interval(rise: tuple[np.ndarray, np.ndarray, np.ndarray],
                     allowed_rise: np.ndarray, thermal: np.ndarray,
                     scale: ArrayLike = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """The ratios keeping the winding below its limit at every sample, per motor.

    At every sample the rise ``r_a / N^2 + 2 r_c + r_b N^2`` must stay within
    ``scale`` times the allowed rise: an interval of the `rms_interval` form, intersected
    over the samples. The common scale scales the allowed rise ``T_max - T_ambient``
    itself (the rating is a temperature), so that a margin or a reserve reads as
    temperature headroom like `Option.headroom`.

    Parameters
    ----------
    rise : (ndarray, ndarray, ndarray)
        ``r_a, r_c, r_b``, each of shape (..., S, M) [K]
        (`exolink.actuators.thermal.winding_rises`).
    allowed_rise : ndarray, shape (M,)
        ``T_max - T_ambient`` [K].
    thermal : ndarray of bool, shape (M,)
        The motors with thermal data; the others are not limited.
    scale : array_like
        The factor of the allowed rise [-], broadcast against (..., M).

    Returns
    -------
    lo, hi : ndarray, shape (..., M)
        Gear ratios [-]; empty where ``lo > hi``.
    """
    r_a, r_c, r_b = rise
    s = np.asarray(scale, dtype=float)[..., None, :] if np.ndim(scale) else scale
    limit = np.sqrt(s * np.where(thermal, np.maximum(allowed_rise, 0.0), 1.0))
    lo, hi = rms_interval(r_a, r_b, r_c, limit)
    lo, hi = lo.max(axis=-2), hi.min(axis=-2)
    return np.where(thermal, lo, 0.0), np.where(thermal, hi, np.inf)


def peak_rise(rise: tuple[np.ndarray, np.ndarray, np.ndarray], ratio: ArrayLike) -> np.ndarray:
    """The largest winding rise over the samples at gear ratios ``ratio`` [K].

    Parameters
    ----------
    rise : (ndarray, ndarray, ndarray)
        ``r_a, r_c, r_b``, each of shape (..., S, M) [K], as in `thermal_interval`.
    ratio : array_like, shape (..., M)
        Gear ratios [-].

    Returns
    -------
    ndarray, shape (..., M)
        ``max over S of r_a / N^2 + 2 r_c + r_b N^2`` [K].
    """
    r_a, r_c, r_b = rise
    n2 = np.asarray(ratio, dtype=float)[..., None, :] ** 2
    return (r_a / n2 + 2 * r_c + r_b * n2).max(axis=-2)


@dataclass(frozen=True)
class Utilization:
    """Requirement / rating of one motor at its gear ratio, per `Limit` [-] (> 1: exceeded).

    Parameters
    ----------
    peak : float
        Peak motor torque over the peak torque rating [-].
    rms : float
        RMS motor torque over the continuous torque rating [-].
    speed : float
        Peak motor speed over the maximum speed [-].
    voltage : float
        Peak voltage over the supply voltage [-]; NaN without electrical data.
    thermal : float
        Peak winding temperature rise over the walk's last cycle over the allowed rise
        (``T_max - T_ambient``) [-]; NaN without thermal data.
    """

    peak: float
    rms: float
    speed: float
    voltage: float
    thermal: float = float("nan")

    def of(self, limit: Limit | str) -> float:
        """The utilization of ``limit`` (a `Limit` or its string) [-].

        Parameters
        ----------
        limit : Limit or str
            ``"peak"``, ``"rms"``, ``"speed"``, ``"voltage"`` or ``"thermal"``.
        """
        return float(getattr(self, Limit(limit).value))

    def values(self) -> tuple[float, ...]:
        """The utilizations in `LIMITS` order [-]."""
        return astuple(self)


@dataclass(frozen=True)
class Option:
    """One motor for one drive, at its chosen (or best compromise) gear ratio.

    Torques [N*m], speeds [rad/s] and currents [A] are at the motor shaft; the
    reflected inertia is ``(c N)^2 J_m`` [kg*m^2 for hinges, kg for lengths].
    ``utilization`` gives requirement / rating at ``ratio`` for each limit of `LIMITS`
    (NaN for the voltage without electrical data). ``scale`` is the smallest common
    factor of all the motor's ratings for which some allowed ratio is feasible:
    ``margin = 1 - scale`` is the motor's reserve (> 0 feasible), and an infeasible
    motor needs ``scale`` times its ratings (``ratio`` is then the ratio that does it).

    Parameters
    ----------
    motor : str
        The motor's catalogue name.
    feasible : bool
        Whether every limit holds at some allowed ratio.
    interval : (float, float)
        The gear ratios ``N`` [-] at which the motor meets every limit, before the
        drive's allowed range; NaN, NaN when there are none.
    ratio : float
        The chosen gear ratio ``N`` [-] (or the best compromise, infeasible).
    rms_optimal_ratio : float
        ``N* = (A/B)^(1/4)`` [-], the ratio of the smallest RMS torque.
    peak_torque, rms_torque : float
        Peak and RMS motor torque at ``ratio`` [N*m].
    peak_speed : float
        Peak motor speed at ``ratio`` [rad/s].
    peak_current, rms_current : float
        Peak and RMS current [A]; NaN without electrical data.
    reflected_inertia : float
        ``(c N)^2 J_m`` [kg*m^2 for hinges, kg for lengths].
    mass : float
        The motor's mass [kg].
    utilization : Utilization
        Requirement / rating per limit at ``ratio`` [-].
    scale : float
        The smallest common factor of the ratings that makes the motor feasible
        (dimensionless; <= 1 when feasible).
    failing : str
        Why an infeasible motor fails (the limits exceeded, by how much); ``""`` else.
    winding_temperature : float
        The peak winding temperature over the walk's last cycle at ``ratio`` [degree
        Celsius]; NaN without thermal data.
    part : str
        The catalogue part (gearhead or screw) the option uses; ``""`` without one.
    transmission_mass : float
        The mass of its transmission [kg], counted with the motor's in the ranking.
    """

    motor: str
    feasible: bool
    interval: tuple[float, float]
    ratio: float
    rms_optimal_ratio: float
    peak_torque: float
    rms_torque: float
    peak_speed: float
    peak_current: float
    rms_current: float
    reflected_inertia: float
    mass: float
    utilization: Utilization
    scale: float = 1.0
    failing: str = ""
    winding_temperature: float = float("nan")
    part: str = ""
    transmission_mass: float = 0.0

    @property
    def total_mass(self) -> float:
        """Motor and transmission [kg]: what the ranking minimizes."""
        return self.mass + self.transmission_mass

    @property
    def margin(self) -> float:
        """``1 - scale``: the common fraction by which every rating could shrink."""
        return 1.0 - self.scale

    @property
    def headroom(self) -> dict[Limit, float]:
        """``1 - utilization`` of each rating at the chosen ratio [-] (< 0: exceeded).

        Unlike `margin` (one common scale of all ratings, over all allowed ratios) this
        is the reserve of each rating at ``ratio`` itself; the voltage is left out
        without electrical data.
        """
        return {k: 1.0 - u for k, u in zip(LIMITS, self.utilization.values(), strict=True)
                if not np.isnan(u)}

    @property
    def limiting(self) -> Limit:
        """The rating with the smallest `headroom` at the chosen ratio."""
        room = self.headroom
        return min(room, key=room.__getitem__)

    def describe_headroom(self) -> str:
        """``"headroom at N: peak 40%, RMS 12%, speed 0% (smallest: speed)"``."""
        room = ", ".join(f"{LABELS[k]} {v:.0%}" for k, v in self.headroom.items())
        return f"headroom at N: {room} (smallest: {LABELS[self.limiting]})"


@dataclass(frozen=True)
class DriveSelection:
    """All motors for one drive, ranked: feasible by mass then margin, then the rest.

    Parameters
    ----------
    coordinate : str
        The driven coordinate.
    transmission : Transmission
        Its transmission (of the chosen part, among candidates: that of ``options[0]``).
    options : tuple of Option
        Every motor of the catalogue (with every candidate part), ranked.
    candidates : tuple of Transmission
        The candidate transmissions, one per part, when the drive names several parts
        (`Transmission.candidates`); empty otherwise.
    """

    coordinate: str
    transmission: Transmission
    options: tuple[Option, ...]
    candidates: tuple[Transmission, ...] = ()

    def transmission_of(self, option: Option) -> Transmission:
        """The transmission ``option`` uses (that of its part among the candidates).

        Parameters
        ----------
        option : Option
            One of `options`.

        Returns
        -------
        Transmission
        """
        for tr in self.candidates:
            if tr.part is not None and tr.part.name == option.part:
                return tr
        return self.transmission

    def by_part(self) -> dict[str, Option]:
        """Per candidate part, its best option (the first in the ranking).

        Returns
        -------
        dict of str to Option
            In the candidates' order; empty without candidates.
        """
        best: dict[str, Option] = {}
        for o in self.options:
            best.setdefault(o.part, o)
        return {tr.part.name: best[tr.part.name] for tr in self.candidates
                if tr.part is not None and tr.part.name in best}

    @property
    def feasible(self) -> tuple[Option, ...]:
        """The feasible options, best first."""
        return tuple(o for o in self.options if o.feasible)


class _Evaluation(NamedTuple):
    """Motor-side figures of one drive at given gear ratios, one entry per motor (M,)."""

    peak: np.ndarray
    """Peak ``|tau_m|`` [N*m]."""
    rms: np.ndarray
    """RMS ``tau_m`` over the cycle [N*m]."""
    speed: np.ndarray
    """Peak ``|w_m|`` [rad/s]."""
    utilization: dict[Limit, np.ndarray]
    """Requirement / rating per limit [-] (NaN for the voltage without electrical data)."""
    peak_current: np.ndarray
    """Peak current [A]."""
    rms_current: np.ndarray
    """RMS current [A]."""
    winding_temperature: np.ndarray
    """Peak winding temperature over the walk's last cycle [degree Celsius] (NaN: no data)."""


class _Drive:
    """The per-sample coefficients of one drive against a whole catalogue."""

    def __init__(self, tr: Transmission, cycle: DutyCycle, k: int, cat: Catalogue,
                 walk: Walk):
        self.tr, self.cat, self.cycle, self.walk = tr, cat, cycle, walk
        Q, qd, qdd = cycle.Q[:, k], cycle.qd[:, k], cycle.qdd[:, k]
        c = tr.unit_ratio
        self.c = c
        self.qd = qd[:, None]                                  # (S, 1)
        self.a = tr.load_factor(Q, qd)[:, None]                # (S, 1)   [N*m]
        inertia = cat.rotor_inertia + tr.inertia  # rotor and transmission, motor side
        self.b = inertia[None, :] * c * qdd[:, None]            # (S, M)  [N*m]
        self.A = cycle.mean(self.a ** 2)                        # (M,) broadcast below
        self.B = cycle.mean(self.b ** 2)
        self.C = cycle.mean(self.a * self.b)
        self.qd_max = float(np.abs(qd).max())
        self.slope = cat.speed_slope[None, :] * c * self.qd     # (S, M)
        # winding rise [K] per unit of the three parts of tau^2, over the walk's last
        # cycle, (S, M) each; a hold drive's cycle is one adjustment, and its winding
        # cools until the next (held, the motor is off)
        self.allowed_rise = cat.max_winding_temperature - walk.ambient  # (M,) [K]
        period = (cycle.period if tr.hold is None
                  else max(cycle.period, adjustment_period(tr.hold)))
        self.rise = winding_rises(cat, self.a, self.b, cycle.t, period, walk)

    def intervals(self, scale: ArrayLike = 1.0) -> dict[Limit, tuple[np.ndarray, np.ndarray]]:
        """Per limit, the feasible interval of N for every motor, ratings times ``scale``."""
        cat, s = self.cat, np.asarray(scale, dtype=float)
        m = len(cat)
        with np.errstate(divide="ignore"):
            speed_hi = np.broadcast_to(s * cat.max_speed / (self.c * self.qd_max), (m,))
        return {
            Limit.PEAK: abs_below(self.a, self.b, s * cat.peak_torque[None, :]),
            Limit.RMS: rms_interval(np.broadcast_to(self.A, (m,)), self.B, self.C,
                                s * cat.continuous_torque),
            Limit.SPEED: (np.zeros(m), speed_hi),
            Limit.VOLTAGE: abs_below(self.a, self.b + self.slope, s * cat.stall_torque[None, :]),
            Limit.THERMAL: thermal_interval(self.rise, self.allowed_rise, cat.thermal, s),
        }

    def feasible_interval(self, scale: ArrayLike = 1.0, bounded: bool = True
                          ) -> tuple[np.ndarray, np.ndarray]:
        """The ratios that meet every limit, per motor: ``lo, hi`` (M,) [-].

        The intersection of the limits' intervals (and, if ``bounded``, of the allowed
        ratios), with the ratings times ``scale``.
        """
        low, high = self.tr.ratio_range if bounded else (0.0, np.inf)
        lo, hi = np.full(len(self.cat), low), np.full(len(self.cat), high)
        for l_k, h_k in self.intervals(scale).values():
            lo, hi = np.maximum(lo, l_k), np.minimum(hi, h_k)
        return lo, hi

    def optimal(self) -> np.ndarray:
        """``N* = (A / B)^(1/4)``, inf where ``B = 0`` (no rotor inertia or no qdd)."""
        with np.errstate(divide="ignore"):
            return np.where(self.B > 0, (self.A / np.where(self.B > 0, self.B, 1.0)) ** 0.25,
                            np.inf)

    def evaluate(self, ratio: np.ndarray) -> _Evaluation:
        """Motor-side figures at gear ratios ``ratio`` (M,)."""
        cat = self.cat
        tau = self.a / ratio + self.b * ratio                   # (S, M)
        w = self.c * ratio * self.qd                            # (S, M)
        peak = np.abs(tau).max(axis=0)
        rms = np.sqrt(self.cycle.mean(tau * tau))
        speed = np.abs(w).max(axis=0)
        volt = np.abs(tau + cat.speed_slope * w).max(axis=0)
        rise = peak_rise(self.rise, ratio)
        with np.errstate(invalid="ignore", divide="ignore"):
            util = {Limit.PEAK: peak / cat.peak_torque, Limit.RMS: rms / cat.continuous_torque,
                    Limit.SPEED: speed / cat.max_speed,
                    Limit.VOLTAGE: np.where(np.isnan(cat.voltage), np.nan,
                                            volt / cat.stall_torque),
                    Limit.THERMAL: np.where(cat.thermal, rise / self.allowed_rise, np.nan)}
        return _Evaluation(peak=peak, rms=rms, speed=speed, utilization=util,
                           peak_current=peak / cat.torque_constant,
                           rms_current=rms / cat.torque_constant,
                           winding_temperature=np.where(cat.thermal, self.walk.ambient + rise,
                                                        np.nan))


def _scale(drive: _Drive) -> np.ndarray:
    """The smallest common scale ``s`` of all ratings with a non-empty interval, per motor.

    ``s < 1``: the motor would still fit with every rating reduced to ``s`` times its
    value (margin ``1 - s``); ``s > 1``: it needs ``s`` times its ratings (bisection).
    """
    def ok(s):
        lo, hi = drive.feasible_interval(s)
        return lo <= hi * (1 + _RTOL)

    m = len(drive.cat)
    s_lo, s_hi = np.ones(m), np.ones(m)
    for _ in range(200):  # bracket: infeasible at s_lo, feasible at s_hi
        fine, too_small = ok(s_hi), ok(s_lo)
        if np.all(fine & ~too_small):
            break
        s_hi = np.where(fine, s_hi, 2 * s_hi)
        s_lo = np.where(too_small, s_lo / 2, s_lo)
    for _ in range(60):
        mid = np.sqrt(s_lo * s_hi)
        good = ok(mid)
        s_lo, s_hi = np.where(good, s_lo, mid), np.where(good, mid, s_hi)
    return s_hi


def _failing(scale: float, tr: Transmission, ratio: float, ev: _Evaluation,
             cat: Catalogue, j: int, interval: tuple[float, float], reserve: float) -> str:
    util = ev.utilization
    need = {Limit.PEAK: (ev.peak[j], cat.peak_torque[j], TORQUE_UNIT),
            Limit.RMS: (ev.rms[j], cat.continuous_torque[j], TORQUE_UNIT),
            Limit.SPEED: (ev.speed[j], cat.max_speed[j], "rad/s"),
            Limit.VOLTAGE: (util[Limit.VOLTAGE][j] * cat.voltage[j], cat.voltage[j], "V"),
            Limit.THERMAL: (ev.winding_temperature[j], cat.max_winding_temperature[j], "°C")}
    parts = [f"{_LABEL[k]} {need[k][0]:.4g} > {need[k][1]:.4g} {need[k][2]} "
             f"(+{100 * (util[k][j] - 1):.3g}%)"
             for k in LIMITS if util[k][j] > 1 + 1e-6]
    parts += [f"{_LABEL[k]} at {util[k][j]:.1%} of its rating, above the "
              f"{1 - reserve:.0%} the reserve of {reserve:.0%} allows"
              for k in LIMITS if 1 - reserve + 1e-6 < util[k][j] <= 1 + 1e-6]
    where = f"at the fixed ratio N = {ratio:.4g}" if tr.fixed else f"at best N = {ratio:.4g}"
    lo, hi = tr.ratio_range
    allowed = f"N = {lo:g}" if tr.fixed else f"[{lo:g}, {hi:g}]"
    outside = ("" if np.isnan(interval[0]) else
               f" (feasible only for N in [{interval[0]:.4g}, {interval[1]:.4g}], "
               f"outside the allowed {allowed})")
    return f"{'; '.join(parts) or f'all limits x{scale:.4g}'} {where}{outside}"


def select(tr: Transmission, cycle: DutyCycle, catalogue: Catalogue,
           walk: Walk | None = None, reserve: float = RESERVE,
           held_load: float | None = None) -> DriveSelection:
    """Rank every motor of ``catalogue`` for the drive of ``tr.coordinate``.

    Parameters
    ----------
    tr : Transmission
    cycle : DutyCycle
        Must contain ``tr.coordinate``.
    catalogue : Catalogue
    walk : Walk, optional
        How long the cycle is repeated and the ambient temperature, for the winding
        temperature of the motors with thermal data (default `Walk()`: one hour, 25 °C).
    reserve : float
        The fraction of every rating kept in reserve [-], in [0, 1) (default `RESERVE`): a
        motor is feasible when it meets the limits with its ratings times
        ``1 - reserve``, and its ratio is chosen within those (its utilizations then
        stay at most ``1 - reserve``; the margin ``1 - scale`` is at least ``reserve``).
    held_load : float, optional
        For a hold drive, the largest load it holds [N*m or N]: a motor at a ratio whose
        brake does not hold it with the safety factor is infeasible
        (`exolink.actuators.holding.check_holding`).

    Returns
    -------
    DriveSelection
    """
    if not 0 <= reserve < 1:
        raise ArgumentError(f"reserve = {reserve!r} must be in [0, 1)")
    if tr.candidates:  # every motor with every candidate part, ranked together
        each = [select(c, cycle, catalogue, walk, reserve, held_load) for c in tr.candidates]
        ranked = _ranked([o for sel in each for o in sel.options])
        chosen = next(c for c in tr.candidates if c.part is not None
                      and c.part.name == ranked[0].part)
        return DriveSelection(coordinate=tr.coordinate, transmission=chosen,
                              options=tuple(ranked), candidates=tr.candidates)
    derate = 1.0 - reserve
    k = cycle.coordinates.index(tr.coordinate)
    drive = _Drive(tr, cycle, k, catalogue, walk or Walk())
    motor_lo, motor_hi = drive.feasible_interval(bounded=False)  # full ratings
    lo, hi = drive.feasible_interval(derate)
    feasible = lo <= hi * (1 + _RTOL)
    scale = _scale(drive)
    lo_s, hi_s = drive.feasible_interval(np.maximum(scale, derate))
    lo_s = np.minimum(lo_s, hi_s)  # infeasible motors: the just-feasible interval at s
    n_opt = drive.optimal()
    ratio = np.clip(n_opt, lo_s, hi_s)
    ev = drive.evaluate(ratio)
    options = []
    for j, name in enumerate(catalogue.names):
        empty = motor_lo[j] > motor_hi[j] * (1 + _RTOL)
        interval = (np.nan, np.nan) if empty else (float(motor_lo[j]), float(motor_hi[j]))
        options.append(Option(
            motor=name, feasible=bool(feasible[j]), interval=interval,
            ratio=float(ratio[j]), rms_optimal_ratio=float(n_opt[j]),
            peak_torque=float(ev.peak[j]), rms_torque=float(ev.rms[j]),
            peak_speed=float(ev.speed[j]), peak_current=float(ev.peak_current[j]),
            rms_current=float(ev.rms_current[j]),
            reflected_inertia=float((tr.unit_ratio * ratio[j]) ** 2
                                    * (catalogue.rotor_inertia[j] + tr.inertia)),
            mass=float(catalogue.mass[j]),
            utilization=Utilization(*(float(ev.utilization[k][j]) for k in LIMITS)),
            scale=float(scale[j]), winding_temperature=float(ev.winding_temperature[j]),
            part="" if tr.part is None else tr.part.name, transmission_mass=tr.mass,
            failing="" if feasible[j] else _failing(float(scale[j]), tr, float(ratio[j]), ev,
                                                    catalogue, j, interval, reserve)))
    part = tr.part_failures(cycle.Q[:, k], cycle.qd[:, k], cycle.weights, cycle.period)
    screw = tr.screw_check(cycle.Q[:, k], cycle.qd[:, k], cycle.weights, cycle.period,
                           0.0 if held_load is None else held_load)
    part += [f"screw {f}" for f in ([] if screw is None else screw.failures())]

    def failures(o: Option) -> list[str]:  # the gearhead, screw or holding failing
        out = list(part)
        if tr.hold is not None and held_load is not None:
            h = check_holding(tr, held_load, o.ratio)
            if not h.holds:
                out.append(f"the {h.means} does not hold: {h.detail}")
        return out

    options = [replace(o, feasible=False, failing="; ".join(bad + [o.failing] * bool(o.failing)))
               if (bad := failures(o)) else o for o in options]
    return DriveSelection(coordinate=tr.coordinate, transmission=tr,
                          options=tuple(_ranked(options)))


def _ranked(options: list[Option]) -> list[Option]:
    """Feasible by motor + transmission mass, then scale; then the rest by scale."""
    ranked = sorted((o for o in options if o.feasible), key=lambda o: (o.total_mass, o.scale))
    return ranked + sorted((o for o in options if not o.feasible), key=lambda o: o.scale)


def check_drives(drives: dict[str, Transmission], coordinates: tuple[str, ...]) -> None:
    """Raise `TableError` (one line) if a drive names a coordinate not in ``coordinates``."""
    missing = [c for c in drives if c not in coordinates]
    if missing:
        raise TableError(f"drives file names {', '.join(missing)}, not a coordinate of the "
                         f"controls ({', '.join(coordinates)})")


def select_all(drives: dict[str, Transmission], cycle: DutyCycle,
               catalogue: Catalogue, walk: Walk | None = None,
               reserve: float = RESERVE) -> list[DriveSelection]:
    """`select` for every drive whose coordinate is in ``cycle``, in the cycle's order.

    A hold drive (``hold = true``) is sized for its adjustment
    (`exolink.actuators.holding.sizing_cycle`) and its holding of the largest load of
    ``cycle`` checked, the others are sized for ``cycle``.

    Parameters
    ----------
    drives : dict of str to Transmission
        The transmissions by driven coordinate (`read_drives`).
    cycle : DutyCycle
        The loads to size for; every drive's coordinate must be one of its coordinates.
    catalogue : Catalogue
        The motors to rank.
    walk : Walk, optional
        As in `select`.
    reserve : float
        As in `select` [-].

    Raises
    ------
    TableError
        A drive names a coordinate that the cycle does not have.
    """
    check_drives(drives, cycle.coordinates)
    return [select(drives[c], sizing_cycle(drives[c], cycle), catalogue, walk, reserve,
                   held_load=float(np.abs(cycle.Q[:, k]).max()))
            for k, c in enumerate(cycle.coordinates) if c in drives]
