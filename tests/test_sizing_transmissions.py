"""Transmissions: hand-computed motor torques and speeds; the drives file and its errors."""

import math

import numpy as np
import pytest

from exolink.actuators import EXAMPLE_DRIVES, read_drives
from exolink.actuators.transmissions import Transmission
from exolink.errors import TableError


def _screw(lead=0.005, eta=0.9, eta_b=0.8, ratio=1.0):
    return Transmission("xi_1", "screw", eta, eta_b, (ratio, ratio), lead=lead)


def test_screw_driving_and_back_driven():
    """Lead 5 mm, eta 0.9, eta_b 0.8, F = 100 N.

    Extending at 0.1 m/s (driving): tau = F p / (2 pi eta) = 0.5 / (1.8 pi) = 0.0884194 N*m,
    motor speed 2 pi 0.1 / 0.005 = 40 pi rad/s. Retracting at 0.1 m/s under the same push
    (back-driven): tau = F p eta_b / (2 pi) = 0.4 / (2 pi) = 0.0636620 N*m.
    With J_m = 1e-5 kg*m^2 and xi'' = 2 m/s^2: + J_m (2 pi / p) xi'' = 0.0251327 N*m.
    """
    tr = _screw()
    F, qd = np.array([100.0, 100.0]), np.array([0.1, -0.1])
    assert tr.motor_torque(F, qd, 0 * qd, 1.0, 0.0) == pytest.approx([0.0884194128, 0.0636619772])
    assert tr.motor_speed(qd, 1.0) == pytest.approx([40 * math.pi, -40 * math.pi])
    assert tr.motor_torque(F, qd, np.array([2.0, 2.0]), 1.0, 1e-5) == pytest.approx(
        [0.0884194128 + 0.0251327412, 0.0636619772 + 0.0251327412])


def test_screw_with_a_gear_and_a_gear_and_a_rack():
    """A 3:1 stage before the screw divides the torque by 3, multiplies speed and the
    rotor term by 3. Gear N = 50, eta 0.8: Q = 40 N*m driving -> 1 N*m, back-driven
    (eta_b 0.6) -> 40 * 0.6 / 50 = 0.48 N*m; rotor term J N qdd = 1e-4 * 50 * 3 = 0.015 N*m.
    Rack r = 10 mm, eta 0.95: F = 190 N driving -> F r / eta = 2 N*m; speed v / r."""
    tr = _screw(ratio=3)
    assert tr.motor_torque(100.0, 0.1, 2.0, 3.0, 1e-5) == pytest.approx(
        0.0884194128 / 3 + 3 * 0.0251327412)
    assert tr.motor_speed(0.1, 3.0) == pytest.approx(120 * math.pi)
    gear = Transmission("beta_1", "gear", 0.8, 0.6, (50.0, 50.0))
    assert gear.motor_torque(np.array([40.0, 40.0]), np.array([1.0, -1.0]), np.array([3.0, 0.0]),
                             50.0, 1e-4) == pytest.approx([1.0 + 0.015, 0.48])
    assert gear.motor_speed(2.0, 50.0) == pytest.approx(100.0)
    rack = Transmission("xi_2", "rack", 0.95, 0.9, (1.0, 1.0), radius=0.01)
    assert rack.motor_torque(190.0, 0.2, 0.0, 1.0, 0.0) == pytest.approx(2.0)
    assert rack.motor_speed(0.2, 1.0) == pytest.approx(20.0)


def test_holding_counts_as_driving():
    """At qd = 0 the motor holds the load through the gear with the driving efficiency."""
    gear = Transmission("beta_1", "gear", 0.5, 0.5, (10.0, 10.0))
    assert gear.motor_torque(10.0, 0.0, 0.0, 10.0, 0.0) == pytest.approx(2.0)


def test_the_example_drives_file():
    drives = read_drives(EXAMPLE_DRIVES)
    assert list(drives) == ["alpha_1", "beta_1", "xi_1", "gamma_1", "alpha_2", "beta_2", "xi_2"]
    assert {drives[c].kind for c in ("xi_1", "xi_2")} == {"screw"}
    assert all(drives[c].kind == "gear" for c in drives if not c.startswith("xi_"))


@pytest.mark.parametrize("body, message", [
    ('transmission = "gear"\nratio = -3\nefficiency = 0.8',
     r"drives\.beta_1\.ratio = -3 must be > 0"),
    ('transmission = "gear"\nratio = 10\nefficiency = 1.2',
     r"efficiency = 1\.2 must be in \(0, 1\]"),
    ('transmission = "gear"\nratio = 10\nefficiency = 0', r"efficiency = 0 must be in \(0, 1\]"),
    ('transmission = "gear"\nratio = 10\nefficiency = 0.9\nback_efficiency = -0.1',
     r"back_efficiency = -0\.1 must be in \(0, 1\]"),
    ('transmission = "gear"\nratio = 10', r"efficiency = None must be a finite number"),
    ('transmission = "gear"\nefficiency = 0.9', "a gear needs 'ratio'"),
    ('transmission = "gear"\nratio = 10\nratio_range = [1, 2]\nefficiency = 0.9', "not both"),
    ('transmission = "gear"\nratio_range = [20, 2]\nefficiency = 0.9', "N_min > N_max"),
    ('transmission = "gear"\nratio = 10\nefficiency = 0.9\nlead = 0.1', "unknown key.*lead"),
    ('transmission = "screw"\nlead = 0.004\nefficiency = 0.9', "beta_1 is an angle; use a gear"),
    ('transmission = "belt"\nratio = 10\nefficiency = 0.9', "must be one of gear, screw, rack"),
    ('transmission = "gear"\nratio = "ten"\nefficiency = 0.9', "ratio = 'ten' must be a finite"),
])
def test_bad_drives_files(tmp_path, body, message):
    path = tmp_path / "d.toml"
    path.write_text(f"[drives.beta_1]\n{body}\n")
    with pytest.raises(ValueError, match=message) as exc:
        read_drives(path)
    assert "\n" not in str(exc.value) and str(path) in str(exc.value)


@pytest.mark.parametrize("text, message", [
    ('[drives.xi_1]\ntransmission = "screw"\nlead = -0.004\nefficiency = 0.9',
     "lead = -0.004 must be > 0"),
    ('[drives.xi_1]\ntransmission = "gear"\nratio = 3\nefficiency = 0.9', "xi_1 is a length"),
    ('[drives.foo]\ntransmission = "gear"\nratio = 3\nefficiency = 0.9', "not a coordinate name"),
    ('[motor.xi_1]\nx = 1', "unknown top-level key"),
    ("[drives.xi_1\n", "not valid TOML"),
    ("", "no \\[drives"),
])
def test_bad_drives_files_other(tmp_path, text, message):
    path = tmp_path / "d.toml"
    path.write_text(text)
    with pytest.raises(ValueError, match=message) as exc:
        read_drives(path)
    assert "\n" not in str(exc.value)


def test_motor_work_balances_load_work_and_losses():
    """Energy: tau_m w_m = Q qd e + J k^2 qdd qd, so over a motion the motor's work is
    W+ / eta + eta_b W- + the change of the rotor's kinetic energy J k^2 qd^2 / 2
    (W+ >= 0 the work done on the load while driving, W- <= 0 while back-driven)."""
    tr = Transmission("beta_1", "gear", 0.8, 0.6, (30.0, 30.0))
    t = np.linspace(0, 1.3, 20001)
    qd = np.cos(5 * t) + 0.3
    qdd = -5 * np.sin(5 * t)
    Q = 20 * np.sin(3 * t + 0.4)
    J, N = 2e-4, 30.0
    tau, w = tr.motor_torque(Q, qd, qdd, N, J), tr.motor_speed(qd, N)
    P = Q * qd
    w_plus = np.trapezoid(np.maximum(P, 0), t)
    w_minus = np.trapezoid(np.minimum(P, 0), t)
    kinetic = J * N * N * (qd[-1] ** 2 - qd[0] ** 2) / 2
    assert w_plus > 0 > w_minus
    assert np.trapezoid(tau * w, t) == pytest.approx(w_plus / 0.8 + 0.6 * w_minus + kinetic,
                                                     rel=1e-6)


def test_a_drives_file_reports_all_its_problems(tmp_path):
    path = tmp_path / "d.toml"
    path.write_text('colour = 1\n'
                    '[drives.beta_1]\ntransmission = "gear"\nratio = -3\nefficiency = 1.2\n'
                    '[drives.xi_1]\ntransmission = "screw"\nlead = "x"\nefficiency = 0.9\n'
                    '[drives.foo]\ntransmission = "gear"\n')
    with pytest.raises(TableError) as exc:
        read_drives(path)
    assert exc.value.problems == (
        f"{path}: unknown top-level key(s) colour (expected [drives.<coordinate>] tables)",
        f"{path}: drives.beta_1.efficiency = 1.2 must be in (0, 1]",
        f"{path}: drives.beta_1.ratio = -3 must be > 0",
        f"{path}: drives.xi_1.lead = 'x' must be a finite number",
        f"{path}: drives.foo: 'foo' is not a coordinate name (alpha_1, xi_2, ...)",
    )
    assert str(exc.value) == "; ".join(exc.value.problems) and "\n" not in str(exc.value)
