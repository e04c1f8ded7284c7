"""Hold drives in the batched motor choice and in sweeps, against `select_all`.

A hold drive (``hold = true``, ``docs/sizing.md``) is sized for its adjustment and must
hold the gait's largest load: by a brake at the chosen ratio (the motor is infeasible
when it does not, and the next one is tried) or by a self-locking screw. The catalogue
is illustrative and built for the brake: the lightest motor is slow (its top speed caps
the ratio of the adjustment, so its brake holds less), the next one fast.
"""

import math
from pathlib import Path

import numpy as np
import pytest

from exolink.actuators import (
    CATALOGUES,
    design_totals,
    duty_cycle,
    read_catalogue,
    read_drives,
    segment_from_controls,
    select_all,
)
from exolink.actuators.batched import lightest_holding_motors
from exolink.actuators.holding import check_holding
from exolink.actuators.requirements import Segment
from exolink.actuators.thermal import Walk
from exolink.names import force_name

from ._sizing_helpers import article_design

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

# ILLUSTRATIVE motors: the lightest is the slowest
MOTORS = """\
name,continuous_torque_Nm,peak_torque_Nm,max_speed_rad_s,rotor_inertia_kgm2,mass_kg,torque_constant_Nm_A,resistance_ohm,voltage_V,source
SLOW-30,0.15,0.45,300,5e-6,0.3,0.05,0.6,24,illustrative
FAST-45,0.15,0.45,1000,5e-6,0.45,0.02,0.3,24,illustrative
BIG-100,3.0,9.0,400,1.2e-3,1.0,,,,illustrative
"""

# xi_1: lead 2 mm (c = 2 pi / 0.002 rad/m), a brake of 0.02 N*m, adjusted at 20 mm/s;
# xi_2: a self-locking lead screw (d = 10 mm, lead 2 mm, mu = 0.1) that buckles
# (fixed-free, 0.5 m: 0.5 x Euler = 204 N) under the held load, not under its 20 N
# adjustment; alpha_1 a gear driven over the gait
DRIVES = """
[drives.alpha_1]
transmission = "gear"
ratio_range = [10, 200]
efficiency = 0.8
back_efficiency = 0.7
[drives.xi_1]
transmission = "screw"
lead = 0.002
ratio_range = [1, 10]
efficiency = 0.9
back_efficiency = 0.8
hold = true
adjust_speed = 0.02
adjust_time = 1.0
brake_torque = 0.02
adjustments_per_hour = 30
[drives.xi_2]
transmission = "screw"
lead = 0.002
diameter = 0.010
root_diameter = 0.008
length = 0.5
ends = "fixed-free"
friction = 0.1
ratio_range = [1, 10]
hold = true
adjust_speed = 0.01
adjust_load = 20.0
adjust_time = 2.5
"""


@pytest.fixture
def files(tmp_path):
    (tmp_path / "motors.csv").write_text(MOTORS)
    (tmp_path / "drives.toml").write_text(DRIVES)
    return tmp_path


def _held(F):
    """xi_1 held at 0.1 m under the constant forces F [N] (one design each), 1 s."""
    t = np.linspace(0, 1, 11)
    ones = np.ones((t.size, 1))
    return [duty_cycle([Segment(t=t, q=0.1 * ones, qd=0 * ones, qdd=0 * ones, Q=f * ones,
                                coordinates=("xi_1",), forces=("F_1",), derivatives="exact",
                                source="held")]) for f in F]


def _screw_hold_drive(folder, rate):
    """xi_1 on a screw (lead 2 mm), held, adjusted at 0.01 m/s for 2.5 s ``rate`` times
    an hour: its `read_drives` entry (from ``folder / "d.toml"``)."""
    (folder / "d.toml").write_text(
        '[drives.xi_1]\ntransmission = "screw"\nlead = 0.002\ndiameter = 0.010\n'
        'friction = 0.1\nratio_range = [1, 10]\nhold = true\nadjust_speed = 0.01\n'
        f'adjust_time = 2.5\nadjustments_per_hour = {rate}\n')
    return read_drives(folder / "d.toml")["xi_1"]


def test_a_brake_that_does_not_hold_at_the_lightest_motors_ratio_passes_to_the_next(files):
    """By hand: c = pi * 1000 rad/m, the adjustment's motor speed 20 pi N rad/s; with the
    reserve of 10 % the ratio is the largest within 0.9 times the top speed:
    SLOW-30 N = 270 / (20 pi) = 4.297, FAST-45 N = 10 (the range's end; 14.3 by speed).
    The brake holds F with safety factor 1.5 from N = 1.5 F / (0.02 c) = F / 41.89 on:
    100 N from 2.39 (SLOW-30 holds), 300 N from 7.16 (FAST-45), 600 N from 14.3 (none)."""
    cat = read_catalogue(files / "motors.csv")
    tr = read_drives(files / "drives.toml")["xi_1"]
    F = [100.0, 300.0, 600.0]
    got = lightest_holding_motors(np.array(F)[:, None] * np.ones(11), cat, tr)
    c = 2 * math.pi / 0.002
    assert [cat.names[m] if m >= 0 else "" for m in got.motors.motor] == ["SLOW-30",
                                                                          "FAST-45", ""]
    assert got.motors.ratio[:2] == pytest.approx([0.9 * 300 / (c * 0.02), 10.0], rel=1e-12)
    assert got.reserve[:2] == pytest.approx(0.02 * c * got.motors.ratio[:2] / F[:2],
                                            rel=1e-12)
    assert 0.02 * c * 0.9 * 300 / (c * 0.02) / 300 < 1.5  # SLOW-30 would not hold 300 N
    assert np.isnan(got.reserve[2]) and np.isnan(got.adjustment_energy[2])
    # the adjustment: F / (c N eta) at 20 mm/s for 1 s, no acceleration; energy by hand
    j, n = cat.names.index("SLOW-30"), got.motors.ratio[0]
    tau, w = 100 / (c * n * 0.9), c * n * 0.02
    assert got.motors.peak_torque[0] == pytest.approx(tau, rel=1e-12)
    assert got.adjustment_energy[0] == pytest.approx(
        tau * w + cat.resistance[j] * (tau / cat.torque_constant[j]) ** 2, rel=1e-12)
    for d, cycle in enumerate(_held(F)):
        (sel,) = select_all({"xi_1": tr}, cycle, cat)
        first = sel.options[0]
        assert first.feasible == got.motors.feasible[d], first.failing
        if d == 1:  # select's ranking: the lighter SLOW-30 fails on its brake
            slow = next(o for o in sel.options if o.motor == "SLOW-30")
            assert not slow.feasible and slow.failing.startswith("the brake does not hold")
        if first.feasible:
            assert cat.names[got.motors.motor[d]] == first.motor
            assert got.motors.ratio[d] == pytest.approx(first.ratio, rel=1e-9)
            assert got.reserve[d] == pytest.approx(
                check_holding(tr, F[d], first.ratio).reserve, rel=1e-12)
        else:
            assert all("the brake does not hold" in o.failing for o in sel.options)


def test_a_brake_with_candidate_screws_holds_at_each_parts_lead(files):
    """`part = "any"`: every HIWIN screw is a candidate with its own lead (the brake's
    least ratio differs by part) and root diameter: 0.6 m fixed-free, the held load
    buckles the lighter screws first (half the Euler load: 333 N for the 9.9 mm root of
    R12-05, 960 N for R16-05's 12.9 mm, 2820 N for R20-05's 16.9 mm), while a brake of
    0.2 N*m holds up to 1676 N through a 5 mm lead at N = 10. The lightest feasible motor +
    screw is `select_all`'s."""
    cat = read_catalogue(files / "motors.csv")
    text = DRIVES.split("[drives.xi_2]")[0].replace(
        "lead = 0.002\n", 'part = "any"\nlength = 0.6\nends = "fixed-free"\n')
    text = text.replace("efficiency = 0.9\nback_efficiency = 0.8\n", "").replace(
        "brake_torque = 0.02", "brake_torque = 0.2")
    (files / "any.toml").write_text(text)
    tr = read_drives(files / "any.toml")["xi_1"]
    assert len(tr.candidates) > 1
    F = [100.0, 600.0, 1500.0, 3000.0]
    got = lightest_holding_motors(np.array(F)[:, None] * np.ones(11), cat, tr)
    seen = set()
    for d, cycle in enumerate(_held(F)):
        (sel,) = select_all({"xi_1": tr}, cycle, cat)
        first = sel.options[0]
        assert got.motors.feasible[d] == first.feasible, (F[d], first.failing)
        seen.add(first.part if first.feasible else "")
        if first.feasible:
            chosen = tr.candidates[got.motors.part[d]]
            assert (cat.names[got.motors.motor[d]], chosen.part.name) == (first.motor,
                                                                          first.part)
            assert got.motors.ratio[d] == pytest.approx(first.ratio, rel=1e-9)
            assert got.motors.transmission_mass[d] == first.transmission_mass
    assert seen == {"HIWIN R12-05K4-FSCDIN", "HIWIN R16-05T3-FSIDIN", "HIWIN R20-05K4-FSCDIN",
                    ""}, seen  # not vacuous: the held load decides the part


SPEC = """
[model]
file = "{model}"
[sizing]
drives = "drives.toml"
catalogue = "motors.csv"
stride_m = 1.3
[[motions]]
file = "{motion}"
samples = 61
[sampling]
method = "grid"
[[parameters]]
path = "drives.xi_1.adjust_time"
values = [1.0, 3.0]
[[parameters]]
path = "g_m_s2"
values = [9.81, 20.0, 40.0, 80.0]
[[parameters]]
path = "motion.speed_factor"
values = [1.0, 1.5]
"""


def test_sweep_rows_with_hold_drives_are_select_alls_first_and_its_totals(files):
    pytest.importorskip("pyarrow")
    import dataclasses

    from exolink.dynamics import inverse_dynamics
    from exolink.motion.files import load_motion
    from exolink.sweep import read_spec
    from exolink.sweep.evaluate import evaluate_designs
    from exolink.synthesis import synthesize

    path = files / "spec.toml"
    path.write_text(SPEC.format(model=EXAMPLES / "article.toml",
                                motion=EXAMPLES / "article_motion.toml"))
    spec = read_spec(path)
    frame = evaluate_designs(spec)
    motion = load_motion(EXAMPLES / "article_motion.toml")
    cat, drives = read_catalogue(files / "motors.csv"), read_drives(files / "drives.toml")
    outcomes = set()
    for design, (_, row) in zip(spec.designs, frame.iterrows(), strict=True):
        chain, f = article_design(design), design["motion.speed_factor"]
        seg = segment_from_controls(synthesize(chain, motion, motion.times(61)))
        qd, qdd = seg.qd * f, seg.qdd * f * f
        cycle = duty_cycle([dataclasses.replace(
            seg, t=seg.t / f, qd=qd, qdd=qdd,
            Q=inverse_dynamics(chain, q=seg.q, qd=qd, qdd=qdd))])
        xi_1 = drives["xi_1"]
        assert xi_1.hold is not None
        held_drives = dict(drives, xi_1=dataclasses.replace(xi_1, hold=dataclasses.replace(
            xi_1.hold, adjust_time=design["drives.xi_1.adjust_time"])))
        selections = select_all(held_drives, cycle, cat)
        for sel in selections:
            c, first = sel.coordinate, sel.options[0]
            assert row[f"feasible_{c}"] == first.feasible, (design, c, first.failing)
            if c == "alpha_1":
                continue
            k = cycle.coordinates.index(c)
            held = float(np.abs(cycle.Q[:, k]).max())
            assert row[f"held_{force_name(c)}_N"] == pytest.approx(held, rel=1e-12)
            lightest = cat.names[int(np.argmin(cat.mass))]
            outcomes.add((c, first.motor if first.feasible else "",
                          first.feasible and first.motor != lightest))
            if not first.feasible:
                assert row[f"motor_{c}"] == "" and np.isnan(row[f"hold_reserve_{c}"])
                continue
            assert row[f"motor_{c}"] == first.motor, (design, c)
            assert row[f"ratio_{c}"] == pytest.approx(first.ratio, rel=1e-9)
            assert row[f"hold_reserve_{c}"] == pytest.approx(
                check_holding(held_drives[c], held, first.ratio).reserve, rel=1e-9)
        if not row["feasible"]:
            assert np.isnan(row["energy_per_cycle_J"])
            continue
        totals = design_totals(cycle, selections, cat, stride=1.3)
        for c in ("xi_1", "xi_2"):
            assert row[f"adjustment_energy_{c}_J"] == pytest.approx(
                totals.drives[c].adjustment_energy, rel=1e-9)
        assert row["motor_mass_kg"] == pytest.approx(totals.motor_mass, rel=1e-12)
        assert row["energy_per_cycle_J"] == pytest.approx(totals.energy_per_cycle, rel=1e-7)
        assert row["energy_per_km_J"] == pytest.approx(totals.energy_per_km, rel=1e-7)
        assert row["peak_electrical_power_W"] == pytest.approx(totals.peak_electrical_power,
                                                               rel=1e-7)
        outcomes.add(("design", "feasible", True))
    # not vacuous: on xi_1 the lightest motor wins for some designs, its brake fails and
    # the next wins for others, none holds for the heaviest loads; xi_2 buckles under
    # its held load for some; some designs are feasible throughout
    assert {("xi_1", "SLOW-30", False), ("xi_1", "FAST-45", True), ("xi_1", "", False),
            ("xi_2", "SLOW-30", False), ("xi_2", "", False),
            ("design", "feasible", True)} <= outcomes, outcomes


def test_a_design_whose_screw_no_longer_locks_is_invalid_with_its_reason(files):
    """Lead 2 mm locks the 10 mm screw (lead angle 3.64° < friction angle 5.71°), 4 mm
    does not (7.26°): that design is recorded as invalid, the drives file's reason."""
    pytest.importorskip("pyarrow")
    from exolink.sweep import read_spec
    from exolink.sweep.evaluate import evaluate_designs

    path = files / "spec.toml"
    path.write_text(SPEC.format(model=EXAMPLES / "article.toml",
                                motion=EXAMPLES / "article_motion.toml")
                    .split("[[parameters]]")[0]
                    + '[[parameters]]\npath = "drives.xi_2.lead"\nvalues = [0.002, 0.004]\n')
    frame = evaluate_designs(read_spec(path))
    assert frame["valid"].tolist() == [True, False]
    assert "drives.xi_2: hold = true with no brake_torque, and the screw is not self-locking" \
        in frame["reason"][1]
    assert frame["motor_xi_2"][0] == "SLOW-30" and frame["hold_reserve_xi_2"][0] > 1.5


# ILLUSTRATIVE: a winding and housing that heat within seconds (tau_w 0.5 s, tau_m 5 s)
QUICK = "QUICK-20,0.2,0.6,900,2e-6,200,20,0.8,24,2,20,0.5,5,125,illustrative\n"


@pytest.mark.parametrize(("walk", "rate"), [(Walk(), 1200.0), (Walk(), 1.0),
                                            (Walk(duration=20.0, ambient=40.0), 1200.0),
                                            (Walk(duration=6.0), 1200.0)])
def test_a_hold_drives_winding_heats_over_its_adjustments_as_in_select(tmp_path, walk, rate):
    """With thermal data `select` plays the adjustment (here 2.5 s) every 3600 / rate
    seconds (1200 an hour: every 3 s) over the walk, the winding cooling in between; the
    batched choice plays each design's adjustment on a unit time scale at speed
    1 / adjust_time, with the same period: the same winding, the same motor (the limit
    decides some when the adjustments follow closely)."""
    from .test_sweep_thermal import HOT, _without_thermal

    path = tmp_path / "motors.csv"
    path.write_text(Path(CATALOGUES["datasheets-thermal"]).read_text() + HOT + QUICK)
    cat = read_catalogue(path)
    tr = _screw_hold_drive(tmp_path, rate)
    F = np.array([30.0, 100.0, 212.0, 300.0, 520.0, 560.0, 620.0, 1000.0, 3000.0, 30000.0])
    got = lightest_holding_motors(F[:, None] * np.ones(11), cat, tr, walk=walk)
    decided = 0
    for d, cycle in enumerate(_held(F)):
        (sel,) = select_all({"xi_1": tr}, cycle, cat, walk=walk)
        (cold,) = select_all({"xi_1": tr}, cycle, _without_thermal(cat), walk=walk)
        first = sel.options[0]
        decided += (first.feasible, first.motor) != (cold.options[0].feasible,
                                                     cold.options[0].motor)
        assert got.motors.feasible[d] == first.feasible, (F[d], first.failing)
        if first.feasible:
            assert cat.names[got.motors.motor[d]] == first.motor, F[d]
            assert got.motors.ratio[d] == pytest.approx(first.ratio, rel=1e-9)
    assert got.motors.feasible.any() and not got.motors.feasible.all()
    assert decided if rate == 1200.0 and walk.duration > 6.0 else True


@pytest.mark.parametrize("rate", [1200.0, 360.0, 1.0, 0.0])
def test_a_hold_drives_winding_heats_only_while_it_adjusts(tmp_path, rate):
    """The winding temperature `select` reports for a hold drive against the two-node
    model integrated with matrix exponentials: constant losses ``P = R tau^2 / k_t^2``
    (a constant-speed adjustment: ``tau`` constant) for ``adjust_time`` = 2.5 s, then
    none (held: the motor is off) until the next adjustment, ``3600 / rate`` s later
    (a single one for rate 0), over the one-hour walk; the peak rise is that of the last
    adjustment's samples. At one adjustment an hour the winding stays far below the
    rise of adjusting all the time (which `select` assumed before)."""
    from scipy.linalg import expm

    path = tmp_path / "motors.csv"
    path.write_text(Path(CATALOGUES["datasheets-thermal"]).read_text().split("Faulhaber")[0]
                    + QUICK)
    cat = read_catalogue(path)
    tr = _screw_hold_drive(tmp_path, rate)
    (sel,) = select_all({"xi_1": tr}, _held([150.0])[0], cat)
    (o,) = sel.options
    assert o.peak_torque == pytest.approx(o.rms_torque, rel=1e-12)
    P = cat.resistance[0] * (o.rms_torque / cat.torque_constant[0]) ** 2         # [W]
    r_wh, r_ha = (cat.thermal_resistance_winding_housing[0],
                  cat.thermal_resistance_housing_ambient[0])
    tau_w, tau_m = cat.thermal_time_constant_winding[0], cat.thermal_time_constant_motor[0]
    A = np.array([[-1 / tau_w, 1 / tau_w],
                  [r_ha / (r_wh * tau_m), -r_ha / (r_wh * tau_m) - 1 / tau_m]])
    b = np.array([r_wh / tau_w, 0.0]) * P    # x' = A x + b: (C_w x_w' = P - ..., C_h x_h')

    def heat(x, h):
        return expm(A * h) @ x + np.linalg.solve(A, (expm(A * h) - np.eye(2)) @ b)

    T, period = 2.5, (math.inf if rate == 0 else 3600.0 / rate)
    n = 1 if rate == 0 else math.ceil(3600.0 / period - 1e-9)
    x = np.zeros(2)
    for _ in range(n - 1):
        x = expm(A * (period - T)) @ heat(x, T)
    peak = max(heat(x, h)[0] for h in np.linspace(0.0, T, 5))
    assert o.winding_temperature == pytest.approx(25.0 + peak, rel=1e-9)
    if rate <= 1:
        assert peak < 0.35 * (r_wh + r_ha) * P  # far from the steady rise


def test_a_hold_drives_own_columns_are_objectives_and_constraints_end_to_end(files):
    """``hold_reserve_<c>`` as a ``min`` constraint and ``adjustment_energy_<c>_J`` as an
    objective, through ``exolink sweep --report``, along two motions: the designs kept
    are those feasible on every motion with the reserve at least its bound on each (here
    by the rows), ``ranked.csv`` holds the reserve's smallest and the energy's largest
    over the motions, and the page's menus offer both, with their units, at those values
    (before: the reserve labelled "[unit: docs/sweeps.md]" and shown at its largest)."""
    pytest.importorskip("pyarrow")
    pytest.importorskip("plotly")
    import pandas as pd

    from exolink.cli import main
    from exolink.sweep.run import load_results

    from ._sweep_report_helpers import as_shown, page_data, unpacked

    text = SPEC.format(model=EXAMPLES / "article.toml", motion=EXAMPLES / "article_motion.toml")
    second = text[text.index("[[motions]]"):text.index("[sampling]")].replace(
        "samples = 61", 'samples = 41\nname = "walk41"')
    path = files / "spec.toml"
    path.write_text(text.replace("[sampling]", second + "[sampling]") + """
[objectives]
rank = "motor_mass_kg"
pareto = ["adjustment_energy_xi_1_J", "positive_work_J"]
[constraints]
min = { hold_reserve_xi_1 = 2.0 }
""")
    out = files / "out"
    assert main(["sweep", str(path), "--out", str(out), "--workers", "1", "--report"]) == 0
    frame = load_results(out)
    assert frame["motion"].nunique() == 2
    by = frame.groupby("design_key", sort=False)
    drives = by[["valid", "feasible_alpha_1", "feasible_xi_1", "feasible_xi_2"]].all().all(axis=1)
    held = by["hold_reserve_xi_1"].min()
    kept = [k for k in by.groups if drives[k] and held[k] >= 2.0]
    assert kept and any(drives[k] and held[k] < 2.0 for k in by.groups)  # the bound bites
    csv = pd.read_csv(out / "report" / "ranked.csv").set_index("design_key")
    assert sorted(csv.index) == sorted(kept)
    assert csv["hold_reserve_xi_1"].tolist() == held[csv.index].tolist()
    assert (held[csv.index] < by["hold_reserve_xi_1"].max()[csv.index]).any()  # motions differ
    assert csv["adjustment_energy_xi_1_J"].tolist() == by["adjustment_energy_xi_1_J"].max()[
        csv.index].tolist()
    report = out / "report" / "report.html"
    data = page_data(report)["sweep"]
    objectives = {o["name"]: o for o in data["objectives"]}
    assert objectives["hold_reserve_xi_1"]["label"] == "hold_reserve_xi_1 [–]"
    assert objectives["hold_reserve_xi_1"]["direction"] is None
    assert objectives["adjustment_energy_xi_1_J"]["label"] == (
        "adjustment_energy_xi_1_J [J] (minimized)")
    assert {"hold_reserve_xi_2", "adjustment_energy_xi_2_J", "held_F_1_N"} <= set(objectives)
    drawn = {k: j for j, k in enumerate(data["keys"])}
    for column in ("hold_reserve_xi_1", "adjustment_energy_xi_1_J"):
        values = unpacked(objectives[column]["values"])
        assert [values[drawn[k]] for k in csv.index] == [as_shown(v) for v in csv[column]]
    [front] = [f for f in data["fronts"]
               if (f["x"], f["y"]) == ("adjustment_energy_xi_1_J", "positive_work_J")]
    assert front["designs"]
    below = sum(1 for k in by.groups if by["valid"].all()[k] and held[k] < 2.0)
    assert f"<td>hold_reserve_xi_1 [–] &lt; 2</td><td>{below}</td>" in report.read_text(
        encoding="utf-8")
