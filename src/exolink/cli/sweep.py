"""``exolink sweep``: many designs, people and gaits, sized and ranked, on Dask."""

from __future__ import annotations

import argparse
import sys

from .common import Subparsers, UsageError, at_least, exolink_warnings, print_table

HELP = "sweep designs from a spec file on Dask: synthesize, size and rank them"


def register(sub: Subparsers) -> None:
    """Add ``exolink sweep`` and its options to the subcommands ``sub``."""
    p = sub.add_parser("sweep", help=HELP, description=HELP)
    p.add_argument("spec", metavar="SPEC.toml", help="the sweep spec (docs/sweeps.md)")
    p.add_argument("--out", required=True, metavar="DIR",
                   help="output folder: results/ (Parquet dataset) and report/; a rerun "
                        "computes only the designs it lacks")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="a Dask scheduler (tcp://host:8786); default a local cluster")
    p.add_argument("--workers", type=at_least(1), metavar="N",
                   help="workers of the local cluster (default: the cores)")
    p.add_argument("--batch", type=at_least(1), metavar="K",
                   help="designs per task (default: about 4 tasks per worker)")
    p.add_argument("--top", type=at_least(1), default=10, metavar="K",
                   help="designs in the printed ranking (default 10)")
    p.add_argument("--report", action="store_true",
                   help="also write DIR/report/report.html: the ranking, an interactive "
                        "Pareto front and parallel coordinates (needs the 'report' extra)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``exolink sweep`` with the parsed ``args``; the exit status."""
    from pathlib import Path

    from ..io.atomic import writable_target
    from ..sweep import read_spec
    from ..sweep.ranking import direction, ranked, ranked_columns
    from ..sweep.run import REPORT, run_sweep
    from .report import check_report_options

    if args.scheduler is not None and args.workers is not None:
        raise UsageError("--workers is for the local cluster; with --scheduler the cluster "
                         "has its own workers")
    if args.out == "":
        raise UsageError("--out '': an empty folder name")
    check_report_options(args)
    writable_target(args.out, folder=True)
    notes: list[str] = []
    with exolink_warnings(notes):
        spec = read_spec(args.spec)
    for note in notes:
        print(f"exolink: warning: {note}", file=sys.stderr)
    frame = run_sweep(spec, args.out, scheduler=args.scheduler, workers=args.workers,
                      batch=args.batch, report=args.report)
    table = ranked(spec, frame)
    print(f"exolink sweep: {len(spec.designs)} designs x {len(spec.motions)} motions, "
          f"{len(table)} feasible -> {Path(args.out)}")
    print(f"  ranked by {spec.rank} ({direction(spec, spec.rank)}), the worst motion per "
          "design" + "".join(f"; {c} maximized" for c in spec.maximize if c != spec.rank))
    shown = [p.path for p in spec.parameters] + ranked_columns(spec)
    print_table(["rank", *shown], [[str(i + 1), *(_cell(row[c]) for c in shown)]
                                   for i, row in table.head(args.top).iterrows()])
    if args.report:
        page = Path(args.out) / REPORT / "report.html"
        print(f"  report: {page} ({page.stat().st_size / 1e6:.2f} MB)")
    return 0


def _cell(value: object) -> str:
    """A ranking cell: a number to 4 digits, a name (e.g. a catalogue's) as it is."""
    return value if isinstance(value, str) else f"{value:.4g}"
