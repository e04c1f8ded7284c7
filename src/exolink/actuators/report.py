"""The files of a sizing run: requirements, selection, operating points, plots, report."""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ..io.atomic import atomic_write_text
from ..io.tables import write_table
from ..names import acceleration_name, force_name, unit_of, velocity_name
from ..plots import save_figure
from .catalogue import Catalogue
from .chosen import CHOSEN_FILE, choose, chosen_drives_csv
from .holding import check_holding, sizing_cycle
from .requirements import DutyCycle, Requirements, requirements
from .selection import LABELS, RESERVE, TORQUE_UNIT, DriveSelection, Option, select_all
from .thermal import Walk
from .totals import DesignTotals, design_totals
from .transmissions import Transmission

__all__ = ["best", "plot_torque_speed", "write_sizing"]

REQUIREMENT_COLUMNS = (
    "drive", "force", "force_unit", "speed_unit", "peak_abs_force", "t_at_peak_s",
    "rms_force", "peak_abs_speed", "peak_abs_power_W", "mean_power_W", "positive_work_J",
    "negative_work_J", "cycle_period_s", "transmission")
SELECTION_COLUMNS = (
    "drive", "rank", "motor", "feasible", "ratio_min", "ratio_max", "allowed_ratio_min",
    "allowed_ratio_max", "ratio", "rms_optimal_ratio", "motor_peak_torque_Nm",
    "motor_rms_torque_Nm", "motor_peak_speed_rad_s", "peak_current_A", "rms_current_A",
    "reflected_inertia", "reflected_inertia_unit", "util_peak", "util_rms", "util_speed",
    "util_voltage", "util_thermal", "winding_temperature_C", "margin", "rating_scale",
    "limiting", "headroom_limiting", "mass_kg", "part", "transmission_mass_kg", "failing",
    "source")


def _csv_units(coordinate: str) -> tuple[str, str]:
    """Force and speed units as the CSV files spell them: ASCII (``N*m``; docs/sizing.md)."""
    return unit_of(force_name(coordinate)).replace("·", "*"), f"{unit_of(coordinate)}/s"


def _text_units(coordinate: str) -> tuple[str, str]:
    """Force and speed units for plots and ``sizing.md`` (``N·m``, as `unit_of`)."""
    return unit_of(force_name(coordinate)), f"{unit_of(coordinate)}/s"


def _num(x: float) -> str:
    return "" if x is None or not math.isfinite(x) else repr(float(x))


def _csv(header: Sequence[str], rows: list[list]) -> str:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(header)
    writer.writerows(rows)
    return buf.getvalue()


def _requirement_rows(req: Requirements, drives: dict[str, Transmission]) -> list[list]:
    rows = []
    for k, c in enumerate(req.coordinates):
        fu, su = _csv_units(c)
        rows.append([c, force_name(c), fu, su] + [_num(x[k]) for x in (
            req.peak_force, req.t_peak_force, req.rms_force, req.peak_speed, req.peak_power,
            req.mean_power, req.positive_work, req.negative_work)]
            + [_num(req.period), drives[c].describe() if c in drives else "not sized"])
    return rows


def _selection_rows(selections: list[DriveSelection], cat: Catalogue) -> list[list]:
    rows = []
    for sel in selections:
        unit = "kg" if sel.transmission.linear else "kg*m^2"
        for rank, o in enumerate(sel.options, start=1):
            lo, hi = sel.transmission_of(o).ratio_range
            rows.append([
                sel.coordinate, rank if o.feasible else "", o.motor, int(o.feasible),
                _num(o.interval[0]), _num(o.interval[1]), _num(lo), _num(hi), _num(o.ratio),
                _num(o.rms_optimal_ratio), _num(o.peak_torque), _num(o.rms_torque),
                _num(o.peak_speed), _num(o.peak_current), _num(o.rms_current),
                _num(o.reflected_inertia), unit,
                *map(_num, o.utilization.values()), _num(o.winding_temperature),
                _num(o.margin), _num(o.scale),
                str(o.limiting), _num(o.headroom[o.limiting]),
                _num(o.mass), o.part, _num(o.transmission_mass), o.failing,
                cat.sources[cat.names.index(o.motor)]])
    return rows


def _envelope(cat: Catalogue, j: int) -> tuple[np.ndarray, np.ndarray]:
    """The motor's torque-speed envelope as a closed polygon (speed [rad/s], torque [N*m])."""
    w = np.linspace(-cat.max_speed[j], cat.max_speed[j], 201)
    slope, stall, peak = cat.speed_slope[j], cat.stall_torque[j], cat.peak_torque[j]
    upper = np.minimum(peak, stall - slope * w)
    lower = np.maximum(-peak, -stall - slope * w)
    return np.concatenate([w, w[::-1], w[:1]]), np.concatenate([upper, lower[::-1], upper[:1]])


def plot_torque_speed(cycle: DutyCycle, sel: DriveSelection, cat: Catalogue, *,
                      top: int = 3) -> Figure:
    """Operating points of one drive, load side and motor side, with motor envelopes.

    Left: the load's operating points ``(qd, Q)`` over the cycle, coloured by time.
    Right: for the ``top`` best feasible motors (when none is feasible: the closest ones,
    at their compromise ratios) at their chosen ratios, the motor-side
    points ``(w_m, tau_m)``, the envelope (peak torque up to the maximum speed, cut by
    the voltage limit when the catalogue gives electrical data) and the continuous
    torque (dashed); the continuous operating zone (within the continuous torque) is
    shaded dark, the intermittent one (up to the envelope) light.

    Parameters
    ----------
    cycle : DutyCycle
        The duty cycle the drive was sized for; holds ``sel.coordinate``.
    sel : DriveSelection
        The ranked motors of the drive (`select`).
    cat : Catalogue
        The catalogue ``sel`` was ranked from (for the motors' ratings).
    top : int
        How many motors to show, a count.

    Returns
    -------
    matplotlib.figure.Figure
        Axes in [rad/s] or [m/s] and [N*m] or [N] (load side), [rad/s] and [N*m]
        (motor side).
    """
    k = cycle.coordinates.index(sel.coordinate)
    fu, su = _text_units(sel.coordinate)
    fig = Figure(figsize=(13, 4.6), layout="constrained")
    left, right = fig.subplots(1, 2)
    t, qd, qdd, Q = cycle.t, cycle.qd[:, k], cycle.qdd[:, k], cycle.Q[:, k]
    points = left.scatter(qd, Q, c=t, s=6, cmap="viridis")
    fig.colorbar(points, ax=left, label="time in the cycle [s]")
    left.axhline(0, color="0.6", lw=0.8)
    left.axvline(0, color="0.6", lw=0.8)
    left.set_xlabel(f"speed of {sel.coordinate} [{su}]")
    left.set_ylabel(f"{force_name(sel.coordinate)} [{fu}]")
    left.set_title("load side")
    left.grid(alpha=0.3)
    shown = sel.feasible[:top] or sel.options[:top]  # the best feasible, else the closest
    for n, o in enumerate(shown):
        j = cat.names.index(o.motor)
        color = f"C{n}"
        tr = sel.transmission_of(o)
        tau = tr.motor_torque(Q, qd, qdd, o.ratio, cat.rotor_inertia[j])
        w = tr.motor_speed(qd, o.ratio)
        ew, et = _envelope(cat, j)
        state = "" if o.feasible else ", infeasible"
        right.plot(ew, et, color=color, lw=1.4,
                   label=f"{o.motor}{f' + {o.part}' if o.part else ''}, N = {o.ratio:.3g}"
                         f"{state}")
        right.fill(ew, et, color=color, alpha=0.06, lw=0)  # intermittent zone
        cont = np.clip(et, -cat.continuous_torque[j], cat.continuous_torque[j])
        right.fill(ew, cont, color=color, alpha=0.14, lw=0)  # continuous zone
        for sign in (1, -1):
            right.plot([-cat.max_speed[j], cat.max_speed[j]],
                       [sign * cat.continuous_torque[j]] * 2, color=color, lw=1, ls="--")
        right.plot(w, tau, ".", color=color, ms=2.5)
    right.axhline(0, color="0.6", lw=0.8)
    right.axvline(0, color="0.6", lw=0.8)
    right.set_xlabel("motor speed [rad/s]")
    right.set_ylabel(f"motor torque [{TORQUE_UNIT}]")
    right.set_title("motor side (dark: continuous zone, light: intermittent)")
    right.grid(alpha=0.3)
    if shown:
        # right of the axes: the envelopes fill the plot, a legend inside would cover them
        right.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize="small")
    fig.suptitle(f"{sel.coordinate}: {sel.transmission.describe()}")
    return fig


def _fmt(x: float, digits: int = 4) -> str:
    return "–" if not math.isfinite(x) else f"{x:.{digits}g}"


def _markdown(cycle: DutyCycle, req: Requirements, selections: list[DriveSelection],
              drives: dict[str, Transmission], cat: Catalogue, inputs: dict[str, str],
              plots: dict[str, str], top: int, walk: Walk, reserve: float) -> str:
    lines = ["# Drive sizing", ""]
    unsized = [c for c in cycle.coordinates if c not in drives]
    lines += [f"- {what}: `{where}`" for what, where in inputs.items()]
    derivatives = sorted({s.derivatives for s in cycle.segments})
    lines += [f"- Velocities and accelerations: {'; '.join(derivatives)}.",
              f"- Duty cycle: {cycle.description}. RMS values, mean power and work are per "
              f"cycle of T = {cycle.period:.6g} s (loaded {cycle.loaded:.6g} s).",
              f"- Winding temperatures (motors with thermal data): the peak over the last of "
              f"{walk.cycles(cycle.period)} cycles (a walk of {walk.duration:.6g} s) at "
              f"{walk.ambient:.3g} °C ambient, two-node model; motors without thermal data: "
              "the RMS rule only.",
              f"- Reserve: {reserve:.0%} of every rating (a motor is feasible, and its "
              f"ratio chosen, within {1 - reserve:.0%} of its peak and continuous torque, "
              "speed, voltage and allowed temperature rise).",
              f"- Sized: {', '.join(drives) or 'none'}; **not sized** (no drive given): "
              f"{', '.join(unsized) or 'none'}.",
              f"- Catalogue: {len(cat)} motors"
              + (", all rows illustrative (no datasheet cited)"
                 if all(s == "illustrative" for s in cat.sources) else "") + ".", ""]
    lines += ["## Requirements (load side)", "",
              "| drive | unit | peak abs Q | RMS Q | peak abs speed | peak abs power [W] "
              "| mean power [W] | work + [J] | work − [J] |",
              "|---|---|---:|---:|---:|---:|---:|---:|---:|"]
    for k, c in enumerate(req.coordinates):
        fu, su = _text_units(c)
        lines.append(f"| {c} | {fu}, {su} | {_fmt(req.peak_force[k])} | "
                     f"{_fmt(req.rms_force[k])} | {_fmt(req.peak_speed[k])} | "
                     f"{_fmt(req.peak_power[k])} | {_fmt(req.mean_power[k])} | "
                     f"{_fmt(req.positive_work[k])} | {_fmt(req.negative_work[k])} |")
    lines.append("")
    for sel in selections:
        lines += _drive_section(sel, plots.get(sel.coordinate), top)
        lines += _parts_section(cycle, sel)
    if unsized:
        lines += ["## Not sized", "", f"No drive given for: {', '.join(unsized)}.", ""]
    lines += ["## Conventions", "",
              "Motor torque `tau_m = Q e / (c N) + J_m c N qdd`, motor speed `c N qd`, with "
              "`c = 1` (gear), `2 pi / lead` (screw), `1 / r` (rack); `e = 1 / eta` while "
              "the drive delivers power (`Q qd >= 0`), `e = eta_b` while it is back-driven. "
              "A motor is feasible when a ratio in the allowed range keeps the peak torque, "
              "the RMS torque over the cycle, the peak speed (and, with electrical data, the "
              "voltage) within its ratings; the chosen ratio minimizes the RMS motor torque. "
              "Ranked by mass, then by margin `1 − s`, with `s` the smallest common factor of "
              "all the motor's ratings that would still fit some allowed ratio; 'use at N' "
              "is requirement / rating at the chosen ratio, and the headroom of a rating at "
              "N is 1 − use (the smallest one is named: the rating that limits the design). "
              "Details: `docs/sizing.md`.", ""]
    return "\n".join(lines)


def _use(o: Option) -> str:
    return ", ".join("–" if math.isnan(u) else f"{u:.0%}" for u in o.utilization.values())


def _candidates_section(sel: DriveSelection) -> list[str]:
    """Per candidate part: its lightest feasible motor, or why none fits."""
    chosen = sel.options[0]
    lines = [f"Parts considered ({len(sel.candidates)}): the lightest feasible motor + part "
             f"is chosen{f' ({chosen.motor} + {chosen.part})' if chosen.feasible else ''}.",
             "", "| part | part mass [kg] | best motor | motor + part [kg] | feasible "
             "| why not |", "|---|---:|---|---:|---|---|"]
    for part, o in sel.by_part().items():
        lines.append(f"| {part} | {_fmt(o.transmission_mass)} | {o.motor} | "
                     f"{_fmt(o.total_mass)} | {'yes' if o.feasible else 'no'} | "
                     f"{o.failing or '–'} |")
    return lines + [""]


def _drive_section(sel: DriveSelection, plot: str | None, top: int) -> list[str]:
    part = f" (part {sel.options[0].part})" if sel.options[0].part else ""
    lines = [f"## {sel.coordinate}", "",
             f"Transmission: {sel.transmission.describe()}{part}.", ""]
    if sel.candidates:
        lines += _candidates_section(sel)
    feasible = sel.feasible
    if feasible:
        lines += [f"{len(feasible)} feasible motor(s); the best {min(top, len(feasible))}:", "",
                  f"| rank | motor | part | mass [kg] | N | feasible N | peak τ [{TORQUE_UNIT}] "
                  f"| RMS τ [{TORQUE_UNIT}] "
                  "| peak ω [rad/s] | winding [°C] | use at N: peak, RMS, speed, voltage, "
                  "thermal | smallest headroom at N |",
                  "|---:|---|---|---:|---:|---|---:|---:|---:|---:|---|---|"]
        for rank, o in enumerate(feasible[:top], start=1):
            lines.append(f"| {rank} | {o.motor} | {o.part or '–'} | {_fmt(o.total_mass)} | "
                         f"{_fmt(o.ratio)} | "
                         f"[{_fmt(o.interval[0])}, {_fmt(o.interval[1])}] | "
                         f"{_fmt(o.peak_torque)} | {_fmt(o.rms_torque)} | "
                         f"{_fmt(o.peak_speed)} | {_fmt(o.winding_temperature, 3)} | "
                         f"{_use(o)} | "
                         f"{LABELS[o.limiting]} {o.headroom[o.limiting]:.0%} |")
        lines.append("")
    else:
        lines += ["**No feasible motor.** Closest, with the limits that fail:", ""]
        lines += [f"- {o.motor}{f' + {o.part}' if o.part else ''} ({_fmt(o.total_mass)} kg): "
                  f"{o.failing}" for o in sel.options[:top]]
        lines.append("")
    if plot:
        lines += [f"![{sel.coordinate} torque-speed]({plot})", ""]
    return lines


def _parts_section(cycle: DutyCycle, sel: DriveSelection) -> list[str]:
    """The transmission as a part: mass, inertia, friction, backlash, holding, screw."""
    tr, o = sel.transmission, sel.options[0]
    fu = unit_of(force_name(sel.coordinate))
    unknown = tr.part is not None and math.isnan(tr.part.mass)  # blank in the catalogue
    mass = (f"mass of {tr.part.name} not given by its datasheet (counted as 0 kg)"
            if unknown and tr.part is not None else f"mass {tr.mass:g} kg")
    notes = [mass, f"inertia at the motor {tr.inertia:g} kg·m²",
             f"Coulomb friction {tr.coulomb:g} {fu}"]
    if tr.backlash is not None:
        notes.append(f"backlash {tr.backlash:g} {unit_of(sel.coordinate)} (noted, not modelled)")
    lines = [f"Transmission as a part: {', '.join(notes)}.", ""]
    k = cycle.coordinates.index(sel.coordinate)
    held = float(np.abs(cycle.Q[:, k]).max())
    if tr.hold is not None:
        h = check_holding(tr, held, o.ratio)
        state = "holds" if h.holds else "**does not hold**"
        lines += [f"**Hold drive** (adjusted rarely): held load {held:.4g} {fu} by its "
                  f"{h.means}, which {state}: {h.detail}.",
                  f"Sized for its adjustment: {tr.hold.adjust_speed:g} "
                  f"{unit_of(sel.coordinate)}/s against "
                  f"{tr.hold.adjust_load if tr.hold.adjust_load is not None else held:.4g} "
                  f"{fu} for {tr.hold.adjust_time:g} s (the motors above); "
                  f"{tr.hold.adjustments_per_hour:g} adjustment(s) per hour of walking count "
                  "in the energy, in a screw's L10 life and in the winding's temperature "
                  "(heated while adjusting only: held, the motor is off).", ""]
    duty = sizing_cycle(tr, cycle)
    j = duty.coordinates.index(sel.coordinate)
    check = tr.screw_check(duty.Q[:, j], duty.qd[:, j], duty.weights, duty.period, held)
    if check is not None and tr.screw is not None:
        sc = tr.screw
        bad = check.failures()
        lines += [f"Screw ({sc.ends}, root diameter {sc.root_diameter * 1e3:.3g} mm"
                  + (f", length {sc.length * 1e3:.4g} mm" if sc.length else "") + "): "
                  + check.describe() + (f". **Fails**: {'; '.join(bad)}." if bad else "."),
                  ""]
    return lines


def _totals_section(totals: DesignTotals) -> str:
    """The design's totals in Markdown."""
    km = ("–" if math.isnan(totals.energy_per_km)
          else f"{totals.energy_per_km / 1e3:.4g} kJ/km")
    lines = ["## Totals of the design", "",
             f"Chosen motors: {totals.motor_mass:.4g} kg, transmissions "
             f"{totals.transmission_mass:.4g} kg (total {totals.mass:.4g} kg); energy per "
             f"cycle {totals.energy_per_cycle:.4g} J (no regeneration), per km {km}; peak "
             f"electrical power {totals.peak_electrical_power:.4g} W "
             "(`exolink.actuators.totals`).", "",
             "| drive | motor | motor [kg] | transmission [kg] | energy per cycle [J] "
             "| peak power [W] |", "|---|---|---:|---:|---:|---:|"]
    lines += [f"| {c} | {d.motor} | {d.motor_mass:.4g} | {d.transmission_mass:.4g} | "
              f"{d.energy_per_cycle:.4g} | {d.peak_power:.4g} |"
              for c, d in totals.drives.items()]
    return "\n".join(lines + [""])


def write_sizing(cycle: DutyCycle, drives: dict[str, Transmission], catalogue: Catalogue,
                 out: Path, *, inputs: dict[str, str] | None = None,
                 top: int = 3, selections: list[DriveSelection] | None = None,
                 walk: Walk | None = None, totals: DesignTotals | None = None,
                 reserve: float = RESERVE) -> list[DriveSelection]:
    """Size every drive and write the run's files into the folder ``out`` (atomically).

    Files: ``requirements.csv`` (load side, one row per coordinate),
    ``operating_points.csv`` (``t`` and, per coordinate, ``<c>``, ``qd_<c>``, ``qdd_<c>``
    and its force, over the cycle: itself a controls table with derivatives),
    ``selection.csv`` (one row per drive and motor, ranked), ``chosen_drives.csv`` (the
    chosen drive of every coordinate, `exolink.actuators.read_sizing`),
    ``torque_speed_<c>.png`` per
    sized drive, and ``sizing.md``.

    Parameters
    ----------
    cycle : DutyCycle
    drives : dict of str to Transmission
        Coordinates without a drive are listed as not sized.
    catalogue : Catalogue
    out : Path
        Existing folder.
    inputs : dict of str to str, optional
        Labels and paths of the input files, for the report.
    top : int
        Motors per drive in the report and the plots.
    selections : list of DriveSelection, optional
        The ranked options of every drive, if already computed (as `select_all`
        returns them for these ``drives``, ``cycle``, ``catalogue`` and ``walk``).
    walk : Walk, optional
        The walk for the winding temperatures (default `Walk()`).
    totals : DesignTotals, optional
        The design's totals (default: `design_totals` without a stride).
    reserve : float
        The fraction of every rating kept in reserve [-] (`exolink.actuators.selection.select`).

    Returns
    -------
    list of DriveSelection
    """
    walk = walk or Walk()
    if selections is None:
        selections = select_all(drives, cycle, catalogue, walk, reserve)
    totals = totals or design_totals(cycle, selections, catalogue)
    req = requirements(cycle)
    atomic_write_text(out / "requirements.csv",
                      _csv(REQUIREMENT_COLUMNS, _requirement_rows(req, drives)))
    names = ["t"]
    data = [cycle.t]
    for k, c in enumerate(cycle.coordinates):
        names += [c, velocity_name(c), acceleration_name(c), force_name(c)]
        data += [cycle.q[:, k], cycle.qd[:, k], cycle.qdd[:, k], cycle.Q[:, k]]
    write_table(out / "operating_points.csv", names, np.column_stack(data))
    atomic_write_text(out / "selection.csv",
                      _csv(SELECTION_COLUMNS, _selection_rows(selections, catalogue)))
    atomic_write_text(out / CHOSEN_FILE, chosen_drives_csv(
        [choose(sel, catalogue) for sel in selections],
        [c for c in cycle.coordinates if c not in drives]))
    plots = {}
    for sel in selections:
        name = f"torque_speed_{sel.coordinate}.png"
        save_figure(plot_torque_speed(sizing_cycle(sel.transmission, cycle), sel, catalogue,
                                      top=top), out / name)
        plots[sel.coordinate] = name
    atomic_write_text(out / "sizing.md", _markdown(cycle, req, selections, drives, catalogue,
                                                   inputs or {}, plots, top, walk, reserve)
                      + "\n" + _totals_section(totals))
    return selections


def best(sel: DriveSelection) -> Option | None:
    """The top-ranked feasible option, or None."""
    return sel.feasible[0] if sel.feasible else None
