"""Pinocchio and MuJoCo models equivalent to an exolink chain, and the state maps.

Both are built from ``chain.structure`` (one elementary joint per entry of
``chain.all_coordinates``): an exolink joint angle is ``offset + sign * q`` and a
prismatic joint moves by ``q``, so a baseline's joint position is ``offset + sign * q``
(``q`` for prismatic joints), its rates are ``sign * qd``, ``sign * qdd``, and its
generalized forces times ``sign`` are exolink's. The chains benchmarked here have no
locked coordinates (every joint is free).
"""

from __future__ import annotations

import numpy as np

from exolink.structure import JointKind


def state_map(chain) -> tuple[np.ndarray, np.ndarray]:
    """``(offset, sign)`` per joint, shape (J,) each: baseline ``x = offset + sign * q``."""
    st = chain.structure
    if len(st.free) != st.n_joints:
        raise ValueError("the benchmark maps only chains without locked coordinates")
    prismatic = np.array([k.prismatic for k in st.kinds])
    return np.where(prismatic, 0.0, st.offset), np.where(prismatic, 1.0, st.sign)


def _body_at_com(st, b: int) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass [kg], centre of mass [m] and inertia about it [kg*m^2] of body ``b``."""
    m = st.mass[b]
    c = st.first_moment[b] / m
    return m, c, st.inertia[b] - m * (c @ c * np.eye(3) - np.outer(c, c))


def pinocchio_model(chain, free_flyer: bool = False):
    """A `pinocchio.Model` of the chain: one RX/RY/RZ/PZ joint per elementary joint,
    after a free-flyer root joint (frame 0) if ``free_flyer``."""
    import pinocchio as pin

    st = chain.structure
    model = pin.Model()
    joint = {JointKind.RX: pin.JointModelRX, JointKind.RY: pin.JointModelRY,
             JointKind.RZ: pin.JointModelRZ, JointKind.PZ: pin.JointModelPZ}
    parent = 0
    if free_flyer:
        parent = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "base")
    for j, kind in enumerate(st.kinds):
        place = pin.SE3(np.eye(3), np.array([0.0, 0.0, st.shift[j]]))
        parent = model.addJoint(parent, joint[kind](), place, f"j{j}")
        b = st.body[j]
        if b is not None:
            m, c, inertia = _body_at_com(st, b)
            model.appendBodyToJoint(parent, pin.Inertia(m, c, inertia), pin.SE3.Identity())
    model.gravity.linear = np.array([0.0, 0.0, -chain.g])
    return model


def mujoco_model(chain):
    """A `mujoco.MjModel` of the chain.

    The joints between two bodies sit in one MuJoCo body, in order (MuJoCo composes a
    body's joints in the already-rotated frame, as a serial chain does); the body's
    ``pos`` is the joint's shift along the parent's ``z``. Bodies need a positive
    definite inertia, so a chain with thin sections (axial inertia 0) is refused.
    """
    import mujoco

    st = chain.structure
    axis = {k: " ".join(str(int(x)) for x in k.unit) for k in JointKind}
    lines, depth, pending, shift = [], 0, [], 0.0
    for j in range(st.n_joints):
        if pending and st.shift[j] != 0.0:
            raise ValueError("a shifted joint inside a MuJoCo body is not mapped")
        if not pending:
            shift = st.shift[j]  # a slide joint's constant part is its body's pos
        pending.append(j)
        b = st.body[j]
        if b is None:
            continue
        lines.append("  " * depth + f'<body name="b{j}" pos="0 0 {float(shift)!r}">')
        for k in pending:
            kk = st.kinds[k]
            typ = "slide" if kk.prismatic else "hinge"
            lines.append("  " * depth + f'  <joint name="j{k}" type="{typ}" axis="{axis[kk]}"/>')
        m, c, inertia = _body_at_com(st, b)
        if np.linalg.eigvalsh(inertia).min() <= 0:
            raise ValueError("MuJoCo needs positive definite body inertias (axial inertia > 0)")
        full = " ".join(repr(float(x)) for x in (inertia[0, 0], inertia[1, 1], inertia[2, 2],
                                                  inertia[0, 1], inertia[0, 2], inertia[1, 2]))
        pos = " ".join(repr(float(x)) for x in c)
        lines.append("  " * depth + f'  <inertial mass="{float(m)!r}" pos="{pos}"'
                     f' fullinertia="{full}"/>')
        depth += 1
        pending = []
    lines += ["  " * d + "</body>" for d in range(depth - 1, -1, -1)]
    xml = (f'<mujoco><option gravity="0 0 {-float(chain.g)!r}"/><worldbody>\n'
           + "\n".join(lines) + "\n</worldbody></mujoco>")
    return mujoco.MjModel.from_xml_string(xml)
