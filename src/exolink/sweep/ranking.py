"""The ranking of a sweep's designs: feasible on every motion, by the first objective."""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..errors import ArgumentError
from .spec import DesignSpace, SweepSpec

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["ranked", "ranked_columns"]


def ranked_columns(spec: SweepSpec | DesignSpace) -> list[str]:
    """The columns of the ranking: the objectives, then the other constrained columns.

    The objectives are ``rank`` and ``pareto``, the constrained columns those of
    ``[constraints] max`` and ``min``.
    """
    return list(dict.fromkeys([spec.rank, *spec.pareto, *spec.limits, *spec.minimums]))


def ranked(spec: SweepSpec | DesignSpace, frame: pd.DataFrame) -> pd.DataFrame:
    """The feasible designs, best first by the first objective (worst motion per design).

    A design is feasible when it is on every motion; its objective is the largest over
    the motions, and so is a ``max`` constraint's column; a ``min`` constraint's column
    (not an objective) is the smallest over the motions.

    Parameters
    ----------
    spec : SweepSpec or DesignSpace
    frame : pandas.DataFrame
        Rows of `evaluate_designs` (one per design and motion).

    Returns
    -------
    pandas.DataFrame
        One row per feasible design: ``design_key``, the parameters and
        `ranked_columns`, sorted by ``rank``.
    """
    columns = ranked_columns(spec)
    missing = [c for c in columns if c not in frame.columns]
    if missing:
        raise ArgumentError(f"{spec.source}: objectives: {', '.join(missing)} is not a "
                            "results column (docs/sweeps.md lists them)")
    objectives = set(dict.fromkeys([spec.rank, *spec.pareto, *spec.limits]))
    least = [c for c in columns if c not in objectives]
    params = [p.path for p in spec.parameters]
    grouped = frame.groupby("design_key", sort=False)
    worst = grouped[[c for c in columns if c in objectives]].max()
    if least:
        worst = worst.join(grouped[least].min())
    ok = grouped["feasible"].all()
    table = frame.drop_duplicates("design_key").set_index("design_key")[params]
    table = table.join(worst[columns])[ok.reindex(table.index).fillna(False).astype(bool)]
    return table.sort_values(spec.rank, kind="stable").reset_index()
