"""The ranking of a sweep's designs: feasible on every motion, by the first objective.

An objective is minimized, or maximized when ``[objectives] maximize`` names it; a
design's worst motion is the largest over the motions for a minimized objective and the
smallest for a maximized one (`worst_by_design`).
"""

from __future__ import annotations

from collections.abc import Collection, Sequence
from typing import TYPE_CHECKING

import numpy as np

from .spec import DesignSpace, SweepSpec

if TYPE_CHECKING:
    import pandas as pd
    from pandas.core.groupby import DataFrameGroupBy

__all__ = ["direction", "ranked", "ranked_columns", "with_ranked_columns",
           "worst_by_design"]


def ranked_columns(spec: SweepSpec | DesignSpace) -> list[str]:
    """The columns of the ranking: the objectives, then the other constrained columns.

    The objectives are ``rank`` and ``pareto``, the constrained columns those of
    ``[constraints] max`` and ``min``.
    """
    return list(dict.fromkeys([spec.rank, *spec.pareto, *spec.limits, *spec.minimums]))


def with_ranked_columns(spec: SweepSpec | DesignSpace, frame: pd.DataFrame) -> pd.DataFrame:
    """``frame`` with every `ranked_columns` column, NaN where it has none.

    `exolink.sweep.run.run_sweep` refuses a spec whose objectives or constraints are
    not results columns (`exolink.sweep.evaluate.check_columns`), and
    `exolink.sweep.dataset.read_dataset` a part of valid designs without them; rows of
    invalid designs only have no results columns (a sweep whose
    every design is refused is ranked and reported: no design is feasible).
    """
    missing = [c for c in ranked_columns(spec) if c not in frame.columns]
    return frame.assign(**dict.fromkeys(missing, np.nan)) if missing else frame


def direction(spec: SweepSpec | DesignSpace, column: str) -> str | None:
    """How ``column`` is judged: ``"maximized"`` or ``"minimized"``, an objective's direction.

    None for a column that is not an objective (``rank`` or ``pareto``): neither larger
    nor smaller is better (a constraint bounds its column, it does not order it).
    """
    if column not in (spec.rank, *spec.pareto):
        return None
    return "maximized" if spec.maximized(column) else "minimized"


def worst_by_design(grouped: DataFrameGroupBy, columns: Sequence[str], least: Collection[str],
                    min_count: int = 0) -> pd.DataFrame:
    """Each design's worst motion per column: the smallest for ``least``, else the largest.

    Parameters
    ----------
    grouped : pandas.core.groupby.DataFrameGroupBy
        The rows grouped by ``design_key``.
    columns : sequence of str
        The columns, in the order returned.
    least : collection of str
        The columns whose worst is their smallest (maximized objectives, ``min``
        constraints).
    min_count : int, optional
        A design with fewer non-NaN values has NaN (``pandas`` ``min_count``).

    Returns
    -------
    pandas.DataFrame
        One row per design (indexed by ``design_key``), ``columns`` in their units.
    """
    import pandas as pd

    largest = [c for c in columns if c not in least]
    smallest = [c for c in columns if c in least]
    return pd.concat([grouped[largest].max(min_count=min_count),
                      grouped[smallest].min(min_count=min_count)], axis=1)[list(columns)]


def ranked(spec: SweepSpec | DesignSpace, frame: pd.DataFrame) -> pd.DataFrame:
    """The feasible designs, best first by the first objective (worst motion per design).

    A design is feasible when it is on every motion; its objective is the largest over
    the motions (the smallest for a maximized objective), and so is a ``max``
    constraint's column; a ``min`` constraint's column (not an objective) is the
    smallest over the motions.

    Parameters
    ----------
    spec : SweepSpec or DesignSpace
    frame : pandas.DataFrame
        Rows of `evaluate_designs` (one per design and motion).

    Returns
    -------
    pandas.DataFrame
        One row per feasible design: ``design_key``, the parameters and
        `ranked_columns`, sorted by ``rank`` (decreasing when it is maximized; ties in
        design order).
    """
    columns = ranked_columns(spec)
    frame = with_ranked_columns(spec, frame)
    objectives = set(dict.fromkeys([spec.rank, *spec.pareto, *spec.limits]))
    least = {c for c in columns if c not in objectives or spec.maximized(c)}
    params = [p.path for p in spec.parameters]
    grouped = frame.groupby("design_key", sort=False)
    worst = worst_by_design(grouped, columns, least)
    ok = grouped["feasible"].all()
    table = frame.drop_duplicates("design_key").set_index("design_key")[params]
    table = table.join(worst)[ok.reindex(table.index).fillna(False).astype(bool)]
    return table.sort_values(spec.rank, ascending=not spec.maximized(spec.rank),
                             kind="stable").reset_index()
