"""The whitelist expression parser: grammar, exact derivatives, hostile input."""

from __future__ import annotations

import builtins
import math

import numpy as np
import pytest
import sympy as sp

from exolink.motion import AnalyticMotion
from exolink.motion.expression import (
    MAX_DEPTH,
    MAX_LENGTH,
    ExpressionError,
    T,
    numeric,
    parse_expression,
)


def value(text, **names):
    expr = parse_expression(text, {k: sp.Float(v) for k, v in names.items()})
    return float(numeric(expr)(np.array(0.7)))


@pytest.mark.parametrize("text, expected", [
    ("-2^2", -4.0),
    ("2^3^2", 512.0),
    ("2**3**2", 512.0),
    ("2^-1", 0.5),
    ("2*-3", -6.0),
    ("1/2/4", 0.125),
    ("2-3-4", -5.0),
    ("-(1+2)*3", -9.0),
    ("+t", 0.7),
    ("e", math.e),
    ("pi/4", math.pi / 4),
    ("1.5e-3 * 2", 3e-3),
    (".5 + 5.", 5.5),
    ("sqrt(4)/2 + abs(-3)", 4.0),
    ("exp(log(3))", 3.0),
    ("sin(t)^2 + cos(t)^2", 1.0),
    ("asin(0.5) + acos(0.5) + atan(1)", math.pi / 2 + math.pi / 4),
    ("sinh(t) - cosh(t) + tanh(0) + tan(t)", math.sinh(0.7) - math.cosh(0.7) + math.tan(0.7)),
    ("a*t + b", 2.0 * 0.7 - 1.0),
])
def test_grammar_and_values(text, expected):
    assert value(text, a=2.0, b=-1.0) == pytest.approx(expected, rel=1e-15, abs=1e-15)


def test_derivatives_are_exact():
    """q = a sin(w t)^2 exp(-t) + log(1 + t^2) + abs(t - 1), derivatives by hand."""
    a, w = 0.3, 2.5
    m = AnalyticMotion({"beta_1": "a*sin(w*t)^2*exp(-t) + log(1 + t^2) + abs(t - 1)"},
                       parameters={"a": a, "w": w}, t_start=0.0, t_end=2.0)
    t = np.array([0.1, 0.6, 1.3, 1.9])
    s, c, ex = np.sin(w * t), np.cos(w * t), np.exp(-t)
    sg = np.sign(t - 1)
    q = a * s**2 * ex + np.log(1 + t**2) + np.abs(t - 1)
    qd = a * ex * (2 * w * s * c - s**2) + 2 * t / (1 + t**2) + sg
    # d/dt [2 w s c - s^2] = 2 w^2 (c^2 - s^2) - 2 w s c
    qdd = (a * ex * (2 * w**2 * (c**2 - s**2) - 2 * w * s * c - (2 * w * s * c - s**2))
           + (2 * (1 + t**2) - 4 * t**2) / (1 + t**2) ** 2)
    got = m.evaluate(t)
    for x, y in zip(got, (q, qd, qdd), strict=True):
        np.testing.assert_allclose(x[:, 0], y, rtol=1e-13, atol=1e-14)


def test_batched_shapes():
    m = AnalyticMotion({"alpha_1": "1 + 0*t", "xi_1": "t^2"}, t_start=0, t_end=1)
    q, qd, qdd = m.evaluate(np.zeros((4, 3)))
    assert q.shape == qd.shape == qdd.shape == (4, 3, 2)
    assert np.all(q[..., 0] == 1.0) and np.all(qdd[..., 1] == 2.0)


HOSTILE = [
    ("().__class__", "column"),
    ("().__class__.__bases__[0].__subclasses__()", "column"),
    ("t.__class__", "unexpected character '.'"),
    ("__import__('os').system('touch PWNED')", "unknown name '__import__'"),
    ("__builtins__", "unknown name '__builtins__'"),
    ("__class__", "unknown name"),
    ("lambda: 0", "unknown name 'lambda'"),
    ("lambda t: t", "unknown name 'lambda'"),
    ("eval('1')", "unknown name 'eval'"),
    ("exec('1')", "unknown name 'exec'"),
    ("open('/etc/passwd')", "unknown name 'open'"),
    ("getattr(t, 'x')", "unknown name 'getattr'"),
    ("Symbol('x')", "unknown name 'Symbol'"),
    ("t if t else 1", "expected an operator"),
    ("[t]", "unexpected character '['"),
    ("{}", "unexpected character '{'"),
    ("t; 1", "unexpected character ';'"),
    ("sin(t, t)", "unexpected character ','"),
    ("t % 2", "unexpected character '%'"),
    ("t // 2", "expected a number"),
    ("9**9**9", "too large"),
    ("9^9^9", "too large"),
    ("10^1000", "too large"),
    ("(10^100)^10", "overflows"),
    ("2^(10^5)", "too large"),
    ("1" * 400, "too large"),
    ("1e300*1e300", "overflows"),
    ("10^100*10^100*10^100*10^100", "overflows"),
    ("2^(10^100*10^100)", "too large"),
    ("(1e200)^2", "overflows"),
    ("1e999", "not finite"),
    ("1/0", "division by zero"),
    ("0^-1", "negative power"),
    ("sqrt(-1)", "finite real"),
    ("log(0)", "finite real"),
    ("(-8)^(1/3)", "finite real"),
    ("(" * 900 + "t" + ")" * 900, "nesting deeper"),
    ("(" * (MAX_DEPTH + 1) + "t" + ")" * (MAX_DEPTH + 1), "nesting deeper"),
    ("sin(" * 100 + "t" + ")" * 100, "nesting deeper"),
    ("-" * 1000 + "t", "nesting deeper"),
    ("2^" * 100 + "2", "nesting deeper"),
    ("t+" * 1500 + "t", "characters"),
    ("", "empty"),
    ("sin", "needs an argument"),
    ("x", "unknown name 'x'"),
    ("sin(t", "expected ')'"),
    ("t t", "expected an operator"),
    ("t\x00", "unexpected character"),
]


@pytest.mark.parametrize("text, message", HOSTILE, ids=[t[:24] for t, _ in HOSTILE])
def test_hostile_expressions_are_rejected_without_running_code(text, message, monkeypatch,
                                                               tmp_path):
    monkeypatch.chdir(tmp_path)

    def forbidden(*args, **kwargs):  # pragma: no cover - must not be reached
        raise AssertionError("code was executed")

    for name in ("eval", "exec"):
        monkeypatch.setattr(builtins, name, forbidden)
    monkeypatch.setattr(sp, "sympify", forbidden)
    monkeypatch.setattr(sp, "parse_expr", forbidden)
    try:
        with pytest.raises(ExpressionError) as err:
            parse_expression(text)
    finally:
        monkeypatch.undo()
    assert message in str(err.value)
    assert "\n" not in str(err.value)
    assert not (tmp_path / "PWNED").exists()


def test_limits_are_not_below_real_use():
    long_ok = "+".join(["sin(t)"] * ((MAX_LENGTH - 10) // 7))
    assert len(long_ok) <= MAX_LENGTH
    parse_expression(long_ok)
    parse_expression("(" * (MAX_DEPTH - 1) + "t" + ")" * (MAX_DEPTH - 1))
    parse_expression("t^100 + 2^-100")


def test_non_string_rejected():
    with pytest.raises(ExpressionError, match="not a string"):
        parse_expression(3)


@pytest.mark.parametrize("kwargs, message", [
    (dict(expressions={"beta_1": "x*t"}), "coordinates.beta_1 = 'x*t': unknown name 'x'"),
    (dict(expressions={"beta_1": "t"}, parameters={"t": 1.0}),
     "parameters.t: the name 't' is reserved"),
    (dict(expressions={"beta_1": "t"}, parameters={"sin": 1.0}), "reserved"),
    (dict(expressions={"beta_1": "t"}, parameters={"__x": 1.0}), "parameters.__x: invalid name"),
    (dict(expressions={"beta_1": "t"}, parameters={"a": "t"}), "must not depend on t"),
    (dict(expressions={"beta_1": "t"}, parameters={"a": True}), "parameters.a"),
    (dict(expressions={"beta_1": "t"}, definitions={"s": "s + 1"}), "unknown name 's'"),
    (dict(expressions={"knee": "t"}), "coordinates.knee: not a coordinate name"),
    (dict(expressions={}), "none given"),
])
def test_motion_errors_name_the_key(kwargs, message):
    with pytest.raises(ValueError) as err:
        AnalyticMotion(**kwargs, t_start=0.0, t_end=1.0)
    assert message in str(err.value)


def test_all_problems_reported_together():
    with pytest.raises(ValueError) as err:
        AnalyticMotion({"beta_1": "x", "xi_1": "sin("}, parameters={"t": 1}, t_start=1.0, t_end=1.0)
    text = str(err.value)
    for piece in ("parameters.t", "coordinates.beta_1", "coordinates.xi_1", "t_end_s = 1.0"):
        assert piece in text


def test_not_finite_at_runtime_names_coordinate_and_time():
    m = AnalyticMotion({"xi_1": "log(t - 0.5)"}, t_start=0.0, t_end=1.0)
    with pytest.raises(ValueError, match=r"xi_1 = 'log\(t - 0.5\)' is not finite at t = 0.25"):
        m.evaluate(np.array([0.75, 0.25]))


def test_numeric_rejects_unbound_symbols():
    with pytest.raises(ExpressionError, match="unbound names: a"):
        numeric(sp.Symbol("a") * T)


def test_definitions_that_blow_up_are_rejected_once():
    """Definitions of definitions double the tree each time: caught before any tree walk."""
    doubling = {"d0": "sin(t)"}
    for k in range(1, 60):
        doubling[f"d{k}"] = f"sin(d{k - 1}) + cos(d{k - 1})"
    with pytest.raises(ValueError) as err:
        AnalyticMotion({"beta_1": "d59"}, definitions=doubling, t_start=0, t_end=1)
    assert "expression too large once its names are substituted" in str(err.value)
    assert str(err.value).count("too large") == 1  # its users are not reported again
    deep = {"d0": "t"}
    for k in range(1, 400):
        deep[f"d{k}"] = f"sin(d{k - 1})"
    with pytest.raises(ValueError, match="levels"):
        AnalyticMotion({"beta_1": "d399"}, definitions=deep, t_start=0, t_end=1)


def test_a_failed_parameter_is_reported_once():
    with pytest.raises(ValueError) as err:
        AnalyticMotion({"beta_1": "b*t"}, parameters={"a": "1/0", "b": "a + 1"},
                       t_start=0, t_end=1)
    assert str(err.value) == "parameters.a = '1/0': division by zero at column 2"
