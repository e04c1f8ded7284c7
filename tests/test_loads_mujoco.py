"""Point loads on links against MuJoCo: ``xfrc_applied`` and ``mj_inverse`` on the MJCF export.

MuJoCo knows nothing of exolink but the exported file and its coordinate map. A load is
given to MuJoCo as a force at a world point on a body (``xfrc_applied`` holds the force
and the torque about the body's centre of mass, world frame; ``mj_applyFT`` maps a force
at a point), the point of a link load being carried into the world by MuJoCo's own body
pose. ``mj_inverse`` leaves ``xfrc_applied`` out, so ``qfrc_inverse`` minus the loads'
generalized force must equal exolink's ``inverse_dynamics(..., loads=)``.
"""

from __future__ import annotations

import numpy as np
import pytest

import exolink as ex
from exolink import examples
from exolink.export import export_map, to_mjcf
from exolink.export.crosscheck import random_states, rigid_mujoco_model

mujoco = pytest.importorskip("mujoco")

TOL = 1e-9


def engine(chain):
    cmap = export_map(chain, "mjcf")
    model = rigid_mujoco_model(to_mjcf(chain), cmap["gravity"])
    entries = cmap["coordinates"]
    assert [e["coordinate"] for e in entries] == list(chain.coordinates)
    offset = np.array([e["offset"] for e in entries])
    sign = np.array([e["sign"] for e in entries])
    return model, mujoco.MjData(model), offset, sign


def random_loads(rng, chain, n):
    """Per state: 2 link-point and 2 world-point loads on random sections."""
    out = []
    for k in range(4):
        link = int(rng.integers(1, chain.n_links + 1))
        section = int(rng.integers(1, 3))
        force, moment = rng.normal(scale=20.0, size=(n, 3)), rng.normal(scale=3.0, size=(n, 3))
        where = ({"point": rng.normal(scale=0.1, size=(n, 3))} if k < 2 else
                 {"world_point": rng.normal(scale=0.3, size=(n, 3))})
        out.append(ex.Load(link, section, force=force, moment=moment, **where))
    return out


MIXED = examples.random(8, 5, hinges=[None, "universal", "sagittal", None, "spherical"],
                        fixed=[2], attachments=[1, 4])


@pytest.mark.parametrize("chain", [examples.article(axial_inertia=1e-3), examples.random(3, 4),
                                   MIXED], ids=["article", "random4", "mixed5"])
def test_point_loads_match_mujoco(chain):
    rng = np.random.default_rng(12)
    n = 20
    q, qd, qdd = random_states(chain, n, seed=5)
    loads = random_loads(rng, chain, n)
    Q = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, loads=loads)
    Q_plain = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd)
    model, data, offset, sign = engine(chain)
    worst_inverse = worst_xfrc = 0.0
    for s in range(n):
        data.qpos[:], data.qvel[:], data.qacc[:] = offset + sign * q[s], sign * qd[s], \
            sign * qdd[s]
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)  # mj_applyFT needs the dof axes (cdof)
        data.xfrc_applied[:] = 0.0
        by_ft = np.zeros(model.nv)
        for load in loads:
            part = "proximal" if load.section == 1 else "distal"
            body = model.body(f"link_{load.link}_{part}").id
            if load.point is not None:  # the link frame is the section's body frame
                p = data.xpos[body] + data.xmat[body].reshape(3, 3) @ load.point[s]
            else:
                p = load.world_point[s]
            F, M = load.force[s], load.moment[s]
            data.xfrc_applied[body, :3] += F
            data.xfrc_applied[body, 3:] += np.cross(p - data.xipos[body], F) + M
            mujoco.mj_applyFT(model, data, F, M, p, body, by_ft)
        # 1. through xfrc_applied: mj_forward's qfrc_smooth + qfrc_bias is J^T w
        data.qfrc_applied[:] = 0.0
        mujoco.mj_forward(model, data)
        xfrc = data.qfrc_smooth + data.qfrc_bias
        scale = np.abs(Q_plain[s] - Q[s]).max()
        worst_xfrc = max(worst_xfrc,
                         np.abs(xfrc - sign * (Q_plain[s] - Q[s])).max() / scale)
        np.testing.assert_allclose(by_ft, xfrc, rtol=0, atol=1e-12 * scale)
        # 2. mj_inverse (which leaves the loads out) minus the loads' generalized force
        data.qacc[:] = sign * qdd[s]  # mj_forward wrote its own
        mujoco.mj_inverse(model, data)
        worst_inverse = max(worst_inverse, np.abs((data.qfrc_inverse - by_ft) - sign * Q[s]).max()
                            / np.abs(Q[s]).max())
    assert worst_xfrc < TOL and worst_inverse < TOL, (worst_xfrc, worst_inverse)
