"""Model files: the shipped article model, lossless round trips, error messages."""

from __future__ import annotations

import dataclasses
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from exolink import Attachment, Chain, Link, ModelError, Section
from exolink.article import article_chain

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def test_article_toml_is_the_article_chain():
    chain = Chain.from_toml(EXAMPLES / "article.toml")
    assert chain == article_chain()
    assert chain.coordinates == article_chain().coordinates


def awkward_chain() -> Chain:
    """Every feature of the schema, with floats that do not round-trip through short decimals."""
    rng = np.random.default_rng(42)
    s1 = Section(0.1 + 1e-17, 0.1 + 0.2, 0.1, axial_inertia=1 / 3 * 1e-3)
    s2 = Section(0.25, 2.0, 0.2, com=math.pi / 20)
    s3 = Section(1, 3, 1)  # integers stay integers
    load = Attachment("distal", float(rng.uniform(1, 9)), tuple(map(float, rng.normal(0, 0.1, 3))),
                      (0.02, 0.03, 0.04, 1e-3, -2e-3, 5e-4), name="backpack")
    point = Attachment("proximal", 0.5, (0.0, 0.0, 0.05))
    return Chain((
        Link(s1, s2, name="shin", hinge="sagittal", fixed_xi=0.0),
        Link(s2, s3, hinge="spherical", attachments=(load, point)),
        Link(s3, s1, name="trunk ÄÖ \"quoted\"", hinge="universal", fixed_xi=1 / 7),
        Link(s1, s1),
    ), g=9.80665)


def test_round_trip_is_lossless(tmp_path):
    chain = awkward_chain()
    path = tmp_path / "model.toml"
    chain.to_toml(path)
    back = Chain.from_toml(path)
    assert back == chain
    assert back.coordinates == chain.coordinates and back.locked == chain.locked
    for a, b in zip(back.links, chain.links, strict=True):
        for part in ("proximal", "distal"):
            for field in ("length", "mass", "inertia", "axial_inertia", "com"):
                x, y = getattr(getattr(a, part), field), getattr(getattr(b, part), field)
                assert type(x) is type(y) and x == y
    # a second trip writes the same text
    again = tmp_path / "again.toml"
    back.to_toml(again)
    assert again.read_text() == path.read_text()
    # the writer leaves no temporary file behind
    assert sorted(p.name for p in tmp_path.iterdir()) == ["again.toml", "model.toml"]


def test_written_file_uses_the_documented_keys(tmp_path):
    path = tmp_path / "m.toml"
    awkward_chain().to_toml(path)
    doc = tomllib.loads(path.read_text())
    assert doc["schema"] == "exolink.model/1" and doc["g_m_s2"] == 9.80665
    first = doc["links"][0]
    assert first["hinge"] == "sagittal" and first["fixed_xi_m"] == 0.0
    assert set(first["proximal"]) == {"length_m", "mass_kg", "inertia_kg_m2", "axial_inertia_kg_m2"}
    assert first["distal"]["com_m"] == math.pi / 20
    load = doc["links"][1]["attachments"][0]
    assert set(load) == {"name", "section", "mass_kg", "position_m", "inertia_kg_m2"}


def test_failed_write_leaves_the_old_file(tmp_path, monkeypatch):
    import exolink.model.files as mt

    path = tmp_path / "m.toml"
    article_chain().to_toml(path)
    before = path.read_text()

    def broken(doc):
        raise RuntimeError("disk full")

    monkeypatch.setattr(mt.tomli_w, "dumps", broken)
    with pytest.raises(RuntimeError):
        awkward_chain().to_toml(path)
    assert path.read_text() == before
    assert [p.name for p in tmp_path.iterdir()] == ["m.toml"]


BAD = """\
g_m_s2 = "strong"
colour = "red"

[[links]]
hinge = "spherical"
fixed_xi_m = -0.1
[links.proximal]
length_m = 0.2
mass_kg = -1.0
inertia_kg_m2 = 0.01
[links.distal]
lenght_m = 0.2
mass_kg = 1.0
inertia_kg_m2 = 0.01
[[links.attachments]]
section = "middle"
mass_kg = 2.0
position_m = [0.0, 0.1]

[[links]]
hinge = "ball"
[links.proximal]
length_m = 0.2
mass_kg = 1.0
inertia_kg_m2 = 0.001
[links.distal]
length_m = 0.2
mass_kg = 1.0
inertia_kg_m2 = 0.02
com_m = 0.3
"""


def test_every_problem_named_with_file_key_and_value(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(BAD)
    with pytest.raises(ModelError) as err:
        Chain.from_toml(path)
    problems = err.value.problems
    text = str(err.value)
    assert all(p.startswith(f"{path}: ") for p in problems)
    expected = [
        "g_m_s2 = 'strong'",
        "colour = 'red' (unknown key",
        "links[0].hinge = 'spherical'",
        "links[0].fixed_xi_m = -0.1",
        "links[0].proximal.mass_kg = -1.0",
        "links[0].distal.lenght_m = 0.2 (unknown key",
        "links[0].distal.length_m is missing",
        "links[0].attachments[0].section = 'middle'",
        "links[0].attachments[0].position_m = [0.0, 0.1]",
        "links[1].hinge = 'ball'",
        "links[1].proximal.inertia_kg_m2 = 0.001",  # < m c^2 = 0.01
        "links[1].distal.com_m = 0.3",  # beyond the section
    ]
    for piece in expected:
        assert piece in text, piece
    assert len(problems) == len(expected)
    assert "\n" not in text


def test_attachment_problem_after_types_are_right(tmp_path):
    path = tmp_path / "a.toml"
    path.write_text("""
[[links]]
[links.proximal]
length_m = 0.2
mass_kg = 1.0
inertia_kg_m2 = 0.02
[links.distal]
length_m = 0.2
mass_kg = 1.0
inertia_kg_m2 = 0.02
[[links.attachments]]
section = "distal"
mass_kg = 2.0
inertia_kg_m2 = [1.0, 0.1, 0.1, 0.0, 0.0, 0.0]
""")
    with pytest.raises(ModelError) as err:
        Chain.from_toml(path)
    text = str(err.value)
    # the physical check of the core (triangle inequality of principal moments), keyed
    assert "links[0].attachments[0].inertia_kg_m2 = (1.0, 0.1, 0.1, 0.0, 0.0, 0.0)" in text
    assert "triangle inequality" in text


@pytest.mark.parametrize("content, piece", [
    ("links = [", "not valid TOML"),
    ("g_m_s2 = 9.81", "links is missing"),
    ("links = []", "links = [] (must be a non-empty array"),
    ("schema = 'exolink.motion/1'", "not a model file"),
])
def test_file_level_errors(tmp_path, content, piece):
    path = tmp_path / "x.toml"
    path.write_text(content)
    with pytest.raises(ModelError, match="x.toml") as err:
        Chain.from_toml(path)
    assert piece in str(err.value)


def test_missing_file_is_named(tmp_path):
    with pytest.raises(ValueError, match="nowhere.toml: cannot read"):
        Chain.from_toml(tmp_path / "nowhere.toml")


def test_cli_reports_a_bad_model_in_one_line(tmp_path, capsys):
    from exolink.cli import main

    path = tmp_path / "bad.toml"
    path.write_text(BAD)
    code = main(["synthesize", "--model", str(path), "--motion",
                 str(EXAMPLES / "article_motion.toml"), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and "Traceback" not in err
    assert "links[0].proximal.mass_kg = -1.0" in err
    assert not (tmp_path / "out").exists()


def test_joint_limits_round_trip_and_reach_the_urdf(tmp_path):
    from exolink.export import to_urdf

    chain = Chain.from_toml(EXAMPLES / "article.toml")
    limited = dataclasses.replace(chain, limits={"beta_1": (1.2, 2.4), "xi_2": (0.0, 0.12)})
    assert limited.limits == (("beta_1", 1.2, 2.4), ("xi_2", 0.0, 0.12))
    path = tmp_path / "limited.toml"
    limited.to_toml(path)
    assert "[limits]" in path.read_text()
    assert Chain.from_toml(path) == limited
    urdf = to_urdf(Chain.from_toml(path))
    # beta turns about -y: the engine range of beta_1 in [1.2, 2.4] is pi/2 - beta.
    assert f'lower="{math.pi / 2 - 2.4!r}"' in urdf and 'upper="0.12"' in urdf


def test_bad_limits_name_the_file_and_coordinate(tmp_path):
    extra = "\n[limits]\ngamma_7 = [0, 1]\nbeta_1 = [2, 1]\n"
    text = (EXAMPLES / "article.toml").read_text() + extra
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ModelError) as err:
        Chain.from_toml(path)
    message = str(err.value)
    assert "bad.toml: limits: 'gamma_7' is not a free coordinate" in message
    assert "beta_1 = [2, 1] (must be finite with lower < upper)" in message
