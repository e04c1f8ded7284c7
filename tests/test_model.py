"""The model: construction, names, validation messages."""

import dataclasses
import math
import pathlib

import pytest

from exolink import Attachment, Chain, Link, ModelError, Section
from exolink.article import article_chain


def test_article_chain_names_and_dof():
    chain = article_chain()
    assert chain.dof == 7
    assert chain.coordinates == (
        "alpha_1",
        "beta_1",
        "xi_1",
        "gamma_1",
        "alpha_2",
        "beta_2",
        "xi_2",
    )
    assert chain.forces == (
        "M_alpha_1",
        "M_beta_1",
        "F_1",
        "M_gamma_1",
        "M_alpha_2",
        "M_beta_2",
        "F_2",
    )


def test_n_link_names_follow_model_md():
    s = Section(0.1, 1.0, 0.01)
    chain = Chain([Link(s, s)] * 3)
    assert chain.dof == 4 * 3 - 1
    assert chain.coordinates[3:8] == ("gamma_1", "alpha_2", "beta_2", "xi_2", "gamma_2")
    assert chain.forces[-1] == "F_3" and chain.forces[7] == "M_gamma_2"


def test_frozen():
    s = Section(0.1, 1.0, 0.01)
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.mass = 2.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        Chain([Link(s, s)]).g = 1.0


def test_default_com_is_midpoint():
    assert Section(0.3, 1.0, 0.05).com_distance == pytest.approx(0.15)


@pytest.mark.parametrize(
    "kwargs, field, value",
    [
        (dict(length=-0.1, mass=1.0, inertia=0.01), "length", "-0.1"),
        (dict(length=0.0, mass=1.0, inertia=0.01), "length", "0.0"),
        (dict(length=0.1, mass=-1.0, inertia=0.01), "mass", "-1.0"),
        (dict(length=0.1, mass=1.0, inertia=float("nan")), "inertia", "nan"),
        (dict(length=0.1, mass=1.0, inertia=0.001), "inertia", "0.001"),  # < m c^2 = 0.0025
        (dict(length=0.1, mass=1.0, inertia=0.01, com=0.2), "com", "0.2"),
        (dict(length=0.1, mass=1.0, inertia=0.01, axial_inertia=-1e-3), "axial_inertia", "-0.001"),
        (dict(length=math.inf, mass=1.0, inertia=0.01), "length", "inf"),
        (
            dict(length=0.1, mass=1.0, inertia=0.003, axial_inertia=0.0011),
            "axial_inertia",
            "0.0011",
        ),
    ],
)
def test_section_errors_name_field_and_value(kwargs, field, value):
    with pytest.raises(ValueError) as err:
        Section(**kwargs)
    message = str(err.value)
    assert f"{field} = {value}" in message
    assert "\n" not in message


def test_all_section_problems_reported_together():
    with pytest.raises(ModelError) as err:
        Section(length=-1.0, mass=-2.0, inertia=0.0)
    assert len(err.value.problems) == 2
    assert "length = -1.0" in str(err.value) and "mass = -2.0" in str(err.value)


def test_link_and_chain_errors_name_the_link():
    s = Section(0.1, 1.0, 0.01)
    with pytest.raises(
        ValueError, match=r"link 'knee': hinge = 'ball'.*link 'knee': fixed_xi = -0\.1"
    ):
        Link(s, s, name="knee", fixed_xi=-0.1, hinge="ball")
    with pytest.raises(ValueError, match=r"link 2 \('thigh'\).*must be a Link"):
        Chain([Link(s, s), _Named("thigh")])
    with pytest.raises(ValueError, match="non-empty"):
        Chain([])
    with pytest.raises(ValueError, match=r"link 1.*spherical"):
        Chain([Link(s, s, hinge="spherical")])


class _Named:
    def __init__(self, name):
        self.name = name


def test_attachment_validation():
    with pytest.raises(ValueError, match=r"attachment 'load'.*mass = -3"):
        Attachment("distal", -3.0, name="load")
    with pytest.raises(ValueError, match="section = 'middle'"):
        Attachment("middle", 1.0)
    with pytest.raises(ValueError, match=r"position = 3\.0 m \(must be 3 finite numbers\)"):
        Attachment("distal", 1.0, position=3.0)
    with pytest.raises(ValueError, match=r"inertia = 'abc'"):
        Attachment("distal", 1.0, inertia="abc")
    with pytest.raises(ValueError, match="triangle"):
        Attachment("distal", 1.0, inertia=(1.0, 0.1, 0.1, 0, 0, 0))


def test_variant_coordinates():
    s = Section(0.1, 1.0, 0.01)
    chain = Chain(
        [Link(s, s, hinge="sagittal"), Link(s, s, hinge="universal", fixed_xi=0.05), Link(s, s)]
    )
    assert chain.coordinates == (
        "beta_1",
        "xi_1",
        "alpha_2",
        "beta_2",
        "gamma_2",
        "alpha_3",
        "beta_3",
        "xi_3",
    )
    assert chain.locked == {"alpha_1": math.pi / 2, "gamma_1": 0.0, "xi_2": 0.05}


def test_with_axial_inertia():
    chain = article_chain().with_axial_inertia(2e-3)
    assert all(s.axial_inertia == 2e-3 for k in chain.links for s in (k.proximal, k.distal))


def test_negative_gravity_is_refused():
    s = Section(0.1, 1.0, 0.01)
    with pytest.raises(ValueError, match=r"g = -9\.81"):
        Chain([Link(s, s)], g=-9.81)


def test_from_dict_names_every_bad_link_field_and_round_trips():
    chain = article_chain(2e-3)
    data = chain.to_dict()
    assert Chain.from_dict(data) == chain
    data["links"][1]["distal"]["mass_kg"] = -1.0
    data["links"][0]["proximal"]["length_m"] = 0.0
    with pytest.raises(ModelError) as err:
        Chain.from_dict(data)
    assert err.value.problems == (
        "chain: links[0].proximal.length_m = 0.0 m (must be > 0)",
        "chain: links[1].distal.mass_kg = -1.0 kg (must be >= 0)",
    )


def test_limits_are_checked_and_kept_in_chain_order():
    s = Section(0.1, 1.0, 0.01)
    chain = Chain([Link(s, s)], limits={"xi_1": (0.0, 0.1), "beta_1": (1.0, 2.0)})
    assert chain.limits == (("beta_1", 1.0, 2.0), ("xi_1", 0.0, 0.1))
    assert chain.limit_map == {"beta_1": (1.0, 2.0), "xi_1": (0.0, 0.1)}
    with pytest.raises(ValueError, match=r"chain: limits: 'gamma_1' is not a free coordinate"):
        Chain([Link(s, s)], limits={"gamma_1": (0.0, 1.0)})
    with pytest.raises(ValueError, match=r"beta_1 = \(2\.0, 1\.0\) \(must be finite with lower"):
        Chain([Link(s, s)], limits={"beta_1": (2.0, 1.0)})


@pytest.mark.parametrize("bounds", [("1", "2"), (True, 2.0), (0.0,), (0.0, 1.0, 2.0), None])
def test_limits_that_are_not_two_numbers_are_refused(bounds):
    s = Section(0.1, 1.0, 0.01)
    with pytest.raises(ModelError, match=r"beta_1 = .* \(must be a pair of numbers lower, upper\)"):
        Chain([Link(s, s)], limits={"beta_1": bounds})


def test_limits_take_numpy_numbers():
    import numpy as np

    s = Section(0.1, 1.0, 0.01)
    chain = Chain([Link(s, s)], limits={"beta_1": (np.int64(1), np.float32(2.0))})
    assert chain.limits == (("beta_1", 1.0, 2.0),)


def test_string_limits_in_a_model_file_are_one_line(tmp_path):
    text = (pathlib.Path(__file__).parents[1] / "examples" / "article.toml").read_text()
    path = tmp_path / "leg.toml"
    path.write_text(text + '\n[limits]\nbeta_1 = ["1.0", "2.0"]\n')
    with pytest.raises(ModelError, match=r"beta_1 = \['1\.0', '2\.0'\] \(must be a pair"):
        Chain.from_toml(path)
