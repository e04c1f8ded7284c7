"""A chain compiled into a serial list of elementary joints and rigid bodies.

Every coordinate of the full model (``Chain.all_coordinates``) is one elementary
joint, in the same order: a rotation about one axis of the parent frame (``x`` for
``alpha_i``, ``y`` for ``beta_i``, ``z`` for ``gamma_{i-1}``) or a translation along
the link (``xi_i``). With ``R_i = Rz(gamma_{i-1}) Rx(alpha_i - pi/2) Ry(pi/2 - beta_i)``
(``docs/conventions.md``) the joint angles are

    gamma: +gamma,   alpha: alpha - pi/2,   beta: pi/2 - beta,

so the beta joint turns about ``-y``. Before its rotation, a joint may shift the
origin along the parent's ``z`` axis: the ``gamma_{i-1}`` joint of link ``i`` sits at
``A_{i-1}``, a distance ``l_{i-1,2}`` beyond ``C_{i-1}``; the ``xi_i`` joint moves the
origin from ``A_{i-1}`` to ``C_i`` by ``l_i1 + xi_i``.

Each rigid section is a body fixed in the child frame of a joint: section ``i1`` in
the frame after ``beta_i`` (origin ``A_{i-1}``), section ``i2`` in the frame after
``xi_i`` (origin ``C_i``). A body is stored as its mass ``m`` [kg], first moment
``h = m c`` [kg*m] and inertia ``I_o`` about the frame origin [kg*m^2], attachments
included. Locked coordinates stay in the list with a held value, so that a variant
is the full chain with those coordinates held, exactly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .model import Chain

__all__ = ["JointKind", "Mode", "Structure", "compile_chain"]


class JointKind(IntEnum):
    """The kind of an elementary joint; the values are the codes the compiled kernels use.

    ``RX``, ``RY``, ``RZ``: a rotation about the ``x``, ``y`` or ``z`` axis of the parent
    frame; ``PZ``: a translation along its ``z`` axis.
    """

    RX = 0
    RY = 1
    RZ = 2
    PZ = 3

    @property
    def prismatic(self) -> bool:
        """True for the translation ``PZ``."""
        return self is JointKind.PZ

    @property
    def axis(self) -> int:
        """The index of the joint's axis (0: x, 1: y, 2: z; ``PZ``: 2)."""
        return 2 if self is JointKind.PZ else int(self)

    @property
    def unit(self) -> tuple[float, float, float]:
        """The joint's axis as a unit vector in the parent frame (dimensionless)."""
        e = [0.0, 0.0, 0.0]
        e[self.axis] = 1.0
        return (e[0], e[1], e[2])

    @property
    def plane(self) -> tuple[int, int]:
        """The two components a rotation about `axis` mixes, ``(i, j)`` in cyclic order."""
        return (self.axis + 1) % 3, (self.axis + 2) % 3


class Mode(IntEnum):
    """What inverse dynamics computes (shared with the compiled kernels).

    ``FULL``: ``Q = M(q) qdd + h(q, qd)``; ``BIAS``: ``h(q, qd)`` (``qdd = 0``);
    ``GRAVITY``: the gravity forces (``qd = qdd = 0``).
    """

    FULL = 0
    BIAS = 1
    GRAVITY = 2


@dataclass(frozen=True, eq=False)
class Structure:
    """The compiled chain (arrays over the ``4n - 1`` elementary joints).

    Attributes
    ----------
    kinds : tuple of JointKind
        ``RX``, ``RY``, ``RZ`` (revolute) or ``PZ`` (prismatic), per joint.
    shift : ndarray, shape (J,)
        Constant shift of the origin along the parent's ``z`` before the joint [m]
        (for ``PZ``: the constant part of the translation, ``l_i1``).
    sign, offset : ndarray, shape (J,)
        Joint angle ``offset + sign * q`` [rad] (for ``PZ``: sign 1, offset 0).
    held : ndarray, shape (J,)
        The value of each coordinate when locked (NaN when free) [rad, m].
    free : ndarray of int, shape (dof,)
        The joint index of each free coordinate.
    body : tuple of (int or None)
        The body fixed in each joint's child frame.
    mass, first_moment, inertia : ndarray, shapes (B,), (B, 3), (B, 3, 3)
        Body mass [kg], ``m c`` [kg*m] and inertia about the frame origin [kg*m^2].
    body_names : tuple of str
        ``"link 1 proximal"``, ... per body.
    section_lengths : ndarray, shape (n, 2)
        ``l_i1, l_i2`` [m].

    The arrays are read-only: the compiled kernels keep a packed copy per chain, which
    a write would silently leave behind.
    """

    kinds: tuple[JointKind, ...]
    shift: np.ndarray
    sign: np.ndarray
    offset: np.ndarray
    held: np.ndarray
    free: np.ndarray
    body: tuple[int | None, ...]
    mass: np.ndarray
    first_moment: np.ndarray
    inertia: np.ndarray
    body_names: tuple[str, ...]
    section_lengths: np.ndarray

    @property
    def n_joints(self) -> int:
        """The number of elementary joints, locked ones included (a count)."""
        return len(self.kinds)

    def full(self, q: np.ndarray, *, velocity: bool = False) -> np.ndarray:
        """Free coordinates ``(N, dof)`` -> all joints ``(N, J)``, locked ones held.

        With ``velocity=True`` the locked entries are 0 (held coordinates do not move).
        """
        out = np.empty(q.shape[:-1] + (self.n_joints,))
        out[...] = 0.0 if velocity else np.nan_to_num(self.held)
        out[..., self.free] = q
        return out


def _section_body(section, attachments) -> tuple[float, np.ndarray, np.ndarray]:
    m = section.mass
    c = section.com_distance
    h = np.array([0.0, 0.0, m * c])
    inertia = np.diag([section.inertia, section.inertia, section.axial_inertia])
    for a in attachments:
        p = np.asarray(a.position, dtype=float)
        m += a.mass
        h = h + a.mass * p
        inertia = (
            inertia + np.asarray(a.inertia_matrix()) + a.mass * (p @ p * np.eye(3) - np.outer(p, p))
        )
    return m, h, inertia


def compile_chain(chain: Chain) -> Structure:
    """Compile a `exolink.Chain` into a `Structure`."""
    kinds: list[JointKind] = []
    shift: list[float] = []
    sign: list[float] = []
    offset: list[float] = []
    body: list[int | None] = []
    masses: list[float] = []
    moments: list[np.ndarray] = []
    inertias: list[np.ndarray] = []
    names: list[str] = []
    lengths: list[tuple[float, float]] = []
    locked = chain.locked
    held = [locked.get(c, math.nan) for c in chain.all_coordinates]
    for i, link in enumerate(chain.links, start=1):
        prior = chain.links[i - 2].distal.length if i > 1 else 0.0
        label = f"link {i}" + (f" ({link.name})" if link.name else "")
        if i > 1:
            kinds.append(JointKind.RZ)
            shift.append(prior)
            sign.append(1.0)
            offset.append(0.0)
            body.append(None)
        kinds += [JointKind.RX, JointKind.RY, JointKind.PZ]
        shift += [0.0, 0.0, link.proximal.length]
        sign += [1.0, -1.0, 1.0]
        offset += [-math.pi / 2, math.pi / 2, 0.0]
        for part, section in (("proximal", link.proximal), ("distal", link.distal)):
            m, h, inertia = _section_body(
                section, [a for a in link.attachments if a.section == part]
            )
            masses.append(m)
            moments.append(h)
            inertias.append(inertia)
            names.append(f"{label} {part}")
        body += [None, len(masses) - 2, len(masses) - 1]
        lengths.append((link.proximal.length, link.distal.length))
    held_arr = np.array(held)
    arrays = {
        "shift": np.array(shift),
        "sign": np.array(sign),
        "offset": np.array(offset),
        "held": held_arr,
        "free": np.flatnonzero(np.isnan(held_arr)),
        "mass": np.array(masses),
        "first_moment": np.array(moments),
        "inertia": np.array(inertias),
        "section_lengths": np.array(lengths),
    }
    for a in arrays.values():
        a.setflags(write=False)
    return Structure(kinds=tuple(kinds), body=tuple(body), body_names=tuple(names), **arrays)
