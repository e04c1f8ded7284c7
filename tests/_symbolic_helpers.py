"""Shared helpers of the symbolic tests: random chains and derivations cached per session."""

from __future__ import annotations

from functools import cache

import numpy as np

from exolink import Chain, Link, Section
from exolink.symbolic import derive


def random_chain(n: int, seed: int) -> Chain:
    """A chain of ``n`` links with distinct, off-centre, axially stiff sections."""
    rng = np.random.default_rng(seed)
    links = []
    for _ in range(n):
        sections = []
        for _ in range(2):
            length = rng.uniform(0.1, 0.4)
            mass = rng.uniform(0.5, 5.0)
            com = rng.uniform(0.2, 0.8) * length
            transverse = rng.uniform(1e-3, 5e-2)  # about the centre of mass
            sections.append(Section(length, mass, mass * com**2 + transverse,
                                    rng.uniform(0.05, 1.9) * transverse, com))
        links.append(Link(*sections))
    return Chain(links, g=9.81)


def random_states(dof: int, seed: int, samples: int = 6):
    rng = np.random.default_rng(seed)
    q = rng.uniform(-2.0, 2.0, (samples, dof))
    q[:, 2::4] = rng.uniform(0.0, 0.2, (samples, len(range(2, dof, 4))))  # xi >= 0
    return q, rng.normal(size=(samples, dof)), rng.normal(size=(samples, dof))


@cache
def symbolic(n: int):
    """``derive(n)`` without simplification or disk cache, once per test session."""
    return derive(n, simplify=False, cache=False, progress=False)


@cache
def simplified(n: int):
    """``derive(n, simplify=True)`` without the disk cache, once per test session."""
    return derive(n, simplify=True, cache=False, progress=False)


@cache
def numeric(n: int, seed: int, form: str = "lagrange"):
    chain = random_chain(n, seed)
    return chain, symbolic(n).numeric(chain, form=form)
