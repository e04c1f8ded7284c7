"""A small sweep with its report, and the page's embedded data, for the sweep report tests.

The spec has two motions (the article's walk sampled twice), a catalogue choice, designs
that are invalid (a shin too long for its inertia), infeasible (no motor for a drive) and
over a constraint, so that every section of the page has something to show.
"""

from __future__ import annotations

import base64
import json
import math
from pathlib import Path

import numpy as np

from exolink.cli import main

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

SPEC = """
[model]
file = "{model}"
[[motions]]
file = "{motion}"
samples = 121
name = "walk"
[[motions]]
file = "{motion}"
samples = 61
name = "walk61"
[sampling]
method = "grid"
[[parameters]]
path = "links[0].proximal.length_m"
values = [0.10, 0.12, 0.15, 0.18]
[[parameters]]
path = "drives.xi_1.lead"
values = [0.002, 0.004]
[[parameters]]
path = "motion.speed_factor"
values = [0.5, 0.65, 0.8]
[[parameters]]
path = "sizing.catalogue"
values = ["example", "datasheets"]
[objectives]
rank = "motor_mass_kg"
pareto = ["peak_F_1_N", "positive_work_J"]
[constraints]
max = {{ peak_electrical_power_W = 700.0 }}
"""


def run_small_sweep(folder: Path, objectives: str = "") -> tuple[Path, Path]:
    """The spec file and the ``--out`` folder of the small sweep, run with ``--report``;
    ``objectives`` more lines of its ``[objectives]`` (``maximize = [...]``)."""
    spec = folder / "spec.toml"
    text = SPEC.format(model=EXAMPLES / "article.toml", motion=EXAMPLES / "article_motion.toml")
    spec.write_text(text.replace("[constraints]", objectives + "[constraints]"))
    out = folder / "out"
    assert main(["sweep", str(spec), "--out", str(out), "--workers", "1", "--report"]) == 0
    return spec, out


def page_data(page: Path) -> dict:
    """The JSON embedded in a report page."""
    return page_data_of(page.read_text(encoding="utf-8"))


def page_data_of(text: str) -> dict:
    """The JSON embedded in a report page's text."""
    start = text.index('<script type="application/json" id="exolink-data">')
    start = text.index(">", start) + 1
    return json.loads(text[start:text.index("</script>", start)].replace("<\\/", "</"))


def unpacked(text: str) -> np.ndarray:
    """A column of the page's data (little-endian float32, base64) as float64."""
    return np.frombuffer(base64.b64decode(text), dtype="<f4").astype(float)


def as_shown(value: float) -> float:
    """A number as the page holds it (float32)."""
    return float(np.float32(value))


def worst_by_design(frame, column: str, maximized: bool = False) -> dict[str, float]:
    """Per design key, the largest value of ``column`` over its motions, the smallest when
    ``maximized``; a NaN motion left out (not applicable), NaN if every motion is."""
    out: dict[str, float] = {}
    pick = min if maximized else max
    for key, value in zip(frame["design_key"], frame[column], strict=True):
        value, before = float(value), out.get(key, math.nan)
        out[key] = value if math.isnan(before) else before if math.isnan(value) else pick(
            before, value)
    return out


def front_by_dominance(points: list[tuple[float, float]],
                       maximized: tuple[bool, bool] = (False, False)) -> set[tuple[float, float]]:
    """The points no other point dominates (each coordinate minimized, or maximized where
    ``maximized`` says so), by pairwise comparison."""
    a = np.array(points, dtype=float)
    kept = set()
    for x, y in a:
        better_x = a[:, 0] > x if maximized[0] else a[:, 0] < x
        better_y = a[:, 1] > y if maximized[1] else a[:, 1] < y
        dominated = (((a[:, 0] == x) | better_x) & ((a[:, 1] == y) | better_y)
                     & (better_x | better_y)).any()
        if not dominated:
            kept.add((float(x), float(y)))
    return kept
