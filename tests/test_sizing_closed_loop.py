"""The closed-loop check: the chosen motors drive the article's leg along its gait."""

import numpy as np
import pytest

from exolink.actuators import read_drives, read_sizing
from exolink.actuators.closed_loop import LimitHit, check_closed_loop
from exolink.article import article_chain, walking_law
from exolink.cli import main
from exolink.io.atomic import MANIFEST
from exolink.motion.base import Trajectory
from exolink.synthesis import synthesize

from ._sizing_helpers import csv_rows

COORDINATES = ("alpha_1", "beta_1", "xi_1", "gamma_1", "alpha_2", "beta_2", "xi_2")
GEAR = 'transmission = "gear"\nratio = 50\nefficiency = 0.8\nback_efficiency = 0.7\n'
SCREW = 'transmission = "screw"\nlead = 0.005\nratio = 1\nefficiency = 0.9\nback_efficiency = 0.8\n'
HEADER = "name,continuous_torque_Nm,peak_torque_Nm,max_speed_rad_s,rotor_inertia_kgm2,mass_kg\n"


def _size(root, name, motor):
    """``exolink size`` of the article's gait with one catalogue motor at fixed ratios."""
    (root / "drives.toml").write_text("".join(
        f"[drives.{c}]\n" + (SCREW if c.startswith("xi") else GEAR) + "\n" for c in COORDINATES))
    (root / f"{name}.csv").write_text(HEADER + motor + "\n")
    assert main(["size", "--controls", str(root / "controls.csv"), "--drives",
                 str(root / "drives.toml"), "--catalog", str(root / f"{name}.csv"),
                 "--out", str(root / name)]) == 0
    return root / name


@pytest.fixture(scope="module")
def sized(tmp_path_factory):
    root = tmp_path_factory.mktemp("closed_loop")
    law = walking_law()
    synthesize(article_chain(), law, law.times(181)).to_csv(root / "controls.csv")
    return (root, _size(root, "big", "BIG,4,9,400,1e-4,2"),
            _size(root, "small", "SMALL,1,3,400,1e-4,1"))


def test_the_motor_torques_are_those_the_sizing_computed(sized):
    """Without mismatch or noise, and no limit reached, the loop's motor torques are
    those of the sizing's formula tau = Q e / (c N) + J c N qdd on the gait (Q from the
    inverse dynamics): only the feedback's small corrections differ. The tracking error
    is small but not zero (a sampled controller on a plant with armature and
    direction-dependent losses: not the tautology of computed torque on its own model)."""
    root, big, _ = sized
    chain, law = article_chain(), walking_law()
    check = check_closed_loop(chain, law, read_sizing(big, chain))
    assert check.verified and not np.any(check.limit)
    controls = synthesize(chain, law, check.t)
    drives = read_drives(root / "drives.toml")
    for k, c in enumerate(chain.coordinates):
        tau = drives[c].motor_torque(controls.Q[:, k], controls.qd[:, k], controls.qdd[:, k],
                                     drives[c].ratio_range[0], 1e-4)
        # away from the reversals (where driving and back-driven switch: a tiny tracking
        # error moves the switch, the torque jumps by the factor 1 / (eta eta_b),
        # and the leg lags for a few ms in the transmission's friction band)
        qd = controls.qd[:, k]
        reversals = check.t[1:][np.sign(qd[1:]) != np.sign(qd[:-1])]
        moving = np.all(np.abs(check.t[:, None] - reversals[None, :]) > 0.02, axis=1)
        moving &= np.abs(qd) > 0.05 * np.abs(qd).max()
        assert moving.mean() > 0.6
        np.testing.assert_allclose(check.tau[moving, k], tau[moving],
                                   atol=0.1 * np.abs(tau).max(), err_msg=c)
        rms = np.sqrt(np.mean((check.tau[:, k] - tau) ** 2) / np.mean(tau ** 2))
        assert rms < 0.2, c
    assert 0 < check.max_error.max() < np.radians(1.0)


def test_model_mismatch_and_noise_degrade_tracking_within_tolerance(sized):
    chain, law = article_chain(), walking_law()
    sizing = read_sizing(sized[1], chain)
    exact = check_closed_loop(chain, law, sizing)
    off = check_closed_loop(chain, law, sizing, mismatch=0.1, noise=1e-4)
    assert off.verified
    # the hip and knee, dominated by gravity, track worse with a 10 % heavier model (at
    # the ankle a heavier model pushes through the gear's friction band instead)
    for c in ("alpha_1", "beta_1"):
        k = chain.coordinates.index(c)
        assert off.rms_error[k] > 1.5 * exact.rms_error[k], c


def test_an_undersized_motor_fails_and_names_the_limit(sized):
    chain, law = article_chain(), walking_law()
    check = check_closed_loop(chain, law, read_sizing(sized[2], chain))
    assert not check.verified
    k = chain.coordinates.index("beta_1")
    assert check.time_at_limit(LimitHit.PEAK)[k] > 0.2
    first = next(f for f in check.failures if f.startswith("beta_1"))
    assert "tracking error" in first and "at its peak-torque (current) limit" in first


@pytest.mark.slow
def test_cli_verified_exit_0_and_not_verified_exit_1(sized, tmp_path, capsys):
    _, big, small = sized
    args = ["simulate", "--article", "--t-end", "0.36", "--mismatch", "0.1", "--noise", "1e-4"]
    assert main(args + ["--sizing", str(big), "--out", str(tmp_path / "ok")]) == 0
    assert "the sizing is verified" in capsys.readouterr().out
    assert {p.name for p in (tmp_path / "ok").iterdir()} == {
        MANIFEST, "closed_loop.csv", "closed_loop.md"}
    assert main(args + ["--sizing", str(small), "--out", str(tmp_path / "no")]) == 1
    out = capsys.readouterr().out
    assert "NOT verified" in out and "beta_1: tracking error" in out
    assert "**Not verified**" in (tmp_path / "no" / "closed_loop.md").read_text()


def test_cli_a_folder_that_is_not_a_sizing_is_exit_2_nothing_written(tmp_path, capsys):
    code = main(["simulate", "--article", "--t-end", "0.36", "--sizing", str(tmp_path),
                 "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2 and "not an 'exolink size' output folder" in err
    assert len(err.strip().splitlines()) == 1 and not (tmp_path / "out").exists()


class _HeldLength(Trajectory):
    """The article's gait with ``xi_1`` held at its initial length except one adjustment:
    ``dx`` [m] over ``[t0, t1]`` [s] along a quintic (zero speed and acceleration at
    both ends)."""

    def __init__(self, t0: float, t1: float, dx: float):
        self.law = walking_law()
        self.coordinates, self.t_start, self.t_end = (
            self.law.coordinates, self.law.t_start, self.law.t_end)
        self.k, self.t0, self.t1, self.dx = self.coordinates.index("xi_1"), t0, t1, dx
        self.x0 = float(self.law.evaluate(np.array([0.0]))[0][0, self.k])

    def evaluate(self, t):
        q, qd, qdd = self.law.evaluate(t)
        T = self.t1 - self.t0
        u = np.clip((np.asarray(t, dtype=float) - self.t0) / T, 0.0, 1.0)
        q[..., self.k] = self.x0 + self.dx * (10 * u ** 3 - 15 * u ** 4 + 6 * u ** 5)
        qd[..., self.k] = self.dx / T * (30 * u ** 2 - 60 * u ** 3 + 30 * u ** 4)
        qdd[..., self.k] = self.dx / T ** 2 * (60 * u - 180 * u ** 2 + 120 * u ** 3)
        return q, qd, qdd


SELF_LOCKING = ('transmission = "screw"\nlead = 0.002\ndiameter = 0.010\nfriction = 0.1\n'
                'ratio = 1\nhold = true\nadjust_speed = 0.1\n')


def _size_held(root, name, brake=None):
    """``exolink size`` of the held gait, xi_1 a hold drive with a brake [N*m], or without
    one a self-locking lead screw (tan(phi) / tan(lam) = 0.1 pi 10 / 2 = 1.571)."""
    held = (SELF_LOCKING if brake is None
            else SCREW + f"hold = true\nbrake_torque = {brake}\nadjust_speed = 0.1\n")
    (root / f"{name}.toml").write_text("".join(
        f"[drives.{c}]\n" + (held if c == "xi_1" else SCREW if c.startswith("xi") else GEAR)
        + "\n" for c in COORDINATES))
    (root / "big.csv").write_text(HEADER + "BIG,4,9,400,1e-4,2\n")
    assert main(["size", "--controls", str(root / "held.csv"), "--drives",
                 str(root / f"{name}.toml"), "--catalog", str(root / "big.csv"),
                 "--out", str(root / name)]) == 0
    return root / name


@pytest.fixture(scope="module")
def held(tmp_path_factory):
    root = tmp_path_factory.mktemp("held")
    gait = _HeldLength(0.1, 0.2, 0.005)  # 5 mm in 0.1 s: at most 94 mm/s
    synthesize(article_chain(), gait, gait.times(181)).to_csv(root / "held.csv")
    return (gait, _size_held(root, "braked", 1.2), _size_held(root, "weak", 0.1),
            _size_held(root, "locking"))


def test_a_hold_drive_is_locked_while_held_and_driven_while_adjusted(held):
    """xi_1 stands still but for 0.1 s: locked by its brake (motor off) for the rest,
    bearing what the inverse dynamics of the gait says the drive must give (the lock's
    load comes from the constrained forward dynamics: an independent computation);
    driven by its motor during the adjustment, within the tolerance."""
    gait, braked, *_ = held
    chain = article_chain()
    check = check_closed_loop(chain, gait, read_sizing(braked, chain))
    assert check.verified, check.failures
    k = chain.coordinates.index("xi_1")
    locked = check.limit[:, k] == LimitHit.HELD
    adjusting = (check.t > 0.1) & (check.t < 0.2)
    assert not np.any(locked & adjusting) and np.all(locked | adjusting)
    assert np.all(check.tau[locked, k] == 0) and np.all(check.speed[locked, k] == 0)
    assert np.abs(check.tau[adjusting, k]).max() > 0
    # the brake holds the gait's load on xi_1 (within 3 % of its largest value: the other
    # coordinates track with small errors)
    F = synthesize(chain, gait, check.t).Q[:, k]
    np.testing.assert_allclose(check.held_load[locked, k], F[locked],
                               atol=0.03 * np.abs(F).max())
    assert np.all(np.isnan(check.held_load[~locked, k]))
    (c, text, ok), = check.holding
    assert c == "xi_1" and ok and "its holding torque is 1.2 N·m" in text
    assert check.max_error[k] < 1e-4  # 0.1 mm, while held and while adjusted


def test_a_hold_drive_whose_load_exceeds_its_brake_fails_naming_it(held):
    """Brake 0.1 N*m: the held load of about 117 N on a 5 mm lead puts 0.093 N*m on the
    shaft, times the safety factor 1.5 = 0.14 N*m > 0.1 N*m."""
    gait, _, weak, _ = held
    chain = article_chain()
    check = check_closed_loop(chain, gait, read_sizing(weak, chain))
    assert not check.verified
    k = chain.coordinates.index("xi_1")
    load = np.nanmax(np.abs(check.held_load[:, k]))
    need = 1.5 * load * 0.005 / (2 * np.pi)
    assert need > 0.1
    (failure,) = check.failures
    assert failure.startswith("xi_1: the hold drive does not hold")
    assert f"the brake needs {need:.4g} N·m, its holding torque is 0.1 N·m" in failure
    assert "**did not hold**" in check.markdown()
    # the sizing said so too: no motor of the drive is feasible, the brake named
    rows = [r for r in csv_rows(weak / "selection.csv") if r["drive"] == "xi_1"]
    assert rows and all(r["feasible"] == "0" and "the brake does not hold" in r["failing"]
                        for r in rows)


def test_a_self_locking_screw_holds_and_adjusts_both_ways(held):
    """Without a brake: the lead screw's self-locking holds (reserve 1.571 >= 1.5), and
    its motor drives the adjustment through the thread, whose back-driven efficiency is
    negative (-0.567: the motor drives while the load helps)."""
    gait, *_, locking = held
    chain = article_chain()
    check = check_closed_loop(chain, gait, read_sizing(locking, chain))
    assert check.verified, check.failures
    (c, text, ok), = check.holding
    assert ok and "on the self-locking screw, tan(phi)/tan(lam) = 1.57 against safety " \
                  "factor 1.5" in text
    k = chain.coordinates.index("xi_1")
    assert check.max_error[k] < 1e-4
    F = synthesize(chain, gait, check.t).Q[:, k]
    adjusting = (check.t > 0.1) & (check.t < 0.2)
    power = F * synthesize(chain, gait, check.t).qd[:, k]
    assert np.any(power[adjusting] < 0) and np.any(power[adjusting] > 0)  # both sides


def test_at_the_self_locking_limit_the_motor_turns_its_rotor_alone_while_the_load_helps(held):
    """At the limit lam = phi the back-driven efficiency is 0: while the load helps, the
    thread passes none of it to the motor (``tau_t = Q r tan(lam - phi) = 0``), so the
    motor accelerates its rotor alone and the coordinate with it: over a step of the
    zero-order-held torque, ``delta(k qd) = tau dt / J`` exactly (constant acceleration,
    which Runge-Kutta integrates exactly), whatever the leg does. Dividing the rotor's
    reflected inertia by the efficiency made it infinite."""
    import dataclasses

    gait, *_, locking = held
    chain = article_chain()
    sizing = read_sizing(locking, chain)
    drive = dataclasses.replace(sizing.drives["xi_1"], back_efficiency=0.0)
    sizing = dataclasses.replace(sizing, drives={**sizing.drives, "xi_1": drive})
    dt = 5e-4
    check = check_closed_loop(chain, gait, sizing, dt=dt)
    assert check.verified, check.failures
    k = chain.coordinates.index("xi_1")
    controls = synthesize(chain, gait, check.t)
    power = controls.Q[:, k] * controls.qd[:, k]
    helping = power < -0.2 * np.abs(power).max()       # well inside the back-driven part
    steps = np.flatnonzero(helping[:-1] & helping[1:])
    assert steps.size > 20
    J = drive.rotor_inertia + drive.transmission_inertia
    np.testing.assert_allclose(np.diff(check.speed[:, k])[steps], check.tau[steps, k] * dt / J,
                               rtol=1e-6, atol=1e-9 * np.abs(check.speed[:, k]).max())
