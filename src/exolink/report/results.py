"""The results in an output folder that a report is built from.

A report has a section for every result present: the controls of ``exolink paper`` or
``exolink synthesize`` (``controls.csv`` with ``summary.json``), a simulation
(``states.csv``, with ``simulation.json`` when ``exolink simulate`` wrote it) and a
sizing run (``requirements.csv``, ``selection.csv``, ``operating_points.csv``, in the
folder itself or in its ``sizing/`` folder), and beside the controls the gait outputs
(``gait.csv``: % gait, named joint moments, per-kg columns; ``docs/gait.md``). A folder
with none of them, or with one file of a set but not the others, is reported naming the
missing file.
"""

from __future__ import annotations

import csv
import io
import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import TableError
from ..io.tables import read_table, read_text
from ..synthesis import Controls

__all__ = ["SIZING_FILES", "Results", "read_results"]

#: The files of a sizing run that a report reads.
SIZING_FILES = ("requirements.csv", "selection.csv", "operating_points.csv")


@dataclass(frozen=True, eq=False)
class Results:
    """The results found in one output folder; None where a result is absent.

    Parameters
    ----------
    folder : Path
        The output folder.
    controls : Controls or None
        ``controls.csv``: ``t`` [s], ``q`` [rad, m], ``Q`` [N*m, N] (``qd``, ``qdd`` NaN).
    summary : dict or None
        ``summary.json`` as read (peaks, times [s], RMS per force).
    states : dict of str to ndarray or None
        ``states.csv`` by column, each of shape (N,) (SI units, as `Simulation.columns`).
    simulation : dict or None
        ``simulation.json``: the run's ``status``, ``message`` and figures.
    sizing : dict of str to list of dict or None
        The sizing CSVs by file name, each a list of rows (column name to text).
    sizing_folder : Path or None
        Where the sizing files are (``folder`` or ``folder/sizing``).
    gait : dict of str to ndarray or None
        ``gait.csv`` by column, each of shape (N,), the rows of ``controls.csv``: ``t``
        [s], ``gait_percent`` [%] of a gait cycle, moments [N*m], per kg [N*m/kg, N/kg].
    """

    folder: Path
    controls: Controls | None
    summary: dict[str, Any] | None
    states: dict[str, np.ndarray] | None
    simulation: dict[str, Any] | None
    sizing: dict[str, list[dict[str, str]]] | None
    sizing_folder: Path | None
    gait: dict[str, np.ndarray] | None = None


def _json(path: Path) -> dict[str, Any]:
    try:
        doc = json.loads(read_text(path))
    except json.JSONDecodeError as exc:
        raise TableError(f"{path}: not JSON ({exc.msg} at line {exc.lineno})") from None
    if not isinstance(doc, dict):
        raise TableError(f"{path}: a JSON object expected")
    return doc


def _rows(path: Path) -> list[dict[str, str]]:
    return list(csv.DictReader(io.StringIO(read_text(path))))


def _sizing_folder(folder: Path) -> Path | None:
    """The folder holding a sizing run's files (any of them), or None."""
    for where in (folder, folder / "sizing"):
        if any((where / name).is_file() for name in SIZING_FILES):
            return where
    return None


def read_results(folder: str | os.PathLike) -> Results:
    """Read the results of an output folder for a report.

    Parameters
    ----------
    folder : str or path-like
        What ``exolink paper``, ``synthesize``, ``simulate`` or ``size`` wrote.

    Returns
    -------
    Results

    Raises
    ------
    TableError
        One line naming the folder and the missing file: no folder, no result at all, a
        ``summary.json`` without its ``controls.csv`` (or the other way round), a sizing
        run without one of `SIZING_FILES`, a ``gait.csv`` whose times are not those of
        ``controls.csv``; or naming a file that cannot be read.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise TableError(f"{folder}: no such folder")
    pair = {name: (folder / name).is_file() for name in ("controls.csv", "summary.json")}
    if any(pair.values()) and not all(pair.values()):
        missing = next(name for name, there in pair.items() if not there)
        other = next(name for name, there in pair.items() if there)
        raise TableError(f"{folder}: {missing} is missing ({other} is there)")
    sizing_folder = _sizing_folder(folder)
    if sizing_folder is not None:
        for name in SIZING_FILES:
            if not (sizing_folder / name).is_file():
                raise TableError(f"{sizing_folder}: {name} of the sizing run is missing")
    has_states = (folder / "states.csv").is_file()
    if not (pair["controls.csv"] or has_states or sizing_folder is not None):
        raise TableError(f"{folder}: no results to report: controls.csv (exolink paper, "
                         "synthesize), states.csv (simulate), requirements.csv (size) or "
                         "results/part-*.parquet (sweep) is missing")
    simulation_file = folder / "simulation.json"
    controls = Controls.read_csv(folder / "controls.csv") if pair["controls.csv"] else None
    gait = None
    if controls is not None and (folder / "gait.csv").is_file():
        gait = read_table(folder / "gait.csv", required=("t",))
        if gait["t"].shape != controls.t.shape or not np.allclose(gait["t"], controls.t):
            raise TableError(f"{folder / 'gait.csv'}: column t is not that of controls.csv "
                             f"({len(gait['t'])} rows, controls.csv {len(controls.t)})")
    return Results(
        folder=folder,
        controls=controls,
        summary=_json(folder / "summary.json") if pair["summary.json"] else None,
        states=read_table(folder / "states.csv", required=("t", "E", "W")) if has_states
        else None,
        simulation=_json(simulation_file) if has_states and simulation_file.is_file()
        else None,
        sizing=None if sizing_folder is None
        else {name: _rows(sizing_folder / name) for name in SIZING_FILES},
        sizing_folder=sizing_folder, gait=gait)
