"""The ranking of a sweep's designs: feasible on every motion, by the first objective."""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..errors import ArgumentError
from .spec import DesignSpace, SweepSpec

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["ranked"]


def ranked(spec: SweepSpec | DesignSpace, frame: pd.DataFrame) -> pd.DataFrame:
    """The feasible designs, best first by the first objective (worst motion per design).

    A design is feasible when it is on every motion; its objective is the largest over
    the motions.

    Parameters
    ----------
    spec : SweepSpec or DesignSpace
    frame : pandas.DataFrame
        Rows of `evaluate_designs` (one per design and motion).

    Returns
    -------
    pandas.DataFrame
        One row per feasible design: ``design_key``, the parameters and the objectives
        (``rank`` and ``pareto``), sorted by ``rank``.
    """
    objectives = list(dict.fromkeys([spec.rank, *spec.pareto]))
    missing = [c for c in objectives if c not in frame.columns]
    if missing:
        raise ArgumentError(f"{spec.source}: objectives: {', '.join(missing)} is not a "
                            "results column (docs/sweeps.md lists them)")
    params = [p.path for p in spec.parameters]
    grouped = frame.groupby("design_key", sort=False)
    worst = grouped[objectives].max()
    ok = grouped["feasible"].all()
    table = frame.drop_duplicates("design_key").set_index("design_key")[params]
    table = table.join(worst)[ok.reindex(table.index).fillna(False).astype(bool)]
    return table.sort_values(spec.rank, kind="stable").reset_index()
