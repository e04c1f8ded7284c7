"""The report page of a design sweep: its case, ranking, Pareto front and parallel axes.

`sweep_report_html` makes one self-contained page (`exolink.report.page.page_html`:
inline Plotly, no request) of a checked sweep dataset (`exolink.sweep.dataset`): the
case (the spec's text, versions, counts, motions), the ranked table of the best feasible
designs, an interactive Pareto plot (two menus choose its axes among the per-design
numeric columns; the front of every pair of the spec's objectives is computed here, by
the functions that draw ``pareto.png``: `exolink.sweep.plots.pareto_front` and
`~exolink.sweep.plots.staircase`, and drawn by ``data/sweep.js``), a parallel
coordinates plot of parameters and objectives with brushing, coloured by the rank
objective, why designs are not feasible, and the invalid designs grouped by reason.

Every design is judged by its worst motion: an objective is the largest over the
motions, the smallest when it is maximized (``[objectives] maximize``), a design
feasible when it is on every motion, each column's value computed by the function
`exolink.sweep.ranking.ranked` takes (`~exolink.sweep.ranking.worst_by_design`: a NaN
motion, "not applicable", is left out; NaN on every motion, the design has none).
Only the spec's objectives (``rank``, ``pareto``) have a direction, minimized or
maximized (`exolink.sweep.ranking.direction`): the menus, axis titles and notes say
which; another column has none (a front needs one: none is drawn for a pair with such a
column).
"""

from __future__ import annotations

import base64
import re
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from .._version import __version__
from ..names import is_length, is_torque
from ..sweep.plots import pareto_front, staircase
from ..sweep.ranking import (
    direction,
    ranked,
    ranked_columns,
    with_ranked_columns,
    worst_by_design,
)
from ..sweep.spec import DesignSpace, design_key
from .page import escape, html_table, number, page_html

if TYPE_CHECKING:
    import pandas as pd

    from ..sweep.dataset import SweepDataset

__all__ = ["MAX_CLOUD", "MAX_LINES", "TOP", "column_label", "design_table", "objective_columns",
           "packed", "sweep_report_html"]

#: Designs in the ranked table of the page (``ranked.csv`` holds them all).
TOP = 20
#: The most designs that are not feasible drawn in the Pareto plot's grey cloud (evenly
#: spaced in design order): every feasible design is drawn, so the front is exact.
MAX_CLOUD = 10000
#: The most feasible designs drawn as lines of the parallel coordinates (evenly spaced in
#: the ranking, the best and the worst kept): WebGL lines cost about 1.4 s per thousand
#: in a headless Chromium without a GPU on a loaded machine.
MAX_LINES = 5000

#: Units of the fields of a drives table (``docs/sizing.md``) a key path may name.
_DRIVE_UNITS = {"lead": "m/turn", "diameter": "m", "root_diameter": "m", "length": "m",
                "radius": "m", "mass": "kg", "inertia": "kg·m²", "backlash": "rad",
                "dynamic_load": "N", "ratio": "–", "ratio_range": "–", "efficiency": "–",
                "back_efficiency": "–", "friction": "–"}
#: Units by a column's or field's suffix, longest first.
_SUFFIX_UNITS = (("_kg_m2", "kg·m²"), ("_m_s2", "m/s²"), ("_Nmkg", "N·m/kg"),
                 ("_Nkg", "N/kg"), ("_rad_s", "rad/s"), ("_Nm", "N·m"), ("_kg", "kg"),
                 ("_deg", "°"), ("_rad", "rad"), ("_J", "J"), ("_W", "W"), ("_N", "N"),
                 ("_m", "m"), ("_s", "s"))
_DIMENSIONLESS = ("motion.speed_factor", "exo.drive_fraction")
#: Units by a column's prefix: the normative bands' figures (`exolink.sweep.gait_columns`;
#: ``band_rms_difference_<column>`` is in its column's unit) and a hold drive's reserve
#: (``hold_reserve_<c>``, a ratio of torques or of tangents).
_PREFIX_UNITS = (("band_correlation_", "–"), ("band_peak_ratio_", "–"),
                 ("band_within_pct_", "% of the cycle"), ("hold_reserve_", "–"))


def packed(a: np.ndarray) -> str:
    """A column of numbers for the page: little-endian float32, base64 (NaN kept).

    Float32 keeps 7 significant digits at 5.3 characters a value, half the text of
    decimal numbers to that precision (``data/sweep.js`` decodes it).

    Parameters
    ----------
    a : ndarray, shape (K,)
        The values, in their column's unit.
    """
    return base64.b64encode(np.asarray(a, dtype="<f4").tobytes()).decode("ascii")


def column_label(name: str) -> str:
    """A parameter's key path or a results column with its unit, for headers and axes.

    Examples
    --------
    >>> column_label("links[0].proximal.length_m"), column_label("peak_M_beta_2_Nm")
    ('links[0].proximal.length_m [m]', 'peak_M_beta_2_Nm [N·m]')
    >>> column_label("drives.xi_1.lead"), column_label("sizing.catalogue")
    ('drives.xi_1.lead [m/turn]', 'sizing.catalogue (name)')
    >>> column_label("peak_M_beta_1_Nmkg"), column_label("peak_M_beta_1_at_gait_pct")
    ('peak_M_beta_1_Nmkg [N·m/kg]', 'peak_M_beta_1_at_gait_pct [% gait]')
    >>> column_label("band_within_pct_knee_extensor_moment_Nmkg")
    'band_within_pct_knee_extensor_moment_Nmkg [% of the cycle]'
    >>> column_label("hold_reserve_xi_1"), column_label("adjustment_energy_xi_1_J")
    ('hold_reserve_xi_1 [–]', 'adjustment_energy_xi_1_J [J]')
    """
    if name == "sizing.catalogue":
        return f"{name} (name)"
    if name in _DIMENSIONLESS:
        return f"{name} [–]"
    if name.endswith("_at_gait_pct"):
        return f"{name} [% gait]"
    for prefix, unit in _PREFIX_UNITS:
        if name.startswith(prefix):
            return f"{name} [{unit}]"
    if name.startswith("band_rms_difference_") and is_torque(name[len("band_rms_difference_"):]):
        return f"{name} [N·m]"
    drive = re.fullmatch(r"drives\.(\w+)\.(\w+)", name)
    if drive is not None:
        field = drive[2]
        if field == "coulomb":
            return f"{name} [{'N' if is_length(drive[1]) else 'N·m'}]"
        if field in _DRIVE_UNITS:
            return f"{name} [{_DRIVE_UNITS[field]}]"
    for suffix, unit in _SUFFIX_UNITS:
        if name.endswith(suffix):
            return f"{name} [{unit}]"
    return f"{name} [unit: docs/sweeps.md]"


def objective_columns(frame: pd.DataFrame, parameters: Sequence[str]) -> list[str]:
    """The per-design numeric results of ``frame``: not parameters, not per-drive columns.

    The Pareto plot's menus offer them: the forces' peaks and RMS, the totals (masses,
    energy, power, work), the base reaction's peaks, and a hold drive's own results (its
    holding's reserve ``hold_reserve_<c>``, the energy of one adjustment
    ``adjustment_energy_<c>_J``, the load held ``held_<F>_<u>``: what a design is chosen
    by, as objective or constraint, beside the totals). The parts of a total or of the
    motor choice per drive (motor mass, ratio, positive work of one drive) are left out.
    """
    import pandas as pd

    drives = [c[len("feasible_"):] for c in frame.columns if c.startswith("feasible_")]
    per_drive = {name for c in drives for name in (f"motor_mass_{c}_kg", f"ratio_{c}",
                                                   f"positive_work_{c}_J")}
    return [c for c in frame.columns if c not in parameters and c not in per_drive
            and pd.api.types.is_float_dtype(frame[c])]


def design_table(space: DesignSpace, frame: pd.DataFrame, columns: Sequence[str]
                 ) -> pd.DataFrame:
    """One row per design: key, parameters, ``valid``, ``feasible``, worst ``columns``.

    Parameters
    ----------
    space : DesignSpace
        The spec's designs and objectives (its parameters, how a column is judged).
    frame : pandas.DataFrame
        The dataset's rows (one per design and motion).
    columns : sequence of str
        The results columns kept.

    Returns
    -------
    pandas.DataFrame
        In the order of the designs' first rows: ``design_key``, the parameters,
        ``valid`` and ``feasible`` (on every motion), ``reason`` (the first non-empty),
        each column its worst over the motions as in ``ranked.csv``
        (`exolink.sweep.ranking.worst_by_design`: NaN motions left out, NaN when NaN on
        every motion).
    """
    params = [p.path for p in space.parameters]
    grouped = frame.groupby("design_key", sort=False)
    table = frame.drop_duplicates("design_key").set_index("design_key")[params]
    flags = grouped[["valid", "feasible"]].all()
    reasons = frame[frame["reason"] != ""].drop_duplicates("design_key").set_index(
        "design_key")["reason"]
    table = table.join(flags).join(worst_by_design(space, frame, columns))
    table["reason"] = reasons.reindex(table.index).fillna("")
    return table.reset_index()


def _case(dataset: SweepDataset, designs: pd.DataFrame, feasible: int) -> str:
    space = dataset.space
    motions = list(dict.fromkeys(dataset.frame["motion"]))
    keys = {design_key(dataset.fingerprint, d) for d in space.designs}
    computed = int(designs["design_key"].isin(keys).sum())
    invalid = int((~designs["valid"]).sum())
    rows: list[list[object]] = [["spec", space.source], ["exolink (this report)", __version__],
            ["exolink (the dataset's parts)", ", ".join(dataset.versions)],
            ["designs in the spec", len(space.designs)],
            ["of them in the dataset", computed],
            ["designs in the dataset", len(designs)],
            ["rows (design × motion)", len(dataset.frame)],
            ["invalid designs", invalid], ["feasible designs (every motion)", feasible],
            ["motions", f"{len(motions)}: {', '.join(motions)}"],
            ["rank", _directed(space, space.rank)],
            ["Pareto objectives", ", ".join(_directed(space, c) for c in space.pareto)],
            ["constraints", ", ".join([f"{column_label(c)} ≤ {v:g}"
                                       for c, v in space.limits.items()]
                                      + [f"{column_label(c)} ≥ {v:g}"
                                         for c, v in space.minimums.items()]) or "none"]]
    missing, extra = len(space.designs) - computed, len(designs) - computed
    note = (f'<p class="warning">The dataset lacks {missing} of the spec\'s designs (an '
            "interrupted sweep: rerun it to compute them).</p>" if missing else "")
    note += (f'<p class="warning">{extra} designs of the dataset are not of this spec '
             "(a sweep resumed with other parameter values); they are shown and ranked "
             "with the others.</p>" if extra else "")
    return ("<h2>Case</h2>" + html_table(["item", "value"], rows, "case") + note
            + f"<h3>The spec</h3><pre class=\"spec\">{escape(space.text)}</pre>")


def _directed(space: DesignSpace, column: str) -> str:
    """A column's label, an objective's with its direction.

    ``"motor_mass_kg [kg] (minimized)"``; ``"peak_F_1_N [N]"`` for a column that is not
    an objective.
    """
    sense = direction(space, column)
    return column_label(column) if sense is None else f"{column_label(column)} ({sense})"


def _directions(space: DesignSpace) -> str:
    """The Pareto note's first words: the spec's objectives with their directions."""
    objectives = dict.fromkeys([space.rank, *space.pareto])
    return ("The spec's objectives: " + ", ".join(_directed(space, c) for c in objectives)
            + "; the other columns have no direction, so no front is drawn with one of "
            "them (name it in [objectives] to give it one)")


def _fronts(space: DesignSpace, table: pd.DataFrame, keys: list[str]) -> list[dict[str, Any]]:
    """The Pareto front of every pair of the spec's objectives, as ``pareto.png`` draws it.

    Parameters
    ----------
    space : DesignSpace
    table : pandas.DataFrame
        `exolink.sweep.ranking.ranked` of the dataset (the PNG's designs).
    keys : list of str
        The designs drawn in the page.

    Returns
    -------
    list of dict
        Per ordered pair ``x``, ``y`` of objectives: ``designs`` (the front's positions
        in ``keys``, best ``x`` first), ``points`` (their ``[x, y]``) and ``steps`` (the
        `staircase`'s ``[x, y]`` vertices), in the columns' units.
    """
    where = {k: j for j, k in enumerate(keys)}
    objectives = list(dict.fromkeys([space.rank, *space.pareto]))
    fronts = []
    for a in objectives:
        for b in objectives:
            x, y = table[a].to_numpy(float), table[b].to_numpy(float)
            front = pareto_front(x, y, (space.maximized(a), space.maximized(b)))
            fronts.append({"x": a, "y": b,
                           "designs": [where[k] for k in table["design_key"].iloc[front]],
                           "points": [x[front].tolist(), y[front].tolist()],
                           "steps": [v.tolist() for v in staircase(x[front], y[front])]})
    return fronts


def _ranked(dataset: SweepDataset, table: pd.DataFrame, objectives: list[str]) -> str:
    params = [p.path for p in dataset.space.parameters]
    top = table.head(TOP)
    header = ["rank", "design", *map(column_label, params), *map(column_label, objectives)]
    rows = [[str(i + 1), row["design_key"],
             *(row[c] if isinstance(row[c], str) else number(float(row[c])) for c in params),
             *(number(float(row[c])) for c in objectives)]
            for i, (_, row) in enumerate(top.iterrows())]
    shown = f"the {len(top)} best" if len(table) > len(top) else "all"
    return (f"<h2>Ranked feasible designs</h2><p>{len(table)} feasible designs, {shown} "
            f"by {escape(_directed(dataset.space, dataset.space.rank))} (worst motion per "
            "design; "
            "every design in <code>ranked.csv</code>).</p>"
            + html_table(header, rows, "ranked"))


def _not_feasible(designs: pd.DataFrame, frame: pd.DataFrame,
                  limits: dict[str, float], minimums: dict[str, float]) -> str:
    """Per drive and per constraint, the valid designs it makes infeasible."""
    valid = designs["valid"].to_numpy()
    drives = [c for c in frame.columns if c.startswith("feasible_")]
    grouped = frame.groupby("design_key", sort=False)
    rows = []
    if drives:
        ok = grouped[drives].all().reindex(designs["design_key"]).to_numpy()
        for k, c in enumerate(drives):
            rows.append([f"drive {c[len('feasible_'):]}: no feasible motor",
                         int((valid & ~ok[:, k]).sum())])
    for column, limit in limits.items():
        worst = grouped[column].max().reindex(designs["design_key"]).to_numpy(float)
        rows.append([f"{column_label(column)} > {limit:g}",
                     int((valid & (worst > limit)).sum())])
    for column, least in minimums.items():
        worst = grouped[column].min().reindex(designs["design_key"]).to_numpy(float)
        rows.append([f"{column_label(column)} < {least:g}",
                     int((valid & (worst < least)).sum())])
    count = int((valid & ~designs["feasible"].to_numpy()).sum())
    return ("<h2>Why designs are not feasible</h2>"
            f"<p>{count} valid designs are not feasible; a design may fail several "
            "ways (on any motion).</p>" + html_table(["cause", "designs"], rows))


def _invalid(designs: pd.DataFrame) -> tuple[str, list[list[Any]]]:
    """The invalid designs grouped by reason: the HTML and the rows (reason, count, key)."""
    bad = designs[~designs["valid"]]
    groups: list[list[Any]] = []
    for reason, members in bad.groupby("reason", sort=False):
        groups.append([str(reason), len(members), str(members["design_key"].iloc[0])])
    groups.sort(key=lambda g: -int(g[1]))
    text = (f"<h2>Invalid designs</h2><p>{len(bad)} designs could not be evaluated "
            "(their reason recorded in the dataset's <code>reason</code> column).</p>")
    if groups:
        text += html_table(["reason", "designs", "for example"], groups, "reasons")
    return text, groups


def _cloud(designs: pd.DataFrame) -> np.ndarray:
    """The designs drawn: every feasible one, at most `MAX_CLOUD` of the other valid ones."""
    valid = designs["valid"].to_numpy()
    feasible = designs["feasible"].to_numpy()
    others = np.flatnonzero(valid & ~feasible)
    if len(others) > MAX_CLOUD:
        others = others[np.linspace(0, len(others) - 1, MAX_CLOUD).round().astype(int)]
    return np.sort(np.concatenate([np.flatnonzero(feasible), others]))


def _lines(table: pd.DataFrame, keys: list[str]) -> list[int]:
    """The designs drawn in the parallel coordinates: positions in ``keys``.

    Every feasible design (``table``, ranked), or `MAX_LINES` of them evenly spaced in
    the ranking, the best and the worst among them.
    """
    ranking = table["design_key"].tolist()
    if len(ranking) > MAX_LINES:
        ranking = [ranking[j] for j in np.linspace(0, len(ranking) - 1, MAX_LINES)
                   .round().astype(int)]
    where = {k: j for j, k in enumerate(keys)}
    return sorted(where[k] for k in ranking)


def sweep_report_html(dataset: SweepDataset) -> str:
    """The report page of a sweep's checked dataset (module docstring), as one HTML text.

    Parameters
    ----------
    dataset : SweepDataset
        From `exolink.sweep.dataset.read_dataset`.

    Returns
    -------
    str
        The page, every script, style and datum inline.

    Raises
    ------
    ArgumentError
        When ``plotly`` is not installed, or the spec's objectives are not results
        columns.
    """
    space = dataset.space
    frame = with_ranked_columns(space, dataset.frame)  # none when no design is valid
    params = [p.path for p in space.parameters]
    spec_objectives = list(dict.fromkeys([space.rank, *space.pareto]))
    shown = ranked_columns(space)  # the objectives, then the constrained columns
    table = ranked(space, frame)
    # the spec's objectives first (a drive's own column may be one), then the others
    columns = list(dict.fromkeys(spec_objectives + objective_columns(frame, params)))
    designs = design_table(space, frame, columns)
    menu = [c for c in columns if c in spec_objectives or designs[c].notna().any()]
    drawn = designs.iloc[_cloud(designs)]
    choices = {p.path: list(p.values) for p in space.parameters
               if any(isinstance(v, str) for v in p.values)}
    invalid_html, invalid_rows = _invalid(designs)
    data = {
        "counts": {"designs": len(space.designs), "computed": len(designs),
                   "rows": len(frame), "invalid": int((~designs["valid"]).sum()),
                   "feasible": len(table), "drawn": len(drawn),
                   "not_feasible": int((designs["valid"] & ~designs["feasible"]).sum())},
        "keys": drawn["design_key"].tolist(),
        "lines": _lines(table, drawn["design_key"].tolist()),
        "feasible": drawn["feasible"].tolist(),
        "parameters": [{"name": p, "label": column_label(p), "choices": choices.get(p),
                        "values": packed(drawn[p].map(choices[p].index) if p in choices
                                         else drawn[p].to_numpy(float))} for p in params],
        "objectives": [{"name": c, "label": _directed(space, c),
                        "direction": direction(space, c),
                        "values": packed(drawn[c].to_numpy(float))} for c in menu],
        "fronts": _fronts(space, table, drawn["design_key"].tolist()),
        "rank": space.rank, "pareto": list(space.pareto),
        "parallel": params + spec_objectives,
        "ranked": {"columns": ["design_key", *params, *shown],
                   "rows": [[row["design_key"], *(row[c] if c in choices
                                                  else float(row[c]) for c in params),
                             *(float(row[c]) for c in shown)]
                            for _, row in table.head(TOP).iterrows()]},
        "invalid": invalid_rows,
    }
    lines = (f"{MAX_LINES} of the {len(table)} feasible designs, evenly spaced in the "
             "ranking (the best and the worst kept)" if len(table) > MAX_LINES
             else f"The {len(table)} feasible designs")
    cloud = data["counts"]["not_feasible"]
    sample = (f"{MAX_CLOUD} of the {cloud} valid designs that are not feasible, evenly "
              "spaced in design order" if cloud > MAX_CLOUD
              else f"the {cloud} valid designs that are not feasible")
    sections = [
        _case(dataset, designs, len(table)),
        _ranked(dataset, table, shown),
        "<h2>Pareto front</h2>"
        '<div class="controls"><label>x <select id="pareto-x"></select></label>'
        '<label>y <select id="pareto-y"></select></label>'
        '<span id="pareto-count"></span></div><div class="plot" id="pareto"></div>'
        f'<p class="note">{_directions(space)}, each the worst over the motions. '
        f"Coloured: the {len(table)} feasible designs; grey: {sample} (where both "
        "columns are defined on some motion: a design without a motor for a drive on "
        "every motion has no motor mass or energy); red: the front of the feasible "
        "designs for a pair of objectives, a staircase as in pareto.png. Hover for a "
        "design's key and parameters.</p>",
        "<h2>Parameters and objectives</h2><div class=\"plot\" id=\"parallel\"></div>"
        f'<p class="note">{lines}, coloured by '
        f"{escape(_directed(space, space.rank))} (dark: the best). Drag along an axis to "
        "keep a range (brush); "
        'click outside it to clear. <span id="parallel-count"></span></p>',
        _not_feasible(designs, frame, space.limits, space.minimums),
        invalid_html,
    ]
    title = f"Sweep {dataset.folder.resolve().name}"
    return page_html(title, sections, {"figures": {}, "leg": None, "sweep": data}, "sweep.js")
