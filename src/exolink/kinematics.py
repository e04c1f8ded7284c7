"""Batched kinematics: elementary rotations, frame poses and the points of a chain.

Arrays of vectors have the components on the last axis; leading axes are samples.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .checks import state_array
from .structure import JointKind, Structure

if TYPE_CHECKING:
    from .model import Chain

__all__ = ["frame_poses", "points", "rotate", "rotate_back"]

def rotate(k: int, c: np.ndarray, s: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``R_k(theta) @ v`` for an elementary rotation about axis ``k``.

    Parameters
    ----------
    k : int
        Axis index (0: x, 1: y, 2: z).
    c, s : ndarray, shape (N,)
        ``cos(theta)``, ``sin(theta)``.
    v : ndarray, shape (N, 3) or (N, M, 3)
        Vectors (components on the last axis).
    """
    i, j = JointKind(k).plane
    if v.ndim == 3:
        c, s = c[:, None], s[:, None]
    out = v.copy()
    out[..., i] = c * v[..., i] - s * v[..., j]
    out[..., j] = s * v[..., i] + c * v[..., j]
    return out


def rotate_back(k: int, c: np.ndarray, s: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``R_k(theta).T @ v`` (see `rotate`)."""
    return rotate(k, c, -s, v)


def joint_angles(st: Structure, q_full: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cosines and sines of every joint angle, shape (N, J) each (prismatic: 1, 0)."""
    theta = st.offset + st.sign * q_full
    prismatic = np.array([k.prismatic for k in st.kinds])
    theta[:, prismatic] = 0.0
    return np.cos(theta), np.sin(theta)


def joint_shift(st: Structure, q_full: np.ndarray, j: int) -> np.ndarray | float:
    """The shift of joint ``j``'s origin along its parent's ``z`` [m], shape (N,) or scalar."""
    if st.kinds[j].prismatic:
        return st.shift[j] + q_full[:, j]
    return st.shift[j]


def world_frames(st: Structure, q_full: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World orientation and origin of every joint's child frame.

    Returns
    -------
    W : ndarray, shape (N, J, 3, 3)
        Rotation from the frame to the world.
    r : ndarray, shape (N, J, 3)
        The frame origin in the world [m].
    """
    n = q_full.shape[0]
    c, s = joint_angles(st, q_full)
    W = np.empty((n, st.n_joints, 3, 3))
    r = np.empty((n, st.n_joints, 3))
    W_p = np.broadcast_to(np.eye(3), (n, 3, 3))
    r_p = np.zeros((n, 3))
    for j, kind in enumerate(st.kinds):
        d = joint_shift(st, q_full, j)
        r_p = r_p + np.asarray(d)[..., None] * W_p[:, :, 2]
        if not kind.prismatic:
            # W_c = W_p R: rotate each row of W_p by R^T.
            W_p = rotate_back(kind.axis, c[:, j], s[:, j], W_p)
        W[:, j], r[:, j] = W_p, r_p
    return W, r


def frame_poses(chain: Chain, *, q: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """World orientation and origin of every elementary joint frame of a chain.

    Parameters
    ----------
    chain : Chain
    q : array_like, shape (..., dof)
        Generalized coordinates [rad, m].

    Returns
    -------
    W : ndarray, shape (..., 4n-1, 3, 3)
        Rotation from each joint's child frame to the world.
    r : ndarray, shape (..., 4n-1, 3)
        Its origin in the world [m].
    """
    q, lead = state_array(chain, "q", q)
    W, r = world_frames(chain.structure, chain.structure.full(q))
    return W.reshape(lead + W.shape[1:]), r.reshape(lead + r.shape[1:])


def points(chain: Chain, *, q: ArrayLike) -> dict[str, np.ndarray]:
    """World positions of the chain's named points, for drawing.

    Parameters
    ----------
    chain : Chain
    q : array_like, shape (..., dof)
        Generalized coordinates [rad, m], as in `frame_poses`.

    Returns
    -------
    dict of str to ndarray, each of shape (..., 3) [m]
        ``A_0 .. A_n`` (hinges), ``B_i`` and ``C_i`` (ends of the drive section
        ``i``), ``G_i1`` and ``G_i2`` (centres of mass of the sections, attachments
        not included), and ``P_i_k`` (the centre of mass of the ``k``-th attachment
        of link ``i``, both 1-based).
    """
    q, lead = state_array(chain, "q", q)
    st = chain.structure
    W, r = world_frames(st, st.full(q))
    out = {"A_0": np.zeros((q.shape[0], 3))}
    j = 0
    for i, link in enumerate(chain.links, start=1):
        j_beta = j + (1 if i == 1 else 2)  # the frame of section i1 (origin A_{i-1})
        j_xi = j_beta + 1  # the frame of section i2 (origin C_i)
        z = W[:, j_beta, :, 2]
        origin = r[:, j_beta]
        out[f"B_{i}"] = origin + link.proximal.length * z
        out[f"C_{i}"] = r[:, j_xi]
        out[f"A_{i}"] = r[:, j_xi] + link.distal.length * z
        out[f"G_{i}1"] = origin + link.proximal.com_distance * z
        out[f"G_{i}2"] = r[:, j_xi] + link.distal.com_distance * z
        for k, a in enumerate(link.attachments, start=1):
            frame = j_beta if a.section == "proximal" else j_xi
            out[f"P_{i}_{k}"] = r[:, frame] + W[:, frame] @ np.asarray(a.position, dtype=float)
        j = j_xi + 1
    order = ["A_0"] + [f"{p}_{i}" for i in range(1, chain.n_links + 1) for p in ("B", "C", "A")]
    order += [f"G_{i}{k}" for i in range(1, chain.n_links + 1) for k in (1, 2)]
    order += [name for name in out if name.startswith("P_")]
    return {name: out[name].reshape(lead + (3,)) for name in order}
