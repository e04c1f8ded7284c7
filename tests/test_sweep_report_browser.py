"""The sweep's report in a real headless Chromium: it draws, its Pareto front is the front
of the dataset (for the spec's pair and for pairs of objectives chosen in its menus), drawn
as the staircase ``pareto.png`` draws, none for a column that is not an objective (no
direction), brushing keeps the designs within the ranges, and it fetches nothing."""

import numpy as np
import pytest

pytest.importorskip("dask.distributed")
pytest.importorskip("pyarrow")
pytest.importorskip("plotly")

from exolink.sweep.run import load_results  # noqa: E402

from ._sweep_report_helpers import (  # noqa: E402
    as_shown,
    front_by_dominance,
    run_small_sweep,
    worst_by_design,
)
from .browser import chromium_page  # noqa: E402

pytestmark = pytest.mark.slow


def _expected_front(frame, a, b, maximize=()):
    """The front of the feasible designs' worst objectives, computed here from the dataset
    (the objectives in ``maximize`` maximized, their worst motion their smallest)."""
    x, y = worst_by_design(frame, a, a in maximize), worst_by_design(frame, b, b in maximize)
    feasible = {k for k in x if frame["feasible"][frame["design_key"] == k].all()}
    front = front_by_dominance([(x[k], y[k]) for k in feasible], (a in maximize, b in maximize))
    return {(as_shown(px), as_shown(py)) for px, py in front}


def _trace(page, k):
    """The x and y of the Pareto plot's trace ``k`` as Plotly holds them."""
    return page.evaluate(f"(() => {{ const t = document.getElementById('pareto').data[{k}];"
                         " return [Array.from(t.x), Array.from(t.y)]; })()")


def _shown_front(page):
    """The front's designs drawn (trace 3), as float32."""
    return {(as_shown(px), as_shown(py)) for px, py in zip(*_trace(page, 3), strict=True)}


def _steps_as_the_png(out, page, a, b, maximize=()):
    """The staircase drawn (trace 2) is the one ``pareto.png`` draws for ``a``, ``b``."""
    import dataclasses

    import matplotlib.pyplot as plt

    from exolink.sweep.dataset import read_dataset
    from exolink.sweep.plots import pareto_figure

    space = read_dataset(out).space
    space = dataclasses.replace(space, pareto=(a, b), maximize=maximize)
    fig = pareto_figure(space, load_results(out))
    try:
        drawn = fig.axes[0].lines[0].get_xydata().T.tolist()
    finally:
        plt.close(fig)
    shown = _trace(page, 2)
    return len(shown[0]) >= 3 and shown == drawn == page.evaluate("window.exolinkSweep.steps")


def _title(page):
    return page.evaluate("document.getElementById('pareto').layout.title.text")


def _choose(page, x, y):
    page.evaluate("""([x, y]) => {
        for (const [id, v] of [['pareto-x', x], ['pareto-y', y]]) {
            const s = document.getElementById(id); s.value = v;
            s.dispatchEvent(new Event('change'));
        } }""", [x, y])
    page.wait_for_function("window.exolinkSweep.ready", timeout=30_000)


def test_the_sweep_report_draws_its_front_and_fetches_nothing(tmp_path):
    _, out = run_small_sweep(tmp_path)
    frame = load_results(out)
    with chromium_page(tmp_path / "profile") as (page, console, requests):
        page.goto((out / "report" / "report.html").as_uri())
        page.wait_for_function("window.exolinkSweep && window.exolinkSweep.ready",
                               timeout=60_000)
        drawn = page.evaluate("""() => ['pareto', 'parallel'].map(id => {
            const el = document.getElementById(id);
            return [el.data.length, el.querySelectorAll('canvas').length,
                    el.querySelectorAll('svg.main-svg').length];
        })""")
        assert drawn[0][0] == 4 and drawn[1][0] == 1
        assert all(canvases > 0 and svgs > 0 for _, canvases, svgs in drawn)
        axes = page.evaluate("document.querySelectorAll('#parallel g.y-axis').length")
        assert axes == 4 + 3  # the parameters and the spec's three objectives
        titles = page.evaluate("""() => { const l = document.getElementById('pareto').layout;
            return [l.xaxis.title.text, l.yaxis.title.text]; }""")
        assert titles == ["peak_F_1_N [N] (minimized)", "positive_work_J [J] (minimized)"]
        groups = page.evaluate("""() => Array.from(document.querySelectorAll(
            '#pareto-x optgroup')).map(g => [g.label, Array.from(g.children).map(
            o => o.textContent)])""")
        assert [g for g, _ in groups] == ["objectives", "other columns (no direction)"]
        assert groups[0][1] == ["motor_mass_kg [kg] (minimized)", "peak_F_1_N [N] (minimized)",
                                "positive_work_J [J] (minimized)"]
        assert "energy_per_cycle_J [J]" in groups[1][1]
        assert not any("minimized" in o for o in groups[1][1])
        # the spec's pair, then pairs of objectives chosen in the menus: the front is the
        # dataset's, drawn as pareto.png draws it
        shown = _shown_front(page)
        assert len(shown) >= 2 and shown == _expected_front(frame, "peak_F_1_N",
                                                             "positive_work_J")
        assert _steps_as_the_png(out, page, "peak_F_1_N", "positive_work_J")
        for a, b in (("motor_mass_kg", "peak_F_1_N"), ("positive_work_J", "peak_F_1_N")):
            _choose(page, a, b)
            assert page.evaluate("window.exolinkSweep.pair") == [a, b]
            assert _shown_front(page) == _expected_front(frame, a, b), (a, b)
            assert _steps_as_the_png(out, page, a, b), (a, b)
            px, py, key = page.evaluate("window.exolinkSweep.front")[0]
            assert worst_by_design(frame, a)[key] == px  # the dataset's numbers, exactly
            assert worst_by_design(frame, b)[key] == py
        # a column that is not an objective: no direction, no front
        _choose(page, "energy_per_cycle_J", "peak_F_1_N")
        assert _trace(page, 2) == _trace(page, 3) == [[], []]
        assert page.evaluate("window.exolinkSweep.front") == []
        assert _title(page) == ("Designs, no front (x not an objective, y minimized; worst "
                                "motion per design)")
        assert page.evaluate("document.getElementById('pareto-count').textContent").endswith(
            "no front: energy_per_cycle_J not an objective of the spec (no direction)")
        assert page.evaluate("document.getElementById('pareto').layout.xaxis.title.text") \
            == "energy_per_cycle_J [J]"
        # brushing the first axis keeps the feasible designs within its range
        page.evaluate("Plotly.restyle('parallel', {'dimensions[0].constraintrange': "
                      "[[0.11, 0.16]]})")
        page.wait_for_function("window.exolinkSweep.brushed !== null", timeout=10_000)
        first = frame.drop_duplicates("design_key").set_index("design_key")
        feasible = [k for k, ok in frame.groupby("design_key")["feasible"].all().items() if ok]
        inside = sum(0.11 <= first["links[0].proximal.length_m"][k] <= 0.16 for k in feasible)
        assert 0 < inside < len(feasible)
        assert page.evaluate("window.exolinkSweep.brushed") == inside
        shot = tmp_path / "sweep.png"
        page.screenshot(path=str(shot), full_page=True)
    assert [text for kind, text in console if kind == "error"] == []
    assert [url for url in requests if not url.startswith("file://")] == []
    from PIL import Image

    pixels = np.asarray(Image.open(shot).convert("L"), dtype=float)
    assert pixels.shape[0] > 1500 and pixels.std() > 10  # a page, not a blank screen


def test_a_maximized_objective_front_menus_and_axis_titles(tmp_path):
    """``maximize = ["positive_work_J"]``: the page's front is the dataset's with that
    objective maximized (worst motion: its smallest), alone and in chosen pairs, the
    menus and axis titles say so, and the front differs from the all-minimized one."""
    _, out = run_small_sweep(tmp_path, 'maximize = ["positive_work_J"]\n')
    frame = load_results(out)
    up = ("positive_work_J",)
    with chromium_page(tmp_path / "profile") as (page, console, _):
        page.goto((out / "report" / "report.html").as_uri())
        page.wait_for_function("window.exolinkSweep && window.exolinkSweep.ready",
                               timeout=60_000)
        titles = page.evaluate("""() => { const l = document.getElementById('pareto').layout;
            return [l.xaxis.title.text, l.yaxis.title.text, l.title.text]; }""")
        assert titles == ["peak_F_1_N [N] (minimized)", "positive_work_J [J] (maximized)",
                          "Pareto front (x minimized, y maximized; worst motion per design)"]
        options = page.evaluate("Array.from(document.querySelectorAll('#pareto-x option'))"
                                ".map(o => o.textContent)")
        assert "positive_work_J [J] (maximized)" in options
        assert "peak_F_1_N [N] (minimized)" in options and "rms_F_1_N [N]" in options
        shown = _shown_front(page)
        assert len(shown) >= 2 and shown == _expected_front(frame, "peak_F_1_N",
                                                             "positive_work_J", up)
        assert shown != _expected_front(frame, "peak_F_1_N", "positive_work_J")
        assert _steps_as_the_png(out, page, "peak_F_1_N", "positive_work_J", up)
        for a, b in (("positive_work_J", "motor_mass_kg"), ("peak_F_1_N", "positive_work_J")):
            _choose(page, a, b)
            assert _shown_front(page) == _expected_front(frame, a, b, up), (a, b)
            assert _steps_as_the_png(out, page, a, b, up), (a, b)
            px, py, key = page.evaluate("window.exolinkSweep.front")[0]
            assert worst_by_design(frame, a, a in up)[key] == px
            assert worst_by_design(frame, b, b in up)[key] == py
    assert [text for kind, text in console if kind == "error"] == []


def test_the_report_of_a_sweep_without_a_valid_design_draws(tmp_path):
    """Every design invalid (rows without results columns): the page still draws, with
    no design in either plot and no error."""
    from exolink.cli import main

    from ._sweep_report_helpers import SPEC
    from .test_sweep import EXAMPLES

    spec = tmp_path / "spec.toml"
    spec.write_text(SPEC.format(model=EXAMPLES / "article.toml",
                                motion=EXAMPLES / "article_motion.toml")
                    .replace("values = [0.10, 0.12, 0.15, 0.18]", "values = [0.2, 0.25]"))
    out = tmp_path / "out"
    assert main(["sweep", str(spec), "--out", str(out), "--workers", "1", "--report"]) == 0
    with chromium_page(tmp_path / "profile") as (page, console, _):
        page.goto((out / "report" / "report.html").as_uri())
        page.wait_for_function("window.exolinkSweep && window.exolinkSweep.ready",
                               timeout=60_000)
        assert _trace(page, 2) == _trace(page, 3) == [[], []]
        assert page.evaluate("document.getElementById('pareto-count').textContent") == \
            "0 feasible and 0 other designs drawn; 0 on the front"
    assert [text for kind, text in console if kind == "error"] == []
