"""A batch of designs through the compiled kernels and the batched motor choice.

`evaluate_designs` builds every design for the kernels (`exolink.sweep.build`: the base
packed once, the varied numbers patched in), runs the inverse dynamics of each design
along each motion (one kernel call over all its samples), then sizes every drive of all
the designs of a motion together (`exolink.actuators.batched.lightest_motors`: one
compiled pass over designs, motors and samples) and sums the totals per design as
arrays. A design whose model, drives or template values are refused is a row with
``valid`` False and the refusal's text in ``reason``; it does not stop the batch.

Columns of the result (one row per design and motion, units in the names):
``design_key, motion``, the parameters (by key path), ``valid, reason, feasible``
(every drive has a motor and every constraint holds), per generalized force ``peak_<F>_<u>``
and ``rms_<F>_<u>`` (``u``: ``Nm`` or ``N``), per drive ``motor_<c>``, ``motor_mass_<c>_kg``,
``ratio_<c>``, ``part_<c>`` (the chosen gearhead or screw of a drive naming parts, else
``""``), ``feasible_<c>``, ``positive_work_<c>_J``, for a hold drive (sized for its
adjustment, `exolink.actuators.batched.lightest_holding_motors`) also ``held_<F>_<u>``
(the largest load held), ``hold_reserve_<c>`` (the holding's reserve at the chosen
ratio) and ``adjustment_energy_<c>_J`` (drawn per adjustment), then ``motor_mass_kg`` (total,
NaN unless every drive has a motor), ``transmission_mass_kg``, ``drive_mass_kg`` (motors
and transmissions), ``energy_per_cycle_J`` and ``peak_electrical_power_W``
(`exolink.actuators.totals`: the drives share one supply that takes no energy back; NaN
unless every drive has a motor; a hold drive's adjustments at their rate per hour),
``energy_per_km_J`` (with ``[sizing] stride_m``),
``positive_work_J`` (the drives' positive work per cycle, load side) and with
``reaction`` the base reaction's peaks ``peak_reaction_*``; with a body mass the peaks
and RMS per kg (``peak_<F>_Nmkg``, ...), along a gait cycle ``peak_<F>_at_gait_pct``,
with normative bands their figures ``band_*`` (`exolink.sweep.gait_columns`). A design
is feasible when every ``[constraints] max`` column is at most and every ``min`` column
at least its bound.
"""

from __future__ import annotations

import weakref
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from ..actuators.batched import lightest_holding_motors, lightest_motors
from ..actuators.requirements import trapezoid_weights
from ..actuators.totals import electrical_power
from ..checks import match_coordinates
from ..errors import ExolinkError
from ..names import REACTION_COLUMNS, is_torque
from .build import BuiltDesign, DesignBuilder
from .gait_columns import normative_columns, peak_percent_columns, per_kg_columns
from .spec import CATALOGUE, SampledMotion, SpecError, SweepSpec

if TYPE_CHECKING:
    import pandas as pd

    from ..actuators import Catalogue
    from ..actuators.transmissions import Transmission

__all__ = ["CHUNK", "check_columns", "evaluate_designs", "force_column",
           "result_columns"]

#: Designs evaluated together (of one structure and catalogue): their (D, S, dof)
#: arrays stay within the processor's caches, and every per-design cost is amortized.
CHUNK = 256


def force_column(stat: str, force: str) -> str:
    """The results column of a statistic of a generalized force, e.g. ``peak_F_1_N``."""
    return f"{stat}_{force}_{'Nm' if is_torque(force) else 'N'}"


def _reason(exc: ExolinkError) -> str:
    return "; ".join(line.strip() for line in str(exc).splitlines() if line.strip())


def _part_name(tr: Transmission, j: int, feasible: bool) -> str:
    """The catalogue part of ``tr``'s candidate ``j`` ("" without a part, or infeasible)."""
    chosen = (tr.candidates or (tr,))[j]
    return "" if chosen.part is None or not feasible else chosen.part.name


def _inverse_dynamics(designs: list[BuiltDesign], motion: SampledMotion,
                      order: list[int]) -> np.ndarray:
    """Q of every design along ``motion`` at its speed, (D, S, dof) [N*m or N].

    A motion with a moving base or loads goes through `exolink.dynamics.inverse_dynamics`
    with the design's chain (built whole: about a millisecond per design) and its loads
    (`SampledMotion.loads_on`: a load on an attachment at the design's attachment); a
    plain one straight to the kernel with the design's packing.
    """
    from ..compiled import FULL, rnea_kernel

    if not motion.plain:
        from ..dynamics import inverse_dynamics

        q, qd, qdd = (x[:, order] for x in (motion.q, motion.qd, motion.qdd))
        return np.stack([inverse_dynamics(d.chain, q=q, qd=qd, qdd=qdd,
                                          loads=motion.loads_on(d.chain), base=motion.base)
                         for d in designs])
    q = np.ascontiguousarray(motion.q[:, order]).reshape(-1)
    scaled: dict[float, tuple[np.ndarray, np.ndarray]] = {}
    Q = np.empty((len(designs),) + motion.q.shape)
    for k, d in enumerate(designs):
        if d.speed not in scaled:
            scaled[d.speed] = (np.ascontiguousarray(motion.qd[:, order] * d.speed).reshape(-1),
                               np.ascontiguousarray(motion.qdd[:, order] * d.speed ** 2
                                                    ).reshape(-1))
        rnea_kernel(d.P, q, *scaled[d.speed], d.g, FULL, Q[k].reshape(-1))
    return Q


def _reactions(designs: list[BuiltDesign], motion: SampledMotion,
               order: list[int]) -> np.ndarray:
    """The base reaction of every design along ``motion``, (D, S, 6) [N, N*m]."""
    from ..dynamics import base_reaction

    q, qd, qdd = (x[:, order] for x in (motion.q, motion.qd, motion.qdd))
    return np.stack([base_reaction(d.chain, q=q, qd=qd * d.speed, qdd=qdd * d.speed ** 2,
                                   loads=motion.loads_on(d.chain), base=motion.base)
                     for d in designs])


def _motion_columns(spec: SweepSpec, motion: SampledMotion, designs: list[BuiltDesign],
                    catalogue: Catalogue, masses: np.ndarray | None
                    ) -> dict[str, np.ndarray | list]:
    """The result columns of ``designs`` (valid, same coordinates) along ``motion``.

    ``masses``: the designs' body masses [kg] (the per-kg columns), or None. ``feasible``:
    every drive has a motor (`_motion_rows` adds the constraints).
    """
    columns: dict[str, np.ndarray | list] = {}
    D = len(designs)
    order = match_coordinates(designs[0].coordinates, motion.coordinates, what="motion")
    Q = _inverse_dynamics(designs, motion, order)
    speeds = np.array([d.speed for d in designs])
    weights = trapezoid_weights(motion.t)                            # (S,) [s]
    w = weights[None, :] / speeds[:, None]                           # (D, S) [s]
    period = motion.period / speeds                                 # (D,) [s]
    finite = np.isfinite(Q).all(axis=(1, 2))
    columns["valid"] = finite
    columns["reason"] = ["" if ok else "a generalized force is not finite" for ok in finite]
    for k, force in enumerate(designs[0].forces):
        columns[force_column("peak", force)] = np.abs(Q[:, :, k]).max(axis=1)
        columns[force_column("rms", force)] = np.sqrt((w * Q[:, :, k] ** 2).sum(axis=1)
                                                      / period)
    if spec.reaction:
        R = _reactions(designs, motion, order)
        for k, name in enumerate(REACTION_COLUMNS):
            columns[f"peak_{name}"] = np.abs(R[:, :, k]).max(axis=1)
    if masses is not None:
        columns.update(per_kg_columns(columns, masses))
    if motion.percent is not None:
        columns.update(peak_percent_columns(Q, designs[0].forces, motion.percent))
    if spec.bands:
        columns.update(normative_columns(Q, motion, designs[0].forces, masses, spec.bands))
    motor_mass, transmission_mass = np.zeros(D), np.zeros(D)
    work, bus = np.zeros(D), np.zeros(Q.shape[:2])
    adjusting, adjust_peaks = np.zeros(D), np.zeros(D)  # the hold drives' adjustments
    feasible = finite.copy()
    cat = catalogue
    Q = np.where(finite[:, None, None], Q, 0.0)
    for k, c in enumerate(designs[0].coordinates):
        if c not in designs[0].transmissions:  # not sized (all designs of a group alike)
            continue
        trs = [d.transmissions[c] for d in designs]
        Qk = np.ascontiguousarray(Q[:, :, k])
        qd = motion.qd[None, :, order[k]] * speeds[:, None]                 # (D, S)
        qdd = motion.qdd[None, :, order[k]] * (speeds ** 2)[:, None]
        drive_work = (w * np.maximum(Qk * qd, 0.0)).sum(axis=1)
        work += drive_work
        if trs[0].hold is not None:  # ``hold`` is not a number: alike in every design
            held = lightest_holding_motors(Qk, cat, trs, spec.reserve, spec.walk)
            got, ok = held.motors, held.motors.feasible & finite
            adjusting += np.where(ok, held.energy_per_cycle(period), np.nan)
            adjust_peaks += np.where(ok, held.peak_power, np.nan)
            columns[force_column("held", designs[0].forces[k])] = held.held_load
            columns[f"hold_reserve_{c}"] = held.reserve
            columns[f"adjustment_energy_{c}_J"] = held.adjustment_energy
        else:
            # Cycle means do not depend on the speed factor (weights and period scale
            # alike): the motion's own weights and period serve every design; the
            # winding's response (thermal data) runs in each design's real time.
            got = lightest_motors(Qk, qd, qdd, weights, motion.period, cat, trs,
                                  spec.reserve, t=motion.t - motion.t[0], speed=speeds,
                                  walk=spec.walk)
            ok = got.feasible & finite
            pick = np.maximum(got.motor, 0)
            bus += np.where(ok[:, None], electrical_power(
                got.torque, got.speed, cat.resistance[pick][:, None],
                cat.torque_constant[pick][:, None]), np.nan)
        feasible &= ok
        motor_mass += np.where(ok, got.mass, np.nan)
        transmission_mass += got.transmission_mass
        columns[f"motor_{c}"] = [cat.names[m] if m >= 0 else "" for m in got.motor]
        columns[f"motor_mass_{c}_kg"] = got.mass
        columns[f"ratio_{c}"] = got.ratio
        columns[f"part_{c}"] = [_part_name(tr, j, ok_d) for tr, j, ok_d in
                                zip(trs, got.part, ok, strict=True)]
        columns[f"feasible_{c}"] = ok
        columns[f"positive_work_{c}_J"] = drive_work
    # NaN unless every drive has a motor; a hold drive's adjustments at their rate, and
    # their peak added to the gait's (an adjustment may come at any moment)
    energy = (w * np.maximum(bus, 0.0)).sum(axis=1) + adjusting
    columns["motor_mass_kg"] = motor_mass
    columns["transmission_mass_kg"] = transmission_mass
    columns["drive_mass_kg"] = motor_mass + transmission_mass
    columns["energy_per_cycle_J"] = energy
    columns["energy_per_km_J"] = (energy * 1000 / spec.stride if spec.stride is not None
                                  else np.full(D, np.nan))
    columns["peak_electrical_power_W"] = bus.max(axis=1) + adjust_peaks
    columns["positive_work_J"] = work
    columns["feasible"] = feasible
    return columns


def _motion_rows(spec: SweepSpec, motion: SampledMotion, designs: list[BuiltDesign],
                 catalogue: Catalogue, masses: np.ndarray | None
                 ) -> dict[str, np.ndarray | list]:
    """`_motion_columns`, ``feasible`` also within every ``[constraints]`` bound.

    A bound on a column this motion does not have (a ``_at_gait_pct`` column on a
    motion that is no gait cycle; `check_columns` has made sure some motion has it) does
    not apply to it, as `exolink.sweep.ranking.worst_by_design` leaves such a motion out.
    """
    columns = _motion_columns(spec, motion, designs, catalogue, masses)
    feasible = np.asarray(columns["feasible"], dtype=bool)
    for name, limit in spec.limits.items():
        if name in columns:
            feasible = feasible & (np.asarray(columns[name], dtype=float) <= limit)
    for name, least in spec.minimums.items():
        if name in columns:
            feasible = feasible & (np.asarray(columns[name], dtype=float) >= least)
    columns["feasible"] = feasible
    return columns


def result_columns(spec: SweepSpec) -> dict[str, np.dtype]:
    """The columns ``spec``'s sweep gives a valid design, with their kinds, from the spec.

    Every design of a spec has the base model's structure (coordinates, forces) and
    drives (which hold), so its columns are those the evaluation gives the base model (the
    spec's model, drives and catalogue, no parameter applied) along every motion: the same
    code names them here and in the results (a motion that is no gait cycle lacks the
    ``_at_gait_pct`` columns). `check_columns` checks the objectives and constraints
    against them before any design is computed.

    Parameters
    ----------
    spec : SweepSpec

    Returns
    -------
    dict of str to numpy.dtype
        In the results' order, after ``design_key``, ``motion`` and the parameters;
        numbers of kind ``"f"``, flags (``valid``, ``feasible``, ``feasible_<c>``) ``"b"``,
        names (``reason``, ``motor_<c>``, ``part_<c>``) of another kind.

    Raises
    ------
    ExolinkError
        The base model or drives refused (then no design could be evaluated).
    """
    base = DesignBuilder(spec).build({})
    masses = spec.body_masses([{}])
    kinds: dict[str, np.dtype] = {}
    for motion in spec.motions:
        for name, values in _motion_columns(spec, motion, [base], spec.catalogue,
                                            masses).items():
            kinds.setdefault(name, np.asarray(values).dtype)
    return kinds


def evaluate_designs(spec: SweepSpec, designs: Sequence[dict[str, float]] | None = None
                     ) -> pd.DataFrame:
    """Synthesize, size and score ``designs`` along every motion of ``spec``, in this process.

    Parameters
    ----------
    spec : SweepSpec
    designs : sequence of dict, optional
        Parameter path -> value; default every design of ``spec``.

    Returns
    -------
    pandas.DataFrame
        One row per design and motion, in that order (columns: the module docstring).

    Raises
    ------
    SpecError
        Before any design: an objective or constraint that is not a numeric results
        column (`check_columns`).
    """
    check_columns(spec)
    return _evaluate(spec, designs)


def _evaluate(spec: SweepSpec, designs: Sequence[dict[str, float]] | None) -> pd.DataFrame:
    """`evaluate_designs` of a spec whose columns were checked.

    A sweep's task calls it: its client checked the spec (`exolink.sweep.run`).
    """
    import pandas as pd

    designs = spec.designs if designs is None else designs
    builder = DesignBuilder(spec)
    built: list[BuiltDesign | str] = []
    for design in designs:
        try:
            built.append(builder.build(design))
        except ExolinkError as exc:
            built.append(_reason(exc))
    groups: dict[tuple, list[int]] = {}
    for j, b in enumerate(built):
        if isinstance(b, BuiltDesign):
            key = (b.coordinates, designs[j].get(CATALOGUE))
            groups.setdefault(key, []).append(j)
    invalid = [j for j, b in enumerate(built) if isinstance(b, str)]
    keys = [spec.design_key(d) for d in designs]
    masses = spec.body_masses(designs)
    frames = []
    for motion in spec.motions:
        parts = []
        for members in groups.values():
            for lo in range(0, len(members), CHUNK):
                idx = members[lo:lo + CHUNK]
                group = [b for j in idx if isinstance(b := built[j], BuiltDesign)]
                cat = spec.catalogue_of(designs[idx[0]])
                parts.append(pd.DataFrame(_motion_rows(
                    spec, motion, group, cat, None if masses is None else masses[idx]),
                    index=idx))
        if invalid:
            parts.append(pd.DataFrame({"valid": False, "reason": [built[j] for j in invalid],
                                       "feasible": False}, index=invalid))
        frame = pd.concat(parts).sort_index() if len(parts) > 1 else parts[0]
        frame.insert(0, "design_key", keys)
        frame.insert(1, "motion", motion.name)
        for k, p in enumerate(spec.parameters):
            frame.insert(2 + k, p.path, [d[p.path] for d in designs])
        frames.append(frame)
    return pd.concat(frames, ignore_index=True)


#: The specs `check_columns` passed, by identity, with the columns they named then: each
#: is checked once in a process, and again if its objectives or constraints change.
_CHECKED: weakref.WeakKeyDictionary[SweepSpec, tuple] = weakref.WeakKeyDictionary()


def check_columns(spec: SweepSpec) -> None:
    """Refuse an objective or constraint that is not a numeric column of the results.

    Every entry point that computes designs calls it first (`evaluate_designs`, and in
    `exolink.sweep.run` `warm_up`, `prepare_workers`, `compute_sweep`, `run_sweep`, the
    latter before its cluster starts), so that a misspelt or absent column (or a
    parameter, a name, a flag) is refused before any design is computed, not by the
    ranking after the sweep, nor by a ``KeyError`` from a constraint's evaluation. The
    columns are `result_columns` (0.3 s in a fresh process, which loads the kernels): a
    spec that passed is remembered (by identity, with the columns it named) and not
    checked again in this process unless those changed (its constraints are dicts),
    and a sweep's tasks, whose client checked it, do not check it.

    Parameters
    ----------
    spec : SweepSpec

    Raises
    ------
    SpecError
        One line naming the spec, the key, the column and the spec's numeric columns.
    """
    named = tuple(spec.space.named_columns())
    if _CHECKED.get(spec) == named:
        return
    try:
        kinds = result_columns(spec)
    except ExolinkError as exc:
        raise SpecError(f"{spec.source}: the base model and drives: "
                        f"{str(exc).splitlines()[0]}") from None
    numbers = [name for name, kind in kinds.items() if kind.kind == "f"]
    params = {p.path for p in spec.parameters}
    for key, name in named:
        if name not in numbers:
            what = ("is a parameter" if name in params else
                    "is not a number" if name in kinds else "is not a results column")
            raise SpecError(f"{spec.source}: {key}: {name} {what}; the numeric results "
                            f"columns of this spec: {', '.join(numbers)}")
    _CHECKED[spec] = named
