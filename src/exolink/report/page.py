"""The report page: one self-contained HTML file of a case's results.

Every script, style and datum is inline (Plotly's ``plotly.min.js`` and exolink's
player, ``data/report.js``), so the page opens offline and fetches nothing. Sections
appear when their results are in the folder (`exolink.report.results`).
"""

from __future__ import annotations

import html
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from importlib.resources import files
from typing import TYPE_CHECKING, Any

import numpy as np

from .._version import __version__
from ..breakdown import force_breakdown
from ..errors import ArgumentError
from ..model.parts import BaseKind
from ..names import (
    GAIT_PERCENT,
    force_name,
    is_coordinate,
    is_lengthwise_force,
    is_torque,
    kind_of,
    link_of,
    text_label,
)
from . import figures as F
from .scene import scene

if TYPE_CHECKING:
    from ..model import Chain
    from ..motion import Trajectory
    from .results import Results

__all__ = ["Case", "check_report", "escape", "html_table", "number", "page_html",
           "plotly_js", "report_html"]

#: The most frames of the animated leg (a longer motion is sampled evenly, ends kept).
MAX_FRAMES = 600
#: How close ``|sin alpha_i|`` may come to 0 before the report warns of gimbal lock.
NEAR_GIMBAL_LOCK = 0.1
#: How short a drive section ``xi_i`` may get [m] before the report warns that it closes.
NEAR_CLOSED = 1e-3


@dataclass(frozen=True)
class Case:
    """What the report says about the case it shows.

    Parameters
    ----------
    title : str
        The case's name (e.g. ``"Article, two links"``).
    model : str
        Where the model comes from (a file, or ``"the article's leg"``).
    motion : str
        Where the motion comes from (a file, the article's law (9), a simulation).
    options : dict of str to str
        The options of the run, as given (e.g. ``{"--samples": "361"}``).
    article : bool
        The article's case: the report adds the errata note of ``docs/errata.md``.
    """

    title: str = "exolink case"
    model: str = "not given"
    motion: str = "not given"
    options: dict[str, str] = field(default_factory=dict)
    article: bool = False


def check_report() -> None:
    """Check that a report can be written: ``plotly`` is installed.

    Raises
    ------
    ArgumentError
        When it is not (``pip install "exolink[report]"``).
    """
    import importlib.util

    if importlib.util.find_spec("plotly") is None:
        raise ArgumentError('--report needs plotly: pip install "exolink[report]"')


def plotly_js() -> str:
    """The text of ``plotly.min.js`` from the installed ``plotly`` package.

    Raises
    ------
    ArgumentError
        When ``plotly`` is not installed (``pip install "exolink[report]"``).
    """
    try:
        path = files("plotly") / "package_data" / "plotly.min.js"
        return path.read_text(encoding="utf-8")
    except (ModuleNotFoundError, FileNotFoundError):
        raise ArgumentError('the report needs plotly: pip install "exolink[report]"') from None


def escape(text: object) -> str:
    """``text`` as HTML text (``&``, ``<``, ``>`` and quotes escaped)."""
    return html.escape(str(text), quote=True)


def number(x: float, digits: int = 4) -> str:
    """A number to ``digits`` significant digits for a table cell; ``–`` if not finite."""
    return "–" if not math.isfinite(x) else f"{x:.{digits}g}"


def html_table(header: Sequence[str], rows: Sequence[Sequence[object]], cls: str = "") -> str:
    """An HTML table of ``header`` and ``rows`` (cells escaped), of CSS class ``cls``."""
    head = "".join(f"<th>{escape(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{escape(c)}</td>" for c in row) + "</tr>" for row in rows)
    return f'<table class="{cls}"><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>'


def _model_table(chain: Chain) -> str:
    rows = []
    for i, link in enumerate(chain.links, start=1):
        for part, s in (("proximal", link.proximal), ("distal", link.distal)):
            rows.append([f"{i} {link.name or ''}".strip(), part, chain.hinge(i).value
                         if part == "proximal" else "", number(s.length), number(s.mass),
                         number(s.inertia), number(s.axial_inertia),
                         number(s.com if s.com is not None else s.length / 2),
                         "variable" if link.fixed_xi is None else number(link.fixed_xi)])
    return html_table(["link", "section", "hinge", "length [m]", "mass [kg]", "I [kg·m²]",
                   "J [kg·m²]", "centre of mass [m]", "ξ [m]"], rows)


def _case_section(case: Case, chain: Chain | None) -> str:
    rows = [["model", case.model], ["motion", case.motion], ["exolink", __version__]]
    rows += [[k, v] for k, v in case.options.items()]
    parts = [f"<h2>Case</h2>{html_table(['item', 'value'], rows, 'case')}"]
    if chain is not None:
        parts.append(f"<h3>Model ({chain.n_links} links, {chain.dof} coordinates)</h3>"
                     + _model_table(chain))
    return "\n".join(parts)


def _summary_table(summary: Mapping[str, Any]) -> str:
    units = summary.get("units", {})
    rows = [[text_label(name), units.get(name, ""), number(s["peak"]), f"{s['t_peak']:.4f}",
             number(s["rms"])] for name, s in summary.get("forces", {}).items()]
    out = html_table(["force", "unit", "peak |Q|", "t at peak [s]", "RMS"], rows)
    reaction = summary.get("base_reaction")
    if reaction:
        rows = [[c, reaction["units"].get(c, ""), number(s["peak"]), f"{s['t_peak']:.4f}",
                 number(s["rms"])] for c, s in reaction["columns"].items()]
        out += ("<h3>Base reaction on link 1 (world frame, moment about A₀)</h3>"
                + html_table(["column", "unit", "peak", "t at peak [s]", "RMS"], rows))
    return out


def _motion_warnings(t: np.ndarray, q: np.ndarray, coordinates: Sequence[str]) -> list[str]:
    """Singularities and closing drives along a motion, as sentences."""
    out = []
    for k, c in enumerate(coordinates):
        kind = kind_of(c)
        if kind == "alpha":
            s = np.abs(np.sin(q[:, k]))
            j = int(np.argmin(s))
            if s[j] < NEAR_GIMBAL_LOCK:
                out.append(f"{c} comes near gimbal lock: |sin {c}| = {s[j]:.3g} at "
                           f"t = {t[j]:.4g} s (the hinge's axes line up; forces grow there)")
        elif kind == "xi":
            j = int(np.argmin(q[:, k]))
            if q[j, k] < NEAR_CLOSED:
                out.append(f"{c} = {q[j, k]:.3g} m at t = {t[j]:.4g} s: the drive of link "
                           f"{link_of(c)} closes (its rigid sections meet)")
    return out


def _errata() -> str:
    return ("<h2>Errata: the article's printed equations</h2><p>The article's printed "
            "equations (2)–(4) disagree with its own kinetic energy (1) and energy integral "
            "(6) (gravity terms, trigonometric factors, missing parentheses). exolink does "
            "not transcribe them: it derives the dynamics from the kinematics of "
            "<code>docs/conventions.md</code>, and its kinetic energy reproduces the "
            "article's (1), with the article's β counted from the horizontal. The forces "
            "shown here are those of the derived equations; <code>docs/errata.md</code> "
            "sets the printed (2)–(4), (6) and (7) against them term by term. With the "
            "article's thin links (J = 0) the mass matrix is singular (nullity n − 1): "
            "inverse dynamics is unaffected, a forward simulation needs J &gt; 0.</p>")


class _Page:
    """The figures, the leg's frames and the HTML sections of one report, in order."""

    def __init__(self) -> None:
        self.figures: dict[str, Any] = {}
        self.leg: dict[str, Any] | None = None
        self.sections: list[str] = []
        self.warnings: list[str] = []
        self.forces = ""  # the force plots, placed beside the leg when there is one

    def figure(self, key: str, fig: dict[str, Any]) -> str:
        self.figures[key] = fig
        return f'<div class="plot" id="{key}"></div>'


def _leg_html() -> str:
    return ('<div class="leg"><div class="plot" id="leg"></div><div class="controls">'
            '<button id="leg-play" type="button">▶ play</button>'
            '<input id="leg-slider" type="range" min="0" max="0" value="0" step="1" '
            'aria-label="frame">'
            '<label>speed <select id="leg-speed"><option value="0.1">0.1×</option>'
            '<option value="0.25">0.25×</option><option value="0.5">0.5×</option>'
            '<option value="1" selected>1×</option><option value="2">2×</option></select>'
            '</label><span id="leg-clock">t = 0 s</span></div><p class="note">Drag to '
            'orbit, scroll to zoom; click a force plot to show that instant.</p></div>')


def _abscissa(results: Results) -> F.Abscissa:
    """% gait when ``gait.csv`` has it (a gait cycle), else the controls' time."""
    assert results.controls is not None
    if results.gait is not None and GAIT_PERCENT in results.gait:
        return F.Abscissa(results.gait[GAIT_PERCENT], "gait cycle [%]", GAIT_PERCENT)
    return F.Abscissa(results.controls.t)


def _breakdown_section(page: _Page, results: Results, chain: Chain,
                       motion: Trajectory | None, x: F.Abscissa) -> None:
    """The parts of the controls' forces (`exolink.breakdown`), the loads' part from Q."""
    from ..synthesis import motion_base

    controls = results.controls
    assert controls is not None
    t = controls.t
    if motion is not None:
        _, qd, qdd = motion.evaluate(t)
        how = "exact, from the prescribed motion"
        base = motion_base(chain, motion, t)
    else:
        from ..actuators.requirements import segment_from_table

        seg = segment_from_table(results.folder / "controls.csv")
        qd, qdd, how = seg.qd, seg.qdd, seg.derivatives
        base = None
        page.warnings.append(f"velocities and accelerations of the breakdown: {how} "
                             "(least accurate at the ends of the table)")
    parts = force_breakdown(chain, q=controls.q, qd=qd, qdd=qdd, base=base, total=controls.Q)
    worst = float(np.abs(parts.loads).max())
    moving = ("" if motion is not None or chain.base is not BaseKind.MOTION
              else " and the moving base's (the report has no motion)")
    page.sections.append(
        "<h2>Gravity, velocity, inertia and loads</h2>"
        + page.figure("breakdown", F.breakdown_figure(x, parts))
        + f"<p class=\"note\">q̇, q̈: {escape(how)}. The loads' part is what Q leaves of gravity "
          f"+ velocity + inertia (<code>exolink.breakdown</code>): the external loads'"
          f"{escape(moving)}, else rounding; its largest magnitude is {worst:.3g} (N·m or N).</p>")


def _parts_at_peaks(summary: Mapping[str, Any]) -> str:
    """The breakdown's sentence per force (``summary.json``'s ``breakdown``), as a list."""
    forces = summary.get("breakdown", {}).get("forces", {})
    items = "".join(f"<li>{escape(entry['text'])}</li>" for entry in forces.values())
    return f"<h3>The parts at each force's peak</h3><ul>{items}</ul>" if items else ""


def _gait_label(column: str) -> str:
    """``knee_extensor_moment_Nmkg`` -> ``knee extensor moment``, ``M_beta_1_Nmkg`` -> M β₁."""
    for suffix in ("_Nmkg", "_Nkg", "_Nm", "_N"):
        if column.endswith(suffix):
            column = column[:-len(suffix)]
            break
    if is_torque(column) or is_lengthwise_force(column):
        return text_label(column)
    return column.replace("_", " ")


def _gait_section(page: _Page, results: Results, x: F.Abscissa) -> None:
    """The named joint moments and the per-kg columns of ``gait.csv``, with the bands."""
    gait = results.gait
    assert gait is not None
    entry = (results.summary or {}).get("gait", {})
    units = {c: str(u).replace("*", "·") for c, u in entry.get("units", {}).items()}
    named = [c for c in gait if c.endswith("_moment_Nm")]
    per_kg = [c for c in gait if c.endswith(("_Nmkg", "_Nkg"))]
    normative = entry.get("normative", {})
    parts = ["<h2>Joint moments, per kg, normative bands</h2>"]
    if named:
        parts.append(page.figure("moments", F.curves_figure(
            x, [(_gait_label(c), gait[c]) for c in named], "Named joint moments",
            "moment [N·m]")))
    if per_kg:
        label = {c: f"{_gait_label(c)} per kg" for c in per_kg}
        bands = {label[c]: _band(n["band"]) for c, n in normative.items()
                 if c in label and "band" in n}
        body = entry.get("body_mass_kg")
        title = f"Per kg of body mass ({number(body)} kg)" if body else "Per kg of body mass"
        parts.append(page.figure("per-kg", F.gait_figure(
            x, [(label[c], gait[c], units.get(c, "")) for c in per_kg], title, bands=bands)))
    if normative:
        rows = [[c, number(_or_nan(n.get("correlation")), 3),
                 number(_or_nan(n.get("peak_ratio")), 3),
                 number(_or_nan(n.get("rms_difference")), 3), units.get(c, ""),
                 number(_or_nan(n.get("within_band_percent")), 3), n.get("source", "")]
                for c, n in normative.items()]
        parts.append("<h3>Against the normative bands</h3>" + html_table(
            ["column", "correlation r", "peak ratio", "RMS difference", "unit",
             "within mean ± SD [% of the cycle]", "band file"], rows))
    page.sections.append("".join(parts))


def _band(band: Mapping[str, Any]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A band of ``summary.json``'s ``gait.normative``: % gait [%], mean, SD."""
    percent, mean, sd = (np.asarray(band[k], dtype=float) for k in ("percent", "mean", "sd"))
    return percent, mean, sd


def _or_nan(value: float | None) -> float:
    """A figure of ``summary.json`` (None where undefined) as a float."""
    return math.nan if value is None else float(value)


def _controls_sections(page: _Page, results: Results, chain: Chain | None,
                       motion: Trajectory | None) -> None:
    controls = results.controls
    assert controls is not None
    Q, forces = controls.Q, list(controls.forces)
    x = _abscissa(results)
    plots: list[str] = []
    for what, test in (("Hinge torques", is_torque), ("Lengthwise forces", is_lengthwise_force)):
        idx = [k for k, f in enumerate(forces) if test(f)]
        if idx:
            plots.append(page.figure(f"forces-{len(plots)}", F.forces_figure(
                x, Q[:, idx], [forces[k] for k in idx], what)))
    page.forces = "".join(plots)
    if chain is not None:
        if tuple(chain.coordinates) != tuple(controls.coordinates):
            raise ArgumentError(f"{results.folder / 'controls.csv'}: its coordinates "
                                f"{', '.join(controls.coordinates)} are not the model's "
                                f"{', '.join(chain.coordinates)}")
        _breakdown_section(page, results, chain, motion, x)
        page.warnings += _motion_warnings(controls.t, controls.q, controls.coordinates)
    if results.gait is not None:
        _gait_section(page, results, x)
    if results.summary is not None:
        page.sections.append("<h2>Summary</h2>" + _summary_table(results.summary)
                             + _parts_at_peaks(results.summary))
        page.warnings += [str(w) for w in results.summary.get("warnings", [])]


def _simulation_sections(page: _Page, results: Results) -> None:
    states = results.states
    assert states is not None
    coordinates = [c for c in states if c != "t" and is_coordinate(c)]
    q = np.column_stack([states[c] for c in coordinates])
    t = states["t"]
    E, W = states["E"], states["W"]
    residual = float(np.abs(E - E[0] - W).max())
    scale = max(abs(float(E[0])), float(np.abs(states["T"]).max()), 1e-300)
    sim = results.simulation or {}
    status = sim.get("status", "unknown (no simulation.json)")
    message = sim.get("message", "")
    if status not in ("finished",):
        page.warnings.append(f"simulation {status}: {message}")
    page.sections.append(
        "<h2>Simulation</h2>"
        + f"<p>Status: <b>{escape(status)}</b>. {escape(message)}</p>"
        + page.figure("sim-coordinates", F.coordinates_figure(t, q, coordinates))
        + page.figure("sim-energy", F.energy_figure(states))
        + f"<p class=\"note\">Energy balance: largest |E − E(0) − W| = {residual:.3g} J "
          f"({residual / scale:.3g} of the energies' scale) over {len(t)} samples "
          f"on [{t[0]:.6g}, {t[-1]:.6g}] s.</p>")
    page.warnings += _motion_warnings(t, q, coordinates)


def _sizing_sections(page: _Page, results: Results) -> None:
    sizing = results.sizing
    assert sizing is not None
    req = sizing["requirements.csv"]
    rows = [[text_label(r["drive"]), f"{r['force_unit']}, {r['speed_unit']}"]
            + [number(float(r[c]) if r[c] else math.nan) for c in (
                "peak_abs_force", "rms_force", "peak_abs_speed", "peak_abs_power_W",
                "mean_power_W", "positive_work_J", "negative_work_J")]
            for r in req]
    parts = ["<h2>Drive sizing</h2><h3>Requirements (load side)</h3>",
             html_table(["drive", "units", "peak |Q|", "RMS Q", "peak |speed|", "peak |power| [W]",
                     "mean power [W]", "work + [J]", "work − [J]"], rows)]
    picked = []
    for r in sizing["selection.csv"]:
        if r["feasible"] == "1" and r["rank"] in ("1", "2", "3"):
            picked.append([text_label(r["drive"]), r["rank"], r["motor"],
                           number(float(r["mass_kg"])), number(float(r["ratio"])),
                           number(float(r["motor_peak_torque_Nm"])),
                           number(float(r["motor_rms_torque_Nm"])),
                           number(float(r["motor_peak_speed_rad_s"])),
                           f"{float(r['margin']):.1%}"])
    drives = sorted({r["drive"] for r in sizing["selection.csv"]})
    unsized = [d for d in drives if not any(p[0] == text_label(d) for p in picked)]
    for d in unsized:
        page.warnings.append(f"sizing: no feasible motor for {d} (see selection.csv)")
    parts += ["<h3>Best feasible motors (up to 3 per drive)</h3>",
              html_table(["drive", "rank", "motor", "mass [kg]", "ratio N", "peak τ_m [N·m]",
                      "RMS τ_m [N·m]", "peak ω_m [rad/s]", "margin"], picked)]
    points = sizing["operating_points.csv"]
    t = np.array([float(r["t"]) for r in points])
    sized = [r["drive"] for r in req if r["transmission"] != "not sized"]
    series = [(c, t, np.array([float(r[f"qd_{c}"]) for r in points]),
               np.array([float(r[force_name(c)]) for r in points])) for c in sized]
    if series:
        parts.append("<h3>Torque–speed</h3>" + page.figure("load-side",
                                                           F.load_side_figure(series)))
        parts.append("<p class=\"note\">Motor-side envelopes: the "
                     "<code>torque_speed_&lt;drive&gt;.png</code> files of the sizing run.</p>")
    page.sections.append("".join(parts))


def report_html(results: Results, *, chain: Chain | None = None,
                motion: Trajectory | None = None, case: Case | None = None) -> str:
    """The report page of an output folder's results, as one HTML text.

    Parameters
    ----------
    results : Results
        What `read_results` found in the folder.
    chain : Chain, optional
        The model: adds its table, the animated 3-D leg and the gravity, velocity,
        inertia and loads parts of the controls (`exolink.breakdown`).
    motion : Trajectory, optional
        The prescribed motion of the controls, for exact velocities and accelerations
        in the breakdown (without it: cubic splines of ``controls.csv``), and the base's
        motion of a chain whose base moves.
    case : Case, optional
        What the report says about the case.

    Returns
    -------
    str
        The whole page, every script, style and datum inline.

    Raises
    ------
    ArgumentError
        The controls do not belong to the model, or ``plotly`` is not installed.
    """
    case = case or Case()
    page = _Page()
    page.sections.append(_case_section(case, chain))
    motion_t: np.ndarray | None = None
    motion_q: np.ndarray | None = None
    if results.controls is not None:
        _controls_sections(page, results, chain, motion)
        motion_t, motion_q = results.controls.t, results.controls.q
    if results.states is not None:
        _simulation_sections(page, results)
        if motion_t is None:
            names = [c for c in results.states if is_coordinate(c)]
            motion_t = results.states["t"]
            motion_q = np.column_stack([results.states[c] for c in names])
    if chain is not None and motion_t is not None and motion_q is not None:
        keep = np.unique(np.linspace(0, len(motion_t) - 1, min(len(motion_t), MAX_FRAMES))
                         .round().astype(int))
        s = scene(chain, motion_t[keep], motion_q[keep], motion)
        page.figures["leg"] = F.leg_figure(s)
        abscissae = {"t": F.values(s.t)}
        if results.controls is not None and results.gait is not None \
                and GAIT_PERCENT in results.gait:
            abscissae[GAIT_PERCENT] = F.values(results.gait[GAIT_PERCENT][keep])
        page.leg = {"t": F.values(s.t), "frames": F.leg_frames(s), "abscissae": abscissae}
        title = "The leg in motion" + (" and its generalized forces" if page.forces else "")
        page.sections.insert(1, f'<h2>{title}</h2><div class="duo">{_leg_html()}'
                                f'<div class="side">{page.forces}</div></div>')
    elif page.forces:
        page.sections.insert(1, "<h2>Generalized forces</h2>" + page.forces)
    if results.sizing is not None:
        _sizing_sections(page, results)
    if case.article:
        page.sections.append(_errata())
    notes = "".join(f"<li>{escape(w)}</li>" for w in page.warnings) or "<li>none</li>"
    page.sections.insert(1, f'<h2>Warnings</h2><ul class="warnings">{notes}</ul>')
    return page_html(case.title, page.sections, {"figures": page.figures, "leg": page.leg},
                     "report.js")


def page_html(title: str, sections: Sequence[str], data: Mapping[str, Any],
              script: str) -> str:
    """A whole self-contained page: the style, Plotly, the sections, the data, a script.

    Parameters
    ----------
    title : str
        The page's title and heading.
    sections : sequence of str
        The HTML of each section, in order.
    data : mapping
        Embedded as JSON in ``<script id="exolink-data">`` (no NaN: None instead).
    script : str
        The file of ``exolink/data`` that draws the page from its data.

    Returns
    -------
    str
        The page, every script, style and datum inline.

    Raises
    ------
    ArgumentError
        When ``plotly`` is not installed.
    """
    text = json.dumps(data, separators=(",", ":"), allow_nan=False).replace("</", "<\\/")
    player = (files("exolink") / "data" / script).read_text(encoding="utf-8")
    return "\n".join([
        "<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
        f"<title>{escape(title)} — exolink report</title>",
        f"<style>{_CSS}</style>", f"<script>{plotly_js()}</script>", "</head><body>",
        f"<header><h1>{escape(title)}</h1><p>exolink {__version__} report · SI units "
        "throughout</p></header><main>",
        *[f"<section>{s}</section>" for s in sections],
        "</main>", f'<script type="application/json" id="exolink-data">{text}</script>',
        f"<script>{player}</script>", "</body></html>", ""])


_CSS = """
body{font-family:"DejaVu Sans",Arial,sans-serif;margin:0;color:#222;background:#fafafa}
header{background:#1f4e79;color:#fff;padding:12px 24px}header h1{margin:0;font-size:22px}
header p{margin:4px 0 0;opacity:.85}main{max-width:1500px;margin:0 auto;padding:8px 24px}
section{background:#fff;border:1px solid #ddd;border-radius:6px;margin:14px 0;padding:6px 16px;
overflow-x:auto}
h2{font-size:18px;color:#1f4e79}h3{font-size:15px}
table{border-collapse:collapse;margin:6px 0 12px;font-size:13px}
td,th{border:1px solid #ccc;padding:3px 8px;text-align:right}
td:first-child,th:first-child{text-align:left}table.case td{text-align:left}
.plot{width:100%;min-height:360px}.duo{display:flex;gap:12px;flex-wrap:wrap}
.duo .leg{flex:1 1 440px;min-width:360px}.duo .side{flex:1 1 560px;min-width:420px}
.note{color:#555;font-size:13px}
.controls{display:flex;gap:12px;align-items:center}#leg-slider{flex:1}
ul.warnings li{color:#8a4b00}p.warning{color:#8a4b00}
pre.spec{background:#f4f4f4;border:1px solid #ddd;padding:8px;font-size:12px;overflow:auto;
max-height:420px}select{font-size:13px}
"""
