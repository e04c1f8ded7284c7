"""Sweeps over gait-lab files (C3D trials, OpenSim .mot) and loads on attachments.

The rows are checked against what `exolink synthesize` computes for each design's own
chain (the gait file mapped per design, where the sweep maps it once) and against
`select`; bad gait options are one line, exit 2, nothing written.
"""

import csv
import json

import numpy as np
import pytest

pytest.importorskip("dask.distributed")
pytest.importorskip("pyarrow")
pytest.importorskip("ezc3d")

from exolink.actuators import (  # noqa: E402
    EXAMPLE_CATALOGUE,
    duty_cycle,
    read_catalogue,
    read_drives,
    segment_from_controls,
    select,
)
from exolink.cli import main  # noqa: E402
from exolink.dynamics import inverse_dynamics  # noqa: E402
from exolink.gait.source import GaitOptions, read_gait_loads, read_gait_motion  # noqa: E402
from exolink.gait.templates import ExoParts, leg_chain  # noqa: E402
from exolink.loads_table import read_loads  # noqa: E402
from exolink.model import Chain  # noqa: E402
from exolink.motion.files import load_motion  # noqa: E402
from exolink.names import REACTION_COLUMNS  # noqa: E402
from exolink.sweep import read_spec  # noqa: E402
from exolink.sweep.evaluate import evaluate_designs, force_column  # noqa: E402
from exolink.synthesis import synthesize  # noqa: E402

from .test_sweep import EXAMPLES  # noqa: E402

GAIT = EXAMPLES / "gait"
SAMPLES = 111

GAIT_SPEC = """
[model]
template = "hung"
body_mass_kg = 75.0
height_m = 1.75
planar = true
[sizing]
drives = "{gait}/drives.toml"
[[motions]]
file = "{gait}/walker.c3d"
side = "right"
cycle = [1, 2]
lowpass_hz = 10.0
loads = "{gait}/walker.c3d"
samples = {samples}
name = "walker"
[[motions]]
file = "{gait}/walker.mot"
crop = [1.1, 2.2]
lowpass_hz = 10.0
loads = "{gait}/walker_grf.mot"
loads_lowpass_hz = 20.0
samples = {samples}
name = "walker_mot"
[sampling]
method = "grid"
[[parameters]]
path = "body_mass_kg"
values = [60.0, 90.0]
[[parameters]]
path = "height_m"
values = [1.65, 1.75]
[objectives]
reaction = true
"""

#: Per motion of GAIT_SPEC: the motion file, the loads file and the options, as
#: `exolink synthesize` takes them.
DIRECT = {
    "walker.cycle1": ("walker.c3d", "walker.c3d", GaitOptions(side="right", cycle=1,
                                                              lowpass_hz=10.0)),
    "walker.cycle2": ("walker.c3d", "walker.c3d", GaitOptions(side="right", cycle=2,
                                                              lowpass_hz=10.0)),
    "walker_mot": ("walker.mot", "walker_grf.mot", GaitOptions(crop=(1.1, 2.2), lowpass_hz=10.0,
                                                               loads_lowpass_hz=20.0)),
}


def _gait_spec(tmp_path, text=GAIT_SPEC):
    path = tmp_path / "spec.toml"
    path.write_text(text.format(gait=GAIT, samples=SAMPLES))
    return path


def test_gait_rows_match_synthesize_and_select_per_design(tmp_path):
    """Each design's own chain reads the gait file (as exolink synthesize does); the
    sweep maps it once for the base model: the same rows, so the mapping does not
    depend on the body's size."""
    spec = read_spec(_gait_spec(tmp_path))
    assert [m.name for m in spec.motions] == list(DIRECT)
    assert all(m.base is not None and m.loads is not None for m in spec.motions)
    frame = evaluate_designs(spec)
    assert len(frame) == 4 * 3 and frame["valid"].all()
    drives = read_drives(GAIT / "drives.toml")
    cat = read_catalogue(EXAMPLE_CATALOGUE)
    feasible = 0
    for _, row in frame.iterrows():
        chain = leg_chain("hung", row["body_mass_kg"], row["height_m"], planar=True)
        motion_file, loads_file, options = DIRECT[row["motion"]]
        motion = read_gait_motion(GAIT / motion_file, chain, options).motion
        loads = read_gait_loads(GAIT / loads_file, chain, options)
        got = synthesize(chain, motion, motion.times(SAMPLES), loads=loads)
        for k, force in enumerate(chain.forces):
            assert row[force_column("peak", force)] == pytest.approx(
                np.abs(got.Q[:, k]).max(), rel=1e-9)
        for k, name in enumerate(REACTION_COLUMNS):
            assert row[f"peak_{name}"] == pytest.approx(np.abs(got.reaction[:, k]).max(),
                                                        rel=1e-9, abs=1e-6)
        cycle = duty_cycle([segment_from_controls(got)])
        total = 0.0
        for c, tr in drives.items():
            first = select(tr, cycle, cat).options[0]
            assert row[f"feasible_{c}"] == first.feasible
            if first.feasible:
                assert row[f"motor_{c}"] == first.motor
                assert row[f"ratio_{c}"] == pytest.approx(first.ratio, rel=1e-9)
                total += first.mass
        if row["feasible"]:
            feasible += 1
            assert row["motor_mass_kg"] == pytest.approx(total)
    assert feasible > 0
    # the body's size matters: the hip's peak grows with body mass and height
    peaks = frame[frame["motion"] == "walker.cycle2"].set_index(["body_mass_kg", "height_m"])
    hip = peaks[force_column("peak", "M_beta_1")]
    assert hip[(90.0, 1.75)] > hip[(60.0, 1.75)] and hip[(60.0, 1.75)] > hip[(60.0, 1.65)]


def test_gait_rows_match_the_synthesize_command(tmp_path):
    """The walker's own model (75 kg, 1.75 m) through `exolink synthesize --size`."""
    spec = read_spec(_gait_spec(tmp_path, GAIT_SPEC.replace("[60.0, 90.0]", "[75.0]")
                                .replace("[1.65, 1.75]", "[1.75]")))
    frame = evaluate_designs(spec).set_index("motion")
    out = tmp_path / "synth"
    assert main(["synthesize", "--model", str(GAIT / "walker.toml"),
                 "--motion", str(GAIT / "walker.c3d"), "--side", "right", "--cycle", "2",
                 "--lowpass", "10", "--loads", str(GAIT / "walker.c3d"),
                 "--samples", str(SAMPLES), "--size", "--drives", str(GAIT / "drives.toml"),
                 "--out", str(out)]) == 0
    row = frame.loc["walker.cycle2"]
    summary = json.loads((out / "summary.json").read_text())
    for force, stats in summary["forces"].items():
        assert row[force_column("peak", force)] == pytest.approx(stats["peak"], rel=1e-9)
        assert row[force_column("rms", force)] == pytest.approx(stats["rms"], rel=1e-9)
    with open(out / "sizing" / "chosen_drives.csv", newline="") as f:
        for chosen in csv.DictReader(f):
            c = chosen["coordinate"]
            assert chosen["status"] == "chosen" and row[f"motor_{c}"] == chosen["motor"]
            assert row[f"ratio_{c}"] == pytest.approx(float(chosen["ratio"]), rel=1e-9)


def _nontemplate_model(tmp_path):
    """The article's leg with its links renamed: not a leg template."""
    import tomli_w

    doc = Chain.from_toml(EXAMPLES / "article.toml").to_dict()
    doc["links"][0]["name"], doc["links"][1]["name"] = "lower", "upper"
    path = tmp_path / "leg.toml"
    path.write_text(tomli_w.dumps(doc))
    return path


BAD_GAIT_SPEC = """
[model]
{model}
[[motions]]
file = "{gait}/{motion}"
samples = 41
{options}
[sampling]
method = "grid"
[[parameters]]
path = "{path}"
values = [{value}]
"""
HUNG = 'template = "hung"\nbody_mass_kg = 75.0\nheight_m = 1.75\nplanar = true'


@pytest.mark.parametrize(("model", "motion", "options", "message"), [
    (HUNG, "walker.c3d", "", "motions[0]: motions[0].file = '{gait}/walker.c3d': a C3D trial "
                             "needs motions[0].side = 'left' or motions[0].side = 'right'"),
    (HUNG, "walker.c3d", 'side = "right"\ncycle = 4', "motions[0]: {gait}/walker.c3d: cycle 4 "
                                                      "asked for; the file has 3 Right cycle(s)"),
    (HUNG, "walker.c3d", 'side = "right"\ncycle = [2, 5]', "cycle 5 asked for"),
    (HUNG, "walker.c3d", 'side = "right"\ncycle = [2, 2]', "motions[0].cycle = [2, 2] must "
                                                          "name distinct cycles, at least one"),
    (HUNG, "walker.mot", "crop = [3.0, 4.0]", "motions[0]: {gait}/walker.mot: crop window "
                                              "[3.0, 4.0] s is outside the samples [0.0, 3.3] s"),
    (HUNG, "walker.mot", "cycle = 1", "motions[0]: motions[0].cycle: motions[0].file = "
                                      "'{gait}/walker.mot' has no gait events"),
    (HUNG, "walker.c3d", 'side = "up"', "motions[0]: motions[0].side = 'up' must be 'left' or "
                                        "'right'"),
    (HUNG, "walker.c3d", 'side = "right"\nlowpass_hz = -1',
     "motions[0]: motions[0].lowpass_hz = -1 must be a number >= 0 [Hz]"),
    (HUNG, "walker.c3d", 'side = "right"\nfoot_link = 4\nloads = "{gait}/walker.c3d"',
     "motions[0]: motions[0].foot_link = 4: the chain has 3 link(s)"),
    ("file = 'LEG'", "walker.c3d", 'side = "right"',
     "need the clinical-angle adapter (exolink.gait.clinical)"),
    ("file = 'ARTICLE'", "../article_motion.toml", 'side = "left"',
     "motions[0]: motions[0].side is for gait-lab files (.c3d, .mot, .sto)"),
])
def test_bad_gait_options_are_one_line_exit_2_nothing_written(tmp_path, capsys, model, motion,
                                                              options, message):
    model = (model.replace("LEG", str(_nontemplate_model(tmp_path)))
             .replace("ARTICLE", str(EXAMPLES / "article.toml")))
    hung = model == HUNG
    path = tmp_path / "spec.toml"
    path.write_text(BAD_GAIT_SPEC.format(
        model=model, gait=GAIT, motion=motion, options=options.format(gait=GAIT),
        path="body_mass_kg" if hung else "links[0].proximal.length_m",
        value="75.0" if hung else "0.15"))
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and err.startswith(f"exolink: error: {path}: ")
    assert message.format(gait=GAIT) in err
    assert not out.exists()


ATTACHED_SPEC = """
[model]
{model}
[[motions]]
file = "{motion}"
samples = 61
loads = "{loads}"
[sampling]
method = "grid"
[[parameters]]
path = "{path}"
values = {values}
[[parameters]]
path = "links[0].proximal.length_m"
values = [0.13, 0.16]
[objectives]
reaction = true
"""


def _attachment_loads(path, t_end):
    """A strap on attachment 1 of link 2 (offset from its centre of mass) and a push on
    attachment 1 of link 1, each with a force and a free moment varying in time."""
    t = np.linspace(0.0, t_end, 13)
    header = ["t", "strap.link", "strap.attachment", "strap.px_m", "strap.py_m", "strap.pz_m",
              "strap.Fx_N", "strap.Fy_N", "strap.Fz_N", "strap.Mx_Nm", "strap.My_Nm", "strap.Mz_Nm",
              "push.link", "push.attachment", "push.Fx_N", "push.Fy_N", "push.Fz_N"]
    rows = [[tt, 2, 1, 0.01, 0.0, 0.02, 40 * np.sin(9 * tt), 5.0, -30.0, 0.0,
             2 * np.cos(5 * tt), 0.3, 1, 1, 15.0, -8 * tt, 60 * tt] for tt in t]
    path.write_text(",".join(header) + "\n"
                    + "\n".join(",".join(repr(float(x)) for x in r) for r in rows) + "\n")
    return path


def _article_with_attachments(tmp_path):
    import tomli_w

    doc = Chain.from_toml(EXAMPLES / "article.toml").to_dict()
    doc["links"][0]["attachments"] = [{"section": "distal", "mass_kg": 0.3,
                                       "position_m": [0.0, 0.03, 0.1]}]
    doc["links"][1]["attachments"] = [{"section": "proximal", "mass_kg": 1.1,
                                       "position_m": [0.01, 0.0, 0.12]}]
    path = tmp_path / "model.toml"
    path.write_text(tomli_w.dumps(doc))
    return path, doc


@pytest.mark.parametrize("base", ["file", "template"])
def test_loads_on_attachments_are_placed_per_design(tmp_path, base):
    """Loads given on attachments act at each design's attachment: its position set by a
    key path (a model file) or by the body's height (a template), as
    `inverse_dynamics(..., loads=table.for_chain(chain)(t))` gives them."""
    motion = load_motion(EXAMPLES / "article_motion.toml")
    loads_path = _attachment_loads(tmp_path / "loads.csv", motion.t_end)
    exo = {"link_mass_kg": 2.0, "variable_length": True}
    if base == "file":
        model_path, doc = _article_with_attachments(tmp_path)
        model = f'file = "{model_path}"'
        path, values = "links[1].attachments[0].position_m[2]", "[0.05, 0.2]"
    else:
        model = ('template = "supporting"\nbody_mass_kg = 80.0\nheight_m = 1.78\n'
                 "[model.exo]\nlink_mass_kg = 2.0\nvariable_length = true")
        path, values = "height_m", "[1.6, 1.9]"
    spec_path = tmp_path / "spec.toml"
    spec_path.write_text(ATTACHED_SPEC.format(model=model, motion=EXAMPLES / "article_motion.toml",
                                              loads=loads_path, path=path, values=values))
    spec = read_spec(spec_path)
    frame = evaluate_designs(spec)
    assert len(frame) == 4 and frame["valid"].all()
    table = read_loads(loads_path)
    t = motion.times(61)
    q, qd, qdd = motion.evaluate(t)

    def chain_of(design):
        if base == "file":
            d = json.loads(json.dumps(doc))
            d["links"][1]["attachments"][0]["position_m"][2] = design[path]
        else:
            d = leg_chain("supporting", 80.0, design["height_m"],
                          exo=ExoParts(**exo)).to_dict()
        d["links"][0]["proximal"]["length_m"] = design["links[0].proximal.length_m"]
        return Chain.from_dict(d)

    first = chain_of(spec.designs[0])
    moved = 0
    for design, (_, row) in zip(spec.designs, frame.iterrows(), strict=True):
        chain = chain_of(design)
        Q = inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, loads=table.for_chain(chain)(t))
        for k, force in enumerate(chain.forces):
            assert row[force_column("peak", force)] == pytest.approx(np.abs(Q[:, k]).max(),
                                                                     rel=1e-12)
        # the loads placed on the first design's attachments would not give this row
        wrong = inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, loads=table.for_chain(first)(t))
        if not np.allclose(np.abs(wrong).max(axis=0), np.abs(Q).max(axis=0), rtol=1e-6):
            moved += 1
    assert moved == 2  # the designs whose attachment is not the first design's


def test_attachment_the_model_lacks_is_refused(tmp_path, capsys):
    motion = load_motion(EXAMPLES / "article_motion.toml")
    loads_path = _attachment_loads(tmp_path / "loads.csv", motion.t_end)
    spec_path = tmp_path / "spec.toml"
    spec_path.write_text(ATTACHED_SPEC.format(
        model=f'file = "{EXAMPLES / "article.toml"}"', motion=EXAMPLES / "article_motion.toml",
        loads=loads_path, path="g_m_s2", values="[9.81]"))
    out = tmp_path / "out"
    assert main(["sweep", str(spec_path), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "motions[0]: " in err and "strap.attachment = 1" in err
    assert not out.exists()


def test_a_gait_set_is_one_motion_per_cycle(tmp_path):
    """``cycle = [1, 2]``: two motions, each the cycle asked for (its span and samples)."""
    spec = read_spec(_gait_spec(tmp_path))
    c1, c2 = spec.motions[:2]
    assert c1.t[0] == pytest.approx(0.0) and c1.t[-1] == pytest.approx(1.1)
    assert c2.t[0] == pytest.approx(1.1) and c2.t[-1] == pytest.approx(2.2)
    assert c1.period == pytest.approx(1.1) and len(c1.t) == SAMPLES
    # a different gait option is a different spec: another fingerprint
    other = read_spec(_gait_spec(tmp_path, GAIT_SPEC.replace("lowpass_hz = 10.0",
                                                             "lowpass_hz = 8.0", 1)))
    assert other.fingerprint != spec.fingerprint


def test_the_spec_travels_to_workers_as_plain_data(tmp_path):
    """Dask pickles the spec: its gait motions and loads tables give the same rows."""
    import pickle

    spec = read_spec(_gait_spec(tmp_path))
    designs = spec.designs[:2]
    before = evaluate_designs(spec, designs)
    after = evaluate_designs(pickle.loads(pickle.dumps(spec)), designs)
    assert before.equals(after)


def test_a_readers_warning_is_printed_as_one_line(tmp_path, monkeypatch, capsys):
    """What a reader finds suspect (radians under inDegrees=yes) is printed by exolink sweep
    as ``exolink: warning: ...``, as exolink synthesize prints it."""
    from exolink.article import walking_law
    from exolink.errors import ExolinkError
    from exolink.io.storage import write_storage
    from exolink.sweep import run as sweep_run

    law = walking_law()
    t = np.arange(-72, 145) / 200
    write_storage(tmp_path / "walk.mot", t, law.evaluate(t)[0], law.coordinates,
                  in_degrees=True)
    path = tmp_path / "spec.toml"
    path.write_text(f'[model]\nfile = "{EXAMPLES / "article.toml"}"\n[[motions]]\n'
                    'file = "walk.mot"\ncrop = [0.0, 0.36]\nlowpass_hz = 20.0\nsamples = 37\n'
                    '[[parameters]]\npath = "g_m_s2"\nvalues = [9.81]\n')

    def stop(*args, **kwargs):
        raise ExolinkError("stopped before the cluster")

    monkeypatch.setattr(sweep_run, "run_sweep", stop)
    assert main(["sweep", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert any(line.startswith("exolink: warning: ") and "look like radians" in line
               for line in err.splitlines())


@pytest.mark.parametrize(("model", "motion", "message"), [
    ("article.toml", "hung_leg_motion.toml", "the motion has base channels"),
    ("hung_leg.toml", "article_motion.toml", "the model's base is 'motion' but the motion has "
                                             "no base_ channels"),
])
def test_a_base_the_model_does_not_take_is_refused(tmp_path, capsys, model, motion, message):
    """As exolink synthesize refuses it (`exolink.synthesis.motion_base`): a fixed model
    does not silently take a motion's base channels, nor a moving one go without them."""
    path = tmp_path / "spec.toml"
    path.write_text(f'[model]\nfile = "{EXAMPLES / model}"\n[[motions]]\n'
                    f'file = "{EXAMPLES / motion}"\nsamples = 21\n'
                    '[[parameters]]\npath = "g_m_s2"\nvalues = [9.81]\n')
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and f"{path}: motions[0]: {message}" in err
    assert not out.exists()


def test_a_gait_sets_trial_is_parsed_once_per_run(tmp_path, monkeypatch):
    """``cycle = [1, 2]`` with the trial's own plates: one parse of walker.c3d for the
    two cycles' motions and loads (four reads before), the same numbers as reading each
    alone; a second run parses it again, and so does a file changed within a run."""
    import os

    from exolink.gait import c3d

    parsed = []
    real = c3d._ezc3d()

    class Counting:
        @staticmethod
        def c3d(path):
            parsed.append(path)
            return real.c3d(path)

    monkeypatch.setattr(c3d, "_ezc3d", lambda: Counting)
    spec = read_spec(_gait_spec(tmp_path))
    assert len(parsed) == 1
    chain = leg_chain("hung", 75.0, 1.75, planar=True)
    for motion in spec.motions[:2]:
        file, _, options = DIRECT[motion.name]
        alone = read_gait_motion(GAIT / file, chain, options).motion
        np.testing.assert_array_equal(motion.q, alone.evaluate(motion.t)[0])
    read_spec(_gait_spec(tmp_path))
    assert len(parsed) == 1 + 2 + 1  # the two reads outside a run above, the next run

    trial = tmp_path / "trial.c3d"
    trial.write_bytes((GAIT / "walker.c3d").read_bytes())
    del parsed[:]
    with c3d.one_read_per_file():
        first = c3d.read_c3d(trial)
        first.points[:] = 0.0  # a caller's change reaches no other caller
        again = c3d.read_c3d(trial)
        assert len(parsed) == 1 and np.nanmax(np.abs(again.points)) > 0
        st = trial.stat()
        os.utime(trial, ns=(st.st_atime_ns, st.st_mtime_ns + 10**9))  # changed
        c3d.read_c3d(trial)
        assert len(parsed) == 2
    c3d.read_c3d(trial)
    assert len(parsed) == 3
