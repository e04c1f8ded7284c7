"""``threads=`` with external loads and a moving base (issue 18 item 5).

Each thread's chunk of samples reads its own samples of the loads and the base
(`exolink.loads.Prepared.chunk`), so that threads give the numbers of one thread bit for
bit: checked across the edges of a lane block (`BLOCK`, 64 samples) and of a chunk
(`exolink.compiled.threads.plan`), with loads and bases of one value for all or of fewer
sample axes than the state, converted inputs, ``out=``, a result that overflows in one
chunk and refused thread counts; and against the numpy reference (1e-12 relative).
"""

from __future__ import annotations

import numpy as np
import pytest

import exolink as ex
from exolink import examples

pytest.importorskip("numba")
compiled = pytest.importorskip("exolink.compiled")
from exolink.compiled.packing import BLOCK  # noqa: E402
from exolink.compiled.threads import plan  # noqa: E402

RTOL = 1e-12
CHAIN = examples.article()
SIZES = [1, BLOCK - 1, BLOCK, BLOCK + 1, 1000]
CALLS = {  # name: (function, the state arguments it takes)
    "inverse_dynamics": (ex.inverse_dynamics, ("q", "qd", "qdd")),
    "bias_forces": (ex.bias_forces, ("q", "qd")),
    "base_reaction": (ex.base_reaction, ("q", "qd", "qdd")),
}


def _states(lead, seed, chain=CHAIN):
    rng = np.random.default_rng(seed)
    shape = tuple(lead) + (chain.dof,)
    q = rng.uniform(-2.5, 2.5, shape)
    for k, name in enumerate(chain.coordinates):
        if name.startswith("xi_"):
            q[..., k] = rng.uniform(0.0, 0.2, lead)
    return {"q": q, "qd": 2.0 * rng.normal(size=shape), "qdd": 5.0 * rng.normal(size=shape)}


def _rotations(rng, lead):
    turns = np.linalg.qr(rng.normal(size=tuple(lead) + (3, 3)))[0]
    return turns * np.sign(np.linalg.det(turns))[..., None, None]  # proper rotations


def _moving(lead, seed):
    """Two loads (a world point per sample on link 1, a link point with a moment per
    sample on link 2) and a base whose every field has a value per sample."""
    rng = np.random.default_rng(seed)

    def per(scale=1.0):
        return scale * rng.normal(size=tuple(lead) + (3,))

    base = ex.BaseMotion(position=per(), rotation=_rotations(rng, lead), velocity=per(),
                         angular_velocity=per(), acceleration=per(4.0),
                         angular_acceleration=per(4.0))
    loads = [ex.Load(1, 1, world_point=per(0.3), force=per(50.0)),
             ex.Load(2, 2, point=(0.01, 0.02, 0.05), force=(3.0, -2.0, 40.0),
                     moment=per(5.0))]
    return loads, base


def _run(name, state, loads, base, **kw):
    f, args = CALLS[name]
    return f(CHAIN, **{a: state[a] for a in args}, loads=loads, base=base, **kw)


def _close(a, b):
    assert a.shape == b.shape
    assert np.abs(a - b).max() <= RTOL * np.abs(b).max()


@pytest.mark.parametrize("n", SIZES)
@pytest.mark.parametrize("name", CALLS)
def test_threads_give_the_numbers_of_one_thread_with_loads_and_a_moving_base(name, n):
    state = _states((n,), seed=n)
    loads, base = _moving((n,), seed=n + 1)
    one = _run(name, state, loads, base)
    _close(one, _run(name, state, loads, base, jit=False))
    for threads in (2, 3):
        assert np.array_equal(_run(name, state, loads, base, threads=threads), one)
        out = np.full(one.shape, np.nan)
        assert _run(name, state, loads, base, threads=threads, out=out) is out
        assert np.array_equal(out, one)
    # the sizes sit on both sides of a block's edge and of a chunk's: one chunk up to a
    # block; beyond, a chunk of whole blocks and a last one of the rest (one sample at 65)
    chunks = plan(n, 2)
    assert len(chunks) == 1 if n <= BLOCK else len(chunks) > 1 and chunks[-1][1] - chunks[-1][
        0] == (n - 1) % BLOCK + 1


def test_the_chunks_run_in_threads_each_on_its_own_samples(monkeypatch):
    """threads=2 cuts the batch into chunks that cover it (not one call of the whole,
    as before): each chunk gets the base's and the loads' values of its own samples."""
    from exolink.compiled import threads as threads_module

    seen = []

    def spy(threads, call, n):
        seen.append((threads, plan(n, threads)))
        return threads_module.in_threads(threads, call, n)

    monkeypatch.setattr(compiled, "in_threads", spy)
    n = 1000
    state = _states((n,), seed=3)
    loads, base = _moving((n,), seed=4)
    many = _run("base_reaction", state, loads, base, threads=2)
    assert seen[0][0] == 2 and len(seen[0][1]) > 2
    # the last chunk alone: its samples taken out of the batch give its rows
    first = seen[0][1][-1][0]
    part = {k: v[first:] for k, v in state.items()}
    part_loads, part_base = _moving((n,), seed=4)
    part_loads = [ex.Load(1, 1, world_point=part_loads[0].world_point[first:],
                          force=part_loads[0].force[first:]),
                  ex.Load(2, 2, point=(0.01, 0.02, 0.05), force=(3.0, -2.0, 40.0),
                          moment=part_loads[1].moment[first:])]
    part_base = ex.BaseMotion(**{k: getattr(part_base, k)[first:] for k in (
        "position", "rotation", "velocity", "angular_velocity", "acceleration",
        "angular_acceleration")})
    assert np.array_equal(_run("base_reaction", part, part_loads, part_base), many[first:])


def test_a_chunk_is_the_staging_of_its_samples():
    """`Prepared.chunk`: the base's per-sample fields cut to the samples, one value for
    all kept; the loads' addresses moved on by the first sample's values (3 floats of 8
    bytes per sample), steps and joints unchanged; the whole batch: the staging itself."""
    from exolink.loads import prepare

    n = 300
    loads, _ = _moving((n,), seed=5)
    base = ex.BaseMotion(rotation=_rotations(np.random.default_rng(6), (n,)),
                         acceleration=(0.0, 0.0, 1.0))
    prep = prepare(CHAIN, (n,), loads, base)
    whole = prep.chunk(0, n)
    assert whole[0] is prep.base and whole[1] is prep.addresses
    (R, *vectors), table = prep.chunk(128, 192)
    assert np.array_equal(R, base.rotation[128:192].reshape(-1))
    assert all(v is w for v, w in zip(vectors, prep.base[1:], strict=True))  # one for all
    moved = prep.addresses.copy()
    moved[:, 2::2] += 128 * 8 * prep.addresses[:, 3::2]
    assert np.array_equal(table, moved)
    assert list(prep.addresses[:, 3::2].ravel()) == [3, 0, 3, 0, 3, 0]  # per sample or not


def test_loads_and_bases_of_fewer_samples_than_the_state_in_chunks():
    """Loads of one value for all, a base of one sample, fields of fewer sample axes
    than the state, and loads with more samples than the state: broadcast, then shared
    by the threads as one thread computes them."""
    rng = np.random.default_rng(8)
    state = _states((3, 250), seed=9)
    one_value = [ex.Load(1, 1, world_point=(0.1, 0.0, 0.4), force=(20.0, 5.0, 600.0)),
                 ex.Load(2, 2, point=(0.02, 0.0, 0.1), force=(10.0, -5.0, 30.0),
                         moment=(0.0, 1.0, 0.0))]
    one_sample = ex.BaseMotion(rotation=_rotations(rng, ()), angular_velocity=(0.3, -0.2, 0.5),
                               acceleration=(1.0, 0.0, 2.0))
    fewer_axes = [ex.Load(1, 1, world_point=0.3 * rng.normal(size=(250, 3)),
                          force=50.0 * rng.normal(size=(250, 3))), one_value[1]]
    base_axes = ex.BaseMotion(rotation=_rotations(rng, (3, 1)),
                              angular_acceleration=rng.normal(size=(250, 3)))
    wide = _states((), seed=10)  # one state, loads of 400 samples: the result has 400
    many_loads, many_base = _moving((400,), seed=11)
    for state_, loads, base in ((state, one_value, one_sample), (state, one_value, None),
                                (state, fewer_axes, base_axes), (state, [], base_axes),
                                (wide, many_loads, one_sample), (wide, many_loads, many_base)):
        for name in CALLS:
            one = _run(name, state_, loads, base)
            assert one.shape[:-1] == ((400,) if state_ is wide else (3, 250))
            _close(one, _run(name, state_, loads, base, jit=False))
            for threads in (2, 3):
                assert np.array_equal(_run(name, state_, loads, base, threads=threads), one)


def test_converted_inputs_in_chunks_give_the_numbers_of_one_thread():
    """float32, Fortran-ordered, strided and read-only states and load fields: converted
    (in the threads, for the states) to the numbers of one thread."""
    n = 700
    state = _states((n,), seed=12)
    loads, base = _moving((n,), seed=13)
    frozen = state["qd"].copy()
    frozen.setflags(write=False)
    wide = np.repeat(state["qdd"], 2, axis=0)[::2]  # every other row of a larger array
    converted = {"q": state["q"].astype(np.float32), "qd": frozen, "qdd": wide}
    fortran = {"q": np.asfortranarray(state["q"]), "qd": state["qd"].astype(np.float32),
               "qdd": state["qdd"].astype(np.int32)}
    loads32 = [ex.Load(1, 1, world_point=loads[0].world_point.astype(np.float32),
                       force=np.asfortranarray(loads[0].force)), loads[1]]
    for s in (converted, fortran):
        for name in CALLS:
            one = _run(name, s, loads32, base)
            as_float = {k: np.asarray(v, dtype=float) for k, v in s.items()}
            assert np.array_equal(_run(name, as_float, loads32, base), one)
            _close(one, _run(name, s, loads32, base, jit=False))
            for threads in (2, 3):
                assert np.array_equal(_run(name, s, loads32, base, threads=threads), one)


def test_a_bad_entry_in_one_chunk_is_named_as_in_one_thread():
    n = 6 * BLOCK + 5
    state = _states((n,), seed=14)
    loads, base = _moving((n,), seed=15)
    later = plan(n, 2)[1][0] + 3  # a sample of the second chunk
    for key, threads in (("q", 2), ("qd", 3)):
        bad = dict(state)
        bad[key] = state[key].astype(np.float32)
        bad[key][later, 4] = np.nan
        f = rf"^{key} is not finite at index \({later}, 4\) \(\w+\)"
        for name in ("inverse_dynamics", "base_reaction"):
            for t in (1, threads):
                with pytest.raises(ex.ArgumentError, match=f):
                    _run(name, bad, loads, base, threads=t)
    # a load too large for float64 in one chunk: the forces overflow there, named alike
    huge, far = loads[0].force.copy(), loads[0].world_point.copy()
    huge[later], far[later] = (0.0, 0.0, 1e305), (1e6, 1e6, 0.0)  # a moment of 1e311 N*m
    big = [ex.Load(1, 1, world_point=far, force=huge), loads[1]]
    messages = set()
    for t in (1, 2, 3):
        with pytest.raises(ex.ResultOverflowError,
                           match=rf"^the forces overflow at sample \({later},\)") as caught:
            _run("inverse_dynamics", state, big, base, threads=t)
        messages.add(str(caught.value))
    assert len(messages) == 1
    # a non-finite load is refused when it is made, before any thread
    huge[later, 2] = np.inf
    with pytest.raises(ex.LoadError, match=rf"force\[{later}, 2\] = inf N \(must be finite\)"):
        ex.Load(1, 1, world_point=far, force=huge)


@pytest.mark.parametrize("bad", [0, -1, 1.5, True, "2"])
@pytest.mark.parametrize("jit", [True, False])
def test_thread_counts_are_refused_with_loads_as_without(bad, jit):
    state = _states((2 * BLOCK,), seed=16)
    loads, base = _moving((2 * BLOCK,), seed=17)
    with pytest.raises((ex.ArgumentError, TypeError), match="threads") as plain:
        ex.inverse_dynamics(CHAIN, **state, threads=bad, jit=jit)
    for name in CALLS:
        for kw in (dict(loads=loads, base=base), dict(loads=loads, base=None),
                   dict(loads=None, base=base)):
            with pytest.raises(type(plain.value)) as caught:
                _run(name, state, **kw, threads=bad, jit=jit)
            assert str(caught.value) == str(plain.value)


@pytest.mark.parametrize("n", [BLOCK + 1, 1000])
def test_forward_dynamics_with_loads_shares_both_steps_in_threads(n, monkeypatch):
    """Forward dynamics with loads and a base: the loads' bias forces and the solve both
    run in chunks (a spy counts the two shared calls), the numbers of one thread bit for
    bit, and those of the numpy reference (a chain with axial inertia: a regular M)."""
    from exolink.article import article_chain
    from exolink.compiled import threads as threads_module

    chain = article_chain(5e-3)
    state = _states((n,), seed=18, chain=chain)
    loads, base = _moving((n,), seed=19)

    def forward(**kw):
        return ex.forward_dynamics(chain, q=state["q"], qd=state["qd"], Q=state["qdd"],
                                   loads=loads, base=base, **kw)

    one = forward()
    reference = forward(jit=False)
    assert np.abs(one - reference).max() <= 1e-9 * np.abs(reference).max()
    shared = []

    def spy(threads, call, n):
        shared.append(len(plan(n, threads)))
        return threads_module.in_threads(threads, call, n)

    monkeypatch.setattr(compiled, "in_threads", spy)
    for threads in (2, 3):
        shared.clear()
        assert np.array_equal(forward(threads=threads), one)
        assert len(shared) == 2 and min(shared) > 1  # h, then the solve, each in chunks
    with pytest.raises(ex.ArgumentError, match="threads"):
        forward(threads=0)
