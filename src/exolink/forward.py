"""Forward dynamics: the accelerations that given drive forces produce.

``qdd = M(q)^-1 (Q - h(q, qd))`` by a back end (`exolink.backend`): in the numpy
reference, the mass matrix from the composite-rigid-body pass, the bias forces from
Newton-Euler and a batched Cholesky solve. Every sample's mass matrix is checked:
if it is not positive definite or its 2-norm condition number exceeds
`CONDITION_LIMIT`, a `SingularConfigurationError` names the coordinates of the null
direction (the largest components of the eigenvector of the smallest eigenvalue).

With thin links (axial inertia 0, the article's data) the mass matrix is singular at
every configuration (``docs/conventions.md``, "Checks"): the error then says so and what to do.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from . import reference
from .backend import Mode, backend
from .checks import states
from .errors import SingularConfigurationError
from .model import Chain, Hinge
from .names import coordinate

if TYPE_CHECKING:
    from .loads import BaseMotion, Load

__all__ = ["CONDITION_LIMIT", "SingularConfigurationError", "forward_dynamics"]

CONDITION_LIMIT = 1e10
"""Largest accepted 2-norm condition number of the mass matrix, ``lambda_max / lambda_min``.

Beyond it a solve loses more than ten of the sixteen significant digits. For the
article's chain with axial inertia ``1e-3 kg*m^2`` the condition number is about 1e2
to 1e6 over random postures; ``1e-6 kg*m^2`` gives about 1e8; thin links (0) give
1e16 or a negative smallest eigenvalue.

The compiled path screens samples by their Cholesky pivots first (a pivot at most
``1 / CONDITION_LIMIT`` times the largest diagonal entry of M implies a condition
number above the limit) and hands flagged samples to the eigenvalue test; a sample
whose condition number exceeds the limit by less than a factor of about ``dof`` may
pass that screen and be solved.
"""

_RTOL = 1.0 / CONDITION_LIMIT  # the back ends' relative tolerance

#: A coordinate is named in the null direction when its eigenvector component
#: reaches this fraction of the largest component.
_NAMED_FRACTION = 0.3


def thin_links(chain: Chain) -> list[int]:
    """Links (1-based) whose own axial spin costs no kinetic energy: M is then singular.

    The rule of ``docs/variants.md``: link ``i >= 2`` behind a spherical hinge
    ``A_{i-1}`` spins about its own axis (``gamma_{i-1}, alpha_i, beta_i`` together) at
    no cost if it has no inertia about that axis (`_spins_freely`) and the links beyond
    can follow: from ``A_i`` on, each universal hinge re-aims the next link, which is
    left spun about its own axis and so must spin freely too, until a spherical hinge
    turns the rest back or the chain ends; a sagittal hinge cannot re-aim it. The
    mass matrix's nullity is the number of links returned.
    """
    out = []
    for i in range(2, chain.n_links + 1):
        if chain.hinge(i) != Hinge.SPHERICAL or not _spins_freely(chain.links[i - 1]):
            continue
        j = i + 1  # the link beyond hinge A_{j-1}
        while j <= chain.n_links and chain.hinge(j) == Hinge.UNIVERSAL \
                and _spins_freely(chain.links[j - 1]):
            j += 1
        if j > chain.n_links or chain.hinge(j) == Hinge.SPHERICAL:
            out.append(i)
    return out


def _spins_freely(link) -> bool:
    """Whether ``link`` has no inertia about its own axis (``z`` of its frame).

    Both sections thin (axial inertia 0) and every attachment a point on the axis or
    a body with none about it: ``Izz + m (x^2 + y^2) = 0`` about the section's origin.
    """
    if link.proximal.axial_inertia != 0 or link.distal.axial_inertia != 0:
        return False
    return all(a.mass * (a.position[0] ** 2 + a.position[1] ** 2) + a.inertia[2] == 0
               for a in link.attachments)


def gimbal_sines(chain: Chain, q: np.ndarray) -> list[tuple[int, float]]:
    """``(i, sin alpha_i)`` for every spherical hinge ``A_{i-1}`` (i >= 2) with a free angle.

    At one state ``q`` of shape (dof,); ``alpha_i`` must be free.
    """
    out = []
    for i in range(2, chain.n_links + 1):
        name = coordinate("alpha", i)
        if chain.hinge(i) == Hinge.SPHERICAL and name in chain.coordinates:
            out.append((i, float(np.sin(q[chain.coordinates.index(name)]))))
    return out


def _diagnose(chain: Chain, q: np.ndarray, M: np.ndarray, bad: int,
              lead: tuple[int, ...]) -> SingularConfigurationError:
    w, v = np.linalg.eigh(M[bad])
    direction = v[:, 0] * np.sign(v[np.argmax(np.abs(v[:, 0])), 0])
    size = np.abs(direction)
    order = [k for k in np.argsort(-size) if size[k] >= _NAMED_FRACTION * size.max()]
    names = tuple(chain.coordinates[k] for k in order)
    condition = float(w[-1] / w[0]) if w[0] > 0 else float("inf")
    sample = tuple(int(i) for i in np.unravel_index(bad, lead)) if lead else ()
    where = f" at sample {sample}" if lead else ""
    combo = ", ".join(f"{direction[k]:+.3f} {chain.coordinates[k]}" for k in order)
    if np.isfinite(condition):
        why = f"condition number {condition:.3g} exceeds {CONDITION_LIMIT:.0e}"
    else:
        why = f"not positive definite (smallest eigenvalue {w[0]:.3g})"
    message = f"singular mass matrix{where}: {why}; null direction {combo}"
    thin = thin_links(chain)
    if thin:
        message += (
            f"; link(s) {', '.join(map(str, thin))} have no axial inertia (thin rods), so "
            "spinning such a link about its own axis costs no kinetic energy and the mass "
            "matrix is singular at every configuration (docs/conventions.md, Checks): give the "
            "sections an axial inertia, e.g. J = m r^2 / 2 for a solid cylinder of radius "
            "r (Section(axial_inertia=J) or Chain.with_axial_inertia(J))"
        )
    else:
        # a hinge nears gimbal lock where its sine is small or the null direction is its
        # gimbal mode, gamma_{i-1} against beta_i (thin sections lock from further away)
        locked = [f"hinge A_{i - 1} is in gimbal lock (sin {coordinate('alpha', i)} = {s:.2g})"
                  for i, s in gimbal_sines(chain, q[bad])
                  if abs(s) < 1e-2 or {coordinate("gamma", i), coordinate("beta", i)}
                  <= set(names)]
        if "beta_1" in chain.coordinates and "alpha_1" in chain.coordinates:
            s1 = float(np.sin(q[bad][chain.coordinates.index("beta_1")]))
            if abs(s1) < 1e-2:
                locked.append(f"link 1 lies along the x axis (sin beta_1 = {s1:.2g}), where "
                              "alpha_1 only spins it about its own axis")
        message += "; " + ("; ".join(locked) if locked else "an unusual posture or inertia")
    return SingularConfigurationError(message, coordinates=names, direction=direction,
                                      condition=condition, sample=sample)


def solve_flat(chain: Chain, q: np.ndarray, qd: np.ndarray, Q: np.ndarray,
               lead: tuple[int, ...] = (), jit: bool | None = None) -> np.ndarray:
    """Forward dynamics on checked flat arrays ``(N, dof)``; the kernel behind the API.

    The back end solves first; the compiled one flags a sample whose Cholesky pivot is
    at most ``1 / CONDITION_LIMIT`` times the largest diagonal entry of ``M``. Only then
    do the eigenvalues decide (`exolink.reference.solve`, on the back end's ``M`` and
    ``h``), so that the documented criterion holds and the error is diagnosed the same
    way.
    """
    kernels = backend(jit)
    qdd, first = kernels.forward_dynamics(chain, q, qd, Q, _RTOL)
    if first < 0:
        return qdd
    M = kernels.mass_matrix(chain, q)
    h = kernels.inverse_dynamics(chain, q, qd, None, Mode.BIAS)
    qdd, first = reference.solve(M, Q - h, _RTOL)
    if first >= 0:
        raise _diagnose(chain, q, M, first, lead)
    return qdd


def forward_dynamics(chain: Chain, *, q: ArrayLike, qd: ArrayLike, Q: ArrayLike,
                     loads: Sequence[Load] | None = None, base: BaseMotion | None = None,
                     jit: bool | None = None, threads: int = 1,
                     out: np.ndarray | None = None) -> np.ndarray:
    """Accelerations produced by generalized forces: ``qdd = M(q)^-1 (Q - h(q, qd))``.

    Parameters
    ----------
    chain : Chain
    q, qd : array_like, shape (..., dof)
        Coordinates [rad, m] and velocities [rad/s, m/s], as in `inverse_dynamics`.
    Q : array_like, shape (..., dof)
        Generalized forces in ``chain.forces`` order: hinge torques [N*m] and
        lengthwise forces [N].
    loads, base
        External loads and the motion of frame 0, as in `inverse_dynamics`; ``h``
        includes them (``docs/loads.md``) and the result has the state's sample shape
        broadcast with theirs.
    jit : bool or None
        None: the compiled kernels when numba is installed (and ``EXOLINK_NO_JIT`` is
        unset); False: the numpy reference; True: compiled or ImportError.
    threads : int
        Worker threads that share a batch on the compiled kernels (the same numbers as
        one); with loads or a base too (both steps: the loads' bias forces, the solve).
    out : ndarray or None, optional
        Receives the accelerations, shape (..., dof) [rad/s^2, m/s^2], and is returned,
        as in `exolink.inverse_dynamics`.

    Returns
    -------
    ndarray, shape (..., dof)
        Accelerations [rad/s^2, m/s^2]; ``out`` if given.

    Raises
    ------
    SingularConfigurationError
        If at some sample the mass matrix is not positive definite or its condition
        number exceeds `CONDITION_LIMIT`; the message names the sample and the
        coordinates of the null direction (and, for thin links, what to do).
    """
    if loads or base is not None:
        return _with_loads(chain, q, qd, Q, loads, base, jit, threads, out)
    qdd, first = backend(jit).forward_dynamics(chain, q, qd, Q, _RTOL, threads=threads, out=out)
    if first < 0:
        return qdd
    (q, qd, Q), lead = states(chain, q=q, qd=qd, Q=Q)
    qdd[...] = solve_flat(chain, q, qd, Q, lead, jit=False).reshape(qdd.shape)
    return qdd


def _with_loads(chain, q, qd, Q, loads, base, jit, threads, out) -> np.ndarray:
    """`forward_dynamics` with loads or a moving base, into ``out`` if given.

    A singular sample is diagnosed as without them (the mass matrix does not depend on
    them).
    """
    kernels = backend(jit)
    qdd, first = kernels.forward_dynamics(chain, q, qd, Q, _RTOL, loads=loads, base=base,
                                          threads=threads, out=out)
    if first < 0:
        return qdd
    lead = qdd.shape[:-1]
    h = kernels.inverse_dynamics(chain, q, qd, None, Mode.BIAS, loads=loads, base=base)
    (q, Q), _ = states(chain, q=np.broadcast_to(q, qdd.shape), Q=np.broadcast_to(Q, qdd.shape))
    M = reference.mass_matrix(chain, q)
    solved, first = reference.solve(M, Q - h.reshape(-1, chain.dof), _RTOL)
    if first >= 0:
        raise _diagnose(chain, q, M, first, lead)
    qdd[...] = solved.reshape(qdd.shape)
    return qdd
