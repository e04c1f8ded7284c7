"""External loads on the links and a moving base (frame 0), checked at the door.

A `Load` is a force and a free moment, both in the world frame, acting on one rigid
section of one link at a point given in the link's frame or in the world frame. A
`BaseMotion` is the prescribed pose of frame 0 (origin ``A_0``) in the world, with its
velocities and accelerations. ``docs/loads.md`` has the physics and the signs.

`prepare` turns them, for a chain and a leading (sample) shape, into the arrays the
kernels read, all expressed in frame 0: the base's angular velocity and acceleration
and the origin's acceleration with gravity (``R^T (a + g e_z)``), and per load its force,
moment and point. Both back ends (`exolink.reference`, `exolink.compiled`) take them
from here, so they see the same numbers.
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from .errors import LoadError

if TYPE_CHECKING:
    from .model import Chain

__all__ = ["ORTHONORMAL_TOLERANCE", "BaseMotion", "Load", "LoadError", "LoadsFunction"]

#: A rotation is accepted when ``max |R^T R - I| <= ORTHONORMAL_TOLERANCE`` (entry-wise,
#: dimensionless) and ``det R > 0``.
ORTHONORMAL_TOLERANCE = 1e-9
_ITEM = np.dtype(np.float64).itemsize  # bytes per value of a staged field




def _show(value: Any) -> str:
    text = np.array2string(np.asarray(value), threshold=8, precision=6) if isinstance(
        value, np.ndarray) else repr(value)
    return " ".join(text.split())


def _vectors(owner: str, name: str, value: Any, unit: str, problems: list[str],
             width: tuple[int, ...] = (3,)) -> np.ndarray | None:
    """``value`` as a read-only float array of shape ``(..., *width)``, or None.

    None (and a problem) if it is not numeric, has the wrong trailing shape or is not
    finite.
    """
    shape_txt = "(..., " + ", ".join(map(str, width)) + ")"
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        problems.append(f"{owner}: {name} = {_show(value)} (must be numbers of shape "
                        f"{shape_txt} [{unit}])")
        return None
    if arr.ndim < len(width) or arr.shape[arr.ndim - len(width):] != width:
        problems.append(f"{owner}: {name} has shape {arr.shape} (must be {shape_txt} "
                        f"[{unit}])")
        return None
    if not np.all(np.isfinite(arr)):
        bad = tuple(int(i) for i in np.argwhere(~np.isfinite(arr))[0])
        problems.append(f"{owner}: {name}[{', '.join(map(str, bad))}] = "
                        f"{float(arr[bad])!r} {unit} (must be finite)")
        return None
    arr.setflags(write=False)
    return arr


def _lead(arr: np.ndarray, width: int) -> tuple[int, ...]:
    return arr.shape[:arr.ndim - width]


def _broadcast(*shapes: tuple[int, ...]) -> tuple[int, ...]:
    """`numpy.broadcast_shapes`, at once when each shape is ``()`` or the longest one.

    Raises
    ------
    ValueError
        If the shapes do not broadcast.
    """
    first = max(shapes, key=len)
    if all(s == first or s == () for s in shapes):
        return first
    return np.broadcast_shapes(*shapes)


def _check_broadcast(owner: str, arrays: dict[str, np.ndarray], problems: list[str],
                     matrices: tuple[str, ...] = ()) -> None:
    """Add a problem to ``problems`` if the sample shapes of ``arrays`` do not broadcast.

    The sample shape is all but the last axis of a vector, all but the last two of the
    arrays named in ``matrices``.
    """
    try:
        np.broadcast_shapes(*(_lead(a, 2 if k in matrices else 1) for k, a in arrays.items()))
    except ValueError:
        shapes = ", ".join(f"{k} {a.shape}" for k, a in arrays.items())
        problems.append(f"{owner}: sample shapes do not broadcast: {shapes}")


@dataclass(frozen=True, eq=False)
class Load:
    """A force and a free moment on one rigid section of one link.

    Parameters
    ----------
    link : int
        The link, from 1 (checked against a chain when the load is used).
    section : {1, 2}
        Its rigid section: 1 the proximal one ``A_{i-1} B_i``, 2 the distal one
        ``C_i A_i``.
    point : array_like, shape (..., 3), optional
        The point of application in the link's frame ``i`` (``z_i`` along the link),
        measured from the section's proximal end (``A_{i-1}`` for section 1, ``C_i``
        for section 2) [m]. It moves with the section.
    world_point : array_like, shape (..., 3), optional
        Or the point of application in the world frame at each sample, e.g. a centre of
        pressure [m]. Exactly one of ``point`` and ``world_point`` is given.
    force : array_like, shape (..., 3)
        The force on the section, world frame [N].
    moment : array_like, shape (..., 3), optional
        A free moment (couple) on the section, world frame [N*m]; default 0.
    name : str, optional
        A label for messages (default: ``"load (link i, section s)"``).

    Every array broadcasts over the samples (the leading axes); the arrays of one load
    must broadcast with each other and, when used, with the state. A load on an
    attachment is a load on the section the attachment is fixed to, at a point in the
    same frame as `exolink.Attachment.position` (see `at_attachment`).

    Raises
    ------
    LoadError
        A field that is not valid (``problems`` names every one, with its value).
    """

    link: int
    section: int
    point: Any = field(default=None, kw_only=True)
    world_point: Any = field(default=None, kw_only=True)
    force: Any = field(kw_only=True)
    moment: Any = field(default=0.0, kw_only=True)
    name: str | None = field(default=None, kw_only=True)

    def __post_init__(self) -> None:
        owner = self.label
        problems: list[str] = []
        if isinstance(self.link, bool) or not isinstance(self.link, (int, np.integer)) \
                or self.link < 1:
            problems.append(f"{owner}: link = {self.link!r} (must be an integer >= 1)")
        if self.section not in (1, 2) or isinstance(self.section, bool):
            problems.append(f"{owner}: section = {self.section!r} (must be 1, proximal, "
                            "or 2, distal)")
        if (self.point is None) == (self.world_point is None):
            given = "both" if self.point is not None else "neither"
            problems.append(f"{owner}: {given} of point and world_point given (exactly one "
                            "must be)")
        arrays = {}
        for key, unit in (("point", "m"), ("world_point", "m"), ("force", "N"),
                          ("moment", "N*m")):
            value = getattr(self, key)
            if value is None:
                if key in ("force", "moment"):
                    problems.append(f"{owner}: {key} = None (must be 3 finite numbers [{unit}], "
                                    "or an array of them per sample)")
                continue
            if key == "moment" and np.ndim(value) == 0 and np.isscalar(value) \
                    and value == 0:
                value = np.zeros(3)
            arr = _vectors(owner, key, value, unit, problems)
            if arr is not None:
                object.__setattr__(self, key, arr)
                arrays[key] = arr
        if len(arrays) > 1:
            _check_broadcast(owner, arrays, problems)
        if problems:
            raise LoadError(problems)

    @property
    def label(self) -> str:
        """How messages name the load."""
        return self.name or f"load (link {self.link!r}, section {self.section!r})"

    @cached_property
    def sample_shape(self) -> tuple[int, ...]:
        """The leading (sample) shape of the load's arrays, broadcast."""
        arrays = [a for a in (self.point, self.world_point, self.force, self.moment)
                  if a is not None]
        return _broadcast(*(_lead(a, 1) for a in arrays))

    @cached_property
    def _views(self) -> dict:
        """`_flat_views`' cache: per sample shape, the flat fields and their addresses."""
        return {}

    def _flat(self, full: tuple[int, ...]) -> tuple[tuple[np.ndarray, ...], tuple[int, ...]]:
        """Force [N], moment [N*m] and point [m], flat, and their data addresses.

        Each 3 values for all samples, or 3 per sample of ``full`` (for `prepare`).
        """
        point = self.point if self.world_point is None else self.world_point
        arrays = (self.force, self.moment, point)
        return _flat_views(self._views, full, arrays,
                           tuple((() if a.shape == (3,) else full, (3,)) for a in arrays))

    @classmethod
    def at_attachment(cls, chain: Chain, link: int, index: int, *, force: ArrayLike,
                      moment: ArrayLike = 0.0, offset: ArrayLike = (0.0, 0.0, 0.0),
                      name: str | None = None) -> Load:
        """A load on an attachment, at its centre of mass plus an offset.

        An attachment is rigidly part of its section, so this is the `Load` on that
        section at ``attachment.position + offset``.

        Parameters
        ----------
        chain : Chain
            The chain whose link carries the attachment.
        link : int
            The link, from 1 (index).
        index : int
            The attachment of that link, from 1 (index).
        force : array_like, shape (..., 3)
            The force, world frame [N].
        moment : array_like, shape (..., 3), optional
            A free moment, world frame [N*m].
        offset : array_like, shape (3,), optional
            From the attachment's centre of mass, link frame [m].
        name : str or None
            Names the load in messages.

        Returns
        -------
        Load

        Raises
        ------
        LoadError
            If the link or the attachment does not exist.
        """
        links = chain.links
        if not 1 <= link <= len(links) or not 1 <= index <= len(links[link - 1].attachments):
            raise LoadError([f"{name or 'load'}: attachment {index!r} of link {link!r} does "
                             "not exist"])
        a = links[link - 1].attachments[index - 1]
        point = np.asarray(a.position, dtype=float) + np.asarray(offset, dtype=float)
        return cls(link, 1 if a.section == "proximal" else 2, point=point, force=force,
                   moment=moment, name=name or f"load on {a.name or f'attachment {index}'} "
                                               f"(link {link})")


@dataclass(frozen=True, eq=False)
class BaseMotion:
    """The prescribed motion of frame 0 (origin ``A_0``) in the world.

    Parameters
    ----------
    position : array_like, shape (..., 3)
        ``A_0`` in the world [m]; default the origin.
    rotation : array_like, shape (..., 3, 3)
        World <- base rotation (columns: the base axes in the world); default identity.
        Orthonormal within `ORTHONORMAL_TOLERANCE`, determinant > 0.
    velocity : array_like, shape (..., 3)
        Velocity of ``A_0``, world frame [m/s]; default 0.
    angular_velocity : array_like, shape (..., 3)
        Angular velocity of the base, world frame [rad/s]; default 0.
    acceleration : array_like, shape (..., 3)
        Acceleration of ``A_0`` (the second derivative of ``position``), world frame
        [m/s^2]; default 0. Gravity is not included (it stays along the world's -z).
    angular_acceleration : array_like, shape (..., 3)
        Derivative of ``angular_velocity``, world frame [rad/s^2]; default 0.

    Every array broadcasts over the samples. The position and the velocity do not enter
    the dynamics of the chain (only world points of loads are measured from
    ``position``); they are part of the motion for the loads and the energy.

    Raises
    ------
    LoadError
        A field that is not valid (named, with its value).
    """

    position: Any = (0.0, 0.0, 0.0)
    rotation: Any = field(default_factory=lambda: np.eye(3))
    velocity: Any = (0.0, 0.0, 0.0)
    angular_velocity: Any = (0.0, 0.0, 0.0)
    acceleration: Any = (0.0, 0.0, 0.0)
    angular_acceleration: Any = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        problems: list[str] = []
        arrays = {}
        for key, unit in (("position", "m"), ("rotation", ""), ("velocity", "m/s"),
                          ("angular_velocity", "rad/s"), ("acceleration", "m/s^2"),
                          ("angular_acceleration", "rad/s^2")):
            width = (3, 3) if key == "rotation" else (3,)
            arr = _vectors("base", key, getattr(self, key), unit, problems, width)
            if arr is not None:
                object.__setattr__(self, key, arr)
                arrays[key] = arr
        R = arrays.get("rotation")
        if R is not None:
            err = np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(3)).max(axis=(-2, -1))
            det = np.linalg.det(R)
            bad = ~(err <= ORTHONORMAL_TOLERANCE) | ~(det > 0)
            if np.any(bad):
                k = tuple(int(i) for i in np.argwhere(bad)[0]) if bad.ndim else ()
                at = f"[{', '.join(map(str, k))}]" if k else ""
                problems.append(
                    f"base: rotation{at} = {_show(R[k])} is not a rotation (max |R^T R - I| "
                    f"= {float(err[k]):.3g}, det = {float(det[k]):.6g}; must be orthonormal "
                    f"within {ORTHONORMAL_TOLERANCE:g} with det > 0)")
        if len(arrays) == 6:
            _check_broadcast("base", arrays, problems, matrices=("rotation",))
        if problems:
            raise LoadError(problems)

    @cached_property
    def sample_shape(self) -> tuple[int, ...]:
        """The leading (sample) shape of the motion's arrays, broadcast."""
        return _broadcast(
            _lead(self.rotation, 2), *(_lead(getattr(self, k), 1) for k in (
                "position", "velocity", "angular_velocity", "acceleration",
                "angular_acceleration")))

    @cached_property
    def _views(self) -> dict:
        """`_flat_views`' cache: per sample shape, the flat fields and their addresses."""
        return {}

    def _flat(self, full: tuple[int, ...]) -> tuple[np.ndarray, ...]:
        """`Prepared.base` for the sample shape ``full``."""
        arrays = (self.rotation, self.position, self.angular_velocity,
                  self.angular_acceleration, self.acceleration)
        return _flat_views(self._views, full, arrays,
                           ((full, (3, 3)),) + ((full, (3,)),) * 4)[0]


@dataclass(frozen=True)
class Prepared:
    """Loads and base for the kernels, over ``N`` flat samples, in the world frame.

    Flat arrays, made without copies where the fields already have one sample or N;
    the kernels bring the values into frame 0 themselves (``v_0 = R^T v``), per
    sample.

    Attributes
    ----------
    lead : tuple of int
        The leading shape of the result (the state's, broadcast with the loads' and the
        base's); ``N`` is its product.
    base : tuple of 5 read-only ndarrays, or None
        The rotation world <- base (row-major; 9 values per sample), the position of
        ``A_0`` [m], the angular velocity [rad/s], the angular acceleration [rad/s^2]
        and the acceleration of ``A_0`` [m/s^2] (3 per sample), world frame, flat:
        each has one sample (for all) or N; None: a fixed base (`fixed_base`).
    joints : ndarray of int64, shape (K, 8)
        Per load: the joint whose child frame carries its section; 1 if its point is a
        world point, 0 if a link point; then for its force, moment and point, the
        offset into `values` and the step per sample (3, or 0 for one value for all).
    fields : tuple of 3 K read-only ndarrays
        Per load its force [N] and moment [N*m] (world frame), and point [m] (in the link
        frame, or in the world), flat, each 3 values for all samples or 3 per sample:
        the loads' own arrays where they have one of those shapes (no copy).
    addresses : ndarray of int64, shape (K, 8)
        `joints` with the data address of each field in place of its offset: what
        `exolink.compiled.rnea.rnea_lanes_loads_kernel` reads the fields by, so that
        they are read in place; valid while this object (which holds the fields) lives.
    """

    lead: tuple[int, ...]
    base: tuple[np.ndarray, ...] | None
    joints: np.ndarray
    fields: tuple[np.ndarray, ...]
    addresses: np.ndarray

    @cached_property
    def values(self) -> np.ndarray:
        """`fields` end to end, shape (M,), at the offsets of `joints` (a copy).

        For the per-sample kernel (`exolink.compiled.kernels.rnea_loads_kernel`); the
        lane kernel reads `fields` in place through `addresses`.
        """
        return np.concatenate(self.fields) if self.fields else np.zeros(0)

    @property
    def n(self) -> int:
        """``N``, the number of samples (math.prod: numpy's takes ~3 us on a tuple)."""
        return math.prod(self.lead)

    def chunk(self, first: int, stop: int) -> tuple[tuple[np.ndarray, ...] | None, np.ndarray]:
        """`base` and `addresses` of the samples ``first .. stop`` alone (a thread's share).

        Parameters
        ----------
        first, stop : int
            The samples, ``0 <= first <= stop <= n`` (flat indices).

        Returns
        -------
        base : tuple of 5 read-only ndarrays, or None
            `base` with each field that has a value per sample cut to those samples (a
            view); a field of one value for all as it is.
        addresses : ndarray of int64, shape (K, 8)
            `addresses` with each field of 3 values per sample moved on by ``first``
            samples (a new table of the same fields: valid while this object lives).

        The whole batch, ``0 .. n``, is `base` and `addresses` themselves.
        """
        if first == 0 and stop == self.n:
            return self.base, self.addresses
        base = None if self.base is None else tuple(
            a if a.size == w else a[first * w:stop * w]
            for a, w in zip(self.base, (9, 3, 3, 3, 3), strict=True))
        return base, self.addresses + first * self._sample_bytes

    @cached_property
    def _sample_bytes(self) -> np.ndarray:
        """`addresses`' step per sample in bytes at each address, 0 elsewhere (`chunk`)."""
        out = np.zeros_like(self.addresses)
        out[:, 2::2] = _ITEM * self.addresses[:, 3::2]  # a step of 0 or 3 values
        return out

    def _field(self, i: int, width: int) -> np.ndarray:
        assert self.base is not None, "only called with a base"
        a = self.base[i]
        return np.broadcast_to(a.reshape(-1, width), (self.n, width))

    @property
    def rotation(self) -> np.ndarray | None:
        """World <- base, (N, 3, 3), or None (identity)."""
        return None if self.base is None else self._field(0, 9).reshape(-1, 3, 3)

    def base_vectors(self) -> np.ndarray:
        """Position, angular velocity, angular acceleration, acceleration of ``A_0``.

        Shape (4, N, 3), world frame; the acceleration is without gravity.
        """
        return np.stack([self._field(i, 3) for i in range(1, 5)])

    @property
    def loads(self) -> np.ndarray:
        """(K, 3, N, 3): force, moment, point of each load per sample."""
        out = np.empty((len(self.joints), 3, self.n, 3))
        for i, values in enumerate(self.fields):
            out[i // 3, i % 3] = values.reshape(-1, 3)
        return out


def fixed_base() -> tuple[np.ndarray, ...]:
    """`Prepared.base` of a base fixed at the world's origin: identity, zeros."""
    out = (np.eye(3).reshape(-1),) + tuple(np.zeros(3) for _ in range(4))
    for a in out:
        a.setflags(write=False)
    return out


def _field(a: np.ndarray, full: tuple[int, ...], width: tuple[int, ...]) -> np.ndarray:
    """A read-only C-contiguous field of one sample or of all, flat.

    Without a copy when it has one of those shapes already.
    """
    if a.shape in (width, full + width) and a.flags.c_contiguous:
        out = a.reshape(-1)
    else:
        out = np.ascontiguousarray(np.broadcast_to(a, full + width)).reshape(-1)
    if out.flags.writeable:
        out = out.view()
        out.setflags(write=False)
    return out


#: How many sample shapes an object keeps the views of its fields for (`_flat_views`).
_VIEWS_KEPT = 4


def _flat_views(cache: dict, full: tuple[int, ...], arrays: tuple[np.ndarray, ...],
                shapes: tuple[tuple[tuple[int, ...], tuple[int, ...]], ...]
                ) -> tuple[tuple[np.ndarray, ...], tuple[int, ...]]:
    """`_field` of each array (its sample shape and width in ``shapes``), and addresses.

    The data address of each result. Kept in ``cache`` (an object's own, by ``full``)
    when every result is a view of its array: a layout, never values (the arrays are
    the object's and live with it; what is in them is read at each call), and used
    again only while its views are still of these arrays (an object copied or
    unpickled with its cache has other arrays). Copies (a field broadcast to ``full``)
    are made again at every call.
    """
    hit = cache.get(full)
    if hit is not None and all(f.base is a for f, a in zip(hit[0], arrays, strict=True)):
        return hit  # views of these very arrays (not of a copied or unpickled object's)
    flat = tuple(_field(a, lead, width) for a, (lead, width) in zip(arrays, shapes,
                                                                     strict=True))
    out = flat, tuple(int(f.__array_interface__["data"][0]) for f in flat)
    if all(f.base is a for f, a in zip(flat, arrays, strict=True)):
        if len(cache) >= _VIEWS_KEPT:
            cache.clear()
        cache[full] = out
    return out


def section_joint(structure, link: int, section: int) -> int:
    """The joint whose child frame carries section ``section`` of ``link`` (1-based)."""
    return structure.body.index(2 * (link - 1) + (section - 1))


def prepare(chain, lead: tuple[int, ...], loads: Sequence[Load] | None,
            base: BaseMotion | None) -> Prepared:
    """Check loads and base against a chain and a state's leading shape; frame-0 arrays.

    Raises
    ------
    LoadError
        A load on a link the chain does not have, an object that is not a `Load` or a
        `BaseMotion`, or sample shapes that do not broadcast with the state's ``lead``.
    """
    if isinstance(loads, Load) or not (loads is None or isinstance(loads, Sequence)):
        raise LoadError([f"loads = {loads!r} (must be a sequence of exolink.Load, e.g. "
                         "[load], or None)"])
    loads = () if loads is None else tuple(loads)
    again = _again(chain.structure, lead, loads, base)
    if again is not None:
        return again
    problems: list[str] = []
    shapes = []  # the sample shapes other than () and the state's, broadcast with its
    for k, load in enumerate(loads):
        if not isinstance(load, Load):
            problems.append(f"loads[{k}] = {load!r} (must be an exolink.Load)")
            continue
        if load.link > chain.n_links:
            problems.append(f"loads[{k}] {load.label}: link = {load.link} (the chain has "
                            f"{chain.n_links} link{'s' if chain.n_links > 1 else ''})")
        if load.sample_shape and load.sample_shape != lead:
            try:
                shapes.append(_broadcast(lead, load.sample_shape))
            except ValueError:
                problems.append(f"loads[{k}] {load.label}: sample shape {load.sample_shape} "
                                f"does not broadcast with the state's {lead}")
    if base is not None and not isinstance(base, BaseMotion):
        problems.append(f"base = {base!r} (must be an exolink.BaseMotion or None)")
    elif base is not None and base.sample_shape and base.sample_shape != lead:
        try:
            shapes.append(_broadcast(lead, base.sample_shape))
        except ValueError:
            problems.append(f"base: sample shape {base.sample_shape} does not broadcast "
                            f"with the state's {lead}")
    if problems:
        raise LoadError(problems)
    full = _broadcast(lead, *shapes) if shapes else lead
    st = chain.structure
    rows: list[list[int]] = []
    table: list[list[int]] = []
    fields: list[np.ndarray] = []
    size = 0
    for load in loads:
        flat, at_data = load._flat(full)
        head = [section_joint(st, load.link, load.section), int(load.world_point is not None)]
        row, entry = list(head), list(head)
        for part, at in zip(flat, at_data, strict=True):
            step = 0 if part.size == 3 else 3  # one value for all, or 3 per sample
            row += (size, step)
            entry += (at, step)
            size += part.size
        rows.append(row)
        table.append(entry)
        fields.extend(flat)
    joints, addresses = np.array([rows, table], dtype=np.int64).reshape(2, len(loads), 8)
    base_arr = None if base is None else base._flat(full)
    _LAST[0] = (st, lead, tuple(weakref.ref(load) for load in loads),
                None if base is None else weakref.ref(base), full, joints, addresses,
                tuple(at for row in table for at in row[2::2]))
    return Prepared(full, base_arr, joints, tuple(fields), addresses)


#: What `prepare` made last and from what: the chain's structure, the state's leading
#: shape, weak references to the loads and the base, the broadcast shape, the table and
#: the fields' addresses in it. Weak references and small tables only: it keeps none of
#: the loads' or the base's arrays alive.
_LAST: list[tuple | None] = [None]


def _again(structure, lead: tuple[int, ...], loads: tuple, base) -> Prepared | None:
    """`prepare`'s result as its last call made it, for the very same objects, or None.

    The checks depend on the chain's structure, the state's leading shape and the
    `Load` and `BaseMotion` objects alone (frozen, their arrays theirs), so the same
    objects pass them again; the table is used again only if each load's fields, as
    `Load._flat` gives them now (views of its own arrays, `_flat_views`), are at the
    addresses in it.
    """
    last = _LAST[0]
    if last is None or last[0] is not structure or last[1] != lead \
            or len(last[2]) != len(loads):
        return None
    _, _, refs, base_ref, full, joints, addresses, at_data = last
    if (base is not None) if base_ref is None else (base is None or base_ref() is not base):
        return None  # (a base freed since is not "no base": its weak reference gives None)
    fields: list[np.ndarray] = []
    now: list[int] = []
    for ref, load in zip(refs, loads, strict=True):
        if ref() is not load:
            return None
        flat, at = load._flat(full)
        fields.extend(flat)
        now.extend(at)
    if tuple(now) != at_data:
        return None
    return Prepared(full, None if base is None else base._flat(full), joints, tuple(fields),
                    addresses)


def in_frame0(prep: Prepared, g: float) -> tuple[np.ndarray | None, np.ndarray]:
    """What the kernels compute from `Prepared`, for the numpy reference.

    The base's ``omega_0, domega_0, acc_0`` (N, 9) and the loads' force, moment and
    point (N, K, 9) in frame 0 (a world point from ``A_0``; a link point as it is).
    """
    values = np.ascontiguousarray(prep.loads.transpose(2, 0, 1, 3)).reshape(
        prep.n, len(prep.joints), 9)
    if prep.base is None:
        return None, values
    R = prep.rotation
    assert R is not None, "a base has a rotation"
    vec = prep.base_vectors()
    base = np.concatenate([np.einsum("nji,nj->ni", R, v) for v in vec[1:]], axis=1)
    base[:, 6:9] += g * R[:, 2, :]  # R^T (a + g e_z)
    for k, world in enumerate(prep.joints[:, 1]):
        values[:, k, 0:3] = np.einsum("nji,nj->ni", R, values[:, k, 0:3])
        values[:, k, 3:6] = np.einsum("nji,nj->ni", R, values[:, k, 3:6])
        if world:
            values[:, k, 6:9] = np.einsum("nji,nj->ni", R, values[:, k, 6:9] - vec[0])
    return base, values


def broadcast_states(arrays: list[np.ndarray], lead: tuple[int, ...],
                     full: tuple[int, ...]) -> list[np.ndarray]:
    """Flat state arrays ``(N, dof)`` of leading shape ``lead`` broadcast to ``full``."""
    if lead == full:
        return arrays
    n = int(np.prod(full, dtype=np.int64))
    return [np.broadcast_to(a.reshape(lead + a.shape[-1:]), full + a.shape[-1:])
            .reshape(n, a.shape[-1]) for a in arrays]


def to_world(prep: Prepared, wrench0: np.ndarray) -> np.ndarray:
    """Base reactions ``(N, 6)`` (force, moment about ``A_0``) from frame 0 to the world."""
    if prep.rotation is None:
        return wrench0
    out = np.empty_like(wrench0)
    out[:, :3] = np.einsum("nij,nj->ni", prep.rotation, wrench0[:, :3])
    out[:, 3:] = np.einsum("nij,nj->ni", prep.rotation, wrench0[:, 3:])
    return out


# --- loads that change with the state -------------------------------------------------


@dataclass(frozen=True, eq=False)
class LoadsFunction:
    """Loads that depend on the state: ``function(t, q, qd) -> sequence of Load``.

    `exolink.simulate` takes ``loads`` as a sequence of `Load` (constant), a plain
    callable of time ``loads(t) -> sequence of Load`` (a loads table, say), or this
    wrapper around a callable of time and state (an interaction force from a spring
    between the wearer and the link, say). The wrapper tells the two callables apart
    explicitly, without inspecting signatures.

    Parameters
    ----------
    function : callable
        ``(t [s], q (dof,) [rad, m], qd (dof,) [rad/s, m/s]) -> sequence of Load``,
        each load's arrays of shape (3,) [N, N*m, m].
    t_range : (float, float), optional
        The times on which it is defined [s]; default all.
    breaks : tuple of float, optional
        Times where the loads are not smooth [s] (the integrator restarts there).
    """

    function: Any
    t_range: tuple[float, float] = (-np.inf, np.inf)
    breaks: tuple[float, ...] = ()

    def __call__(self, t: float, q: np.ndarray, qd: np.ndarray) -> Sequence[Load]:
        """The loads at time ``t`` [s] and state ``q`` [rad, m], ``qd`` [rad/s, m/s]."""
        return self.function(t, q, qd)
