"""Worker threads on the batched kernels: speed-up, CPU use and the balance of the chunks.

Run from the repository root (on a machine whose cores are idle, for the speed-up)::

    python benchmarks/bench_threads.py [--samples 100000] [--repeat 7] [--threads 2]

For inverse dynamics, the mass matrix and forward dynamics of the article chain (its
sections with an axial inertia of 5e-3 kg*m^2) on
``--samples`` random states: the time per sample with one thread and with
``--threads`` (minimum over repeats, the two taking turns), the speed-up, and what
explains it when it falls short, measured in the same run:

- ``cpu_ratio``: the process's CPU time per sample with the threads over that with one
  (about 1: the threads add no work; the chunks share nothing);
- ``utilisation``: CPU time over wall time times the threads (about 1 when every thread
  had a core to itself; on a machine busy with other jobs, the share the threads got),
  and ``one_thread_utilisation`` that of the call on one thread;
- per thread (the library's own chunking, `exolink.compiled.threads`, with the kernel
  timed inside each thread, chunk by chunk): its samples and chunks, its CPU time and
  the wall time from its first chunk's start to its last one's end; ``balance`` the
  smallest thread CPU time over the largest, ``overlap`` the time the threads ran
  together over the whole (0 if the kernels held the GIL).
"""

from __future__ import annotations

import argparse
import functools
import sys
import threading
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "src"))

import exolink as ex  # noqa: E402
from exolink.article import article_chain  # noqa: E402

RTOL = 1e-12  # the singularity threshold of forward dynamics
AXIAL_INERTIA = 5e-3  # kg*m^2, as the simulation benchmark


def _states(chain, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(0)
    q = rng.uniform(0.3, 2.5, (n, chain.dof))
    return q, rng.normal(size=(n, chain.dof)), rng.normal(size=(n, chain.dof))


def _timed(fn) -> tuple[float, float]:
    """The wall time and the process's CPU time (every thread) of one call [s]."""
    w, c = time.perf_counter(), time.process_time()
    fn()
    return time.perf_counter() - w, time.process_time() - c


def _chunks(threads: int, kernel, P, arrays, out, width, *scalars, tail=()) -> list[dict]:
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

    _in_threads(threads, timed_kernel, P, arrays, out, width, *scalars, tail=tail)
    return records


def _chunk_figures(records: list[dict]) -> dict:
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
            "overlap": together / (end - start) if end > start else 0.0}


def measure(samples: int = 100_000, repeat: int = 7, threads: int = 2) -> dict:
    """The figures of the module docstring, per kernel, as a dict (times in us/sample)."""
    import exolink.compiled as compiled
    from exolink.compiled import _FIXED_BASE, _NO_LOADS, _NO_VALUES, _pinned

    chain = article_chain(AXIAL_INERTIA)  # regular mass matrices, for forward dynamics
    q, qd, qdd = _states(chain, samples)
    P, dof, g = compiled._args(chain)
    flat = [np.ascontiguousarray(a).reshape(-1) for a in (q, qd, qdd)]
    cases = {
        "inverse_dynamics": (
            functools.partial(ex.inverse_dynamics, chain, q=q, qd=qd, qdd=qdd),
            lambda: _chunks(threads, _pinned(compiled.rnea_lanes_kernel), P, flat,
                            np.empty(samples * dof), dof, g, 0, _FIXED_BASE, _NO_LOADS,
                            tail=(_NO_VALUES,))),
        "mass_matrix": (
            functools.partial(ex.mass_matrix, chain, q=q),
            lambda: _chunks(threads, _pinned(compiled.crba_kernel), P, flat[:1],
                            np.empty(samples * dof * dof), dof * dof)),
        "forward_dynamics": (
            functools.partial(ex.forward_dynamics, chain, q=q, qd=qd, Q=qdd),
            lambda: _chunks(threads, compiled._forward_kernel(dof, samples), P, flat,
                            np.empty(samples * dof), dof, g, RTOL)),
    }
    out: dict = {"samples": samples, "threads": threads, "chain": "article", "dof": dof}
    for name, (call, chunked) in cases.items():
        one = call()
        if isinstance(one, tuple):  # forward dynamics: (qdd, first singular)
            one = one[0]
        many = call(threads=threads)
        many = many[0] if isinstance(many, tuple) else many
        walls: dict[int, list[float]] = {1: [], threads: []}
        cpus: dict[int, list[float]] = {1: [], threads: []}
        for _ in range(repeat):  # the two take turns: load from other jobs hits both
            for k in (1, threads):
                w, c = _timed(functools.partial(call, threads=k))
                walls[k].append(w)
                cpus[k].append(c)
        w1, wk = min(walls[1]), min(walls[threads])
        c1, ck = min(cpus[1]), min(cpus[threads])
        out[name] = {"identical": bool(np.array_equal(one, many)),
                     "one_thread_us": 1e6 * w1 / samples,
                     "threads_us": 1e6 * wk / samples,
                     "speedup": w1 / wk,
                     "cpu_ratio": ck / c1 if c1 > 0 else float("nan"),
                     "one_thread_utilisation": c1 / w1,
                     "utilisation": ck / (threads * wk),
                     **_chunk_figures(chunked())}
    return out


def report(r: dict) -> None:
    """Print the figures of `measure`."""
    print(f"threads: {r['threads']} against 1, article chain ({r['dof']} DOF), "
          f"{r['samples']} samples [us per sample]")
    for name in ("inverse_dynamics", "mass_matrix", "forward_dynamics"):
        f = r[name]
        print(f"  {name:17s} 1 thread {f['one_thread_us']:7.4f}  {r['threads']} threads "
              f"{f['threads_us']:7.4f}  speed-up {f['speedup']:.2f}  CPU ratio "
              f"{f['cpu_ratio']:.2f}  utilisation {f['one_thread_utilisation']:.2f} -> "
              f"{f['utilisation']:.2f}  samples per thread "
              f"{'/'.join(str(t['samples']) for t in f['threads'])} in "
              f"{'/'.join(str(t['chunks']) for t in f['threads'])} chunks, balance "
              f"{f['balance']:.2f} "
              f"overlap {f['overlap']:.2f}  identical {f['identical']}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=100_000)
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--threads", type=int, default=2)
    args = parser.parse_args(argv)
    report(measure(args.samples, args.repeat, args.threads))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
