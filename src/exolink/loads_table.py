"""A loads table: external loads sampled in time, read from a CSV (``docs/loads.md``).

The file has a ``t`` column [s] and, per load ``<name>``, the columns

- ``<name>.link`` and ``<name>.section``: the link (from 1) and its rigid section (1
  proximal, 2 distal), the same integer on every row;
- optionally ``<name>.attachment``: the attachment of that link (from 1) the load acts
  on; then ``<name>.section`` may be omitted (the attachment's section) and the point
  columns are an offset from the attachment's centre of mass (default 0);
- the point of application, exactly one of ``<name>.px_m, <name>.py_m, <name>.pz_m``
  (in the link's frame, from the section's proximal end) and ``<name>.wx_m,
  <name>.wy_m, <name>.wz_m`` (in the world frame, e.g. a centre of pressure);
- the force ``<name>.Fx_N, <name>.Fy_N, <name>.Fz_N`` (world frame, required) and the
  free moment ``<name>.Mx_Nm, <name>.My_Nm, <name>.Mz_Nm`` (world frame, optional: 0).

`read_loads` reads it into a `LoadsTable`, a callable of time that gives the loads as
`exolink.Load` objects, interpolated *linearly* between the rows (a ground reaction
jumps at heel strike and toe-off: a cubic spline would overshoot there and give, e.g.,
a pulling ground; linear interpolation never leaves the range of two neighbouring
rows, keeps a zero phase exactly zero and returns the file's values at its times).
"""

from __future__ import annotations

import os
import re
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .errors import LoadError, TableError
from .io.tables import read_table
from .loads import Load

if TYPE_CHECKING:
    from .model import Chain

__all__ = ["FIELDS", "LoadsTable", "TableLoad", "read_loads"]

#: The fields of a load's columns, ``<name>.<field>``, and what each is.
FIELDS = {
    "link": "the link, from 1 (an integer, the same on every row)",
    "section": "1 proximal or 2 distal (an integer, the same on every row)",
    "attachment": "the attachment of the link, from 1 (an integer, the same on every "
                  "row; optional)",
    "px_m": "point, link frame [m]", "py_m": "point, link frame [m]",
    "pz_m": "point, link frame [m]",
    "wx_m": "world point [m]", "wy_m": "world point [m]", "wz_m": "world point [m]",
    "Fx_N": "force, world frame [N]", "Fy_N": "force, world frame [N]",
    "Fz_N": "force, world frame [N]",
    "Mx_Nm": "free moment, world frame [N*m]", "My_Nm": "free moment, world frame [N*m]",
    "Mz_Nm": "free moment, world frame [N*m]",
}
_GROUPS = {"point": ("px_m", "py_m", "pz_m"), "world_point": ("wx_m", "wy_m", "wz_m"),
           "force": ("Fx_N", "Fy_N", "Fz_N"), "moment": ("Mx_Nm", "My_Nm", "Mz_Nm")}
#: A load's name: a letter, then letters, digits or ``_``.
LOAD_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]*")
_COLUMN = re.compile(r"(?P<name>[A-Za-z][A-Za-z0-9_]*)\.(?P<field>[A-Za-z_]+)")


@dataclass(frozen=True, eq=False)
class TableLoad:
    """One load of a `LoadsTable`: its section and its sampled columns.

    Attributes
    ----------
    name : str
        The load's name (the prefix of its columns).
    link : int
        The link, from 1.
    section : int or None
        1 (proximal) or 2 (distal); None for a load on an attachment whose file gives
        no section (the attachment's, `LoadsTable.for_chain`).
    where : str
        ``"point"`` (link frame) or ``"world_point"`` (world frame).
    point : ndarray, shape (N, 3)
        The point of application at the table's times [m]; for a load on an attachment
        (before `LoadsTable.for_chain`), the offset from its centre of mass, link
        frame [m].
    force : ndarray, shape (N, 3)
        World frame [N].
    moment : ndarray, shape (N, 3)
        World frame [N*m] (zeros where the file has no moment columns).
    attachment : int or None
        The attachment of the link, from 1, that the load acts on; None: the section.
    """

    name: str
    link: int
    section: int | None
    where: str
    point: np.ndarray
    force: np.ndarray
    moment: np.ndarray
    attachment: int | None = None


class LoadsTable:
    """External loads sampled in time, interpolated linearly; a callable of ``t``.

    Parameters
    ----------
    t : array_like, shape (N,)
        Strictly increasing times [s], N >= 2.
    loads : sequence of TableLoad
        The loads, each with arrays of shape (N, 3).
    source : str, optional
        Names the table in messages (the file).

    Calling the table, ``table(t)`` with ``t`` of shape ``(...)`` [s], gives one
    `exolink.Load` per load (named by its columns' prefix) whose arrays have shape
    ``t.shape + (3,)``: pass them as ``loads=`` to the dynamics.
    """

    def __init__(self, t: ArrayLike, loads: Sequence[TableLoad], *, source: str = "loads"):
        self.t = np.asarray(t, dtype=float)
        self.loads = tuple(loads)
        self.source = source
        if self.t.ndim != 1 or self.t.size < 2 or not np.all(np.diff(self.t) > 0):
            raise TableError(f"{source}: t must be N >= 2 strictly increasing times [s]")
        for load in self.loads:
            for key in ("point", "force", "moment"):
                if getattr(load, key).shape != (self.t.size, 3):
                    raise TableError(f"{source}: load {load.name!r}: {key} has shape "
                                     f"{getattr(load, key).shape}, not ({self.t.size}, 3)")

    @property
    def t_range(self) -> tuple[float, float]:
        """The first and the last time of the table [s]."""
        return float(self.t[0]), float(self.t[-1])

    @property
    def names(self) -> tuple[str, ...]:
        """The loads' names, in the file's order."""
        return tuple(load.name for load in self.loads)

    def _tolerance(self) -> float:
        return 1e-12 * max(1.0, abs(self.t[0]), abs(self.t[-1]))

    def check_span(self, t_start: float, t_end: float, *, what: str = "the motion") -> None:
        """Raise `LoadError` unless the table covers ``[t_start, t_end]`` [s].

        Parameters
        ----------
        t_start, t_end : float
            The interval that must be covered [s] (within 1e-12 relative).
        what : str
            Names the interval in the message.
        """
        lo, hi = self.t_range
        tol = self._tolerance()
        if t_start < lo - tol or t_end > hi + tol:
            raise LoadError(f"{self.source}: t spans [{lo!r}, {hi!r}] s, which does not "
                            f"cover {what} [{float(t_start)!r}, {float(t_end)!r}] s")

    def check_chain(self, chain: Chain) -> None:
        """Raise `LoadError` for every load on a link or attachment ``chain`` lacks.

        Each problem names the file, the load, the column and the value: a link the
        chain does not have, an attachment the link does not have, or a section that is
        not the attachment's.

        Parameters
        ----------
        chain : Chain
            The chain the loads act on.
        """
        problems = []
        for load in self.loads:
            if load.link > chain.n_links:
                problems.append(f"{self.source}: load {load.name!r}: column {load.name}.link "
                                f"= {load.link} (the chain has {chain.n_links} "
                                f"link{'s' if chain.n_links > 1 else ''})")
                continue
            if load.attachment is None:
                continue
            held = chain.links[load.link - 1].attachments
            if load.attachment > len(held):
                has = f"{len(held)} attachment{'s' if len(held) != 1 else ''}"
                problems.append(f"{self.source}: load {load.name!r}: column "
                                f"{load.name}.attachment = {load.attachment} (link "
                                f"{load.link} has {has})")
                continue
            own = 1 if held[load.attachment - 1].section == "proximal" else 2
            if load.section is not None and load.section != own:
                problems.append(f"{self.source}: load {load.name!r}: column "
                                f"{load.name}.section = {load.section} (attachment "
                                f"{load.attachment} of link {load.link} is on section {own}; "
                                "omit the column or give that)")
        if problems:
            raise LoadError(problems)

    def for_chain(self, chain: Chain) -> LoadsTable:
        """The table checked against ``chain``, its loads on attachments made plain.

        A load on an attachment becomes the load on the attachment's section at its
        centre of mass plus the file's offset (as `exolink.Load.at_attachment`); the
        other loads are as they are.

        Parameters
        ----------
        chain : Chain
            The chain the loads act on.

        Returns
        -------
        LoadsTable
            A table without attachment loads, callable without the chain.

        Raises
        ------
        LoadError
            As `check_chain`.
        """
        self.check_chain(chain)
        loads = []
        for load in self.loads:
            if load.attachment is not None:
                a = chain.links[load.link - 1].attachments[load.attachment - 1]
                load = replace(load, section=1 if a.section == "proximal" else 2,
                               point=load.point + np.asarray(a.position, dtype=float),
                               attachment=None)
            loads.append(load)
        return LoadsTable(self.t, loads, source=self.source)

    def __call__(self, t: ArrayLike) -> list[Load]:
        """The loads at times ``t`` [s], shape ``(...)``: arrays ``t.shape + (3,)``.

        Raises
        ------
        LoadError
            At a time outside `t_range` (not finite, or before or after the table).
        """
        t = np.asarray(t, dtype=float)
        if t.size:
            bad = ~np.isfinite(t)
            if np.any(bad):
                raise LoadError(f"{self.source}: t = {float(t[bad].flat[0])!r} s is not finite")
            self.check_span(float(t.min()), float(t.max()), what="the times asked for")
        tt = np.clip(t, self.t[0], self.t[-1]).reshape(-1)
        out = []
        for load in self.loads:
            if load.attachment is not None or load.section is None:
                raise LoadError(f"{self.source}: load {load.name!r} is on attachment "
                                f"{load.attachment} of link {load.link}: give the table its "
                                "chain first (LoadsTable.for_chain)")
            arrays = {key: np.stack([np.interp(tt, self.t, getattr(load, key)[:, k])
                                     for k in range(3)], axis=-1).reshape(t.shape + (3,))
                      for key in ("point", "force", "moment")}
            point = arrays.pop("point")
            out.append(Load(load.link, load.section, **{load.where: point}, **arrays,
                            name=load.name))
        return out


def read_loads(path: str | os.PathLike) -> LoadsTable:
    """Read a loads table (CSV, ``docs/loads.md``).

    Parameters
    ----------
    path : path-like
        A CSV with a ``t`` column [s] and the columns ``<name>.<field>`` of each load
        (`FIELDS`).

    Returns
    -------
    LoadsTable

    Raises
    ------
    TableError
        The file cannot be read, a value is not a finite number (its line and column
        named), or the times do not increase strictly.
    LoadError
        Naming the file, the load, the column and the value: an unknown column, a
        missing or incomplete group of columns, both or neither of the point and the
        world point, a link or section that is not a valid integer or changes between
        rows; a world point on an attachment.
    """
    source = str(path)
    cols = read_table(path, required=("t",))
    t = cols.pop("t")
    if t.size < 2:
        raise TableError(f"{source}: {t.size} row(s); a loads table needs at least 2 times")
    steps = np.diff(t)
    if not np.all(steps > 0):
        k = int(np.argmin(steps > 0))
        raise TableError(f"{source}: times must increase strictly; t = {float(t[k + 1])!r} s "
                         f"(line {k + 3}) follows t = {float(t[k])!r} s")
    problems: list[str] = []
    found: dict[str, dict[str, np.ndarray]] = {}
    for column, values in cols.items():
        m = _COLUMN.fullmatch(column)
        if m is None or m["field"] not in FIELDS:
            problems.append(f"{source}: column {column!r} is unknown (expected t and "
                            f"<name>.<field>, field one of {', '.join(FIELDS)})")
            continue
        found.setdefault(m["name"], {})[m["field"]] = values
    loads = []
    for name, fields in found.items():
        load = _load(source, name, fields, problems)
        if load is not None:
            loads.append(load)
    if not found and not problems:
        problems.append(f"{source}: no load columns (expected <name>.link, <name>.section, "
                        "<name>.Fx_N, ...)")
    if problems:
        raise LoadError(problems)
    return LoadsTable(t, loads, source=source)


def _integer(source: str, name: str, field: str, values: np.ndarray, allowed: str,
             ok, problems: list[str]) -> int | None:
    first = float(values[0])
    changed = np.flatnonzero(values != first)
    if changed.size:
        k = int(changed[0])
        problems.append(f"{source}: load {name!r}: column {name}.{field} = {float(values[k])!r} "
                        f"at line {k + 2} differs from {first!r} at line 2 (must be the same "
                        "on every row)")
        return None
    if first != int(first) or not ok(int(first)):
        problems.append(f"{source}: load {name!r}: column {name}.{field} = {first!r} "
                        f"(must be {allowed})")
        return None
    return int(first)


def _load(source: str, name: str, fields: dict[str, np.ndarray],
          problems: list[str]) -> TableLoad | None:
    before = len(problems)
    on_attachment = "attachment" in fields
    got: dict[str, int | None] = {}
    for field, allowed, ok in (("link", "an integer >= 1", lambda v: v >= 1),
                               ("section", "1, proximal, or 2, distal", lambda v: v in (1, 2)),
                               ("attachment", "an integer >= 1", lambda v: v >= 1)):
        if field not in fields:
            if field == "link" or (field == "section" and not on_attachment):
                problems.append(f"{source}: load {name!r}: column {name}.{field} is missing "
                                f"({FIELDS[field]})")
            continue
        got[field] = _integer(source, name, field, fields[field], allowed, ok, problems)
    link, section, attachment = (got.get(k) for k in ("link", "section", "attachment"))
    groups: dict[str, np.ndarray] = {}
    for group, keys in _GROUPS.items():
        present = [k for k in keys if k in fields]
        if not present:
            continue
        if len(present) < 3:
            missing = ", ".join(f"{name}.{k}" for k in keys if k not in fields)
            problems.append(f"{source}: load {name!r}: column(s) {missing} missing (the "
                            f"{group.replace('_', ' ')} needs all three)")
            continue
        groups[group] = np.column_stack([fields[k] for k in keys])
    if "force" not in groups and not any(k in fields for k in _GROUPS["force"]):
        problems.append(f"{source}: load {name!r}: columns {name}.Fx_N, {name}.Fy_N, "
                        f"{name}.Fz_N are missing (the force, world frame [N])")
    has_point = any(k in fields for k in _GROUPS["point"])
    has_world = any(k in fields for k in _GROUPS["world_point"])
    if on_attachment:
        if has_world:
            problems.append(f"{source}: load {name!r}: columns {name}.wx_m, {name}.wy_m, "
                            f"{name}.wz_m with {name}.attachment (a load on an attachment "
                            f"takes an offset {name}.px_m, {name}.py_m, {name}.pz_m from its "
                            "centre of mass, or none)")
    elif has_point == has_world:
        given = "both" if has_point else "neither"
        problems.append(f"{source}: load {name!r}: {given} of the point ({name}.px_m, "
                        f"{name}.py_m, {name}.pz_m) and the world point ({name}.wx_m, "
                        f"{name}.wy_m, {name}.wz_m) given (exactly one must be)")
    if len(problems) > before:
        return None
    assert link is not None and (section is not None or on_attachment)  # no problem added
    where = "point" if has_point or on_attachment else "world_point"
    n = len(fields["link"])
    return TableLoad(name=name, link=link, section=section, where=where,
                     point=groups.get(where, np.zeros((n, 3))), force=groups["force"],
                     moment=groups.get("moment", np.zeros((n, 3))), attachment=attachment)
