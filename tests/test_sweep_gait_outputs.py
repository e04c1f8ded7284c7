"""A sweep's per-kg, % gait and normative-band columns, against `exolink synthesize`'s own.

The walker of ``examples/gait/`` along a C3D cycle with its ground reaction: the sweep's
columns equal what ``exolink synthesize --body-mass --normative`` writes in its
``summary.json`` (the command run, for a model file with ``[model] body_mass_kg``) and
what `exolink.gait.outputs.write_gait_outputs` returns for each design's own template
chain (two body masses); a plain motion with ``gait_cycle = true``; ``[constraints] min``;
bad keys and values refused with one line, exit 2, nothing written.
"""

import json

import numpy as np
import pytest

pytest.importorskip("dask.distributed")
pytest.importorskip("pyarrow")
pytest.importorskip("ezc3d")

from exolink.cli import main  # noqa: E402
from exolink.gait.normative import read_normative_csv  # noqa: E402
from exolink.gait.outputs import write_gait_outputs  # noqa: E402
from exolink.gait.source import GaitOptions, read_gait_loads, read_gait_motion  # noqa: E402
from exolink.gait.templates import leg_chain  # noqa: E402
from exolink.model import Chain  # noqa: E402
from exolink.motion.files import load_motion  # noqa: E402
from exolink.sweep import read_spec  # noqa: E402
from exolink.sweep.evaluate import evaluate_designs  # noqa: E402
from exolink.synthesis import synthesize  # noqa: E402

from ._cli_helpers import refused_sweep  # noqa: E402
from .test_sweep import EXAMPLES  # noqa: E402

GAIT = EXAMPLES / "gait"
NORMS = GAIT / "winter_moments.csv"
SAMPLES = 111
STATS = {"correlation": "band_correlation", "peak_ratio": "band_peak_ratio",
         "rms_difference": "band_rms_difference", "within_band_percent": "band_within_pct"}

WALKER_SPEC = """
[model]
{model}
[sizing]
drives = "{gait}/drives.toml"
[[motions]]
file = "{gait}/walker.c3d"
side = "right"
cycle = 1
lowpass_hz = 10.0
loads = "{gait}/walker_grf.mot"
samples = {samples}
name = "walker"
[normative]
file = "{gait}/winter_moments.csv"
[sampling]
method = "grid"
[[parameters]]
{parameter}
[objectives]
rank = "band_rms_difference_knee_extensor_moment_Nmkg"
pareto = ["motor_mass_kg", "peak_M_beta_3_Nmkg"]
reaction = true
"""
MODEL_FILE = f'file = "{GAIT}/walker.toml"\nbody_mass_kg = 75.0'
TEMPLATE = 'template = "hung"\nbody_mass_kg = 75.0\nheight_m = 1.75\nplanar = true'


def _write(tmp_path, model=MODEL_FILE, parameter='path = "sizing.catalogue"\n'
           'values = ["example"]', extra=""):
    path = tmp_path / "spec.toml"
    path.write_text(WALKER_SPEC.format(model=model, gait=GAIT, samples=SAMPLES,
                                       parameter=parameter) + extra)
    return path


def _check_row(row, gait, forces, mass):
    """The sweep's row against synthesize's ``gait`` entry of ``summary.json``."""
    assert gait["body_mass_kg"] == mass
    for force in forces:
        unit = "Nm" if force.startswith("M_") else "N"
        peak = gait["peaks"][f"{force}_{unit}kg"]
        assert row[f"peak_{force}_{unit}kg"] == pytest.approx(peak["peak"], rel=1e-9)
        assert row[f"peak_{force}_{unit}"] == pytest.approx(peak["peak"] * mass, rel=1e-9)
        assert row[f"peak_{force}_at_gait_pct"] == pytest.approx(peak["at"], abs=1e-9)
    for name in ("Fx_N", "Fz_N", "My_Nm"):
        assert row[f"peak_reaction_{name}kg"] == pytest.approx(
            gait["peaks"][f"reaction_{name}kg"]["peak"], rel=1e-9)
    assert sorted(gait["normative"]) == ["ankle_plantarflexor_moment_Nmkg",
                                         "hip_extensor_moment_Nmkg",
                                         "knee_extensor_moment_Nmkg"]
    for column, figures in gait["normative"].items():
        for stat, prefix in STATS.items():
            assert row[f"{prefix}_{column}"] == pytest.approx(figures[stat], rel=1e-9,
                                                              abs=1e-12), (column, stat)


def test_a_model_file_with_a_body_mass_as_exolink_synthesize_writes_it(tmp_path):
    """The same design through ``exolink synthesize``: peaks per kg, % gait, the bands."""
    spec = read_spec(_write(tmp_path))
    frame = evaluate_designs(spec)
    assert len(frame) == 1 and frame["feasible"].all()
    out = tmp_path / "synth"
    assert main(["synthesize", "--model", str(GAIT / "walker.toml"), "--motion",
                 str(GAIT / "walker.c3d"), "--side", "right", "--cycle", "1", "--lowpass", "10",
                 "--loads", str(GAIT / "walker_grf.mot"), "--samples", str(SAMPLES),
                 "--body-mass", "75", "--normative", str(NORMS), "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    row = frame.iloc[0]
    forces = Chain.from_toml(GAIT / "walker.toml").forces
    _check_row(row, summary["gait"], forces, 75.0)
    for force in forces:  # the RMS per kg: synthesize's RMS over the body mass
        unit = "Nm" if force.startswith("M_") else "N"
        assert row[f"rms_{force}_{unit}kg"] == pytest.approx(
            summary["forces"][force]["rms"] / 75.0, rel=1e-9)


def test_template_designs_per_kg_of_their_own_body_mass(tmp_path):
    """Two body masses: each design's columns as `write_gait_outputs` gives for its chain."""
    spec = read_spec(_write(tmp_path, model=TEMPLATE, parameter='path = "body_mass_kg"\n'
                            'values = [60.0, 90.0]'))
    frame = evaluate_designs(spec)
    options = GaitOptions(side="right", cycle=1, lowpass_hz=10.0)
    bands = read_normative_csv(NORMS)
    for design, (_, row) in zip(spec.designs, frame.iterrows(), strict=True):
        mass = design["body_mass_kg"]
        chain = leg_chain("hung", mass, 1.75, planar=True)
        gait = read_gait_motion(GAIT / "walker.c3d", chain, options)
        t = gait.motion.times(SAMPLES)
        loads = read_gait_loads(GAIT / "walker_grf.mot", chain, options)
        controls = synthesize(chain, gait.motion, t, loads=loads)
        folder = tmp_path / f"m{mass:g}"
        folder.mkdir()
        entry = write_gait_outputs(folder, chain, controls, percent=gait.cycle.percent(t),
                                   body_mass_kg=mass, side="right", bands=bands)
        _check_row(row, entry, chain.forces, mass)
    # a heavier wearer of the same height: other moments per kg, so other band figures
    assert frame["band_rms_difference_knee_extensor_moment_Nmkg"].nunique() == 2


def test_min_constraints_decide_feasibility(tmp_path):
    """``[constraints] min``: a design is feasible only at or above the bound."""
    column = "band_within_pct_knee_extensor_moment_Nmkg"
    plain = evaluate_designs(read_spec(_write(tmp_path, model=TEMPLATE, parameter=(
        'path = "body_mass_kg"\nvalues = [60.0, 75.0, 90.0]'))))
    assert plain["feasible"].all()
    bound = float(np.median(plain[column]))
    limited = evaluate_designs(read_spec(_write(
        tmp_path, model=TEMPLATE, parameter='path = "body_mass_kg"\nvalues = [60.0, 75.0, 90.0]',
        extra=f"[constraints]\nmin = {{ {column} = {bound!r} }}\n")))
    assert (limited["feasible"] == (plain[column] >= bound)).all()
    assert 0 < limited["feasible"].sum() < len(limited)


def test_a_plain_motion_declared_a_gait_cycle(tmp_path):
    """``gait_cycle = true``: % gait over the motion's span, as ``--gait-cycle``."""
    path = tmp_path / "spec.toml"
    path.write_text(f"""
[model]
file = "{EXAMPLES / 'article.toml'}"
[[motions]]
file = "{EXAMPLES / 'article_motion.toml'}"
samples = 121
gait_cycle = true
[[parameters]]
path = "links[0].proximal.length_m"
values = [0.12, 0.15]
""")
    spec = read_spec(path)
    frame = evaluate_designs(spec)
    motion = load_motion(EXAMPLES / "article_motion.toml")
    t = motion.times(121)
    for design, (_, row) in zip(spec.designs, frame.iterrows(), strict=True):
        doc = Chain.from_toml(EXAMPLES / "article.toml").to_dict()
        doc["links"][0]["proximal"]["length_m"] = design["links[0].proximal.length_m"]
        chain = Chain.from_dict(doc)
        summary = synthesize(chain, motion, t).summary()
        for force, s in summary.items():
            assert row[f"peak_{force}_at_gait_pct"] == pytest.approx(
                100 * (s.t_peak - t[0]) / (t[-1] - t[0]), abs=1e-9)
    assert not [c for c in frame.columns if c.endswith(("_Nmkg", "_Nkg"))]  # no body mass


ARTICLE = f"""
[model]
file = "{EXAMPLES / 'article.toml'}"
[[motions]]
file = "{EXAMPLES / 'article_motion.toml'}"
samples = 61
[[parameters]]
path = "links[0].proximal.length_m"
values = [0.12, 0.15]
"""


@pytest.mark.parametrize("text, message", [
    (ARTICLE + '[objectives]\nrank = "peak_F_1_Nkg"\n',
     "objectives.rank: peak_F_1_Nkg is per kg of body mass, but no body mass is known (a "
     "template's body_mass_kg, or [model] body_mass_kg with a model file)"),
    (ARTICLE + '[constraints]\nmax = { peak_M_beta_1_at_gait_pct = 50.0 }\n',
     "constraints.max: peak_M_beta_1_at_gait_pct is by % gait, but no motion is a gait "
     "cycle (a C3D trial's cycle, or gait_cycle = true)"),
    (ARTICLE.replace("samples = 61", "samples = 61\ngait_cycle = 1"),
     "motions[0]: gait_cycle = 1 must be true or false"),
    (ARTICLE.replace('article.toml"', 'article.toml"\nbody_mass_kg = 5.0'),
     "model.body_mass_kg = 5.0 kg is not a plausible body mass (10 to 300 kg)"),
    (ARTICLE.replace('article.toml"', 'article.toml"\nbody_mass_kg = "heavy"'),
     "model.body_mass_kg = 'heavy' must be a number [kg]"),
    (ARTICLE + f'[normative]\nfile = "{NORMS}"\n',
     "[normative]: the bands are by % gait, but motion 'article_motion' is not a gait cycle "
     "(a C3D trial's cycle, or gait_cycle = true for a motion that spans one)"),
    (ARTICLE + f'[normative]\nfile = "{NORMS}"\nfiles = 1\n',
     "[normative]: unknown key(s) files (allowed: file, map)"),
    (ARTICLE + '[normative]\nfile = "none.csv"\n',
     "normative.file = 'none.csv': no such file"),
    (ARTICLE + f'[normative]\nfile = "{NORMS}"\nmap = {{ RightKnee = "x" }}\n',
     f"normative.file = '{NORMS}': {NORMS}: renaming variables is for .gcd files (name the "
     "CSV's columns <column>_mean, <column>_sd)"),
    (ARTICLE.replace("samples = 61", "samples = 61\ngait_cycle = true")
     + f'[normative]\nfile = "{NORMS}"\n',
     f"normative.file = '{NORMS}': no band of the file (hip_extensor_moment_Nmkg, "
     "knee_extensor_moment_Nmkg, ankle_plantarflexor_moment_Nmkg) is of a compared column "
     "(ankle_plantarflexor_moment_Nm, ankle_invertor_moment_Nm, knee_extensor_moment_Nm, "
     "knee_abductor_moment_Nm, knee_internal_rotator_moment_Nm)"),
    (ARTICLE + '[constraints]\nmin = { band_within_pct_M_beta_1 = 80.0 }\n',
     "constraints.min: band_within_pct_M_beta_1 is not a band column (no [normative] bands)"),
    (ARTICLE + '[constraints]\nmin = { peak_F_1_N = "x" }\n',
     "constraints.min = {'peak_F_1_N': 'x'} must map columns to numbers"),
])
def test_bad_keys_are_one_line_exit_2_nothing_written(tmp_path, capsys, text, message):
    path = tmp_path / "spec.toml"
    path.write_text(text)
    err = refused_sweep(path, tmp_path / "out", capsys)
    assert err.startswith(f"exolink: error: {path}: {message}"), err


def test_compare_many_against_numpys_interp_and_corrcoef():
    """The batched figures, per curve, from `np.interp` and `np.corrcoef` directly."""
    from exolink.gait.normative import NormativeBand, compare, compare_many

    rng = np.random.default_rng(3)
    band = NormativeBand("c", np.linspace(0.0, 100.0, 51), np.sin(np.linspace(0, 6, 51)),
                         np.full(51, 0.3), "test")
    percent = np.sort(rng.uniform(5.0, 95.0, 80))
    curves = np.vstack([np.sin(percent / 16.0) + rng.normal(0, 0.2, (3, 80)),
                        np.full((1, 80), 0.4)])  # the last is flat: no correlation
    got = compare_many(percent, curves, band)
    inside = (band.percent >= percent[0]) & (band.percent <= percent[-1])
    p, mean, sd = band.percent[inside], band.mean[inside], band.sd[inside]
    assert got["samples"] == p.size > 40
    for k, values in enumerate(curves):
        curve = np.interp(p, percent, values)
        r = np.corrcoef(curve, mean)[0, 1] if k < 3 else np.nan
        np.testing.assert_allclose(got["correlation"][k], r, rtol=1e-12)
        assert got["peak_ratio"][k] == pytest.approx(np.abs(curve).max() / np.abs(mean).max())
        assert got["rms_difference"][k] == pytest.approx(np.sqrt(np.mean((curve - mean) ** 2)))
        assert got["within_band_percent"][k] == 100 * np.mean(np.abs(curve - mean) <= sd)
    assert compare(percent, curves[3], band)["correlation"] is None  # as before: not NaN


def test_a_gcd_file_with_a_map_gives_the_csvs_figures(tmp_path):
    """``[normative] file = "x.gcd"`` with ``map``: the same figures as the CSV's bands."""
    bands = read_normative_csv(NORMS)
    lines = ["#!DST"]
    for name, band in bands.items():
        assert np.allclose(band.percent, np.linspace(0, 100, len(band.percent)))
        lines.append(f"!Right{name.split('_')[0].title()}Moment")
        lines += [f"{m!r} {s!r}" for m, s in zip(band.mean.tolist(), band.sd.tolist(), strict=True)]
    gcd = tmp_path / "normal.gcd"
    gcd.write_text("\n".join(lines) + "\n")
    mapping = ", ".join(f'Right{n.split("_")[0].title()}Moment = "{n}"' for n in bands)
    text = _write(tmp_path).read_text().replace(
        f'file = "{NORMS}"', f'file = "{gcd}"\nmap = {{ {mapping} }}')
    (tmp_path / "gcd.toml").write_text(text)
    by_csv = evaluate_designs(read_spec(_write(tmp_path)))
    by_gcd = evaluate_designs(read_spec(tmp_path / "gcd.toml"))
    bands_columns = [c for c in by_csv.columns if c.startswith("band_")]
    assert len(bands_columns) == 12
    np.testing.assert_allclose(by_gcd[bands_columns].to_numpy(float),
                               by_csv[bands_columns].to_numpy(float), rtol=1e-12)
    assert (by_gcd["design_key"] != by_csv["design_key"]).all()  # the file is in the key


def test_the_sweep_command_ranks_and_reports_the_new_columns(tmp_path):
    """``exolink sweep --report``: ranked.csv and the page's headers with their units."""
    import csv

    pytest.importorskip("plotly")
    column = "band_within_pct_knee_extensor_moment_Nmkg"
    path = _write(tmp_path, model=TEMPLATE, parameter='path = "body_mass_kg"\n'
                  'values = [60.0, 75.0, 90.0]',
                  extra=f"[constraints]\nmin = {{ {column} = 70.0 }}\n")
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out), "--workers", "1", "--report"]) == 0
    with open(out / "report" / "ranked.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert list(rows[0]) == ["design_key", "body_mass_kg",
                             "band_rms_difference_knee_extensor_moment_Nmkg",
                             "motor_mass_kg", "peak_M_beta_3_Nmkg", column]
    assert [float(r["body_mass_kg"]) for r in rows] == [90.0, 75.0]  # 60 kg: 64 % < 70 %
    assert all(float(r[column]) >= 70.0 for r in rows)
    page = (out / "report" / "report.html").read_text(encoding="utf-8")
    for header in ("band_rms_difference_knee_extensor_moment_Nmkg [N·m/kg]",
                   "peak_M_beta_3_Nmkg [N·m/kg]", f"{column} [% of the cycle]"):
        assert f"<th>{header}</th>" in page
    assert f"{column} [% of the cycle] ≥ 70" in page
