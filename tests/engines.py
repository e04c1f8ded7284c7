"""Independent engine models for cross-checks in the tests."""

import math

import numpy as np


def pinocchio_model(pin, chain):
    """An equivalent Pinocchio model built from the links (not from exolink's structure
    or its export code), and the map ``q -> (engine q, sign)`` with
    ``Q = sign * tau_engine``, ``qd_engine = sign * qd``.

    Only for chains without locked coordinates or attachments.
    """
    if chain.locked or any(link.attachments for link in chain.links):
        raise ValueError("pinocchio_model() builds full chains without attachments only")
    model = pin.Model()
    parent = 0
    kinds = []
    for i, link in enumerate(chain.links, start=1):
        joints = ([("rz", chain.links[i - 2].distal.length)] if i > 1 else []) + [
            ("rx", 0.0),
            ("ry", 0.0),
            ("pz", link.proximal.length),
        ]
        for kind, shift in joints:
            jm = {
                "rx": pin.JointModelRX,
                "ry": pin.JointModelRY,
                "rz": pin.JointModelRZ,
                "pz": pin.JointModelPZ,
            }[kind]()
            parent = model.addJoint(
                parent, jm, pin.SE3(np.eye(3), np.array([0.0, 0.0, shift])), f"j{len(kinds)}"
            )
            kinds.append(kind)
            if kind in ("ry", "pz"):
                sec = link.proximal if kind == "ry" else link.distal
                c, m = sec.com_distance, sec.mass
                inertia_c = np.diag(
                    [sec.inertia - m * c * c, sec.inertia - m * c * c, sec.axial_inertia]
                )
                model.appendBodyToJoint(
                    parent, pin.Inertia(m, np.array([0.0, 0.0, c]), inertia_c), pin.SE3.Identity()
                )
    offset = np.array([{"rx": -math.pi / 2, "ry": math.pi / 2}.get(k, 0.0) for k in kinds])
    sign = np.array([-1.0 if k == "ry" else 1.0 for k in kinds])

    def to_pin(q):
        return offset + sign * q, sign

    model.gravity.linear = np.array([0.0, 0.0, -chain.g])
    return model, to_pin


def pinocchio_floating(pin, chain):
    """`pinocchio_model` hung from a free-flyer root (frame 0 = the root joint's frame),
    attachments included; returns the model, ``to_pin(q) -> (joint positions, sign)`` for
    the joints after the root, and ``section_joints``: ``{(link, section): joint id}``.

    Built from the links (not from exolink's structure): an independent model of the
    same chain, for the checks of loads and a moving base.
    """
    if chain.locked:
        raise ValueError("pinocchio_floating() builds full chains only")
    model = pin.Model()
    parent = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "base")
    kinds, section_joints = [], {}
    for i, link in enumerate(chain.links, start=1):
        joints = ([("rz", chain.links[i - 2].distal.length)] if i > 1 else []) + [
            ("rx", 0.0), ("ry", 0.0), ("pz", link.proximal.length)]
        for kind, shift in joints:
            jm = {"rx": pin.JointModelRX, "ry": pin.JointModelRY, "rz": pin.JointModelRZ,
                  "pz": pin.JointModelPZ}[kind]()
            parent = model.addJoint(parent, jm, pin.SE3(np.eye(3), np.array([0.0, 0.0, shift])),
                                    f"j{len(kinds)}")
            kinds.append(kind)
            if kind in ("ry", "pz"):
                part = "proximal" if kind == "ry" else "distal"
                section_joints[(i, 1 if kind == "ry" else 2)] = parent
                sec = link.proximal if kind == "ry" else link.distal
                c, m = sec.com_distance, sec.mass
                inertia_c = np.diag([sec.inertia - m * c * c, sec.inertia - m * c * c,
                                     sec.axial_inertia])
                model.appendBodyToJoint(parent, pin.Inertia(m, np.array([0.0, 0.0, c]), inertia_c),
                                        pin.SE3.Identity())
                for a in link.attachments:
                    if a.section == part:
                        model.appendBodyToJoint(
                            parent, pin.Inertia(a.mass, np.array(a.position, dtype=float),
                                                np.array(a.inertia_matrix())),
                            pin.SE3.Identity())
    offset = np.array([{"rx": -math.pi / 2, "ry": math.pi / 2}.get(k, 0.0) for k in kinds])
    sign = np.array([-1.0 if k == "ry" else 1.0 for k in kinds])

    def to_pin(q):
        return offset + sign * q, sign

    model.gravity.linear = np.array([0.0, 0.0, -chain.g])
    return model, to_pin, section_joints
