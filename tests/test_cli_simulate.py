"""``exolink simulate``: output files, input kinds, one-line errors with exit code 2."""

from pathlib import Path

import numpy as np
import pytest

from exolink.article import article_chain, walking_law
from exolink.cli import main
from exolink.io.tables import read_table, write_table
from exolink.synthesis import synthesize


def _one_line_error(capsys, argv, *needles):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    for needle in needles:
        assert needle in err
    return err


def test_article_ballistic_writes_states_energy_and_kinogram(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["simulate", "--article", "--t-end", "1", "--axial-inertia", "1e-3",
                 "--samples", "51", "--out", str(out)]) == 0
    assert "xi_1 reached 0" in capsys.readouterr().out
    for name in ("states.csv", "energy.png", "kinogram.png"):
        assert (out / name).stat().st_size > 0
    cols = read_table(out / "states.csv")
    chain = article_chain(1e-3)
    assert list(cols) == ["t", *chain.coordinates, *("qd_" + c for c in chain.coordinates),
                          *chain.forces, "T", "Pi", "E", "W"]
    assert len(cols["t"]) == 51
    q0, qd0, _ = walking_law().evaluate(0.0)
    assert cols["beta_1"][0] == q0[1] and cols["qd_xi_2"][0] == qd0[6]
    assert np.abs(cols["E"] - cols["E"][0]).max() < 1e-8 * abs(cols["E"][0])


def test_controls_table_and_tracking(tmp_path, capsys):
    law = walking_law()
    table = tmp_path / "controls.csv"
    synthesize(article_chain(5e-3), law, law.times(37)).to_csv(table)
    for inputs in (str(table), "track"):
        out = tmp_path / inputs.replace("/", "_")
        assert main(["simulate", "--article", "--inputs", inputs, "--t-end", "0.05",
                     "--axial-inertia", "5e-3", "--spline-degree", "5", "--out", str(out)]) == 0
        cols = read_table(out / "states.csv")
        assert np.abs(cols["W"]).max() > 0  # the drives did work
    capsys.readouterr()


def test_thin_links_are_refused(tmp_path, capsys):
    _one_line_error(capsys, ["simulate", "--article", "--t-end", "1", "--out", str(tmp_path)],
                    "axial inertia", "--axial-inertia")
    assert not (tmp_path / "states.csv").exists()


@pytest.mark.parametrize("argv, needle", [
    (["--article", "--t-end", "-1"], "--t-end"),
    (["--article", "--t-end", "0"], "--t-end"),
    (["--t-end", "1"], "--article"),
    (["--article", "--t-end", "1", "--inputs", "nosuch.csv"], "nosuch.csv"),
    (["--article", "--t-end", "1", "--inputs", "track"], "0.36"),
    (["--article", "--t-end", "1", "--method", "Euler"], "--method"),
])
def test_bad_arguments(tmp_path, capsys, argv, needle):
    _one_line_error(capsys, ["simulate", *argv, "--axial-inertia", "5e-3",
                             "--out", str(tmp_path / "o")], needle)


def test_model_file_with_a_controls_table(tmp_path, capsys):
    """--model: the initial state is the table's first row (velocities: spline slope)."""
    model = Path(__file__).resolve().parents[1] / "examples" / "article.toml"
    law = walking_law()
    table = tmp_path / "controls.csv"
    synthesize(article_chain(5e-3), law, law.times(361)).to_csv(table)
    out = tmp_path / "model"
    assert main(["simulate", "--model", str(model), "--axial-inertia", "5e-3", "--inputs",
                 str(table), "--t-end", "0.02", "--out", str(out)]) == 0
    cols = read_table(out / "states.csv")
    q0, qd0, _ = law.evaluate(0.0)
    chain = article_chain(5e-3)
    assert np.array_equal([cols[c][0] for c in chain.coordinates], q0)
    # the spline's slope through 361 samples approximates the law's velocity
    assert np.abs(np.array([cols["qd_" + c][0] for c in chain.coordinates]) - qd0).max() < 1e-4
    capsys.readouterr()
    _one_line_error(capsys, ["simulate", "--model", str(model), "--axial-inertia", "5e-3",
                             "--t-end", "0.02", "--out", str(out)], "--inputs CONTROLS.csv")


def test_model_run_starts_at_the_table_first_time(tmp_path):
    """A table that starts at t0 != 0 is replayed from t0 with the state of its first row."""
    model = Path(__file__).resolve().parents[1] / "examples" / "article.toml"
    law = walking_law()
    controls = synthesize(article_chain(5e-3), law, law.times(61))
    shifted = tmp_path / "shifted.csv"
    table = controls.table().copy()
    table[:, 0] += 0.1
    write_table(shifted, controls.columns, table)
    out = tmp_path / "shifted"
    assert main(["simulate", "--model", str(model), "--axial-inertia", "5e-3", "--inputs",
                 str(shifted), "--t-end", "0.12", "--out", str(out)]) == 0
    cols = read_table(out / "states.csv")
    assert cols["t"][0] == 0.1
    assert cols["beta_1"][0] == controls.q[0, 1]
    # the forces the run applies at its start are the table's first row
    assert cols["M_beta_1"][0] == pytest.approx(controls.Q[0, 1], rel=1e-12)


def test_a_states_table_drives_a_replay_with_its_own_velocities(tmp_path):
    """states.csv (with qd_ columns, T, Pi, E, W) is a controls table for simulate."""
    first = tmp_path / "first"
    assert main(["simulate", "--article", "--axial-inertia", "5e-3", "--inputs", "track",
                 "--t-end", "0.05", "--out", str(first)]) == 0
    model = Path(__file__).resolve().parents[1] / "examples" / "article.toml"
    second = tmp_path / "second"
    assert main(["simulate", "--model", str(model), "--axial-inertia", "5e-3", "--inputs",
                 str(first / "states.csv"), "--t-end", "0.01", "--out", str(second)]) == 0
    a, b = read_table(first / "states.csv"), read_table(second / "states.csv")
    assert b["qd_beta_1"][0] == a["qd_beta_1"][0]  # exact, not a spline slope


def test_model_tracks_a_motion_file(tmp_path):
    """--model with --motion and --inputs track: computed torque keeps the chain on the
    motion (started on it, with an exact model the error stays at integration level)."""
    from exolink import Chain
    from exolink.motion import load_motion

    examples = Path(__file__).resolve().parents[1] / "examples"
    out = tmp_path / "track"
    assert main(["simulate", "--model", str(examples / "planar_leg.toml"), "--motion",
                 str(examples / "planar_motion.toml"), "--inputs", "track", "--t-end", "0.2",
                 "--out", str(out)]) == 0
    cols = read_table(out / "states.csv")
    chain = Chain.from_toml(examples / "planar_leg.toml")
    motion = load_motion(examples / "planar_motion.toml")
    q_ref, _, _ = motion.evaluate(cols["t"])
    order = [motion.coordinates.index(c) for c in chain.coordinates]
    q = np.column_stack([cols[c] for c in chain.coordinates])
    assert np.abs(q - q_ref[:, order]).max() < 1e-6


def test_deprecated_drives_option_warns_and_maps(tmp_path, capsys):
    """--drives (one more release) warns on stderr and writes what --inputs writes."""
    law = walking_law()
    table = tmp_path / "controls.csv"
    synthesize(article_chain(5e-3), law, law.times(37)).to_csv(table)
    base = ["simulate", "--article", "--axial-inertia", "5e-3", "--t-end", "0.02",
            "--samples", "11"]
    assert main([*base, "--inputs", str(table), "--out", str(tmp_path / "new")]) == 0
    new = capsys.readouterr()
    assert new.err == ""
    assert main([*base, "--drives", str(table), "--out", str(tmp_path / "old")]) == 0
    old = capsys.readouterr()
    assert "--drives is deprecated" in old.err and "--inputs" in old.err
    assert old.out == new.out.replace(str(tmp_path / "new"), str(tmp_path / "old"))
    assert ((tmp_path / "old" / "states.csv").read_bytes()
            == (tmp_path / "new" / "states.csv").read_bytes())
    assert main([*base, "--drives", "none", "--inputs", "none", "--out", str(tmp_path)]) == 2
    assert "cannot be combined" in capsys.readouterr().err
