"""The loads table (``exolink.loads_table``): columns, linear interpolation, bad input."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

import exolink as ex
from exolink import examples
from exolink.article import walking_law
from exolink.errors import LoadError, TableError
from exolink.loads_table import LoadsTable, read_loads

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "article_loads.csv"


def raw_rows(path: Path) -> tuple[list[str], np.ndarray]:
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    return rows[0], np.array([[float(c) for c in r] for r in rows[1:]])


def test_the_example_reads_back_its_own_rows():
    table = read_loads(EXAMPLE)
    header, rows = raw_rows(EXAMPLE)
    col = {name: rows[:, k] for k, name in enumerate(header)}
    assert table.names == ("strap", "push")
    assert table.t_range == (0.0, 0.36)
    strap, push = table(col["t"])
    assert (strap.link, strap.section, strap.world_point) == (2, 2, None)
    assert (push.link, push.section, push.point) == (1, 1, None)
    assert strap.force.shape == (len(rows), 3)
    np.testing.assert_array_equal(strap.point, np.column_stack(
        [col["strap.px_m"], col["strap.py_m"], col["strap.pz_m"]]))
    np.testing.assert_array_equal(strap.force[:, 0], col["strap.Fx_N"])
    np.testing.assert_array_equal(strap.moment, 0.0)  # no moment columns: zero
    np.testing.assert_array_equal(push.world_point[:, 0], col["push.wx_m"])
    np.testing.assert_array_equal(push.force[:, 2], col["push.Fz_N"])
    np.testing.assert_array_equal(push.moment[:, 1], col["push.My_Nm"])


def test_between_rows_the_interpolation_is_linear(tmp_path):
    path = tmp_path / "l.csv"
    path.write_text("t,a.link,a.section,a.wx_m,a.wy_m,a.wz_m,a.Fx_N,a.Fy_N,a.Fz_N\n"
                    "0,1,2,0,0,0,0,0,0\n"
                    "1,1,2,1,2,3,10,0,-4\n"
                    "3,1,2,1,2,3,30,0,0\n")
    table = read_loads(path)
    t = np.array([[0.25, 0.5], [2.0, 3.0]])
    (a,) = table(t)
    assert a.force.shape == a.world_point.shape == a.moment.shape == (2, 2, 3)
    # by hand: a quarter and a half of the first step, half of the second, the end
    np.testing.assert_allclose(a.force[..., 0], [[2.5, 5.0], [20.0, 30.0]], rtol=0, atol=1e-15)
    np.testing.assert_allclose(a.force[..., 2], [[-1.0, -2.0], [-2.0, 0.0]], rtol=0, atol=1e-15)
    np.testing.assert_allclose(a.world_point[0, 1], [0.5, 1.0, 1.5], rtol=0, atol=1e-15)
    # a scalar time gives (3,) arrays: what a simulation asks for at each step
    (b,) = table(0.5)
    assert b.force.shape == (3,)
    np.testing.assert_allclose(b.force, [5.0, 0.0, -2.0], rtol=0, atol=1e-15)


def test_table_loads_in_the_dynamics_equal_loads_made_by_hand():
    chain = examples.article(axial_inertia=1e-3)
    table = read_loads(EXAMPLE)
    table.check_chain(chain)
    header, rows = raw_rows(EXAMPLE)
    col = {name: rows[:, k] for k, name in enumerate(header)}
    t = col["t"]
    q, qd, qdd = walking_law().evaluate(t)
    hand = [ex.Load(2, 2, point=(0.0, 0.0, 0.1), force=np.column_stack(
                [col["strap.Fx_N"], 0 * t, 0 * t])),
            ex.Load(1, 1, world_point=np.column_stack([col["push.wx_m"], 0 * t, 0 * t]),
                    force=np.column_stack([0 * t, 0 * t, col["push.Fz_N"]]),
                    moment=(0.0, 1.5, 0.0))]
    Q_table = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, loads=table(t))
    Q_hand = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, loads=hand)
    np.testing.assert_array_equal(Q_table, Q_hand)
    assert np.abs(Q_table - ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd)).max() > 1.0


GOOD = ("t,g.link,g.section,g.wx_m,g.wy_m,g.wz_m,g.Fx_N,g.Fy_N,g.Fz_N\n"
        "0,1,1,0.1,0,0,0,0,300\n"
        "0.5,1,1,0.2,0,0,0,0,310\n")


@pytest.mark.parametrize(("text", "error", "words"), [
    (GOOD.replace("g.Fz_N", "g.Fz_kN"), LoadError, ["'g.Fz_kN'", "unknown"]),
    (GOOD.replace("g.Fz_N", "spare"), LoadError, ["'spare'", "unknown"]),
    (GOOD.replace("g.wx_m,g.wy_m,g.wz_m", "g.px_m,g.py_m,g.pz_m"), None, []),
    (GOOD.replace("g.Fz_N\n", "g.Fz_N,g.px_m,g.py_m,g.pz_m\n").replace("300\n", "300,0,0,0\n")
     .replace("310\n", "310,0,0,0\n"), LoadError, ["load 'g'", "both", "g.px_m", "g.wx_m"]),
    (GOOD.replace(",g.wx_m,g.wy_m,g.wz_m", "").replace("1,1,0.1,0,0,", "1,1,")
     .replace("1,1,0.2,0,0,", "1,1,"), LoadError, ["load 'g'", "neither"]),
    (GOOD.replace(",g.Fz_N", "").replace(",300", "").replace(",310", ""), LoadError,
     ["load 'g'", "g.Fz_N", "missing"]),
    (GOOD.replace("0.5,1,1", "0.5,2,1"), LoadError, ["load 'g'", "g.link = 2.0", "line 3"]),
    (GOOD.replace("0,1,1,", "0,1,3,").replace("0.5,1,1", "0.5,1,3"), LoadError,
     ["load 'g'", "g.section = 3.0", "1, proximal, or 2, distal"]),
    (GOOD.replace("0,1,1,", "0,1.5,1,").replace("0.5,1,1", "0.5,1.5,1"), LoadError,
     ["g.link = 1.5"]),
    (GOOD.replace("310", "nan"), TableError, ["line 3", "'g.Fz_N'", "'nan'", "not finite"]),
    (GOOD.replace("310", "inf"), TableError, ["'g.Fz_N'", "'inf'"]),
    (GOOD.replace("0.5,", "0,"), TableError, ["increase strictly", "t = 0.0"]),
    (GOOD.split("0.5,")[0], TableError, ["at least 2"]),
    ("t\n0\n1\n", LoadError, ["no load columns"]),
])
def test_bad_tables_are_one_message_naming_the_file_load_column_and_value(
        tmp_path, text, error, words):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    if error is None:
        read_loads(path)
        return
    with pytest.raises(error) as info:
        read_loads(path)
    message = str(info.value)
    assert "\n" not in message and str(path) in message
    for word in words:
        assert word in message, (word, message)


def test_a_load_on_a_link_the_chain_lacks_is_named(tmp_path):
    path = tmp_path / "l.csv"
    path.write_text(GOOD.replace("0,1,1,", "0,3,1,").replace("0.5,1,1", "0.5,3,1"))
    table = read_loads(path)
    with pytest.raises(LoadError) as info:
        table.check_chain(examples.article())
    assert str(path) in str(info.value) and "load 'g'" in str(info.value)
    assert "g.link = 3" in str(info.value) and "2 links" in str(info.value)
    # and the dynamics refuse its loads too, by name
    q = np.full(7, 1.5)
    with pytest.raises(LoadError, match="'?g'?.*link = 3"):
        ex.inverse_dynamics(examples.article(), q=q, qd=q, qdd=q, loads=table(0.1))


def test_a_time_span_that_does_not_cover_is_refused(tmp_path):
    path = tmp_path / "l.csv"
    path.write_text(GOOD)
    table = read_loads(path)
    table.check_span(0.0, 0.5)
    table.check_span(0.1, 0.2)
    for lo, hi in ((0.0, 0.6), (-0.1, 0.3)):
        with pytest.raises(LoadError, match=r"spans \[0.0, 0.5\] s.*does not cover"):
            table.check_span(lo, hi)
    with pytest.raises(LoadError, match="does not cover"):
        table(np.array([0.1, 0.7]))
    with pytest.raises(LoadError, match="not finite"):
        table(np.array([0.1, np.nan]))


def test_the_constructor_checks_shapes():
    with pytest.raises(TableError):
        LoadsTable([0.0, 0.0], [])


ON_ATTACHMENT = ("t,p.link,p.attachment,p.px_m,p.py_m,p.pz_m,p.Fx_N,p.Fy_N,p.Fz_N,"
                 "p.Mx_Nm,p.My_Nm,p.Mz_Nm\n"
                 "0,1,1,0.01,0,-0.02,5,0,-20,0,0.5,0\n"
                 "1,1,1,0.03,0,0.02,15,0,-40,0,1.5,0\n")


def test_a_load_on_an_attachment_is_that_of_load_at_attachment(tmp_path):
    """``<name>.attachment``: the section is the attachment's, the point its centre of
    mass plus the file's offset; the same numbers as `Load.at_attachment`."""
    chain = examples.attachments()
    path = tmp_path / "l.csv"
    path.write_text(ON_ATTACHMENT + "2,1,1,0.03,0,0.02,15,0,-40,0,1.5,0\n")
    t = np.array([0.0, 0.25, 1.0, 1.5])
    (got,) = read_loads(path).for_chain(chain)(t)
    offset = np.column_stack([0.01 + 0.02 * np.minimum(t, 1), 0 * t,
                              -0.02 + 0.04 * np.minimum(t, 1)])
    force = np.column_stack([5 + 10 * np.minimum(t, 1), 0 * t, -20 - 20 * np.minimum(t, 1)])
    moment = np.column_stack([0 * t, 0.5 + np.minimum(t, 1), 0 * t])
    want = ex.Load.at_attachment(chain, 1, 1, force=force, moment=moment, offset=(0, 0, 0))
    assert (got.link, got.section, got.world_point) == (1, want.section, None) == (1, 2, None)
    np.testing.assert_allclose(got.point, want.point + offset, rtol=0, atol=1e-15)
    q = np.tile(np.linspace(1.2, 0.05, chain.dof), (4, 1))
    qd = np.full_like(q, 0.3)
    hand = ex.Load(1, 2, point=want.point + offset, force=force, moment=moment)
    np.testing.assert_array_equal(ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qd, loads=[got]),
                                  ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qd, loads=[hand]))
    # no point columns: at the centre of mass; a section column that agrees is accepted
    path.write_text("t,p.link,p.section,p.attachment,p.Fx_N,p.Fy_N,p.Fz_N\n"
                    "0,2,1,1,0,0,-10\n1,2,1,1,0,0,-10\n")
    (got,) = read_loads(path).for_chain(chain)(0.5)
    np.testing.assert_array_equal(got.point, chain.links[1].attachments[0].position)
    assert got.section == 1
    # the table as read needs its chain before it gives loads
    with pytest.raises(LoadError, match="for_chain"):
        read_loads(path)(0.5)


@pytest.mark.parametrize(("text", "at_read", "words"), [
    (ON_ATTACHMENT.replace(",1,1,0.0", ",1,2,0.0"), False,
     ["p.attachment = 2", "link 1 has 1 attachment"]),
    (ON_ATTACHMENT.replace(",1,1,0.0", ",2,3,0.0"), False,
     ["p.attachment = 3", "link 2 has 1 attachment"]),
    (ON_ATTACHMENT.replace("p.link,", "p.link,p.section,").replace(",1,1,0.0", ",1,1,1,0.0"),
     False, ["p.section = 1", "attachment 1 of link 1 is on section 2"]),
    (ON_ATTACHMENT.replace(",1,1,0.0", ",1,0,0.0"), True,
     ["p.attachment = 0.0", "an integer >= 1"]),
    (ON_ATTACHMENT.replace("p.px_m,p.py_m,p.pz_m", "p.wx_m,p.wy_m,p.wz_m"), True,
     ["p.wx_m", "with p.attachment"]),
])
def test_a_bad_attachment_is_one_line_naming_file_load_column_and_value(tmp_path, text,
                                                                        at_read, words):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(LoadError) as info:
        read_loads(path).for_chain(examples.attachments())
    message = str(info.value)
    assert "\n" not in message and str(path) in message and "load 'p'" in message
    for word in words:
        assert word in message, (word, message)
    if not at_read:
        with pytest.raises(LoadError):
            read_loads(path).check_chain(examples.attachments())
