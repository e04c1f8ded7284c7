"""The numbers of a chain for the symbolic parameters of `exolink.symbolic.derive`."""

from __future__ import annotations

from typing import TYPE_CHECKING

import sympy as sp

from ..errors import ArgumentError
from .symbols import parameter

if TYPE_CHECKING:
    from ..model import Chain

__all__ = ["parameter_values"]


def parameter_values(chain: Chain) -> dict[sp.Symbol, float]:
    """The chain's numbers for the symbols of `derive` with an integer ``n``.

    Only for a chain of plain sections (no attachments) with every coordinate free;
    otherwise derive from the chain itself (``derive(chain)``).

    Parameters
    ----------
    chain : Chain
        A chain of plain sections, every coordinate free.

    Returns
    -------
    dict of sympy.Symbol to float
        Each section's length [m], mass [kg], inertias [kg*m^2] and centre of mass [m],
        and ``g`` [m/s^2].

    Raises
    ------
    ArgumentError
        If the chain has attachments or locked coordinates.
    """
    if chain.locked:
        raise ArgumentError(
            f"chain has locked coordinates {sorted(chain.locked)}: use derive(chain)")
    values: dict[sp.Symbol, float] = {}
    for i, link in enumerate(chain.links, start=1):
        if link.attachments:
            raise ArgumentError(f"link {i} has attachments: use derive(chain)")
        for j, s in ((1, link.proximal), (2, link.distal)):
            for kind, x in zip("lmIJc", (s.length, s.mass, s.inertia, s.axial_inertia,
                                          s.com_distance), strict=True):
                values[parameter(kind, i, j)] = float(x)
    values[sp.Symbol("g")] = float(chain.g)
    return values
