"""Worker threads that share a batch: its chunks of samples, and who computes them.

A batch of N samples is cut into chunks of whole `BLOCK` samples (the last one the
rest), so that every sample is computed exactly as in one call: the results are the
same, bit for bit, whatever the number of threads. The chunks (`plan`) are handed out
in order from one shared iterator to the calling thread and to ``threads - 1`` workers
of a pool kept for the process (`pool`); the kernels release the GIL, so they run at
the same time.

The chunks get smaller as the batch is used up (guided scheduling: each is the rest
over ``2 * threads``, rounded up to whole blocks), so that a thread that starts late
(a worker woken from sleep) or runs slower (its core shared with another process)
takes fewer samples, and the threads end within a small chunk of each other. With a
fixed split in ``threads`` equal parts the slower thread set the time; the calling
thread, which would only wait, computes too.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Iterator
from concurrent.futures import ThreadPoolExecutor

from .packing import BLOCK

__all__ = ["in_threads", "plan", "pool"]


def plan(n: int, threads: int) -> list[tuple[int, int]]:
    """The chunks ``(first, stop)`` of ``n`` samples shared by ``threads`` threads.

    Parameters
    ----------
    n : int
        Samples in the batch (a count).
    threads : int
        Threads that share it (a count, >= 1).

    Returns
    -------
    list of (int, int)
        Sample ranges in order, covering ``0 .. n``; each starts at a multiple of
        `BLOCK` and all but the last hold whole blocks. One range for one thread.
    """
    if threads <= 1 or n <= BLOCK:
        return [(0, n)]
    chunks, first = [], 0
    while first < n:
        size = -(-(n - first) // (2 * threads * BLOCK)) * BLOCK  # whole blocks, >= 1
        chunks.append((first, min(first + size, n)))
        first += size
    return chunks


@functools.cache
def pool(workers: int) -> ThreadPoolExecutor:
    """A pool of ``workers`` threads, made on first use and kept for the process."""
    return ThreadPoolExecutor(max_workers=workers, thread_name_prefix="exolink")


def in_threads(threads: int, call: Callable[[int, int], int], n: int) -> list[tuple[int, int]]:
    """``call(first, stop)`` on the chunks of `plan`, shared by ``threads`` threads.

    Parameters
    ----------
    threads : int
        Threads (a checked count): the calling one and ``threads - 1`` of `pool`.
    call : callable
        Computes the samples ``first .. stop`` (into their part of the output) and
        returns the kernel's result on them; it must release the GIL to gain.
    n : int
        Samples in the batch.

    Returns
    -------
    list of (int, int)
        Each chunk's first sample and ``call``'s result on it, in order.
    """
    chunks = plan(n, threads)
    if len(chunks) == 1:
        return [(0, call(0, n))]
    todo: Iterator[tuple[int, int]] = iter(chunks)  # shared: next() is atomic under the GIL
    done: list[tuple[int, int]] = []

    def work() -> None:
        for first, stop in todo:
            done.append((first, call(first, stop)))

    jobs = [pool(threads - 1).submit(work) for _ in range(min(threads, len(chunks)) - 1)]
    try:
        work()
    finally:
        for job in jobs:  # every chunk written (or a worker's error raised) before returning
            job.result()
    return sorted(done)
