"""Designs per second of a sweep: one process without Dask against a 2-worker LocalCluster.

The article's leg (examples/article.toml), 361 samples of the article's law, 7 drives
sized against the shipped example catalogue (or --catalogue), 4 parameters drawn by
Sobol (every design different: nothing is memoized); the same designs both ways, in one
run:

    PYTHONPATH=src python benchmarks/bench_sweep.py [--designs N] [--workers 2] [--catalogue C]

Each way computes every design twice after its kernels are loaded
(`exolink.sweep.run.warm_up`, excluded): the first pass is timed and reported for the
cluster (each worker's first task costs more), the second is the steady state compared.
The single process is `evaluate_designs`; the cluster is `local_cluster` +
`compute_sweep` (from the first task submitted to the last part written by this
process); the report (ranked table and plots) is timed apart. Wall-clock rates depend on
the machine's load (printed before and after); the CPU time per design of each process
does not: the workers' (task threads and event loops) and this one's (scheduler,
nannies, client), against the single process's; ``cores / (their sum / single)`` is the
ratio the cluster reaches on an otherwise idle machine of that many cores. As many plain
processes as workers (no Dask), each computing its share of the designs at the same
time, give the machine's own bound: two processes on two cores contend for the caches
and the memory, and each then spends more CPU per design than one alone.
"""

import argparse
import multiprocessing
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


def _plain_share(path, k, parts, barrier, results):
    """One of ``parts`` plain processes (no Dask): its share of the designs, timed after
    a first pass, all shares starting together (``barrier``); (wall, CPU) [s] to ``results``."""
    from exolink.sweep import read_spec
    from exolink.sweep.evaluate import evaluate_designs
    from exolink.sweep.run import warm_up

    spec = read_spec(path)
    warm_up(spec)
    share = spec.designs[k::parts]
    evaluate_designs(spec, share)
    barrier.wait()
    t0, c0 = time.perf_counter(), time.process_time()
    evaluate_designs(spec, share)
    results.put((time.perf_counter() - t0, time.process_time() - c0))


def _plain_processes(path, parts):
    """``parts`` plain processes at once, each a share of the designs: (wall, CPU) [s]."""
    ctx = multiprocessing.get_context("spawn")
    barrier, results = ctx.Barrier(parts), ctx.Queue()
    procs = [ctx.Process(target=_plain_share, args=(path, k, parts, barrier, results))
             for k in range(parts)]
    for proc in procs:
        proc.start()
    got = [results.get() for _ in procs]
    for proc in procs:
        proc.join()
    return max(wall for wall, _ in got), sum(cpu for _, cpu in got)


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
    from exolink.sweep.run import (
        compute_sweep,
        local_cluster,
        prepare_workers,
        warm_up,
        write_report_set,
    )

    n = args.designs
    load = [os.getloadavg()]
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "spec.toml"
        path.write_text(SPEC.format(model=EXAMPLES / "article.toml",
                                    motion=EXAMPLES / "article_motion.toml", count=n,
                                    catalogue=args.catalogue))
        spec = read_spec(path)
        warm_up(spec)
        for _ in range(2):
            t0, c0 = time.perf_counter(), time.process_time()
            evaluate_designs(spec)
            single, single_cpu = time.perf_counter() - t0, time.process_time() - c0
        plain, plain_cpu = _plain_processes(path, args.workers)
        passes = []
        with local_cluster(args.workers) as cluster, Client(cluster) as client:
            prepare_workers(client, spec)  # as run_sweep: kernels loaded, heap frozen
            for k in range(2):
                w0, c0 = sum(client.run(time.process_time).values()), time.process_time()
                t0 = time.perf_counter()
                compute_sweep(spec, Path(tmp) / f"out{k}", client, progress=False)
                wall = time.perf_counter() - t0
                passes.append((wall, time.process_time() - c0,
                               sum(client.run(time.process_time).values()) - w0))
        t0 = time.perf_counter()
        write_report_set(read_dataset(Path(tmp) / "out1", spec))
        report = time.perf_counter() - t0
    load.append(os.getloadavg())
    cores = os.cpu_count() or 1
    print("machine load (1, 5, 15 min) before: {:.1f} {:.1f} {:.1f}, after: {:.1f} {:.1f} "
          "{:.1f}, on {} cores".format(*load[0], *load[1], cores))
    print(f"single process: {n / single:.0f} designs/s ({n / single_cpu:.0f} per CPU second, "
          f"{1e3 * single_cpu / n:.3f} ms CPU per design)")
    print(f"{args.workers} plain processes at once (no Dask), each a share: {n / plain:.0f} "
          f"designs/s, {single / plain:.2f}x the single process; CPU per design "
          f"{1e3 * plain_cpu / n:.3f} ms, {plain_cpu / single_cpu:.2f}x the single "
          f"process's: the machine's own bound for the cluster")
    for (wall, main_cpu, workers_cpu), what in zip(passes, ("first pass", "steady state"),
                                                   strict=True):
        total = (main_cpu + workers_cpu) / single_cpu
        print(f"{args.workers}-worker LocalCluster, {what}: {n / wall:.0f} designs/s "
              f"({n / wall / args.workers:.0f} per worker), {single / wall:.2f}x the single "
              f"process; CPU per design: workers {1e3 * workers_cpu / n:.3f} ms, this process "
              f"{1e3 * main_cpu / n:.3f} ms, {total:.2f}x the single process's "
              f"(idle-machine bound {min(cores, args.workers) / total:.2f}x)")
    print(f"report of {n} designs (load, check, rank, plots): {report:.1f} s")


if __name__ == "__main__":
    main()
