"""Example chains shared by the tests, the benchmarks and the documentation.

In the manner of ``sympy.physics.mechanics.models``: each function returns a ready,
valid `Chain`. The fixed examples are built from the article's shin and thigh
(`exolink.article`); `random` draws seeded chains of any length with the variants
switched on (hinge kinds, fixed links, attachments, axial inertia). Units are SI:
lengths [m], masses [kg], moments of inertia [kg*m^2], gravity [m/s^2].

Examples
--------
>>> from exolink import examples
>>> examples.article().coordinates
('alpha_1', 'beta_1', 'xi_1', 'gamma_1', 'alpha_2', 'beta_2', 'xi_2')
>>> examples.long(4).dof  # the third link's drive is fixed
11
>>> chain = examples.random(1, 4, variants=("axial", "hinges", "fixed", "attachments"))
>>> " ".join(chain.coordinates)
'alpha_1 beta_1 xi_1 beta_2 alpha_3 beta_3 xi_3 gamma_3 alpha_4 beta_4 xi_4'
>>> sorted(chain.locked)
['alpha_2', 'gamma_1', 'gamma_2', 'xi_2']
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Sequence
from enum import StrEnum

import numpy as np

from . import Attachment, Chain, Hinge, Link, Section
from .article import article_chain
from .errors import ArgumentError

__all__ = [
    "Variant",
    "article",
    "attachments",
    "fixed_length",
    "long",
    "random",
    "random_attachment",
    "random_section",
    "sagittal",
    "shin",
    "thigh",
]


def article(axial_inertia: float = 0.0) -> Chain:
    """The article's two-link leg (`exolink.article.article_chain`).

    Parameters
    ----------
    axial_inertia : float, optional
        Axial moment of inertia of every section [kg*m^2]; 0 (the article's thin links)
        makes the mass matrix singular.
    """
    return article_chain(axial_inertia)


def shin(axial_inertia: float = 0.0) -> Section:
    """The article's shin section: 0.15 m, 1.455 kg, 0.011 kg*m^2 about its proximal end.

    Parameters
    ----------
    axial_inertia : float, optional
        Its axial moment of inertia [kg*m^2].
    """
    return article_chain(axial_inertia).links[0].proximal


def thigh(axial_inertia: float = 0.0) -> Section:
    """The article's thigh section with its centre of mass moved off the midpoint.

    The section is 0.2 m long, 4.465 kg, 0.06 kg*m^2; its centre of mass is 0.08 m from
    its proximal end.

    Parameters
    ----------
    axial_inertia : float, optional
        Its axial moment of inertia [kg*m^2].
    """
    return dataclasses.replace(article_chain(axial_inertia).links[1].proximal, com=0.08)


def _payload() -> Attachment:
    """A 2 kg body off the link axis with a full inertia tensor, on a distal section."""
    return Attachment("distal", 2.0, position=(0.03, -0.02, 0.1),
                      inertia=(0.02, 0.025, 0.015, 0.002, -0.001, 0.003), name="payload")


def sagittal(g: float = 9.81) -> Chain:
    """Two links with sagittal (planar) hinges: coordinates ``beta_1, xi_1, beta_2, xi_2``.

    Parameters
    ----------
    g : float, optional
        Gravity [m/s^2].
    """
    return Chain((Link(shin(), thigh(), hinge=Hinge.SAGITTAL),
                  Link(thigh(), shin(), hinge=Hinge.SAGITTAL)), g=g)


def fixed_length(xi: float = 0.1, g: float = 9.81) -> Chain:
    """Two links, the first of fixed length (``xi_1`` locked), the second variable.

    Parameters
    ----------
    xi : float, optional
        The locked drive length ``xi_1`` [m], >= 0.
    g : float, optional
        Gravity [m/s^2].
    """
    return Chain((Link(shin(), thigh(), fixed_xi=xi), Link(thigh(), shin())), g=g)


def attachments(g: float = 9.81) -> Chain:
    """Two links carrying attachments.

    A 2 kg payload with a full inertia tensor on the first link's distal section, a
    0.5 kg point mass on the second link's proximal one (whose hinge is universal); the
    first shin has axial inertia 0.002 kg*m^2.

    Parameters
    ----------
    g : float, optional
        Gravity [m/s^2].
    """
    return Chain((Link(shin(0.002), thigh(), attachments=(_payload(),)),
                  Link(thigh(), shin(), hinge=Hinge.UNIVERSAL,
                       attachments=(Attachment("proximal", 0.5, (0.0, 0.01, 0.05)),))), g=g)


def long(n: int, axial_inertia: float = 0.0, *, mixed: bool = True) -> Chain:
    """A chain of ``n`` links.

    Parameters
    ----------
    n : int
        Number of links, >= 1.
    axial_inertia : float, optional
        Axial moment of inertia of every section [kg*m^2].
    mixed : bool, optional
        True: `thigh`/`shin` links with every variant mixed in, cycling with the link
        index ``i = 0, 1, ...``: hinges default, sagittal, universal, default
        (``i % 4``); a drive fixed at 0.07 m where ``i % 3 == 2``; the 2 kg payload
        where ``i % 5 == 1``. False: the article's shin and thigh links alternating,
        default hinges, every link variable (``4 n - 1`` coordinates).
    """
    if not mixed:
        base = article_chain(axial_inertia).links
        return Chain(tuple(Link(base[i % 2].proximal, base[i % 2].distal) for i in range(n)))
    j = axial_inertia
    links = []
    for i in range(n):
        hinge = (None, Hinge.SAGITTAL, Hinge.UNIVERSAL, None)[i % 4]
        links.append(Link(shin(j) if i % 2 else thigh(j), thigh(j) if i % 2 else shin(j),
                          hinge=hinge, fixed_xi=0.07 if i % 3 == 2 else None,
                          attachments=(_payload(),) if i % 5 == 1 else ()))
    return Chain(tuple(links), g=9.81)


class Variant(StrEnum):
    """What `random` switches on.

    ``AXIAL``: sections with axial inertia (between 0.05 and 1.9 times their transverse
    moment, so that each is a physical body). ``MIDPOINT``: centres of mass at the
    sections' midpoints. ``HINGES``: link ``i`` (from 1) gets the hinge default,
    sagittal, universal, spherical for ``(i - 1) % 4 = 0, 1, 2, 3``. ``FIXED``: links
    with ``i % 3 == 2`` have a fixed drive length. ``ATTACHMENTS``: odd links carry a
    random payload on both sections. The last three give the default placement;
    `random`'s keywords place them explicitly.
    """

    AXIAL = "axial"
    MIDPOINT = "midpoint"
    HINGES = "hinges"
    FIXED = "fixed"
    ATTACHMENTS = "attachments"


_HINGE_CYCLE = (None, Hinge.SAGITTAL, Hinge.UNIVERSAL, Hinge.SPHERICAL)


def random_section(rng: np.random.Generator, *, axial: bool = True,
                   midpoint: bool = False) -> Section:
    """A random physical section.

    Length uniform in [0.05, 0.4] m, mass in [0.3, 5] kg, centre of mass at 0.1 to 0.9
    of the length (or the midpoint), transverse moment about it in [0.001, 0.05]
    kg*m^2, axial moment 0.05 to 1.9 times that (or 0).

    Parameters
    ----------
    rng : numpy.random.Generator
        The source of the draws (length, mass, centre of mass, transverse and axial
        moments, in this order).
    axial : bool, optional
        Whether the section has axial inertia.
    midpoint : bool, optional
        Whether its centre of mass is at its midpoint (``com=None``).
    """
    length = rng.uniform(0.05, 0.4)
    mass = rng.uniform(0.3, 5.0)
    com = length / 2 if midpoint else rng.uniform(0.1, 0.9) * length
    transverse = rng.uniform(0.001, 0.05)  # about the centre of mass
    return Section(length=length, mass=mass, inertia=mass * com**2 + transverse,
                   axial_inertia=rng.uniform(0.05, 1.9) * transverse if axial else 0.0,
                   com=None if midpoint else com)


def random_attachment(rng: np.random.Generator, part: str) -> Attachment:
    """A random body off the link axis with a full (non-diagonal) inertia tensor.

    Principal moments in [0.001, 0.02] kg*m^2 (the largest below the sum of the other
    two), rotated by a random orthogonal matrix; mass in [0.2, 3] kg; centre of mass
    with coordinates in [-0.05, 0.15] m.

    Parameters
    ----------
    rng : numpy.random.Generator
        The source of the draws.
    part : {"proximal", "distal"}
        The section it is fixed to; also its name, ``"payload <part>"``.
    """
    moments = np.sort(rng.uniform(1e-3, 0.02, 3))
    moments[2] = min(moments[2], 0.99 * (moments[0] + moments[1]))
    a, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    t = a @ np.diag(moments) @ a.T
    six = (t[0, 0], t[1, 1], t[2, 2], t[0, 1], t[0, 2], t[1, 2])
    return Attachment(part, rng.uniform(0.2, 3.0), tuple(rng.uniform(-0.05, 0.15, 3)), six,
                      name=f"payload {part}")


def random(seed: int | np.random.Generator, n: int,
           variants: Iterable[Variant | str] = (), *,
           hinges: Sequence[Hinge | str | None] | None = None,
           fixed: Iterable[int] | None = None, attachments: Iterable[int] | None = None,
           g: float = 9.81) -> Chain:
    """A seeded random chain of ``n`` links with the given variants.

    Per link, in order, it draws the proximal and the distal section (`random_section`),
    then the fixed drive length (uniform in [0, 0.2] m) if the link is fixed, then a
    proximal and a distal payload (`random_attachment`) if it carries them. The same
    seed and arguments give the same chain.

    Parameters
    ----------
    seed : int or numpy.random.Generator
        A seed, or a generator to draw from (which then advances).
    n : int
        Number of links, >= 1.
    variants : iterable of Variant or str, optional
        What to switch on (see `Variant`); default: nothing (thin sections, default
        hinges, variable links, no attachments).
    hinges : sequence of n Hinge, str or None, optional
        The hinge of each link (None: the default kind); overrides ``"hinges"``.
    fixed : iterable of int, optional
        The links (from 1) with a fixed drive length; overrides ``"fixed"``.
    attachments : iterable of int, optional
        The links (from 1) that carry payloads; overrides ``"attachments"``.
    g : float, optional
        Gravity [m/s^2].

    Raises
    ------
    ArgumentError
        For an unknown variant or ``hinges`` of the wrong length.
    """
    known = {v.value for v in Variant}
    wanted = {str(v) for v in variants}
    if wanted - known:
        raise ArgumentError(f"unknown variants {sorted(wanted - known)} "
                         f"(known: {', '.join(sorted(known))})")
    if hinges is not None and len(hinges) != n:
        raise ArgumentError(f"hinges has {len(hinges)} entries for {n} links")
    if hinges is None:
        hinges = [_HINGE_CYCLE[(i - 1) % 4] if Variant.HINGES in wanted else None
                  for i in range(1, n + 1)]
    fixed = set(fixed) if fixed is not None else (
        {i for i in range(1, n + 1) if i % 3 == 2} if Variant.FIXED in wanted else set())
    attachments = set(attachments) if attachments is not None else (
        {i for i in range(1, n + 1) if i % 2} if Variant.ATTACHMENTS in wanted else set())
    rng = np.random.default_rng(seed)
    axial, midpoint = Variant.AXIAL in wanted, Variant.MIDPOINT in wanted
    links = []
    for i in range(1, n + 1):
        proximal = random_section(rng, axial=axial, midpoint=midpoint)
        distal = random_section(rng, axial=axial, midpoint=midpoint)
        xi = float(rng.uniform(0.0, 0.2)) if i in fixed else None
        extra = ((random_attachment(rng, "proximal"), random_attachment(rng, "distal"))
                 if i in attachments else ())
        links.append(Link(proximal, distal, hinge=hinges[i - 1], fixed_xi=xi,
                          attachments=extra))
    return Chain(tuple(links), g=g)
