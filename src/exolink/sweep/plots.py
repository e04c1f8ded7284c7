"""Plots of a sweep: the Pareto front of two objectives, parallel coordinates (PNG).

The front is drawn as a staircase (`staircase`), as the HTML report draws it.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

import numpy as np

from .ranking import direction, ranked
from .spec import CATALOGUE, DesignSpace, SweepSpec

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.figure import Figure

__all__ = ["axis_label", "pareto_figure", "pareto_front", "plot_parallel", "plot_pareto",
           "staircase"]


def pareto_front(x: np.ndarray, y: np.ndarray,
                 maximize: tuple[bool, bool] = (False, False)) -> np.ndarray:
    """Indices of the points not dominated, ``x`` and ``y`` each minimized or maximized.

    Parameters
    ----------
    x, y : ndarray, shape (K,)
        The two objectives, in any units; a point with a NaN or an infinite value is on
        no front (it cannot be drawn: a brake's holding reserve with no load is inf).
        Points equal to a point of the front are on it too (none dominates the other).
    maximize : tuple of bool, optional
        Whether ``x`` and ``y`` are maximized (default both minimized).

    Returns
    -------
    ndarray of int
        The front, best ``x`` first (increasing ``x``, decreasing when maximized).

    Examples
    --------
    >>> pareto_front(np.array([1.0, 2.0, 3.0, 2.5]), np.array([3.0, 1.0, 0.5, 2.0])).tolist()
    [0, 1, 2]
    >>> pareto_front(np.array([1.0, 2.0, 3.0, 2.5]), np.array([3.0, 1.0, 0.5, 2.0]),
    ...              maximize=(True, False)).tolist()
    [2]
    >>> pareto_front(np.array([1.0, 2.0, 2.0, np.inf]), np.array([3.0, 1.0, 1.0, 0.0])).tolist()
    [0, 1, 2]
    """
    x = -x if maximize[0] else x
    y = -y if maximize[1] else y
    order = np.lexsort((y, x))
    front: list[int] = []
    best = np.inf
    for j in order:
        if not (np.isfinite(x[j]) and np.isfinite(y[j])):
            continue
        if y[j] < best or (front and x[j] == x[front[-1]] and y[j] == y[front[-1]]):
            front.append(int(j))
            best = y[j]
    return np.array(front, dtype=int)


def staircase(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The vertices of the line drawn through a front's points: a step between each two.

    From each point across at its ``y`` to the next point's ``x``, then to that point
    (Plotly's line shape ``"hv"``, Matplotlib's ``steps-post``): the edge of what the
    front dominates, with no trade-off between two designs drawn as if a design had it.
    The PNG (`plot_pareto`) and the HTML report (`exolink.report.sweep_page`) both draw
    these vertices.

    Parameters
    ----------
    x, y : ndarray, shape (K,)
        The front's points in its order (`pareto_front`), in their units.

    Returns
    -------
    x, y : ndarray, shape (2K - 1,)
        The vertices (none for no point).

    Examples
    --------
    >>> [v.tolist() for v in staircase(np.array([1.0, 2.0, 3.0]), np.array([3.0, 1.0, 0.5]))]
    [[1.0, 2.0, 2.0, 3.0, 3.0], [3.0, 3.0, 1.0, 1.0, 0.5]]
    """
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if not len(x):
        return x.copy(), y.copy()
    return (np.concatenate([x[:1], np.repeat(x[1:], 2)]),
            np.concatenate([np.repeat(y[:-1], 2), y[-1:]]))


def axis_label(spec: SweepSpec | DesignSpace, column: str) -> str:
    """A column's axis label: an objective's with its direction (``"x (maximized)"``)."""
    sense = direction(spec, column)
    return column if sense is None else f"{column} ({sense})"


def pareto_figure(spec: SweepSpec | DesignSpace, frame: pd.DataFrame) -> Figure:
    """The feasible designs in the plane of ``spec.pareto``, their front's staircase.

    Parameters
    ----------
    spec : SweepSpec or DesignSpace
    frame : pandas.DataFrame
        The sweep's rows.

    Returns
    -------
    matplotlib.figure.Figure
        Its axes' first line is the front's `staircase`, the second its designs.
    """
    import matplotlib.pyplot as plt

    table = ranked(spec, frame)
    a, b = spec.pareto
    fig, ax = plt.subplots(figsize=(6, 4.5))
    if len(table):
        x, y = table[a].to_numpy(float), table[b].to_numpy(float)
        front = pareto_front(x, y, (spec.maximized(a), spec.maximized(b)))
        ax.plot(*staircase(x[front], y[front]), "-", color="C3", label="Pareto front")
        ax.plot(x[front], y[front], "o", color="C3")
        ax.scatter(x, y, s=12, color="0.6", label="feasible designs")
        ax.legend()
    else:
        ax.text(0.5, 0.5, "no feasible design", ha="center", transform=ax.transAxes)
    ax.set_xlabel(axis_label(spec, a))
    ax.set_ylabel(axis_label(spec, b))
    ax.set_title("Pareto front (worst motion per design)")
    fig.tight_layout()
    return fig


def plot_pareto(spec: SweepSpec | DesignSpace, frame: pd.DataFrame,
                path: str | os.PathLike) -> None:
    """`pareto_figure` as a PNG file ``path``.

    Parameters
    ----------
    spec : SweepSpec or DesignSpace
    frame : pandas.DataFrame
        The sweep's rows.
    path : str or path-like
        The PNG file.
    """
    import matplotlib.pyplot as plt

    fig = pareto_figure(spec, frame)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_parallel(spec: SweepSpec | DesignSpace, frame: pd.DataFrame,
                  path: str | os.PathLike) -> None:
    """Parallel coordinates: every parameter and objective of the feasible designs (PNG).

    Each axis is scaled to [0, 1] between its smallest and largest value (printed at
    its ends, in the column's unit; a choice among names, such as the catalogue, by
    its position in the parameter's values, the first and last names printed); lines
    are coloured by the first objective (dark: the best); objectives' names carry their
    direction.

    Parameters
    ----------
    spec : SweepSpec or DesignSpace
    frame : pandas.DataFrame
        The sweep's rows.
    path : str or path-like
        The PNG file.
    """
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection

    table = ranked(spec, frame)
    objectives = list(dict.fromkeys([spec.rank, *spec.pareto]))
    names = [p.path for p in spec.parameters] + objectives
    fig, ax = plt.subplots(figsize=(max(6.0, 1.6 * len(names)), 4.5))
    choices = {p.path: list(p.values) for p in spec.parameters if p.path == CATALOGUE}
    if len(table):
        values = np.column_stack([
            table[n].map(choices[n].index).to_numpy(float) if n in choices
            else table[n].to_numpy(float) for n in names])
        lo, hi = values.min(axis=0), values.max(axis=0)
        if choices:  # a choice's axis spans all its values
            for n, options in choices.items():
                k = names.index(n)
                lo[k], hi[k] = 0.0, len(options) - 1.0
        scaled = (values - lo) / np.where(hi > lo, hi - lo, 1.0)
        rank = scaled[:, names.index(spec.rank)]
        if spec.maximized(spec.rank):  # dark: the best, the largest
            rank = 1.0 - rank
        x = np.broadcast_to(np.arange(len(names), dtype=float), scaled.shape)
        ax.add_collection(LineCollection(list(np.stack([x, scaled], axis=-1)),
                                         colors=plt.get_cmap("viridis")(rank), alpha=0.4,
                                         linewidths=0.8))
        ax.autoscale_view()
        for k, n in enumerate(names):
            low, high = ((choices[n][0], choices[n][-1]) if n in choices
                         else (f"{lo[k]:.4g}", f"{hi[k]:.4g}"))
            ax.text(k, -0.06, low, ha="center", va="top", fontsize=7)
            ax.text(k, 1.04, high, ha="center", va="bottom", fontsize=7)
    ax.set_xticks(range(len(names)), [axis_label(spec, n) for n in names], rotation=20,
                  ha="right", fontsize=8)
    ax.set_yticks([])
    ax.set_ylim(-0.15, 1.15)
    ax.set_title(f"feasible designs, coloured by {axis_label(spec, spec.rank)} (dark: best)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
