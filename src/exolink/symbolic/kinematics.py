"""Symbolic kinematics of a chain: body-frame Jacobians, the up vector, heights.

Built directly from ``docs/conventions.md``: ``R_i = Rz(gamma_{i-1}) Rx(alpha_i - pi/2)
Ry(pi/2 - beta_i)``, the origin of frame ``i`` at ``A_{i-1}``, the drive ``xi_i``
moving the distal section's frame to ``C_i``. Every vector is kept in the frame of
the body it belongs to, so that an entry only depends on the coordinates between a
joint and a body (short expressions, nothing expanded). The numeric kernels of
`exolink.dynamics` are not used here: the two paths check each other.

For every rigid section the result is the pair of Jacobians ``J_omega`` and ``J_v``
(angular velocity and velocity of the frame origin, in the body frame, one 3-vector
per coordinate), the world ``z`` axis in the body frame (``u``) and the height of the
frame origin, plus the body's mass ``m`` [kg], first moment ``h = m c`` [kg*m] and
inertia ``I_o`` about the frame origin [kg*m^2].
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from ..structure import JointKind

__all__ = ["Body", "Joint", "body_kinematics"]

Vec = tuple[sp.Expr, sp.Expr, sp.Expr]
ZERO: Vec = (sp.S.Zero, sp.S.Zero, sp.S.Zero)


@dataclass(frozen=True)
class Joint:
    """One elementary joint of the symbolic kinematics.

    Its `JointKind`, its coordinate value ``q`` (a symbol, or a held number), ``index``
    among the free coordinates (None: locked), ``shift`` along the parent ``z`` before
    it [m] and, for rotations, the cosine and sine of the joint angle ``offset + sign*q``
    as expressions of ``q``, and ``sign``.
    """

    kind: JointKind
    q: sp.Expr
    index: int | None
    shift: sp.Expr
    cos: sp.Expr = sp.S.One
    sin: sp.Expr = sp.S.Zero
    sign: int = 1


@dataclass(frozen=True)
class Body:
    """A rigid section with its kinematics (see the module docstring)."""

    name: str
    mass: sp.Expr
    first_moment: Vec
    inertia: tuple[Vec, Vec, Vec]
    j_omega: dict[int, Vec]
    j_v: dict[int, Vec]
    omega: Vec
    velocity: Vec
    up: Vec
    height: sp.Expr


def _rotate_back(kind: JointKind, c: sp.Expr, s: sp.Expr, v: Vec) -> Vec:
    """``R(theta)^T v`` for the elementary rotation ``kind`` with ``cos = c, sin = s``."""
    x, y, z = v
    if kind is JointKind.RX:
        return (x, c * y + s * z, c * z - s * y)
    if kind is JointKind.RY:
        return (c * x - s * z, y, s * x + c * z)
    return (c * x + s * y, c * y - s * x, z)


def _cross_z(v: Vec, d: sp.Expr) -> Vec:
    """``v x (d e_z)``."""
    return (d * v[1], -d * v[0], sp.S.Zero)


def _add(a: Vec, b: Vec) -> Vec:
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def body_kinematics(joints: list[Joint], bodies: dict[int, list[tuple]],
                    rates: tuple[sp.Symbol, ...]) -> list[Body]:
    """Walk the joints from the support and attach the kinematics to each body.

    Parameters
    ----------
    joints : list of Joint
        The elementary joints in chain order.
    bodies : dict
        Joint position -> list of ``(name, mass, first_moment, inertia)`` of the bodies
        fixed in that joint's child frame.
    rates : tuple of sympy.Symbol
        The velocity symbol of each free coordinate; the body velocities ``omega`` and
        ``velocity`` are built from them recursively (compact), the Jacobians apart.
    """
    j_omega: dict[int, Vec] = {}
    j_v: dict[int, Vec] = {}
    omega: Vec = ZERO
    vel: Vec = ZERO
    up: Vec = (sp.S.Zero, sp.S.Zero, sp.S.One)
    height = sp.S.Zero
    out = []
    for pos, joint in enumerate(joints):
        d = joint.shift
        if d != 0:
            j_v = {k: _add(v, _cross_z(j_omega[k], d)) for k, v in j_v.items()}
            height = height + d * up[2]
            vel = _add(vel, _cross_z(omega, d))
        if joint.kind.prismatic:
            if joint.index is not None:
                j_v[joint.index] = (sp.S.Zero, sp.S.Zero, sp.S.One)
                j_omega[joint.index] = ZERO
                vel = (vel[0], vel[1], vel[2] + rates[joint.index])
        else:
            c, s = joint.cos, joint.sin
            j_omega = {k: _rotate_back(joint.kind, c, s, w) for k, w in j_omega.items()}
            j_v = {k: _rotate_back(joint.kind, c, s, v) for k, v in j_v.items()}
            up = _rotate_back(joint.kind, c, s, up)
            omega = _rotate_back(joint.kind, c, s, omega)
            vel = _rotate_back(joint.kind, c, s, vel)
            if joint.index is not None:
                axis = [sp.S.Zero] * 3
                axis[joint.kind.axis] = sp.Integer(joint.sign)
                j_omega[joint.index] = tuple(axis)
                j_v[joint.index] = ZERO
                k = joint.kind.axis
                omega = tuple(w + joint.sign * rates[joint.index] if i == k else w
                              for i, w in enumerate(omega))
        for name, mass, first_moment, inertia in bodies.get(pos, ()):
            out.append(Body(name, mass, first_moment, inertia, dict(j_omega), dict(j_v),
                            omega, vel, up, height))
    return out
