"""A C3D trial read through ``ezc3d``: points, analog channels, parameters, times.

`read_c3d` opens the file once and keeps what exolink uses: the 3-D points (markers and
model outputs such as Plug-in Gait's ``LHipAngles``), the analog channels (force plates),
the parameter groups and the time of every frame. ``ezc3d`` is an optional dependency
(``pip install "exolink[gait]"``); it is imported on first use.

Times follow the C3D header: point frame ``k`` (from 0 in the arrays) is at
``(first_frame + k) / rate`` [s], with ``first_frame`` the header's (from 0), so event
times, which C3D stores in seconds of the whole capture, line up with the frames. Analog
sample ``j`` is at ``first_frame / rate + j / analog_rate``.

Within `one_read_per_file` (a sweep reading its ``[[motions]]``: a gait set's cycles and
their loads from one trial) `read_c3d` parses each file once: a trial asked for again is
a copy of the one read, while the file's path, size, modification and change times and
inode are those it had when read (a file changed meanwhile is read afresh). Outside it,
every call reads the file.
"""

from __future__ import annotations

import contextlib
import copy
import os
import tempfile
from collections.abc import Iterator
from contextvars import ContextVar
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import MotionError, TableError
from ..io.tables import read_bytes
from .c3d_check import check_c3d

__all__ = ["C3DTrial", "one_read_per_file", "read_c3d"]


@dataclass(frozen=True, eq=False)
class C3DTrial:
    """The content of a C3D file that exolink uses.

    Attributes
    ----------
    source : str
        The file, for messages.
    point_rate : float
        Frames per second of the points [Hz].
    first_frame : int
        The header's first frame (from 0): frame ``k`` of the arrays is at
        ``(first_frame + k) / point_rate`` [s].
    point_labels : tuple of str
        The labels of the points (``POINT:LABELS``), stripped.
    points : ndarray, shape (frames, len(point_labels), 3)
        The points' values in the file's units (``POINT:UNITS`` for markers, degrees for
        angle outputs); NaN where the file marks a point as missing.
    point_units : str
        ``POINT:UNITS`` (``"mm"`` or ``"m"``), the unit of markers and plate corners.
    analog_rate : float
        Samples per second of the analog channels [Hz] (0 without analogs).
    analog_labels : tuple of str
        The analog channels' labels, stripped.
    analogs : ndarray, shape (len(analog_labels), samples)
        The channels in their units (``ezc3d`` applies ``SCALE``, ``OFFSET`` and
        ``GEN_SCALE``).
    analog_units : tuple of str
        ``ANALOG:UNITS`` per channel (``""`` where the file has none).
    parameters : dict
        ``{group: {parameter: value}}`` of the file, as ``ezc3d`` gives them.
    """

    source: str
    point_rate: float
    first_frame: int
    point_labels: tuple[str, ...]
    points: np.ndarray
    point_units: str
    analog_rate: float
    analog_labels: tuple[str, ...]
    analogs: np.ndarray
    analog_units: tuple[str, ...]
    parameters: dict[str, dict[str, Any]]

    @property
    def point_times(self) -> np.ndarray:
        """The time of every point frame [s], shape (frames,)."""
        frames = self.points.shape[0]
        return (self.first_frame + np.arange(frames)) / self.point_rate

    @property
    def analog_times(self) -> np.ndarray:
        """The time of every analog sample [s], shape (samples,)."""
        return self.first_frame / self.point_rate + np.arange(self.analogs.shape[1]) \
            / self.analog_rate

    @property
    def length_scale(self) -> float:
        """Metres per unit of ``POINT:UNITS`` (1e-3 for ``mm``, 1 for ``m``).

        Raises
        ------
        TableError
            For another unit (named, with the units exolink knows).
        """
        scales = {"mm": 1e-3, "m": 1.0, "cm": 1e-2}
        if self.point_units not in scales:
            raise TableError(f"{self.source}: POINT:UNITS = {self.point_units!r} (exolink "
                             f"reads {', '.join(scales)})")
        return scales[self.point_units]

    def point(self, label: str) -> np.ndarray:
        """One point's values over the frames, shape (frames, 3), in the file's units.

        Parameters
        ----------
        label : str
            The point's label (``POINT:LABELS``), e.g. ``"LHipAngles"``; matched exactly
            after stripping spaces, or after a subject prefix ``"Name:"``.

        Raises
        ------
        MotionError
            When the file has no such point: the message lists the labels it has.
        """
        for k, have in enumerate(self.point_labels):
            if have == label or have.rpartition(":")[2] == label:
                return self.points[:, k, :]
        raise MotionError(f"{self.source}: no point {label!r} (the file has "
                          f"{_listing(self.point_labels)})")

    def parameter(self, group: str, name: str, default: Any = None) -> Any:
        """The value of parameter ``group:name``, or ``default`` when the file lacks it.

        Parameters
        ----------
        group, name : str
            Upper-case C3D names, e.g. ``"FORCE_PLATFORM"``, ``"CORNERS"``.
        default : object
            What to return for a missing parameter.
        """
        found = self.parameters.get(group, {}).get(name)
        return default if found is None else found["value"]


def _listing(labels: tuple[str, ...], limit: int = 40) -> str:
    if not labels:
        return "none"
    shown = ", ".join(labels[:limit])
    return shown + (f", ... ({len(labels)} in all)" if len(labels) > limit else "")


def _ezc3d():
    try:
        import ezc3d
    except ImportError:
        raise TableError("reading C3D files needs ezc3d: pip install \"exolink[gait]\"") from None
    return ezc3d


_TRIALS: ContextVar[dict[tuple, C3DTrial] | None] = ContextVar("exolink_c3d_trials",
                                                               default=None)


@contextlib.contextmanager
def one_read_per_file() -> Iterator[None]:
    """Within the block (or the function it decorates), `read_c3d` reads each file once.

    The trials are kept until the outermost block ends, keyed by the path as given, the
    file's real path and its ``os.stat`` (device, inode, size, modification and change
    times in ns); each call returns a copy, so nothing a caller changes reaches another.
    """
    if _TRIALS.get() is not None:  # an outer block keeps them
        yield
        return
    token = _TRIALS.set({})
    try:
        yield
    finally:
        _TRIALS.reset(token)


def _stat_key(path: str | os.PathLike) -> tuple | None:
    """What identifies the file's content for `one_read_per_file`; None if not a file."""
    try:
        st = os.stat(path)
    except OSError:
        return None
    return (str(path), os.path.realpath(path), st.st_dev, st.st_ino, st.st_size,
            st.st_mtime_ns, st.st_ctime_ns)


def _copy(trial: C3DTrial) -> C3DTrial:
    return replace(trial, points=trial.points.copy(), analogs=trial.analogs.copy(),
                   parameters=copy.deepcopy(trial.parameters))


def read_c3d(path: str | os.PathLike) -> C3DTrial:
    """Read a C3D file (once per file within `one_read_per_file`).

    Parameters
    ----------
    path : path-like
        The ``.c3d`` file.

    Returns
    -------
    C3DTrial

    Raises
    ------
    TableError
        The file does not exist or is not a C3D file ``ezc3d`` can read (one line
        naming it), or ``ezc3d`` is not installed.
    """
    trials = _TRIALS.get()
    if trials is None:
        return _read(path)
    key = _stat_key(path)
    if key is not None and key in trials:
        return _copy(trials[key])
    trial = _read(path)
    if key is not None and _stat_key(path) == key:  # unchanged while it was read
        trials[key] = _copy(trial)
    return trial


def _read(path: str | os.PathLike) -> C3DTrial:
    """`read_c3d` itself: the file parsed by ``ezc3d``."""
    source = str(path)
    if not os.path.lexists(path):
        raise TableError(f"{source}: no such file")
    data = read_bytes(path)  # a regular file within the input size limit
    check_c3d(data, source)  # its structure, before ezc3d trusts it
    ezc3d = _ezc3d()
    with tempfile.TemporaryDirectory(prefix="exolink-c3d-") as folder:
        copy = Path(folder) / "trial.c3d"  # ezc3d reads the very bytes checked
        copy.write_bytes(data)
        try:
            c3d = ezc3d.c3d(str(copy))
        except (RuntimeError, ValueError, OSError, IndexError) as exc:
            first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            first = first.replace(str(copy), source)
            raise TableError(f"{source}: not a readable C3D file ({first})") from None
    params = {group: dict(c3d["parameters"][group]) for group in c3d["parameters"]}
    header = c3d["header"]["points"]
    raw = np.asarray(c3d["data"]["points"], dtype=float)  # (4, points, frames)
    points = np.moveaxis(raw[:3], 0, -1).transpose(1, 0, 2)  # (frames, points, 3)
    analogs = np.asarray(c3d["data"]["analogs"], dtype=float)
    analogs = analogs[0] if analogs.ndim == 3 else analogs.reshape(0, 0)

    def texts(group: str, name: str) -> tuple[str, ...]:
        value = params.get(group, {}).get(name, {}).get("value", [])
        return tuple(str(v).strip() for v in value)

    point_units = texts("POINT", "UNITS")
    analog_rate = params.get("ANALOG", {}).get("RATE", {}).get("value", [0.0])
    labels = texts("ANALOG", "LABELS")[: analogs.shape[0]]
    units = texts("ANALOG", "UNITS")
    units = tuple(units[k] if k < len(units) else "" for k in range(len(labels)))
    return C3DTrial(
        source=source, point_rate=float(header["frame_rate"]),
        first_frame=int(header["first_frame"]),
        point_labels=texts("POINT", "LABELS")[: points.shape[1]], points=points,
        point_units=point_units[0] if point_units else "mm",
        analog_rate=float(analog_rate[0]) if len(analog_rate) else 0.0,
        analog_labels=labels, analogs=analogs, analog_units=units, parameters=params)
