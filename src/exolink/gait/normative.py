"""Normative bands (mean +- SD by % gait) from CSV or Vicon ``.gcd`` files, and comparisons.

**CSV** (``docs/gait.md``): a ``gait_percent`` column [%, 0..100, increasing] and, per
curve, ``<name>_mean`` and ``<name>_sd`` in the curve's unit; ``<name>`` is the column it
is compared with (``ankle_plantarflexor_moment_Nmkg``, ``knee_extensor_moment_Nmkg``,
``M_beta_1_Nmkg``, ...), in that column's unit and sign.

**GCD** (the CAMARC DST "gait cycle data" lexicon that Vicon Clinical Manager and Polygon
write for normal data): plain text; a line ``!<Variable>`` starts a variable, each
following line until the next ``!`` holds its mean and standard deviation at one sample;
the samples span the gait cycle evenly, 0 % to 100 % (51 samples: every 2 %). Lines
starting with ``#`` (the ``#!DST`` header) and empty lines are skipped. A variable keeps
its file name unless ``names`` maps it to an exolink column (``{"RightAnkleMoment":
"ankle_plantarflexor_moment_Nmkg"}``); its values are taken in the unit and sign of that
column.

`compare` sets a curve against a band: Pearson's correlation with the mean, the ratio
of the peaks (``max |curve| / max |mean|``), the RMS difference and the share of the cycle
inside mean +- SD.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..checks import text_float
from ..errors import TableError
from ..io.tables import read_table, read_text
from ..names import GAIT_PERCENT, is_torque, per_kg

__all__ = ["NormativeBand", "band_columns", "compare", "compare_many", "read_gcd",
           "read_normative", "read_normative_csv"]


@dataclass(frozen=True, eq=False)
class NormativeBand:
    """A normative curve: mean and standard deviation over the gait cycle.

    Attributes
    ----------
    name : str
        The exolink column it describes.
    percent : ndarray, shape (K,)
        % gait, increasing, within [0, 100].
    mean, sd : ndarray, shape (K,)
        The mean and the standard deviation (>= 0), in the column's unit.
    source : str
        The file.
    """

    name: str
    percent: np.ndarray
    mean: np.ndarray
    sd: np.ndarray
    source: str


def _band(source: str, name: str, percent: np.ndarray, mean: np.ndarray, sd: np.ndarray
          ) -> NormativeBand:
    for what, values in (("mean", mean), ("sd", sd)):
        bad = ~np.isfinite(values)
        if np.any(bad):
            k = int(np.argmax(bad))
            raise TableError(f"{source}: {name} {what} at {percent[k]:g} % gait is "
                             f"{float(values[k])!r} (not a number)")
    if np.any(sd < 0):
        k = int(np.argmax(sd < 0))
        raise TableError(f"{source}: {name} sd at {percent[k]:g} % gait is {float(sd[k])!r} "
                         "(< 0)")
    return NormativeBand(name=name, percent=percent, mean=mean, sd=sd, source=source)


def read_normative_csv(path: str | os.PathLike) -> dict[str, NormativeBand]:
    """The bands of a normative CSV (module docstring), by column name.

    Parameters
    ----------
    path : path-like
        The CSV file.

    Returns
    -------
    dict of str to NormativeBand

    Raises
    ------
    TableError
        No ``gait_percent`` column, percentages outside [0, 100] or not increasing, a
        ``_mean`` without its ``_sd`` (or the reverse), another column, a value that is
        not a number or a negative SD; each naming the file and the column.
    """
    source = str(path)
    cols = read_table(path, required=(GAIT_PERCENT,))
    percent = cols.pop(GAIT_PERCENT)
    if np.any(~np.isfinite(percent)) or np.any(np.diff(percent) <= 0) or percent[0] < 0 \
            or percent[-1] > 100:
        raise TableError(f"{source}: column {GAIT_PERCENT} must increase within [0, 100] % "
                         f"(it runs {float(percent[0])!r} .. {float(percent[-1])!r})")
    bands = {}
    for column in cols:
        stem, _, kind = column.rpartition("_")
        if kind not in ("mean", "sd") or not stem:
            raise TableError(f"{source}: column {column!r} is neither {GAIT_PERCENT} nor "
                             "<name>_mean / <name>_sd")
        other = f"{stem}_{'sd' if kind == 'mean' else 'mean'}"
        if other not in cols:
            raise TableError(f"{source}: column {column!r} has no {other!r}")
        if kind == "mean":
            bands[stem] = _band(source, stem, percent, cols[column], cols[other])
    if not bands:
        raise TableError(f"{source}: no <name>_mean, <name>_sd columns")
    return bands


def read_gcd(path: str | os.PathLike, names: Mapping[str, str] | None = None
             ) -> dict[str, NormativeBand]:
    """The mean +- SD variables of a ``.gcd`` normal-data file (module docstring).

    Parameters
    ----------
    path : path-like
        The ``.gcd`` file.
    names : mapping of str to str, optional
        File variable -> exolink column; unmapped variables keep their names.

    Returns
    -------
    dict of str to NormativeBand
        By (mapped) name.

    Raises
    ------
    TableError
        A value line before any ``!Variable``, a line that is not two numbers (mean, SD),
        a variable with fewer than 2 samples or given twice, no variable at all, or a name
        in ``names`` the file does not have; each naming the file and the line.
    """
    source = str(path)
    names = dict(names or {})
    rows: dict[str, list[tuple[float, float]]] = {}
    current = None
    for number, line in enumerate(read_text(path).splitlines(), start=1):
        text = line.strip()
        if not text or text.startswith("#"):
            continue
        if text.startswith("!"):
            current = text[1:].strip()
            if not current or current in rows:
                raise TableError(f"{source}, line {number}: variable {text!r} "
                                 f"{'repeats' if current else 'has no name'}")
            rows[current] = []
            continue
        if current is None:
            raise TableError(f"{source}, line {number}: values {text!r} before any "
                             "!Variable line")
        cells = text.replace(",", " ").split()
        try:
            mean, sd = (text_float(c) for c in cells)
        except ValueError:
            raise TableError(f"{source}, line {number}: {text!r} is not a mean and a "
                             f"standard deviation (variable {current})") from None
        rows[current].append((mean, sd))
    if not rows:
        raise TableError(f"{source}: no !Variable lines (not a .gcd normal-data file?)")
    missing = [k for k in names if k not in rows]
    if missing:
        raise TableError(f"{source}: no variable {missing[0]!r} (the file has "
                         f"{', '.join(rows)})")
    bands = {}
    for variable, values in rows.items():
        if len(values) < 2:
            raise TableError(f"{source}: variable {variable} has {len(values)} sample(s) "
                             "(at least 2 over the cycle)")
        data = np.array(values)
        name = names.get(variable, variable)
        percent = np.linspace(0.0, 100.0, len(values))
        bands[name] = _band(source, name, percent, data[:, 0], data[:, 1])
    return bands


def read_normative(path: str | os.PathLike, names: Mapping[str, str] | None = None
                   ) -> dict[str, NormativeBand]:
    """The bands of a normative file: ``.gcd`` by `read_gcd`, otherwise a CSV.

    Parameters
    ----------
    path : path-like
        The file.
    names : mapping of str to str, optional
        Renames of ``.gcd`` variables (`read_gcd`); refused for a CSV, whose columns
        carry exolink names already.

    Returns
    -------
    dict of str to NormativeBand

    Raises
    ------
    TableError
        As the reader, or ``names`` with a CSV.
    """
    if Path(path).suffix.lower() == ".gcd":
        return read_gcd(path, names)
    if names:
        raise TableError(f"{path}: renaming variables is for .gcd files (name the CSV's "
                         "columns <column>_mean, <column>_sd)")
    return read_normative_csv(path)


def band_columns(named: Sequence[str], forces: Sequence[str], per_kg_values: bool
                 ) -> list[str]:
    """The columns plotted and compared with normative bands.

    The named joint moments of a leg template, else the hinge torques; per kg with a
    body mass (`exolink.names.per_kg`). ``exolink synthesize`` and a sweep's band
    columns (`exolink.sweep.gait_columns`) take these.

    Parameters
    ----------
    named : sequence of str
        The named moments' columns (``knee_extensor_moment_Nm``, ...), or none.
    forces : sequence of str
        The generalized forces (``M_*``, ``F_*``).
    per_kg_values : bool
        With a body mass: the per-kg columns (``_Nmkg``).

    Returns
    -------
    list of str
    """
    base = list(named) or [f for f in forces if is_torque(f)]
    return [per_kg(c)[0] for c in base] if per_kg_values else base


def compare_many(percent: np.ndarray, values: np.ndarray, band: NormativeBand
                 ) -> dict[str, np.ndarray | int]:
    """How curves over the gait cycle compare with a normative band, as arrays.

    The batched form of `compare` (a sweep's designs at once): the same figures per curve,
    NaN where `compare` gives None.

    Parameters
    ----------
    percent : ndarray, shape (N,)
        % gait of the curves' samples, increasing.
    values : ndarray, shape (..., N)
        The curves, in the band's unit.
    band : NormativeBand

    Returns
    -------
    dict of str to ndarray of shape (...) or int
        ``correlation``, ``peak_ratio``, ``rms_difference`` (the band's unit),
        ``within_band_percent`` [%] (`compare`) and ``samples`` (an int).
    """
    values = np.asarray(values, dtype=float)
    lead = values.shape[:-1]
    inside = (band.percent >= percent[0]) & (band.percent <= percent[-1])
    p = band.percent[inside]
    if p.size < 2:
        nan = np.full(lead, np.nan)
        return {"correlation": nan, "peak_ratio": nan.copy(), "rms_difference": nan.copy(),
                "within_band_percent": nan.copy(), "samples": int(p.size)}
    mean, sd = band.mean[inside], band.sd[inside]
    flat = values.reshape(-1, values.shape[-1])
    # linear interpolation at the band's percentages, every curve at once
    j = np.clip(np.searchsorted(percent, p, side="right") - 1, 0, len(percent) - 2)
    slope = (flat[:, j + 1] - flat[:, j]) / (percent[j + 1] - percent[j])   # as np.interp
    curve = slope * (p - percent[j]) + flat[:, j]                           # (C, K)
    dc, dm = curve - curve.mean(axis=1, keepdims=True), mean - mean.mean()
    with np.errstate(invalid="ignore", divide="ignore"):
        r = (dc @ dm) / np.sqrt((dc ** 2).sum(axis=1) * (dm ** 2).sum())
    r = np.where((np.ptp(curve, axis=1) == 0) | (np.ptp(mean) == 0), np.nan,
                 np.clip(r, -1.0, 1.0))
    peak = float(np.abs(mean).max())
    ratio = np.abs(curve).max(axis=1) / peak if peak > 0 else np.full(len(curve), np.nan)
    return {
        "correlation": r.reshape(lead),
        "peak_ratio": ratio.reshape(lead),
        "rms_difference": np.sqrt(np.mean((curve - mean) ** 2, axis=1)).reshape(lead),
        "within_band_percent": (100 * np.mean(np.abs(curve - mean) <= sd, axis=1)
                                ).reshape(lead),
        "samples": int(p.size),
    }


def compare(percent: np.ndarray, values: np.ndarray, band: NormativeBand
            ) -> dict[str, float | int | None]:
    """How a curve over the gait cycle compares with a normative band.

    Parameters
    ----------
    percent : ndarray, shape (N,)
        % gait of the curve's samples, increasing.
    values : ndarray, shape (N,)
        The curve, in the band's unit.
    band : NormativeBand

    Returns
    -------
    dict of str to float or None
        None where a figure is undefined (a flat curve, no percentage in common).
        ``correlation``: Pearson's r of the curve (linearly interpolated at the band's
        percentages within the curve's span) with the mean; ``peak_ratio``: ``max |curve|
        / max |mean|`` over those percentages; ``rms_difference`` (the band's unit);
        ``within_band_percent``: the share of those percentages where the curve lies
        within mean +- SD [%]; ``samples``: how many percentages were compared
        (`compare_many` computes them).
    """
    many = compare_many(percent, np.asarray(values, dtype=float)[None], band)
    out: dict[str, float | int | None] = {}
    for key, value in many.items():
        if isinstance(value, int):
            out[key] = value
        else:
            out[key] = None if np.isnan(value[0]) else float(value[0])
    return out
