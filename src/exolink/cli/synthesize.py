"""``exolink synthesize``: controls for any chain and motion, from files."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import ExolinkError
from .common import (
    Subparsers,
    UsageError,
    add_axial_inertia,
    at_least,
    exolink_warnings,
    number,
    output_dir,
    print_sizing,
    print_table,
    size_into,
)
from .gait_source import add_gait_arguments, gait_options
from .model_source import load_chain
from .report import (
    add_report_options,
    check_report_options,
    write_animation_file,
    write_report_file,
)

if TYPE_CHECKING:
    import numpy as np

    from ..gait.normative import NormativeBand
    from ..loads import Load
    from ..model import Chain
    from ..motion.base import Trajectory
    from ..synthesis import Controls

HELP = "synthesize the drive torques and forces of a model file for a motion file"


def register(sub: Subparsers) -> None:
    """Add ``exolink synthesize`` and its options to the subcommands ``sub``."""
    p = sub.add_parser("synthesize", help=HELP, description=HELP)
    p.add_argument("--model", required=True, metavar="FILE",
                   help="model file (TOML, docs/model-files.md)")
    p.add_argument("--motion", required=True, metavar="FILE",
                   help="motion file (TOML or CSV, docs/motion-files.md), or a gait-lab file "
                        "(C3D trial, OpenSim .mot/.sto; docs/gait.md)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (created if missing)")
    p.add_argument("--samples", type=at_least(2), default=361, metavar="N",
                   help="time samples on the motion's interval, both ends included (default 361)")
    p.add_argument("--loads", metavar="FILE",
                   help="a loads table (CSV, docs/loads.md): external loads on the links, "
                        "interpolated linearly in time; adds the base reaction to the outputs; or "
                        "a C3D trial's force plates, an OpenSim external-loads .mot")
    add_axial_inertia(p)
    add_gait_arguments(p)
    add_report_options(p)
    h = p.add_argument_group("human-comparable outputs (docs/gait.md)")
    h.add_argument("--gait-cycle", action="store_true",
                   help="the motion's interval is one gait cycle (foot strike to foot strike): "
                        "figures and gait.csv by %% gait (implied by a C3D --cycle N)")
    h.add_argument("--body-mass", type=number, metavar="KG",
                   help="the wearer's body mass [kg]: gait.csv gains every force and moment "
                        "per kg (_Nmkg, _Nkg) and moments.png shows them")
    h.add_argument("--normative", metavar="FILE",
                   help="normative bands (mean +- SD by %% gait) from a CSV or a Vicon .gcd "
                        "file, drawn in moments.png and compared in summary.json")
    h.add_argument("--normative-map", action="append", default=[], metavar="VAR=COLUMN",
                   help="take the .gcd variable VAR as the column COLUMN (repeatable)")
    h.add_argument("--size", action="store_true",
                   help="also size the drives (DIR/sizing; docs/sizing.md)")
    h.add_argument("--drives", metavar="FILE",
                   help="the drives file for --size (default: the article's example drives)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``exolink synthesize`` with the parsed ``args``; the exit status."""
    from ..breakdown import force_breakdown
    from ..gait.outputs import check_body_mass, write_gait_outputs
    from ..gait.source import check_gait_files
    from ..synthesis import motion_base
    from ..synthesis_files import summary_rows, write_synthesis

    check_report_options(args)
    files = [("--model", args.model), ("--motion", args.motion)]
    for flag in ("loads", "normative", "drives"):
        if getattr(args, flag) is not None:
            files.append((f"--{flag}", getattr(args, flag)))
    for flag, name in files:
        if not Path(name).is_file():
            raise UsageError(f"{flag} {name!r}: no such file")
    if args.drives is not None and not args.size:
        raise UsageError("--drives is for --size")
    if args.body_mass is not None:
        check_body_mass(args.body_mass, "--body-mass")
    check_gait_files(args.motion, args.loads, gait_options(args))
    bands = _bands(args)
    chain = load_chain(args)
    controls, motion, notes, loads, percent = _controls(args, chain)
    if bands and percent is None:
        raise UsageError(f"--normative {args.normative}: the bands are by % gait but the "
                         "motion is not a gait cycle (a C3D trial's --cycle N, or "
                         "--gait-cycle for a motion that spans one)")
    for note in notes:
        print(f"exolink: warning: {note}", file=sys.stderr)
    out = Path(args.out)
    title = f"{Path(args.model).stem}, {Path(args.motion).stem}"
    from ..report import Case

    options = {"--samples": str(args.samples), "--axial-inertia": f"{args.axial_inertia} kg·m²",
               "--loads": args.loads or "none"}
    case = Case(title=title, model=args.model, motion=args.motion, options=options)
    parts = force_breakdown(chain, q=controls.q, qd=controls.qd, qdd=controls.qdd,
                            loads=loads, base=motion_base(chain, motion, controls.t))
    sizing = None
    with output_dir(args.out) as folder:
        extra = {}
        if percent is not None or args.body_mass is not None:
            extra["gait"] = write_gait_outputs(folder, chain, controls, percent=percent,
                                               body_mass_kg=args.body_mass,
                                               side=args.side or "right", bands=bands,
                                               title=title)
        summary = write_synthesis(chain, controls, folder, title=title, warnings=notes,
                                  percent=percent, breakdown=parts, extra=extra)
        if args.size:
            sizing = size_into(folder, controls, source=f"{args.motion}",
                               controls_label=str(out / "controls.csv"), drives=args.drives)
        lines = write_report_file(args, folder, shown=out, chain=chain, motion=motion, case=case)
    lines += write_animation_file(args, chain=chain, t=controls.t, q=controls.q, case=case,
                                  motion=motion)
    print(f"exolink synthesize: {chain.n_links} links, {chain.dof} coordinates, "
          f"{args.samples} samples on [{motion.t_start}, {motion.t_end}] s -> {out}")
    print_table(["force", "unit", "peak |Q|", "t at peak [s]", "RMS"], summary_rows(summary))
    reaction = controls.reaction_summary()
    if reaction:
        print("base reaction on link 1 (world frame, moment about A_0):")
        print_table(["column", "unit", "peak", "t at peak [s]", "RMS"],
                    [[name, "N" if name.endswith("_N") else "N*m", f"{r.peak:.4g}",
                      f"{r.t_peak:.4f}", f"{r.rms:.4g}"] for name, r in reaction.items()])
    if sizing is not None:
        print_sizing(sizing, out / "sizing")
    for line in lines:
        print(line)
    return 0


def _bands(args: argparse.Namespace) -> dict[str, NormativeBand]:
    """The normative bands of ``--normative`` (with ``--normative-map``), or none."""
    from ..gait.normative import read_normative

    names = {}
    for item in args.normative_map:
        var, sep, column = item.partition("=")
        if not sep or not var or not column:
            raise UsageError(f"--normative-map {item!r}: expected VAR=COLUMN")
        names[var] = column
    if args.normative is None:
        if names:
            raise UsageError("--normative-map is for --normative FILE.gcd")
        return {}
    return read_normative(args.normative, names)


def _controls(args: argparse.Namespace, chain: Chain
              ) -> tuple[Controls, Trajectory, list[str], list[Load], np.ndarray | None]:
    """Read the motion and the loads and synthesize, before anything is written.

    Also the warnings of the run, one line each: what the readers found suspect
    (`exolink.ExolinkWarning`) and, for a motion fitted to samples, its peaks at the ends
    of a non-periodic interval (`exolink.gait.end_effects`); the loads at the samples;
    and % gait at the samples when the motion is a gait cycle (a C3D trial's cycle, or
    ``--gait-cycle``), else None.
    """
    from ..gait.end_effects import end_effect_warnings
    from ..gait.source import is_gait_file, read_gait_loads, read_gait_motion
    from ..motion.files import load_motion
    from ..motion.sampled import SampledMotion
    from ..synthesis import synthesize

    notes: list[str] = []
    with exolink_warnings(notes):
        cycle = None
        motion: Trajectory
        if is_gait_file(args.motion):
            gait = read_gait_motion(args.motion, chain, gait_options(args))
            motion, cycle = gait.motion, gait.cycle
        else:
            motion = load_motion(args.motion)
        loads = None
        if args.loads is not None:
            if is_gait_file(args.loads):
                loads = read_gait_loads(args.loads, chain, gait_options(args))
            else:
                from ..loads_table import read_loads

                loads = read_loads(args.loads).for_chain(chain)
            loads.check_span(motion.t_start, motion.t_end, what=f"the motion {args.motion}")
    t = motion.times(args.samples)
    try:
        controls = synthesize(chain, motion, t, loads=loads)
    except ExolinkError as exc:
        raise UsageError(f"--model {args.model} with --motion {args.motion}: {exc}") from None
    if isinstance(motion, SampledMotion):  # a fit of samples: its ends may not be real
        notes += end_effect_warnings({**controls.summary(), **controls.reaction_summary()},
                                     motion.t_start, motion.t_end, periodic=motion.periodic)
    percent = None
    if cycle is not None:
        percent = cycle.percent(t)
    elif args.gait_cycle:
        percent = 100 * (t - motion.t_start) / (motion.t_end - motion.t_start)
    return controls, motion, notes, list(loads(t)) if loads is not None else [], percent
