"""Maximized sweep objectives (``[objectives] maximize``): ranking, Pareto front, key.

The ranking and the front of a small sweep (the article's leg along two motions) for
every pair of directions, against a sort and a brute-force non-dominated filter written
here; the walker's designs ranked by how well their knee moment tracks Winter's band;
the command's printed ranking, ``ranked.csv`` and ``summary.json``; a resumed sweep with
another direction refused as another sweep (as one with other constraints is); the other
spellings of a direction refused with one line, exit 2, nothing written.
"""

import csv
import dataclasses
import json
import math

import numpy as np
import pytest

pytest.importorskip("dask.distributed")
pytest.importorskip("pyarrow")

from exolink.cli import main  # noqa: E402
from exolink.sweep import read_spec  # noqa: E402
from exolink.sweep.evaluate import evaluate_designs  # noqa: E402
from exolink.sweep.plots import pareto_front  # noqa: E402
from exolink.sweep.ranking import ranked  # noqa: E402

from ._cli_helpers import refused_sweep  # noqa: E402
from ._sweep_report_helpers import SPEC, front_by_dominance  # noqa: E402
from .test_sweep import EXAMPLES  # noqa: E402

X, Y = "peak_F_1_N", "positive_work_J"


def _write(tmp_path, objectives='rank = "motor_mass_kg"\npareto = ["peak_F_1_N", '
           '"positive_work_J"]\n', name="spec.toml"):
    """The report tests' small sweep (two motions, 48 designs), its ``[objectives]``
    replaced by ``objectives``."""
    text = SPEC.format(model=EXAMPLES / "article.toml", motion=EXAMPLES / "article_motion.toml")
    start, end = text.index("[objectives]"), text.index("[constraints]")
    path = tmp_path / name
    path.write_text(text[:start] + "[objectives]\n" + objectives + text[end:])
    return path


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    """The small sweep's spec and rows (`evaluate_designs`, no Dask)."""
    spec = read_spec(_write(tmp_path_factory.mktemp("maximize")))
    return spec, evaluate_designs(spec)


def _worst(frame, column, maximized):
    """Per design key (in design order): the worst value over the motions, by hand."""
    out = {}
    for key, value in zip(frame["design_key"], frame[column], strict=True):
        out.setdefault(key, []).append(float(value))
    return {k: (min(v) if maximized else max(v)) for k, v in out.items()}


@pytest.mark.parametrize("up", [(), (X,), (Y,), (X, Y)])
def test_ranking_and_front_for_every_pair_of_directions(small, up):
    """`ranked` and `pareto_front` against a sort and a pairwise dominance filter."""
    spec, frame = small
    for rank in (X, Y):
        space = dataclasses.replace(spec, rank=rank, pareto=(X, Y), maximize=up)
        table = ranked(space, frame)
        x, y = _worst(frame, X, X in up), _worst(frame, Y, Y in up)
        ok = frame.groupby("design_key", sort=False)["feasible"].all()
        keys = [k for k in x if ok[k]]
        assert 10 < len(keys) < len(x)  # some designs are not feasible
        order = list(range(len(keys)))
        sign = -1.0 if rank in up else 1.0
        order.sort(key=lambda j: (sign * (x if rank == X else y)[keys[j]], j))
        assert table["design_key"].tolist() == [keys[j] for j in order]
        assert table[X].tolist() == [x[k] for k in table["design_key"]]
        assert table[Y].tolist() == [y[k] for k in table["design_key"]]
        front = pareto_front(table[X].to_numpy(), table[Y].to_numpy(), (X in up, Y in up))
        got = {(table[X][j], table[Y][j]) for j in front}
        assert got == front_by_dominance([(x[k], y[k]) for k in keys], (X in up, Y in up))
        # every design at a front point is on it, designs tied on both objectives too
        at_front = {j for j in range(len(table)) if (table[X][j], table[Y][j]) in got}
        assert set(front.tolist()) == at_front and len(front) == len(set(front.tolist())) >= 1
        if up:  # the directions matter: not the front of both minimized
            assert got != front_by_dominance([(x[k], y[k]) for k in keys])
    # the two motions differ: a maximized objective's worst is its smallest, not largest
    assert _worst(frame, Y, True) != _worst(frame, Y, False)


def test_the_directions_are_part_of_the_design_key(tmp_path):
    """Another direction is another sweep (as other constraints are); not the order."""
    plain = read_spec(_write(tmp_path))
    up = read_spec(_write(tmp_path, 'pareto = ["peak_F_1_N", "positive_work_J"]\n'
                          'maximize = ["positive_work_J"]\n', "up.toml"))
    both = read_spec(_write(tmp_path, 'pareto = ["peak_F_1_N", "positive_work_J"]\n'
                            'maximize = ["positive_work_J", "peak_F_1_N"]\n', "both.toml"))
    swapped = read_spec(_write(tmp_path, 'pareto = ["peak_F_1_N", "positive_work_J"]\n'
                               'maximize = ["peak_F_1_N", "positive_work_J"]\n', "sw.toml"))
    design = plain.designs[0]
    keys = [s.design_key(design) for s in (plain, up, both)]
    assert len(set(keys)) == 3 and swapped.design_key(design) == keys[2]
    assert up.maximize == ("positive_work_J",) and plain.maximize == ()


def test_the_command_prints_and_writes_the_ranking_and_refuses_another_direction(
        tmp_path, capsys):
    """``exolink sweep``: the printed ranking, ``ranked.csv`` best first by the maximized
    rank; the same ``--out`` with the objective minimized is refused, nothing written."""
    path = _write(tmp_path, 'rank = "positive_work_J"\npareto = ["peak_F_1_N", '
                  '"positive_work_J"]\nmaximize = ["positive_work_J"]\n')
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out), "--workers", "1", "--top", "3"]) == 0
    printed = capsys.readouterr().out
    assert "ranked by positive_work_J (maximized), the worst motion per design" in printed
    with open(out / "report" / "ranked.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    spec = read_spec(path)
    frame = evaluate_designs(spec)
    worst = _worst(frame, Y, True)
    ok = frame.groupby("design_key", sort=False)["feasible"].all()
    best = sorted((k for k in worst if ok[k]), key=lambda k: -worst[k])
    assert [r["design_key"] for r in rows] == best
    assert [float(r[Y]) for r in rows] == pytest.approx([worst[k] for k in best], rel=1e-12)
    summary = json.loads((out / "report" / "summary.json").read_text())
    assert summary["maximize"] == ["positive_work_J"] and summary["best"][0]["design_key"] \
        == best[0]
    parts = sorted(p.name for p in (out / "results").iterdir())
    before = {p: (out / "results" / p).stat().st_mtime_ns for p in parts}
    minimized = _write(tmp_path, 'rank = "positive_work_J"\n', "minimized.toml")
    assert main(["sweep", str(minimized), "--out", str(out), "--workers", "1"]) == 2
    err = capsys.readouterr().err.strip()
    assert "a result of another sweep spec" in err and "\n" not in err, err
    assert {p.name: p.stat().st_mtime_ns for p in (out / "results").iterdir()} == before


@pytest.mark.parametrize("objectives, message", [
    ('rank = { column = "positive_work_J", sense = "max" }\n',
     "objectives.rank = {'column': 'positive_work_J', 'sense': 'max'}: an objective is a "
     'column name; its direction is [objectives] maximize = ["column"] (the others are '
     "minimized)"),
    ('rank = "-positive_work_J"\n',
     "objectives.rank = '-positive_work_J': an objective is a column name"),
    ('pareto = ["+peak_F_1_N", "positive_work_J"]\n',
     "objectives.pareto = '+peak_F_1_N': an objective is a column name"),
    ('maximize = "positive_work_J"\n',
     "objectives.maximize = 'positive_work_J' must be a list of distinct column names"),
    ('pareto = ["peak_F_1_N", "positive_work_J"]\nmaximize = ["positive_work_J", '
     '"positive_work_J"]\n',
     "objectives.maximize = ['positive_work_J', 'positive_work_J'] must be a list of "
     "distinct column names"),
    ('rank = "motor_mass_kg"\nmaximize = ["band_correlation_M_beta_1"]\n',
     "objectives.maximize: band_correlation_M_beta_1 is not an objective (rank or pareto: "
     "motor_mass_kg, positive_work_J)"),
    ('rank = "motor_mass_kg"\nsense = "max"\n',
     "[objectives]: unknown key(s) sense (allowed: rank, pareto, maximize, reaction)"),
    ('minimize = ["motor_mass_kg"]\n',
     "[objectives]: unknown key(s) minimize (allowed: rank, pareto, maximize, reaction)"),
])
def test_other_spellings_of_a_direction_are_refused(tmp_path, capsys, objectives, message):
    """One line naming the file, the key and the value; exit 2; nothing written."""
    path = _write(tmp_path, objectives)
    err = refused_sweep(path, tmp_path / "out", capsys)
    assert err.startswith(f"exolink: error: {path}: {message}"), err


def test_the_walker_ranked_by_how_well_its_knee_tracks_the_band(tmp_path):
    """The designer's question: the best correlation with Winter's knee band first, each
    design's worst cycle its smallest correlation; the front with the motor mass."""
    pytest.importorskip("ezc3d")
    from .test_sweep_gait_outputs import GAIT, SAMPLES, TEMPLATE, WALKER_SPEC

    column = "band_correlation_knee_extensor_moment_Nmkg"
    text = WALKER_SPEC.format(model=TEMPLATE, gait=GAIT, samples=SAMPLES, parameter=(
        'path = "exo.link_mass_kg"\nvalues = [0.5, 1.0, 2.0]'))
    text = text.replace("cycle = 1\n", "cycle = [1, 2]\n")
    start = text.index("[objectives]")
    text = text[:start] + (f'[objectives]\nrank = "{column}"\npareto = ["{column}", '
                           f'"motor_mass_kg"]\nmaximize = ["{column}"]\n')
    path = tmp_path / "spec.toml"
    path.write_text(text)
    spec = read_spec(path)
    frame = evaluate_designs(spec)
    assert frame["motion"].nunique() == 2 and frame["feasible"].all()
    table = ranked(spec, frame)
    worst = _worst(frame, column, True)
    assert table["design_key"].tolist() == sorted(worst, key=lambda k: -worst[k])
    assert table[column].tolist() == sorted(worst.values(), reverse=True)
    assert not math.isclose(*table[column].iloc[:2])
    # lighter links keep the knee moment closer to the band's shape
    assert table["exo.link_mass_kg"].tolist() == [0.5, 1.0, 2.0]
    mass = _worst(frame, "motor_mass_kg", False)
    front = pareto_front(table[column].to_numpy(), table["motor_mass_kg"].to_numpy(),
                         (True, False))
    keys = table["design_key"].tolist()
    assert {(table[column][j], table["motor_mass_kg"][j]) for j in front} == \
        front_by_dominance([(worst[k], mass[k]) for k in keys], (True, False))
    assert np.all(np.diff(table[column].to_numpy()[front]) < 0)  # best correlation first
