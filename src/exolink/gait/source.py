"""Gait-lab files as a chain's motion and loads, conditioned by a set of options.

`exolink synthesize --motion trial.c3d --side left --cycle 1 --lowpass 6 --loads trial.c3d
--foot-link 2 --crop T0 T1` and a sweep's ``[[motions]]`` entry (``file = "trial.c3d"``,
``side = "left"``, ``cycle = 1``, ``lowpass_hz = 6`` ...) read gait files through these
functions and these checks; only the options' names in messages differ
(`GaitOptions.labels`). ``docs/gait.md`` has the rules.

A gait file is a C3D trial (Plug-in Gait angles, events, force plates) or an OpenSim
``.mot``/``.sto`` (a motion, or external loads). Clinical angles reach the chain through
the clinical-angle adapter of a leg template (`leg_adapter`); what it gives depends on
the chain's structure only (its link names, hinges, coordinates and base kind,
`exolink.gait.clinical`), not on its lengths, masses or the body's size.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from ..checks import finite_number, short_repr
from ..errors import ArgumentError
from ..model.parts import BaseKind

if TYPE_CHECKING:
    from ..loads_table import LoadsTable
    from ..model import Chain
    from .motion import AngleAdapter, Conditioning, GaitMotion

__all__ = ["GAIT_SUFFIXES", "OPTIONS", "GaitOptions", "check_gait_files", "is_gait_file",
           "leg_adapter", "read_gait_loads", "read_gait_motion"]

#: The suffixes of gait-lab files.
GAIT_SUFFIXES = (".c3d", ".mot", ".sto")
#: The gait options, by key (`GaitOptions`' fields; a sweep's ``[[motions]]`` keys).
OPTIONS = ("side", "cycle", "lowpass_hz", "filter_order", "crop", "foot_link",
           "loads_lowpass_hz")


def _integer(value: object, minimum: int) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) and value >= minimum


@dataclass(frozen=True)
class GaitOptions:
    """How a gait file becomes a motion and loads (``docs/gait.md``); None: the default.

    Parameters
    ----------
    side : {"left", "right"} or None
        The leg: a C3D trial's angles, events and force plates, the ``_l``/``_r`` columns
        of a ``.mot`` (required with a C3D file).
    cycle : int or None
        The side's gait cycle of a C3D trial, from 1 (default 1; 0: the whole trial).
    lowpass_hz : float or None
        Cutoff of each pass of the zero-lag Butterworth low-pass of the angles [Hz]
        (default 6; 0: none).
    filter_order : int or None
        Order of each pass of that filter (default 2).
    crop : (float, float) or None
        Keep the samples in ``[T0, T1]`` [s], after the cycle's cut.
    foot_link : int or None
        The link, from 1, that takes a gait file's ground reaction at its distal end
        (default: the last link, for a chain whose base moves).
    loads_lowpass_hz : float or None
        Low-pass a ``.mot`` loads file's columns too [Hz] (default: none).
    labels : mapping of str to str
        How messages name each option and the files (``motion``, ``loads``), e.g.
        ``{"lowpass_hz": "--lowpass"}``; an option without a label is named by its key.
        A label starting with ``--`` reads ``--side left``, another ``side = 'left'``.

    Raises
    ------
    ArgumentError
        A value out of its range or of the wrong type, named by its label.
    """

    side: str | None = None
    cycle: int | None = None
    lowpass_hz: float | None = None
    filter_order: int | None = None
    crop: tuple[float, float] | None = None
    foot_link: int | None = None
    loads_lowpass_hz: float | None = None
    labels: Mapping[str, str] = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self) -> None:
        checks = {
            "side": (lambda v: v in ("left", "right"), "must be 'left' or 'right'"),
            "cycle": (lambda v: _integer(v, 0), "must be an integer >= 0 (0: the whole trial)"),
            "lowpass_hz": (lambda v: finite_number(v, minimum=0), "must be a number >= 0 [Hz]"),
            "filter_order": (lambda v: _integer(v, 1), "must be an integer >= 1"),
            "crop": (lambda v: isinstance(v, (tuple, list)) and len(v) == 2
                     and all(finite_number(x) for x in v), "must be two times [T0, T1] [s]"),
            "foot_link": (lambda v: _integer(v, 1), "must be an integer >= 1 (a link)"),
            "loads_lowpass_hz": (lambda v: finite_number(v, minimum=0),
                                 "must be a number >= 0 [Hz]"),
        }
        for key, (ok, rule) in checks.items():
            value = getattr(self, key)
            if value is not None and not ok(value):
                raise ArgumentError(f"{self.setting(key, value)} {rule}")
        if self.crop is not None:
            object.__setattr__(self, "crop", (float(self.crop[0]), float(self.crop[1])))

    def label(self, key: str) -> str:
        """How messages name option (or file) ``key``."""
        return self.labels.get(key, key)

    def setting(self, key: str, value: object) -> str:
        """``--side left`` or ``side = 'left'``: option ``key`` set to ``value``."""
        label = self.label(key)
        if label.startswith("--"):
            return f"{label} {value}"
        shown = (repr(os.fspath(value)) if isinstance(value, (str, os.PathLike))
                 else short_repr(value))
        return f"{label} = {shown}"

    def given(self) -> tuple[str, ...]:
        """The keys of the options that are set."""
        return tuple(k for k in OPTIONS if getattr(self, k) is not None)

    def conditioning(self) -> Conditioning:
        """The angles' filter and crop (`exolink.gait.motion.Conditioning`)."""
        from .motion import DEFAULT_CONDITIONING, Conditioning

        cutoff = DEFAULT_CONDITIONING.cutoff_hz if self.lowpass_hz is None else self.lowpass_hz
        return Conditioning(cutoff_hz=cutoff or None,
                            order=self.filter_order or DEFAULT_CONDITIONING.order,
                            window=self.crop)


def is_gait_file(path: str | os.PathLike | None) -> bool:
    """Whether ``path`` names a gait-lab file (by its suffix, `GAIT_SUFFIXES`)."""
    return path is not None and Path(path).suffix.lower() in GAIT_SUFFIXES


def _is_c3d(path: str | os.PathLike) -> bool:
    return Path(path).suffix.lower() == ".c3d"


def check_gait_files(motion: str | os.PathLike, loads: str | os.PathLike | None,
                     options: GaitOptions) -> None:
    """Refuse gait options without a gait file, and a C3D file without a side.

    Parameters
    ----------
    motion : path-like
        The motion file.
    loads : path-like or None
        The loads file, if any.
    options : GaitOptions

    Raises
    ------
    ArgumentError
        One line naming the option (or the file) and its value.
    """
    if not (is_gait_file(motion) or is_gait_file(loads)) and options.given():
        raise ArgumentError(f"{options.label(options.given()[0])} is for gait-lab files "
                            f"(.c3d, .mot, .sto); {options.setting('motion', motion)} is not one")
    for key, name in (("motion", motion), ("loads", loads)):
        if name is not None and _is_c3d(name):
            _c3d_side(options, key, name)


def _c3d_side(options: GaitOptions, key: str, path: str | os.PathLike) -> str:
    """The side a C3D file ``path`` (option ``key``) is read for; refused when not given."""
    if options.side is None:
        raise ArgumentError(f"{options.setting(key, path)}: a C3D trial needs "
                            f"{options.setting('side', 'left')} or "
                            f"{options.setting('side', 'right')}")
    return options.side


def leg_adapter(chain: Chain, side: str | None) -> AngleAdapter | None:
    """The clinical-angle adapter of a leg template (`exolink.gait.clinical.angle_adapter`).

    Parameters
    ----------
    chain : Chain
        The chain the motion is for.
    side : {"left", "right"} or None
        The leg (default left: a ``.mot`` without a side).

    Returns
    -------
    AngleAdapter or None
        None for a chain that is not a leg template: then a gait file's columns must be
        the chain's coordinates, and clinical angles are refused by the reader.
    """
    from .clinical import angle_adapter, layout_of

    try:
        layout_of(chain)
    except ArgumentError:
        return None
    return angle_adapter(chain, side or "left")


def read_gait_motion(path: str | os.PathLike, chain: Chain, options: GaitOptions
                     ) -> GaitMotion:
    """The motion of a gait file for ``chain``, conditioned as ``options`` say.

    Parameters
    ----------
    path : path-like
        A C3D trial (the side's Plug-in Gait angles, cut to its cycle; for a chain whose
        base moves, the hip joint centre as the base's position) or an OpenSim
        ``.mot``/``.sto`` motion.
    chain : Chain
        The chain (a leg template for clinical angles, `leg_adapter`).
    options : GaitOptions

    Returns
    -------
    GaitMotion

    Raises
    ------
    ExolinkError
        A C3D file without a side, a cycle asked of a file without events, and what
        the readers refuse (a cycle that is not there, a crop outside the samples,
        clinical angles for a chain that is not a leg template, ...), one line naming
        the file.
    """
    from .motion import c3d_motion
    from .opensim import storage_motion

    adapter = leg_adapter(chain, options.side)
    if _is_c3d(path):
        cycle = 1 if options.cycle is None else options.cycle
        return c3d_motion(path, side=_c3d_side(options, "motion", path), cycle=cycle or None,
                          adapter=adapter, conditioning=options.conditioning(),
                          hip_centre=chain.base is BaseKind.MOTION)
    if options.cycle is not None:
        raise ArgumentError(f"{options.label('cycle')}: {options.setting('motion', path)} has "
                            f"no gait events (crop it with {options.label('crop')} T0 T1)")
    return storage_motion(path, side=options.side, adapter=adapter,
                          conditioning=options.conditioning())


def read_gait_loads(path: str | os.PathLike, chain: Chain, options: GaitOptions
                    ) -> LoadsTable:
    """The ground reaction of a gait file on the foot's link of ``chain``.

    Parameters
    ----------
    path : path-like
        A C3D trial (its force plates on the side's foot, `exolink.gait.ground`) or an
        OpenSim external-loads ``.mot`` (every force on the foot's link).
    chain : Chain
        The chain; by default the foot is its last link, distal section, when its base
        moves (a leg hung from the hip); a fixed base needs ``foot_link``.
    options : GaitOptions

    Returns
    -------
    LoadsTable
        World-frame forces at world points (centres of pressure).

    Raises
    ------
    ExolinkError
        A C3D file without a side, a fixed base without ``foot_link``, a foot link the
        chain does not have, and what the readers refuse, one line.
    """
    link = options.foot_link
    if link is None:
        if chain.base is not BaseKind.MOTION:
            raise ArgumentError(f"{options.setting('loads', path)}: the model's base is fixed "
                                "(a leg rooted at the ankle): the stance foot is the base and "
                                "its ground reaction enters through A_0; give "
                                f"{options.label('foot_link')} (a link, from 1) to put it on "
                                "that link anyway")
        link = chain.n_links
    if link > chain.n_links:
        raise ArgumentError(f"{options.setting('foot_link', link)}: the chain has "
                            f"{chain.n_links} link(s)")
    if _is_c3d(path):
        from .c3d import read_c3d
        from .events import read_events
        from .forceplates import read_force_plates
        from .ground import side_loads

        side = _c3d_side(options, "loads", path)
        trial = read_c3d(path)
        return side_loads(read_force_plates(trial), read_events(trial), side,
                          link=link, source=trial.source)
    from .opensim import storage_loads

    return storage_loads(path, link=link, cutoff_hz=options.loads_lowpass_hz or None,
                         order=options.filter_order or 2)
