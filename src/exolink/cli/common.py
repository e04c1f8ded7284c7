"""Helpers shared by the subcommands: argument types, output folders, tables."""

from __future__ import annotations

import argparse
import contextlib
import math
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING

from ..actuators.thermal import AMBIENT_C, WALK_S
from ..checks import short_repr, text_float, text_int
from ..errors import ExolinkError, ExolinkWarning

if TYPE_CHECKING:
    from ..actuators import SizingRun
    from ..synthesis import Controls

__all__ = ["Subparsers", "UsageError", "add_axial_inertia", "at_least", "deprecated",
           "exolink_warnings", "non_negative", "output_dir", "output_file", "positive",
           "print_sizing", "print_table", "size_into"]

#: What ``parser.add_subparsers()`` returns: every subcommand's ``register`` adds to it.
Subparsers = argparse._SubParsersAction


class UsageError(ExolinkError):
    """Bad command-line input: reported in one line, exit code 2 (as every `ExolinkError`)."""


@contextlib.contextmanager
def exolink_warnings(notes: list[str]) -> Iterator[None]:
    """Collect the `ExolinkWarning` messages of the block into ``notes``, one line each.

    What the readers find only suspect; other warnings are issued again as they came.
    """
    import warnings

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", ExolinkWarning)
        yield
    for w in caught:
        if issubclass(w.category, ExolinkWarning):
            notes.append(str(w.message))
        else:
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)


#: The most samples (or states) a command-line count may ask for: beyond it the arrays
#: of a run would not fit in memory (``--samples 100000000``).
MAX_COUNT = 1_000_000


def at_least(minimum: int, maximum: int = MAX_COUNT):
    """An argparse type: an integer >= ``minimum`` and <= ``maximum``."""

    def parse(text: str) -> int:
        if len(text.strip()) > 20:
            raise argparse.ArgumentTypeError(f"{short_repr(text)} is above the limit {maximum}")
        try:
            value = text_int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"{value} is below the minimum {minimum}")
        if value > maximum:
            raise argparse.ArgumentTypeError(f"{value} is above the limit {maximum}")
        return value

    return parse


def _number(text: str, *, strict: bool) -> float:
    try:
        value = text_float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    ok = (0 < value if strict else 0 <= value) and value < float("inf")
    if not ok:
        bound = "> 0" if strict else ">= 0"
        raise argparse.ArgumentTypeError(f"{text!r} must be a finite number {bound}")
    return value


def number(text: str) -> float:
    """An argparse type: a number of ASCII digits (``float``'s grammar otherwise), any value.

    For options whose value the library checks and names itself (``nan`` included).
    """
    try:
        return text_float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None


def finite(text: str) -> float:
    """An argparse type: a finite float (of any sign)."""
    try:
        value = text_float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} must be a finite number")
    return value


def non_negative(text: str) -> float:
    """An argparse type: a finite float >= 0."""
    return _number(text, strict=False)


def positive(text: str) -> float:
    """An argparse type: a finite float > 0."""
    return _number(text, strict=True)


def add_axial_inertia(parser: argparse.ArgumentParser) -> None:
    """Add ``--axial-inertia J``: an axial moment of inertia [kg*m^2] for every section.

    Finite and >= 0, added to every section (default 0).
    """
    parser.add_argument("--axial-inertia", type=non_negative, default=0.0, metavar="J",
                        help="axial moment of inertia added to every section [kg*m^2] (default 0)")


def add_walk_options(parser: argparse.ArgumentParser, when: str = "") -> None:
    """Add ``--walk SECONDS`` and ``--ambient CELSIUS``: the walk of the thermal check.

    ``--walk`` is how long the cycle is repeated [s] (default `WALK_S`), ``--ambient``
    the ambient temperature [°C] (default `AMBIENT_C`); ``when`` prefixes both helps
    (e.g. ``"with --sizing: "``).
    """
    parser.add_argument("--walk", type=positive, default=WALK_S, metavar="SECONDS",
                        help=f"{when}how long the cycle is repeated, for the winding "
                             f"temperature of motors with thermal data (default {WALK_S:g} s)")
    parser.add_argument("--ambient", type=finite, default=AMBIENT_C, metavar="CELSIUS",
                        help=f"{when}ambient temperature [°C] (default {AMBIENT_C:g})")


@contextlib.contextmanager
def output_dir(path: str) -> Iterator[Path]:
    """The output folder ``--out DIR`` as a set: yields the temporary folder to write into.

    The files written there replace the folder's old set as a whole when the block ends
    without an error (`exolink.io.atomic.atomic_folder`); print ``path`` (not the
    temporary folder) as the result.

    Parameters
    ----------
    path : str
        The ``--out`` value: a new or existing folder, not empty.

    Yields
    ------
    pathlib.Path
        The temporary folder of the new set.

    Raises
    ------
    UsageError
        An empty path or an existing file.
    FileWriteError
        The folder cannot be an output folder or cannot be written (one line).
    """
    from ..io.atomic import atomic_folder

    if path == "":
        raise UsageError("--out '': an empty folder name")
    if Path(path).exists() and not Path(path).is_dir():
        raise UsageError(f"--out {path!r} is an existing file, not a folder")
    with atomic_folder(path) as folder:
        yield folder


def output_file(path: str) -> Path:
    """The output file ``--out FILE``: not a folder, in an existing folder (else `UsageError`).

    A device, FIFO or socket is refused (`exolink.io.atomic.writable_target`).
    """
    from ..io.atomic import writable_target

    if path == "":
        raise UsageError("--out '': an empty file name")
    out = Path(path)
    if out.is_dir():
        raise UsageError(f"--out {path!r} is a folder, not a file")
    if not out.parent.is_dir():
        raise UsageError(f"--out {path!r}: the folder {str(out.parent)!r} does not exist")
    writable_target(out)
    return out


def deprecated(old: str, new: str) -> None:
    """Say on standard error that the option ``old`` is deprecated in favour of ``new``."""
    print(f"exolink: warning: {old} is deprecated and will be removed in the next release; "
          f"use {new}", file=sys.stderr)


def print_sizing(run: SizingRun, out: Path) -> None:
    """Print the summary of an `exolink.actuators.SizingRun` written to ``out``.

    First the run and the coordinates not sized, then the best motor of every drive
    with the headroom of each rating at its ratio (or the closest one and why it fails).
    """
    from ..actuators.report import best

    unsized = [c for c in run.cycle.coordinates if c not in run.transmissions]
    print(f"exolink size: {len(run.selections)} of {len(run.cycle.coordinates)} coordinates "
          f"sized, {len(run.catalogue)} motors, cycle T = {run.cycle.period:.6g} s -> {out}")
    if unsized:
        print(f"  not sized (no drive given): {', '.join(unsized)}")
    rows = []
    for sel in run.selections:
        o = best(sel)
        if o is None:
            closest = sel.options[0]
            rows.append([sel.coordinate, "none", "", "", f"{closest.motor}: {closest.failing}"])
        else:
            rows.append([sel.coordinate, f"{o.motor} + {o.part}" if o.part else o.motor,
                         f"{o.ratio:.4g}", f"{o.mass:.3g}", o.describe_headroom()])
    print_table(["drive", "best motor", "ratio N", "mass [kg]", "note"], rows)


def size_into(folder: Path, controls: Controls, *, source: str, controls_label: str,
              drives: str | None = None) -> SizingRun:
    """Size the drives of ``controls`` into ``folder / "sizing"`` (``--size``).

    With the example motors, and the example drives of the article unless ``drives``
    names a drives file (``docs/sizing.md``).
    """
    from ..actuators import segment_from_controls, size_drives

    sizing = size_drives(segment_from_controls(controls, source=source), drives=drives,
                         controls_label=controls_label)
    (folder / "sizing").mkdir()
    sizing.write(folder / "sizing")
    return sizing


def print_table(header: list[str], rows: list[list[str]]) -> None:
    """Print a plain text table, columns right-aligned but the first."""
    widths = [max(len(str(r[k])) for r in [header, *rows]) for k in range(len(header))]

    def fmt(row):
        return "  ".join(
            str(c).ljust(w) if k == 0 else str(c).rjust(w)
            for k, (c, w) in enumerate(zip(row, widths, strict=True))
        )

    print(fmt(header))
    print("  ".join("-" * w for w in widths))
    for row in rows:
        print(fmt(row))
