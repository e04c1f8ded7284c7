"""Motion files and sampled motions: the article's law as a file, splines, CSV units, cycles."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from exolink.article import article_chain, walking_law
from exolink.motion import AnalyticMotion, SampledMotion, gait_cycle, load_motion, read_samples
from exolink.synthesis import synthesize

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def test_article_motion_file_equals_the_built_in_law():
    motion = load_motion(EXAMPLES / "article_motion.toml")
    law = walking_law()
    assert isinstance(motion, AnalyticMotion)
    assert motion.coordinates == law.coordinates
    assert (motion.t_start, motion.t_end) == (law.t_start, law.t_end)
    t = law.times(361)
    for mine, theirs in zip(motion.evaluate(t), law.evaluate(t), strict=True):
        np.testing.assert_allclose(mine, theirs, rtol=0, atol=1e-12)
    chain = article_chain()
    a, b = synthesize(chain, motion, t), synthesize(chain, law, t)
    assert np.abs(a.Q - b.Q).max() <= 1e-12
    for J in (0.0, 0.003):  # also with axial inertia (the mass matrix then regular)
        a = synthesize(article_chain(J), motion, t)
        b = synthesize(article_chain(J), law, t)
        assert np.abs(a.Q - b.Q).max() <= 1e-12


# --- splines against an analytic signal ----------------------------------------------

W = 2 * math.pi  # one period per second


def signal(t):
    """f = 0.3 sin(w t) + 0.1 cos(2 w t) and its first two derivatives."""
    return (0.3 * np.sin(W * t) + 0.1 * np.cos(2 * W * t),
            0.3 * W * np.cos(W * t) - 0.2 * W * np.sin(2 * W * t),
            -0.3 * W**2 * np.sin(W * t) - 0.4 * W**2 * np.cos(2 * W * t))


F6 = (0.3 + 0.1 * 2**6) * W**6  # max |f^(6)|

# Stated bound for the quintic fit of N uniform samples (h = 1/(N-1)) of a smooth f:
#   max |s^(r) - f^(r)| <= K_r h^(6-r) max|f^(6)|,  r = 0, 1, 2,
# with K (periodic) = (2e-4, 1e-3, 5e-3); K (not periodic: end effects) = (0.05, 0.3, 1.0).
K = {True: (2e-4, 1e-3, 5e-3), False: (0.05, 0.3, 1.0)}


@pytest.mark.parametrize("periodic", [True, False])
def test_spline_derivatives_against_an_analytic_signal(periodic):
    errors = []
    for n in (51, 101, 201):
        t = np.linspace(0.0, 1.0, n)
        motion = SampledMotion(t, signal(t)[0][:, None], ["beta_1"], periodic=periodic)
        tt = np.linspace(0.0, 1.0, 2001)
        got = motion.evaluate(tt)
        err = [np.abs(g[:, 0] - e).max() for g, e in zip(got, signal(tt), strict=True)]
        h = 1.0 / (n - 1)
        for r in range(3):
            assert err[r] <= K[periodic][r] * h ** (6 - r) * F6, (n, r, err[r])
        errors.append(err)
    # and the order of convergence: halving h divides the error by at least 2^(6 - r - 1)
    for coarse, fine in zip(errors, errors[1:], strict=False):
        for r in range(3):
            assert coarse[r] / fine[r] >= 2 ** (5 - r), (r, coarse[r] / fine[r])


def test_periodic_fit_extends_periodically():
    t = np.linspace(0.0, 1.0, 101)
    motion = SampledMotion(t, signal(t)[0][:, None], ["beta_1"], periodic=True)
    a, b = motion.evaluate(np.array([0.3])), motion.evaluate(np.array([2.3]))
    for x, y in zip(a, b, strict=True):
        np.testing.assert_allclose(x, y, rtol=1e-10, atol=1e-12)


def test_cubic_degree_is_accepted_and_less_accurate():
    t = np.linspace(0.0, 1.0, 101)
    q = signal(t)[0][:, None]
    tt = np.linspace(0, 1, 501)
    e3 = np.abs(SampledMotion(t, q, ["beta_1"], periodic=True, degree=3).evaluate(tt)[2][:, 0]
                - signal(tt)[2]).max()
    e5 = np.abs(SampledMotion(t, q, ["beta_1"], periodic=True).evaluate(tt)[2][:, 0]
                - signal(tt)[2]).max()
    assert e5 < e3 / 10


def test_smoothing_filters_noise():
    rng = np.random.default_rng(8)
    t = np.linspace(0.0, 1.0, 401)
    sigma = 0.01
    noisy = signal(t)[0] + rng.normal(0, sigma, t.size)
    noisy[-1] = noisy[0]
    raw = SampledMotion(t, noisy[:, None], ["beta_1"], periodic=True)
    smooth = SampledMotion(t, noisy[:, None], ["beta_1"], periodic=True, smoothing=[sigma])
    q = smooth.evaluate(t)[0][:, 0]
    used = slice(0, -1)  # the repeated last row of a period is not a sample of its own
    assert np.sqrt(np.mean((q - noisy)[used] ** 2)) <= sigma * 1.001  # the declared residual
    assert np.sqrt(np.mean((q - signal(t)[0]) ** 2)) < sigma / 2  # closer to the truth
    err_raw = np.abs(raw.evaluate(t)[2][:, 0] - signal(t)[2]).max()
    err_smooth = np.abs(smooth.evaluate(t)[2][:, 0] - signal(t)[2]).max()
    assert err_smooth < err_raw / 100


# --- CSV files --------------------------------------------------------------------------


def write_csv(path, header, rows, units=None):
    lines = [",".join(header)]
    if units:
        lines.append(",".join(units))
    lines += [",".join(repr(float(x)) for x in row) for row in rows]
    path.write_text("\n".join(lines) + "\n")


def test_degrees_by_suffix_and_by_unit_row(tmp_path):
    t = np.linspace(0, 1, 21)
    beta = 90 + 10 * np.sin(W * t)
    xi = 0.05 + 0.01 * t
    write_csv(tmp_path / "a.csv", ["t", "beta_1_deg", "xi_1"], np.column_stack([t, beta, xi]))
    write_csv(tmp_path / "b.csv", ["t", "beta_1", "xi_1"], np.column_stack([t, beta, xi * 1000]),
              units=["s", "deg", "mm"])
    write_csv(tmp_path / "c.csv", ["t", "beta_1", "xi_1"],
              np.column_stack([t, np.radians(beta), xi]))
    ta, qa, na = read_samples(tmp_path / "a.csv")
    tb, qb, nb = read_samples(tmp_path / "b.csv")
    tc, qc, nc = read_samples(tmp_path / "c.csv")
    assert na == nb == nc == ("beta_1", "xi_1")
    np.testing.assert_allclose(qa, qc, rtol=1e-15)
    np.testing.assert_allclose(qb, qc, rtol=1e-15)
    np.testing.assert_allclose(qa[:, 0], beta * math.pi / 180, rtol=1e-15)


def test_csv_with_byte_order_mark(tmp_path):
    path = tmp_path / "excel.csv"
    path.write_bytes("\ufefft,beta_1\n0,1\n1,2\n".encode())
    t, q, names = read_samples(path)
    assert names == ("beta_1",) and t.tolist() == [0.0, 1.0] and q[:, 0].tolist() == [1.0, 2.0]


@pytest.mark.parametrize("text, message", [
    ("x,beta_1\n0,1\n", "the first column must be 't'"),
    ("t,knee\n0,1\n", "column 'knee' is not a coordinate name"),
    ("t,xi_1_deg\n0,1\n", "only angles can be in degrees"),
    ("t,beta_1,beta_1_deg\n0,1,2\n", "appears twice"),
    ("t,beta_1\ns,m\n0,1\n", "line 2, column 'beta_1': unit 'm'"),
    ("t,beta_1_deg\ns,rad\n0,1\n", "contradicts the _deg suffix"),
    ("t,beta_1\n0,1\n\n0.1,abc\n", "line 4, column 'beta_1': 'abc' is not a number"),
    ("t,beta_1\n0,1\n0.1,nan\n", "line 3, column 'beta_1': 'nan' is not finite"),
    ("t,beta_1\n0,1\n0.1\n", "line 3 has 1 fields"),
    ("", "empty file"),
])
def test_csv_errors_name_file_line_column_value(tmp_path, text, message):
    path = tmp_path / "m.csv"
    path.write_text(text)
    with pytest.raises(ValueError) as err:
        read_samples(path)
    assert str(err.value).startswith(f"{path}: ")
    assert message in str(err.value)


def test_sampled_motion_errors():
    t = np.linspace(0, 1, 11)
    with pytest.raises(ValueError, match="declared periodic but its last value"):
        SampledMotion(t, t[:, None], ["beta_1"], periodic=True)
    with pytest.raises(ValueError, match=r"t = 0.1 s follows t = 0.1 s \(sample 3\)"):
        SampledMotion(np.array([0, 0.1, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6]), np.zeros((8, 1)),
                      ["beta_1"])
    with pytest.raises(ValueError, match="at least 7"):
        SampledMotion(t[:5], np.zeros((5, 1)), ["beta_1"])
    motion = SampledMotion(t, t[:, None], ["beta_1"])
    with pytest.raises(ValueError, match="outside the samples"):
        motion.evaluate(np.array([0.5, 1.2]))


def test_sampled_motion_file(tmp_path):
    t = np.linspace(0.0, 1.0, 101)
    f = signal(t)
    write_csv(tmp_path / "walk.csv", ["t", "beta_1_deg", "xi_1"],
              np.column_stack([t, np.degrees(f[0]), 0.1 + 0.1 * f[0]]))
    (tmp_path / "walk.toml").write_text(
        'schema = "exolink.motion/1"\nkind = "sampled"\ncsv = "walk.csv"\nperiodic = true\n')
    motion = load_motion(tmp_path / "walk.toml")
    assert motion.coordinates == ("beta_1", "xi_1") and motion.periodic
    q, qd, qdd = motion.evaluate(np.array([0.37]))
    e = signal(np.array([0.37]))
    np.testing.assert_allclose(qdd[0], [e[2][0], 0.1 * e[2][0]], rtol=1e-4)
    # a CSV on its own is a non-periodic sampled motion
    direct = load_motion(tmp_path / "walk.csv")
    assert isinstance(direct, SampledMotion) and not direct.periodic


@pytest.mark.parametrize("content, message", [
    ('kind = "sampled"\ncsv = "nowhere.csv"\n', "nowhere.csv: cannot read"),
    ('kind = "sampled"\ncsv = 3\n', "csv = 3"),
    ('kind = "sampled"\ncsv = "w.csv"\nperiodic = "yes"\n', "periodic = 'yes'"),
    ('kind = "sampled"\ncsv = "w.csv"\ndegree = 4\n', "degree = 4"),
    ('kind = "sampled"\ncsv = "w.csv"\nsmoothing_rms_rad = -1\n', "smoothing_rms_rad = -1"),
    ('kind = "analytic"\nt_start_s = 0\n[coordinates]\nbeta_1 = "t"\n', "t_end_s is missing"),
    ('kind = "analytic"\nt_start_s = 0\nt_end_s = 1\n[coordinates]\nbeta_1 = 2\n',
     "coordinates.beta_1 = 2 (must be a string"),
    ('kind = "analytic"\nt_start_s = 0\nt_end_s = 1\ncolour = 1\n[coordinates]\nbeta_1 = "t"\n',
     "colour = 1 (unknown key"),
    ('kind = "analytic"\nt_start_s = 0\nt_end_s = 1\n[coordinates]\nbeta_1 = "__import__"\n',
     "coordinates.beta_1 = '__import__': unknown name '__import__'"),
    ('kind = "spline"\n', "kind = 'spline'"),
    ('t_end_s = 1\n', "kind is missing"),
    ('kind = [\n', "not valid TOML"),
])
def test_motion_file_errors_name_the_file_and_key(tmp_path, content, message):
    path = tmp_path / "m.toml"
    path.write_text(content)
    with pytest.raises(ValueError) as err:
        load_motion(path)
    assert str(err.value).startswith(str(tmp_path))
    assert message in str(err.value)


def test_gait_cycle_percentages():
    law = walking_law()
    cycle = gait_cycle(law, 5)
    np.testing.assert_array_equal(cycle.percent, [0, 25, 50, 75, 100])
    np.testing.assert_allclose(cycle.t, [0, 0.09, 0.18, 0.27, 0.36], rtol=1e-15)
    for got, ref in zip((cycle.q, cycle.qd, cycle.qdd), law.evaluate(cycle.t), strict=True):
        np.testing.assert_array_equal(got, ref)
    # a sampled motion resampled to the cycle follows the underlying signal
    t = np.linspace(2.0, 3.0, 101)  # one period, starting at 2 s
    motion = SampledMotion(t, signal(t)[0][:, None], ["beta_1"], periodic=True)
    cycle = gait_cycle(motion, [0.0, 12.5, 50.0, 100.0])
    np.testing.assert_allclose(cycle.t, [2.0, 2.125, 2.5, 3.0])
    np.testing.assert_allclose(cycle.q[:, 0], signal(cycle.t)[0], atol=1e-9)
    with pytest.raises(ValueError, match="percentages in"):
        gait_cycle(motion, [-1.0, 50.0])
    with pytest.raises(ValueError, match="count must be"):
        gait_cycle(motion, 1)


def test_samples_in_percent_of_a_gait_cycle(tmp_path):
    t = np.linspace(0.0, 1.1, 56)
    f = signal(t / 1.1)[0]
    (tmp_path / "pct.csv").write_text(
        "percent,beta_1\n%,rad\n"
        + "\n".join(f"{float(100 * x / 1.1)!r},{float(y)!r}" for x, y in zip(t, f, strict=True))
        + "\n")
    (tmp_path / "pct.toml").write_text(
        'kind = "sampled"\ncsv = "pct.csv"\ncycle_s = 1.1\nperiodic = true\n')
    motion = load_motion(tmp_path / "pct.toml")
    assert (motion.t_start, motion.t_end) == (0.0, pytest.approx(1.1, rel=1e-15))
    cycle = gait_cycle(motion, 11)
    np.testing.assert_allclose(cycle.t, np.linspace(0, 1.1, 11), rtol=1e-14)
    np.testing.assert_allclose(cycle.q[:, 0], signal(cycle.t / 1.1)[0], atol=1e-7)
    # the time derivative of f(t / 1.1) is f'(t / 1.1) / 1.1
    np.testing.assert_allclose(cycle.qd[:, 0], signal(cycle.t / 1.1)[1] / 1.1, atol=1e-5)
    with pytest.raises(ValueError, match="the cycle duration is needed"):
        read_samples(tmp_path / "pct.csv")
    with pytest.raises(ValueError, match="cycle_s = 2.0 is given but the first column is 't'"):
        (tmp_path / "t.csv").write_text("t,beta_1\n0,1\n1,2\n")
        read_samples(tmp_path / "t.csv", 2.0)
