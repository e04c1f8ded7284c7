"""The model file's ``[base]`` table: fixed (default) or motion; lossless round trips."""

from __future__ import annotations

import tomllib
from dataclasses import replace
from pathlib import Path

import pytest

from exolink import Chain, examples
from exolink.errors import ModelError
from exolink.model import BaseKind

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def test_the_default_is_a_fixed_base_and_stays_out_of_the_file(tmp_path):
    chain = examples.article()
    assert chain.base is BaseKind.FIXED and chain.base == "fixed"
    assert "base" not in chain.to_dict()
    assert Chain.from_toml(EXAMPLES / "article.toml").base is BaseKind.FIXED


def test_a_moving_base_round_trips(tmp_path):
    chain = replace(examples.article(), base="motion")
    assert chain.base is BaseKind.MOTION
    doc = chain.to_dict()
    assert doc["base"] == {"kind": "motion"}
    assert Chain.from_dict(doc) == chain
    chain.to_toml(tmp_path / "m.toml")
    assert tomllib.loads((tmp_path / "m.toml").read_text())["base"] == {"kind": "motion"}
    back = Chain.from_toml(tmp_path / "m.toml")
    assert back == chain and back.base is BaseKind.MOTION
    assert back != examples.article()  # the base is part of the model


def test_the_example_hung_leg_is_the_article_on_a_moving_base():
    hung = Chain.from_toml(EXAMPLES / "hung_leg.toml")
    assert hung.base is BaseKind.MOTION
    assert replace(hung, base="fixed") == Chain.from_toml(EXAMPLES / "article.toml")


@pytest.mark.parametrize(("base", "text"), [
    ({"kind": "moving"}, "m.toml: base.kind = 'moving' (must be one of fixed, motion)"),
    ({"kind": 1}, "m.toml: base.kind = 1 (must be one of fixed, motion)"),
    ({"kind": "motion", "from": "hip"}, "m.toml: base.from = 'hip' (unknown key; allowed: kind)"),
    ("motion", "m.toml: base = 'motion' (must be a table)"),
])
def test_bad_base_tables_are_reported_with_their_key_path(base, text):
    doc = examples.article().to_dict()
    doc["base"] = base
    doc["links"][0]["proximal"]["mass_kg"] = -1.0  # reported together
    with pytest.raises(ModelError) as info:
        Chain.from_dict(doc, source="m.toml")
    assert text in info.value.problems
    assert any("links[0].proximal.mass_kg" in p for p in info.value.problems)


def test_a_chain_refuses_an_unknown_base():
    with pytest.raises(ModelError, match="base = 'floating'"):
        replace(examples.article(), base="floating")
