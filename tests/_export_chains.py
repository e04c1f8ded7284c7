"""Seeded random chains for the export tests: every hinge and link variant."""

from __future__ import annotations

import numpy as np

from exolink import Attachment, Chain, Link, Section


def random_section(rng: np.random.Generator, axial: bool) -> Section:
    """A section with its centre of mass off the midpoint."""
    length = rng.uniform(0.1, 0.4)
    mass = rng.uniform(0.3, 6.0)
    com = length * rng.choice([rng.uniform(0.1, 0.4), rng.uniform(0.6, 0.9)])
    transverse = rng.uniform(1e-3, 0.05)  # about the centre of mass
    # a physical body has J <= 2 * transverse (triangle inequality of principal moments)
    axial_inertia = rng.uniform(0.05, 1.9) * transverse if axial else 0.0
    return Section(length, mass, mass * com**2 + transverse, axial_inertia, com=com)


def random_attachment(rng: np.random.Generator, section: str) -> Attachment:
    """A body off the link axis with a full (non-diagonal) inertia tensor."""
    moments = np.sort(rng.uniform(1e-3, 0.02, 3))
    moments[2] = min(moments[2], 0.99 * (moments[0] + moments[1]))
    a, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    t = a @ np.diag(moments) @ a.T
    six = (t[0, 0], t[1, 1], t[2, 2], t[0, 1], t[0, 2], t[1, 2])
    return Attachment(section, rng.uniform(0.2, 3.0), tuple(rng.uniform(-0.05, 0.15, 3)), six,
                      name=f"payload {section}")


def random_chain(seed: int, n: int, *, axial: bool = False, hinges=None, fixed=(),
                 attachments=(), g: float = 9.81) -> Chain:
    """A chain of ``n`` random links.

    ``hinges``: per link (None: default), ``fixed``: 1-based links with a fixed drive
    length, ``attachments``: 1-based links that carry a payload on both sections.
    """
    rng = np.random.default_rng(seed)
    links = []
    for i in range(1, n + 1):
        extra = ()
        if i in attachments:
            extra = (random_attachment(rng, "proximal"), random_attachment(rng, "distal"))
        links.append(Link(
            random_section(rng, axial), random_section(rng, axial), name=f"link{i}",
            hinge=None if hinges is None else hinges[i - 1],
            fixed_xi=float(rng.uniform(0.0, 0.2)) if i in fixed else None,
            attachments=extra,
        ))
    return Chain(tuple(links), g=g)
