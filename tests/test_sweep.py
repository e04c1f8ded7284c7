"""Design sweeps: the spec, results against direct calls, Dask (local and real), resume."""

import dataclasses
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("dask.distributed")
pytest.importorskip("pyarrow")

from exolink.actuators import (  # noqa: E402
    EXAMPLE_CATALOGUE,
    EXAMPLE_DRIVES,
    duty_cycle,
    read_catalogue,
    read_drives,
    requirements,
    segment_from_controls,
    select,
)
from exolink.cli import main  # noqa: E402
from exolink.model import Chain  # noqa: E402
from exolink.motion.files import load_motion  # noqa: E402
from exolink.sweep import read_spec  # noqa: E402
from exolink.sweep.evaluate import evaluate_designs, force_column  # noqa: E402
from exolink.sweep.run import RESULTS, load_results, run_sweep  # noqa: E402
from exolink.synthesis import synthesize  # noqa: E402

from ._sizing_helpers import article_design  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
SRC = Path(__file__).resolve().parents[1] / "src"

SPEC = """
[model]
file = "{model}"
[[motions]]
file = "{motion}"
samples = 121
[sampling]
method = "grid"
[[parameters]]
path = "links[0].proximal.length_m"
values = {lengths}
[[parameters]]
path = "drives.xi_1.lead"
values = [0.002, 0.004]
[[parameters]]
path = "motion.speed_factor"
values = {speeds}
"""


def _spec(tmp_path, lengths="[0.12, 0.15]", speeds="[1.0, 1.3]", name="spec.toml"):
    path = tmp_path / name
    path.write_text(SPEC.format(model=EXAMPLES / "article.toml",
                                motion=EXAMPLES / "article_motion.toml", lengths=lengths,
                                speeds=speeds))
    return path


def test_the_constraints_are_part_of_the_design_key_and_the_ranking_is_not(tmp_path):
    """A resumed sweep with other constraints recomputes (its rows' ``feasible`` differs)."""
    plain = read_spec(_spec(tmp_path))
    text = _spec(tmp_path).read_text()
    (tmp_path / "limited.toml").write_text(text + "[constraints]\nmax = { peak_F_1_N = 400.0 }\n")
    (tmp_path / "other.toml").write_text(text + "[constraints]\nmax = { peak_F_1_N = 300.0 }\n")
    (tmp_path / "ranked.toml").write_text(text + '[objectives]\nrank = "positive_work_J"\n')
    limited, other, ranked = (read_spec(tmp_path / f"{n}.toml")
                              for n in ("limited", "other", "ranked"))
    design = plain.designs[0]
    keys = [s.design_key(design) for s in (plain, limited, other)]
    assert len(set(keys)) == 3
    assert ranked.design_key(design) == keys[0]


def test_rows_agree_with_direct_synthesis_and_sizing(tmp_path):
    spec = read_spec(_spec(tmp_path))
    frame = evaluate_designs(spec)
    assert len(frame) == 8 and frame["valid"].all()
    motion = load_motion(EXAMPLES / "article_motion.toml")
    cat, drives = read_catalogue(EXAMPLE_CATALOGUE), read_drives(EXAMPLE_DRIVES)
    for design, (_, row) in zip(spec.designs, frame.iterrows(), strict=True):
        chain = article_design(design)
        f = design["motion.speed_factor"]
        # the motion played f times faster: the same law at times t / f
        base = synthesize(chain, motion, motion.times(121))
        scaled = synthesize(chain, _Faster(motion, f), base.t / f)
        np.testing.assert_allclose(scaled.qd, base.qd * f, rtol=1e-12, atol=1e-12)
        for k, force in enumerate(chain.forces):
            assert row[force_column("peak", force)] == pytest.approx(
                np.abs(scaled.Q[:, k]).max(), rel=1e-12)
        cycle = duty_cycle([segment_from_controls(scaled)])
        req = requirements(cycle)
        for k, force in enumerate(chain.forces):
            assert row[force_column("rms", force)] == pytest.approx(req.rms_force[k], rel=1e-12)
        assert row["positive_work_J"] == pytest.approx(req.positive_work.sum(), rel=1e-12)
        total = 0.0
        for c, tr in drives.items():
            if tr.lead is not None and c == "xi_1":
                tr = dataclasses.replace(tr, lead=design["drives.xi_1.lead"])
            first = select(tr, cycle, cat).options[0]  # the default reserve, as the sweep's
            assert row[f"feasible_{c}"] == first.feasible
            if first.feasible:
                assert row[f"motor_{c}"] == first.motor
                assert row[f"ratio_{c}"] == pytest.approx(first.ratio, rel=1e-9)
                total += first.mass
        assert row["feasible"] == all(row[f"feasible_{c}"] for c in drives)
        if row["feasible"]:
            assert row["motor_mass_kg"] == pytest.approx(total)


class _Faster:
    """``motion`` played ``f`` times faster (an independent time scaling for the test)."""

    def __init__(self, motion, f):
        self.m, self.f = motion, f
        self.coordinates, self.base_channels = motion.coordinates, ()
        self.t_start, self.t_end = motion.t_start / f, motion.t_end / f

    def evaluate(self, t):
        q, qd, qdd = self.m.evaluate(np.asarray(t) * self.f)
        return q, qd * self.f, qdd * self.f ** 2

    def base(self, t):
        return None

    base_channels = ()


def test_invalid_design_is_recorded_with_its_reason(tmp_path):
    spec = read_spec(_spec(tmp_path, lengths="[0.15, 0.2]", speeds="[1.0]"))
    frame = evaluate_designs(spec)
    bad = frame[frame["links[0].proximal.length_m"] == 0.2]
    assert len(bad) == 2 and not bad["valid"].any() and not bad["feasible"].any()
    assert bad["reason"].str.contains("links[0].proximal.inertia_kg_m2", regex=False).all()
    assert frame[frame["links[0].proximal.length_m"] == 0.15]["valid"].all()


def _same(a, b):
    a = a.sort_values(["design_key", "motion"]).reset_index(drop=True)
    b = b.sort_values(["design_key", "motion"]).reset_index(drop=True)
    import pandas as pd

    pd.testing.assert_frame_equal(a, b, check_dtype=False)


def test_local_cluster_two_workers_and_resume(tmp_path):
    from dask.distributed import LocalCluster

    spec = read_spec(_spec(tmp_path, lengths="[0.12, 0.13, 0.14, 0.15]"))
    out = tmp_path / "out"
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                      dashboard_address=":0") as cluster:
        frame = run_sweep(spec, out, scheduler=cluster.scheduler_address, batch=3,
                          progress=False)
        _same(frame, evaluate_designs(spec))
        parts = sorted((out / RESULTS).glob("part-*.parquet"))
        assert len(parts) == 6  # 16 designs, 3 per task
        stamps = {p: p.stat().st_mtime_ns for p in parts}
        parts[2].unlink()  # an interrupted run: one batch missing
        time.sleep(0.01)
        again = run_sweep(spec, out, scheduler=cluster.scheduler_address, batch=100,
                          progress=False)
    _same(again, frame)
    now = sorted((out / RESULTS).glob("part-*.parquet"))
    assert now == parts and len(load_results(out)) == 16  # the missing batch is back
    assert all(p.stat().st_mtime_ns == stamps[p] for p in now if p != parts[2])
    assert (out / "report" / "ranked.csv").is_file()
    assert (out / "report" / "pareto.png").stat().st_size > 1000


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_real_scheduler_worker_killed_mid_sweep(tmp_path):
    spec = read_spec(_spec(tmp_path, lengths="[0.11, 0.12, 0.13, 0.14, 0.15, 0.16]"))
    out = tmp_path / "out"
    port = _free_port()
    env = {**os.environ, "PYTHONPATH": str(SRC), "MPLBACKEND": "Agg"}
    address = f"tcp://127.0.0.1:{port}"
    procs = [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler",
                               "--host", "127.0.0.1", "--port", str(port),
                               "--dashboard-address", ":0"], env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        for _ in range(2):
            procs.append(subprocess.Popen(
                [sys.executable, "-m", "distributed.cli.dask_worker", address, "--nthreads",
                 "1", "--no-nanny", "--host", "127.0.0.1", "--dashboard-address", ":0"],
                env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        from dask.distributed import Client

        with Client(address, timeout=30) as client:
            client.wait_for_workers(2, timeout=60)
        killed = threading.Event()

        def kill_on_first_part():
            deadline = time.monotonic() + 60
            while time.monotonic() < deadline:
                if list((out / RESULTS).glob("part-*.parquet")):
                    procs[2].send_signal(signal.SIGKILL)
                    killed.set()
                    return
                time.sleep(0.005)

        watcher = threading.Thread(target=kill_on_first_part, daemon=True)
        watcher.start()
        frame = run_sweep(spec, out, scheduler=address, batch=1, progress=False)
        watcher.join(5)
        assert killed.is_set() and procs[2].wait(10) == -signal.SIGKILL
        assert sorted(frame["design_key"]) == sorted(spec.design_key(d) for d in spec.designs)
        assert frame["design_key"].is_unique
        _same(frame, evaluate_designs(spec))
    finally:
        for p in procs:
            p.kill()
            p.wait(10)


@pytest.mark.parametrize(("edit", "message"), [
    (lambda s: s.replace("links[0].proximal.length_m", "links[0].proximal.lenght_m"),
     "parameters[0].path = 'links[0].proximal.lenght_m': no such numeric field in the base "
     "model"),
    (lambda s: s.replace("links[5].proximal", "x").replace(
        "values = [0.12, 0.15]", "range = [0.15, 0.12]\ncount = 3"),
     "parameters[0].range = [0.15, 0.12] (links[0].proximal.length_m) must be [low, high] "
     "with low < high (an empty range)"),
    (lambda s: s.replace("values = [0.002, 0.004]", "values = []"),
     "parameters[1].values = [] (drives.xi_1.lead) must be a non-empty list of numbers"),
    (lambda s: s.replace("drives.xi_1.lead", "drives.xi_7.lead"),
     "parameters[1].path = 'drives.xi_7.lead': no such numeric field in the drives document"),
    (lambda s: s.replace("[sampling]", "[sizing]\nreserve = 1.0\n[sampling]"),
     "sizing.reserve = 1.0 must be a number in [0, 1)"),
])
def test_bad_spec_is_one_line_exit_2_nothing_written(tmp_path, capsys, edit, message):
    path = _spec(tmp_path)
    path.write_text(edit(path.read_text()))
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err == f"exolink: error: {path}: {message}"
    assert not out.exists()


TOTALS_SPEC = """
[model]
file = "{model}"
[sizing]
drives = "{drives}"
stride_m = 1.2
[[motions]]
file = "{motion}"
samples = 121
[sampling]
method = "grid"
[[parameters]]
path = "links[0].proximal.length_m"
values = [0.12, 0.15]
[[parameters]]
path = "drives.xi_1.lead"
values = [0.002, 0.01]
[[parameters]]
path = "sizing.catalogue"
values = ["example", "datasheets"]
[objectives]
rank = "drive_mass_kg"
pareto = ["drive_mass_kg", "energy_per_cycle_J"]
"""


def test_totals_and_catalogue_choice_agree_with_sizing_one_design_at_a_time(tmp_path):
    """Per-design totals (issue 17's design_totals) and the motors of each catalogue."""
    from exolink.actuators import CATALOGUES, design_totals

    drives_path = EXAMPLES / "sweep_drives.toml"
    path = tmp_path / "spec.toml"
    path.write_text(TOTALS_SPEC.format(model=EXAMPLES / "article.toml", drives=drives_path,
                                       motion=EXAMPLES / "article_motion.toml"))
    spec = read_spec(path)
    frame = evaluate_designs(spec)
    motion = load_motion(EXAMPLES / "article_motion.toml")
    drives = read_drives(drives_path)
    assert "beta_1" not in drives and "motor_beta_1" not in frame
    seen = set()
    for design, (_, row) in zip(spec.designs, frame.iterrows(), strict=True):
        cycle = duty_cycle([segment_from_controls(
            synthesize(article_design(design), motion, motion.times(121)))])
        cat = read_catalogue(CATALOGUES[design["sizing.catalogue"]])
        trs = {c: dataclasses.replace(tr, lead=design["drives.xi_1.lead"]) if c == "xi_1"
               else tr for c, tr in drives.items()}
        selections = [select(tr, cycle, cat) for tr in trs.values()]
        for sel in selections:
            first = sel.options[0]
            assert row[f"feasible_{sel.coordinate}"] == first.feasible
            if first.feasible:
                assert row[f"motor_{sel.coordinate}"] == first.motor
        assert row["transmission_mass_kg"] == sum(tr.mass for tr in trs.values())
        seen.add((design["sizing.catalogue"], bool(row["feasible"])))
        if not row["feasible"]:
            assert np.isnan(row["motor_mass_kg"]) and np.isnan(row["energy_per_cycle_J"])
            continue
        totals = design_totals(cycle, selections, cat, stride=1.2)
        assert row["motor_mass_kg"] == pytest.approx(totals.motor_mass, rel=1e-12)
        assert row["drive_mass_kg"] == pytest.approx(totals.mass, rel=1e-12)
        assert row["energy_per_cycle_J"] == pytest.approx(totals.energy_per_cycle, rel=1e-7)
        assert row["energy_per_km_J"] == pytest.approx(totals.energy_per_km, rel=1e-7)
        assert row["peak_electrical_power_W"] == pytest.approx(totals.peak_electrical_power,
                                                               rel=1e-7)
    # both catalogues were used, and the example's motors serve some designs
    assert ("example", True) in seen and {c for c, _ in seen} == {"example", "datasheets"}


@pytest.mark.parametrize("values", ['["example", "no_such.csv"]', "[0.1]",
                                    '["example", "example"]'])
def test_bad_catalogue_choice_is_one_line_exit_2_nothing_written(tmp_path, capsys, values):
    path = _spec(tmp_path)
    path.write_text(path.read_text() + f'[[parameters]]\npath = "sizing.catalogue"\n'
                                       f'values = {values}\n')
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"exolink: error: {path}: parameters[3].") and "\n" not in err
    assert "sizing.catalogue" in err and not out.exists()


MOVING_SPEC = """
[model]
file = "{model}"
[[motions]]
file = "{motion}"
samples = 61
{loads}
[sampling]
method = "grid"
[[parameters]]
path = "links[0].proximal.mass_kg"
values = [0.5, 1.455]
[objectives]
reaction = true
"""


@pytest.mark.parametrize("with_loads", [False, True])
def test_moving_base_and_loads_agree_with_synthesis(tmp_path, with_loads):
    """A hung leg on a moving hip, with and without external loads, as `synthesize` gives."""
    from exolink.loads_table import read_loads

    loads_file = EXAMPLES / "article_loads.csv"
    path = tmp_path / "spec.toml"
    path.write_text(MOVING_SPEC.format(
        model=EXAMPLES / "hung_leg.toml", motion=EXAMPLES / "hung_leg_motion.toml",
        loads=f'loads = "{loads_file}"' if with_loads else ""))
    spec = read_spec(path)
    assert spec.motions[0].base is not None
    frame = evaluate_designs(spec)
    motion = load_motion(EXAMPLES / "hung_leg_motion.toml")
    for design, (_, row) in zip(spec.designs, frame.iterrows(), strict=True):
        doc = Chain.from_toml(EXAMPLES / "hung_leg.toml").to_dict()
        doc["links"][0]["proximal"]["mass_kg"] = design["links[0].proximal.mass_kg"]
        chain = Chain.from_dict(doc)
        got = synthesize(chain, motion, motion.times(61),
                         loads=read_loads(loads_file) if with_loads else None)
        for k, force in enumerate(chain.forces):
            assert row[force_column("peak", force)] == pytest.approx(
                np.abs(got.Q[:, k]).max(), rel=1e-12)
        for k, name in enumerate(["Fx_N", "Fy_N", "Fz_N", "Mx_Nm", "My_Nm", "Mz_Nm"]):
            assert row[f"peak_reaction_{name}"] == pytest.approx(
                np.abs(got.reaction[:, k]).max(), rel=1e-12, abs=1e-9)


def test_speed_factor_with_a_moving_base_is_refused(tmp_path, capsys):
    path = tmp_path / "spec.toml"
    path.write_text(MOVING_SPEC.format(model=EXAMPLES / "hung_leg.toml",
                                       motion=EXAMPLES / "hung_leg_motion.toml", loads="")
                    + '[[parameters]]\npath = "motion.speed_factor"\nvalues = [1.0, 1.2]\n')
    assert main(["sweep", str(path), "--out", str(tmp_path / "out")]) == 2
    assert "moving base or loads: not swept yet" in capsys.readouterr().err


def test_the_local_cluster_leaves_glibcs_trim_threshold_alone():
    """Dask's nannies set MALLOC_TRIM_THRESHOLD_=65536 in their workers by default, which
    cost a design 1.5x the CPU (docs/sweeps.md); `local_cluster`'s workers do not get it."""
    from dask.distributed import Client

    from exolink.sweep.run import local_cluster

    with local_cluster(1) as cluster, Client(cluster) as client:
        seen = client.run(os.environ.get, "MALLOC_TRIM_THRESHOLD_")
    assert list(seen.values()) == [None]
