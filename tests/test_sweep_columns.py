"""The results columns a sweep spec gives, known from the spec: its objectives and
constraints checked against them before any design is computed (`check_columns`, run by
`run_sweep` before its cluster starts), and a sweep whose every design is refused still
ranked and reported."""

import json

import pytest

pytest.importorskip("dask.distributed")
pytest.importorskip("pyarrow")

from exolink.cli import main  # noqa: E402
from exolink.sweep import read_spec  # noqa: E402
from exolink.sweep.evaluate import check_columns, evaluate_designs, result_columns  # noqa: E402

from ._cli_helpers import refused_sweep  # noqa: E402
from ._sweep_report_helpers import SPEC  # noqa: E402
from .test_sweep import EXAMPLES  # noqa: E402


def _small(tmp_path, edit=lambda text: text, name="spec.toml"):
    """The report tests' small sweep (two motions, 48 designs), edited."""
    path = tmp_path / name
    path.write_text(edit(SPEC.format(model=EXAMPLES / "article.toml",
                                     motion=EXAMPLES / "article_motion.toml")))
    return path


def _per_kg_gait_and_reaction(text):
    """A body mass (per-kg columns), the second motion a gait cycle (% gait columns on it
    only), the base reaction."""
    return (text.replace('file = "', 'body_mass_kg = 75.0\nfile = "', 1)
            .replace('name = "walk61"', 'name = "walk61"\ngait_cycle = true')
            .replace("[objectives]", "[objectives]\nreaction = true"))


def _hold_drives(tmp_path):
    from .test_sweep_hold import DRIVES, MOTORS
    from .test_sweep_hold import SPEC as HOLD_SPEC

    (tmp_path / "motors.csv").write_text(MOTORS)
    (tmp_path / "drives.toml").write_text(DRIVES)
    path = tmp_path / "hold.toml"
    path.write_text(HOLD_SPEC.format(model=EXAMPLES / "article.toml",
                                     motion=EXAMPLES / "article_motion.toml"))
    return path


def _walker_with_bands(tmp_path):
    pytest.importorskip("ezc3d")
    from .test_sweep_gait_outputs import TEMPLATE, _write

    return _write(tmp_path, model=TEMPLATE, parameter='path = "exo.link_mass_kg"\n'
                  "values = [0.5, 1.0]")


@pytest.mark.parametrize("make", [
    lambda tmp_path: _small(tmp_path),
    lambda tmp_path: _small(tmp_path, _per_kg_gait_and_reaction),
    _hold_drives,
    _walker_with_bands,
], ids=["plain", "per-kg-gait-reaction", "hold", "walker-bands"])
def test_the_columns_known_from_the_spec_are_those_its_designs_get(tmp_path, make):
    """`result_columns` (the base model's evaluation) against the rows of each spec's
    first three designs (its fastest-varying parameters: in the small spec the speed and
    the catalogue), along every motion: the same columns in the same order, the same
    ones numbers."""
    spec = read_spec(make(tmp_path))
    frame = evaluate_designs(spec, spec.designs[:3])
    assert frame["valid"].all()
    skipped = {"design_key", "motion", *(p.path for p in spec.parameters)}
    columns = result_columns(spec)
    assert list(columns) == [c for c in frame.columns if c not in skipped]
    assert {c for c, kind in columns.items() if kind.kind == "f"} == {
        c for c in columns if frame[c].dtype.kind == "f"}
    assert {c for c, kind in columns.items() if kind.kind == "b"} == {
        c for c in columns if frame[c].dtype.kind == "b"}


def test_a_motion_that_is_no_gait_cycle_lacks_the_gait_columns(tmp_path):
    spec = read_spec(_small(tmp_path, _per_kg_gait_and_reaction))
    frame = evaluate_designs(spec, spec.designs[:2])
    at = [c for c in result_columns(spec) if c.endswith("_at_gait_pct")]
    assert len(at) == 7 and frame[frame["motion"] == "walk"][at].isna().all().all()
    assert frame[frame["motion"] == "walk61"][at].notna().all().all()


@pytest.mark.parametrize(("edit", "message"), [
    (lambda s: s.replace('rank = "motor_mass_kg"', 'rank = "motor_mass"'),
     "objectives.rank: motor_mass is not a results column"),
    (lambda s: s.replace('"positive_work_J"]', '"positive_work"]'),
     "objectives.pareto: positive_work is not a results column"),
    (lambda s: s.replace('rank = "motor_mass_kg"', 'rank = "peak_F_3_N"'),
     "objectives.rank: peak_F_3_N is not a results column"),  # the leg has F_1 and F_2
    (lambda s: s.replace("peak_electrical_power_W = 700.0", "peak_electrical_power = 700.0"),
     "constraints.max: peak_electrical_power is not a results column"),
    (lambda s: s.replace("[constraints]", '[constraints]\nmin = { motor_xi_1 = 1.0 }'),
     "constraints.min: motor_xi_1 is not a number"),  # a motor's name
    (lambda s: s.replace('rank = "motor_mass_kg"', 'rank = "drives.xi_1.lead"'),
     "objectives.rank: drives.xi_1.lead is a parameter"),
    (lambda s: s.replace('rank = "motor_mass_kg"', 'rank = "feasible_xi_1"'),
     "objectives.rank: feasible_xi_1 is not a number"),  # a flag
])
def test_an_objective_or_constraint_that_is_no_results_column_is_refused_before_the_sweep(
        tmp_path, capsys, monkeypatch, edit, message):
    """One line naming the spec, the key, the column and the numeric results columns;
    exit 2; nothing written; no cluster started (before, the whole sweep ran and then the
    ranking refused it, or a constraint's task failed on a worker)."""
    import exolink.sweep.run

    def no_cluster(*args, **kwargs):
        raise AssertionError("the sweep's cluster started")

    monkeypatch.setattr(exolink.sweep.run, "local_cluster", no_cluster)
    path = _small(tmp_path, edit)
    err = refused_sweep(path, tmp_path / "out", capsys)
    assert err.startswith(f"exolink: error: {path}: {message}; the numeric results columns "
                          "of this spec: "), err
    listed = err.split("of this spec: ")[1].split(", ")
    rows = evaluate_designs(read_spec(_small(tmp_path, name="good.toml")))
    numbers = [c for c in rows.columns if rows[c].dtype.kind == "f"
               and c not in ("links[0].proximal.length_m", "drives.xi_1.lead",
                             "motion.speed_factor")]
    assert listed == numbers and "positive_work_J" in listed and "motor_xi_1" not in listed


@pytest.mark.parametrize("where", ["rank", "constraints"])
def test_the_energy_per_km_without_a_stride_is_refused_when_the_spec_is_read(tmp_path,
                                                                            capsys, where):
    """Without ``[sizing] stride_m`` the column is NaN in every row: ranked or bounded by
    it, every design tied or infeasible (before: the sweep ran so)."""
    def edit(text):
        if where == "rank":
            return text.replace('rank = "motor_mass_kg"', 'rank = "energy_per_km_J"')
        return text.replace("peak_electrical_power_W = 700.0", "energy_per_km_J = 1e4")

    path = _small(tmp_path, edit)
    err = refused_sweep(path, tmp_path / "out", capsys)
    key = "objectives.rank" if where == "rank" else "constraints.max"
    assert err == (f"exolink: error: {path}: {key}: energy_per_km_J is per km walked, but no "
                   "stride is known ([sizing] stride_m, the distance walked per cycle [m])")
    with_stride = _small(tmp_path, lambda s: edit(s).replace(
        "[[motions]]", "[sizing]\nstride_m = 1.3\n[[motions]]", 1), "stride.toml")
    assert read_spec(with_stride).stride == 1.3


def test_a_scheduler_is_not_asked_either(tmp_path):
    """`run_sweep` with a scheduler's address checks before it connects (none listens)."""
    from exolink.errors import ArgumentError
    from exolink.sweep.run import run_sweep

    spec = read_spec(_small(tmp_path, lambda s: s.replace('rank = "motor_mass_kg"',
                                                          'rank = "motor_mass"')))
    with pytest.raises(ArgumentError, match="objectives.rank: motor_mass is not a results"):
        run_sweep(spec, tmp_path / "out", scheduler="tcp://127.0.0.1:1")
    assert not (tmp_path / "out").exists()
    check_columns(read_spec(_small(tmp_path, name="good.toml")))  # a good spec passes


def test_a_sweep_whose_every_design_is_refused_is_ranked_and_reported(tmp_path, capsys):
    """Invalid designs' rows have no results columns: the ranking, the PNGs and the page are
    of no feasible design (the ranking refused it as 'not a results column' before)."""
    pytest.importorskip("plotly")
    from ._sweep_report_helpers import page_data

    path = _small(tmp_path, lambda s: s.replace("values = [0.10, 0.12, 0.15, 0.18]",
                                                "values = [0.2, 0.25]"))
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out), "--workers", "1", "--report"]) == 0
    assert "24 designs x 2 motions, 0 feasible" in capsys.readouterr().out
    report = out / "report"
    assert (report / "ranked.csv").read_text().splitlines() == [
        "design_key,links[0].proximal.length_m,drives.xi_1.lead,motion.speed_factor,"
        "sizing.catalogue,motor_mass_kg,peak_F_1_N,positive_work_J,peak_electrical_power_W"]
    summary = json.loads((report / "summary.json").read_text())
    assert summary["invalid"] == 48 and summary["feasible_designs"] == 0
    data = page_data(report / "report.html")["sweep"]
    assert data["counts"]["invalid"] == 24 and data["counts"]["feasible"] == 0
    assert sum(n for _, n, _ in data["invalid"]) == 24
    assert {o["name"] for o in data["objectives"]} == {"motor_mass_kg", "peak_F_1_N",
                                                       "positive_work_J"}
    assert main(["report", str(out)]) == 0  # and again from the dataset


def _misspelt(tmp_path):
    return _small(tmp_path, lambda s: s.replace("peak_electrical_power_W = 700.0",
                                                "peak_electrical_power = 700.0"))


def _entry_points():
    from exolink.sweep.run import compute_sweep, prepare_workers, run_sweep, warm_up

    return {
        "evaluate_designs": lambda spec, out: evaluate_designs(spec, spec.designs[:2]),
        "warm_up": lambda spec, out: warm_up(spec),
        "prepare_workers": lambda spec, out: prepare_workers(object(), spec),  # no client
        "compute_sweep": lambda spec, out: compute_sweep(spec, out, object(), progress=False),
        "run_sweep": lambda spec, out: run_sweep(spec, out, scheduler="tcp://127.0.0.1:1"),
    }


@pytest.mark.parametrize("entry", list(_entry_points()))
def test_every_entry_point_refuses_a_misspelt_constraint_with_the_checks_line(tmp_path, entry):
    """Called directly, each refuses the spec before it computes, asks a worker or writes
    anything, with `check_columns`' one line (before, `evaluate_designs` and `warm_up`
    raised a bare KeyError from the constraint's evaluation, `compute_sweep` and
    `prepare_workers` sent it to the workers)."""
    from exolink.sweep.spec import SpecError

    with pytest.raises(SpecError) as expected:
        check_columns(read_spec(_misspelt(tmp_path)))
    assert "constraints.max: peak_electrical_power is not a results column" in str(
        expected.value)
    with pytest.raises(SpecError) as got:
        _entry_points()[entry](read_spec(_misspelt(tmp_path)), tmp_path / "out")
    assert str(got.value) == str(expected.value) and "\n" not in str(got.value)
    assert not (tmp_path / "out").exists()


def test_a_sweep_checks_its_spec_once_and_its_tasks_not_at_all(tmp_path, monkeypatch):
    """`run_sweep` checks before its cluster; `prepare_workers` and `compute_sweep`, which
    it calls, find the spec checked (the check evaluates the base model: 0.3 s in a fresh
    process); a task, on a worker's copy of the spec, does not check it."""
    import pickle

    import exolink.sweep.evaluate
    from exolink.sweep.run import _evaluate_batch, _load_kernels, run_sweep

    calls = []
    real = exolink.sweep.evaluate.result_columns

    def counted(spec):
        calls.append(spec)
        return real(spec)

    monkeypatch.setattr(exolink.sweep.evaluate, "result_columns", counted)
    spec = read_spec(_small(tmp_path))
    frame = run_sweep(spec, tmp_path / "out", workers=1, progress=False)
    assert len(frame) == 2 * len(spec.designs) and calls == [spec]
    copy = pickle.loads(pickle.dumps(spec))  # as a worker holds it
    assert _load_kernels(copy) == 1 and _evaluate_batch(copy, [0, 1])[0] == 2
    assert calls == [spec]
    check_columns(copy)  # another object: checked afresh
    assert calls == [spec, copy]


def test_a_spec_whose_constraints_change_after_its_check_is_checked_again(tmp_path):
    """The check remembers a spec with the columns it named: a constraint added in code
    afterwards (its constraints are dicts) is refused, not passed as remembered (which
    let a misspelt column reach the evaluation's bare KeyError)."""
    from exolink.sweep.spec import SpecError

    spec = read_spec(_small(tmp_path))
    check_columns(spec)
    check_columns(spec)  # remembered: passes again
    spec.limits["peak_electrical_powr_W"] = 1.0  # misspelt, added after the check
    with pytest.raises(SpecError, match=r"constraints\.max: peak_electrical_powr_W is not a "
                       r"results column"):
        check_columns(spec)


def test_ranking_a_frame_of_valid_designs_without_an_objective_is_refused(tmp_path):
    """`ranked` of a caller's own frame, whose valid rows lack an objective's column,
    refuses it in one line (it ranked them on a column of NaN; a sweep whose every
    design is invalid, whose rows have no results columns, is still ranked: above)."""
    from exolink.errors import ArgumentError
    from exolink.sweep.ranking import ranked

    spec = read_spec(_small(tmp_path))
    rows = evaluate_designs(spec, spec.designs[:3])
    with pytest.raises(ArgumentError, match=r"objectives: motor_mass_kg is not a results "
                       r"column"):
        ranked(spec, rows.drop(columns=["motor_mass_kg"]))
