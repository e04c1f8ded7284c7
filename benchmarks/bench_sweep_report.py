"""The sweep's report page of a large sweep: its size, its write time, its load in Chromium.

The worked example's case (``examples/sweep_article.toml``: the supporting-leg template,
``examples/sweep_drives.toml``, the example catalogue, 361 samples) with 5 parameters
drawn by Sobol, body masses 55-75 kg so that most designs are feasible (every feasible
design is drawn in the page), is run once on a 2-worker LocalCluster into a temporary
folder; then, in the same process and taken as the minimum over repeats: the
dataset's read and check (`read_dataset`), the report set without the page (ranked.csv,
the two PNGs, summary.json: the baseline) and with it (`write_report_set(page=True)`).
Printed: the times, the page's ratio to the baseline, the page's size and its parts
(plotly.min.js, the embedded data, the rest) and, with Playwright and a Chromium, the
time from opening the page to both plots drawn::

    PYTHONPATH=src python benchmarks/bench_sweep_report.py [--designs 32768] [--repeat 2]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent))
sys.path.insert(0, str(HERE.parent / "src"))

EXAMPLES = HERE.parent / "examples"
SPEC = """
[model]
template = "supporting"
body_mass_kg = 80.0
height_m = 1.78
[model.exo]
link_mass_kg = 2.0
variable_length = true
[sizing]
drives = "{drives}"
[[motions]]
file = "{motion}"
samples = 361
[sampling]
method = "sobol"
count = {count}
seed = 1
[[parameters]]
path = "body_mass_kg"
range = [55.0, 75.0]
[[parameters]]
path = "links[0].proximal.length_m"
range = [0.14, 0.19]
[[parameters]]
path = "links[1].proximal.length_m"
range = [0.14, 0.19]
[[parameters]]
path = "drives.xi_1.lead"
range = [0.002, 0.008]
[[parameters]]
path = "drives.xi_2.lead"
range = [0.002, 0.008]
[objectives]
rank = "motor_mass_kg"
pareto = ["motor_mass_kg", "energy_per_cycle_J"]
"""

from exolink.report.page import plotly_js  # noqa: E402
from exolink.report.sweep_page import sweep_report_html  # noqa: E402
from exolink.sweep import read_spec  # noqa: E402
from exolink.sweep.dataset import read_dataset  # noqa: E402
from exolink.sweep.run import run_sweep, write_report_set  # noqa: E402


def best(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def browser_load_s(page: Path) -> float | None:
    """Seconds from opening ``page`` to both plots drawn; None without a browser."""
    try:
        from playwright.sync_api import sync_playwright
        from tests.browser import CHROMIUM_ARGS, chromium_executable
    except ModuleNotFoundError:
        return None
    executable = chromium_executable()
    if executable is None:
        return None
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=executable, args=CHROMIUM_ARGS)
        tab = browser.new_page(viewport={"width": 1280, "height": 900})
        start = time.perf_counter()
        tab.goto(page.as_uri())
        tab.wait_for_function("window.exolinkSweep && window.exolinkSweep.ready",
                              timeout=300_000)
        seconds = time.perf_counter() - start
        browser.close()
    return seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--designs", type=int, default=32768)
    parser.add_argument("--repeat", type=int, default=2)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "spec.toml"
        path.write_text(SPEC.format(drives=EXAMPLES / "sweep_drives.toml",
                                    motion=EXAMPLES / "article_motion.toml",
                                    count=args.designs))
        spec = read_spec(path)
        out = Path(tmp) / "out"
        run_sweep(spec, out, workers=2, progress=False)
        check_s = best(lambda: read_dataset(out), args.repeat)
        dataset = read_dataset(out)
        base_s = best(lambda: write_report_set(dataset), args.repeat)
        page_s = best(lambda: sweep_report_html(dataset), args.repeat)
        write_report_set(dataset, page=True)
        page = out / "report" / "report.html"
        text = page.read_text(encoding="utf-8")
        start = text.index('id="exolink-data">')
        data = len(text[start:text.index("</script>", start)].encode("utf-8"))
        total = len(text.encode("utf-8"))
        library = len(plotly_js().encode("utf-8"))
        feasible = int(dataset.frame.groupby("design_key")["feasible"].all().sum())
        load_s = browser_load_s(page)
    print(f"{args.designs} designs ({feasible} feasible), one motion of 361 samples")
    print(f"read and check the dataset: {check_s:.2f} s")
    print(f"report set without the page (ranked.csv, 2 PNGs, summary.json): {base_s:.2f} s")
    print(f"report.html's text: {page_s:.2f} s ({page_s / base_s:.2f}x the set without it)")
    print(f"report.html: {total / 1e6:.2f} MB (plotly.min.js {library / 1e6:.2f} MB, data "
          f"{data / 1e6:.2f} MB, the rest {(total - library - data) / 1e6:.2f} MB)")
    if load_s is None:
        print("Chromium: not available (playwright or chromium missing)")
    else:
        print(f"Chromium, open to both plots drawn: {load_s:.1f} s")


if __name__ == "__main__":
    main()
