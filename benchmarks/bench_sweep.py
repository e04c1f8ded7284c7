"""Designs per second of a sweep: one process without Dask against a 2-worker LocalCluster.

The article's leg (examples/article.toml), 361 samples of the article's law, 7 drives
sized against the shipped example catalogue (or --catalogue), 4 parameters drawn by
Sobol (every design different: nothing is memoized); the same designs both ways, in one
run:

    PYTHONPATH=src python benchmarks/bench_sweep.py [--designs N] [--workers 2] [--catalogue C]

Printed: the single process's rate (wall clock and CPU time), then the cluster's
steady-state rate: its workers warmed up first (`exolink.sweep.run.warm_up`: numba's
cache load, excluded), from the first task submitted to the last part written by the
client; the report (ranked table and plots) is timed apart. The ratios are of rates
measured in this run, one after the other.
"""

import argparse
import os
import tempfile
import time
from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

SPEC = """
[model]
file = "{model}"
[sizing]
catalogue = "{catalogue}"
[[motions]]
file = "{motion}"
samples = 361
[sampling]
method = "sobol"
count = {count}
seed = 1
[[parameters]]
path = "links[0].proximal.length_m"
range = [0.12, 0.17]
[[parameters]]
path = "links[1].proximal.length_m"
range = [0.16, 0.23]
[[parameters]]
path = "drives.xi_1.lead"
range = [0.002, 0.01]
[[parameters]]
path = "drives.xi_2.lead"
range = [0.002, 0.01]
"""


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--designs", type=int, default=8192)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--catalogue", default="example",
                        help="a shipped catalogue (datasheets-thermal: the winding limit)")
    args = parser.parse_args()
    from dask.distributed import Client

    from exolink.sweep import read_spec
    from exolink.sweep.dataset import read_dataset
    from exolink.sweep.evaluate import evaluate_designs
    from exolink.sweep.run import compute_sweep, local_cluster, warm_up, write_report_set

    n = args.designs
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "spec.toml"
        path.write_text(SPEC.format(model=EXAMPLES / "article.toml",
                                    motion=EXAMPLES / "article_motion.toml", count=n,
                                    catalogue=args.catalogue))
        spec = read_spec(path)
        warm_up(spec)
        t0, c0 = time.perf_counter(), time.process_time()
        evaluate_designs(spec)
        single, single_cpu = n / (time.perf_counter() - t0), n / (time.process_time() - c0)
        with local_cluster(args.workers) as cluster, Client(cluster) as client:
            client.run(warm_up, spec)
            t0 = time.perf_counter()
            compute_sweep(spec, Path(tmp) / "out", client, progress=False)
            dask = n / (time.perf_counter() - t0)
        t0 = time.perf_counter()
        write_report_set(read_dataset(Path(tmp) / "out", spec))
        report = time.perf_counter() - t0
    load = os.getloadavg()
    print(f"machine load (1, 5, 15 min): {load[0]:.1f} {load[1]:.1f} {load[2]:.1f} "
          f"on {os.cpu_count()} cores")
    print(f"single process: {single:.0f} designs/s ({single_cpu:.0f} per CPU second)")
    print(f"{args.workers}-worker LocalCluster: {dask:.0f} designs/s "
          f"({dask / args.workers:.0f} per worker), {dask / single:.2f}x the single process")
    print(f"report of {n} designs (load, check, rank, plots): {report:.1f} s")


if __name__ == "__main__":
    main()
