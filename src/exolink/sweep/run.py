"""A sweep on Dask, resumable, into a Parquet dataset; the ranked table and the plots.

`run_sweep` connects to a Dask cluster (a `dask.distributed.LocalCluster` of this
machine, or the scheduler at an address), loads the kernels once on every worker and
freezes its heap (`prepare_workers`: `warm_up`, `freeze_heap`), then `compute_sweep`
reads which designs the output folder already has (their keys, in ``DIR/results/``),
splits the missing ones into batches (many designs
per task, so that Dask's overhead per task is small against the work; a task gets the
designs' indices into the spec, which every worker holds once) and writes each finished
batch as one Parquet file of the dataset, atomically (a part is complete or absent).
The worker encodes the part; this process only writes its bytes. Only this process
writes: a worker killed mid-sweep loses its tasks, which Dask runs again elsewhere, and
each batch is written once. A rerun computes only the designs whose keys are missing.
At the end the dataset is read back and checked (`exolink.sweep.dataset.read_dataset`)
and the report (``DIR/report/``: ``ranked.csv``, ``pareto.png``, ``parallel.png``,
``summary.json``, with ``report=True`` also ``report.html``) is written from it as one
set (`exolink.io.atomic.atomic_folder`).
"""

from __future__ import annotations

import contextlib
import gc
import json
import math
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from .._version import __version__
from ..errors import ArgumentError
from ..io.atomic import atomic_folder, atomic_path
from .dataset import RESULTS, SweepDataset, read_dataset
from .evaluate import _evaluate, check_columns
from .ranking import ranked
from .spec import SweepSpec

if TYPE_CHECKING:
    import pandas as pd
    from dask.distributed import Client, LocalCluster

__all__ = ["BATCHES_PER_WORKER", "MAX_BATCH", "QUIET_CLUSTER", "REPORT", "RESULTS", "TOP_PAD",
           "batch_size", "compute_sweep", "freeze_heap", "load_results", "local_cluster",
           "prepare_workers", "run_sweep", "thaw_heap", "warm_up", "write_report_set"]

#: The report set's folder inside the output folder.
REPORT = "report"
#: Batches per worker when the batch size is not given: enough to balance the load and
#: to lose little when a worker dies, few enough to keep Dask's overhead small.
BATCHES_PER_WORKER = 4
#: The most designs per task when the batch size is not given (a task of the article's
#: leg takes about a second per thousand designs).
MAX_BATCH = 2000
#: glibc's top pad for the workers [bytes]: each arena keeps this much free memory at its
#: top instead of giving it back, so that the next task's large numpy temporaries reuse
#: pages already mapped (a worker's task thread took about 10 minor page faults per
#: design without it, 0.14 with it: about 3 % of its CPU time).
TOP_PAD = 64 * 2 ** 20
#: The Dask settings of `local_cluster` (``docs/sweeps.md`` gives them for ``dask worker``).
#: Each cost a busy worker CPU time that its task thread then lacks, measured on the
#: article's leg: Dask's nannies set ``MALLOC_TRIM_THRESHOLD_=65536`` in their workers,
#: so that glibc stops adapting its mmap threshold and every large numpy temporary is
#: mapped afresh (a design took 1.5-1.6x the CPU of a plain process); glibc's own trimming
#: then still maps and faults pages afresh task after task (`TOP_PAD`); the sampling
#: profiler walks the task thread's stack every 10 ms, holding the GIL (0.3 s of a
#: worker's 2.4 s per 4096 designs); the event-loop health tick (every 20 ms), the system
#: monitor (every 0.5 s) and the memory monitor (every 0.1 s) wake every server; the
#: scheduler's work stealing (every second, while tasks run) took about a fifth of this
#: process's CPU in a sweep and has nothing to balance: the scheduler queues the tasks
#: and hands each to the next free worker (a lost worker's tasks are run again anyway).
QUIET_CLUSTER: dict[str, object] = {
    "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
    "distributed.nanny.pre-spawn-environ.MALLOC_TOP_PAD_": TOP_PAD,
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "2s",
    "distributed.worker.memory.monitor-interval": "1s",
    "distributed.scheduler.work-stealing": False,
}


def _evaluate_batch(spec: SweepSpec, indices: Sequence[int]) -> tuple[int, str, bytes]:
    """A Dask task (runs on a worker): designs ``indices`` of ``spec`` as one Parquet part.

    Returns the count of designs, the part's file name and its bytes: the worker encodes
    the part, so that the client only writes files (and the result travels compactly).
    The client checked the spec's columns (`compute_sweep`): the task does not.
    """
    frame = _evaluate(spec, [spec.designs[i] for i in indices])
    return len(indices), f"part-{frame['design_key'].iloc[0]}.parquet", _part_bytes(spec, frame)


def warm_up(spec: SweepSpec) -> int:
    """Load (or compile) the kernels in this process: a task of one design; its count.

    `run_sweep` runs it on every worker once (`prepare_workers`) before the first task,
    so that numba's start-up (about a second from its cache) is not a task's cost; the
    design goes the whole way of a task, to its Parquet bytes.

    Raises
    ------
    SpecError
        An objective or constraint that is not a numeric results column
        (`exolink.sweep.evaluate.check_columns`).
    """
    check_columns(spec)
    return _load_kernels(spec)


def _load_kernels(spec: SweepSpec) -> int:
    """`warm_up` on a worker, whose client checked the spec (`prepare_workers`)."""
    return _evaluate_batch(spec, [0])[0]


def freeze_heap() -> int:
    """Move every object of this process out of the cyclic collector's reach; their count.

    `run_sweep` runs it on every worker (`Client.run`) after `warm_up`: a worker's heap
    holds Dask's and the loaded libraries' objects (about 190 000), and every
    generation-2 collection walks them all (about 0.09 s, once per run and worker for the
    article's leg, 4.7 % of a worker's time at 8192 designs on two); frozen
    (`gc.freeze`), they are left out and a collection takes a few milliseconds. Garbage
    is collected first, so that no unreachable cycle is frozen; `thaw_heap` undoes it.
    """
    gc.collect()
    gc.freeze()
    return gc.get_freeze_count()


def thaw_heap() -> None:
    """Give the objects that `freeze_heap` froze back to the cyclic collector."""
    gc.unfreeze()


def prepare_workers(client: Client, spec: SweepSpec) -> None:
    """Make every worker of ``client``'s cluster ready for ``spec``'s tasks.

    Each loads the kernels (`warm_up`), then freezes its heap (`freeze_heap`); `run_sweep`
    thaws it (`thaw_heap`) when the sweep ends, done or not (a task that raised, an
    interrupt): a scheduler's workers serve other work after it.

    Parameters
    ----------
    client : dask.distributed.Client
    spec : SweepSpec

    Raises
    ------
    SpecError
        Before any worker is asked: an objective or constraint that is not a numeric
        results column (`exolink.sweep.evaluate.check_columns`).
    """
    check_columns(spec)
    client.run(_load_kernels, spec)
    client.run(freeze_heap)


def _done_keys(folder: Path, spec: SweepSpec) -> set[str]:
    """The design keys of the dataset in ``folder``; refuse a dataset of another spec."""
    import pyarrow.parquet as pq

    keys: set[str] = set()
    for part in sorted(folder.glob("part-*.parquet")):
        meta = pq.read_schema(part).metadata or {}
        if meta.get(b"exolink.fingerprint", b"").decode() != spec.fingerprint:
            raise ArgumentError(f"{part}: a result of another sweep spec (its model, drives, "
                                "catalogue, motions or objectives differ); give another --out "
                                f"or remove {folder}")
        keys.update(pq.read_table(part, columns=["design_key"]).column(0).to_pylist())
    return keys


def _part_bytes(spec: SweepSpec, frame: pd.DataFrame) -> bytes:
    """One batch's rows as a Parquet file's bytes, the spec and version in its metadata."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.Table.from_pandas(frame, preserve_index=False)
    table = table.replace_schema_metadata({
        **(table.schema.metadata or {}), b"exolink.version": __version__.encode(),
        b"exolink.fingerprint": spec.fingerprint.encode(), b"exolink.spec": spec.text.encode()})
    sink = pa.BufferOutputStream()
    pq.write_table(table, sink)
    return sink.getvalue().to_pybytes()


def load_results(out: str | os.PathLike) -> pd.DataFrame:
    """The dataset of a sweep's output folder as one DataFrame (rows in design order).

    Parameters
    ----------
    out : str or path-like
        The ``--out`` folder of `run_sweep`.
    """
    import pandas as pd

    parts = sorted((Path(out) / RESULTS).glob("part-*.parquet"))
    if not parts:
        return pd.DataFrame()
    return pd.concat([pd.read_parquet(p) for p in parts], ignore_index=True)


def batch_size(designs: int, workers: int) -> int:
    """Designs per task: as many tasks for every worker, at most `MAX_BATCH` designs each.

    ``workers`` times ``rounds`` tasks of nearly equal size, ``rounds`` the least count
    >= `BATCHES_PER_WORKER` that keeps them within `MAX_BATCH` (fewer tasks only when
    there are fewer designs than about the square of that count): the last round ends
    together on every worker instead of one worker finishing alone.

    Parameters
    ----------
    designs : int
        The designs to compute, >= 0.
    workers : int
        The cluster's workers, >= 1.
    """
    rounds = max(BATCHES_PER_WORKER, math.ceil(designs / (workers * MAX_BATCH)))
    return max(1, math.ceil(designs / (workers * rounds)))


def compute_sweep(spec: SweepSpec, out: str | os.PathLike, client: Client, *,
                  batch: int | None = None, progress: bool = True) -> int:
    """Compute ``spec``'s designs missing from ``out`` on ``client``'s cluster; their count.

    Each finished task's part is written to ``out/results/`` atomically as it arrives.

    Parameters
    ----------
    spec : SweepSpec
    out : str or path-like
        The output folder.
    client : dask.distributed.Client
        Connected to the cluster; its workers have been warmed up (`warm_up`) or will
        load the kernels in their first task.
    batch : int, optional
        Designs per task (default `batch_size`: `BATCHES_PER_WORKER` tasks per worker or
        more, at most `MAX_BATCH` designs each).
    progress : bool
        Show a progress bar (designs done, rate, time left) on standard error.

    Raises
    ------
    SpecError
        Before anything is written or sent: an objective or constraint that is not a
        numeric results column (`exolink.sweep.evaluate.check_columns`; the tasks do not
        check again).
    """
    from dask.distributed import as_completed
    from tqdm import tqdm

    check_columns(spec)
    folder = Path(out) / RESULTS
    folder.mkdir(parents=True, exist_ok=True)
    done = _done_keys(folder, spec)
    missing = ([i for i, d in enumerate(spec.designs) if spec.design_key(d) not in done]
               if done else list(range(len(spec.designs))))  # no keys to hash: all missing
    if progress:
        print(f"exolink sweep: {len(missing)} of {len(spec.designs)} designs to compute; "
              f"Dask dashboard: {client.dashboard_link}", file=sys.stderr)
    n_workers = max(1, len(client.scheduler_info(n_workers=-1)["workers"]))
    size = batch or batch_size(len(missing), n_workers)
    [spec_future] = client.scatter([spec], broadcast=True, hash=False)  # no tokenizing
    futures = [client.submit(_evaluate_batch, spec_future, missing[i:i + size], pure=False)
               for i in range(0, len(missing), size)]
    with tqdm(total=len(missing), unit="design", disable=not progress, file=sys.stderr) as bar:
        for future in as_completed(futures):
            count, name, data = future.result()
            with atomic_path(folder / name) as tmp:
                Path(tmp).write_bytes(data)
            bar.update(count)
            future.release()
    return len(missing)


def local_cluster(workers: int) -> LocalCluster:
    """A `dask.distributed.LocalCluster` of ``workers`` single-threaded worker processes.

    Its scheduler, nannies and workers run with the settings of `QUIET_CLUSTER`: glibc's
    trim threshold left alone and its top pad raised (`TOP_PAD`), no sampling profiler,
    the periodic monitors slowed down, no work stealing, so that a worker spends on a
    design about the CPU time of a plain process. For a scheduler and workers started with
    ``dask scheduler`` and ``dask worker``, set them in their Dask configuration
    (``docs/sweeps.md``).

    Parameters
    ----------
    workers : int
        Worker processes, >= 1.
    """
    import dask
    from dask.distributed import LocalCluster

    with dask.config.set(QUIET_CLUSTER):
        return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                            dashboard_address=":0")


def run_sweep(spec: SweepSpec, out: str | os.PathLike, *, scheduler: str | None = None,
              workers: int | None = None, batch: int | None = None,
              progress: bool = True, report: bool = False) -> pd.DataFrame:
    """Run ``spec``'s missing designs on Dask into ``out``; the whole dataset.

    Parameters
    ----------
    spec : SweepSpec
    out : str or path-like
        The output folder: ``results/`` (the Parquet dataset) and ``report/``.
    scheduler : str, optional
        A Dask scheduler's address (``tcp://host:8786``); default a `LocalCluster` of
        ``workers`` processes on this machine.
    workers : int, optional
        Workers of the local cluster (default: the cores).
    batch : int, optional
        Designs per task (default `batch_size`).
    progress : bool
        Show a progress bar (designs done, rate, time left) on standard error and print
        the dashboard's address.
    report : bool
        Also write ``report/report.html`` (`exolink.report.sweep_page`; needs plotly).

    Returns
    -------
    pandas.DataFrame
        Every row of the dataset (one per design and motion).

    Raises
    ------
    SpecError
        Before any work: an objective or constraint that is not a numeric results column
        (`exolink.sweep.evaluate.check_columns`, once: the calls below find it checked).
    """
    from dask.distributed import Client

    check_columns(spec)  # before the cluster: the objectives and constraints are columns
    cluster = None if scheduler is not None else local_cluster(workers or os.cpu_count() or 1)
    client = Client(cluster if cluster is not None else scheduler)
    try:
        try:
            prepare_workers(client, spec)
            compute_sweep(spec, out, client, batch=batch, progress=progress)
        except BaseException:  # thaw if it can, and raise what ended the sweep
            with contextlib.suppress(Exception):
                client.run(thaw_heap)
            raise
        client.run(thaw_heap)  # a real cluster's workers outlive the sweep
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    dataset = read_dataset(out, spec)
    write_report_set(dataset, page=report)
    return dataset.frame


def write_report_set(dataset: SweepDataset, *, page: bool = False) -> Path:
    """``ranked.csv``, ``pareto.png``, ``parallel.png``, ``summary.json`` as one set.

    Parameters
    ----------
    dataset : SweepDataset
        The checked dataset (`read_dataset`).
    page : bool
        Also ``report.html`` (`exolink.report.sweep_page.sweep_report_html`) in the set.

    Returns
    -------
    Path
        The set's folder, ``dataset.folder / REPORT``.
    """
    from .plots import plot_parallel, plot_pareto

    spec, frame = dataset.space, dataset.frame
    table = ranked(spec, frame)
    folder = dataset.folder / REPORT
    with atomic_folder(folder) as tmp:
        table.to_csv(tmp / "ranked.csv", index=False)
        plot_pareto(spec, frame, tmp / "pareto.png")
        plot_parallel(spec, frame, tmp / "parallel.png")
        summary = {"exolink_version": __version__, "spec": spec.source,
                   "designs": len(spec.designs), "rows": len(frame),
                   "invalid": int((~frame["valid"].astype(bool)).sum()),
                   "feasible_designs": len(table), "rank": spec.rank,
                   "maximize": list(spec.maximize),
                   "best": table.head(10).to_dict(orient="records")}
        (tmp / "summary.json").write_text(json.dumps(summary, indent=2, default=str) + "\n",
                                          encoding="utf-8")
        if page:
            from ..report import REPORT_NAME
            from ..report.sweep_page import sweep_report_html

            (tmp / REPORT_NAME).write_text(sweep_report_html(dataset), encoding="utf-8")
    return folder
