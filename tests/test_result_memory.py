"""A large result's memory used again once its caller has let it go (`exolink.result_memory`).

A dropped result of at least 256 KiB is the next result of its shape (the same object,
asserted, so that the tests fail if the mechanism is off); a result still held, itself
or through a view, a slice, a memoryview, a buffer or as an input of the next call, is
never written again; the numbers are those of the numpy reference and of ``out=``,
from a new array and from a spare filled with NaN, with one thread and two; the spares
stay within their bounds; two Python threads calling at once never share an array; the
numpy reference back end keeps no spares.
"""

from __future__ import annotations

import ctypes
import gc
import os
import subprocess
import sys
import sysconfig
import textwrap
import threading
import weakref
from pathlib import Path

import numpy as np
import pytest

import exolink as ex
from exolink import examples, result_memory

SRC = str(Path(result_memory.__file__).resolve().parents[1])

pytest.importorskip("numba")

CHAIN = examples.article(0.003)  # regular mass matrices, for forward dynamics
LOAD = ex.Load(1, 2, point=(0.0, 0.0, 0.05), force=(3.0, -2.0, 40.0))
BASE = ex.BaseMotion(angular_velocity=(0.3, -0.2, 0.5), acceleration=(1.0, 0.0, 2.0))
N = 6000  # samples: every result below is over 256 KiB (the reaction's 288 kB the least)
SMALL = 100  # samples: every result below 256 KiB


def _states(n, seed=0):
    rng = np.random.default_rng(seed)
    q = rng.uniform(0.3, 2.5, (n, CHAIN.dof))
    return q, rng.normal(size=q.shape), rng.normal(size=q.shape)


Q, QD, QDD = _states(N)

#: name: (function, keyword arguments, whether threads= applies)
CALLS = {
    "inverse": (ex.inverse_dynamics, dict(q=Q, qd=QD, qdd=QDD), True),
    "bias": (ex.bias_forces, dict(q=Q, qd=QD), True),
    "gravity": (ex.gravity_forces, dict(q=Q), True),
    "mass": (ex.mass_matrix, dict(q=Q), True),
    "forward": (ex.forward_dynamics, dict(q=Q, qd=QD, Q=QDD), True),
    "inverse, loads and a base": (ex.inverse_dynamics,
                                  dict(q=Q, qd=QD, qdd=QDD, loads=[LOAD], base=BASE), True),
    "inverse, float32 states, loads": (ex.inverse_dynamics,
                                       dict(q=Q.astype(np.float32), qd=QD, qdd=QDD,
                                            loads=[LOAD]), True),
    "bias, loads and a base": (ex.bias_forces, dict(q=Q, qd=QD, loads=[LOAD], base=BASE), True),
    "forward, loads": (ex.forward_dynamics, dict(q=Q, qd=QD, Q=QDD, loads=[LOAD]), True),
    "reaction, loads and a base": (ex.base_reaction,
                                   dict(q=Q, qd=QD, qdd=QDD, loads=[LOAD], base=BASE), True),
    "reaction, float32 states": (ex.base_reaction,
                                 dict(q=Q.astype(np.float32), qd=QD, qdd=QDD, base=BASE), True),
}
#: (name, threads) of every call, with two threads where they apply.
THREADED = [(name, threads) for name, (_, _, threaded) in CALLS.items()
            for threads in ((1, 2) if threaded else (1,))]


@pytest.fixture(autouse=True)
def _no_spares():
    """Each test starts and ends without spares (another test's could be taken)."""
    result_memory.release()
    yield
    result_memory.release()


def _call(name, **extra):
    f, kw, _ = CALLS[name]
    return f(CHAIN, **kw, **extra)


def _address(a: np.ndarray) -> int:
    return a.__array_interface__["data"][0]


@pytest.mark.parametrize("name", CALLS)
def test_a_dropped_result_is_the_next_result_of_its_shape(name):
    first = _call(name)
    assert any(s is first for s in result_memory._SPARES)
    # (forward dynamics with loads takes two: its bias forces', let go inside the call)
    spares = {(id(s), _address(s)) for s in result_memory._SPARES}
    del first
    again = _call(name)
    assert (id(again), _address(again)) in spares  # used again, not a new array
    assert again.base is None and again.flags.owndata and again.flags.c_contiguous
    assert again.dtype == np.float64 and again.flags.writeable and type(again) is np.ndarray


#: Ways of holding a result without its name: what, (make the holder, its values).
HOLDERS = {
    "a view": (lambda a: a.view(), np.asarray),
    "a slice": (lambda a: a[1:], np.asarray),
    "a reshaped view": (lambda a: a.reshape(-1), np.asarray),
    "a memoryview": (memoryview, np.asarray),
    "an array over its buffer": (lambda a: np.frombuffer(memoryview(a)), np.asarray),
    "a ctypes pointer": (lambda a: a.ctypes.data_as(ctypes.POINTER(ctypes.c_double)),
                         lambda p: np.ctypeslib.as_array(p, shape=(N * CHAIN.dof,))),
}


@pytest.mark.parametrize("name", ["inverse", "mass", "forward", "inverse, loads and a base"])
def test_a_held_result_is_never_written_again(name):
    held = _call(name)
    copy = held.copy()
    later = [_call(name) for _ in range(3)]  # each held too, by the list
    assert all(r is not held and not np.shares_memory(r, held) for r in later)
    assert np.array_equal(held, copy)
    assert np.array_equal(later[0], copy)  # the same call: the same numbers


@pytest.mark.parametrize("what", HOLDERS)
def test_a_result_held_only_through_a_view_or_a_buffer_is_never_written_again(what):
    make, values = HOLDERS[what]
    result = _call("inverse")
    key, copy = id(result), result.copy()
    holder = make(result)
    del result
    others = [_call("inverse") for _ in range(2)]
    assert all(id(r) != key for r in others)
    now = values(holder).reshape(-1)
    assert np.array_equal(now, copy.reshape(-1)[copy.size - now.size:]), what
    del others, holder, now
    gc.collect()  # (ctypes' cast keeps its pointers in a cycle)
    assert key in {id(r) for r in [_call("inverse") for _ in range(3)]}  # let go: used again


def test_a_result_passed_as_an_input_of_the_next_call_is_not_its_output():
    tau = ex.inverse_dynamics(CHAIN, q=Q, qd=QD, qdd=QDD)
    key = id(tau)
    expected = ex.inverse_dynamics(CHAIN, q=Q, qd=QD, qdd=tau.copy(), jit=False)
    # tau, as the accelerations, has the result's shape; the call's own result is new
    again = ex.inverse_dynamics(CHAIN, q=Q, qd=QD, qdd=tau)
    assert again is not tau and not np.shares_memory(again, tau)
    np.testing.assert_allclose(again, expected, rtol=1e-12, atol=1e-12 * np.abs(expected).max())
    del tau, again
    # the same as a temporary: the inner result is the outer call's argument, held by it
    nested = ex.inverse_dynamics(CHAIN, q=Q, qd=QD,
                                 qdd=ex.inverse_dynamics(CHAIN, q=Q, qd=QD, qdd=QDD))
    np.testing.assert_allclose(nested, expected, rtol=1e-12,
                               atol=1e-12 * np.abs(expected).max())
    assert any(id(s) == key for s in result_memory._SPARES)


def test_a_weak_reference_does_not_hold_a_result():
    """The documented effect: a weak reference to a dropped result sees the next one."""
    result = _call("inverse")
    ref = weakref.ref(result)
    del result
    assert ref() is not None  # kept as a spare
    again = _call("inverse")
    assert ref() is again


def _assert_close_to_the_reference(name: str, result: np.ndarray) -> None:
    """Within 1e-12 of the largest entry; forward dynamics within ``M``'s conditioning too."""
    expected = _call(name, jit=False)
    rtol = 1e-12
    if name.startswith("forward"):
        rtol = max(rtol, 1e-14 * float(np.linalg.cond(ex.mass_matrix(CHAIN, q=Q)).max()))
    assert np.abs(result - expected).max() <= rtol * np.abs(expected).max()


@pytest.mark.parametrize(("name", "threads"), THREADED)
def test_the_numbers_of_a_new_array_a_spare_and_out_are_the_same(name, threads):
    extra = {"threads": threads} if CALLS[name][2] else {}
    fresh = _call(name, **extra)
    _assert_close_to_the_reference(name, fresh)
    out = np.full(fresh.shape, np.nan)
    assert _call(name, **extra, out=out) is out
    assert np.array_equal(out, fresh)
    key = id(fresh)
    fresh[...] = np.nan  # the spare's old entries: every one must be written again
    del fresh
    spare = _call(name, **extra)
    assert id(spare) == key
    assert np.array_equal(spare, out)


def test_results_below_256_kib_are_plain_new_arrays():
    q, qd, qdd = _states(SMALL)
    results = [ex.inverse_dynamics(CHAIN, q=q, qd=qd, qdd=qdd), ex.mass_matrix(CHAIN, q=q),
               ex.forward_dynamics(CHAIN, q=q, qd=qd, Q=qdd)]
    assert all(r.nbytes < result_memory.SPARE_FROM_BYTES for r in results)
    assert result_memory._SPARES == []
    assert all(r.base is None and r.flags.owndata for r in results)
    small = result_memory.empty((result_memory.SPARE_FROM_BYTES // 8 - 1,))
    assert result_memory._SPARES == [] and small.base is None
    large = result_memory.empty((result_memory.SPARE_FROM_BYTES // 8,))
    assert len(result_memory._SPARES) == 1 and result_memory._SPARES[0] is large


def _within_bounds() -> bool:
    spares = result_memory._SPARES
    return (len(spares) <= result_memory.MAX_SPARES
            and sum(a.nbytes for a in spares) <= result_memory.MAX_SPARE_BYTES)


def test_the_spares_stay_within_their_count():
    held = []
    for k in range(3 * result_memory.MAX_SPARES):
        held.append(ex.inverse_dynamics(CHAIN, q=Q[k:], qd=QD[k:], qdd=QDD[k:]))
        assert _within_bounds()
        assert result_memory._SPARES[-1] is held[-1]  # the newest kept, the oldest dropped
    assert len(result_memory._SPARES) == result_memory.MAX_SPARES
    held.append(ex.mass_matrix(CHAIN, q=Q))  # every spare held: a new one
    assert _within_bounds() and result_memory._SPARES[-1] is held[-1]
    assert all(s is r for s, r in zip(result_memory._SPARES, held[-result_memory.MAX_SPARES:],
                                      strict=True))


def test_the_spares_stay_within_their_bytes(monkeypatch):
    size = (40_000,)  # 320 kB each
    monkeypatch.setattr(result_memory, "MAX_SPARE_BYTES", 3 * 320_000 + 1)
    held = [result_memory.empty(size) for _ in range(result_memory.MAX_SPARES)]
    assert len(result_memory._SPARES) == 3 and _within_bounds()
    assert all(s is h for s, h in zip(result_memory._SPARES, held[1:], strict=True))
    too_large = result_memory.empty((3 * 40_000 + 1,))  # never kept
    assert all(s is not too_large for s in result_memory._SPARES) and _within_bounds()
    del held
    assert result_memory.empty(size) is result_memory._SPARES[-1]


def test_release_lets_go_of_every_spare():
    result = _call("mass")
    ref = weakref.ref(result)
    del result
    assert ref() is not None
    result_memory.release()
    assert ref() is None and result_memory._SPARES == []


def test_no_spares_without_the_gil(monkeypatch):
    """A free-threaded build (``Py_GIL_DISABLED``) keeps none; this one (3.11) keeps them."""
    assert result_memory._REUSE is True and not sysconfig.get_config_var("Py_GIL_DISABLED")
    monkeypatch.setattr(result_memory, "_REUSE", False)
    first = _call("inverse")
    keep = first.copy()
    del first
    assert result_memory._SPARES == []
    assert np.array_equal(_call("inverse"), keep)
    assert result_memory._SPARES == []


def test_two_threads_calling_at_once_never_share_an_array():
    """A few hundred calls from two Python threads, each result checked and held a while."""
    inputs = [_states(N, seed) for seed in (1, 2)]
    expected = [ex.inverse_dynamics(CHAIN, q=q, qd=qd, qdd=qdd, jit=False) for q, qd, qdd in inputs]
    exact = [ex.inverse_dynamics(CHAIN, q=q, qd=qd, qdd=qdd, out=np.empty(e.shape))
             for (q, qd, qdd), e in zip(inputs, expected, strict=True)]
    for e, x in zip(expected, exact, strict=True):
        np.testing.assert_allclose(x, e, rtol=1e-12, atol=1e-12 * np.abs(e).max())
    problems: list[str] = []
    seen: list[set[int]] = [set(), set()]
    start = threading.Barrier(2)

    def work(k: int) -> None:
        q, qd, qdd = inputs[k]
        start.wait()
        held = None
        for i in range(150):
            tau = ex.inverse_dynamics(CHAIN, q=q, qd=qd, qdd=qdd, threads=1 + i % 2)
            seen[k].add(id(tau))
            if not np.array_equal(tau, exact[k]):
                problems.append(f"thread {k} call {i}: wrong numbers")
            if held is not None and not np.array_equal(held, exact[k]):
                problems.append(f"thread {k} call {i}: a held result was written")
            held = tau if i % 3 else None  # held over the next call, or let go

    workers = [threading.Thread(target=work, args=(k,)) for k in (0, 1)]
    for w in workers:
        w.start()
    for w in workers:
        w.join()
    assert problems == []
    assert all(len(s) < 150 for s in seen)  # used again, in both threads


def test_the_numpy_reference_keeps_no_spares(monkeypatch):
    monkeypatch.setenv("EXOLINK_NO_JIT", "1")
    for name in CALLS:
        result = _call(name)
        assert result_memory._SPARES == [], name
        out = np.full(result.shape, np.nan)
        assert _call(name, out=out) is out and np.array_equal(out, result), name
    monkeypatch.delenv("EXOLINK_NO_JIT")
    assert _call("inverse") is result_memory._SPARES[-1]


def test_a_held_result_is_not_taken_after_an_import_under_a_tracer(tmp_path):
    """Imported under a tracer that reads every frame's locals (as a debugger does), the
    module still tells a held result from one let go (a fresh process: the import)."""
    script = tmp_path / "traced.py"
    script.write_text(textwrap.dedent("""
        import sys

        def tracer(frame, event, arg):
            frame.f_locals  # a snapshot of the locals: one more reference to each
            return tracer

        sys.settrace(tracer)
        from exolink import result_memory
        sys.settrace(None)
        held = result_memory.empty((40_000,))
        again = result_memory.empty((40_000,))
        dropped = result_memory.empty((50_000,))
        address = dropped.ctypes.data
        del dropped
        print(again is held, result_memory.empty((50_000,)).ctypes.data == address)
    """))
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                          env={**os.environ, "PYTHONPATH": SRC}, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["False", "True"]  # held: not taken; let go: taken


def test_a_spare_taken_while_another_thread_adds_one_keeps_the_bounds(monkeypatch):
    """Another thread's new result, appended between this one's pop and its reference
    count (forced here by a stand-in for ``sys.getrefcount``), is trimmed after."""
    shape = (40_000,)  # 320 kB
    held = [result_memory.empty((40_000 + k,)) for k in range(3)]  # three held spares
    dropped = result_memory.empty(shape)
    del dropped  # a fourth, let go: MAX_SPARES spares
    others = []

    class Switch:  # "the other thread" runs once, between the pop and the count
        def __getattr__(self, name):
            return getattr(sys, name)

        def getrefcount(self, a):
            if not others:
                others.append(result_memory.empty((50_000,)))
            return sys.getrefcount(a) - 1  # less this frame's own reference

    monkeypatch.setattr(result_memory, "sys", Switch())
    taken = result_memory.empty(shape)
    monkeypatch.undo()
    assert taken.shape == shape and others
    assert len(result_memory._SPARES) <= result_memory.MAX_SPARES
    assert any(a is taken for a in result_memory._SPARES) and len(held) == 3
