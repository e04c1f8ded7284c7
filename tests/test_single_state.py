"""One state per call: the lean path of `inverse_dynamics` and `inverse_dynamics_function`.

The lean path hands a state of three C-contiguous float64 arrays straight to
`exolink.compiled.single.rnea_state_kernel`; these tests hold it to the batched lane
kernel bit for bit on every chain variant, and check that every other input still
reaches exolink's own checks, with the same message as the general path, on the first
call of a chain and on later ones.
"""

from __future__ import annotations

import gc
import weakref

import numpy as np
import pytest

import exolink as ex
from exolink import Chain, Link, examples, lean

pytest.importorskip("numba")
compiled = pytest.importorskip("exolink.compiled")

CHAINS = {
    "article": examples.article(0.003),
    "sagittal": examples.sagittal(),
    "fixed_xi": examples.fixed_length(g=3.7),
    "attachments": examples.attachments(),
    "one link": Chain((Link(examples.shin(), examples.thigh()),)),
    "8 links": examples.long(8, 0.001),
}


def _states(chain, n, seed=0):
    rng = np.random.default_rng(seed)
    q = rng.uniform(-3.0, 3.0, (n, chain.dof))
    for k, name in enumerate(chain.coordinates):
        if name.startswith("xi_"):
            q[:, k] = rng.uniform(0.0, 0.2, n)
    return q, rng.normal(size=(n, chain.dof)) * 2.0, rng.normal(size=(n, chain.dof)) * 5.0


@pytest.mark.parametrize("name", CHAINS)
def test_one_state_gives_the_batched_numbers_bit_for_bit(name):
    chain = CHAINS[name]
    q, qd, qdd = _states(chain, 40, seed=len(name))
    batch = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, jit=True)  # lanes
    f = ex.inverse_dynamics_function(chain, jit=True)
    for k in range(len(q)):  # the first call of a chain, then the cached lean path
        one = ex.inverse_dynamics(chain, q=q[k], qd=qd[k], qdd=qdd[k], jit=True)
        assert one.shape == (chain.dof,)
        assert np.array_equal(one, batch[k])
        assert np.array_equal(f(q[k], qd[k], qdd[k]), batch[k])
    reference = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, jit=False)
    assert np.abs(batch - reference).max() <= 1e-12 * np.abs(reference).max()


def test_the_prepared_function_takes_batches_and_the_numpy_kernels():
    chain = CHAINS["article"]
    q, qd, qdd = _states(chain, 5)
    expected = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd)
    assert np.array_equal(ex.inverse_dynamics_function(chain)(q, qd, qdd), expected)
    numpy_f = ex.inverse_dynamics_function(chain, jit=False)
    got = numpy_f(q[0].tolist(), qd[0], qdd[0])
    assert np.abs(got - expected[0]).max() <= 1e-12 * np.abs(expected[0]).max()


def test_every_call_returns_a_new_array():
    chain = CHAINS["article"]
    q, qd, qdd = _states(chain, 2)
    f = ex.inverse_dynamics_function(chain, jit=True)
    for call in (lambda k: f(q[k], qd[k], qdd[k]),
                 lambda k: ex.inverse_dynamics(chain, q=q[k], qd=qd[k], qdd=qdd[k], jit=True)):
        first = call(0)
        kept = first.copy()
        second = call(1)
        assert second is not first and not np.shares_memory(first, second)
        assert np.array_equal(first, kept)  # not overwritten by the later call
        assert not np.array_equal(first, second)


def _bad_inputs(chain):
    """(q, qd, qdd, error, message) that the lean path must hand to the checks."""
    q, qd, qdd = (a[0] for a in _states(chain, 1))
    nan = q.copy()
    nan[3] = np.nan
    readonly = q.copy()
    readonly.setflags(write=False)
    strided = np.repeat(q, 2)[::2]
    huge = np.full(chain.dof, 1e200)
    return [
        (nan, qd, qdd, ex.ArgumentError, r"q is not finite at index \(3,\) \(gamma_1\)"),
        (q, qd[:-1], qdd, ex.ArgumentError, "qd"),
        (q, qd, np.append(qdd, 0.0), ex.ArgumentError, "qdd"),
        (q.astype(complex), qd, qdd, ex.ArgumentTypeError, "q"),
        (q, huge, qdd, ex.ResultOverflowError, "overflow|not finite"),
        (q, qd, qdd.astype(np.float32), None, None),  # converted, same numbers as float64
        (readonly, qd, qdd, None, None),
        (strided, qd, qdd, None, None),
        (q.tolist(), qd, qdd, None, None),
    ]


@pytest.mark.parametrize("cached", [False, True])
def test_bad_inputs_get_exolinks_own_errors_on_the_lean_path(cached):
    chain = examples.article(0.003)  # a new chain: its first call is not cached
    f = ex.inverse_dynamics_function(chain, jit=True) if cached else None
    if cached:
        q, qd, qdd = (a[0] for a in _states(chain, 1))
        ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, jit=True)
    for q, qd, qdd, error, message in _bad_inputs(chain):
        calls = [lambda a, b, c: ex.inverse_dynamics(chain, q=a, qd=b, qdd=c, jit=True)]
        if f is not None:
            calls.append(f)
        for call in calls:
            if error is None:
                expected = ex.inverse_dynamics(chain, q=np.array(q, dtype=float),
                                               qd=np.asarray(qd, dtype=float),
                                               qdd=np.asarray(qdd, dtype=float), jit=True,
                                               threads=2)
                assert np.array_equal(call(q, qd, qdd), expected)
            else:
                with pytest.raises(error, match=message):
                    call(q, qd, qdd)


def test_a_chain_that_is_not_a_chain_is_refused_by_the_prepared_function():
    for jit in (True, False):
        with pytest.raises(ex.ArgumentTypeError, match="chain"):
            ex.inverse_dynamics_function("article", jit=jit)


def test_a_dead_chains_entry_goes_with_it():
    chain = examples.article(0.004)
    q, qd, qdd = (a[0] for a in _states(chain, 1))
    ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, jit=True)
    key, alive = id(chain), weakref.ref(chain)
    assert key in lean.STATES and key in compiled._CHAINS
    del chain
    gc.collect()
    assert alive() is None and key not in lean.STATES and key not in compiled._CHAINS


def _spied(monkeypatch, chain) -> list:
    """Replace ``chain``'s lean entry by one whose kernel records each call's ``q``."""
    q, qd, qdd = (a[0] for a in _states(chain, 1))
    ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd)  # makes the entry
    structure, g, kernel, data, scratch, dof = lean.STATES[id(chain)]
    calls: list = []

    def spy(data, scratch, q, qd, qdd, out):
        calls.append(q)
        return kernel(data, scratch, q, qd, qdd, out)

    monkeypatch.setitem(lean.STATES, id(chain), (structure, g, spy, data, scratch, dof))
    return calls


def test_the_public_function_calls_the_entry_for_single_states_only(monkeypatch):
    monkeypatch.delenv("EXOLINK_NO_JIT", raising=False)
    chain = examples.article(0.003)
    calls = _spied(monkeypatch, chain)
    q, qd, qdd = _states(chain, 3)
    batch = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd)
    assert calls == []  # a batch is not handed to the single-state kernel
    for jit in (None, True):
        one = ex.inverse_dynamics(chain, q=q[1], qd=qd[1], qdd=qdd[1], jit=jit)
        assert len(calls) == 1 and np.array_equal(calls.pop(), q[1])
        assert np.array_equal(one, batch[1])
    ex.inverse_dynamics(chain, q=q[1], qd=qd[1], qdd=qdd[1], jit=False)
    assert calls == []
    for kwargs in ({"threads": 2}, {"loads": []}):  # the back end's path: the same kernel
        one = ex.inverse_dynamics(chain, q=q[1], qd=qd[1], qdd=qdd[1], **kwargs)
        assert np.array_equal(one, batch[1])
    ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, threads=2)
    assert len(calls) == 2


def test_exolink_no_jit_is_read_on_every_single_state(monkeypatch):
    chain = examples.article(0.003)
    calls = _spied(monkeypatch, chain)
    q, qd, qdd = (a[0] for a in _states(chain, 1))
    monkeypatch.setenv("EXOLINK_NO_JIT", "1")
    numpy = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd)
    assert calls == []
    monkeypatch.setenv("EXOLINK_NO_JIT", "0")
    compiled_ = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd)
    assert len(calls) == 1
    assert np.abs(numpy - compiled_).max() <= 1e-12 * np.abs(numpy).max()


@pytest.mark.parametrize("change", ["g", "structure"])
def test_a_chain_changed_behind_its_frozen_dataclass_gets_no_stale_kernel(change):
    chain = examples.article(0.003)
    q, qd, qdd = (a[0] for a in _states(chain, 1))
    f = ex.inverse_dynamics_function(chain)  # bound now: keeps the chain as it was
    before = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd)
    assert np.array_equal(ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd), before)  # cached
    if change == "g":  # g changed: forces of another gravity (the reference's numbers)
        object.__setattr__(chain, "g", 3.7)
    else:  # the structure made again from other links
        other = examples.article(0.005)
        object.__setattr__(chain, "links", other.links)
        del chain.__dict__["structure"]  # a cached_property: made again on next use
    expected = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, jit=False)
    assert np.abs(expected - before).max() > 1e-3
    for call in (lambda: ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd),
                 lambda: ex.inverse_dynamics(chain, q=q[None], qd=qd[None], qdd=qdd[None])[0],
                 lambda: ex.mass_matrix(chain, q=q) @ qdd + ex.bias_forces(chain, q=q, qd=qd)):
        assert np.abs(call() - expected).max() <= 1e-10 * np.abs(expected).max()
    assert np.array_equal(f(q, qd, qdd), before)


def test_single_states_from_many_threads_get_their_own_numbers():
    """The kernel's one scratch array per chain serves calls from any thread (GIL held)."""
    from concurrent.futures import ThreadPoolExecutor

    chains = [examples.article(0.003), examples.long(3, 0.001)]
    work = [(c, *_states(c, 200, seed=k)) for k, c in enumerate(chains)]
    expected = [ex.inverse_dynamics(c, q=q, qd=qd, qdd=qdd, jit=False) for c, q, qd, qdd in work]
    prepared = [ex.inverse_dynamics_function(c) for c in chains]

    def run(k):
        (c, q, qd, qdd), f = work[k % 2], prepared[k % 2]
        call = f if k % 4 >= 2 else (lambda a, b, d: ex.inverse_dynamics(c, q=a, qd=b, qdd=d))
        return np.array([call(q[i], qd[i], qdd[i]) for i in range(len(q))])

    with ThreadPoolExecutor(4) as pool:
        results = list(pool.map(run, range(16)))
    for k, got in enumerate(results):
        want = expected[k % 2]
        assert np.abs(got - want).max() <= 1e-12 * np.abs(want).max()


def test_one_state_of_bias_and_gravity_forces_and_their_batches():
    chain = CHAINS["article"]
    q, qd, _ = _states(chain, 4)
    for kw in ({"q": q, "qd": qd}, {"q": q}):
        fn = ex.bias_forces if "qd" in kw else ex.gravity_forces
        batch = fn(chain, **kw)
        one = [fn(chain, **{k: v[i] for k, v in kw.items()}) for i in range(len(q))]
        assert np.array_equal(np.array(one), batch)
        assert np.array_equal(fn(chain, **kw), batch)  # a batch after single states


def test_one_state_of_the_mass_matrix_is_the_batchs_and_is_checked():
    chain = CHAINS["8 links"]
    q = _states(chain, 3)[0]
    batch = ex.mass_matrix(chain, q=q)
    for k in range(3):
        assert np.array_equal(ex.mass_matrix(chain, q=q[k]), batch[k])
    assert np.array_equal(ex.mass_matrix(chain, q=q[0].tolist()), batch[0])
    assert np.array_equal(ex.mass_matrix(chain, q=q[0].astype(np.float32)),
                          ex.mass_matrix(chain, q=q[0].astype(np.float32)[None])[0])
    nan = q[0].copy()
    nan[2] = np.nan
    for bad, error, message in ((q[0][:-1], ex.ArgumentError, "q"),
                                (nan, ex.ArgumentError, r"q is not finite at index \(2,\)"),
                                (q[0].astype(complex), ex.ArgumentTypeError, "q")):
        with pytest.raises(error, match=message):
            ex.mass_matrix(chain, q=bad)
    for threads in (0, True):
        with pytest.raises((ex.ArgumentError, TypeError), match="threads"):
            ex.mass_matrix(chain, q=q[0], threads=threads)


def test_one_state_of_forward_dynamics_is_checked_and_diagnosed():
    regular, thin = examples.article(0.003), examples.article()
    q, qd, qdd = _states(regular, 3)
    Q = ex.inverse_dynamics(regular, q=q, qd=qd, qdd=qdd)
    for k in range(3):
        one = ex.forward_dynamics(regular, q=q[k], qd=qd[k], Q=Q[k])
        assert one.shape == (regular.dof,)
        assert np.array_equal(ex.forward_dynamics(regular, q=q[k].tolist(), qd=qd[k], Q=Q[k]),
                              one)
        assert np.abs(one - qdd[k]).max() <= 1e-6 * np.abs(qdd[k]).max()
    nan = qd[0].copy()
    nan[1] = np.inf
    for args, error, message in (((q[0][:-1], qd[0], Q[0]), ex.ArgumentError, "q"),
                                 ((q[0], nan, Q[0]), ex.ArgumentError,
                                  r"qd is not finite at index \(1,\)")):
        with pytest.raises(error, match=message):
            ex.forward_dynamics(regular, q=args[0], qd=args[1], Q=args[2])
    with pytest.raises(ex.SingularConfigurationError, match="null direction .* axial inertia"):
        ex.forward_dynamics(thin, q=q[0], qd=qd[0], Q=Q[0])  # thin links: M singular
