"""A sweep's human-comparable columns: per kg, % gait at the peaks, normative bands.

The sweep's form of what ``exolink synthesize`` writes for one trial (``docs/gait.md``,
`exolink.gait.outputs`), computed for all the designs of a batch at once from the
arrays the evaluation already has (``Q`` of shape (D, S, dof), the body masses (D,)):

- per kg: every force's ``peak_<F>_<u>`` and ``rms_<F>_<u>`` and the base reaction's
  peaks divided by the design's body mass, named by `exolink.names.per_kg`
  (``peak_M_beta_1_Nmkg`` [N*m/kg], ``rms_F_1_Nkg`` [N/kg]);
- along a gait cycle: ``peak_<F>_at_gait_pct``, the % gait of each force's peak (the
  first sample of the largest ``|Q|``, as synthesize's ``peaks``);
- with normative bands: per banded column (`exolink.gait.outputs.band_columns`: the named
  moments of a leg template, else the hinge torques, per kg with a body mass) the figures
  of `exolink.gait.normative.compare` (`compare_many`, every design at once): `BAND_STATS`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np

from ..gait.normative import band_columns, compare_many
from ..names import is_torque, per_kg

if TYPE_CHECKING:
    from ..gait.normative import NormativeBand
    from .spec import SampledMotion

__all__ = ["BAND_STATS", "PEAK_AT", "band_column", "band_values", "normative_columns",
           "peak_percent_columns", "per_kg_columns"]

#: The results column of each figure of `compare` (``{}``: the banded column, e.g.
#: ``knee_extensor_moment_Nmkg``): correlation [-], peak ratio [-], RMS difference (the
#: column's unit, its name ends with it) and the share of the band's samples within
#: mean +- SD [% of the cycle].
BAND_STATS = {"correlation": "band_correlation_{}", "peak_ratio": "band_peak_ratio_{}",
              "rms_difference": "band_rms_difference_{}",
              "within_band_percent": "band_within_pct_{}"}
#: The column of the % gait at a force's peak (``{}``: the force, e.g. ``M_beta_1``).
PEAK_AT = "peak_{}_at_gait_pct"


def band_column(stat: str, column: str) -> str:
    """The results column of figure ``stat`` (a key of `BAND_STATS`) for ``column``."""
    return BAND_STATS[stat].format(column)


def per_kg_columns(columns: Mapping[str, np.ndarray | list], masses: np.ndarray
                   ) -> dict[str, np.ndarray]:
    """Every force's peak and RMS and the reaction's peaks per kg of body mass.

    Parameters
    ----------
    columns : mapping of str to ndarray, each shape (D,)
        The results columns so far; those starting with ``peak_`` or ``rms_`` and
        ending in ``_Nm`` or ``_N`` are divided.
    masses : ndarray, shape (D,)
        Each design's body mass [kg].

    Returns
    -------
    dict of str to ndarray, shape (D,)
        ``<column>kg`` (`exolink.names.per_kg`) [N*m/kg, N/kg].
    """
    return {per_kg(name)[0]: np.asarray(values, dtype=float) / masses
            for name, values in columns.items()
            if name.startswith(("peak_", "rms_")) and name.endswith(("_Nm", "_N"))}


def peak_percent_columns(Q: np.ndarray, forces: Sequence[str], percent: np.ndarray
                         ) -> dict[str, np.ndarray]:
    """The % gait at which each force's ``|Q|`` peaks, per design.

    Parameters
    ----------
    Q : ndarray, shape (D, S, dof)
        Generalized forces [N*m, N]; a design with a value that is not finite gets NaN.
    forces : sequence of str
        The names of ``Q``'s last axis.
    percent : ndarray, shape (S,)
        % gait at the samples.

    Returns
    -------
    dict of str to ndarray, shape (D,)
        `PEAK_AT` columns [% gait].
    """
    finite = np.isfinite(Q).all(axis=(1, 2))
    at = percent[np.argmax(np.abs(np.where(finite[:, None, None], Q, 0.0)), axis=1)]
    at = np.where(finite[:, None], at, np.nan)                               # (D, dof)
    return {PEAK_AT.format(f): at[:, k] for k, f in enumerate(forces)}


def band_values(Q: np.ndarray, motion: SampledMotion, forces: Sequence[str],
                masses: np.ndarray | None) -> dict[str, np.ndarray]:
    """The curves a normative band may be compared with, per design.

    Parameters
    ----------
    Q : ndarray, shape (D, S, dof)
        Generalized forces in the base chain's coordinate order [N*m, N].
    motion : SampledMotion
        Its named moments' weights (``moment_weights``), when a leg template's.
    forces : sequence of str
        The names of ``Q``'s last axis.
    masses : ndarray of shape (D,) or None
        Body masses [kg]: the curves per kg.

    Returns
    -------
    dict of str to ndarray, shape (D, S)
        By the column names of `exolink.gait.outputs.band_columns`.
    """
    if motion.moment_weights is not None:
        base = np.einsum("snk,dsk->dsn", motion.moment_weights, Q)
    else:
        base = Q[:, :, [k for k, f in enumerate(forces) if is_torque(f)]]
    names = band_columns(motion.moments, forces, masses is not None)
    if masses is not None:
        base = base / masses[:, None, None]
    return {name: base[:, :, j] for j, name in enumerate(names)}


def normative_columns(Q: np.ndarray, motion: SampledMotion, forces: Sequence[str],
                      masses: np.ndarray | None, bands: Mapping[str, NormativeBand]
                      ) -> dict[str, np.ndarray]:
    """The figures of every band against each design's curve (`BAND_STATS` columns).

    Parameters
    ----------
    Q : ndarray, shape (D, S, dof)
        Generalized forces in the base chain's coordinate order [N*m, N].
    motion : SampledMotion
        A gait cycle (``percent``).
    forces : sequence of str
        The names of ``Q``'s last axis.
    masses : ndarray of shape (D,) or None
        Body masses [kg].
    bands : mapping of str to NormativeBand
        By the column they are compared with (`SweepSpec.bands`).

    Returns
    -------
    dict of str to ndarray, shape (D,)
        NaN where a figure is undefined (a flat curve), as None in synthesize's summary.
    """
    assert motion.percent is not None
    curves = band_values(Q, motion, forces, masses)
    out: dict[str, np.ndarray] = {}
    for column, band in bands.items():
        figures = compare_many(motion.percent, curves[column], band)
        for stat in BAND_STATS:
            out[band_column(stat, column)] = np.asarray(figures[stat], dtype=float)
    return out
