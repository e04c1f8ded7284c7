"""Gait-lab files on the command line: ``--motion trial.c3d|walk.mot``, ``--loads trial.c3d``.

The options (`add_gait_arguments`) matter only for a gait file (``.c3d``, ``.mot``,
``.sto``); with another motion file they are refused. They become an
`exolink.gait.source.GaitOptions` (`gait_options`), which the library's readers take
(`exolink.gait.source`: the same functions and checks as a sweep's ``[[motions]]``).
``docs/gait.md`` has the rules.
"""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from .common import at_least, non_negative, number

if TYPE_CHECKING:
    from ..gait.source import GaitOptions

__all__ = ["FLAGS", "add_gait_arguments", "gait_options"]

#: The command line's flag of each gait option (`exolink.gait.source.OPTIONS`) and file.
FLAGS = {"motion": "--motion", "loads": "--loads", "side": "--side", "cycle": "--cycle",
         "lowpass_hz": "--lowpass", "filter_order": "--filter-order", "crop": "--crop",
         "foot_link": "--foot-link", "loads_lowpass_hz": "--loads-lowpass"}


def add_gait_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the options of gait-lab files (``--side``, ``--cycle``, ``--lowpass`` ...)."""
    g = parser.add_argument_group("gait-lab files (--motion trial.c3d | walk.mot, --loads "
                                  "trial.c3d | grf.mot; docs/gait.md)")
    g.add_argument("--side", choices=("left", "right"),
                   help="the leg: a C3D trial's angles, events and force plates; the _l/_r "
                        "columns of a .mot")
    g.add_argument("--cycle", type=at_least(0), metavar="N",
                   help="the side's gait cycle in a C3D trial, from 1: a foot strike to the "
                        "next (default 1; 0: the whole trial)")
    g.add_argument("--lowpass", type=non_negative, metavar="HZ",
                   help="cutoff of each pass of the zero-lag Butterworth low-pass of the "
                        "angles [Hz] (default 6; 0: none)")
    g.add_argument("--filter-order", type=at_least(1), metavar="N",
                   help="order of each pass of that filter (default 2: order 4 in all)")
    g.add_argument("--crop", nargs=2, type=number, metavar=("T0", "T1"),
                   help="keep the samples in [T0, T1] s (after the cycle's cut)")
    g.add_argument("--foot-link", type=at_least(1), metavar="I",
                   help="the link that takes a gait file's ground reaction, at its distal "
                        "end (default: the last link, for a leg hung from a moving hip)")
    g.add_argument("--loads-lowpass", type=non_negative, metavar="HZ",
                   help="low-pass a .mot loads file's columns too [Hz] (default: none)")


def gait_options(args: argparse.Namespace) -> GaitOptions:
    """The gait options of the command line, named in messages by their flags."""
    from ..gait.source import GaitOptions

    return GaitOptions(side=args.side, cycle=args.cycle, lowpass_hz=args.lowpass,
                       filter_order=args.filter_order,
                       crop=tuple(args.crop) if args.crop else None,
                       foot_link=args.foot_link, loads_lowpass_hz=args.loads_lowpass,
                       labels=FLAGS)
