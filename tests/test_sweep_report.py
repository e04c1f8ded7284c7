"""The sweep's HTML report: its numbers are the dataset's; a folder that is not a sweep's,
or a tampered dataset, is refused with one line, exit 2, nothing written."""

import math
import shutil

import pytest

pytest.importorskip("dask.distributed")
pytest.importorskip("pyarrow")
pytest.importorskip("plotly")

import pyarrow as pa  # noqa: E402
import pyarrow.parquet as pq  # noqa: E402

from exolink.cli import main  # noqa: E402
from exolink.errors import TableError  # noqa: E402
from exolink.report.sweep_page import column_label  # noqa: E402
from exolink.sweep import read_spec  # noqa: E402
from exolink.sweep.ranking import ranked  # noqa: E402
from exolink.sweep.run import RESULTS, load_results  # noqa: E402

from ._sweep_report_helpers import (  # noqa: E402
    as_shown,
    front_by_dominance,
    page_data,
    page_data_of,
    run_small_sweep,
    unpacked,
    worst_by_design,
)

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    return run_small_sweep(tmp_path_factory.mktemp("sweep"))


def _same(shown, value):
    """The page's number is the dataset's, as float32 (NaN where undefined)."""
    return math.isnan(shown) if math.isnan(value) else shown == as_shown(value)


def test_the_page_holds_the_datasets_numbers(sweep):
    spec_path, out = sweep
    spec, frame = read_spec(spec_path), load_results(out)
    page = out / "report" / "report.html"
    data = page_data(page)["sweep"]
    keys = list(dict.fromkeys(frame["design_key"]))
    valid = {k: bool(frame["valid"][frame["design_key"] == k].all()) for k in keys}
    feasible = {k: bool(frame["feasible"][frame["design_key"] == k].all()) for k in keys}
    table = ranked(spec, frame)
    assert data["counts"] == {
        "designs": len(spec.designs), "computed": len(keys), "rows": len(frame),
        "invalid": sum(not v for v in valid.values()), "feasible": len(table),
        "drawn": sum(valid.values()),
        "not_feasible": sum(valid[k] and not feasible[k] for k in keys)}
    assert 0 < data["counts"]["invalid"] and 0 < data["counts"]["not_feasible"]
    assert len(table) == sum(feasible.values()) > 2
    # every valid design is drawn (a small sweep), with its parameters and worst objectives
    assert sorted(data["keys"]) == sorted(k for k in keys if valid[k])
    assert data["feasible"] == [feasible[k] for k in data["keys"]]
    assert data["lines"] == [j for j, k in enumerate(data["keys"]) if feasible[k]]
    first = frame.drop_duplicates("design_key").set_index("design_key")
    for p in data["parameters"]:
        shown = unpacked(p["values"])
        if p["choices"] is None:
            assert all(_same(v, first[p["name"]][k]) for k, v in zip(data["keys"], shown,
                                                                     strict=True))
        else:
            assert [p["choices"][int(v)] for v in shown] == [first[p["name"]][k]
                                                             for k in data["keys"]]
    names = [o["name"] for o in data["objectives"]]
    assert {"motor_mass_kg", "energy_per_cycle_J", "peak_F_1_N", "rms_M_beta_2_Nm",
            "positive_work_J", "peak_electrical_power_W"} <= set(names)
    assert "motor_mass_xi_1_kg" not in names and "energy_per_km_J" not in names  # per drive, NaN
    for o in data["objectives"]:
        worst = worst_by_design(frame, o["name"])
        for k, v in zip(data["keys"], unpacked(o["values"]), strict=True):
            assert _same(v, worst[k]), (o["name"], k)
    # the ranked table: ranked() of the dataset, in its order; the objectives, then the
    # constrained column
    shown = data["ranked"]
    assert shown["columns"] == ["design_key", *(p.path for p in spec.parameters),
                                "motor_mass_kg", "peak_F_1_N", "positive_work_J",
                                "peak_electrical_power_W"]
    assert len(shown["rows"]) == min(20, len(table))
    for row, (_, want) in zip(shown["rows"], table.iterrows(), strict=False):
        assert row == [want[c] for c in shown["columns"]]
    # the invalid designs by reason
    reasons = {}
    for k in keys:
        if not valid[k]:
            r = next(r for r in frame["reason"][frame["design_key"] == k] if r)
            reasons[r] = reasons.get(r, 0) + 1
    assert {r: n for r, n, _ in data["invalid"]} == reasons
    text = page.read_text(encoding="utf-8")
    for header in ("motor_mass_kg [kg]", "links[0].proximal.length_m [m]",
                   "drives.xi_1.lead [m/turn]", "motion.speed_factor [–]", "peak_F_1_N [N]"):
        assert f"<th>{header}</th>" in text
    assert f"<td>{table['design_key'][0]}</td>" in text
    assert "peak_electrical_power_W [W] &gt; 700" in text
    # the report is one file of the set, beside the PNGs; the spec's own text is the metadata
    listed = (out / "report" / ".exolink-set").read_text()
    for name in ("ranked.csv", "pareto.png", "parallel.png", "summary.json", "report.html"):
        assert name in listed and (out / "report" / name).is_file()
    part = sorted((out / RESULTS).glob("part-*.parquet"))[0]
    assert pq.read_schema(part).metadata[b"exolink.spec"].decode() == spec_path.read_text()


def test_exolink_report_rebuilds_the_set_from_the_dataset(sweep, tmp_path, capsys):
    _, out = sweep
    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    shutil.rmtree(copy / "report")
    assert main(["report", str(copy)]) == 0
    assert "a sweep" in capsys.readouterr().out
    new, old = copy / "report", out / "report"
    assert page_data(new / "report.html") == page_data(old / "report.html")
    assert (new / "ranked.csv").read_text() == (old / "ranked.csv").read_text()


def test_a_large_sweep_draws_a_sample_of_its_cloud_and_lines(sweep, monkeypatch):
    """Over `MAX_CLOUD` other designs and `MAX_LINES` feasible ones, the page draws
    evenly spaced samples: every feasible design in the Pareto plot (the front exact), the
    best and the worst of the ranking among the lines."""
    from exolink.report import sweep_page
    from exolink.sweep.dataset import read_dataset

    _, out = sweep
    dataset = read_dataset(out)
    table = ranked(dataset.space, dataset.frame)
    monkeypatch.setattr(sweep_page, "MAX_CLOUD", 2)
    monkeypatch.setattr(sweep_page, "MAX_LINES", 3)
    html = sweep_page.sweep_report_html(dataset)
    data = page_data_of(html)["sweep"]
    assert sum(data["feasible"]) == len(table) and len(data["keys"]) == len(table) + 2
    lines = [data["keys"][j] for j in data["lines"]]
    assert len(lines) == 3 and {table["design_key"].iloc[0],
                                table["design_key"].iloc[-1]} <= set(lines)
    assert f"3 of the {len(table)} feasible designs" in html
    assert f"2 of the {data['counts']['not_feasible']} valid designs" in html


OBJECTIVES = ["motor_mass_kg", "peak_F_1_N", "positive_work_J"]  # the spec's rank, pareto


def _page_of(out, maximize=()):
    """The page's data and the dataset, the spec's objectives in ``maximize`` maximized."""
    import dataclasses

    from exolink.report.sweep_page import sweep_report_html
    from exolink.sweep.dataset import read_dataset

    dataset = read_dataset(out)
    dataset = dataclasses.replace(dataset, space=dataclasses.replace(dataset.space,
                                                                     maximize=maximize))
    return page_data_of(sweep_report_html(dataset))["sweep"], dataset


@pytest.mark.parametrize("up", [(), ("positive_work_J",)])
def test_only_the_specs_objectives_have_a_direction(sweep, up):
    """The menus offer the spec's objectives first, each labelled with its direction; every
    other column (a constraint's too) has none and a plain label; fronts are embedded for
    the pairs of objectives only (before, every column was offered as minimized)."""
    from exolink.sweep.plots import axis_label
    from exolink.sweep.ranking import direction

    _, out = sweep
    data, dataset = _page_of(out, up)
    shown = data["objectives"]
    assert [o["name"] for o in shown[:3]] == OBJECTIVES and len(shown) > 10
    for o in shown:
        sense = ("maximized" if o["name"] in up else "minimized") if o["name"] in OBJECTIVES \
            else None
        assert o["direction"] == sense == direction(dataset.space, o["name"]), o
        assert o["label"] == column_label(o["name"]) + (f" ({sense})" if sense else "")
    names = [o["name"] for o in shown]
    assert {"energy_per_cycle_J", "peak_electrical_power_W", "rms_M_beta_2_Nm"} <= set(names)
    assert axis_label(dataset.space, "peak_electrical_power_W") == "peak_electrical_power_W"
    assert axis_label(dataset.space, "peak_F_1_N") == "peak_F_1_N (minimized)"
    assert [(f["x"], f["y"]) for f in data["fronts"]] == [(a, b) for a in OBJECTIVES
                                                          for b in OBJECTIVES]


@pytest.mark.parametrize("up", [(), ("positive_work_J",), ("peak_F_1_N",)])
def test_the_pngs_front_is_the_pages_staircase(sweep, up):
    """``pareto.png`` draws the vertices the page draws (before: a straight line through
    the front's points where the page drew steps); they are the dataset's front, by pairwise
    dominance, with a step across at each point's y to the next point's x."""
    import matplotlib.pyplot as plt

    from exolink.sweep.plots import pareto_figure

    _, out = sweep
    data, dataset = _page_of(out, up)
    a, b = dataset.space.pareto
    [front] = [f for f in data["fronts"] if (f["x"], f["y"]) == (a, b)]
    fig = pareto_figure(dataset.space, dataset.frame)
    try:
        drawn = fig.axes[0].lines[0].get_xydata()
    finally:
        plt.close(fig)
    steps = list(zip(*front["steps"], strict=True))
    assert [tuple(p) for p in drawn.tolist()] == steps
    frame = dataset.frame
    x, y = worst_by_design(frame, a, a in up), worst_by_design(frame, b, b in up)
    ok = frame.groupby("design_key")["feasible"].all()
    points = list(zip(*front["points"], strict=True))
    assert len(points) >= 2 and set(points) == front_by_dominance(
        [(x[k], y[k]) for k in x if ok[k]], (a in up, b in up))
    assert sorted(points, reverse=a in up) == points  # best x first
    assert steps[0::2] == points
    assert steps[1::2] == [(points[k + 1][0], points[k][1]) for k in range(len(points) - 1)]
    # the front's designs, as the page draws them
    keys = [data["keys"][j] for j in front["designs"]]
    assert [(x[k], y[k]) for k in keys] == points


def test_a_point_with_a_nan_is_on_no_front_and_a_staircase_of_one_point_is_that_point():
    """A NaN sorts last and compares false: a NaN ``x`` was taken for the front's end."""
    import numpy as np

    from exolink.sweep.plots import pareto_front, staircase

    x, y = np.array([np.nan, 1.0, 2.0, 3.0]), np.array([0.0, 2.0, 1.0, np.nan])
    assert pareto_front(x, y).tolist() == [1, 2]
    assert pareto_front(x, y, (True, True)).tolist() == [2, 1]
    assert [v.tolist() for v in staircase(np.array([4.0]), np.array([5.0]))] == [[4.0], [5.0]]
    assert [v.tolist() for v in staircase(np.array([]), np.array([]))] == [[], []]


def test_tied_designs_are_on_the_front_and_an_infinite_value_on_none():
    """Designs equal in both objectives dominate none of each other: all are on the front
    (only the first was, with its ties left off the PNG, the page and its count); a point
    with an infinite value (a brake's holding reserve with no load) cannot be drawn and is
    on no front, so the page's JSON stays finite. Checked against dominance, by brute
    force, on random integer points (many ties) in every direction."""
    import numpy as np

    from exolink.sweep.plots import pareto_front

    rng = np.random.default_rng(5)
    for _ in range(300):
        x, y = (rng.integers(0, 4, 12).astype(float) for _ in range(2))
        for maximize in ((False, False), (True, False), (False, True), (True, True)):
            sx, sy = (-x if maximize[0] else x), (-y if maximize[1] else y)
            dominated = [any(sx[k] <= sx[j] and sy[k] <= sy[j] and (sx[k], sy[k]) != (sx[j], sy[j])
                             for k in range(12)) for j in range(12)]
            expected = {j for j in range(12) if not dominated[j]}
            assert set(pareto_front(x, y, maximize).tolist()) == expected
    x, y = np.array([1.0, np.inf, 2.0, 3.0]), np.array([3.0, 0.0, -np.inf, 1.0])
    assert pareto_front(x, y).tolist() == [0, 3]
    assert pareto_front(x, y, (True, True)).tolist() == [3, 0]


def test_column_labels_carry_units():
    assert column_label("links[1].distal.inertia_kg_m2") == "links[1].distal.inertia_kg_m2 [kg·m²]"
    assert column_label("drives.beta_1.ratio") == "drives.beta_1.ratio [–]"
    assert column_label("drives.xi_2.coulomb") == "drives.xi_2.coulomb [N]"
    assert column_label("drives.beta_2.coulomb") == "drives.beta_2.coulomb [N·m]"
    assert column_label("peak_reaction_Mx_Nm") == "peak_reaction_Mx_Nm [N·m]"
    assert column_label("energy_per_km_J") == "energy_per_km_J [J]"
    assert column_label("body_mass_kg") == "body_mass_kg [kg]"
    assert column_label("g_m_s2") == "g_m_s2 [m/s²]"


def _rewrite(part, frame_edit=None, meta_edit=None):
    """Rewrite a part with its rows or metadata changed (a tampered dataset)."""
    table = pq.read_table(part)
    meta = dict(table.schema.metadata)
    frame = table.to_pandas()
    if frame_edit is not None:
        frame = frame_edit(frame)
    if meta_edit is not None:
        meta = meta_edit(meta)
    pq.write_table(pa.Table.from_pandas(frame, preserve_index=False)
                   .replace_schema_metadata(meta), part)


def _valid_part(folder):
    return next(p for p in sorted((folder / RESULTS).glob("part-*.parquet"))
                if pq.read_table(p, columns=["valid"]).column(0).to_pylist()[0])


def _spec_text(meta, old, new):
    return {**meta, b"exolink.spec": meta[b"exolink.spec"].replace(old, new)}


def _not_parquet(folder):
    (folder / RESULTS / "part-zzzz.parquet").write_text("design_key,motion\n")


def _parameter_changed(folder):
    def edit(frame):
        frame.loc[0, "drives.xi_1.lead"] = 0.003
        return frame
    _rewrite(_valid_part(folder), frame_edit=edit)


def _spec_changed_everywhere(folder):
    for part in (folder / RESULTS).glob("part-*.parquet"):
        _rewrite(part, meta_edit=lambda m: _spec_text(m, b"0.15, 0.18]", b"0.15, 0.19]"))


def _spec_changed_in_the_last_part(folder):
    last = sorted((folder / RESULTS).glob("part-*.parquet"))[-1]
    _rewrite(last, meta_edit=lambda m: _spec_text(m, b"name = \"walk\"", b"name = \"run\""))


def _part_twice(folder):
    part = _valid_part(folder)
    shutil.copy(part, folder / RESULTS / "part-ffffffffffffffff.parquet")


def _metadata_stripped(folder):
    _rewrite(_valid_part(folder), meta_edit=lambda m: {k: v for k, v in m.items()
                                                       if k != b"exolink.spec"})


def _flags_as_integers(folder):
    def edit(frame):
        frame["feasible"] = frame["feasible"].astype(int)
        return frame
    _rewrite(_valid_part(folder), frame_edit=edit)


def _a_motion_dropped(folder):
    def edit(frame):
        key = frame["design_key"].iloc[0]
        return frame[~((frame["design_key"] == key) & (frame["motion"] == "walk61"))]
    _rewrite(_valid_part(folder), frame_edit=edit)


def _feasible_but_invalid(folder):
    def edit(frame):
        frame.loc[frame.index[frame["feasible"]][0], "valid"] = False
        return frame
    _rewrite(_valid_part(folder), frame_edit=edit)


def _a_key_replaced(folder):
    def edit(frame):
        frame.loc[0, "design_key"] = "0123456789abcdef"
        return frame
    _rewrite(_valid_part(folder), frame_edit=edit)


def _nothing(folder):
    shutil.rmtree(folder / RESULTS)
    shutil.rmtree(folder / "report")
    (folder / RESULTS).mkdir()


def _snapshot(folder):
    return {str(p.relative_to(folder)): (p.stat().st_size, p.stat().st_mtime_ns)
            for p in folder.rglob("*")}


@pytest.mark.parametrize(("tamper", "message"), [
    (_nothing, "results/part-*.parquet (sweep) is missing"),
    (_not_parquet, "part-zzzz.parquet: not a Parquet part of exolink sweep"),
    (_parameter_changed, "drives.xi_1.lead = 0.003, its spec's design has"),
    (_spec_changed_everywhere, "is not a design of the sweep spec in its metadata"),
    (_spec_changed_in_the_last_part, "parts of 2 spec texts (a sweep resumed with an edited"),
    (_part_twice, "is in the dataset twice"),
    (_metadata_stripped, "no exolink.spec in its metadata"),
    (_flags_as_integers, "column 'feasible' is int64, not boolean"),
    (_a_motion_dropped, "lacks motion 'walk61'"),
    (_feasible_but_invalid, "feasible but not valid"),
    (_a_key_replaced, "design_key '0123456789abcdef' is not a design"),
])
def test_a_tampered_dataset_is_one_line_exit_2_nothing_written(sweep, tmp_path, capsys,
                                                               tamper, message):
    _, out = sweep
    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    tamper(copy)
    before = _snapshot(copy)
    assert main(["report", str(copy)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0], err
    assert _snapshot(copy) == before


@pytest.mark.parametrize(("old", "new", "note"), [
    ("0.15, 0.18]", "0.15, 0.18, 0.20]", "The dataset lacks 12 of the spec's designs"),
    ("0.15, 0.18]", "0.15]", "12 designs of the dataset are not of this spec"),
])
def test_a_spec_with_another_grid_reports_the_dataset(sweep, tmp_path, old, new, note):
    """A sweep resumed with other parameter values (the same base, fingerprint): the
    dataset checks against the spec given, and the page says what differs."""
    from exolink.report.sweep_page import sweep_report_html
    from exolink.sweep.dataset import read_dataset

    spec_path, out = sweep
    edited = tmp_path / "edited.toml"
    edited.write_text(spec_path.read_text().replace(old, new))
    spec = read_spec(edited)
    assert spec.fingerprint == read_spec(spec_path).fingerprint
    dataset = read_dataset(out, spec)
    assert dataset.space.text == edited.read_text()
    assert note in sweep_report_html(dataset)


def test_a_part_whose_spec_text_is_a_catalogue(sweep, tmp_path):
    """An earlier exolink stored a catalogue's text as ``exolink.spec`` (a spec with a
    ``sizing.catalogue`` parameter): such a dataset reports with its spec, not without."""
    from exolink.sweep.dataset import read_dataset

    spec_path, out = sweep
    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    for part in (copy / RESULTS).glob("part-*.parquet"):
        _rewrite(part, meta_edit=lambda m: {**m, b"exolink.spec": b"name,mass_kg\nm,1\n"})
    spec = read_spec(spec_path)
    assert len(read_dataset(copy, spec).frame) == len(load_results(out))
    with pytest.raises(TableError, match="not valid TOML"):
        read_dataset(copy)


def test_a_sweeps_report_takes_no_model_or_animation(sweep, capsys):
    _, out = sweep
    before = _snapshot(out)
    assert main(["report", str(out), "--article"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--article" in err[0] and "sweep" in err[0]
    assert _snapshot(out) == before
