"""The article's case: its walking law, the synthesized controls and their table."""

import dataclasses
import math

import numpy as np
import pytest

from exolink.article import T_K, article_chain, walking_law
from exolink.synthesis import Controls, synthesize


def test_walking_law_values_match_model_md():
    """Law (9) written out independently at a few times."""
    t = np.array([0.0, 0.1, 0.2734, T_K])
    T = 2 * T_K
    s = (1 - np.cos(2 * math.pi * t / T)) * math.pi / 2
    expected = np.stack(
        [
            math.pi / 2 + 0.25 * 0.1 * np.sin(math.pi / 2 - s),
            math.pi / 2 + 0.25 * np.sin(math.pi / 2 - s),
            0.085 * (1 + 0.25 * np.sin(2 * math.pi * t / T)),
            0.279 * np.cos(2 * math.pi * t / T),
            math.pi / 2 + 0.25 * 0.1 * np.cos(0.687 - s),
            math.pi / 2 + 0.25 * np.cos(0.687 - s),
            0.077 * (1 + 0.25 * np.sin(2 * math.pi * t / T)),
        ],
        -1,
    )
    q, _, _ = walking_law().evaluate(t)
    np.testing.assert_allclose(q, expected, rtol=0, atol=1e-15)


def test_walking_law_derivatives_by_finite_differences():
    law = walking_law()
    t = np.linspace(0.0, T_K, 13)
    h = 1e-5
    q_p, qd_p, _ = law.evaluate(t + h)
    q_m, qd_m, _ = law.evaluate(t - h)
    _, qd, qdd = law.evaluate(t)
    np.testing.assert_allclose(qd, (q_p - q_m) / (2 * h), atol=1e-7)
    np.testing.assert_allclose(qdd, (qd_p - qd_m) / (2 * h), atol=1e-6)


def test_walking_law_scalar_time_and_times():
    law = walking_law()
    q, qd, qdd = law.evaluate(0.1)
    assert q.shape == qd.shape == qdd.shape == (7,)
    t = law.times(361)
    assert t[0] == 0.0 and t[-1] == T_K and len(t) == 361
    with pytest.raises(ValueError, match="samples = 1"):
        law.times(1)


def test_synthesis_and_table_round_trip(tmp_path):
    chain = article_chain()
    law = walking_law()
    controls = synthesize(chain, law, law.times(37))
    assert controls.Q.shape == (37, 7) and controls.t.shape == (37,)
    path = tmp_path / "controls.csv"
    controls.to_csv(path)
    header = path.read_text().splitlines()[0]
    assert header == (
        "t,alpha_1,beta_1,xi_1,gamma_1,alpha_2,beta_2,xi_2,"
        "M_alpha_1,M_beta_1,F_1,M_gamma_1,M_alpha_2,M_beta_2,F_2"
    )
    back = Controls.read_csv(path)
    assert isinstance(back, Controls)
    assert back.coordinates == controls.coordinates and back.forces == controls.forces
    np.testing.assert_array_equal(back.t, controls.t)  # repr-exact: bit-for-bit
    np.testing.assert_array_equal(back.Q, controls.Q)
    np.testing.assert_array_equal(back.q, controls.q)
    assert np.isnan(back.qd).all() and np.isnan(back.qdd).all()  # not in the table
    np.testing.assert_array_equal(back.table(), controls.table())
    frame = controls.to_pandas()
    assert list(frame.columns) == header.split(",")
    np.testing.assert_array_equal(frame["M_beta_1"].to_numpy(), controls.Q[:, 1])


def test_summary_against_the_table():
    chain = article_chain()
    law = walking_law()
    controls = synthesize(chain, law, law.times(361))
    summary = controls.summary()
    for k, name in enumerate(controls.forces):
        col = controls.Q[:, k]
        assert summary[name].peak == np.abs(col).max()
        assert col[controls.t == summary[name].t_peak][0] in (col.max(), col.min())
        # Trapezoidal time average on a uniform grid, written out.
        w = np.full(len(col), 1.0)
        w[[0, -1]] = 0.5
        rms = math.sqrt(np.sum(w * col * col) / (len(col) - 1))
        assert summary[name].rms == pytest.approx(rms, rel=1e-12)


def test_trajectory_must_match_chain():
    from exolink import Chain, Link, Section

    s = Section(0.1, 1.0, 0.01)
    with pytest.raises(ValueError, match="missing gamma_2, alpha_3, beta_3, xi_3"):
        synthesize(Chain([Link(s, s)] * 3), walking_law(), [0.0])


def test_table_reader_rejects_repeated_columns_and_non_utf8(tmp_path):
    repeated = tmp_path / "dup.csv"
    repeated.write_text("t,M_beta_1,M_beta_1\n0.0,1.0,900.0\n")
    with pytest.raises(ValueError, match="repeated column name.*M_beta_1"):
        Controls.read_csv(repeated)
    binary = tmp_path / "bin.csv"
    binary.write_bytes(b"t,F_1\n0.0,\xff\n")
    with pytest.raises(ValueError, match=r"bin\.csv: not UTF-8 text"):
        Controls.read_csv(binary)


def test_synthesis_refuses_a_negative_drive_length():
    law = walking_law()
    shortened = dataclasses.replace(law, xi_star=(0.085, -0.01))
    with pytest.raises(ValueError, match=r"xi_2 = -0\.01 m at t = 0\.0 s"):
        synthesize(article_chain(), shortened, law.times(5))


def test_single_sample_summary_is_finite():
    law = walking_law()
    summary = synthesize(article_chain(), law, [0.1]).summary()
    assert all(math.isfinite(v) for s in summary.values() for v in s.as_dict().values())
    assert summary["F_1"].rms == summary["F_1"].peak
