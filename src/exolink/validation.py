"""The former name of `exolink.checks`, kept only until ``dynamics``, ``forward``,
``kinematics`` and ``compiled`` (being rewritten elsewhere) import `exolink.checks`."""

from __future__ import annotations

from .checks import state_array, states

__all__ = ["state_array", "states"]
