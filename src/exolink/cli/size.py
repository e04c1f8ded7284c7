"""``exolink size``: motors and transmissions for the drives of a controls table."""

from __future__ import annotations

import math
from pathlib import Path

from .common import UsageError, at_least, output_dir, print_table

HELP = "size motors, gears, screws and racks for the torques and forces of a controls table"

CYCLE_HELP = (
    "what repeats: 'phase' (default) = the table is the whole cycle, repeated back to back; "
    "a number PERIOD [s] = the table, then no load until PERIOD, repeated (the article's "
    "single-support phase of a walking period 2 t_k: 0.72); a FILE = the table, then the "
    "controls table FILE (e.g. the other phase), repeated")


def register(sub) -> None:
    p = sub.add_parser("size", help=HELP, description=HELP)
    p.add_argument("--controls", required=True, metavar="CONTROLS.csv",
                   help="controls table: t, the coordinates, their forces (as 'exolink paper' "
                        "writes); optional qd_<c>, qdd_<c> columns")
    p.add_argument("--drives", metavar="DRIVES.toml",
                   help="transmission of each drive (default: the example for the article)")
    p.add_argument("--catalog", metavar="MOTORS.csv",
                   help="motor catalogue (default: the example, illustrative rows)")
    p.add_argument("--cycle", default="phase", metavar="phase|PERIOD|FILE", help=CYCLE_HELP)
    p.add_argument("--top", type=at_least(1), default=3, metavar="K",
                   help="motors per drive in the report and plots (default 3)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (created if missing)")
    p.set_defaults(func=run)


def make_cycle(segment, spec: str):
    """The duty cycle that ``--cycle spec`` describes for the table's ``segment``."""
    from ..actuators import duty_cycle, segment_from_table

    if spec == "phase":
        return duty_cycle([segment])
    try:
        period = float(spec)
    except ValueError:
        period = None
    if period is not None:
        if not (math.isfinite(period) and period > 0):
            raise UsageError(f"--cycle {spec!r}: a period must be a finite number > 0 [s]")
        return duty_cycle([segment], period)
    if not Path(spec).is_file():
        raise UsageError(f"--cycle {spec!r} is neither 'phase', a period [s] nor a file")
    return duty_cycle([segment, segment_from_table(spec)])


def size(segment, out: str | Path, *, drives: str | None = None, catalog: str | None = None,
         cycle: str = "phase", top: int = 3, controls_label: str | None = None) -> list:
    """Size the drives of ``segment`` into the folder ``out``; print a summary, drive by drive.

    Without ``drives``, the example drives of the table's coordinates are used (the
    report names them). Every input is read and checked before the folder is created or
    anything written.
    """
    from ..actuators import (
        EXAMPLE_CATALOGUE,
        EXAMPLE_DRIVES,
        read_catalogue,
        read_drives,
        write_sizing,
    )
    from ..actuators.report import best

    drives_path = Path(drives) if drives else EXAMPLE_DRIVES
    catalog_path = Path(catalog) if catalog else EXAMPLE_CATALOGUE
    transmissions = read_drives(drives_path)
    catalogue = read_catalogue(catalog_path)
    duty = make_cycle(segment, cycle)
    coordinates = duty.coordinates
    unknown = [c for c in transmissions if c not in coordinates]
    if drives and unknown:
        raise UsageError(f"{drives_path}: names {', '.join(unknown)}, not a coordinate of the "
                         f"controls ({', '.join(coordinates)}); delete those [drives.<c>] "
                         "tables (a coordinate without a drive is reported as not sized)")
    if not drives:  # the example drives: those of the table's coordinates
        transmissions = {c: tr for c, tr in transmissions.items() if c in coordinates}
        if not transmissions:
            raise UsageError(f"the example drives ({drives_path}) are for none of the "
                             f"controls' coordinates ({', '.join(coordinates)}); give "
                             "--drives DRIVES.toml (schema: docs/sizing.md)")
    drives_label = "Drives" if drives else (
        "Drives (example" + (f"; used: {', '.join(transmissions)}; not in the controls: "
                             f"{', '.join(unknown)}" if unknown else "") + ")")
    inputs = {"Controls": controls_label or segment.source,
              drives_label: str(drives_path),
              "Catalogue" if catalog else "Catalogue (example)": str(catalog_path)}
    out = output_dir(str(out))
    selections = write_sizing(duty, transmissions, catalogue, out, inputs=inputs, top=top)
    print(f"exolink size: {len(selections)} drives, {len(catalogue)} motors, cycle "
          f"T = {duty.period:.6g} s -> {out}")
    rows = []
    for sel in selections:
        o = best(sel)
        if o is None:
            closest = sel.options[0]
            rows.append([sel.coordinate, "none", "", "", f"{closest.motor}: {closest.failing}"])
        else:
            rows.append([sel.coordinate, o.motor, f"{o.ratio:.4g}", f"{o.mass:.3g}",
                         f"margin {o.margin:.1%}"])
    print_table(["drive", "best motor", "ratio N", "mass [kg]", "note"], rows)
    return selections


def run(args) -> int:
    from ..actuators import segment_from_table

    segment = segment_from_table(args.controls)
    size(segment, args.out, drives=args.drives, catalog=args.catalog, cycle=args.cycle,
         top=args.top)
    return 0
