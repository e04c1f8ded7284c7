"""Reading and writing files: atomic output, CSV tables, URDF/MJCF export."""

from .atomic import atomic_path, atomic_write_text
from .coordmap import export_map
from .mjcf import to_mjcf
from .urdf import to_urdf

__all__ = ["atomic_path", "atomic_write_text", "export_map", "to_mjcf", "to_urdf"]
