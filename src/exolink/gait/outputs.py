"""Human-comparable outputs of a synthesis: % gait, per-kg values, named moments, bands.

`write_gait_outputs` adds to a synthesis run's folder (``docs/gait.md``):

- ``gait.csv``: ``t`` [s], ``gait_percent`` [%] when the motion is a gait cycle, the named
  joint moments of a leg template (`exolink.gait.clinical.joint_moments`,
  ``knee_extensor_moment_Nm`` ...) and, with a body mass, every generalized force, named
  moment and base reaction column divided by it (`exolink.names.per_kg`: ``_Nmkg``
  [N*m/kg], ``_Nkg`` [N/kg]);
- ``moments.png``: the named moments (or the hinge torques of another chain) over % gait
  (or time), per kg with a body mass, each over its normative band (mean +- SD) when
  one is given for that column;

and returns the ``gait`` entry of ``summary.json``: the axis, the body mass, the units
of the table's columns, and per band compared its correlation, ratio of peaks, RMS
difference and share within the band (`exolink.gait.normative.compare`), with the band's
values (for the HTML report, which reads only the output folder).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.figure import Figure

from ..checks import plain_repr
from ..errors import ArgumentError
from ..io.tables import write_table
from ..names import GAIT_PERCENT, REACTION_COLUMNS, is_torque, per_kg, tex_label
from ..plots import save_figure
from .anthropometry import BODY_MASS_RANGE_KG
from .normative import NormativeBand, band_columns, compare

if TYPE_CHECKING:
    from ..model import Chain
    from ..synthesis import Controls

__all__ = ["check_body_mass", "gait_columns", "write_gait_outputs"]


def check_body_mass(body_mass_kg: float, source: str = "body mass") -> float:
    """The body mass if plausible, within `BODY_MASS_RANGE_KG` (10-300 kg) [kg].

    Parameters
    ----------
    body_mass_kg : float
        The wearer's body mass [kg].
    source : str
        Starts the message (``--body-mass``).

    Raises
    ------
    ArgumentError
        A mass that is not a finite number within the range (0 and below included).
    """
    low, high = BODY_MASS_RANGE_KG
    if not (np.isfinite(body_mass_kg) and low <= body_mass_kg <= high):
        raise ArgumentError(f"{source} = {plain_repr(body_mass_kg)} kg is not a plausible body "
                            "mass "
                            f"({low:g} to {high:g} kg)")
    return float(body_mass_kg)


def gait_columns(chain: Chain, controls: Controls, *, percent: np.ndarray | None = None,
                 body_mass_kg: float | None = None, side: str = "right"
                 ) -> dict[str, tuple[np.ndarray, str]]:
    """The columns of ``gait.csv`` with their units (module docstring).

    Parameters
    ----------
    chain : Chain
        The model; a leg template gets its named joint moments.
    controls : Controls
        The synthesized controls.
    percent : ndarray, shape (N,), optional
        % gait at ``controls.t``.
    body_mass_kg : float, optional
        For the per-kg columns [kg].
    side : {"right", "left"}
        The leg, for the named moments.

    Returns
    -------
    dict of str to (ndarray of shape (N,), str)
        Column -> (values, unit), in the table's order.
    """
    from .clinical import joint_moments, layout_of

    out: dict[str, tuple[np.ndarray, str]] = {"t": (controls.t, "s")}
    if percent is not None:
        out[GAIT_PERCENT] = (np.asarray(percent, dtype=float), "%")
    named: dict[str, np.ndarray] = {}
    try:
        layout_of(chain)
    except ArgumentError:
        pass  # not a leg template: no named moments
    else:
        named = joint_moments(chain, controls.q, controls.Q, side=side)
    out.update({k: (v, "N*m") for k, v in named.items()})
    if body_mass_kg is not None:
        values = {f: controls.Q[:, k] for k, f in enumerate(controls.forces)}
        values.update(named)
        if controls.reaction is not None:
            values.update(zip(REACTION_COLUMNS, controls.reaction.T, strict=True))
        for name, v in values.items():
            column, unit = per_kg(name)
            out[column] = (v / body_mass_kg, unit)
    return out


def _curves(columns: Mapping[str, tuple[np.ndarray, str]], controls: Controls,
            per_kg_values: bool) -> list[str]:
    """The columns ``moments.png`` shows: named moments, else the hinge torques."""
    return band_columns([c for c in columns if c.endswith("_moment_Nm")], controls.forces,
                        per_kg_values)


def write_gait_outputs(folder: Path, chain: Chain, controls: Controls, *,
                       percent: np.ndarray | None = None, body_mass_kg: float | None = None,
                       side: str = "right", bands: Mapping[str, NormativeBand] | None = None,
                       title: str = "") -> dict[str, object]:
    """Write ``gait.csv`` and ``moments.png`` into ``folder``; the summary's ``gait`` entry.

    Parameters
    ----------
    folder : Path
        An existing folder (the run's).
    chain : Chain
        The model.
    controls : Controls
        The synthesized controls.
    percent : ndarray, shape (N,), optional
        % gait at ``controls.t`` (a gait cycle); None: the axis is time.
    body_mass_kg : float, optional
        Per-kg columns and plots [kg].
    side : {"right", "left"}
        The leg (named moments).
    bands : mapping of str to NormativeBand, optional
        Normative bands by column; those of a plotted column are drawn and compared
        (needs ``percent``).
    title : str
        Prefix of the figure's title.

    Returns
    -------
    dict
        ``{"axis", "body_mass_kg", "table", "units", "peaks", "normative",
        "normative_unused"}``: ``peaks`` per column of the table but ``t`` and
        ``gait_percent`` its largest ``|value|`` and where (``at``, in the axis' unit);
        ``normative`` per compared column `exolink.gait.normative.compare`'s figures, the
        band's file (``source``) and the band itself (``band``: ``percent`` [%],
        ``mean``, ``sd`` in the column's unit; the report draws it); ``normative_unused``
        the bands that match no plotted column.

    Raises
    ------
    ArgumentError
        Bands without a gait cycle (``percent`` None).
    """
    if bands and percent is None:
        raise ArgumentError("normative bands are by % gait, but the motion is not a gait "
                            "cycle (a C3D --cycle N, or --gait-cycle for a motion that spans one)")
    columns = gait_columns(chain, controls, percent=percent, body_mass_kg=body_mass_kg,
                           side=side)
    names = list(columns)
    write_table(folder / "gait.csv", names, np.column_stack([columns[c][0] for c in names]))
    x = controls.t if percent is None else np.asarray(percent, dtype=float)
    axis = "t" if percent is None else GAIT_PERCENT
    curves = _curves(columns, controls, body_mass_kg is not None)
    bands = dict(bands or {})
    normative: dict[str, object] = {}
    fig = Figure(figsize=(7.5, 2.2 * len(curves) + 0.6), layout="constrained")
    axes = fig.subplots(len(curves), 1, sharex=True, squeeze=False)[:, 0]
    for ax, name in zip(axes, curves, strict=True):
        values, unit = columns[name]
        band = bands.get(name)
        if band is not None:
            ax.fill_between(band.percent, band.mean - band.sd, band.mean + band.sd,
                            color="0.85", label="normative mean ± SD")
            ax.plot(band.percent, band.mean, color="0.5", lw=1.0)
            normative[name] = {**compare(x, values, band), "source": band.source,
                               "band": {"percent": band.percent.tolist(),
                                        "mean": band.mean.tolist(), "sd": band.sd.tolist()}}
        ax.plot(x, values, color="C0", lw=1.6, label=name)
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.set_ylabel(f"{tex_label(name) if is_torque(name) else name.split('_moment')[0]}"
                      f" [{unit.replace('*', '·')}]")
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize="small")
    axes[-1].set_xlabel("gait cycle [%]" if percent is not None else "time t [s]")
    axes[-1].set_xlim(x[0], x[-1])
    fig.suptitle(f"{title}: joint moments" if title else "Joint moments")
    save_figure(fig, folder / "moments.png")
    peaks = {}
    for name in names[2 if percent is not None else 1:]:
        values = columns[name][0]
        k = int(np.argmax(np.abs(values)))
        peaks[name] = {"peak": float(abs(values[k])), "at": float(x[k])}
    return {
        "axis": axis,
        "body_mass_kg": body_mass_kg,
        "table": "gait.csv",
        "units": {c: u for c, (_, u) in columns.items()},
        "peaks": peaks,
        "normative": normative,
        "normative_unused": sorted(set(bands) - set(normative)),
    }
