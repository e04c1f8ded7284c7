"""Prescribed motions: trajectories ``q(t)`` with exact ``q'(t)`` and ``q''(t)``.

- `Trajectory` (``base``): the interface every motion implements.
- `AnalyticMotion` (``analytic``): expressions of ``t``, differentiated by SymPy,
  parsed by the whitelist parser of ``expression``.
- `SampledMotion` (``sampled``): samples fitted with splines; `read_samples` reads a CSV.
- `load_motion` (``files``): a motion file (TOML or CSV, ``docs/motion-files.md``).
- `gait_cycle` (``cycle``): resampling to percentages of the cycle.

The submodules that need SymPy or SciPy are imported on first use.
"""

from importlib import import_module

from .base import Trajectory

__all__ = ["AnalyticMotion", "CycleSamples", "ExpressionError", "SampledMotion", "Trajectory",
           "gait_cycle", "load_motion", "parse_expression", "read_samples"]

_LAZY = {
    "AnalyticMotion": "analytic",
    "CycleSamples": "cycle",
    "ExpressionError": "expression",
    "SampledMotion": "sampled",
    "gait_cycle": "cycle",
    "load_motion": "files",
    "parse_expression": "expression",
    "read_samples": "sampled",
}


def __getattr__(name: str):
    if name in _LAZY:
        return getattr(import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
