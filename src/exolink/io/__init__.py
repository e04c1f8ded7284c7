"""Generic file helpers: atomic output, UTF-8 text, CSV tables."""

from .atomic import atomic_path, atomic_write_text
from .tables import read_table, read_text, write_table

__all__ = ["atomic_path", "atomic_write_text", "read_table", "read_text", "write_table"]
