"""A design's value over its motions, computed once for ``ranked.csv`` and the report's page.

`exolink.sweep.ranking.worst_by_design`: each column's worst motion (the largest; the
smallest for a maximized objective or a ``min`` constraint's column), a NaN motion ("not
applicable": a ``_at_gait_pct`` column on a motion that is no gait cycle) left out, NaN
when every motion is. Before, the page took NaN for a design NaN on any motion and the
largest for a ``min`` column, where ``ranked.csv`` took neither.
"""

import math

import numpy as np
import pytest

pytest.importorskip("dask.distributed")
pytest.importorskip("pyarrow")

import pandas as pd  # noqa: E402

from exolink.cli import main  # noqa: E402
from exolink.sweep.ranking import worst_by_design  # noqa: E402
from exolink.sweep.run import load_results  # noqa: E402
from exolink.sweep.spec import DesignSpace  # noqa: E402

from ._sweep_report_helpers import SPEC, as_shown, page_data, unpacked  # noqa: E402
from .test_sweep import EXAMPLES  # noqa: E402


def _space(**objectives) -> DesignSpace:
    return DesignSpace(source="spec.toml", text="", parameters=(), designs=(), **objectives)


def test_a_nan_motion_is_left_out_and_a_design_nan_on_every_motion_stays_nan():
    """Three designs along two motions, by hand: ``a`` NaN on one motion, ``b`` on both."""
    nan = math.nan
    frame = pd.DataFrame({
        "design_key": ["a", "a", "b", "b", "c", "c"],
        "at_gait_pct": [nan, 40.0, nan, nan, 20.0, 30.0],
        "score": [0.5, 0.75, 0.25, 0.5, 0.125, 0.0],
        "reserve": [2.0, 1.5, 3.0, 4.0, nan, 1.0],
        "peak": [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]})
    space = _space(rank="at_gait_pct", pareto=("at_gait_pct", "score"),
                   minimums={"reserve": 1.0}, maximize=("score",))
    worst = worst_by_design(space, frame, ["at_gait_pct", "score", "reserve", "peak"])
    assert list(worst.index) == ["a", "b", "c"]
    assert worst["at_gait_pct"].tolist()[::2] == [40.0, 30.0]
    assert math.isnan(worst["at_gait_pct"]["b"])
    assert worst["score"].tolist() == [0.5, 0.25, 0.0]     # maximized: the smallest
    assert worst["reserve"].tolist() == [1.5, 3.0, 1.0]    # a min constraint: the smallest
    assert worst["peak"].tolist() == [2.0, 4.0, 6.0]       # no objective: the largest


def _gait_spec(tmp_path):
    """The report tests' small sweep, its second motion a gait cycle (the ``_at_gait_pct``
    columns NaN on the first), a Pareto objective by % gait and a ``min`` constraint."""
    text = SPEC.format(model=EXAMPLES / "article.toml", motion=EXAMPLES / "article_motion.toml")
    text = (text.replace('name = "walk61"', 'name = "walk61"\ngait_cycle = true')
            .replace('pareto = ["peak_F_1_N", "positive_work_J"]',
                     'pareto = ["peak_F_1_at_gait_pct", "positive_work_J"]')
            .replace("[constraints]", "[constraints]\nmin = { rms_F_1_N = 1.0 }"))
    path = tmp_path / "spec.toml"
    path.write_text(text)
    return path


def test_the_pages_value_of_a_design_is_ranked_csvs(tmp_path):
    pytest.importorskip("plotly")
    path, out = _gait_spec(tmp_path), tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out), "--workers", "1", "--report"]) == 0
    frame = load_results(out)
    at = "peak_F_1_at_gait_pct"
    valid = frame[frame["valid"]]
    assert valid[valid["motion"] == "walk"][at].isna().all()
    assert valid[valid["motion"] == "walk61"][at].notna().all()
    # the rms of a design differs between its motions (121 and 61 samples): its smallest
    # (the min constraint's worst) is not its largest
    rms = valid.groupby("design_key")["rms_F_1_N"]
    assert (rms.min() < rms.max()).all()
    csv = pd.read_csv(out / "report" / "ranked.csv").set_index("design_key")
    assert len(csv) > 2
    data = page_data(out / "report" / "report.html")["sweep"]
    drawn = {k: j for j, k in enumerate(data["keys"])}
    values = {o["name"]: unpacked(o["values"]) for o in data["objectives"]}
    for column in ("motor_mass_kg", at, "positive_work_J", "rms_F_1_N"):
        shown = [values[column][drawn[k]] for k in csv.index]
        assert shown == [as_shown(v) for v in csv[column]], column
    assert csv[at].tolist() == frame[frame["motion"] == "walk61"].set_index(
        "design_key")[at][csv.index].tolist()
    assert csv["rms_F_1_N"].tolist() == rms.min()[csv.index].tolist()
    # the front of the pair is at the designs' drawn points
    [front] = [f for f in data["fronts"] if (f["x"], f["y"]) == (at, "positive_work_J")]
    assert front["designs"]
    for j, x, y in zip(front["designs"], *front["points"], strict=True):
        assert (values[at][j], values["positive_work_J"][j]) == (as_shown(x), as_shown(y))
    # a design no motion of which has the column is NaN on the page (a valid one that has
    # no motor for some drive on every motion has no motor mass)
    none = [k for k, rows in frame.groupby("design_key") if rows["motor_mass_kg"].isna().all()
            and k in drawn]
    assert none and all(np.isnan(values["motor_mass_kg"][drawn[k]]) for k in none)


def test_a_constraint_on_a_gait_column_applies_to_the_gait_cycles_only(tmp_path):
    """A ``[constraints]`` bound on a ``_at_gait_pct`` column, one motion a gait cycle and
    one not: the sweep runs (it raised a bare KeyError from the motion without the
    column); on the gait cycle a design is feasible where it was and meets the bound, on
    the other motion as it was without the bound."""
    from exolink.sweep.evaluate import check_columns, evaluate_designs
    from exolink.sweep.spec import read_spec

    text = SPEC.format(model=EXAMPLES / "article.toml", motion=EXAMPLES / "article_motion.toml")
    text = text.replace('name = "walk61"', 'name = "walk61"\ngait_cycle = true')
    free, bounded = tmp_path / "free.toml", tmp_path / "bounded.toml"
    free.write_text(text)
    bounded.write_text(text.replace("[constraints]",
                                    "[constraints]\nmin = { peak_F_1_at_gait_pct = 30.0 }"))
    rows = {}
    for path in (free, bounded):
        spec = read_spec(path)
        check_columns(spec)
        rows[path] = evaluate_designs(spec, spec.designs[:6])
    before, after = rows[free], rows[bounded]
    gait = (before["motion"] == "walk61").to_numpy()
    meets = before["peak_F_1_at_gait_pct"].to_numpy(dtype=float) >= 30.0
    was = before["feasible"].to_numpy(dtype=bool)
    now = after["feasible"].to_numpy(dtype=bool)
    assert np.array_equal(now[gait], was[gait] & meets[gait])
    assert np.array_equal(now[~gait], was[~gait])
    assert before["peak_F_1_at_gait_pct"][~gait].isna().all()
    assert was[gait].any() and not np.array_equal(now, was)  # the bound bites somewhere
