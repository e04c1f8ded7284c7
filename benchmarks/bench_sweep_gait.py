"""Designs per second of a sweep over gait files, against a plain motion, in one process.

The gait set of examples/sweep_gait.toml (the walker's hung leg, the three C3D cycles
with the ground reaction of walker_grf.mot and the cropped .mot: 4 motions of 221
samples, each with a moving hip and loads, the hip's reaction) with the exoskeleton's
link and hinge-drive masses drawn by Sobol (every design a template built whole), and
the article's plain motion of bench_sweep.py, one after the other in this process:

    PYTHONPATH=src python benchmarks/bench_sweep_gait.py [--designs N]

Printed: designs and design x motion pairs per CPU second of each, and the ratio of the
pairs' rates (what a gait motion costs against a plain one).
"""

import argparse
import os
import tempfile
import time
from pathlib import Path

from bench_sweep import EXAMPLES, SPEC

GAIT_SPEC = """
[model]
template = "hung"
body_mass_kg = 75.0
height_m = 1.75
planar = true
[sizing]
drives = "{gait}/drives.toml"
[[motions]]
file = "{gait}/walker.c3d"
side = "right"
cycle = [1, 2, 3]
lowpass_hz = 10.0
loads = "{gait}/walker_grf.mot"
samples = 221
name = "walker"
[[motions]]
file = "{gait}/walker.mot"
crop = [1.1, 2.2]
lowpass_hz = 10.0
loads = "{gait}/walker_grf.mot"
samples = 221
name = "walker_mot"
[sampling]
method = "sobol"
count = {count}
seed = 1
[[parameters]]
path = "exo.link_mass_kg"
range = [0.5, 2.0]
[[parameters]]
path = "exo.hinge_drive_mass_kg"
range = [0.4, 1.2]
[objectives]
reaction = true
"""


def _rate(spec):
    """Designs and design x motion pairs per CPU second of `evaluate_designs`."""
    from exolink.sweep.evaluate import evaluate_designs

    evaluate_designs(spec, spec.designs[:8])  # kernels loaded, bases built
    c0 = time.process_time()
    evaluate_designs(spec)
    cpu = time.process_time() - c0
    n = len(spec.designs)
    return n / cpu, n * len(spec.motions) / cpu


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--designs", type=int, default=256)
    args = parser.parse_args()
    from exolink.sweep import read_spec

    with tempfile.TemporaryDirectory() as tmp:
        gait = Path(tmp) / "gait.toml"
        gait.write_text(GAIT_SPEC.format(gait=EXAMPLES / "gait", count=args.designs))
        plain = Path(tmp) / "plain.toml"
        plain.write_text(SPEC.format(model=EXAMPLES / "article.toml",
                                     motion=EXAMPLES / "article_motion.toml",
                                     count=args.designs, catalogue="example"))
        c0 = time.process_time()
        gait_spec = read_spec(gait)
        read_cpu = time.process_time() - c0
        gait_designs, gait_pairs = _rate(gait_spec)
        plain_designs, plain_pairs = _rate(read_spec(plain))
    print(f"gait spec read (4 motions: C3D and .mot, filtered, mapped): {read_cpu:.2f} CPU s")
    print(f"gait set:     {gait_designs:7.0f} designs/CPU s, {gait_pairs:7.0f} design x motion")
    print(f"plain motion: {plain_designs:7.0f} designs/CPU s, {plain_pairs:7.0f} design x motion")
    print(f"a gait motion costs {plain_pairs / gait_pairs:.1f}x a plain one per design "
          f"(load average {os.getloadavg()[0]:.1f})")


if __name__ == "__main__":
    main()
