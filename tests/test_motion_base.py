"""A base from a motion file: ``base_`` channels, ``Trajectory.base``, the Jacobians."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from exolink import BaseMotion, examples
from exolink.errors import MotionError, TableError
from exolink.motion import AnalyticMotion, SampledMotion, load_motion

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def vee(S):
    return np.stack([S[..., 2, 1], S[..., 0, 2], S[..., 1, 0]], axis=-1)


def rotation_of(kind, x):
    """scipy's rotation (independent of exolink): 'xyz' is extrinsic x, y, z = Rz Ry Rx."""
    if kind == "rpy":
        return Rotation.from_euler("xyz", x).as_matrix()
    return Rotation.from_rotvec(x).as_matrix()


def check_against_differences(motion, kind, t, *, h=1e-5, tol=1e-8):
    """R against scipy; omega from dR/dt R^T = [omega]x and domega by central differences."""
    base = motion.base(t)
    x, _, _ = motion.base_values(t)
    names = list(motion.base_channels)
    cols = [names.index(c) for c in (("base_roll_rad", "base_pitch_rad", "base_yaw_rad")
                                     if kind == "rpy" else
                                     ("base_rx_rad", "base_ry_rad", "base_rz_rad"))]
    np.testing.assert_allclose(base.rotation, rotation_of(kind, x[..., cols]), rtol=0,
                               atol=1e-14)
    plus, minus = motion.base(t + h), motion.base(t - h)
    dR = (plus.rotation - minus.rotation) / (2 * h)
    S = dR @ np.swapaxes(base.rotation, -1, -2)
    np.testing.assert_allclose(S, -np.swapaxes(S, -1, -2), rtol=0, atol=tol)  # skew
    np.testing.assert_allclose(base.angular_velocity, vee(S), rtol=0, atol=tol)
    np.testing.assert_allclose(base.angular_acceleration,
                               (plus.angular_velocity - minus.angular_velocity) / (2 * h),
                               rtol=0, atol=10 * tol)
    np.testing.assert_allclose(base.velocity, (plus.position - minus.position) / (2 * h),
                               rtol=0, atol=tol)
    np.testing.assert_allclose(base.acceleration, (plus.velocity - minus.velocity) / (2 * h),
                               rtol=0, atol=10 * tol)
    return base


PATHS = {
    "x_m": "0.3*t", "y_m": "0.05*sin(3*t)", "z_m": "0.9 + 0.02*cos(7*t)",
}
ORIENT = {
    "rpy": {"roll_rad": "pi + 0.2*sin(5*t)", "pitch_rad": "0.3*cos(4*t)", "yaw_rad": "0.5*t^2"},
    "rotation_vector": {"rx_rad": "0.8*sin(2*t)", "ry_rad": "0.4 - 0.3*t",
                        "rz_rad": "0.2*cos(3*t)"},
    "small": {"rx_rad": "1e-3*sin(2*t)", "ry_rad": "2e-3*t", "rz_rad": "-1e-3*cos(3*t)"},
}


def analytic(orient):
    base = {f"base_{k}": v for k, v in {**PATHS, **ORIENT[orient]}.items()}
    return AnalyticMotion({"beta_1": "pi/2"}, base=base, t_start=0.0, t_end=1.0)


@pytest.mark.parametrize("orient", list(ORIENT))
def test_analytic_base_is_exact(orient):
    motion = analytic(orient)
    t = np.linspace(0.1, 0.9, 9)
    base = check_against_differences(motion, "rpy" if orient == "rpy" else "rotvec", t)
    assert isinstance(base, BaseMotion) and base.rotation.shape == (9, 3, 3)
    # the position and its derivatives by hand
    np.testing.assert_allclose(base.position[:, 2], 0.9 + 0.02 * np.cos(7 * t), rtol=0,
                               atol=1e-15)
    np.testing.assert_allclose(base.acceleration[:, 1], -9 * 0.05 * np.sin(3 * t), rtol=0,
                               atol=1e-14)
    np.testing.assert_allclose(base.velocity[:, 0], 0.3, rtol=0, atol=1e-15)


def test_roll_pitch_yaw_rates_by_hand():
    # a pure yaw rate: omega = yaw' e_z; a pure roll rate at yaw = pi/2: about the world's y
    m = AnalyticMotion({"beta_1": "pi/2"}, base={"base_roll_rad": "0", "base_pitch_rad": "0",
                                                  "base_yaw_rad": "2*t"}, t_start=0, t_end=1)
    np.testing.assert_allclose(m.base(0.3).angular_velocity, [0, 0, 2], atol=1e-15)
    m = AnalyticMotion({"beta_1": "pi/2"}, base={"base_roll_rad": "3*t", "base_pitch_rad": "0",
                                                  "base_yaw_rad": "pi/2"}, t_start=0, t_end=1)
    np.testing.assert_allclose(m.base(0.3).angular_velocity, [0, 3, 0], atol=1e-15)
    np.testing.assert_allclose(m.base(0.3).angular_acceleration, [0, 0, 0], atol=1e-15)


@pytest.mark.parametrize("orient", ["rpy", "rotation_vector"])
def test_sampled_base_follows_the_spline_derivatives(tmp_path, orient):
    exact = analytic(orient)
    t = np.linspace(0.0, 1.0, 201)
    x, xd, xdd = exact.base_values(t)
    names = exact.base_channels
    deg = {n: n.endswith("_rad") and k % 2 == 0 for k, n in enumerate(names)}
    header = ["t", "beta_1"] + [n[:-4] + "_deg" if deg[n] else n for n in names]
    cols = [t, np.full_like(t, np.pi / 2)] + [
        np.degrees(x[:, k]) if deg[n] else x[:, k] for k, n in enumerate(names)]
    lines = [",".join(header)] + [",".join(repr(float(v)) for v in row)
                                  for row in np.column_stack(cols)]
    path = tmp_path / "m.csv"
    path.write_text("\n".join(lines) + "\n")
    motion = load_motion(path)
    assert isinstance(motion, SampledMotion)
    assert motion.coordinates == ("beta_1",) and motion.base_channels == names
    tt = np.linspace(0.2, 0.8, 7)
    base = check_against_differences(motion, "rpy" if orient == "rpy" else "rotvec", tt,
                                     tol=1e-7)
    # and close to the exact base (a quintic fit of 201 samples)
    ref = exact.base(tt)
    for key, tol in (("rotation", 1e-9), ("angular_velocity", 1e-6),
                     ("angular_acceleration", 1e-3), ("acceleration", 1e-3)):
        np.testing.assert_allclose(getattr(base, key), getattr(ref, key), rtol=0, atol=tol)


def test_without_base_channels_the_base_is_none():
    assert examples.article() is not None
    assert AnalyticMotion({"beta_1": "t"}, t_start=0, t_end=1).base(0.5) is None
    assert load_motion(EXAMPLES / "article_motion.toml").base([0.1]) is None


def test_the_example_hangs_the_leg():
    motion = load_motion(EXAMPLES / "hung_leg_motion.toml")
    base = motion.base(np.array([0.0, 0.1]))
    np.testing.assert_allclose(base.rotation[0] @ [0, 0, 1], [0, 0, -1], atol=1e-15)
    np.testing.assert_allclose(base.position[1], [0.12, 0.0, 0.9 + 0.02 * np.cos(
        2 * 2 * np.pi / 0.72 * 0.1)], atol=1e-15)


@pytest.mark.parametrize(("base", "words"), [
    ({"base_x_m": "t"}, ["base_y_m, base_z_m missing"]),
    ({"base_roll_rad": "t", "base_pitch_rad": "0", "base_yaw_rad": "0",
      "base_rx_rad": "0", "base_ry_rad": "0", "base_rz_rad": "0"}, ["both"]),
    ({"base_spin_rad": "t"}, ["base.spin_rad", "not a base channel"]),
    ({"base_x_m": "t +", "base_y_m": "0", "base_z_m": "0"}, ["base.x_m = 't +'"]),
])
def test_bad_analytic_base(base, words):
    with pytest.raises(MotionError) as info:
        AnalyticMotion({"beta_1": "t"}, base=base, t_start=0, t_end=1)
    for word in words:
        assert word in str(info.value)


def test_bad_analytic_base_in_a_file_names_the_file(tmp_path):
    path = tmp_path / "m.toml"
    path.write_text('kind = "analytic"\nt_start_s = 0\nt_end_s = 1\n[coordinates]\n'
                    'beta_1 = "t"\n[base]\nx_m = "t"\nz_m = 3\n')
    with pytest.raises(MotionError) as info:
        load_motion(path)
    assert str(path) in str(info.value) and "base.z_m = 3" in str(info.value)


@pytest.mark.parametrize(("header", "units", "error", "words"), [
    ("t,beta_1,base_x_m", None, MotionError, ["base_y_m, base_z_m missing"]),
    ("t,beta_1,base_q_m", None, TableError, ["'base_q_m'", "not a base channel"]),
    ("t,beta_1,base_x_mm,base_y_m,base_z_m", None, TableError, ["'base_x_mm'"]),
    ("t,beta_1,base_roll_deg,base_roll_rad", None, TableError, ["twice"]),
    ("t,beta_1,base_x_m,base_y_m,base_z_m", "s,rad,mm,m,m", TableError,
     ["'base_x_m'", "unit 'mm'"]),
])
def test_bad_sampled_base(tmp_path, header, units, error, words):
    width = header.count(",") + 1
    rows = [",".join([str(0.1 * k)] + ["0.5"] * (width - 1)) for k in range(8)]
    path = tmp_path / "m.csv"
    path.write_text("\n".join([header] + ([units] if units else []) + rows) + "\n")
    with pytest.raises(error) as info:
        load_motion(path)
    assert str(path) in str(info.value)
    for word in words:
        assert word in str(info.value), str(info.value)


def test_a_unit_row_may_name_the_base_units(tmp_path):
    rows = [f"{0.1 * k},0.5,{0.01 * k},0,0,{2.0 * k},0,0" for k in range(8)]
    path = tmp_path / "m.csv"
    path.write_text("t,beta_1,base_x_m,base_y_m,base_z_m,base_roll_deg,base_pitch_deg,"
                    "base_yaw_deg\ns,rad,m,m,m,deg,deg,deg\n" + "\n".join(rows) + "\n")
    motion = load_motion(path)
    x, _, _ = motion.base_values(0.3)
    np.testing.assert_allclose(x[3], np.radians(6.0), rtol=1e-12)
