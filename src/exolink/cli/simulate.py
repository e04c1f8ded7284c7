"""``exolink simulate``: forward simulation of a chain under given drives."""

from __future__ import annotations

import argparse
from pathlib import Path

from .common import UsageError, at_least, non_negative, output_dir

HELP = "simulate a chain from an initial state under given drives (the Cauchy problem)"


def _positive(text: str) -> float:
    """An argparse type: a finite float > 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not 0 < value < float("inf"):
        raise argparse.ArgumentTypeError(f"{text!r} must be a finite number > 0")
    return value


def register(sub) -> None:
    from ..simulation import METHODS

    p = sub.add_parser("simulate", help=HELP, description=HELP)
    source = p.add_mutually_exclusive_group(required=True)
    source.add_argument("--article", action="store_true",
                        help="the article's two-link leg, from its walking law at t = 0")
    source.add_argument("--model", metavar="FILE",
                        help="a TOML model file (initial state: the first row of --drives CSV)")
    p.add_argument("--drives", default="none", metavar="none|CONTROLS.csv|track",
                   help="none: ballistic (default); a controls CSV (t and the force columns, "
                        "e.g. from 'exolink paper'), cubic-spline interpolated; track: "
                        "computed torque + PD along the article's law (--article only)")
    p.add_argument("--t-end", type=_positive, required=True, metavar="T",
                   help="end time [s] (the run starts at t = 0)")
    p.add_argument("--axial-inertia", type=non_negative, default=0.0, metavar="J",
                   help="axial moment of inertia added to every section [kg*m^2] (default 0; "
                        "thin links cannot be simulated)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (created if missing)")
    p.add_argument("--method", choices=METHODS, default="DOP853",
                   help="integrator (default DOP853)")
    p.add_argument("--rtol", type=_positive, default=1e-9, help="relative tolerance (default 1e-9)")
    p.add_argument("--atol", type=_positive, default=1e-12,
                   help="absolute tolerance [rad, m, rad/s, m/s, J] (default 1e-12)")
    p.add_argument("--stroke", type=_positive, default=None, metavar="L",
                   help="largest length of every drive section xi_i [m] (default: none)")
    p.add_argument("--samples", type=at_least(2), default=201, metavar="N",
                   help="output samples, evenly spaced up to where the run stopped (default 201)")
    p.add_argument("--spline-degree", type=int, choices=(3, 5), default=3,
                   help="degree of the splines through a controls table (default 3: cubic)")
    p.add_argument("--kp", type=non_negative, default=400.0,
                   help="tracking position gain [1/s^2] (default 400)")
    p.add_argument("--kd", type=non_negative, default=40.0,
                   help="tracking velocity gain [1/s] (default 40)")
    p.set_defaults(func=run)


def _load_model(path: str):
    from ..model import Chain

    if not hasattr(Chain, "from_toml"):
        raise UsageError("--model: model files are not available yet in this version of "
                         "exolink (use --article)")
    if not Path(path).is_file():
        raise UsageError(f"--model {path!r}: no such file")
    return Chain.from_toml(path)


def _setup(args):
    """The chain, the drives and the initial state the arguments describe."""
    from ..article import article_chain, walking_law
    from ..drives import ControlsDrive, TrackingController

    kind = args.drives
    if args.article:
        chain = article_chain(args.axial_inertia)
        law = walking_law()
        q0, qd0, _ = law.evaluate(0.0)
    else:
        chain = _load_model(args.model)
        if args.axial_inertia:
            chain = chain.with_axial_inertia(args.axial_inertia)
        if kind in ("none", "track"):
            raise UsageError(f"--model with --drives {kind}: the initial state comes from a "
                             "controls table; give --drives CONTROLS.csv")
    if kind == "none":
        return chain, None, q0, qd0
    if kind == "track":
        return chain, TrackingController(law, kp=args.kp, kd=args.kd), q0, qd0
    if not Path(kind).is_file():
        raise UsageError(f"--drives {kind!r}: not 'none', 'track' or an existing CSV file")
    table = ControlsDrive(chain, kind, degree=args.spline_degree)
    if not args.article:
        q0, qd0 = table.initial_state()
    return chain, table, q0, qd0


def run(args) -> int:
    from ..kinogram import kinogram
    from ..plots import save_figure
    from ..simulation import simulate
    from ..simulation_plots import plot_energy

    chain, drives, q0, qd0 = _setup(args)
    out = output_dir(args.out)
    sim = simulate(chain, (0.0, args.t_end), q0=q0, qd0=qd0, drives=drives,
                   method=args.method, rtol=args.rtol, atol=args.atol, stroke=args.stroke,
                   samples=args.samples)
    sim.to_csv(out / "states.csv")
    save_figure(plot_energy(sim), out / "energy.png")
    save_figure(kinogram(chain, sim.t, sim.q, title="Simulated motion"), out / "kinogram.png")
    scale = max(abs(float(sim.E[0])), float(abs(sim.T).max()), float(abs(sim.Pi).max()), 1e-300)
    print(f"exolink simulate: {sim.status}: {sim.message}")
    print(f"  {len(sim.t)} samples on [0, {sim.t[-1]:.6g}] s, {sim.nfev} evaluations; "
          f"largest |E - E(0) - W| = {abs(sim.residual).max():.3g} J "
          f"({abs(sim.residual).max() / scale:.3g} relative) -> {out}")
    return 0 if sim.status in ("finished", "event") else 1
