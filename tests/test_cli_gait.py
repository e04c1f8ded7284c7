"""``exolink synthesize`` with gait-lab files: .mot and C3D motions, C3D force plates,
the end-effect warning in the output and in summary.json; bad input exits 2, writes
nothing."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from exolink.article import walking_law
from exolink.cli import main
from exolink.gait import source as gait_source
from exolink.io.storage import write_storage
from exolink.names import is_length

from ._gait_files import PLATE_CORNERS_MM, write_c3d

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
MODEL = ["--model", str(EXAMPLES / "article.toml")]
LAW = walking_law()


def _mot(path, t):
    q = LAW.evaluate(t)[0]
    data = np.column_stack([q[:, k] if is_length(n) else np.degrees(q[:, k])
                            for k, n in enumerate(LAW.coordinates)])
    write_storage(path, t, data, LAW.coordinates, in_degrees=True)
    return path


def _csv(path, t, q, header=None):
    names = header or ",".join(("t", *LAW.coordinates))
    rows = "\n".join(",".join(repr(float(x)) for x in (tt, *qq)) for tt, qq in zip(t, q,
                                                                                  strict=True))
    path.write_text(names + "\n" + rows + "\n")
    return path


def test_mot_motion_through_synthesize(tmp_path, capsys):
    mot = _mot(tmp_path / "walk.mot", np.arange(-72, 145) / 200)
    out = tmp_path / "out"
    assert main(["synthesize", *MODEL, "--motion", str(mot), "--lowpass", "20", "--crop", "0",
                 "0.36", "--samples", "37", "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    # 37 samples of a 20 Hz low-pass: the article's 226.7 N*m to 1 %
    assert summary["forces"]["M_beta_1"]["peak"] == pytest.approx(226.7, rel=1e-2)
    # the article's F_1 rises to its peak at t_k itself: a non-periodic fit flags it
    assert [w.split(":")[0] for w in summary["warnings"]] == ["F_1"]
    assert "exolink: warning: F_1: peak" in capsys.readouterr().err


def test_end_effect_spike_warns_and_periodic_data_does_not(tmp_path, capsys):
    t = np.linspace(0.0, 0.36, 37)
    q = LAW.evaluate(t)[0]
    q[1, 1] += 0.02  # a 1-degree glitch next to the start of a non-periodic fit
    motion = _csv(tmp_path / "spike.csv", t, q)
    out = tmp_path / "spike"
    assert main(["synthesize", *MODEL, "--motion", str(motion), "--samples", "361",
                 "--out", str(out)]) == 0
    err = capsys.readouterr().err
    summary = json.loads((out / "summary.json").read_text())  # valid JSON
    flagged = {w.split(":")[0] for w in summary["warnings"]}
    assert "M_beta_1" in flagged
    line = next(w for w in summary["warnings"] if w.startswith("M_beta_1"))
    assert "first 2 % of the non-periodic interval [0, 0.36] s" in line and "end effect" in line
    assert f"exolink: warning: {line}" in err
    # the same law over one whole period, fitted as periodic: nothing to warn about
    t = np.linspace(0.0, 0.72, 73)
    q = LAW.evaluate(t)[0]
    q[-1] = q[0]
    _csv(tmp_path / "period.csv", t, q)
    (tmp_path / "period.toml").write_text('kind = "sampled"\ncsv = "period.csv"\n'
                                          "periodic = true\n")
    out = tmp_path / "period"
    assert main(["synthesize", *MODEL, "--motion", str(tmp_path / "period.toml"),
                 "--samples", "73", "--out", str(out)]) == 0
    assert json.loads((out / "summary.json").read_text())["warnings"] == []
    assert "warning" not in capsys.readouterr().err


RATE = 100.0


def _trial(path, **extra):
    """A C3D trial: left Plug-in Gait angles moving the article's leg (through the
    stand-in adapter below), two left foot strikes, one plate under the left foot."""
    frames = 150
    t = np.arange(frames) / RATE
    hip = 15 * np.sin(2 * np.pi * t / 1.2)
    points = {f"L{j}Angles": np.column_stack([hip, 0 * t, 0 * t])
              for j in ("Pelvis", "Hip", "Knee", "Ankle")}
    ta = np.arange(frames * 10) / 1000
    fz = 700 * np.clip(np.sin(np.pi * (ta - 0.2) / 0.6), 0, None) * (ta < 0.8)
    zero = 0 * ta
    analogs = {"Fx": zero, "Fy": zero, "Fz": fz, "Mx": -200 * fz, "My": -250 * fz, "Mz": zero}
    events = [("Foot Strike", "Left", 0.2), ("Foot Off", "Left", 0.8),
              ("Foot Strike", "Left", 1.2)]
    kw = dict(points=points, analogs=analogs, analog_units=["N"] * 3 + ["Nmm"] * 3,
              plates=[dict(corners=PLATE_CORNERS_MM, origin=[0.0, 0.0, 0.0],
                           channels=[1, 2, 3, 4, 5, 6])], events=events)
    kw.update(extra)
    return write_c3d(path, **kw)


def _adapter(chain, side):
    def adapt(angles):
        flex = angles["hip_flexion"]
        return {"alpha_1": np.pi / 2 + 0 * flex, "beta_1": np.pi / 2 + 0.5 * flex,
                "xi_1": 0.085 + 0 * flex, "gamma_1": 0 * flex, "alpha_2": np.pi / 2 + 0 * flex,
                "beta_2": np.pi / 2 - flex, "xi_2": 0.077 + 0 * flex}
    return adapt


def test_c3d_motion_and_plates_through_synthesize(tmp_path, monkeypatch, capsys):
    trial = _trial(tmp_path / "trial.c3d")
    out = tmp_path / "out"
    args = ["synthesize", *MODEL, "--motion", str(trial), "--side", "left", "--cycle", "1",
            "--loads", str(trial), "--foot-link", "2", "--samples", "41", "--out", str(out)]
    monkeypatch.setattr(gait_source, "leg_adapter", _adapter)
    assert main(args) == 0
    got = np.genfromtxt(out / "controls.csv", delimiter=",", names=True)
    assert got["t"][0] == pytest.approx(0.2) and got["t"][-1] == pytest.approx(1.2)
    # mid-stance (t = 0.5 s): the plate pushes the shin up with 700 N at its centre of
    # pressure (0.5, 0.4, 0) m (x = -My/Fz = 0.25 m, y = Mx/Fz = -0.2 m in the z-down plate
    # from its centre (0.25, 0.2) m); the base reaction on link 1 balances it and the
    # weight (11.84 kg) up to the small inertia: Fz = 116 - 700 N, M = -(0.4, -0.5, 0) x 700
    mid = int(np.argmin(np.abs(got["t"] - 0.5)))
    assert got["t"][mid] == pytest.approx(0.5)
    assert got["reaction_Fz_N"][mid] == pytest.approx(11.84 * 9.81 - 700, abs=5)
    assert got["reaction_Mx_Nm"][mid] == pytest.approx(-280, abs=15)
    assert got["reaction_My_Nm"][mid] == pytest.approx(350, abs=15)
    assert abs(got["reaction_Fx_N"][mid]) < 10 and abs(got["reaction_Fy_N"][mid]) < 10
    summary = json.loads((out / "summary.json").read_text())
    assert "base_reaction" in summary and isinstance(summary["warnings"], list)


def test_c3d_clinical_angles_need_the_adapter(tmp_path, monkeypatch, capsys):
    trial = _trial(tmp_path / "trial.c3d")
    monkeypatch.setattr(gait_source, "leg_adapter", lambda chain, side: None)
    out = tmp_path / "out"
    assert main(["synthesize", *MODEL, "--motion", str(trial), "--side", "left",
                 "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "need the clinical-angle adapter (exolink.gait.clinical)" in err
    assert not out.exists()


@pytest.mark.parametrize(("make", "extra", "expected"), [
    ("c3d", [], "a C3D trial needs --side left or --side right"),
    ("mot", ["--cycle", "1"], "--cycle: --motion"),
    ("toml", ["--side", "left"], "--side is for gait-lab files"),
    ("c3d-labels", ["--side", "left"], "no point 'LHipAngles' (the file has LPelvisAngles, "
                                       "LKneeAngles, LAnkleAngles)"),
    ("c3d-events", ["--side", "left"], "the events do not make a Left gait cycle (1 Left "
                                       "'Foot Strike', two are needed; the file has: Left Foot "
                                       "Strike at 0.2 s"),
    ("c3d-plate", ["--side", "left", "--loads", "SELF", "--foot-link", "2"],
     "FORCE_PLATFORM:CORNERS of plate 1 = "),
    ("c3d", ["--side", "left", "--loads", "SELF"], "the model's base is fixed (a leg rooted "
                                                    "at the ankle)"),
    ("mot-units", [], "look like radians"),
])
def test_gait_bad_input_exits_2_and_writes_nothing(tmp_path, monkeypatch, capsys, make, extra,
                                                   expected):
    monkeypatch.setattr(gait_source, "leg_adapter", _adapter)
    if make.startswith("c3d"):
        kw = {}
        if make == "c3d-labels":
            kw["points"] = {f"L{j}Angles": np.zeros((150, 3)) for j in ("Pelvis", "Knee",
                                                                        "Ankle")}
        if make == "c3d-events":
            kw["events"] = [("Foot Strike", "Left", 0.2)]
        if make == "c3d-plate":
            kw["plates"] = [dict(corners=np.repeat(PLATE_CORNERS_MM[:1], 4, axis=0),
                                 origin=[0.0, 0.0, 0.0], channels=[1, 2, 3, 4, 5, 6])]
        motion = _trial(tmp_path / "trial.c3d", **kw)
    elif make.startswith("mot"):
        motion = _mot(tmp_path / "walk.mot", np.arange(-72, 145) / 200)
        if make == "mot-units":  # radians under inDegrees=yes: a warning, not an error ...
            t = np.arange(-72, 145) / 200
            q = LAW.evaluate(t)[0]
            write_storage(motion, t, q, LAW.coordinates, in_degrees=True)
    else:
        motion = EXAMPLES / "article_motion.toml"
    extra = [str(motion) if a == "SELF" else a for a in extra]
    out = tmp_path / "out"
    code = main(["synthesize", *MODEL, "--motion", str(motion), *extra, "--out", str(out)])
    err = capsys.readouterr().err.strip()
    assert expected in err
    if make == "mot-units":  # ... printed and kept in the summary, the run goes on
        assert code == 0
        assert any("look like radians" in w
                   for w in json.loads((out / "summary.json").read_text())["warnings"])
        return
    assert code == 2 and "\n" not in err
    assert not out.exists()
