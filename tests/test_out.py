"""``out=``: every batched call writes into a caller's array, checked, the same numbers.

On both back ends, for inverse dynamics, bias and gravity forces, the mass matrix,
forward dynamics and the base reaction (with loads and a moving base too): the result
is the caller's array itself, equal bit for bit to the call without ``out``, with one
thread and several (chunk edges inside the array); a bad ``out`` is refused naming
what is wrong, before anything is computed into it.
"""

from __future__ import annotations

import numpy as np
import pytest

import exolink as ex
from exolink import examples

CHAIN = examples.article(0.003)  # regular mass matrices, for forward dynamics
LOAD = ex.Load(1, 2, point=(0.0, 0.0, 0.05), force=(3.0, -2.0, 40.0))
BASE = ex.BaseMotion(angular_velocity=(0.3, -0.2, 0.5), acceleration=(1.0, 0.0, 2.0))
JIT = [False, True]


@pytest.fixture(autouse=True)
def _numba_for_jit(request):
    """Skip the compiled back end's cases where numba is not installed."""
    callspec = getattr(request.node, "callspec", None)
    if callspec is not None and callspec.params.get("jit") is True:
        pytest.importorskip("numba")


def _states(n):
    rng = np.random.default_rng(n)
    q = rng.uniform(0.3, 2.5, (n, CHAIN.dof))
    return q, rng.normal(size=q.shape), rng.normal(size=q.shape)


def _calls(q, qd, qdd):
    """(function, keyword arguments, result shape) of every batched call."""
    lead, dof = q.shape[:-1], CHAIN.dof
    yield ex.inverse_dynamics, dict(q=q, qd=qd, qdd=qdd), lead + (dof,)
    yield ex.bias_forces, dict(q=q, qd=qd), lead + (dof,)
    yield ex.gravity_forces, dict(q=q), lead + (dof,)
    yield ex.mass_matrix, dict(q=q), lead + (dof, dof)
    yield ex.forward_dynamics, dict(q=q, qd=qd, Q=qdd), lead + (dof,)
    yield ex.inverse_dynamics, dict(q=q, qd=qd, qdd=qdd, loads=[LOAD], base=BASE), lead + (dof,)
    yield ex.bias_forces, dict(q=q, qd=qd, loads=[LOAD], base=BASE), lead + (dof,)
    yield ex.forward_dynamics, dict(q=q, qd=qd, Q=qdd, loads=[LOAD]), lead + (dof,)
    yield ex.base_reaction, dict(q=q, qd=qd, qdd=qdd, base=BASE), lead + (6,)


@pytest.mark.parametrize("jit", JIT)
@pytest.mark.parametrize("n", [1, 33, 200])
def test_out_receives_the_numbers_of_a_call_without_it(jit, n):
    q, qd, qdd = _states(n)
    for f, kw, shape in _calls(q, qd, qdd):
        plain = f(CHAIN, **kw, jit=jit)
        out = np.full(shape, np.nan)
        assert f(CHAIN, **kw, jit=jit, out=out) is out, f.__name__
        assert np.array_equal(out, plain), f.__name__
        # one state: the single-state paths step aside for out (forward dynamics of one
        # state takes another kernel than a batch's, hence not plain[0])
        state = {k: v[0] if isinstance(v, np.ndarray) else v for k, v in kw.items()}
        one = np.full(shape[1:], np.nan)
        assert f(CHAIN, **state, jit=jit, out=one) is one
        assert np.array_equal(one, f(CHAIN, **state, jit=jit)), f.__name__


@pytest.mark.parametrize("threads", [2, 3])
def test_out_with_threads_on_both_sides_of_every_chunk_edge(threads):
    from exolink.compiled.packing import BLOCK
    from exolink.compiled.threads import plan

    n = 7 * BLOCK * threads + 5
    q, qd, qdd = _states(n)
    assert len(plan(n, threads)) > threads  # edges inside the array
    for f, kw, shape in list(_calls(q, qd, qdd))[:5]:
        plain = f(CHAIN, **kw)
        out = np.full(shape, np.nan)
        assert f(CHAIN, **kw, threads=threads, out=out) is out
        assert np.array_equal(out, plain), f.__name__


@pytest.mark.parametrize("jit", JIT)
def test_a_bad_out_is_refused_naming_what_is_wrong_and_left_alone(jit):
    q, qd, qdd = _states(5)
    frozen = np.zeros((5, 7))
    frozen.setflags(write=False)
    bad = {
        r"^out has shape \(4, 7\), the result's is \(5, 7\)$": np.zeros((4, 7)),
        r"^out has dtype float32, must be float64$": np.zeros((5, 7), np.float32),
        r"^out is not C-contiguous$": np.zeros((7, 5)).T,
        r"^out is read-only$": frozen,
    }
    for message, out in bad.items():
        before = out.copy()
        with pytest.raises(ex.ArgumentError, match=message):
            ex.inverse_dynamics(CHAIN, q=q, qd=qd, qdd=qdd, jit=jit, out=out)
        with pytest.raises(ex.ArgumentError, match=message):
            ex.forward_dynamics(CHAIN, q=q, qd=qd, Q=qdd, jit=jit, out=out)
        assert np.array_equal(out, before)
    with pytest.raises(ex.ArgumentError, match=r"^out has shape \(5, 7\), the result's is "
                                               r"\(5, 7, 7\)$"):
        ex.mass_matrix(CHAIN, q=q, jit=jit, out=np.zeros((5, 7)))
    with pytest.raises(TypeError, match="^out must be a numpy array"):
        ex.gravity_forces(CHAIN, q=q, jit=jit, out=[[0.0] * 7] * 5)


def test_an_out_that_overlaps_an_input_is_refused():
    q, qd, qdd = _states(40)
    with pytest.raises(ex.ArgumentError, match="^out shares memory with qd$"):
        ex.inverse_dynamics(CHAIN, q=q, qd=qd, qdd=qdd, out=qd)
    with pytest.raises(ex.ArgumentError, match="^out shares memory with q$"):
        ex.bias_forces(CHAIN, q=q, qd=qd, out=q)
    with pytest.raises(ex.ArgumentError, match="^out shares memory with qdd$"):
        ex.base_reaction(CHAIN, q=q, qd=qd, qdd=qdd, loads=[LOAD],
                         out=qdd.reshape(-1)[:240].reshape(40, 6))
    with pytest.raises(ex.ArgumentError, match="^out shares memory with q$"):
        ex.mass_matrix(CHAIN, q=q[:5], out=q.reshape(-1)[:245].reshape(5, 7, 7))
