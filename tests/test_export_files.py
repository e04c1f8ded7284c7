"""The exported files themselves: URDF parses (yourdfpy), its kinematics matches
exolink's points and the closed form of docs/conventions.md, the map, limits and the mass floors."""

from __future__ import annotations

import io
import json
import math
import re

import numpy as np
import pytest

from exolink import examples, points
from exolink.article import article_chain
from exolink.export import export_map, to_mjcf, to_urdf
from exolink.export.coordmap import map_json
from exolink.export.crosscheck import mujoco_model, random_states


def _yourdfpy():
    return pytest.importorskip("yourdfpy", reason="yourdfpy is not installed "
                               "(pip install exolink[validate])")


def _mujoco():
    return pytest.importorskip("mujoco", reason="mujoco is not installed "
                               "(pip install exolink[validate])")


VARIANTS = [
    examples.random(1, 1),
    examples.random(2, 3, hinges=["sagittal", "universal", "spherical"], fixed=(2,),
                 attachments=(1,)),
    examples.random(3, 5, ("axial",), hinges=[None, "sagittal", None, "universal", None],
                 fixed=(1, 5)),
]


@pytest.mark.parametrize("chain", VARIANTS, ids=["n1", "n3-variants", "n5-variants"])
def test_urdf_parses_and_its_kinematics_is_exolinks(chain):
    yourdfpy = _yourdfpy()
    robot = yourdfpy.URDF.load(io.StringIO(to_urdf(chain)))
    assert robot.validate()
    assert list(robot.actuated_joint_names) == list(chain.coordinates)
    fixed = [j.name for j in robot.robot.joints if j.type == "fixed"]
    assert fixed == [c for c in chain.all_coordinates if c in chain.locked]
    cmap = export_map(chain, "urdf")
    q, _, _ = random_states(chain, 4, 9)
    pts = points(chain, q=q)
    for k in range(q.shape[0]):
        engine = {e["joint"]: e["offset"] + e["sign"] * q[k, i]
                  for i, e in enumerate(cmap["coordinates"])}
        robot.update_cfg(engine)
        for i in range(1, chain.n_links + 1):
            c_i = robot.get_transform(f"link_{i}_distal", "base")[:3, 3]
            a_prev = robot.get_transform(f"link_{i}_proximal", "base")[:3, 3]
            np.testing.assert_allclose(c_i, pts[f"C_{i}"][k], atol=1e-12)
            np.testing.assert_allclose(a_prev, pts[f"A_{i - 1}"][k], atol=1e-12)


def test_urdf_link_1_direction_is_the_closed_form():
    """docs/conventions.md: link 1 points along (cos b, sin b cos a, sin b sin a)."""
    yourdfpy = _yourdfpy()
    chain = article_chain()
    robot = yourdfpy.URDF.load(io.StringIO(to_urdf(chain)))
    cmap = export_map(chain, "urdf")
    for a, b in [(1.2, 0.7), (2.0, 1.9), (math.pi / 2, math.pi / 2)]:
        q = np.array([a, b, 0.05, 0.3, 1.0, 2.0, 0.01])
        robot.update_cfg({e["joint"]: e["offset"] + e["sign"] * q[i]
                          for i, e in enumerate(cmap["coordinates"])})
        z = robot.get_transform("link_1_distal", "base")[:3, 2]
        np.testing.assert_allclose(z, [math.cos(b), math.sin(b) * math.cos(a),
                                       math.sin(b) * math.sin(a)], atol=1e-15)


def test_map_matches_the_conventions():
    chain = examples.random(4, 3, hinges=["sagittal", "universal", "spherical"], fixed=(3,))
    for fmt in ("urdf", "mjcf"):
        cmap = export_map(chain, fmt)
        assert json.loads(map_json(cmap)) == cmap
        entries = cmap["coordinates"]
        assert [e["coordinate"] for e in entries] == list(chain.coordinates)
        assert [e["force"] for e in entries] == list(chain.forces)
        assert [e["engine_dof"] for e in entries] == list(range(chain.dof))
        for e in entries:
            kind = e["coordinate"].rsplit("_", 1)[0]
            expected = {"alpha": (-math.pi / 2, 1.0, [1, 0, 0]),
                        "beta": (math.pi / 2, -1.0, [0, 1, 0]),
                        "gamma": (0.0, 1.0, [0, 0, 1]), "xi": (0.0, 1.0, [0, 0, 1])}[kind]
            assert (e["offset"], e["sign"], e["axis"]) == expected
        assert {d["coordinate"]: d["value"] for d in cmap["locked"]} == chain.locked
        assert cmap["gravity"] == [0.0, 0.0, -chain.g]
        assert "lower" not in json.dumps(cmap)


def test_no_limits_written_without_limits():
    chain = article_chain()
    urdf, mjcf = to_urdf(chain), to_mjcf(chain)
    assert "range=" not in mjcf and 'type="revolute"' not in urdf
    # URDF requires <limit> with bounds on a prismatic joint: equal bounds state none
    none = 'lower="0" upper="0" effort="0" velocity="0"'
    assert re.findall(r"<limit ([^/]*)/>", urdf) == [none] * 2


def test_limits_carry_over_in_engine_units():
    yourdfpy = _yourdfpy()
    _mujoco()
    chain = article_chain()
    limits = {"beta_1": (1.0, 2.0), "alpha_2": (1.2, 1.9), "xi_1": (0.0, 0.1)}
    robot = yourdfpy.URDF.load(io.StringIO(to_urdf(chain, limits=limits)))
    beta = robot.joint_map["beta_1"]
    assert beta.type == "revolute"
    assert (beta.limit.lower, beta.limit.upper) == (math.pi / 2 - 2.0, math.pi / 2 - 1.0)
    assert (robot.joint_map["alpha_2"].limit.lower,
            robot.joint_map["alpha_2"].limit.upper) == (1.2 - math.pi / 2, 1.9 - math.pi / 2)
    assert (robot.joint_map["xi_1"].limit.lower, robot.joint_map["xi_1"].limit.upper) == (0.0, 0.1)
    assert robot.joint_map["alpha_1"].type == "continuous"
    model = mujoco_model(to_mjcf(chain, limits=limits))
    rng = {model.joint(j).name: tuple(model.jnt_range[j]) for j in range(model.njnt)
           if model.jnt_limited[j]}
    assert rng == {"beta_1": (math.pi / 2 - 2.0, math.pi / 2 - 1.0),
                   "alpha_2": (1.2 - math.pi / 2, 1.9 - math.pi / 2), "xi_1": (0.0, 0.1)}
    entry = export_map(chain, "mjcf", limits=limits)["coordinates"][1]
    assert (entry["lower"], entry["upper"]) == (math.pi / 2 - 2.0, math.pi / 2 - 1.0)


@pytest.mark.parametrize("limits, field", [
    ({"gamma_9": (0, 1)}, "gamma_9"), ({"beta_1": (2, 1)}, "beta_1"),
    ({"xi_1": (0, math.inf)}, "xi_1"), ({"alpha_1": 3}, "alpha_1"),
])
def test_bad_limits_are_refused_naming_the_coordinate(limits, field):
    with pytest.raises(ValueError, match=field):
        to_urdf(article_chain(), limits=limits)


def test_mjcf_floor_is_the_smallest_value_mujoco_accepts():
    _mujoco()
    chain = examples.random(6, 2, hinges=["sagittal", "universal"])  # thin: J = 0 everywhere
    text = to_mjcf(chain)
    cmap = export_map(chain, "mjcf")
    assert cmap["floor"]["value"] == 1e-15
    assert set(cmap["floor"]["raised"]) == {"link_1_proximal", "link_1_distal",
                                            "link_2_proximal", "link_2_distal"}
    mujoco_model(text)
    below = text.replace("1e-15", "9e-16")
    with pytest.raises(ValueError, match="mjMINVAL"):
        mujoco_model(below)


def test_urdf_floor_is_the_smallest_value_mujocos_importer_accepts():
    _mujoco()
    chain = examples.random(6, 2)
    text = to_urdf(chain)
    cmap = export_map(chain, "urdf")
    assert cmap["floor"]["value"] == 1e-14
    # the massless frames between the rotations of a hinge get the floor mass
    assert cmap["floor"]["raised"]["frame_gamma_1"][0] == "mass 0.0 -> 1e-14 kg"
    assert re.search(r'<link name="frame_alpha_2">\s*<inertial>', text)
    mujoco_model(text)
    with pytest.raises(ValueError, match="eigenvalues"):
        mujoco_model(text.replace('"1e-14"', '"9e-15"'))


def test_attachment_inertia_is_written_in_principal_axes():
    """A full attachment tensor: MJCF gets a quat, URDF an rpy, both reproduce it."""
    mujoco = _mujoco()
    chain = examples.random(8, 1, attachments=(1,))
    model = mujoco_model(to_mjcf(chain))
    st = chain.structure
    for b, name in ((0, "link_1_proximal"), (1, "link_1_distal")):
        body = model.body(name)
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, body.iquat)
        rot = rot.reshape(3, 3)
        c = body.ipos
        inertia_o = rot @ np.diag(body.inertia) @ rot.T + body.mass[0] * (c @ c * np.eye(3)
                                                                            - np.outer(c, c))
        np.testing.assert_allclose(body.mass[0], st.mass[b], rtol=1e-15)
        np.testing.assert_allclose(body.mass[0] * c, st.first_moment[b], atol=1e-15)
        np.testing.assert_allclose(inertia_o, st.inertia[b], atol=1e-14)


def test_mjcf_quaternions_reproduce_the_rotation():
    """Including half turns (w = 0), where a sign taken from r_ij - r_ji is undefined."""
    mujoco = _mujoco()
    from exolink.export.mjcf import _quat

    rng = np.random.default_rng(4)
    rotations = [np.diag([1.0, -1.0, -1.0]), np.diag([-1.0, 1.0, -1.0]),
                 np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])]
    for _ in range(200):
        a, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        rotations.append(a * np.sign(np.linalg.det(a)))
    for r in rotations:
        back = np.zeros(9)
        mujoco.mju_quat2Mat(back, np.array(_quat(r)))
        np.testing.assert_allclose(back.reshape(3, 3), r, atol=1e-15)
