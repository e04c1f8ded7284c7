"""Drives that are adjusted rarely and held otherwise: the holding and the adjustment.

A telescopic link set to a length and left there is not a motion to size a motor for:
the load is held by a brake on the motor shaft or by a self-locking screw, and the motor
only has to make the occasional adjustment. A drive marked ``hold = true`` is therefore
sized on its *adjustment* (a constant speed ``adjust_speed`` against the load
``adjust_load``, default the largest load held, for ``adjust_time`` seconds), and its
*holding* is checked apart:

- by a brake of holding torque ``T_b`` on the motor shaft: the held load ``Q`` puts at
  most ``|Q| / k`` on the shaft (``k = c N``; no help from the transmission's friction
  assumed), so the reserve is ``T_b k / |Q|``;
- by a self-locking lead screw: lead angle ``lam`` below the friction angle ``phi``, the
  reserve ``tan(phi) / tan(lam)`` (the friction may fall to 1 / reserve of its value
  and the screw still holds). A self-locking thread drives with
  ``eta = tan(lam) / tan(lam + phi) < 1/2``: the adjustment is sized with it.

Both reserves are compared with the drive's ``safety_factor``.

Held, the motor is off (a brake holds without current; a self-locking thread holds by
itself), so the winding heats during the adjustments only: the thermal model's losses
are those of one adjustment, then none until the next, every `adjustment_period`
seconds (``3600 / adjustments_per_hour``) over the walk.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from ..names import force_name
from .requirements import DutyCycle, Segment, duty_cycle
from .screws import lead_angle
from .transmissions import Holding, Transmission

__all__ = ["Adjustments", "HoldingCheck", "adjustment_cycle", "adjustment_period",
           "adjustments", "check_holding", "holding_reserve", "min_holding_ratio",
           "sizing_cycle"]

_SAMPLES = 5


def adjustment_period(hold: Holding) -> float:
    """The time from the start of one adjustment to the start of the next [s].

    ``3600 / adjustments_per_hour``, at least ``adjust_time`` (more adjustments than fit
    in an hour: adjusting all the time); inf for none (one adjustment in the walk). The
    winding heats during the adjustment and cools over the rest of this period, the
    drive held with the motor off.

    Parameters
    ----------
    hold : Holding
        A hold drive's holding and adjustment.
    """
    if hold.adjustments_per_hour <= 0:
        return math.inf
    return max(hold.adjust_time, 3600.0 / hold.adjustments_per_hour)


def adjustment_cycle(tr: Transmission, held_load: float) -> DutyCycle:
    """The duty cycle a hold drive is sized for: one adjustment at constant speed.

    Parameters
    ----------
    tr : Transmission
        A drive with ``hold`` set.
    held_load : float
        The largest load it holds [N*m or N], the adjustment's load unless
        ``hold.adjust_load`` is given.

    Returns
    -------
    DutyCycle
        ``adjust_time`` seconds at ``adjust_speed`` against the load (driving), once.
    """
    a = adjustments([tr], [held_load])
    t = a.time[0] * a.fraction
    qd = a.qd.T
    segment = Segment(t=t, q=qd * t[:, None], qd=qd, qdd=0 * qd, Q=a.Q.T,
                      coordinates=(tr.coordinate,),
                      forces=(force_name(tr.coordinate),),
                      derivatives="exact (a constant-speed adjustment)",
                      source=f"adjustment of {tr.coordinate}")
    return duty_cycle([segment])


class Adjustments(NamedTuple):
    """The adjustments of D hold drives (one per design), as arrays for a batched sizing.

    Each is `adjustment_cycle`'s: ``time`` seconds at a constant speed against a constant
    load, its samples at the fractions ``fraction`` of ``time``.
    """

    fraction: np.ndarray
    """The samples' times over the adjustment's duration [-], shape (S,), from 0 to 1."""
    time: np.ndarray
    """Each adjustment's duration ``adjust_time`` [s], shape (D,)."""
    Q: np.ndarray
    """The load [N*m or N] at the samples, shape (D, S)."""
    qd: np.ndarray
    """The speed ``adjust_speed`` [rad/s or m/s] at the samples, shape (D, S)."""
    period: np.ndarray
    """The time between the starts of two adjustments, `adjustment_period` [s], (D,)."""


def adjustments(transmissions: Sequence[Transmission], held_load: ArrayLike) -> Adjustments:
    """The adjustments of hold drives, one per design: `adjustment_cycle` as arrays.

    Parameters
    ----------
    transmissions : sequence of D Transmission
        Drives with ``hold`` set.
    held_load : array_like, shape (D,)
        The largest load each holds [N*m or N], the adjustment's load unless
        ``hold.adjust_load`` is given.

    Returns
    -------
    Adjustments
    """
    holds = [tr.hold for tr in transmissions]
    assert all(h is not None for h in holds), "hold drives"
    given = np.array([np.nan if h is None or h.adjust_load is None else h.adjust_load
                      for h in holds])
    held = np.abs(np.broadcast_to(np.asarray(held_load, dtype=float), given.shape))
    load = np.where(np.isnan(given), held, given)  # as `adjustment_cycle`
    speed = np.array([np.nan if h is None else h.adjust_speed for h in holds])
    ones = np.ones(_SAMPLES)
    return Adjustments(fraction=np.linspace(0.0, 1.0, _SAMPLES),
                       time=np.array([np.nan if h is None else h.adjust_time for h in holds]),
                       Q=load[:, None] * ones, qd=speed[:, None] * ones,
                       period=np.array([np.nan if h is None else adjustment_period(h)
                                        for h in holds]))


def min_holding_ratio(tr: Transmission, held_load: ArrayLike) -> np.ndarray:
    """The least gear ratio at which a hold drive holds ``held_load`` [-].

    With a brake, ``safety_factor |Q| / (T_b c)``: its reserve ``T_b c N / |Q|``
    (`holding_reserve`) grows with ``N``; a self-locking screw holds at every ratio (0).

    Parameters
    ----------
    tr : Transmission
        A drive with ``hold`` set.
    held_load : array_like
        The largest load held [N*m or N].

    Returns
    -------
    ndarray
        In the shape of ``held_load`` [-].
    """
    assert tr.hold is not None, "a hold drive"
    load = np.abs(np.asarray(held_load, dtype=float))
    if tr.hold.brake_torque is None:
        return np.zeros_like(load)
    return tr.hold.safety_factor * load / (tr.hold.brake_torque * tr.unit_ratio)


def holding_reserve(tr: Transmission, held_load: ArrayLike, ratio: ArrayLike) -> np.ndarray:
    """A hold drive's holding capacity over the held load at gear ratio ``ratio`` [-].

    The brake's ``T_b c N / |Q|`` (infinite for no load), or the self-locking screw's
    ``tan(phi) / tan(lam)`` (`Transmission.locking_reserve`) at any ratio.

    Parameters
    ----------
    tr : Transmission
        A drive with ``hold`` set.
    held_load : array_like
        The largest load held [N*m or N].
    ratio : array_like
        Gear ratios ``N`` [-], broadcast against ``held_load``.

    Returns
    -------
    ndarray
        In the broadcast shape [-].
    """
    assert tr.hold is not None, "a hold drive"
    load, ratio = np.broadcast_arrays(np.abs(np.asarray(held_load, dtype=float)),
                                      np.asarray(ratio, dtype=float))
    if tr.hold.brake_torque is None:
        return np.full(load.shape, tr.locking_reserve)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(load == 0, np.inf,
                        tr.hold.brake_torque * tr.unit_ratio * ratio / load)


def sizing_cycle(tr: Transmission, cycle: DutyCycle) -> DutyCycle:
    """The cycle drive ``tr`` is sized for: ``cycle``, or its adjustment if it holds.

    Parameters
    ----------
    tr : Transmission
        The drive.
    cycle : DutyCycle
        The gait's duty cycle, which holds ``tr.coordinate``.
    """
    if tr.hold is None:
        return cycle
    k = cycle.coordinates.index(tr.coordinate)
    return adjustment_cycle(tr, float(np.abs(cycle.Q[:, k]).max()))


@dataclass(frozen=True)
class HoldingCheck:
    """How a hold drive holds its load, and with what reserve.

    Parameters
    ----------
    held_load : float
        The largest load held over the gait [N*m or N].
    means : str
        ``"brake"`` or ``"self-locking screw"``.
    reserve : float
        Holding capacity over the held load [-] (see the module).
    safety_factor : float
        The reserve required [-].
    detail : str
        The figures in words (for the report).
    """

    held_load: float
    means: str
    reserve: float
    safety_factor: float
    detail: str

    @property
    def holds(self) -> bool:
        """True when the reserve meets the safety factor."""
        return self.reserve >= self.safety_factor


def check_holding(tr: Transmission, held_load: float, ratio: float) -> HoldingCheck:
    """Check how a hold drive holds ``held_load`` at gear ratio ``ratio``.

    Parameters
    ----------
    tr : Transmission
        A drive with ``hold`` set.
    held_load : float
        The largest load held [N*m or N].
    ratio : float
        The chosen gear ratio ``N`` [-].

    Returns
    -------
    HoldingCheck
    """
    assert tr.hold is not None, "a hold drive"
    h, load = tr.hold, abs(held_load)
    if h.brake_torque is not None:
        shaft = load / (tr.unit_ratio * ratio)
        reserve = float(holding_reserve(tr, load, ratio))
        return HoldingCheck(load, "brake", reserve, h.safety_factor,
                            f"brake {h.brake_torque:.4g} N·m against {shaft:.4g} N·m on the "
                            f"motor shaft (reserve {reserve:.3g}, required "
                            f"{h.safety_factor:g})")
    assert tr.screw is not None and tr.screw.friction is not None and tr.lead is not None
    lam = lead_angle(tr.lead, tr.screw.diameter)
    reserve = float(holding_reserve(tr, load, ratio))
    return HoldingCheck(load, "self-locking screw", reserve, h.safety_factor,
                        f"lead angle {math.degrees(lam):.3g}° < friction angle "
                        f"{math.degrees(math.atan(tr.screw.friction)):.3g}° (reserve "
                        f"tan(phi)/tan(lam) = {reserve:.3g}, required {h.safety_factor:g}); "
                        f"the self-locking thread drives with efficiency "
                        f"{tr.efficiency:.3g} (it loses {1 - tr.efficiency:.0%} of the "
                        f"motor's work; back-driven {tr.back_efficiency:.3g} ≤ 0)")
