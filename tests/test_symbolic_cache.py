"""The disk cache of derived equations: round trip, keys, and hostile files."""

from __future__ import annotations

import base64
import dataclasses
import json

import numpy as np
import pytest
import sympy as sp

import exolink._version
from exolink.symbolic import cache, derive
from exolink.symbolic.equations import Equations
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
    monkeypatch.setattr(exolink._version, "__version__", "0.0.0-test")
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


def _table(functions, ops, arity, args, leaves):
    def packed(values, dtype):
        return base64.b64encode(np.asarray(values, dtype=dtype).tobytes()).decode()

    return {"functions": functions, "ops": packed(ops, np.uint8), "arity": packed(arity, "<i4"),
            "args": packed(args, "<i4"), "leaves": leaves}


def test_reader_rejects_anything_but_known_nodes():
    x = ["S", "x"]
    good = _table(["sin"], [0, 1], [0, 1], [0], [x])
    assert Reader(good)[1] == sp.sin(sp.Symbol("x"))
    for table in (
        _table(["eval"], [0, 1], [0, 1], [0], [x]),              # not a whitelisted function
        _table(["__import__"], [0, 1], [0, 1], [0], [x]),
        _table(["Add"], [0, 1], [0, 1], [0], [x]),               # a sum of one term
        _table(["Pow"], [0, 1], [0, 1], [0], [x]),               # a power without exponent
        _table(["sin"], [0, 1], [0, 1], [1], [x]),               # its own argument
        _table(["sin"], [0, 1], [0, 1], [-1], [x]),
        _table(["sin"], [0, 2], [0, 1], [0], [x]),               # no function 2
        _table(["sin"], [0, 1], [0, 1], [0], [x, x]),            # one leaf too many
        _table(["sin"], [0, 1], [0, 2], [0], [x]),               # arity beyond the arguments
        _table(["sin"], [0, 1], [0, 1], [0], [["S", 3]]),        # not leaves
        _table(["sin"], [0, 1], [0, 1], [0], [["F", "1.0"]]),
        _table(["sin"], [0, 1], [0, 1], [0], [["I", 1.5]]),
        _table(["sin"], [0, 1], [0, 1], [0], [["eval", "1+1"]]),
        good | {"args": "not base64!"},
        good | {"arity": base64.b64encode(b"abc").decode()},   # not whole int32s
        {k: v for k, v in good.items() if k != "leaves"},
        [["eval", "1+1"]],
    ):
        with pytest.raises(ValueError):
            Reader(table)[1]
    for i in (2, -1, "1", 1.0):
        with pytest.raises(ValueError):
            Reader(good)[i]
    s = sp.Symbol("x")
    w = Writer()
    e = sp.sin(s) ** 2 * sp.Rational(3, 7) + sp.Float(0.1) * sp.cos(s + sp.pi / 2) - 4
    i = w.add(e)
    assert w.add(sp.sin(s)) < i  # shared, stored once, before its user
    assert Reader(json.loads(json.dumps(w.table())))[i] == e


@pytest.mark.slow
def test_three_links_load_as_derived():
    first = derive(3, progress=False)
    second = derive(3, progress=False)
    assert second.from_cache and isinstance(second, Equations) and not first.from_cache
    assert "Gamma" not in vars(second)  # built on first use only
    _same(first, second)
    assert dataclasses.replace(second, seconds=0.0).Gamma == first.Gamma


def _tampered(change) -> bool:
    """Whether derive(1) still loads its cache file after ``change(file data)``."""
    key = cache.key(1, simplify=False)
    derive(1, simplify=False, progress=False)
    path = cache._path(key)
    data = json.loads(path.read_text())
    change(data["equations"])
    path.write_text(json.dumps(data))
    return derive(1, simplify=False, progress=False).from_cache


def test_tampered_cache_files_are_rejected():
    def rename(name):
        def change(eqs):
            functions = eqs["nodes"]["functions"]
            functions[functions.index("sin")] = name
        return change

    assert _tampered(rename("sin"))  # the unchanged file loads
    for name in ("eval", "exec", "__import__", "Function", "Symbol"):
        assert not _tampered(rename(name))

    def forward(eqs):  # a node of Gamma (the part built lazily) refers to a later node
        nodes = eqs["nodes"]
        args = np.frombuffer(base64.b64decode(nodes["args"]), "<i4").copy()
        args[-1] = len(base64.b64decode(nodes["ops"]))
        nodes["args"] = base64.b64encode(args.tobytes()).decode()

    assert not _tampered(forward)
    assert not _tampered(lambda eqs: eqs["Gamma"].__setitem__(0, -1))
    assert not _tampered(lambda eqs: eqs["M"].pop())


def test_progress_bar_only_when_asked_or_on_a_terminal(capsys):
    derive(1, cache=False, progress=True)
    assert "deriving 1-link equations" in capsys.readouterr().err
    derive(1, cache=False)  # standard error is not a terminal here
    assert capsys.readouterr().err == ""
