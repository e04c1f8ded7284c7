"""``synthesize --loads``, a base from the motion, the reaction columns; ``simulate --loads``."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import exolink as ex
from exolink.article import walking_law
from exolink.cli import main
from exolink.names import REACTION_COLUMNS
from exolink.synthesis import Controls, synthesize

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
ARTICLE = ["--model", str(EXAMPLES / "article.toml"),
           "--motion", str(EXAMPLES / "article_motion.toml")]


def columns(path: Path) -> dict[str, np.ndarray]:
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    data = np.array([[float(c) for c in r] for r in rows[1:]])
    return {name: data[:, k] for k, name in enumerate(rows[0])}


def test_synthesize_with_loads_writes_the_reaction(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["synthesize", *ARTICLE, "--loads", str(EXAMPLES / "article_loads.csv"),
                 "--out", str(out), "--samples", "37"]) == 0
    assert "base reaction on link 1" in capsys.readouterr().out
    got = columns(out / "controls.csv")
    chain = ex.Chain.from_toml(EXAMPLES / "article.toml")
    assert list(got)[-6:] == list(REACTION_COLUMNS) == [
        "reaction_Fx_N", "reaction_Fy_N", "reaction_Fz_N",
        "reaction_Mx_Nm", "reaction_My_Nm", "reaction_Mz_Nm"]
    # the loads' rows are at t = 0, 0.02, ...: every second sample of 37 on [0, 0.36]
    raw = columns(EXAMPLES / "article_loads.csv")
    rows = np.arange(0, 37, 2)
    np.testing.assert_allclose(got["t"][rows], raw["t"], rtol=0, atol=1e-15)
    t = raw["t"]
    zero = 0 * t
    hand = [ex.Load(2, 2, point=(0.0, 0.0, 0.1),
                    force=np.column_stack([raw["strap.Fx_N"], zero, zero])),
            ex.Load(1, 1, world_point=np.column_stack([raw["push.wx_m"], zero, zero]),
                    force=np.column_stack([zero, zero, raw["push.Fz_N"]]),
                    moment=np.column_stack([zero, raw["push.My_Nm"], zero]))]
    q = np.column_stack([got[c][rows] for c in chain.coordinates])
    _, qd, qdd = walking_law().evaluate(got["t"][rows])
    Q = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, loads=hand)
    R = ex.base_reaction(chain, q=q, qd=qd, qdd=qdd, loads=hand)
    np.testing.assert_allclose(np.column_stack([got[f][rows] for f in chain.forces]), Q,
                               rtol=0, atol=1e-9)
    np.testing.assert_allclose(np.column_stack([got[c][rows] for c in REACTION_COLUMNS]), R,
                               rtol=0, atol=1e-9)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["base_reaction"]["units"]["reaction_Fz_N"] == "N"
    assert summary["base_reaction"]["units"]["reaction_My_Nm"] == "N*m"
    for c in REACTION_COLUMNS:
        assert summary["base_reaction"]["columns"][c]["peak"] == np.abs(got[c]).max()
    back = Controls.read_csv(out / "controls.csv")
    assert back.reaction is not None and back.reaction.shape == (37, 6)


def test_without_loads_or_a_moving_base_nothing_new_is_written(tmp_path):
    assert main(["synthesize", *ARTICLE, "--out", str(tmp_path), "--samples", "5"]) == 0
    assert not any(c in (tmp_path / "controls.csv").read_text() for c in REACTION_COLUMNS)
    assert "base_reaction" not in json.loads((tmp_path / "summary.json").read_text())


def test_a_leg_hung_from_a_moving_hip(tmp_path):
    assert main(["synthesize", "--model", str(EXAMPLES / "hung_leg.toml"), "--motion",
                 str(EXAMPLES / "hung_leg_motion.toml"), "--out", str(tmp_path),
                 "--samples", "13"]) == 0
    got = columns(tmp_path / "controls.csv")
    chain = ex.Chain.from_toml(EXAMPLES / "article.toml")
    t = got["t"]
    w = 2 * np.pi / 0.72
    # the file's base by hand: x = 1.2 t, z = 0.9 + 0.02 cos(2 w t), roll = pi,
    # pitch = 0.1 sin(w t), yaw = 0, so omega = pitch' e_y
    zero = 0 * t
    base = ex.BaseMotion(
        position=np.column_stack([1.2 * t, zero, 0.9 + 0.02 * np.cos(2 * w * t)]),
        rotation=Rotation.from_euler("xyz", np.column_stack(
            [np.pi + zero, 0.1 * np.sin(w * t), zero])).as_matrix(),
        velocity=np.column_stack([1.2 + zero, zero, -0.04 * w * np.sin(2 * w * t)]),
        angular_velocity=np.column_stack([zero, 0.1 * w * np.cos(w * t), zero]),
        acceleration=np.column_stack([zero, zero, -0.08 * w**2 * np.cos(2 * w * t)]),
        angular_acceleration=np.column_stack([zero, -0.1 * w**2 * np.sin(w * t), zero]))
    q, qd, qdd = walking_law().evaluate(t)
    Q = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, base=base)
    np.testing.assert_allclose(np.column_stack([got[f] for f in chain.forces]), Q,
                               rtol=0, atol=1e-9)
    np.testing.assert_allclose(np.column_stack([got[c] for c in REACTION_COLUMNS]),
                               ex.base_reaction(chain, q=q, qd=qd, qdd=qdd, base=base),
                               rtol=0, atol=1e-9)
    # hanging: the drives pull (the article's standing leg pushes)
    assert np.all(got["F_1"] < 0) and np.all(got["F_2"] < 0)


def _bad(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


GOOD = (EXAMPLES / "article_loads.csv").read_text()


@pytest.mark.parametrize(("make", "words"), [
    (lambda p: _bad(p, "l.csv", GOOD.replace(",2,2,", ",3,2,")),
     ["l.csv", "load 'strap'", "strap.link = 3", "2 links"]),
    (lambda p: _bad(p, "l.csv", "\n".join(GOOD.splitlines()[:11]) + "\n"),
     ["l.csv", "does not cover", "0.36"]),
    (lambda p: _bad(p, "l.csv", GOOD.replace("strap.Fy_N", "strap.Fy_kN")),
     ["l.csv", "'strap.Fy_kN'", "unknown"]),
    (lambda p: _bad(p, "l.csv", GOOD.replace("0.1,-5.209445", "0.1,nan")),
     ["l.csv", "'strap.Fx_N'", "'nan'"]),
    (lambda p: p / "missing.csv", ["--loads", "no such file"]),
    (lambda p: _bad(p, "l.csv", GOOD.replace("strap.section,", "strap.section,strap.attachment,")
                    .replace(",2,2,", ",2,2,1,")),
     ["l.csv", "load 'strap'", "strap.attachment = 1", "link 2 has 0 attachments"]),
])
def test_bad_loads_are_one_line_exit_2_and_the_old_set_stays(tmp_path, capsys, make, words):
    out = tmp_path / "out"
    assert main(["synthesize", *ARTICLE, "--out", str(out), "--samples", "5"]) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    capsys.readouterr()
    assert main(["synthesize", *ARTICLE, "--loads", str(make(tmp_path)), "--out", str(out),
                 "--samples", "9"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    for word in words:
        assert word in err, err
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before


@pytest.mark.parametrize(("model", "motion", "words"), [
    ("article.toml", "hung_leg_motion.toml", ["base channels", "fixed"]),
    ("hung_leg.toml", "article_motion.toml", ["'motion'", "no base_ channels"]),
])
def test_a_base_that_the_files_disagree_on_is_refused(tmp_path, capsys, model, motion, words):
    out = tmp_path / "out"
    assert main(["synthesize", "--model", str(EXAMPLES / model), "--motion",
                 str(EXAMPLES / motion), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and all(w in err for w in words)
    assert not out.exists()


def _states(out):
    return np.genfromtxt(out / "states.csv", delimiter=",", names=True)


def test_simulate_takes_the_loads_table(tmp_path, capsys):
    """The table's loads move the leg; the energy balance holds with their power; the
    CLI gives what the library gives."""
    from exolink import simulate
    from exolink.article import article_chain, walking_law
    from exolink.loads_table import read_loads

    base = ["simulate", "--article", "--axial-inertia", "5e-3", "--t-end", "0.05"]
    assert main([*base, "--out", str(tmp_path / "plain")]) == 0
    assert main([*base, "--loads", str(EXAMPLES / "article_loads.csv"),
                 "--out", str(tmp_path / "loaded")]) == 0
    capsys.readouterr()
    plain, loaded = _states(tmp_path / "plain"), _states(tmp_path / "loaded")
    assert abs(loaded["beta_1"][-1] - plain["beta_1"][-1]) > 1e-6  # the loads act
    assert np.abs(loaded["E"] - loaded["E"][0] - loaded["W"]).max() < 1e-8
    chain = article_chain(axial_inertia=5e-3)
    q0, qd0, _ = walking_law().evaluate(0.0)
    sim = simulate(chain, (0.0, 0.05), q0=q0, qd0=qd0,
                   loads=read_loads(EXAMPLES / "article_loads.csv"))
    assert np.allclose(sim.q[-1], [loaded[c][-1] for c in chain.coordinates], atol=1e-9)


def test_simulate_loads_bad_table_writes_nothing(tmp_path, capsys):
    out = tmp_path / "out"
    bad = _bad(tmp_path, "l.csv", GOOD.replace(",2,2,", ",3,2,"))
    assert main(["simulate", "--article", "--axial-inertia", "5e-3", "--t-end", "0.05",
                 "--loads", str(bad), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "strap.link = 3" in err
    assert not out.exists()


def test_simulate_hangs_the_leg_from_the_motions_base(tmp_path, capsys):
    """A model whose [base] is the motion's: the simulation runs with that base (as the
    library does with ``base=law.base``) and its energy balance holds."""
    from exolink import Chain, TrackingController, simulate
    from exolink.motion import load_motion

    out = tmp_path / "out"
    args = ["simulate", "--model", str(EXAMPLES / "hung_leg.toml"), "--motion",
            str(EXAMPLES / "hung_leg_motion.toml"), "--axial-inertia", "5e-3",
            "--inputs", "track", "--t-end", "0.05", "--out", str(out)]
    assert main(args) == 0
    capsys.readouterr()
    states = _states(out)
    assert np.abs(states["E"] - states["E"][0] - states["W"]).max() < 1e-8
    chain = Chain.from_toml(EXAMPLES / "hung_leg.toml").with_axial_inertia(5e-3)
    law = load_motion(EXAMPLES / "hung_leg_motion.toml")
    q0, qd0, _ = law.evaluate(law.t_start)
    sim = simulate(chain, (law.t_start, 0.05), q0=q0, qd0=qd0, base=law.base,
                   inputs=TrackingController(law))
    assert np.allclose(sim.q[-1], [states[c][-1] for c in chain.coordinates], atol=1e-9)
    fixed = ["simulate", "--model", str(EXAMPLES / "hung_leg.toml"), "--axial-inertia", "5e-3",
             "--inputs", "track", "--t-end", "0.05", "--out", str(tmp_path / "no")]
    assert main(fixed) == 2  # a motion base without a motion
    assert "give --motion" in capsys.readouterr().err


def _overflowing(tmp_path: Path, source: str, old: str, new: str) -> Path:
    text = (EXAMPLES / source).read_text()
    assert old in text
    path = tmp_path / "overflow.toml"
    path.write_text(text.replace(old, new))
    return path


OVERFLOWS = [
    ("hung_leg.toml", "hung_leg_motion.toml", 'roll_rad = "pi"', 'roll_rad = "1e300*t"'),
    ("article.toml", "article_motion.toml", 'gamma_1 = "j3*cos(w*t)"', 'gamma_1 = "1e200*t"'),
]


@pytest.mark.parametrize(("model", "source", "old", "new"), OVERFLOWS)
def test_an_overflowing_motion_is_refused_by_the_library(tmp_path, model, source, old, new):
    from exolink.motion.files import load_motion

    chain = ex.Chain.from_toml(EXAMPLES / model)
    motion = load_motion(_overflowing(tmp_path, source, old, new))
    with pytest.raises(ex.MotionError, match=r"^M_alpha_1 = nan N\*m at t = 0\.0 s is not "
                                             r"finite"):
        synthesize(chain, motion, motion.times(9))


def test_a_non_finite_reaction_alone_is_named(monkeypatch):
    """Forces finite, a reaction column not: that column and its time are named."""
    from exolink import synthesis

    chain = ex.Chain.from_toml(EXAMPLES / "article.toml")
    real = synthesis.base_reaction

    def reaction(*args, **kwargs):
        out = real(*args, **kwargs).copy()
        out[3, 4] = np.inf
        return out

    monkeypatch.setattr(synthesis, "base_reaction", reaction)
    t = np.array([0.0, 0.1, 0.2, 0.25, 0.3, 0.36])
    with pytest.raises(ex.MotionError, match=r"^reaction_My_Nm = inf N\*m at t = 0\.25 s"):
        synthesize(chain, walking_law(), t, loads=[ex.Load(1, 1, point=(0, 0, 0.1),
                                                             force=(1.0, 0.0, 0.0))])


@pytest.mark.parametrize(("model", "source", "old", "new"), OVERFLOWS)
def test_an_overflowing_motion_is_one_line_exit_2_nothing_written(tmp_path, capsys, model,
                                                                   source, old, new):
    out = tmp_path / "out"
    motion = _overflowing(tmp_path, source, old, new)
    assert main(["synthesize", "--model", str(EXAMPLES / model), "--motion", str(motion),
                 "--out", str(out), "--samples", "9"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    assert "M_alpha_1 = nan N*m at t = 0.0 s is not finite" in err
    assert not out.exists()
