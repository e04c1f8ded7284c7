"""The cost of hold drives in a sweep: the article's leg with its two screws held.

`bench_sweep.py`'s designs (the article's leg, 361 samples, 4 parameters by Sobol,
nothing memoized) evaluated in this process (`evaluate_designs`, no Dask) twice: with
the example drives (baseline), then with both screw drives ``xi_1, xi_2`` as hold
drives (``hold = true``, a brake; sized for their adjustment and their holding checked,
`exolink.actuators.batched.lightest_holding_motors`). Printed: the designs per CPU
second of each and their ratio, measured one after the other in this run:

    PYTHONPATH=src python benchmarks/bench_sweep_hold.py [--designs N] [--catalogue C]
"""

import argparse
import os
import tempfile
import time
from pathlib import Path

from bench_sweep import EXAMPLES, SPEC

HOLD = "hold = true\nadjust_speed = 0.01\nbrake_torque = 0.05\n"


def _rate(path: Path, n: int) -> float:
    """Designs per CPU second of `evaluate_designs` on the spec at ``path`` (warmed)."""
    from exolink.sweep import read_spec
    from exolink.sweep.evaluate import evaluate_designs
    from exolink.sweep.run import warm_up

    spec = read_spec(path)
    warm_up(spec)
    evaluate_designs(spec, spec.designs[:64])  # the hold path's kernels too
    c0 = time.process_time()
    evaluate_designs(spec)
    return n / (time.process_time() - c0)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--designs", type=int, default=4096)
    parser.add_argument("--catalogue", default="example")
    args = parser.parse_args()
    from exolink.actuators import EXAMPLE_DRIVES

    n = args.designs
    with tempfile.TemporaryDirectory() as tmp:
        drives = Path(EXAMPLE_DRIVES).read_text()
        for c in ("xi_1", "xi_2"):
            head, _, tail = drives.partition(f"[drives.{c}]\n")
            drives = f"{head}[drives.{c}]\n{HOLD}{tail}"
        (Path(tmp) / "held_drives.toml").write_text(drives)
        spec = SPEC.format(model=EXAMPLES / "article.toml", count=n, catalogue=args.catalogue,
                           motion=EXAMPLES / "article_motion.toml")
        rates = []
        for name, extra in (("plain", ""), ("held", 'drives = "held_drives.toml"\n')):
            path = Path(tmp) / f"spec_{name}.toml"
            path.write_text(spec.replace("[sizing]\n", f"[sizing]\n{extra}"))
            rates.append(_rate(path, n))
    load = os.getloadavg()
    print(f"machine load (1, 5, 15 min): {load[0]:.1f} {load[1]:.1f} {load[2]:.1f} "
          f"on {os.cpu_count()} cores")
    print(f"example drives: {rates[0]:.0f} designs per CPU second")
    print(f"xi_1, xi_2 held: {rates[1]:.0f} designs per CPU second "
          f"({rates[1] / rates[0]:.2f}x)")


if __name__ == "__main__":
    main()
