"""The sweep's report in a real headless Chromium: it draws, its Pareto front is the front
of the dataset (for the spec's pair and for pairs chosen in its menus), brushing keeps the
designs within the ranges, and it fetches nothing."""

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


def _shown_front(page):
    trace = page.evaluate("(() => { const t = document.getElementById('pareto').data[2];"
                          " return [t.x, t.y]; })()")
    return {(as_shown(px), as_shown(py)) for px, py in zip(*trace, strict=True)}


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
        assert drawn[0][0] == 3 and drawn[1][0] == 1
        assert all(canvases > 0 and svgs > 0 for _, canvases, svgs in drawn)
        axes = page.evaluate("document.querySelectorAll('#parallel g.y-axis').length")
        assert axes == 4 + 3  # the parameters and the spec's three objectives
        titles = page.evaluate("""() => { const l = document.getElementById('pareto').layout;
            return [l.xaxis.title.text, l.yaxis.title.text]; }""")
        assert titles == ["peak_F_1_N [N]", "positive_work_J [J]"]
        # the spec's pair, then pairs chosen in the menus: the front is the dataset's
        shown = _shown_front(page)
        assert len(shown) >= 2 and shown == _expected_front(frame, "peak_F_1_N",
                                                             "positive_work_J")
        for a, b in (("motor_mass_kg", "energy_per_cycle_J"),
                     ("rms_M_beta_2_Nm", "peak_electrical_power_W"),
                     ("positive_work_J", "peak_F_1_N")):
            _choose(page, a, b)
            assert page.evaluate("window.exolinkSweep.pair") == [a, b]
            assert _shown_front(page) == _expected_front(frame, a, b), (a, b)
            px, py, key = page.evaluate("window.exolinkSweep.front")[0]
            assert as_shown(worst_by_design(frame, a)[key]) == px
            assert as_shown(worst_by_design(frame, b)[key]) == py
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
        assert titles == ["peak_F_1_N [N]", "positive_work_J [J] (maximized)",
                          "Pareto front (x minimized, y maximized; worst motion per design)"]
        options = page.evaluate("Array.from(document.querySelectorAll('#pareto-x option'))"
                                ".map(o => o.textContent)")
        assert "positive_work_J [J] (maximized)" in options and "peak_F_1_N [N]" in options
        shown = _shown_front(page)
        assert len(shown) >= 2 and shown == _expected_front(frame, "peak_F_1_N",
                                                             "positive_work_J", up)
        assert shown != _expected_front(frame, "peak_F_1_N", "positive_work_J")
        for a, b in (("positive_work_J", "motor_mass_kg"), ("energy_per_cycle_J", "peak_F_1_N")):
            _choose(page, a, b)
            assert _shown_front(page) == _expected_front(frame, a, b, up), (a, b)
            px, py, key = page.evaluate("window.exolinkSweep.front")[0]
            assert as_shown(worst_by_design(frame, a, a in up)[key]) == px
            assert as_shown(worst_by_design(frame, b, b in up)[key]) == py
    assert [text for kind, text in console if kind == "error"] == []
