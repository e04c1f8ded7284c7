"""Load-side requirements: hand-computed cases and the spline derivatives."""

import math

import numpy as np
import pytest

from exolink.actuators import duty_cycle, requirements, segment_from_table
from exolink.actuators.requirements import Segment
from exolink.article import walking_law
from exolink.io.tables import write_table
from exolink.names import force_name


def _segment(t, q, qd, qdd, Q, names=("beta_1",)):
    def col(x):
        return np.broadcast_to(np.asarray(x, float), t.shape)[:, None]
    return Segment(t=t, q=col(q), qd=col(qd), qdd=col(qdd), Q=col(Q),
                   coordinates=tuple(names), forces=tuple(map(force_name, names)),
                   derivatives="exact", source="test")


def test_constant_torque_from_a_table(tmp_path):
    """q = 0.2 + 1.5 t (a spline reproduces it exactly: qd = 1.5, qdd = 0), Q = 12 N*m.

    Over T = 2 s: peak = RMS = 12 N*m, peak speed 1.5 rad/s, power 18 W, positive work
    36 J, negative work 0. Repeated with a rest up to 8 s: RMS = 12 sqrt(2/8) = 6 N*m,
    mean power 36/8 = 4.5 W, work unchanged.
    """
    t = np.linspace(0, 2, 41)
    path = tmp_path / "c.csv"
    write_table(path, ["t", "beta_1", "M_beta_1"], np.column_stack([t, 0.2 + 1.5 * t, 12 + 0 * t]))
    seg = segment_from_table(path)
    assert np.allclose(seg.qd, 1.5, atol=1e-12) and np.allclose(seg.qdd, 0, atol=1e-9)
    r = requirements(duty_cycle([seg]))
    assert r.peak_force[0] == pytest.approx(12) and r.rms_force[0] == pytest.approx(12)
    assert r.peak_speed[0] == pytest.approx(1.5)
    assert r.peak_power[0] == pytest.approx(18) and r.mean_power[0] == pytest.approx(18)
    assert r.positive_work[0] == pytest.approx(36) and r.negative_work[0] == 0
    rest = requirements(duty_cycle([seg], period=8.0))
    assert rest.rms_force[0] == pytest.approx(6) and rest.mean_power[0] == pytest.approx(4.5)
    assert rest.positive_work[0] == pytest.approx(36) and rest.peak_force[0] == pytest.approx(12)


def test_sine_rms_and_work():
    """Q = A sin(w t), qd = V cos(w t) over one period T = 2 pi / w.

    RMS = A / sqrt(2); P = (A V / 2) sin(2 w t): mean 0, peak A V / 2, and
    positive work = integral of max(P, 0) = (A V / 2) * T / pi = A V T / (2 pi) = -negative.
    """
    A, V, T = 30.0, 2.0, 0.8
    w = 2 * math.pi / T
    t = np.linspace(0, T, 4001)
    seg = _segment(t, V / w * np.sin(w * t), V * np.cos(w * t), -V * w * np.sin(w * t),
                   A * np.sin(w * t))
    r = requirements(duty_cycle([seg]))
    assert r.rms_force[0] == pytest.approx(A / math.sqrt(2), rel=1e-12)
    assert r.peak_force[0] == pytest.approx(A, rel=1e-6)
    assert r.t_peak_force[0] == pytest.approx(T / 4, abs=T / 4000)
    assert r.peak_power[0] == pytest.approx(A * V / 2, rel=1e-6)
    assert r.mean_power[0] == pytest.approx(0, abs=1e-9)
    assert r.positive_work[0] == pytest.approx(A * V * T / (2 * math.pi), rel=1e-5)
    assert r.negative_work[0] == pytest.approx(-A * V * T / (2 * math.pi), rel=1e-5)


def test_two_segments_one_after_the_other():
    """A cycle of two segments: 1 s at Q = 3 (qd = 1), then 3 s at Q = -1 (qd = 1).

    RMS^2 = (9 * 1 + 1 * 3) / 4 = 3; work + = 3 J, work - = -3 J; peak |Q| = 3.
    """
    t1, t2 = np.linspace(0, 1, 11), np.linspace(5, 8, 31)
    cyc = duty_cycle([_segment(t1, t1, 1, 0, 3), _segment(t2, t2, 1, 0, -1)])
    assert cyc.period == pytest.approx(4) and cyc.t[-1] == pytest.approx(4)
    r = requirements(cyc)
    assert r.rms_force[0] == pytest.approx(math.sqrt(3))
    assert (r.positive_work[0], r.negative_work[0]) == pytest.approx((3, -3))
    with pytest.raises(ValueError, match="shorter than the loaded motion"):
        duty_cycle([_segment(t1, t1, 1, 0, 3)], period=0.5)


@pytest.mark.parametrize("samples", [181, 361])
def test_spline_derivatives_match_the_exact_law(tmp_path, samples):
    """The not-a-knot spline of the article's q (step h) against the exact derivatives.

    Relative errors are O((w h)^3) for qd and O((w h)^2) for qdd, w = 2 pi / 0.72 s the
    law's angular frequency; at h = 1 ms about 6e-7 and 2e-4 (largest at the ends).
    """
    law = walking_law()
    t = law.times(samples)
    q, qd, qdd = law.evaluate(t)
    names = list(law.coordinates)
    from exolink.names import force_name
    path = tmp_path / "c.csv"
    write_table(path, ["t", *names, *map(force_name, names)], np.column_stack([t, q, 0 * q]))
    seg = segment_from_table(path)
    wh = 2 * math.pi / law.period * (t[1] - t[0])
    err_qd = np.abs(seg.qd - qd).max() / np.abs(qd).max()
    err_qdd = np.abs(seg.qdd - qdd).max() / np.abs(qdd).max()
    assert err_qd < 3 * wh ** 3 and err_qdd < 3 * wh ** 2, (err_qd, err_qdd)


def test_spline_error_order():
    """Halving the step divides the qdd error by about 4 (O(h^2)) or more."""
    law = walking_law()
    errs = []
    for n in (46, 91, 181):
        t = law.times(n)
        q, _, qdd = law.evaluate(t)
        from scipy.interpolate import CubicSpline
        errs.append(np.abs(CubicSpline(t, q, axis=0)(t, 2) - qdd).max())
    assert errs[0] / errs[1] > 3.5 and errs[1] / errs[2] > 3.5, errs


def test_derivative_columns_win_over_the_spline(tmp_path):
    """Given qd_beta_1 = 2 and qdd_beta_1 = 7 (inconsistent with q on purpose), they are used."""
    t = np.linspace(0, 1, 11)
    path = tmp_path / "c.csv"
    write_table(path, ["t", "beta_1", "M_beta_1", "qd_beta_1", "qdd_beta_1"],
                np.column_stack([t, t * t, 1 + 0 * t, 2 + 0 * t, 7 + 0 * t]))
    seg = segment_from_table(path)
    assert np.all(seg.qd == 2) and np.all(seg.qdd == 7)
    assert "qd_beta_1" in seg.derivatives


@pytest.mark.parametrize("header, rows, message", [
    (["t", "beta_1"], [[0, 1]] * 5, "missing column.*M_beta_1"),
    (["time", "beta_1", "M_beta_1"], [[0, 1, 1]] * 5, "missing column.*'?t'?"),
    (["t", "M_beta_1"], [[0, 1]] * 5, "no coordinate column"),
    (["t", "beta_1", "M_beta_1"], [[0, 1, 1], [1, 1, 1], [1, 1, 1], [2, 1, 1]],
     "not strictly increasing"),
    (["t", "beta_1", "M_beta_1"], [[0, 1, 1], [1, 1, 1]], "at least 4"),
])
def test_bad_controls_tables(tmp_path, header, rows, message):
    path = tmp_path / "bad.csv"
    write_table(path, header, np.array(rows, float))
    with pytest.raises(ValueError, match=message) as exc:
        segment_from_table(path)
    assert "\n" not in str(exc.value)
