"""A sweep's dataset read back and checked against the spec its metadata carries.

`is_sweep_folder` recognizes an ``exolink sweep`` output folder by what the sweep
writes: Parquet parts ``DIR/results/part-*.parquet``. `read_dataset` reads them and
trusts nothing: every part must carry ``exolink.version``, ``exolink.fingerprint`` and
``exolink.spec`` in its metadata, all parts the same spec; the spec's text gives its
designs (`exolink.sweep.spec.read_design_space`: no file of the spec is needed), and
with the fingerprint every design's key (`design_key`). Every row's ``design_key`` must
be one of those designs and its parameter columns that design's values; each design
appears along the same motions, once each; ``valid`` and ``feasible`` are booleans
(feasible only if valid) and the objective and constraint columns numbers. A part that
breaks one of these is refused with one line naming it, the column and the value.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..checks import short_repr
from ..errors import TableError
from .spec import CATALOGUE, DesignSpace, SpecError, design_key, read_design_space

if TYPE_CHECKING:
    import pandas as pd

    from .spec import SweepSpec

__all__ = ["FLAGS", "METADATA", "RESULTS", "SweepDataset", "is_sweep_folder", "read_dataset"]

#: The dataset's folder inside the sweep's output folder.
RESULTS = "results"
#: The metadata keys every part carries.
METADATA = ("exolink.version", "exolink.fingerprint", "exolink.spec")
#: The boolean columns of every row.
FLAGS = ("valid", "feasible")


@dataclass(frozen=True, eq=False)
class SweepDataset:
    """A sweep's checked dataset.

    Parameters
    ----------
    folder : Path
        The sweep's output folder (``--out``).
    space : DesignSpace
        The designs and objectives of the spec in the dataset's metadata.
    fingerprint : str
        The spec's fingerprint (``exolink.fingerprint``).
    versions : tuple of str
        The exolink versions that wrote the parts (a resumed sweep may have several).
    frame : pandas.DataFrame
        Every row (one per design and motion), parts in name order as
        `exolink.sweep.run.load_results` reads them.
    """

    folder: Path
    space: DesignSpace
    fingerprint: str
    versions: tuple[str, ...]
    frame: pd.DataFrame


def _parts(folder: Path) -> list[Path]:
    return sorted((folder / RESULTS).glob("part-*.parquet"))


def is_sweep_folder(folder: str | os.PathLike) -> bool:
    """Whether ``folder`` holds a sweep's dataset (``results/part-*.parquet``)."""
    return bool(_parts(Path(folder)))


def _read_part(part: Path) -> tuple[dict[str, str], pd.DataFrame]:
    """A part's exolink metadata and rows; refuse a file exolink sweep did not write."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        table = pq.read_table(part)
    except (pa.ArrowException, OSError) as exc:
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise TableError(f"{part}: not a Parquet part of exolink sweep ({first})") from None
    raw = table.schema.metadata or {}
    meta = {}
    for key in METADATA:
        value = raw.get(key.encode())
        if value is None:
            raise TableError(f"{part}: no {key} in its metadata: not a part that exolink "
                             "sweep wrote")
        meta[key] = value.decode("utf-8", errors="replace")
    return meta, table.to_pandas()


def _check_columns(part: Path, frame: pd.DataFrame, space: DesignSpace) -> None:
    """The columns a report reads, each of its kind."""
    import pandas as pd

    params = [p.path for p in space.parameters]
    # a part of invalid designs only has no results columns
    numbers = (list(dict.fromkeys([space.rank, *space.pareto, *space.limits,
                                   *space.minimums]))
               if "valid" in frame.columns and frame["valid"].any() else [])
    for column in ["design_key", "motion", "reason", *FLAGS, *params, *numbers]:
        if column not in frame.columns:
            raise TableError(f"{part}: no column {column!r} (a results column of the spec)")
    for column in FLAGS:
        if not pd.api.types.is_bool_dtype(frame[column]):
            raise TableError(f"{part}: column {column!r} is {frame[column].dtype}, not "
                             "boolean")
    for column in ["design_key", "motion", "reason"] + ([CATALOGUE] if CATALOGUE in params
                                                        else []):
        bad = frame[column].map(lambda v: not isinstance(v, str))
        if bad.any():
            value = frame[column][bad].iloc[0]
            raise TableError(f"{part}: column {column!r} = {short_repr(value)}: text "
                             "expected")
    for column in [p for p in params if p != CATALOGUE] + numbers:
        if not pd.api.types.is_float_dtype(frame[column]):
            raise TableError(f"{part}: column {column!r} is {frame[column].dtype}, not "
                             "numbers")
    wrong = frame["feasible"] & ~frame["valid"]
    if wrong.any():
        key = frame["design_key"][wrong].iloc[0]
        raise TableError(f"{part}: design {key}: feasible but not valid")


def _check_designs(part: Path, frame: pd.DataFrame, designs: dict[str, dict]) -> None:
    """Every row's key a known design, its parameter columns that design's values."""
    keys = frame["design_key"].tolist()
    unknown = [k for k in keys if k not in designs]
    if unknown:
        raise TableError(f"{part}: design_key {unknown[0]!r} is not a design of the sweep "
                         "spec in its metadata")
    paths = {path for k in set(keys) for path in designs[k]}
    missing = sorted(paths - set(frame.columns))
    if missing:
        raise TableError(f"{part}: no column {missing[0]!r} (a parameter of the spec)")
    columns = {path: frame[path].tolist() for path in paths}
    for j, k in enumerate(keys):
        for path, want in designs[k].items():
            have = columns[path][j]
            if want != have:
                raise TableError(f"{part}: design {k}: {path} = {short_repr(have)}, its "
                                 f"spec's design has {short_repr(want)}")


def read_dataset(out: str | os.PathLike, spec: SweepSpec | None = None) -> SweepDataset:
    """Read and check the dataset of a sweep's output folder (module docstring).

    A sweep resumed with an edited spec (other parameter values, the same base: the same
    fingerprint) has parts of several spec texts: each part's rows are checked against
    the designs of its own text (and of ``spec``).

    Parameters
    ----------
    out : str or path-like
        The ``--out`` folder of ``exolink sweep``.
    spec : SweepSpec, optional
        The spec the sweep ran (`exolink.sweep.run.run_sweep`): every part must be of its
        fingerprint, and its designs and objectives are those of the report (its
        ``source`` names it); default the spec text of the parts' metadata, which must
        then be one text.

    Returns
    -------
    SweepDataset

    Raises
    ------
    TableError
        One line naming the part, the column or metadata key and the value: no parts, a
        file that is not a Parquet part of exolink sweep, parts of two fingerprints, a
        spec text that does not read, parts of several spec texts without ``spec``, a
        row that is not a design of the spec or not its values, a design twice along a
        motion or not along every motion, a column of the wrong kind.
    """
    import pandas as pd

    folder = Path(out)
    parts = _parts(folder)
    if not parts:
        raise TableError(f"{folder}: not a sweep's folder (no {RESULTS}/part-*.parquet, "
                         "which exolink sweep writes)")
    frames, versions = [], []
    fingerprint = spec.fingerprint if spec is not None else None
    known: dict[str, dict] = ({} if spec is None
                              else {spec.design_key(d): d for d in spec.designs})
    texts: dict[str, DesignSpace | None] = {}
    for part in parts:
        meta, frame = _read_part(part)
        if fingerprint is None:
            fingerprint = meta["exolink.fingerprint"]
        if meta["exolink.fingerprint"] != fingerprint:
            raise TableError(f"{part}: its exolink.fingerprint is not that of "
                             f"{spec.source if spec is not None else parts[0].name} (parts "
                             "of two sweeps)")
        text = meta["exolink.spec"]
        if text not in texts:
            try:
                texts[text] = read_design_space(f"{part} (metadata exolink.spec)", text)
            except SpecError as exc:
                if spec is None:
                    raise TableError(str(exc)) from None
                # an earlier exolink stored there the text of the last catalogue of a
                # sizing.catalogue parameter: the rows are checked against the spec given
                texts[text] = None
            own = texts[text]
            if own is not None:
                known.update({design_key(fingerprint, d): d for d in own.designs})
        own = texts[text]
        if own is None:
            assert spec is not None
            own = spec.space
        _check_columns(part, frame, own)
        _check_designs(part, frame, known)
        frames.append(frame)
        versions.append(meta["exolink.version"])
    space: DesignSpace | None
    if spec is not None:
        space = spec.space
    elif len(texts) == 1:
        space = next(iter(texts.values()))
    else:
        raise TableError(f"{folder / RESULTS}: parts of {len(texts)} spec texts (a sweep "
                         "resumed with an edited spec): report it with exolink sweep SPEC "
                         f"--out {folder} --report")
    assert space is not None and fingerprint is not None
    frame = pd.concat(frames, ignore_index=True)
    owner = np.repeat([p.name for p in parts], [len(f) for f in frames])
    twice = frame.duplicated(["design_key", "motion"]).to_numpy()
    if twice.any():
        j = int(np.argmax(twice))
        raise TableError(f"{folder / RESULTS / owner[j]}: design {frame['design_key'][j]} "
                         f"along motion {frame['motion'][j]!r} is in the dataset twice")
    motions = set(frame["motion"])
    along = frame.groupby("design_key", sort=False)["motion"].nunique()
    short = along[along < len(motions)]
    if len(short):
        key = short.index[0]
        lacking = sorted(motions - set(frame["motion"][frame["design_key"] == key]))
        raise TableError(f"{folder / RESULTS}: design {key} lacks motion {lacking[0]!r} "
                         "(every design is along every motion)")
    return SweepDataset(folder=folder, space=space, fingerprint=fingerprint,
                        versions=tuple(dict.fromkeys(versions)), frame=frame)
