"""Collection of the doctests under ``src/exolink`` (``--doctest-modules`` in pyproject).

Importing a module for its doctests must not fail for want of an optional engine: the
compiled package imports numba at module level, so it is left out without numba.
"""

import importlib.util

collect_ignore = [] if importlib.util.find_spec("numba") else ["src/exolink/compiled"]
