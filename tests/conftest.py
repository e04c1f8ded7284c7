"""Shared fixtures: seeded random states; the chains come from `exolink.examples`."""

from __future__ import annotations

import numpy as np
import pytest

from exolink import Chain, examples
from exolink.examples import random_section  # noqa: F401  (tests/test_forward.py imports it)


def random_chain(rng: np.random.Generator, n: int, *, axial: bool = True,
                 midpoint: bool = False) -> Chain:
    """``examples.random(rng, n, variants)`` under the keywords tests/test_dynamics.py uses."""
    return examples.random(rng, n, [v for v, on in (("axial", axial), ("midpoint", midpoint))
                                    if on])


def random_state(rng: np.random.Generator, chain: Chain, size: int | tuple = ()):
    """Random (q, qd, qdd) away from gimbal lock: angles in (0.3, 2.8), xi in (0.02, 0.2)."""
    shape = (size,) if isinstance(size, int) else tuple(size)
    q = rng.uniform(0.3, 2.8, shape + (chain.dof,))
    for k, name in enumerate(chain.coordinates):
        if name.startswith("xi_"):
            q[..., k] = rng.uniform(0.02, 0.2, shape)
        elif name.startswith("gamma_"):
            q[..., k] = rng.uniform(-1.5, 1.5, shape)
    qd = rng.normal(0.0, 1.5, shape + (chain.dof,))
    qdd = rng.normal(0.0, 5.0, shape + (chain.dof,))
    return q, qd, qdd


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261212)
