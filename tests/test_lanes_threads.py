"""Lane kernels, threads and the single-state path against the numpy reference.

Every batched kernel runs samples in blocks (`LANES` for the lane kernels, `BLOCK`
for the angles); these tests cross those edges (batch sizes 1, lanes - 1, lanes,
lanes + 1, odd sizes) on every chain variant, with strided, read-only and float32
inputs, and check that threads give the numbers of one thread exactly.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import exolink as ex
from exolink import Chain, Link, examples

pytest.importorskip("numba")
compiled = pytest.importorskip("exolink.compiled")
from exolink.compiled.crba import LANES  # noqa: E402
from exolink.compiled.packing import BLOCK  # noqa: E402

RTOL = 1e-12

CHAINS = {
    "article": examples.article(),
    "sagittal": examples.sagittal(),
    "fixed_xi": examples.fixed_length(g=3.7),
    "attachments": examples.attachments(),
    "one link": Chain((Link(examples.shin(), examples.thigh()),)),
    "8 links": examples.long(8, 0.001),
}
SIZES = [1, LANES - 1, LANES, LANES + 1, 2 * LANES + 3, BLOCK + 1]


def _states(chain, n, seed):
    rng = np.random.default_rng(seed)
    size = (n, chain.dof)
    q = rng.uniform(-3.0, 3.0, size)
    for k, name in enumerate(chain.coordinates):
        if name.startswith("xi_"):
            q[:, k] = rng.uniform(0.0, 0.2, n)
    return q, rng.normal(size=size) * 2.0, rng.normal(size=size) * 5.0


def _close(a, b, rtol=RTOL):
    assert a.shape == b.shape
    assert np.abs(a - b).max() <= rtol * np.abs(b).max()


@pytest.mark.parametrize("name", CHAINS)
@pytest.mark.parametrize("n", SIZES)
def test_lane_kernels_match_the_reference_across_block_edges(name, n):
    chain = CHAINS[name]
    q, qd, qdd = _states(chain, n, seed=n)
    for f, kw in ((ex.inverse_dynamics, dict(q=q, qd=qd, qdd=qdd)),
                  (ex.bias_forces, dict(q=q, qd=qd)), (ex.gravity_forces, dict(q=q)),
                  (ex.mass_matrix, dict(q=q))):
        fast = f(chain, **kw, jit=True)
        _close(fast, f(chain, **kw, jit=False))
        # one state at a time (the per-sample kernel): the same numbers, bit for bit
        one = np.array([f(chain, **{k: v[i] for k, v in kw.items()}, jit=True)
                        for i in range(n)])
        assert np.array_equal(one, fast)


def test_a_large_angle_in_one_lane_takes_libm_there_and_the_rest_stay_in_lanes():
    # the lane kernel turns angles into cosines and sines inside a joint's lane loop and
    # takes libm's for the lanes whose angle is beyond the reduction's range
    chain = CHAINS["article"]
    q, qd, qdd = _states(chain, LANES + 3, seed=7)
    angles = [k for k, c in enumerate(chain.coordinates) if not c.startswith("xi_")]
    q[5, angles[0]] = 3.0e6 + 0.25
    q[LANES + 1, angles[-1]] = -7.5e5
    fast = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, jit=True)
    _close(fast, ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, jit=False))
    one = np.array([ex.inverse_dynamics(chain, q=q[i], qd=qd[i], qdd=qdd[i], jit=True)
                    for i in range(len(q))])
    assert np.array_equal(one, fast)


@pytest.mark.parametrize("name", ["article", "8 links"])
def test_converted_inputs_give_the_same_numbers(name):
    chain = CHAINS[name]
    q, qd, qdd = _states(chain, 2 * LANES + 6, seed=1)
    base = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd)
    frozen = q.copy()
    frozen.setflags(write=False)
    wide = np.zeros((q.shape[0], 2 * chain.dof))
    wide[:, ::2] = q
    _close(ex.inverse_dynamics(chain, q=frozen, qd=qd, qdd=qdd), base)
    _close(ex.inverse_dynamics(chain, q=wide[:, ::2], qd=qd, qdd=qdd), base)  # strided
    q32 = q.astype(np.float32)
    _close(ex.inverse_dynamics(chain, q=q32, qd=qd, qdd=qdd, jit=True),
           ex.inverse_dynamics(chain, q=q32, qd=qd, qdd=qdd, jit=False))
    _close(ex.mass_matrix(chain, q=wide[:, ::2]), ex.mass_matrix(chain, q=q, jit=False))
    for i in (0, 5):  # a read-only and a strided single state
        _close(ex.inverse_dynamics(chain, q=frozen[i], qd=qd[i], qdd=qdd[i]), base[i])
        _close(ex.inverse_dynamics(chain, q=wide[i, ::2], qd=qd[i], qdd=qdd[i]), base[i])


@pytest.mark.parametrize("threads", [2, 3])
def test_threads_give_the_numbers_of_one_thread(threads):
    chain = CHAINS["article"]
    n = 3 * BLOCK * threads + 7  # chunks of whole blocks and a rest
    q, qd, qdd = _states(chain, n, seed=threads)
    Q = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd)
    assert np.array_equal(ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, threads=threads), Q)
    assert np.array_equal(ex.bias_forces(chain, q=q, qd=qd, threads=threads),
                          ex.bias_forces(chain, q=q, qd=qd))
    assert np.array_equal(ex.mass_matrix(chain, q=q, threads=threads), ex.mass_matrix(chain, q=q))
    regular = examples.article(0.003)
    Q = ex.inverse_dynamics(regular, q=q, qd=qd, qdd=qdd)
    one = ex.forward_dynamics(regular, q=q, qd=qd, Q=Q)
    assert np.array_equal(ex.forward_dynamics(regular, q=q, qd=qd, Q=Q, threads=threads), one)
    _close(one, qdd, 1e-6)  # through M's conditioning (up to ~1e6 here)


@pytest.mark.parametrize("name", ["sagittal", "fixed_xi", "8 links"])
def test_threads_give_the_numbers_of_one_thread_on_other_chains_and_chunk_edges(name):
    """Batches whose last chunk is one sample, one block, or a block and one sample."""
    from exolink.compiled.threads import plan

    chain = CHAINS[name]
    for n, threads in ((6 * BLOCK + 1, 2), (8 * BLOCK, 2), (9 * BLOCK + 1, 3)):
        q, qd, qdd = _states(chain, n, seed=n)
        assert len(plan(n, threads)) > threads
        for f, kw in ((ex.inverse_dynamics, dict(q=q, qd=qd, qdd=qdd)),
                      (ex.gravity_forces, dict(q=q)), (ex.mass_matrix, dict(q=q))):
            assert np.array_equal(f(chain, **kw, threads=threads), f(chain, **kw)), f.__name__


@pytest.mark.parametrize("threads", [2, 3, 8])
@pytest.mark.parametrize("n", [1, BLOCK, BLOCK + 1, 3 * BLOCK, 100_000, 100_003])
def test_the_chunks_are_whole_blocks_that_shrink_and_cover_the_batch(n, threads):
    from exolink.compiled.threads import plan

    chunks = plan(n, threads)
    assert chunks[0][0] == 0 and chunks[-1][1] == n
    assert all(a[1] == b[0] for a, b in zip(chunks[:-1], chunks[1:], strict=True))  # no gap
    assert all(first % BLOCK == 0 and stop > first for first, stop in chunks)
    assert all((stop - first) % BLOCK == 0 for first, stop in chunks[:-1])
    sizes = [stop - first for first, stop in chunks[:-1]]
    assert sizes == sorted(sizes, reverse=True)  # guided: smaller as the batch is used up
    if n > BLOCK:
        assert len(chunks) > 1 and chunks[0][1] - chunks[0][0] <= -(-n // (2 * threads)) + BLOCK
    # each chunk leaves 1 - 1/(2 threads) of the rest, down to 2 threads blocks of one
    shrink = -math.log(1 - 1 / (2 * threads))
    assert len(chunks) <= max(0.0, math.log(n / (2 * threads * BLOCK))) / shrink + 2 * threads + 1
    assert plan(n, 1) == [(0, n)]


def test_the_calling_thread_and_the_workers_share_the_chunks():
    import threading
    import time

    from exolink.compiled.threads import in_threads, plan

    seen: list = []

    def call(first, stop):
        time.sleep(0.002)  # releases the GIL, as the kernels do
        seen.append((first, stop, threading.get_ident()))
        return first % 7

    results = in_threads(2, call, 20 * BLOCK + 5)
    chunks = plan(20 * BLOCK + 5, 2)
    assert sorted((f, s) for f, s, _ in seen) == chunks  # each chunk once
    assert results == [(f, f % 7) for f, _ in chunks]
    assert {t for _, _, t in seen} >= {threading.get_ident()}
    assert len({t for _, _, t in seen}) == 2


def test_threads_find_the_first_singular_sample_and_bad_entries():
    chain = CHAINS["article"]  # thin links: every sample singular
    q, qd, qdd = _states(chain, 3 * BLOCK, seed=4)
    qdd_out, first = compiled.forward_dynamics(chain, q, qd, qdd, 1e-10, threads=2)
    assert first == 0 and np.isnan(qdd_out).all()
    regular = examples.article(0.003)
    Q = ex.inverse_dynamics(regular, q=q, qd=qd, qdd=qdd)
    q2 = q.copy()
    q2[2 * BLOCK + 1, 4] = np.nan  # in the second chunk
    with pytest.raises(ex.ArgumentError, match=r"q is not finite at index \(129, 4\) \(alpha_2\)"):
        ex.inverse_dynamics(regular, q=q2, qd=qd, qdd=qdd, threads=2)
    with pytest.raises(ex.ArgumentError, match=r"q is not finite at index \(129, 4\)"):
        ex.forward_dynamics(regular, q=q2, qd=qd, Q=Q, threads=2)
    for bad in (0, -1, 1.5, True, "2"):
        with pytest.raises((ex.ArgumentError, TypeError), match="threads"):
            ex.inverse_dynamics(regular, q=q, qd=qd, qdd=qdd, threads=bad)
        with pytest.raises((ex.ArgumentError, TypeError), match="threads"):
            ex.mass_matrix(regular, q=q, threads=bad, jit=False)


@pytest.mark.parametrize("name", ["article", "attachments", "8 links"])
def test_the_plain_lane_kernel_is_the_loads_kernel_with_its_code_pruned(name):
    """One body, two kernels: on a fixed base without loads the same numbers bit for bit;
    the plain kernel ignores a moving base, loads and a reaction passed to it."""
    from exolink.compiled.packing import FULL, OK
    from exolink.loads import prepare

    chain = CHAINS[name]
    P, dof, g = compiled._args(chain)
    n = 2 * LANES + 3
    q, qd, qdd = (np.ascontiguousarray(a).reshape(-1) for a in _states(chain, n, seed=4))
    plain = compiled._pinned(compiled.rnea_lanes_kernel)
    loads = compiled._pinned(compiled.rnea_lanes_loads_kernel)
    none, no_loads, fixed = compiled._NO_VALUES, compiled._NO_LOADS, compiled._FIXED_BASE
    a, b = np.empty(n * dof), np.empty(n * dof)
    assert plain(P, q, qd, qdd, g, FULL, fixed, no_loads, a, none) == OK
    assert loads(P, q, qd, qdd, g, FULL, fixed, no_loads, b, none) == OK
    assert np.array_equal(a, b)
    load = ex.Load(1, 2, point=(0.0, 0.0, 0.05), force=(3.0, -2.0, 40.0))
    base = ex.BaseMotion(angular_velocity=(0.3, -0.2, 0.5), acceleration=(1.0, 0.0, 2.0))
    prep = prepare(chain, (n,), [load], base)
    moved, react = np.empty(n * dof), np.full(n * 6, -7.0)
    assert plain(P, q, qd, qdd, g, FULL, prep.base, prep.addresses, moved, react) == OK
    assert np.array_equal(moved, a) and np.all(react == -7.0)
    assert loads(P, q, qd, qdd, g, FULL, prep.base, prep.addresses, moved, react) == OK
    assert not np.allclose(moved, a)  # the loads kernel does read them
    _close(moved.reshape(n, dof), ex.inverse_dynamics(
        chain, q=q.reshape(n, dof), qd=qd.reshape(n, dof), qdd=qdd.reshape(n, dof),
        loads=[load], base=base, jit=False))


def test_the_collector_is_paused_while_a_kernel_compiles_and_restored():
    import gc

    assert gc.isenabled()
    with compiled._collector_paused():
        assert not gc.isenabled()
    assert gc.isenabled()
    gc.disable()
    try:
        with compiled._collector_paused():
            assert not gc.isenabled()
        assert not gc.isenabled()  # left as the caller had it
    finally:
        gc.enable()
    with pytest.raises(KeyError), compiled._collector_paused():
        raise KeyError("a failed compile")
    assert gc.isenabled()


@pytest.mark.parametrize("threads", [2, 3])
def test_inputs_converted_in_the_threads_give_the_numbers_of_one_thread(threads):
    """float32, Fortran-ordered, read-only and integer batches are converted per chunk."""
    chain = CHAINS["article"]
    n = 5 * BLOCK * threads + 3
    q, qd, qdd = _states(chain, n, seed=11)
    frozen = qd.copy()
    frozen.setflags(write=False)
    for a, b, c in ((q.astype(np.float32), qd, qdd), (np.asfortranarray(q), frozen, qdd),
                    (np.round(q).astype(np.int32), qd, qdd.astype(np.float32))):
        for f, kw in ((ex.inverse_dynamics, dict(q=a, qd=b, qdd=c)),
                      (ex.bias_forces, dict(q=a, qd=b)), (ex.gravity_forces, dict(q=a)),
                      (ex.mass_matrix, dict(q=a))):
            assert np.array_equal(f(chain, **kw, threads=threads), f(chain, **kw)), f.__name__
        if a.dtype.kind == "f":  # (whole radians give singular postures)
            regular = examples.article(0.003)
            assert np.array_equal(ex.forward_dynamics(regular, q=a, qd=b, Q=c, threads=threads),
                                  ex.forward_dynamics(regular, q=a, qd=b, Q=c))
    bad = q.astype(np.float32)
    bad[3 * BLOCK + 2, 1] = np.inf  # in a later chunk
    with pytest.raises(ex.ArgumentError, match=r"^q is not finite at index \(194, 1\)"):
        ex.inverse_dynamics(chain, q=bad, qd=qd, qdd=qdd, threads=threads)
    with pytest.raises(ex.ArgumentError, match=r"^q is not finite at index \(194, 1\)"):
        ex.mass_matrix(chain, q=bad, threads=threads)
