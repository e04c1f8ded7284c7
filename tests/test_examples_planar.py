"""The shipped planar example: model and motion files fit, and a static check by hand."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from exolink import Chain, inverse_dynamics
from exolink.motion import load_motion
from exolink.synthesis import synthesize

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def test_planar_example_files_fit_together():
    chain = Chain.from_toml(EXAMPLES / "planar_leg.toml")
    motion = load_motion(EXAMPLES / "planar_motion.toml")
    assert chain.coordinates == ("beta_1", "beta_2", "xi_2")
    assert chain.locked == {"alpha_1": math.pi / 2, "xi_1": 0.085, "gamma_1": 0.0,
                            "alpha_2": math.pi / 2}
    assert set(motion.coordinates) == set(chain.coordinates)
    controls = synthesize(chain, motion, motion.times(37))
    assert controls.forces == ("M_beta_1", "M_beta_2", "F_2")
    assert np.all(np.isfinite(controls.Q))


def test_planar_example_standing_upright_by_hand():
    """Straight and upright at rest: no hinge torque, and the thigh drive carries the weight
    above C_2 (its distal section and the 20 kg load): F_2 = g (4.465 + 20) N."""
    chain = Chain.from_toml(EXAMPLES / "planar_leg.toml")
    q = np.array([math.pi / 2, math.pi / 2, 0.077])
    Q = inverse_dynamics(chain, q=q, qd=np.zeros(3), qdd=np.zeros(3))
    np.testing.assert_allclose(Q, [0.0, 0.0, 9.81 * (4.465 + 20.0)], atol=1e-12)
