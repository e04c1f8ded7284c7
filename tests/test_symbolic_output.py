"""LaTeX, Markdown, JSON and Python renderings of the equations."""

from __future__ import annotations

import json
import re
import shutil
import subprocess

import numpy as np
import pytest
import sympy as sp

import exolink
from exolink.symbolic import derive, parameter_values

from ._symbolic_helpers import random_chain, random_states, simplified, symbolic


@pytest.fixture(scope="module")
def one_link():
    return derive(1, cache=False, progress=False)


def test_markdown_lists_every_equation(one_link):
    text = one_link.to_markdown()
    for force in (r"M_{\alpha_{1}}", r"M_{\beta_{1}}", "F_{1}"):
        assert f"= {force}" in text
    assert text.count("\\begin{aligned}") == 5  # T, Pi and three equations
    assert r"\ddot{\alpha}_{1}" in text and r"\dot{\alpha}_{1} \dot{\beta}_{1}" in text


def test_latex_is_a_document_with_balanced_environments(one_link):
    text = one_link.to_latex()
    assert text.startswith("\\documentclass") and text.rstrip().endswith("\\end{document}")
    assert text.count("\\begin{align*}") == text.count("\\end{align*}") == 4
    body = one_link.to_latex(document=False)
    assert "\\documentclass" not in body and body in text


@pytest.mark.skipif(shutil.which("pdflatex") is None, reason="pdflatex is not installed")
@pytest.mark.parametrize("n, simple", [(1, True), (2, False),
                                       pytest.param(2, True, marks=pytest.mark.slow)])
def test_latex_compiles_with_pdflatex(n, simple, tmp_path):
    eqs = simplified(n) if simple else symbolic(n)
    (tmp_path / "eqs.tex").write_text(eqs.to_latex())
    run = subprocess.run(["pdflatex", "-interaction=nonstopmode", "-halt-on-error", "eqs.tex"],
                         cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stdout[-2000:]
    assert (tmp_path / "eqs.pdf").stat().st_size > 1000


def test_json_entries_are_the_equations(one_link):
    data = json.loads(one_link.to_json())
    assert data["coordinates"] == ["alpha_1", "beta_1", "xi_1"]
    assert data["forces"] == ["M_alpha_1", "M_beta_1", "F_1"]
    names = {str(s): s for s in (*one_link.q, *one_link.parameters)}
    for a in range(3):
        for c in range(3):  # the test may parse its own output; the library never does
            assert sp.sympify(data["M"][a][c], locals=names) - one_link.M[a, c] == 0
    assert set(data["Gamma"]) == {"alpha_1,alpha_1,beta_1", "alpha_1,alpha_1,xi_1",
                                  "beta_1,alpha_1,alpha_1", "beta_1,beta_1,xi_1",
                                  "xi_1,alpha_1,alpha_1", "xi_1,beta_1,beta_1"}


def test_python_module_runs_standalone():
    eqs = symbolic(2)
    namespace: dict = {}
    exec(compile(eqs.to_python(), "generated", "exec"), namespace)
    chain = random_chain(2, seed=11)
    values = parameter_values(chain)
    p = np.array([values[sp.Symbol(name)] for name in namespace["PARAMETERS"]])
    assert namespace["COORDINATES"] == chain.coordinates
    q, qd, qdd = random_states(chain.dof, seed=12)
    Q = exolink.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd)
    np.testing.assert_allclose(namespace["inverse_dynamics"](q, qd, qdd, p), Q,
                               rtol=0, atol=1e-10 * np.abs(Q).max())


@pytest.mark.parametrize("n", [1, pytest.param(2, marks=pytest.mark.slow)])
def test_docs_list_the_current_equations(n):
    """docs/equations.md carries the output of `exolink equations --links n`."""
    from pathlib import Path

    doc = (Path(__file__).resolve().parents[1] / "docs" / "equations.md").read_text()
    eqs = simplified(n)
    lines = [line for line in eqs.to_markdown().splitlines() if line.startswith("&")]
    assert lines and all(line in doc for line in lines)


def test_shared_subexpressions_rebuild_the_entries():
    from exolink.symbolic.shared import share

    eqs = symbolic(2)
    entries = [*eqs.M, *eqs.R, eqs.T]
    definitions, rewritten = share(entries)
    assert definitions and sum(sp.count_ops(e) for _, e in definitions) < sum(
        sp.count_ops(e, visual=False) for e in entries)
    rng = np.random.default_rng(3)
    symbols = sorted(set().union(*(e.free_symbols for e in entries)), key=str)
    point = dict(zip(symbols, rng.uniform(0.2, 1.3, len(symbols)), strict=True))
    for name, e in definitions:  # each uses only earlier ones
        point[name] = float(e.xreplace(point))
    for original, short in zip(entries, rewritten, strict=True):
        assert abs(float(short.xreplace(point)) - float(original.xreplace(point))) < 1e-12


@pytest.mark.slow
def test_unsimplified_json_lists_subexpressions_in_order():
    data = json.loads(symbolic(3).to_json())
    names = [name for name, _ in data["subexpressions"]]
    assert names == [f"x_{k}" for k in range(len(names))] and len(names) > 10
    for k, (_, text) in enumerate(data["subexpressions"]):
        used = {int(t[2:]) for t in re.findall(r"\bx_\d+", text)}
        assert all(u < k for u in used)
