"""Batched recursive dynamics of a chain: the public API over the kernel back ends.

The public functions take a `Chain` and the free coordinates, ``(..., dof)``, with
keyword-only state, and hand them to a back end (`exolink.backend`): the compiled
kernels of `exolink.compiled` when numba is installed (the ``fast`` extra), and the
numpy reference kernels of `exolink.reference` otherwise, or when the environment
variable ``EXOLINK_NO_JIT`` is set (not ``0``) or ``jit=False`` is passed. Both give
the same numbers to rounding. Every algorithm is a pass over the serial list of
joints, O(n) in links (the mass matrix, having n^2 entries, O(n^2)).

Equations are those of ``docs/conventions.md``: ``Q = M(q) qdd + h(q, qd)`` with ``Q`` the
right-hand sides of the Lagrange equations of the second kind (hinge torques [N*m]
and lengthwise forces [N]).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .backend import ENVIRON, NO_JIT_KEY, NO_JIT_OFF, Mode, backend
from .checks import require_type, states
from .lean import STATES
from .model import Chain
from .reference import kinetic, potential

if TYPE_CHECKING:
    from .loads import BaseMotion, Load

#: The default of ``threads``: tested by identity (``True == 1`` must reach the check).
_ONE = 1
_EMPTY = np.empty  # the lean path's output array (a global, not an attribute of np)

__all__ = [
    "base_reaction",
    "bias_forces",
    "gravity_forces",
    "inverse_dynamics",
    "inverse_dynamics_function",
    "kinetic_energy",
    "mass_matrix",
    "potential_energy",
]


def inverse_dynamics(chain: Chain, *, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike,
                     loads: Sequence[Load] | None = None, base: BaseMotion | None = None,
                     jit: bool | None = None, threads: int = 1,
                     out: np.ndarray | None = None) -> np.ndarray:
    """Generalized forces that produce a motion: ``Q = M(q) qdd + h(q, qd)``.

    Parameters
    ----------
    chain : Chain
    q : array_like, shape (..., dof)
        Generalized coordinates [rad, m], in ``chain.coordinates`` order.
    qd : array_like, shape (..., dof)
        Their velocities [rad/s, m/s].
    qdd : array_like, shape (..., dof)
        Their accelerations [rad/s^2, m/s^2].
    loads : sequence of Load, optional
        External forces and moments on the sections (`exolink.Load`); default none.
    base : BaseMotion or None, optional
        The prescribed motion of frame 0 (`exolink.BaseMotion`); None: fixed at the
        world's origin (the article).
    jit : bool or None
        Compiled kernels or numpy (see `exolink.backend.backend`); None chooses.
    threads : int
        Worker threads that share a batch on the compiled kernels (1: the calling
        thread alone; the numbers are the same, with loads and a base too); the numpy
        reference runs in one.
    out : ndarray or None, optional
        An array that receives the result and is returned, as numpy's ufuncs take: of
        the result's shape, float64, C-contiguous, writeable and sharing no memory with
        an input (a caller in a loop then allocates nothing, and a large result needs
        no fresh memory pages per call). None: a new array. After an error its
        contents are unspecified.

    Returns
    -------
    ndarray, shape (..., dof)
        Generalized forces in ``chain.forces`` order: hinge torques [N*m] and
        lengthwise forces [N]; ``out`` if given. With loads and a base the sample
        shape is the state's broadcast with theirs. The loads enter as
        ``Q = M qdd + h - sum J^T w`` (``docs/loads.md``): the drives need less where a
        load helps the motion.

    Raises
    ------
    exolink.loads.LoadError
        A load on a link the chain lacks, or sample shapes that do not broadcast.
    ArgumentTypeError
        ``chain`` not a `Chain`, or a state argument not a real numeric array.
    ArgumentError
        A state argument of the wrong shape or not finite (naming the entry), forces
        that overflow float64 from finite inputs (naming the sample and force), or an
        ``out`` that is not as above.

    Examples
    --------
    The article's leg standing straight up, at rest: no torques, and each drive
    carries the weight above it: ``F_2`` the thigh's distal section (4.465 kg * g),
    ``F_1`` the shin's distal section and the whole thigh ((1.455 + 8.93) kg * g).

    >>> import numpy as np
    >>> from exolink import examples, inverse_dynamics
    >>> q = [np.pi / 2, np.pi / 2, 0.08, 0.0, np.pi / 2, np.pi / 2, 0.08]
    >>> Q = inverse_dynamics(examples.article(), q=q, qd=np.zeros(7), qdd=np.zeros(7))
    >>> np.round(Q, 4) + 0.0  # + 0.0 turns -0.0 into 0.0
    array([  0.    ,   0.    , 101.8768,   0.    ,   0.    ,   0.    ,
            43.8016])
    """
    # One state of a chain seen before, on the compiled kernels: its `exolink.lean`
    # entry (still made from this chain's structure and g) called here, without another
    # frame; anything the kernel refuses (other types or sizes, a bad entry) goes on.
    entry = STATES.get(id(chain))
    if (entry is not None and loads is None and base is None and threads is _ONE and out is None
            and (jit is None and ENVIRON.get(NO_JIT_KEY) in NO_JIT_OFF or jit is True)
            and entry[0] is chain.structure and entry[1] == chain.g):
        try:  # a batch is not tried (numba's dispatcher takes ~120 us to refuse it),
            # nor one state's q with a batch of qd or qdd (broadcast below)
            if q.ndim == 1 and qd.ndim == 1 and qdd.ndim == 1:  # type: ignore[union-attr]
                one = _EMPTY(entry[5])
                if not entry[2](entry[3], entry[4], q, qd, qdd, one):
                    return one
        except (TypeError, AttributeError):  # refused by the dispatcher; a list
            pass
    if loads is None and base is None and threads is _ONE and out is None:
        return backend(jit).inverse_dynamics(chain, q, qd, qdd)
    return backend(jit).inverse_dynamics(chain, q, qd, qdd, Mode.FULL, loads=loads, base=base,
                                         threads=threads, out=out)


def inverse_dynamics_function(chain: Chain, *, jit: bool | None = None
                              ) -> Callable[[ArrayLike, ArrayLike, ArrayLike], np.ndarray]:
    """`inverse_dynamics` of one chain as a function ``(q, qd, qdd) -> Q``, prepared once.

    For a caller of many single states (a controller, an optimizer): the chain is
    looked up and the kernels are chosen when the function is made, so that a call
    pays only for the kernel and its arguments. It gives the numbers of
    `inverse_dynamics` bit for bit, takes the same shapes (a batch too), checks and
    names a bad argument the same way, and returns a new array on every call.

    Parameters
    ----------
    chain : Chain
    jit : bool or None
        Compiled kernels or numpy (see `exolink.backend.backend`), chosen now:
        ``EXOLINK_NO_JIT`` is read when the function is made, not on each call.

    Returns
    -------
    callable
        ``f(q, qd, qdd)``: coordinates [rad, m], velocities [rad/s, m/s] and
        accelerations [rad/s^2, m/s^2], each (..., dof), to the generalized forces
        (..., dof) [N*m, N] in ``chain.forces`` order.

    Raises
    ------
    ArgumentTypeError
        ``chain`` not a `Chain`.

    Examples
    --------
    >>> import numpy as np
    >>> from exolink import examples, inverse_dynamics, inverse_dynamics_function
    >>> chain = examples.article()
    >>> f = inverse_dynamics_function(chain)
    >>> q, qd, qdd = np.full(7, 0.5), np.ones(7), np.zeros(7)
    >>> bool(np.array_equal(f(q, qd, qdd), inverse_dynamics(chain, q=q, qd=qd, qdd=qdd)))
    True
    """
    return backend(jit).state_function(chain)


def bias_forces(chain: Chain, *, q: ArrayLike, qd: ArrayLike,
                loads: Sequence[Load] | None = None, base: BaseMotion | None = None,
                jit: bool | None = None, threads: int = 1,
                out: np.ndarray | None = None) -> np.ndarray:
    """Coriolis, centrifugal and gravity forces ``h(q, qd)``, shape (..., dof) [N*m, N].

    With ``loads`` and a moving ``base`` (as in `inverse_dynamics`), ``h`` includes the
    base's motion and minus the loads' generalized forces, so that
    ``forward_dynamics`` is ``M^-1 (Q - h)``.

    Parameters
    ----------
    chain : Chain
    q, qd : array_like, shape (..., dof)
        Coordinates [rad, m] and velocities [rad/s, m/s].
    loads, base, jit, threads
        As in `inverse_dynamics`.
    out : ndarray or None, optional
        Receives ``h``, shape (..., dof) [N*m, N], as in `inverse_dynamics`.

    Returns
    -------
    ndarray, shape (..., dof)
        ``h`` in ``chain.forces`` order [N*m, N]; ``out`` if given.
    """
    return backend(jit).inverse_dynamics(chain, q, qd, None, Mode.BIAS, loads=loads, base=base,
                                         threads=threads, out=out)


def base_reaction(chain: Chain, *, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike,
                  loads: Sequence[Load] | None = None, base: BaseMotion | None = None,
                  jit: bool | None = None, threads: int = 1,
                  out: np.ndarray | None = None) -> np.ndarray:
    """The wrench that the base (frame 0) exerts on link 1 through hinge ``A_0``.

    Parameters
    ----------
    chain : Chain
    q, qd, qdd : array_like, shape (..., dof)
        Coordinates [rad, m], velocities [rad/s, m/s], accelerations [rad/s^2, m/s^2].
    loads, base, jit, threads
        As in `inverse_dynamics`.
    out : ndarray or None, optional
        Receives the wrench, shape (..., 6) [N, N*m], as in `inverse_dynamics`.

    Returns
    -------
    ndarray, shape (..., 6)
        The force ``(F_x, F_y, F_z)`` [N] and the moment about ``A_0``
        ``(M_x, M_y, M_z)`` [N*m], both in the world frame. With the chain at rest and no
        loads it is the chain's weight, pointing up, and ``r_G x`` that weight. The
        hinge torques at ``A_0`` are the components of the moment along its axes.

    Examples
    --------
    The article's leg standing straight up at rest: the support carries its weight,
    (2.91 + 8.93) kg * 9.81 m/s^2.

    >>> import numpy as np
    >>> from exolink import base_reaction, examples
    >>> q = [np.pi / 2, np.pi / 2, 0.08, 0.0, np.pi / 2, np.pi / 2, 0.08]
    >>> R = base_reaction(examples.article(), q=q, qd=np.zeros(7), qdd=np.zeros(7))
    >>> np.round(R, 4) + 0.0
    array([  0.    ,   0.    , 116.1504,   0.    ,   0.    ,   0.    ])
    """
    return backend(jit).base_reaction(chain, q, qd, qdd, loads=loads, base=base,
                                      threads=threads, out=out)


def gravity_forces(chain: Chain, *, q: ArrayLike, jit: bool | None = None,
                   threads: int = 1, out: np.ndarray | None = None) -> np.ndarray:
    """Generalized gravity forces ``dPi/dq``, shape (..., dof) [N*m, N].

    Parameters
    ----------
    chain : Chain
    q : array_like, shape (..., dof)
        Coordinates [rad, m].
    jit, threads
        As in `inverse_dynamics`.
    out : ndarray or None, optional
        Receives the forces, shape (..., dof) [N*m, N], as in `inverse_dynamics`.
    """
    return backend(jit).inverse_dynamics(chain, q, None, None, Mode.GRAVITY, threads=threads,
                                         out=out)


def mass_matrix(chain: Chain, *, q: ArrayLike, jit: bool | None = None,
                threads: int = 1, out: np.ndarray | None = None) -> np.ndarray:
    """The mass (inertia) matrix ``M(q)``, shape (..., dof, dof), symmetric.

    Units follow the coordinates: kg*m^2 between angles, kg between lengths,
    kg*m between an angle and a length.

    Parameters
    ----------
    chain : Chain
        The chain (its links, locked coordinates and gravity).
    q : array_like, shape (..., dof)
        Generalized coordinates [rad, m], in ``chain.coordinates`` order.
    jit : bool or None
        Compiled kernels or numpy (see `exolink.backend.backend`); None chooses.
    threads : int
        As in `inverse_dynamics`.
    out : ndarray or None, optional
        Receives ``M``, shape (..., dof, dof) [kg*m^2, kg*m, kg], as in
        `inverse_dynamics`.
    """
    return backend(jit).mass_matrix(chain, q, threads=threads, out=out)


def kinetic_energy(chain: Chain, *, q: ArrayLike, qd: ArrayLike) -> np.ndarray:
    """Kinetic energy ``T`` [J], shape (...), from the velocities of the sections.

    Parameters
    ----------
    chain : Chain
    q, qd : array_like, shape (..., dof)
        Coordinates [rad, m] and velocities [rad/s, m/s].
    """
    require_type(chain, Chain, "chain", "an exolink Chain")
    (q, qd), lead = states(chain, q=q, qd=qd)
    st = chain.structure
    return kinetic(st, st.full(q), st.full(qd, velocity=True)).reshape(lead)


def potential_energy(chain: Chain, *, q: ArrayLike) -> np.ndarray:
    """Gravitational potential energy ``Pi`` [J] (zero at the height of ``A_0``), shape (...).

    Parameters
    ----------
    chain : Chain
    q : array_like, shape (..., dof)
        Coordinates [rad, m].
    """
    require_type(chain, Chain, "chain", "an exolink Chain")
    (q,), lead = states(chain, q=q)
    st = chain.structure
    return potential(st, st.full(q), chain.g).reshape(lead)
