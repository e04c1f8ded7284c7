"""The parts of a model: rigid sections, attachments and variable-length links.

Conventions are those of ``docs/conventions.md``: link ``i`` runs from hinge ``A_{i-1}`` to
hinge ``A_i``; it is a rigid section ``A_{i-1}B_i`` (the *proximal* section), a
weightless linear drive ``B_iC_i`` of length ``xi_i`` and a rigid section
``C_iA_i`` (the *distal* section). Every object here is immutable and validated
when it is built; all problems of one call are reported together in one
`ModelError`.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from typing import cast

from ..checks import Problem, finite_number, plain_repr, require_type
from ..errors import ModelError

__all__ = [
    "Attachment",
    "BaseKind",
    "Hinge",
    "Link",
    "ModelError",
    "Part",
    "Section",
    "attachment_problems",
    "normalized_limits",
    "section_problems",
]


class Hinge(StrEnum):
    """The kind of the hinge ``A_{i-1}`` at the proximal end of link ``i``.

    ``SPHERICAL``: ``gamma_{i-1}, alpha_i, beta_i`` (default for i >= 2; not at ``A_0``,
    which has no ``gamma_0``). ``UNIVERSAL``: ``alpha_i, beta_i`` with ``gamma_{i-1} = 0``
    (the default, and the only 3-D kind, at ``A_0``). ``SAGITTAL``: ``beta_i`` only, with
    ``alpha_i = pi/2`` and ``gamma_{i-1} = 0`` (a planar hinge).
    """

    SPHERICAL = "spherical"
    UNIVERSAL = "universal"
    SAGITTAL = "sagittal"


class BaseKind(StrEnum):
    """Where frame 0 (origin ``A_0``) is: a model file's ``[base] kind``.

    ``FIXED``: at the world's origin, not moving (the article; the default).
    ``MOTION``: it moves as the motion's ``base_`` channels say
    (`exolink.motion.Trajectory.base`, ``docs/motion-files.md``).
    """

    FIXED = "fixed"
    MOTION = "motion"


class Part(StrEnum):
    """The rigid section of a link an `Attachment` is fixed to (equal to its string).

    ``PROXIMAL``: ``A_{i-1}B_i``, measured from the hinge ``A_{i-1}``. ``DISTAL``:
    ``C_iA_i``, measured from ``C_i``, so it moves with the drive length ``xi_i``.
    """

    PROXIMAL = "proximal"
    DISTAL = "distal"


_PARTS = tuple(p.value for p in Part)
_PARTS_TEXT = " or ".join(map(repr, _PARTS))
"""The allowed `Attachment.section` values as error messages spell them."""


def section_problems(
    length: object, mass: object, inertia: object, axial_inertia: object, com: object
) -> list[Problem]:
    """Every problem with one section's parameters (each renders ``field = value (reason)``)."""
    problems = []
    for name, value in (
        ("length", length),
        ("mass", mass),
        ("inertia", inertia),
        ("axial_inertia", axial_inertia),
    ):
        if not finite_number(value):
            problems.append(Problem(name, value, "", "must be a finite number"))
    if com is not None and not finite_number(com):
        problems.append(Problem("com", com, "", "must be a finite number or None"))
    if problems:
        return problems
    # Finite numbers from here on (ints keep their repr in the messages).
    length, mass, inertia = cast(float, length), cast(float, mass), cast(float, inertia)
    axial_inertia, com = cast(float, axial_inertia), cast("float | None", com)
    if length <= 0:
        problems.append(Problem("length", length, "m", "must be > 0"))
    if mass < 0:
        problems.append(Problem("mass", mass, "kg", "must be >= 0"))
    if axial_inertia < 0:
        problems.append(Problem("axial_inertia", axial_inertia, "kg*m^2", "must be >= 0"))
    if length <= 0:
        return problems
    c = length / 2 if com is None else com
    if not 0 <= c <= length:
        problems.append(Problem("com", com, "m", f"must lie on the section, in [0, "
                                                 f"{plain_repr(length)}]"))
    elif inertia < mass * c * c * (1 - 1e-12):
        problems.append(Problem(
            "inertia", inertia, "kg*m^2", f"must be >= mass*com^2 = {plain_repr(mass * c * c)}: "
            "the moment about the centre of mass would be negative"))
    elif axial_inertia > 2 * (inertia - mass * c * c) * (1 + 1e-12) + 1e-300:
        problems.append(Problem(
            "axial_inertia", axial_inertia, "kg*m^2",
            f"must be <= 2*(inertia - mass*com^2) = {plain_repr(2 * (inertia - mass * c * c))}: "
            "principal moments obey A + B >= C"))
    return problems


#: The defaults of `Attachment`: at the section's proximal end, a point mass.
_ORIGIN = (0.0, 0.0, 0.0)
_NO_INERTIA = (0.0,) * 6


@dataclass(frozen=True)
class Section:
    """A rigid inertial section of a link.

    Parameters
    ----------
    length : float
        Length of the section along the link [m], > 0.
    mass : float
        Mass [kg], >= 0.
    inertia : float
        Moment of inertia about any axis through the section's proximal end
        perpendicular to the link [kg*m^2] (as the article gives it); it must be at
        least ``mass * com**2``.
    axial_inertia : float, optional
        Moment of inertia about the link axis [kg*m^2]; 0 is a thin rod. At most
        ``2 * (inertia - mass * com**2)``, twice the transverse moment about the centre
        of mass (principal moments of a body obey A + B >= C).
    com : float or None, optional
        Distance of the centre of mass from the section's proximal end [m];
        None means ``length / 2``.

    Raises
    ------
    ModelError
        Listing every invalid field with its value. A section does not know its link
        yet; `Chain.from_dict` and model files name the link too.

    Examples
    --------
    >>> from exolink import ModelError, Section
    >>> thigh = Section(length=0.2, mass=4.465, inertia=0.06, com=0.08)
    >>> round(thigh.inertia - thigh.mass * thigh.com_distance**2, 6)  # about the com
    0.031424
    >>> try:
    ...     Section(length=0.15, mass=-1.0, inertia=0.011)
    ... except ModelError as error:
    ...     print(error.problems)
    ('section: mass = -1.0 kg (must be >= 0)',)
    """

    length: float
    mass: float
    inertia: float
    axial_inertia: float = 0.0
    com: float | None = None

    def __post_init__(self) -> None:
        problems = section_problems(
            self.length, self.mass, self.inertia, self.axial_inertia, self.com
        )
        if problems:
            raise ModelError([f"section: {p}" for p in problems])

    @property
    def com_distance(self) -> float:
        """Centre of mass from the proximal end [m] (``com`` or ``length / 2``)."""
        return self.length / 2 if self.com is None else self.com


@dataclass(frozen=True)
class Attachment:
    """A rigid body fixed to one section of a link (a payload, the wearer's trunk, ...).

    Parameters
    ----------
    section : Part or {"proximal", "distal"}
        The section it is fixed to (a string is turned into its `Part`).
    mass : float
        Mass [kg], >= 0.
    position : tuple of 3 floats
        Its centre of mass in the link frame ``i`` (``z`` along the link), measured
        from the section's proximal end (``A_{i-1}`` or ``C_i``) [m].
    inertia : tuple of 6 floats
        Inertia tensor about its centre of mass in link-frame axes,
        ``(Ixx, Iyy, Izz, Ixy, Ixz, Iyz)`` [kg*m^2]; zeros make a point mass.
    name : str or None
        A label for reports.
    """

    section: Part | str
    mass: float
    position: tuple[float, float, float] = _ORIGIN
    inertia: tuple[float, float, float, float, float, float] = _NO_INERTIA
    name: str | None = None

    def __post_init__(self) -> None:
        for name in ("position", "inertia"):
            value = getattr(self, name)
            if isinstance(value, Iterable) and not isinstance(value, (str, bytes)):
                object.__setattr__(self, name, tuple(value))
        if self.section in _PARTS:
            object.__setattr__(self, "section", Part(self.section))
        problems = attachment_problems(self.section, self.mass, self.position, self.inertia)
        if problems:
            label = f"attachment {plain_repr(self.name)}" if self.name else "attachment"
            raise ModelError([f"{label}: {p}" for p in problems])

    def inertia_matrix(self) -> tuple[tuple[float, float, float], ...]:
        """The inertia tensor about the centre of mass as a 3x3 nested tuple [kg*m^2]."""
        xx, yy, zz, xy, xz, yz = self.inertia
        return ((xx, xy, xz), (xy, yy, yz), (xz, yz, zz))


def attachment_problems(section: object, mass: object, position: object = _ORIGIN,
                        inertia: object = _NO_INERTIA) -> list[Problem]:
    """Every problem with one attachment's parameters (as those of `Attachment`)."""
    problems = []
    if section not in _PARTS:
        problems.append(Problem("section", section, "", f"must be {_PARTS_TEXT}"))
    if not finite_number(mass, minimum=0):
        problems.append(Problem("mass", mass, "kg", "must be a finite number >= 0"))
    if (not isinstance(position, tuple) or len(position) != 3
            or not all(map(finite_number, position))):
        problems.append(Problem("position", position, "m", "must be 3 finite numbers"))
    if (not isinstance(inertia, tuple) or len(inertia) != 6
            or not all(map(finite_number, inertia))):
        problems.append(Problem("inertia", inertia, "kg*m^2", "must be 6 finite numbers"))
    elif not _physical_inertia(inertia):
        problems.append(Problem("inertia", inertia, "kg*m^2", "must be positive semi-definite "
                                "and satisfy the triangle inequality of principal moments"))
    return problems


def _physical_inertia(six: Sequence[float]) -> bool:
    import numpy as np

    xx, yy, zz, xy, xz, yz = six
    eig = np.linalg.eigvalsh(np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]))
    scale = max(1e-300, float(np.abs(eig).max()))
    tol = 1e-12 * scale
    a, b, c = eig
    return bool(a >= -tol and a + b >= c - tol)


@dataclass(frozen=True)
class Link:
    """A variable-length link: two rigid sections and the weightless drive between them.

    Parameters
    ----------
    proximal : Section
        The section ``A_{i-1}B_i``, whose proximal end is the hinge ``A_{i-1}``.
    distal : Section
        The section ``C_iA_i``, whose distal end is the hinge ``A_i``.
    name : str or None
        A label (e.g. ``"shin"``) used in reports and error messages.
    hinge : Hinge or str or None
        The hinge at the proximal end; None: universal at ``A_0``, spherical elsewhere.
    fixed_xi : float or None
        None: ``xi_i`` is a generalized coordinate (a variable link). A number: the
        length of the drive section held fixed [m], >= 0 (a fixed link).
    attachments : tuple of Attachment
        Bodies fixed to the link's sections.
    """

    proximal: Section
    distal: Section
    name: str | None = None
    hinge: Hinge | str | None = None
    fixed_xi: float | None = None
    attachments: tuple[Attachment, ...] = field(default=())

    def __post_init__(self) -> None:
        require_type(self.attachments, Iterable, "Link attachments",
                     "a sequence of Attachment")
        object.__setattr__(self, "attachments", tuple(self.attachments))
        problems = []
        for part in ("proximal", "distal"):
            if not isinstance(getattr(self, part), Section):
                problems.append(f"{part} = {plain_repr(getattr(self, part))} (must be a Section)")
        if self.hinge is not None:
            try:
                object.__setattr__(self, "hinge", Hinge(self.hinge))
            except ValueError:
                kinds = ", ".join(h.value for h in Hinge)
                problems.append(f"hinge = {plain_repr(self.hinge)} (must be one of {kinds})")
        if self.fixed_xi is not None and not finite_number(self.fixed_xi, minimum=0):
            problems.append(f"fixed_xi = {plain_repr(self.fixed_xi)} m (must be a finite number "
                            ">= 0)")
        for a in self.attachments:
            if not isinstance(a, Attachment):
                problems.append(f"attachments: {plain_repr(a)} (must be an Attachment)")
        if problems:
            label = f"link {plain_repr(self.name)}" if self.name else "link"
            raise ModelError([f"{label}: {p}" for p in problems])


def _real(value: object) -> bool:
    """Whether ``value`` is a real number (numpy's included), not a bool or a string."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def normalized_limits(coordinates: Sequence[str], limits) -> tuple[tuple, list[str]]:
    """Joint limits as ``(name, lower, upper)`` triples in chain order, and the problems.

    ``limits`` is a mapping ``{coordinate: (lower, upper)}`` or a sequence of triples;
    every name must be a free coordinate and every pair finite with lower < upper.
    """
    if isinstance(limits, Mapping):
        items = [(k, v) for k, v in limits.items()]
    else:
        try:
            items = [(t[0], t[1:]) for t in limits]
        except (TypeError, IndexError):
            return (), [f"{plain_repr(limits)} (must map coordinates to (lower, upper) pairs)"]
    problems, found = [], {}
    for name, bounds in items:
        if name not in coordinates:
            problems.append(f"{plain_repr(name)} is not a free coordinate "
                            f"({', '.join(coordinates)})")
            continue
        try:
            pair = tuple(bounds)
        except TypeError:
            pair = ()
        if len(pair) != 2 or not all(_real(b) for b in pair):
            problems.append(f"{name} = {plain_repr(bounds)} (must be a pair of numbers lower, "
                            "upper)")
            continue
        lo, hi = float(pair[0]), float(pair[1])
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            problems.append(f"{name} = {plain_repr(bounds)} (must be finite with lower < upper)")
            continue
        found[name] = (lo, hi)
    ordered = tuple((c, *found[c]) for c in coordinates if c in found)
    return ordered, problems
