"""Checks at the door: array arguments named in every error."""

from __future__ import annotations

import numpy as np

__all__ = ["state_array", "states"]


def state_array(
    chain, name: str, value, *, width: int | None = None
) -> tuple[np.ndarray, tuple[int, ...]]:
    """A state argument as a float array of shape ``(N, width)`` and its leading shape.

    Parameters
    ----------
    chain : Chain
        Gives the expected width (``chain.dof``) unless ``width`` is given.
    name : str
        The argument's name, for error messages (``"q"``, ``"qd"``, ...).
    value : array_like, shape (..., width)

    Raises
    ------
    ValueError
        If the value is not numeric, has the wrong last axis, or is not finite.
    """
    width = chain.dof if width is None else width
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(
            f"{name} must be a numeric array of shape (..., {width}), got {value!r}"
        ) from None
    if arr.ndim == 0 or arr.shape[-1] != width:
        names = ", ".join(chain.coordinates) if width == chain.dof else f"{width} values"
        raise ValueError(
            f"{name} has shape {arr.shape}; its last axis must have {width} entries ({names})"
        )
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        which = f" ({chain.coordinates[bad[-1]]})" if width == chain.dof else ""
        raise ValueError(
            f"{name} is not finite at index {tuple(int(i) for i in bad)}{which}: "
            f"{float(arr[tuple(bad)])!r}"
        )
    lead = arr.shape[:-1]
    return arr.reshape(-1, width), lead


def states(chain, **named) -> tuple[list[np.ndarray], tuple[int, ...]]:
    """Several state arguments, checked, broadcast over their leading axes, flattened.

    Returns the arrays in the order given, each of shape ``(N, dof)``, and the common
    leading shape (so that results can be reshaped to ``lead + (...)``).
    """
    arrays, leads = [], []
    for name, value in named.items():
        arr, lead = state_array(chain, name, value)
        arrays.append(arr.reshape(lead + (arr.shape[-1],)))
        leads.append(lead)
    try:
        lead = np.broadcast_shapes(*leads)
    except ValueError:
        desc = ", ".join(f"{k}: {v}" for k, v in zip(named, leads, strict=True))
        raise ValueError(
            f"state arguments have leading (sample) shapes that do not broadcast: {desc}"
        ) from None
    flat = [np.broadcast_to(a, lead + a.shape[-1:]).reshape(-1, a.shape[-1]) for a in arrays]
    return flat, lead
