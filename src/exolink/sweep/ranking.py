"""The ranking of a sweep's designs: feasible on every motion, by the first objective.

An objective is minimized, or maximized when ``[objectives] maximize`` names it; a
design's worst motion is the largest over the motions for a minimized objective and the
smallest for a maximized one (`worst_by_design`, `worst_is_least`: the one aggregation
of a design's motions, for the ranking and for the report's page; a NaN motion, "not
applicable", is left out).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ArgumentError
from .spec import DesignSpace, SweepSpec

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["direction", "ranked", "ranked_columns", "with_ranked_columns",
           "worst_by_design", "worst_is_least"]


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

    Raises
    ------
    ArgumentError
        A column missing from a frame that has valid designs (a caller's own frame, or
        a spec that names a column its sweep does not give).
    """
    missing = [c for c in ranked_columns(spec) if c not in frame.columns]
    if missing and "valid" in frame.columns and frame["valid"].astype(bool).any():
        raise ArgumentError(f"{spec.source}: objectives: {', '.join(missing)} is not a "
                            "results column (docs/sweeps.md lists them)")
    return frame.assign(**dict.fromkeys(missing, np.nan)) if missing else frame


def direction(spec: SweepSpec | DesignSpace, column: str) -> str | None:
    """How ``column`` is judged: ``"maximized"`` or ``"minimized"``, an objective's direction.

    None for a column that is not an objective (``rank`` or ``pareto``): neither larger
    nor smaller is better (a constraint bounds its column, it does not order it).
    """
    if column not in (spec.rank, *spec.pareto):
        return None
    return "maximized" if spec.maximized(column) else "minimized"


def worst_is_least(spec: SweepSpec | DesignSpace, column: str) -> bool:
    """Whether a design's worst motion for ``column`` is its smallest value, else its largest.

    The smallest for a maximized objective, and for a ``[constraints] min`` column that
    is neither a minimized objective nor a ``max`` column; the largest for every other
    column (a minimized objective, a ``max`` column, a column the spec does not name).
    """
    if spec.maximized(column):
        return True
    return column in spec.minimums and column not in (spec.rank, *spec.pareto, *spec.limits)


def worst_by_design(spec: SweepSpec | DesignSpace, frame: pd.DataFrame,
                    columns: Sequence[str]) -> pd.DataFrame:
    """Each design's worst motion per column (`worst_is_least`), NaN motions left out.

    The one aggregation of a design's motions: `ranked` (``ranked.csv``, the PNGs) and
    the report's page (`exolink.report.sweep_page`) both take it. A NaN is "not
    applicable" on that motion (a ``_at_gait_pct`` column on a motion that is no gait
    cycle, a motor's column where a drive has none) and is passed over; a design NaN on
    every motion is NaN (on no front).

    Parameters
    ----------
    spec : SweepSpec or DesignSpace
    frame : pandas.DataFrame
        Rows of `evaluate_designs` (one per design and motion), with ``columns``.
    columns : sequence of str
        The columns, in the order returned.

    Returns
    -------
    pandas.DataFrame
        One row per design (indexed by ``design_key``, in the order of the designs'
        first rows), ``columns`` in their units.
    """
    import pandas as pd

    grouped = frame.groupby("design_key", sort=False)
    smallest = [c for c in columns if worst_is_least(spec, c)]
    largest = [c for c in columns if c not in smallest]
    return pd.concat([grouped[largest].max(), grouped[smallest].min()],
                     axis=1)[list(columns)]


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
    frame = with_ranked_columns(spec, frame)
    params = [p.path for p in spec.parameters]
    worst = worst_by_design(spec, frame, ranked_columns(spec))
    ok = frame.groupby("design_key", sort=False)["feasible"].all()
    table = frame.drop_duplicates("design_key").set_index("design_key")[params]
    table = table.join(worst)[ok.reindex(table.index).fillna(False).astype(bool)]
    return table.sort_values(spec.rank, ascending=not spec.maximized(spec.rank),
                             kind="stable").reset_index()
