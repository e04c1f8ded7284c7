"""The events that end a simulation: a closing or over-stretched drive, gimbal lock.

Each event is a continuous function ``g(q)`` of the coordinates, positive while the
motion is admissible; a run stops where ``g`` falls to 0:

- ``closed``: ``xi_i`` reaches 0, the variable section of link ``i`` has closed (the
  rigid sections meet at ``B_i = C_i``);
- ``stroke``: ``xi_i`` reaches its stroke limit (the drive's largest length);
- ``gimbal_lock``: ``|sin alpha_i|`` falls to `GIMBAL_LOCK_SIN` at a spherical hinge
  ``A_{i-1}`` (i >= 2), where ``gamma_{i-1}`` and ``beta_i`` turn about the same axis
  and the mass matrix becomes singular.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from enum import StrEnum
from typing import TYPE_CHECKING

import numpy as np

from .checks import finite_number
from .errors import ArgumentError
from .model import Hinge
from .names import coordinate, is_length, link_of

if TYPE_CHECKING:
    from .model import Chain

__all__ = ["GIMBAL_LOCK_SIN", "Event", "EventKind", "chain_events"]

GIMBAL_LOCK_SIN = 1e-3
"""A run stops when ``|sin alpha_i|`` (i >= 2, spherical hinge) falls to this value:
``alpha_i`` within about 0.057 degrees of 0 or pi. There the mass matrix's condition
number has grown by about ``1 / GIMBAL_LOCK_SIN**2 = 1e6`` over an ordinary posture,
still well inside `exolink.forward.CONDITION_LIMIT`, so the stop comes before the
solve degrades."""


class EventKind(StrEnum):
    """What an `Event` watches (its values compare equal to the plain strings)."""

    CLOSED = "closed"
    """``xi_i`` reaches 0: the variable section of link ``i`` has closed."""
    STROKE = "stroke"
    """``xi_i`` reaches its stroke limit."""
    GIMBAL_LOCK = "gimbal_lock"
    """``|sin alpha_i|`` falls to `GIMBAL_LOCK_SIN` at a spherical hinge."""


@dataclass(frozen=True)
class Event:
    """One stopping condition.

    Attributes
    ----------
    kind : EventKind
        ``"closed"``, ``"stroke"`` or ``"gimbal_lock"`` (a string is turned into its
        member).
    coordinate : str
        The coordinate it watches.
    index : int
        That coordinate's position in ``chain.coordinates``.
    limit : float
        ``0`` for ``closed``, the stroke [m], or `GIMBAL_LOCK_SIN`.
    side : float
        For gimbal lock, the sign of ``sin alpha_i`` at the start: ``g = side sin alpha_i
        - limit`` changes sign even when a step carries ``alpha_i`` right through the
        lock (``|sin|`` would dip and rise again unseen between two steps).
    """

    kind: EventKind
    coordinate: str
    index: int
    limit: float
    side: float = 1.0

    def __post_init__(self) -> None:
        try:
            object.__setattr__(self, "kind", EventKind(self.kind))
        except ValueError:
            kinds = ", ".join(k.value for k in EventKind)
            raise ArgumentError(f"kind = {self.kind!r} (must be one of {kinds})") from None

    def value(self, q: np.ndarray) -> float:
        """``g(q)``: positive while admissible [m, or dimensionless for gimbal lock]."""
        x = q[self.index]
        match self.kind:
            case EventKind.CLOSED:
                return float(x)
            case EventKind.STROKE:
                return float(self.limit - x)
            case EventKind.GIMBAL_LOCK:
                return float(self.side * math.sin(x) - self.limit)

    def describe(self, t: float, q: np.ndarray) -> str:
        """The stop message at time ``t`` [s] and state ``q``."""
        i = link_of(self.coordinate)
        match self.kind:
            case EventKind.CLOSED:
                return (f"{self.coordinate} reached 0 at t = {t:.9g} s: the variable section "
                        f"of link {i} closed (the rigid sections meet)")
            case EventKind.STROKE:
                return (f"{self.coordinate} reached its stroke limit {self.limit!r} m at "
                        f"t = {t:.9g} s")
            case EventKind.GIMBAL_LOCK:
                return (f"{self.coordinate} = {q[self.index]:.9g} rad at t = {t:.9g} s: hinge "
                        f"A_{i - 1} reached gimbal lock (|sin {self.coordinate}| = "
                        f"{self.limit:g}); {coordinate('gamma', i)} and "
                        f"{coordinate('beta', i)} turn about one axis there")


def chain_events(chain: Chain, stroke: float | Mapping[str, float] | None = None,
                 q0: np.ndarray | None = None) -> list[Event]:
    """The events of ``chain``.

    Parameters
    ----------
    chain : Chain
    stroke : float or mapping or None
        Largest length of the drive sections [m]: one value for every free ``xi_i``,
        or ``{"xi_1": 0.12, ...}`` for some; None: no stroke limit.
    q0 : ndarray, shape (dof,), optional
        The initial coordinates, which fix the side of each gimbal lock watched.
    """
    coords = chain.coordinates
    free_xi = [c for c in coords if is_length(c)]
    if stroke is None:
        limits: dict[str, float] = {}
    elif isinstance(stroke, Mapping):
        unknown = [k for k in stroke if k not in free_xi]
        if unknown:
            raise ArgumentError(f"stroke: {', '.join(map(repr, unknown))} not a free length of the "
                             f"chain ({', '.join(free_xi) or 'none'})")
        limits = dict(stroke)
    else:
        limits = dict.fromkeys(free_xi, stroke)
    events = []
    for name, value in limits.items():
        if not finite_number(value, minimum=0, strict=True):
            raise ArgumentError(f"stroke[{name!r}] = {value!r} m (must be a finite number > 0)")
        events.append(Event(EventKind.STROKE, name, coords.index(name), float(value)))
    events += [Event(EventKind.CLOSED, c, coords.index(c), 0.0) for c in free_xi]
    for i in range(2, chain.n_links + 1):
        name = coordinate("alpha", i)
        if chain.hinge(i) == Hinge.SPHERICAL and name in coords:
            k = coords.index(name)
            side = 1.0 if q0 is None or math.sin(q0[k]) >= 0 else -1.0
            events.append(Event(EventKind.GIMBAL_LOCK, name, k, GIMBAL_LOCK_SIN, side))
    return events
