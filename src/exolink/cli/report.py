"""``exolink report``: the HTML report of an output folder; ``--report``/``--animate`` too.

`add_report_options` gives ``paper``, ``synthesize`` and ``simulate`` the options
``--report`` and ``--animate FILE`` (``size`` gets ``--report``); `check_report_options`
runs before they compute anything, `write_report_file` inside their output set after
their own files, `write_animation_file` once the set is in place.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ExolinkError
from .common import Subparsers, UsageError, add_axial_inertia
from .model_source import load_chain

if TYPE_CHECKING:
    from ..model import Chain
    from ..motion import Trajectory
    from ..report import Case
    from ..report.results import Results

HELP = "write report.html (interactive plots, an animated 3-D leg) for an output folder"


def register(sub: Subparsers) -> None:
    """Add ``exolink report`` and its options to the subcommands ``sub``."""
    p = sub.add_parser("report", help=HELP, description=HELP + ". Its sections are those "
                       "whose files are in the folder: controls.csv and summary.json "
                       "(paper, synthesize), states.csv (simulate), sizing files (size). "
                       "For the folder of exolink sweep (results/part-*.parquet) it "
                       "rewrites DIR/report/ with report.html from the dataset.")
    p.add_argument("folder", metavar="DIR", help="the output folder of a run or a sweep")
    source = p.add_mutually_exclusive_group()
    source.add_argument("--article", action="store_true",
                        help="the results are of the article's leg (adds the 3-D leg, the "
                             "breakdown with exact derivatives of its law, the errata note)")
    source.add_argument("--model", metavar="FILE",
                        help="the model file of the results (adds the 3-D leg and the "
                             "gravity/velocity/inertia breakdown)")
    p.add_argument("--motion", metavar="FILE",
                   help="the motion file of the controls (exact derivatives in the breakdown)")
    add_axial_inertia(p)
    p.add_argument("--animate", metavar="FILE.gif|FILE.mp4",
                   help="also write the leg's motion as an animation (needs --article or "
                        "--model)")
    p.set_defaults(func=run)


def add_report_options(parser: argparse.ArgumentParser, *, animate: bool = True) -> None:
    """Add ``--report`` (and ``--animate FILE``) to a subcommand's ``parser``."""
    parser.add_argument("--report", action="store_true",
                        help="also write DIR/report.html: one self-contained page with "
                             "interactive plots (needs the 'report' extra)")
    if animate:
        parser.add_argument("--animate", metavar="FILE.gif|FILE.mp4",
                            help="also write the leg's motion as a GIF or MP4 file, a time "
                                 "stamp on each frame")


def check_report_options(args: argparse.Namespace) -> None:
    """Check ``--report`` and ``--animate`` before anything is computed or written."""
    from ..errors import ArgumentError
    from ..report import check_animation_path
    from ..report.page import check_report

    try:
        if getattr(args, "report", False):
            check_report()
        if getattr(args, "animate", None):
            check_animation_path(args.animate)
    except ArgumentError as exc:
        raise UsageError(str(exc)) from None


def write_report_file(args: argparse.Namespace, folder: Path, *, shown: Path,
                      chain: Chain | None, motion: Trajectory | None, case: Case) -> list[str]:
    """Write ``report.html`` into the run's folder if ``--report`` asks for it.

    Called inside the command's ``with output_dir(...)`` block, after its own files, so
    that the report is one file of the folder's set (issue 19: the set swaps as a whole).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options (``report``).
    folder : Path
        The folder being written (the set's temporary folder).
    shown : Path
        The ``--out`` folder, as printed.
    chain, motion, case
        As in `exolink.report.write_report`.

    Returns
    -------
    list of str
        The lines to print once the set is in place.
    """
    from ..report import write_report

    if not getattr(args, "report", False):
        return []
    start = time.perf_counter()
    path = write_report(folder, chain=chain, motion=motion, case=case)
    return [f"  report: {shown / path.name} ({path.stat().st_size / 1e6:.2f} MB, "
            f"{time.perf_counter() - start:.2f} s)"]


def write_animation_file(args: argparse.Namespace, *, chain: Chain, t: np.ndarray,
                         q: np.ndarray, case: Case, motion: Trajectory | None) -> list[str]:
    """Write the ``--animate`` file, if asked for, after the run's folder is in place.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options (``animate``).
    chain : Chain
    t : ndarray, shape (N,)
        Times of the motion [s].
    q : ndarray, shape (N, dof)
        Its coordinates [rad, m].
    case : Case
        Its title is written on every frame.
    motion : Trajectory or None
        Places a moving base in the world.

    Returns
    -------
    list of str
        The lines to print.
    """
    from ..report import write_animation

    if not getattr(args, "animate", None):
        return []
    start = time.perf_counter()
    path = write_animation(args.animate, chain, t, q, title=case.title, motion=motion)
    return [f"  animation: {path} ({time.perf_counter() - start:.2f} s)"]


def run(args: argparse.Namespace) -> int:
    """Run ``exolink report`` with the parsed ``args``; the exit status."""
    from ..io.atomic import extended_folder
    from ..report import read_results

    check_report_options(args)
    args.report = True
    if args.animate and not (args.article or args.model):
        raise UsageError("--animate needs the model: give --article or --model FILE")
    for flag, name in (("--model", args.model), ("--motion", args.motion)):
        if name is not None and not Path(name).is_file():
            raise UsageError(f"{flag} {name!r}: no such file")
    chain = load_chain(args) if (args.article or args.model) else None
    motion = None
    if args.motion:
        from ..motion.files import load_motion

        motion = load_motion(args.motion)
    elif args.article:
        from ..article import walking_law

        motion = walking_law()
    folder = Path(args.folder)
    if not folder.is_dir():
        raise UsageError(f"{folder}: no such folder")
    from ..sweep.dataset import is_sweep_folder

    if is_sweep_folder(folder):
        return _sweep_report(args, folder)
    # the report joins the folder's set: the set is rewritten with it (extended_folder),
    # and the report is made from the very files of that set
    case = _case(args, folder)
    with extended_folder(folder) as new:
        try:
            t, q = _motion_of(read_results(new))
            if args.animate and t is None:
                raise UsageError(f"--animate: {folder} has no motion (controls.csv or "
                                 "states.csv)")
            lines = write_report_file(args, new, shown=folder, chain=chain, motion=motion,
                                      case=case)
        except ExolinkError as exc:  # named as the user's folder, not the temporary one
            raise type(exc)(str(exc).replace(str(new), str(folder))) from None
    if chain is not None and t is not None and q is not None:
        lines += write_animation_file(args, chain=chain, t=t, q=q, case=case, motion=motion)
    print(f"exolink report: {folder}", *lines, sep="\n")
    return 0


def _sweep_report(args: argparse.Namespace, folder: Path) -> int:
    """``exolink report DIR`` of a sweep: DIR/report/ rewritten from the checked dataset."""
    from ..sweep.dataset import read_dataset
    from ..sweep.run import write_report_set

    given = [flag for flag, value in (("--article", args.article), ("--model", args.model),
                                      ("--motion", args.motion), ("--animate", args.animate),
                                      ("--axial-inertia", args.axial_inertia))
             if value]
    if given:
        raise UsageError(f"{given[0]}: {folder} is a sweep's folder (results/); its report "
                         "takes no model, motion or animation")
    start = time.perf_counter()
    report = write_report_set(read_dataset(folder), page=True)
    page = report / "report.html"
    print(f"exolink report: {folder} (a sweep)",
          f"  report: {page} ({page.stat().st_size / 1e6:.2f} MB, "
          f"{time.perf_counter() - start:.2f} s)", sep="\n")
    return 0


def _case(args: argparse.Namespace, folder: Path) -> Case:
    from ..report import Case

    return Case(title=folder.name or str(folder),
                model="the article's leg" if args.article else (args.model or "not given"),
                motion=args.motion or ("the article's law (9)" if args.article
                                       else "the results' own samples"),
                options={"folder": str(folder)}, article=bool(args.article))


def _motion_of(results: Results) -> tuple[np.ndarray | None, np.ndarray | None]:
    """The times [s] and coordinates [rad, m] of the results, if they have a motion."""
    if results.controls is not None:
        return results.controls.t, results.controls.q
    if results.states is not None:
        from ..names import is_coordinate

        q = np.column_stack([v for c, v in results.states.items() if is_coordinate(c)])
        return results.states["t"], q
    return None, None
