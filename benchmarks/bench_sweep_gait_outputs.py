"""The cost of a sweep's per-kg, % gait and normative-band columns (docs/sweeps.md).

`evaluate_designs` in one process over the designs of ``bench_sweep.py``'s spec (the
article's leg, 361 samples, 7 drives, 4 parameters by Sobol), plain and with the
columns: ``[model] body_mass_kg`` (per kg), ``gait_cycle = true`` (% gait of the peaks)
and ``[normative]`` Winter's bands (the article's leg is a supporting-leg template, so
its knee and ankle moments are compared). Both run alternately in this process after a
warm-up; the ratio of their CPU times per design is what the columns cost:

    PYTHONPATH=src python benchmarks/bench_sweep_gait_outputs.py [--designs N] [--repeats R]
"""

import argparse
import tempfile
import time
from pathlib import Path

from bench_sweep import EXAMPLES, SPEC

EXTRA_MODEL = "body_mass_kg = 75.0\n"
EXTRA_MOTION = "gait_cycle = true\n"
NORMATIVE = '[normative]\nfile = "{norms}"\n'


def _specs(folder: Path, count: int) -> tuple[Path, Path]:
    plain = SPEC.format(model=EXAMPLES / "article.toml", catalogue="example",
                        motion=EXAMPLES / "article_motion.toml", count=count)
    full = (plain.replace('article.toml"\n', 'article.toml"\n' + EXTRA_MODEL, 1)
            .replace("samples = 361\n", "samples = 361\n" + EXTRA_MOTION, 1)
            + NORMATIVE.format(norms=EXAMPLES / "gait" / "winter_moments.csv"))
    paths = folder / "plain.toml", folder / "full.toml"
    for path, text in zip(paths, (plain, full), strict=True):
        path.write_text(text)
    return paths


def main():
    """Print designs per CPU second, plain and with the columns, and their ratio."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--designs", type=int, default=2048)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    from exolink.sweep import read_spec
    from exolink.sweep.evaluate import evaluate_designs

    with tempfile.TemporaryDirectory() as tmp:
        specs = [read_spec(p) for p in _specs(Path(tmp), args.designs)]
    for spec in specs:  # kernels loaded, first-call costs excluded
        evaluate_designs(spec, spec.designs[:64])
    times: dict[str, list[float]] = {"plain": [], "columns": []}
    for _ in range(args.repeats):
        for name, spec in zip(times, specs, strict=True):
            start = time.process_time()
            frame = evaluate_designs(spec)
            times[name].append(time.process_time() - start)
    extra = sorted(set(frame.columns) - set(evaluate_designs(specs[0], specs[0].designs[:1])))
    rates = {name: args.designs / min(t) for name, t in times.items()}
    for name, rate in rates.items():
        print(f"{name:8s} {rate:7.0f} designs per CPU second (best of {args.repeats})")
    print(f"ratio plain / columns: {rates['plain'] / rates['columns']:.3f} "
          f"({len(extra)} more columns)")


if __name__ == "__main__":
    main()
