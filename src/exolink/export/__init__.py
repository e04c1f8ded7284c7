"""Exports for other engines: URDF, MJCF and the coordinate map, from one plan.

`plan` turns a `Chain` into the joints, bodies and limits every format shares, so the
formats cannot disagree; `crosscheck` loads the exports in Pinocchio and MuJoCo and
compares them with exolink's own kernels.
"""

from .coordmap import export_map
from .mjcf import to_mjcf
from .plan import ExportFormat
from .urdf import to_urdf

__all__ = ["ExportFormat", "export_map", "to_mjcf", "to_urdf"]
