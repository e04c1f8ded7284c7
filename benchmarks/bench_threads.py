"""Worker threads on the batched kernels: speed-up, CPU use and the balance of the chunks.

Run from the repository root (on a machine whose cores are idle, for the speed-up)::

    python benchmarks/bench_threads.py [--samples 100000] [--repeat 7] [--threads 2]
                                       [--when-idle 600]

For inverse dynamics, the mass matrix and forward dynamics of the article chain (its
sections with an axial inertia of 5e-3 kg*m^2) on
``--samples`` random states: the time per sample with one thread and with
``--threads`` (minimum over repeats, the two taking turns), the speed-up, and what
explains it when it falls short, measured in the same run:

- ``speedup``: the public call as users make it (a new result array each call);
  ``out_speedup`` the same call with ``out=`` (one array, reused: no allocation, no
  fresh memory pages), and ``faults`` the minor page faults of one call with a new
  array (one thread / the threads);
- ``serial_us``: the CPU time per sample of the public call on one thread outside the
  kernel (conversion, checks, allocation, the call's own overhead: what threads
  cannot share; CPU time, which other processes move less than wall time);
- ``cpu_ratio``: the process's CPU time per sample with the threads over that with one
  (about 1: the threads add no work; the chunks share nothing);
- ``utilisation``: CPU time over wall time times the threads (about 1 when every thread
  had a core to itself; on a machine busy with other jobs, the share the threads got),
  and ``one_thread_utilisation`` that of the call on one thread; ``others`` the cores
  that other processes used meanwhile (from ``/proc/stat``; the speed-up means little
  unless it is near 0);
- per thread (the library's own chunking, `exolink.compiled.threads`, with the kernel
  timed inside each thread, chunk by chunk): its samples and chunks, its CPU time and
  the wall time from its first chunk's start to its last one's end; ``balance`` the
  smallest thread CPU time over the largest, ``overlap`` the time the threads ran
  together over the whole (0 if the kernels held the GIL), ``start_lag_us`` how long
  after the call the last thread started its first chunk (a worker's wake-up) and
  ``end_gap_us`` how long the first thread to finish waited for the last.

- ``warm_speedup``: the same public calls, `WARM_CALLS` of each a turn back to back
  (each timed alone, the minimum over all): a loop of threaded calls, whose workers are
  still awake from the call before (where the others are timed after other work, so
  that each threaded call first wakes a worker that has slept: 100-400 us on this VM);
- ``ideal_speedup``: what the same chunks and threads give to work that shares
  nothing and touches no memory (a compute-only loop of the kernel's one-thread
  duration, `_compute_only`), timed in the same rounds: the speed-up this machine's
  cores and exolink's chunking allow at that moment (below 2 when the hypervisor runs
  the two virtual cores on one physical core or lends them elsewhere), and
  ``of_ideal`` the kernel's speed-up over it (what the kernel itself loses: memory,
  caches);

``--when-idle S`` waits up to S seconds for a moment when other processes use less
than a fifth of a core, then measures.
"""

from __future__ import annotations

import argparse
import functools
import os
import resource
import sys
import threading
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "src"))

import exolink as ex  # noqa: E402
from exolink import result_memory  # noqa: E402
from exolink.article import article_chain  # noqa: E402

RTOL = 1e-12  # the singularity threshold of forward dynamics
WARM_CALLS = 3  # calls of each a turn, back to back, for ``warm_speedup``
AXIAL_INERTIA = 5e-3  # kg*m^2, as the simulation benchmark


def _states(chain, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(0)
    q = rng.uniform(0.3, 2.5, (n, chain.dof))
    return q, rng.normal(size=(n, chain.dof)), rng.normal(size=(n, chain.dof))


@functools.cache
def _compute_only():
    """A kernel-like function (nogil, result 0) that only computes: ``iterations`` of an
    add chain, no memory touched, nothing shared between threads."""
    import numba

    @numba.njit(nogil=True)
    def spin(iterations: int) -> int:
        s = 0.0
        for i in range(iterations):
            s += (i % 7) * 1e-9
        return int(s < 0.0)

    spin(1)
    return spin


def _ideal(samples: int, seconds: float):
    """``threads -> call`` running `_compute_only` through the library's chunks
    (`exolink.compiled.threads.in_threads`) for ``samples``, ``seconds`` in all on one
    thread."""
    from exolink.compiled.threads import in_threads

    spin = _compute_only()
    w = time.perf_counter()
    spin(1_000_000)
    per_sample = 1e6 * seconds / (time.perf_counter() - w) / samples  # iterations

    def call(threads: int = 1) -> None:
        in_threads(threads, lambda first, stop: spin(int((stop - first) * per_sample)),
                   samples)
    return call


def _timed(fn) -> tuple[float, float, int]:
    """Wall time, the process's CPU time (every thread) [s], minor page faults of one call."""
    f = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    w, c = time.perf_counter(), time.process_time()
    fn()
    w, c = time.perf_counter() - w, time.process_time() - c
    return w, c, resource.getrusage(resource.RUSAGE_SELF).ru_minflt - f


def _busy() -> float:
    """CPU time [s] that every process of the machine has used (``/proc/stat``), or NaN."""
    try:
        with open("/proc/stat") as stat:
            fields = stat.readline().split()[1:]
    except OSError:
        return float("nan")
    user, nice, system, _idle, _wait, irq, softirq = (int(v) for v in fields[:7])
    return (user + nice + system + irq + softirq) / os.sysconf("SC_CLK_TCK")


def _others(seconds: float) -> float:
    """Cores that other processes use, over ``seconds`` of sleep."""
    b, c, w = _busy(), time.process_time(), time.perf_counter()
    time.sleep(seconds)
    return max(0.0, (_busy() - b - (time.process_time() - c)) / (time.perf_counter() - w))


def wait_until_idle(limit_s: float, below: float = 0.2) -> float:
    """Wait (up to ``limit_s``) until other processes use fewer than ``below`` cores.

    Returns the last reading (cores).
    """
    stop = time.perf_counter() + limit_s
    others = _others(1.0)
    while others >= below and time.perf_counter() < stop:
        others = _others(1.0)
    return others


def _chunks(threads: int, kernel, P, arrays, out, width, *scalars, tail=()) -> dict:
    """The library's chunking with ``kernel`` timed inside each thread, chunk by chunk."""
    from exolink.compiled import _in_threads

    records: list[dict] = []
    lock = threading.Lock()
    per_sample = arrays[0].size // (out.size // width)  # entries of an input per sample

    def timed_kernel(P, *args):
        w, c = time.perf_counter(), time.thread_time()
        code = kernel(P, *args)
        c, e = time.thread_time() - c, time.perf_counter()
        with lock:
            records.append({"samples": args[0].size // per_sample, "cpu_s": c, "start": w,
                            "end": e, "thread": threading.get_ident()})
        return code

    called = time.perf_counter()
    _in_threads(threads, timed_kernel, P, arrays, out, width, *scalars, tail=tail)
    return _chunk_figures(records, called)


def _chunk_figures(records: list[dict], called: float) -> dict:
    """Per thread: its samples, CPU time and first start to last end; and across them."""
    per: dict[int, dict] = {}
    for r in records:
        t = per.setdefault(r["thread"], {"samples": 0, "chunks": 0, "cpu_s": 0.0,
                                         "start": r["start"], "end": r["end"]})
        t["samples"] += r["samples"]
        t["chunks"] += 1
        t["cpu_s"] += r["cpu_s"]
        t["start"], t["end"] = min(t["start"], r["start"]), max(t["end"], r["end"])
    threads = list(per.values())
    cpu = [t["cpu_s"] for t in threads]
    start, end = min(t["start"] for t in threads), max(t["end"] for t in threads)
    together = max(0.0, min(t["end"] for t in threads) - max(t["start"] for t in threads))
    return {"threads": [{"samples": t["samples"], "chunks": t["chunks"], "cpu_s": t["cpu_s"],
                         "wall_s": t["end"] - t["start"]} for t in threads],
            "balance": min(cpu) / max(cpu) if max(cpu) > 0 else 1.0,
            "overlap": together / (end - start) if end > start else 0.0,
            "start_lag_us": 1e6 * (max(t["start"] for t in threads) - called),
            "end_gap_us": 1e6 * (end - min(t["end"] for t in threads))}


def measure(samples: int = 100_000, repeat: int = 7, threads: int = 2) -> dict:
    """The figures of the module docstring, per kernel, as a dict (times in us/sample)."""
    import bench_loads

    import exolink.compiled as compiled
    from exolink.compiled import _FIXED_BASE, _NO_LOADS, _NO_VALUES, _in_threads, _pinned
    from exolink.loads import prepare

    chain = article_chain(AXIAL_INERTIA)  # regular mass matrices, for forward dynamics
    q, qd, qdd = _states(chain, samples)
    P, dof, g = compiled._args(chain)
    flat = [np.ascontiguousarray(a).reshape(-1) for a in (q, qd, qdd)]
    loads, base = bench_loads.case(samples)[4:]
    staged = prepare(chain, (samples,), loads, base)
    # per kernel: the public call, then what `_in_threads` takes besides the thread count
    # and the output (kernel, inputs, width, scalars, tail) and the result's shape
    cases = {
        "inverse_dynamics": (
            functools.partial(ex.inverse_dynamics, chain, q=q, qd=qd, qdd=qdd),
            (_pinned(compiled.rnea_lanes_kernel), flat, dof, (g, 0, _FIXED_BASE, _NO_LOADS),
             (_NO_VALUES,)), (samples, dof)),
        "mass_matrix": (
            functools.partial(ex.mass_matrix, chain, q=q),
            (_pinned(compiled.crba_kernel), flat[:1], dof * dof, (), ()),
            (samples, dof, dof)),
        "forward_dynamics": (
            functools.partial(ex.forward_dynamics, chain, q=q, qd=qd, Q=qdd),
            (compiled._forward_kernel(dof, samples), flat, dof, (g, RTOL), ()),
            (samples, dof)),
        # bench_loads.py's two loads and moving base, a value per sample. The public call
        # gives each chunk its own samples of them (`Prepared.chunk`); the kernel timed
        # chunk by chunk here reads the first samples' (the same reads; numbers unused).
        "loads_and_base": (
            functools.partial(ex.inverse_dynamics, chain, q=q, qd=qd, qdd=qdd,
                              loads=loads, base=base),
            (_pinned(compiled.rnea_lanes_loads_kernel), flat, dof,
             (g, 0, staged.base, staged.addresses), (_NO_VALUES,)), (samples, dof)),
    }
    out: dict = {"samples": samples, "threads": threads, "chain": "article", "dof": dof}
    for name, (call, (kernel, arrays, width, scalars, tail), shape) in cases.items():
        one = call()
        many = call(threads=threads)
        reused = np.empty(shape)
        call(threads=threads, out=reused)

        def kernel_alone(kernel=kernel, arrays=arrays, width=width, scalars=scalars,
                         tail=tail, shape=shape):
            # the result's array as the public call takes it (`exolink.result_memory`)
            _in_threads(1, kernel, P, arrays, result_memory.empty(shape).reshape(-1), width,
                        *scalars, tail=tail)

        ideal = _ideal(samples, _timed(call)[0])
        runs: dict[str, list[tuple[float, float, int]]] = {}
        busy, own, wall = _busy(), time.process_time(), time.perf_counter()
        for _ in range(repeat):  # they take turns: load from other jobs hits each
            for key, fn in (("1", call), ("k", functools.partial(call, threads=threads)),
                            ("1 out", functools.partial(call, out=reused)),
                            ("k out", functools.partial(call, threads=threads, out=reused)),
                            ("kernel", kernel_alone), ("ideal 1", ideal),
                            ("ideal k", functools.partial(ideal, threads))):
                runs.setdefault(key, []).append(_timed(fn))
            for key, fn in (("1 warm", call), ("k warm", functools.partial(call, threads=threads))):
                for _ in range(WARM_CALLS):  # back to back: the workers still awake
                    runs.setdefault(key, []).append(_timed(fn))
        others = (_busy() - busy - (time.process_time() - own)) / (time.perf_counter() - wall)
        best = {key: (min(r[0] for r in v), min(r[1] for r in v), min(r[2] for r in v))
                for key, v in runs.items()}
        (w1, c1, f1), (wk, ck, fk) = best["1"], best["k"]
        out[name] = {"identical": bool(np.array_equal(one, many)
                                       and np.array_equal(one, reused)),
                     "one_thread_us": 1e6 * w1 / samples,
                     "threads_us": 1e6 * wk / samples,
                     "speedup": w1 / wk,
                     "warm_speedup": best["1 warm"][0] / best["k warm"][0],
                     "ideal_speedup": best["ideal 1"][0] / best["ideal k"][0],
                     "of_ideal": w1 / wk / (best["ideal 1"][0] / best["ideal k"][0]),
                     "out_one_thread_us": 1e6 * best["1 out"][0] / samples,
                     "out_threads_us": 1e6 * best["k out"][0] / samples,
                     "out_speedup": best["1 out"][0] / best["k out"][0],
                     "faults": (f1, fk),
                     "serial_us": 1e6 * (c1 - best["kernel"][1]) / samples,
                     "cpu_ratio": ck / c1 if c1 > 0 else float("nan"),
                     "one_thread_utilisation": c1 / w1,
                     "utilisation": ck / (threads * wk),
                     "others": max(0.0, others),
                     **_chunks(threads, kernel, P, arrays, np.empty(shape).reshape(-1), width,
                               *scalars, tail=tail)}
    return out


def report(r: dict) -> None:
    """Print the figures of `measure`."""
    print(f"threads: {r['threads']} against 1, article chain ({r['dof']} DOF), "
          f"{r['samples']} samples [us per sample]")
    for name in ("inverse_dynamics", "mass_matrix", "forward_dynamics", "loads_and_base"):
        f = r[name]
        print(f"  {name:17s} 1 thread {f['one_thread_us']:7.4f}  {r['threads']} threads "
              f"{f['threads_us']:7.4f}  speed-up {f['speedup']:.2f}  (out=: "
              f"{f['out_one_thread_us']:7.4f} -> {f['out_threads_us']:7.4f}, "
              f"{f['out_speedup']:.2f}; warm {f['warm_speedup']:.2f})  ideal "
              f"{f['ideal_speedup']:.2f} (of it "
              f"{f['of_ideal']:.2f})  others {f['others']:.2f} cores  identical "
              f"{f['identical']}")
        print(f"  {'':17s} serial {f['serial_us']:.4f}  faults {f['faults'][0]}/"
              f"{f['faults'][1]}  CPU ratio {f['cpu_ratio']:.2f}  utilisation "
              f"{f['one_thread_utilisation']:.2f} -> {f['utilisation']:.2f}  samples per "
              f"thread {'/'.join(str(t['samples']) for t in f['threads'])} in "
              f"{'/'.join(str(t['chunks']) for t in f['threads'])} chunks, balance "
              f"{f['balance']:.2f} overlap {f['overlap']:.2f}  start lag "
              f"{f['start_lag_us']:.0f} us, end gap {f['end_gap_us']:.0f} us")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=100_000)
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--when-idle", type=float, default=0.0, metavar="S",
                        help="wait up to S seconds for idle cores before measuring")
    args = parser.parse_args(argv)
    if args.when_idle > 0:
        print(f"other processes: {wait_until_idle(args.when_idle):.2f} cores")
    report(measure(args.samples, args.repeat, args.threads))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
