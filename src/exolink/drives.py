"""Deprecated (one release): the inputs of a simulation are now `exolink.inputs`.

"Drive" names the hardware (the variable section, the transmission, the motor); the
force sources of a simulation are its *inputs*. This module re-exports them under
their old names, with a `DeprecationWarning` on import and on every old name used.
"""

from __future__ import annotations

import warnings
from typing import Any

from . import inputs as _inputs
from .inputs import TrackingController

_RENAMED = {"ControlsDrive": "ControlsInput", "Drive": "Input", "DriveSpec": "InputSpec",
            "make_drive": "make_input"}
"""Old name -> new name in `exolink.inputs`."""

__all__ = ["TrackingController", *_RENAMED]

warnings.warn("exolink.drives is deprecated; use exolink.inputs", DeprecationWarning,
              stacklevel=2)


def __getattr__(name: str) -> Any:
    """The old names, each with a `DeprecationWarning` naming its new one."""
    if name in _RENAMED:
        new = _RENAMED[name]
        warnings.warn(f"exolink.drives.{name} is deprecated; use exolink.inputs.{new}",
                      DeprecationWarning, stacklevel=2)
        return getattr(_inputs, new)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
