"""The local cluster's Dask settings (`exolink.sweep.run.QUIET_CLUSTER`), seen in its workers."""

import os
from pathlib import Path

import pytest

pytest.importorskip("dask.distributed")


def test_the_local_clusters_workers_run_without_the_profiler_and_with_slow_monitors():
    """Dask's sampling profiler and its 20 ms tick cost a busy worker CPU (docs/sweeps.md):
    `local_cluster`'s workers have no profile callback, tick once a second, leave
    glibc's trim threshold alone and raise its top pad."""
    import dask
    from dask.distributed import Client

    from exolink.sweep.run import QUIET_CLUSTER, local_cluster

    def seen(dask_worker):
        return (sorted(dask_worker.periodic_callbacks),
                dask_worker.periodic_callbacks["tick"].callback_time,
                dask.config.get("distributed.worker.memory.monitor-interval"),
                os.environ.get("MALLOC_TRIM_THRESHOLD_"), os.environ.get("MALLOC_TOP_PAD_"))

    with local_cluster(1) as cluster, Client(cluster) as client:
        [(callbacks, tick_ms, memory, trim, pad)] = client.run(seen).values()
        scheduler_tick, stealing = client.run_on_scheduler(
            lambda dask_scheduler: (dask_scheduler.periodic_callbacks["tick"].callback_time,
                                    "stealing" in dask_scheduler.extensions))
    assert "profile" not in callbacks and "profile-cycle" not in callbacks
    assert "heartbeat" in callbacks  # the worker still reports to the scheduler
    assert tick_ms == scheduler_tick == 1000.0
    assert not stealing
    assert memory == QUIET_CLUSTER["distributed.worker.memory.monitor-interval"] == "1s"
    assert trim is None
    assert pad == str(64 * 2 ** 20)  # glibc keeps 64 MiB at each arena's top
    # the settings do not leak into this process's configuration
    assert dask.config.get("distributed.worker.profile.enabled") is True


@pytest.mark.parametrize("workers", [1, 2, 3, 8])
def test_every_worker_gets_as_many_tasks_of_at_most_max_batch_designs(workers):
    """32768 designs on 2 workers: 18 tasks of at most 1821, not 16 of 2000 and one of
    768 (which one worker would run alone)."""
    from exolink.sweep.run import BATCHES_PER_WORKER, MAX_BATCH, batch_size

    assert batch_size(32768, 2) == 1821
    for designs in (1, 7, 100, 8192, 8193, 32768, 10 ** 6 + 3):
        size = batch_size(designs, workers)
        tasks = -(-designs // size)
        rounds = max(BATCHES_PER_WORKER, -(-designs // (workers * MAX_BATCH)))
        assert 1 <= size <= MAX_BATCH and designs - (tasks - 1) * size >= 1
        if designs > workers * rounds * (workers * rounds - 1):
            assert tasks == workers * rounds
        else:
            assert tasks <= workers * rounds


def test_the_workers_yaml_of_the_docs_gives_dask_the_local_clusters_settings(tmp_path):
    """docs/sweeps.md's YAML for `dask worker`, read by Dask as a config folder, sets every
    key of QUIET_CLUSTER to its value (the trim threshold unset, not set to 65536)."""
    import dask

    from exolink.sweep.run import QUIET_CLUSTER

    text = (Path(__file__).resolve().parents[1] / "docs" / "sweeps.md").read_text()
    [block] = [b.split("\n", 1)[1] for b in text.split("```")[1::2] if b.startswith("yaml\n")]
    (tmp_path / "exolink.yaml").write_text(block)
    config = dask.config.collect(paths=[str(tmp_path)], env={})
    for key, value in QUIET_CLUSTER.items():
        assert dask.config.get(key, default="absent", config=config) == value, key
    assert set(QUIET_CLUSTER) == {
        "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_",
        "distributed.nanny.pre-spawn-environ.MALLOC_TOP_PAD_",
        "distributed.worker.profile.enabled", "distributed.admin.tick.interval",
        "distributed.admin.system-monitor.interval",
        "distributed.worker.memory.monitor-interval", "distributed.scheduler.work-stealing"}


def test_a_frozen_workers_heap_is_left_out_of_the_collector_until_thawed():
    """`freeze_heap` (run by `prepare_workers`): a generation-2 collection walks only what
    `gc.get_objects()` lists; after the freeze that is a small part of the worker's heap
    (Dask's and the libraries' objects are frozen), after `thaw_heap` all of it again."""
    from dask.distributed import Client

    from exolink.sweep.run import freeze_heap, local_cluster, thaw_heap

    def tracked():
        import gc

        return len(gc.get_objects()), gc.get_freeze_count()

    with local_cluster(1) as cluster, Client(cluster) as client:
        [(before, none)] = client.run(tracked).values()
        [frozen] = client.run(freeze_heap).values()
        [(after, count)] = client.run(tracked).values()
        client.run(thaw_heap)
        [(thawed, zero)] = client.run(tracked).values()
    assert none == zero == 0 and frozen >= count > 0.9 * before > 50000  # some die since
    assert after < 0.05 * before
    assert thawed > 0.9 * before


def test_a_sweep_that_raises_leaves_a_clusters_workers_thawed(tmp_path):
    """A scheduler's workers outlive the sweep: when a task raises, `run_sweep` still
    thaws every worker's heap (`gc.get_freeze_count()` 0 there after), as when it ends."""
    import dataclasses
    import gc

    from dask.distributed import Client

    from exolink.sweep import read_spec
    from exolink.sweep.run import local_cluster, run_sweep

    from .test_sweep import _spec

    spec = read_spec(_spec(tmp_path, speeds="[1.0]"))
    # design 0 warms the workers up; the last task's design lacks the spec's parameters
    broken = dataclasses.replace(spec, designs=(*spec.designs, {}))
    with local_cluster(1) as cluster, Client(cluster) as client:
        with pytest.raises(KeyError):
            run_sweep(broken, tmp_path / "out", scheduler=cluster.scheduler_address,
                      batch=1, progress=False)
        assert list(client.run(gc.get_freeze_count).values()) == [0]
        run_sweep(spec, tmp_path / "good", scheduler=cluster.scheduler_address,
                  progress=False)
        assert list(client.run(gc.get_freeze_count).values()) == [0]


def test_a_thaw_that_fails_does_not_hide_what_ended_the_sweep(tmp_path, monkeypatch):
    """A task raised, and thawing the workers fails too (a scheduler gone, say): the
    sweep raises the task's error, not the thaw's (the thaw in a ``finally`` replaced
    it)."""
    import dataclasses

    from dask.distributed import Client

    from exolink.sweep import read_spec
    from exolink.sweep import run as run_module
    from exolink.sweep.run import local_cluster, run_sweep

    from .test_sweep import _spec

    spec = read_spec(_spec(tmp_path, speeds="[1.0]"))
    broken = dataclasses.replace(spec, designs=(*spec.designs, {}))
    run = Client.run

    def failing_thaw(self, function, *args, **kwargs):
        if function is run_module.thaw_heap:
            raise OSError("the scheduler is gone")
        return run(self, function, *args, **kwargs)

    monkeypatch.setattr(Client, "run", failing_thaw)
    with local_cluster(1) as cluster, pytest.raises(KeyError):
        run_sweep(broken, tmp_path / "out", scheduler=cluster.scheduler_address, batch=1,
                  progress=False)
