"""Drive sizing: from the synthesized torques and forces to motors and transmissions.

- `requirements`: what each drive must deliver over a duty cycle (load side);
- `transmissions`: gears, screws, racks and the drives file (TOML);
- `catalogue`: motor ratings (CSV);
- `selection`: feasible gear-ratio intervals in closed form, the RMS-optimal ratio,
  the ranking, and why a drive has no feasible motor;
- `report`: the files of ``exolink size``.

Conventions, schemas and formulas: ``docs/sizing.md``. The sizing math does not need
Matplotlib: `plot_torque_speed` and `write_sizing` load `report` (and Matplotlib) on
first use.
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .catalogue import Catalogue, read_catalogue
from .requirements import (
    DutyCycle,
    Requirements,
    Segment,
    duty_cycle,
    requirements,
    segment_from_controls,
    segment_from_table,
)
from .selection import DriveSelection, Option, select, select_all
from .transmissions import Transmission, read_drives

if TYPE_CHECKING:
    from .report import plot_torque_speed, write_sizing

__all__ = [
    "EXAMPLE_CATALOGUE", "EXAMPLE_DRIVES", "Catalogue", "DriveSelection", "DutyCycle",
    "Option", "Requirements", "Segment", "Transmission", "duty_cycle", "plot_torque_speed",
    "read_catalogue", "read_drives", "requirements", "segment_from_controls",
    "segment_from_table", "select", "select_all", "write_sizing",
]

EXAMPLE_DRIVES = Path(str(files("exolink") / "data" / "drives_article.toml"))
"""The example drives file for the article's seven coordinates (illustrative values)."""
EXAMPLE_CATALOGUE = Path(str(files("exolink") / "data" / "motors_example.csv"))
"""The example motor catalogue (illustrative rows)."""


def __getattr__(name: str) -> Any:
    """`plot_torque_speed` and `write_sizing`, imported on first use (they need Matplotlib)."""
    if name in ("plot_torque_speed", "write_sizing"):
        from . import report

        return getattr(report, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
