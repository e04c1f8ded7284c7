"""The disk cache of derived equations: round trip, keys, and hostile files."""

from __future__ import annotations

import json

import pytest
import sympy as sp

import exolink
from exolink.symbolic import cache, derive
from exolink.symbolic.serialize import Reader, Writer


@pytest.fixture(autouse=True)
def _cache_dir(tmp_path, monkeypatch):
    monkeypatch.setenv("EXOLINK_CACHE_DIR", str(tmp_path / "cache"))


def _same(a, b):
    assert a.coordinates == b.coordinates and a.parameters == b.parameters
    assert a.q == b.q and a.qd == b.qd and a.qdd == b.qdd and a.Q == b.Q
    assert a.T == b.T and a.Pi == b.Pi and a.g == b.g
    assert a.M == b.M and a.R == b.R and a.Gamma == b.Gamma


@pytest.mark.parametrize("n, simplify", [(1, True), (2, False)])
def test_second_derivation_is_loaded_from_the_cache(n, simplify):
    first = derive(n, simplify=simplify, progress=False)
    assert not first.from_cache
    second = derive(n, simplify=simplify, progress=False)
    assert second.from_cache
    _same(first, second)


def test_no_cache_neither_reads_nor_writes(tmp_path):
    derive(1, cache=False, progress=False)
    assert not (tmp_path / "cache").exists()
    derive(1, progress=False)
    assert not derive(1, cache=False, progress=False).from_cache


def test_key_depends_on_version_options_and_chain(monkeypatch):
    from exolink.article import article_chain

    keys = {cache.key(1, simplify=True), cache.key(1, simplify=False), cache.key(2, simplify=True),
            cache.key(article_chain(), simplify=True),
            cache.key(article_chain(0.001), simplify=True)}
    assert len(keys) == 5
    before = cache.key(1, simplify=True)
    monkeypatch.setattr(exolink, "__version__", "0.0.0-test")
    assert cache.key(1, simplify=True) != before


def test_chain_equations_round_trip():
    from exolink.article import article_chain

    first = derive(article_chain(), simplify=False, progress=False)
    second = derive(article_chain(), simplify=False, progress=False)
    assert second.from_cache and not second.parameters
    _same(first, second)


@pytest.mark.parametrize("payload", [
    "not json",
    json.dumps({"key": "other", "equations": {}}),
    None,  # the right key with a hostile node table, filled in below
])
def test_bad_cache_files_are_ignored(payload):
    key = cache.key(1, simplify=False)
    if payload is None:
        payload = json.dumps({"key": key, "equations": {"nodes": [["__import__", "os"]]}})
    path = cache._path(key)
    path.parent.mkdir(parents=True)
    path.write_text(payload)
    eqs = derive(1, simplify=False, progress=False)
    assert not eqs.from_cache
    assert derive(1, simplify=False, progress=False).from_cache  # rewritten, now valid


def test_reader_rejects_anything_but_known_nodes():
    for nodes in ([["eval", "1+1"]], [["Add", 0]], [["S", 3]], [["Pow", 0]], [["F", "1.0"]], {}):
        with pytest.raises(ValueError):
            Reader(nodes)
    x = sp.Symbol("x")
    w = Writer()
    e = sp.sin(x) ** 2 * sp.Rational(3, 7) + sp.Float(0.1) * sp.cos(x + sp.pi / 2) - 4
    i = w.add(e)
    assert Reader(json.loads(json.dumps(w.nodes)))[i] == e


def test_progress_bar_only_when_asked_or_on_a_terminal(capsys):
    derive(1, cache=False, progress=True)
    assert "deriving 1-link equations" in capsys.readouterr().err
    derive(1, cache=False)  # standard error is not a terminal here
    assert capsys.readouterr().err == ""
