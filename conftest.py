"""Collection of the doctests under ``src/exolink`` (``--doctest-modules`` in pyproject).

Importing a module for its doctests must not fail for want of an optional engine: the
compiled package imports numba at module level, so it is left out without numba.
``exolink.drives`` is a deprecated alias that warns when imported; it has no doctests.
"""

import importlib.util

collect_ignore = ["src/exolink/drives.py"]
if not importlib.util.find_spec("numba"):
    collect_ignore.append("src/exolink/compiled")
