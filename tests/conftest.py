"""Shared fixtures: seeded random chains and states."""

from __future__ import annotations

import numpy as np
import pytest

from exolink import Chain, Link, Section


def random_section(rng: np.random.Generator, *, axial: bool, midpoint: bool = False) -> Section:
    length = rng.uniform(0.05, 0.4)
    mass = rng.uniform(0.3, 5.0)
    com = length / 2 if midpoint else rng.uniform(0.1, 0.9) * length
    transverse = rng.uniform(0.001, 0.05)  # about the centre of mass
    inertia = mass * com**2 + transverse
    return Section(length=length, mass=mass, inertia=inertia,
                   axial_inertia=rng.uniform(0.05, 1.9) * transverse if axial else 0.0,
                   com=None if midpoint else com)


def random_chain(rng: np.random.Generator, n: int, *, axial: bool = True,
                 midpoint: bool = False) -> Chain:
    """A chain of ``n`` links with random sections (seeded by the caller)."""
    return Chain(tuple(Link(random_section(rng, axial=axial, midpoint=midpoint),
                            random_section(rng, axial=axial, midpoint=midpoint))
                       for _ in range(n)))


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
