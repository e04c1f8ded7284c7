"""Reading and writing files: atomic output, CSV tables."""

from .atomic import atomic_path, atomic_write_text

__all__ = ["atomic_path", "atomic_write_text"]
