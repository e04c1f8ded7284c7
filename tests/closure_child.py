"""A process of `test_jit_closures`: the lane kernels of inverse dynamics in ``NUMBA_CACHE_DIR``.

``python closure_child.py ROLE``; ROLE

- ``moving``: the hung leg's inverse dynamics with its moving base (compiles and caches
  the kernel with loads, linked to the lane blocks closure with ``moving = True``);
- ``both``: the article chain's plain inverse dynamics first (compiles the plain kernel,
  linked to the closure with ``moving = False``), then the hung leg's as above (its
  kernel loaded from the cache), and print the latter's peak |Q| per coordinate and the
  numpy reference's as JSON.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from exolink.dynamics import inverse_dynamics
from exolink.model import Chain
from exolink.motion.files import load_motion
from exolink.synthesis import motion_base

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _hung_leg(jit: bool) -> list[float]:
    chain = Chain.from_toml(EXAMPLES / "hung_leg.toml")
    motion = load_motion(EXAMPLES / "hung_leg_motion.toml")
    t = motion.times(61)
    q, qd, qdd = motion.evaluate(t)
    Q = inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, base=motion_base(chain, motion, t), jit=jit)
    return np.abs(Q).max(axis=0).tolist()


if __name__ == "__main__":
    if sys.argv[1] == "moving":
        _hung_leg(True)
    else:
        article = Chain.from_toml(EXAMPLES / "article.toml")
        motion = load_motion(EXAMPLES / "article_motion.toml")
        q, qd, qdd = motion.evaluate(motion.times(121))
        inverse_dynamics(article, q=q, qd=qd, qdd=qdd, jit=True)
        print(json.dumps({"compiled": _hung_leg(True), "numpy": _hung_leg(False)}))
