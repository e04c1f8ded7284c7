"""The article's experiment (its section 5): the two-link leg and its walking law (9).

Parameters and the law are those of ``docs/conventions.md``. The law is differentiated by hand
below; ``tests/test_article.py`` checks the derivatives against finite differences.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .model import Chain, Link, Section
from .motion.base import Trajectory

__all__ = ["WalkingLaw", "article_chain", "walking_law"]

T_K = 0.36
"""Duration of the single-support phase [s]; the walking period is ``2 * T_K``."""


def article_chain(axial_inertia: float = 0.0) -> Chain:
    """The article's shin and thigh (``docs/conventions.md``).

    Parameters
    ----------
    axial_inertia : float, optional
        Axial moment of inertia given to every section [kg*m^2]; the article's thin
        links have 0, which makes the mass matrix singular (forward simulation needs > 0).
    """
    shin = Section(length=0.15, mass=2.91 / 2, inertia=0.011)
    thigh = Section(length=0.2, mass=8.93 / 2, inertia=0.060)
    chain = Chain((Link(shin, shin, name="shin"), Link(thigh, thigh, name="thigh")), g=9.81)
    return chain.with_axial_inertia(axial_inertia) if axial_inertia else chain


@dataclass(frozen=True)
class WalkingLaw(Trajectory):
    """The article's law (9) for the two-link chain, with exact derivatives.

    With ``w = 2 pi / T`` and ``s(t) = (1 - cos(w t)) pi / 2``::

        alpha_1 = pi/2 + j1 j4 sin(f1 - s)     beta_1 = pi/2 + j1 sin(f1 - s)
        alpha_2 = pi/2 + j2 j4 cos(f2 - s)     beta_2 = pi/2 + j2 cos(f2 - s)
        gamma_1 = j3 cos(w t)                  xi_i   = xi_i* (1 + l sin(w t))

    Parameters are dimensionless except ``period`` [s], ``xi_star`` [m] and the
    phase ``t_end`` [s].
    """

    j1: float = 0.25
    j2: float = 0.25
    j3: float = 0.279
    j4: float = 0.1
    f1: float = math.pi / 2
    f2: float = 0.687
    length_coefficient: float = 0.25
    xi_star: tuple[float, float] = (0.085, 0.077)
    period: float = 2 * T_K
    t_start: float = 0.0
    t_end: float = T_K
    coordinates: tuple[str, ...] = (
        "alpha_1",
        "beta_1",
        "xi_1",
        "gamma_1",
        "alpha_2",
        "beta_2",
        "xi_2",
    )

    def evaluate(self, t: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``q, qd, qdd`` of the article's law at times ``t`` [s], each shape (N, dof)."""
        t = np.asarray(t, dtype=float)
        w = 2 * math.pi / self.period
        cw, sw = np.cos(w * t), np.sin(w * t)
        s = (1 - cw) * math.pi / 2
        sd = math.pi / 2 * w * sw
        sdd = math.pi / 2 * w * w * cw

        def sine(amplitude, phase):  # amplitude * sin(phase - s) and its derivatives
            sn, cs = np.sin(phase - s), np.cos(phase - s)
            return (amplitude * sn, -amplitude * cs * sd, -amplitude * (sn * sd * sd + cs * sdd))

        def cosine(amplitude, phase):  # amplitude * cos(phase - s) and its derivatives
            sn, cs = np.sin(phase - s), np.cos(phase - s)
            return (amplitude * cs, amplitude * sn * sd, amplitude * (-cs * sd * sd + sn * sdd))

        def drive(xi_star):  # xi* (1 + l sin(w t))
            a = xi_star * self.length_coefficient
            return xi_star + a * sw, a * w * cw, -a * w * w * sw

        half_pi = (math.pi / 2, 0.0, 0.0)
        columns = [
            _plus(half_pi, sine(self.j1 * self.j4, self.f1)),  # alpha_1
            _plus(half_pi, sine(self.j1, self.f1)),  # beta_1
            drive(self.xi_star[0]),  # xi_1
            (self.j3 * cw, -self.j3 * w * sw, -self.j3 * w * w * cw),  # gamma_1
            _plus(half_pi, cosine(self.j2 * self.j4, self.f2)),  # alpha_2
            _plus(half_pi, cosine(self.j2, self.f2)),  # beta_2
            drive(self.xi_star[1]),  # xi_2
        ]
        q, qd, qdd = (
            np.stack([np.broadcast_to(col[k], t.shape) for col in columns], axis=-1)
            for k in range(3)
        )
        return q, qd, qdd


def _plus(constant, triple):
    return tuple(c + x for c, x in zip(constant, triple, strict=True))


def walking_law() -> WalkingLaw:
    """The article's law (9) with its parameters (``docs/conventions.md``)."""
    return WalkingLaw()
