"""The compiled kernels (numba) against the numpy reference kernels, and the dispatch.

The numpy kernels are the reference (checked against Pinocchio elsewhere); here every
public function runs both ways on seeded random states of several chains, variants
included, and must agree to 1e-12 relative. The forward kernel is checked against the
reference inverse dynamics it must undo.
"""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

import exolink as ex
from exolink import Chain, Link, examples, reference
from exolink.article import article_chain
from exolink.backend import backend

pytest.importorskip("numba")
compiled = pytest.importorskip("exolink.compiled")

RTOL = 1e-12


CHAINS = {
    "article": examples.article(),
    "article J": examples.article(0.003),
    "sagittal": examples.sagittal(),
    "fixed_xi": examples.fixed_length(g=3.7),
    "attachments": examples.attachments(),
    "one link": Chain((Link(examples.shin(), examples.thigh()),)),
    "8 links": examples.long(8),
    "16 links": examples.long(16, 0.001),
}
_long = examples.long


def _states(chain, shape, seed):
    rng = np.random.default_rng(seed)
    size = tuple(shape) + (chain.dof,)
    q = rng.uniform(-3.0, 3.0, size)
    for k, name in enumerate(chain.coordinates):
        if name.startswith("xi_"):
            q[..., k] = rng.uniform(0.0, 0.2, size[:-1])
    return q, rng.normal(size=size) * 2.0, rng.normal(size=size) * 5.0


def _close(a, b, rtol=RTOL):
    assert a.shape == b.shape
    scale = np.abs(b).max()
    assert scale > 0
    assert np.abs(a - b).max() <= rtol * scale


def _both(f, chain, **kw):
    return f(chain, **kw, jit=True), f(chain, **kw, jit=False)


@pytest.mark.parametrize("name", CHAINS)
@pytest.mark.parametrize("shape", [(), (1,), (37,), (3, 5)])
def test_inverse_dynamics_and_forces_match_the_reference(name, shape):
    chain = CHAINS[name]
    q, qd, qdd = _states(chain, shape, seed=len(name) + len(shape))
    _close(*_both(ex.inverse_dynamics, chain, q=q, qd=qd, qdd=qdd))
    _close(*_both(ex.bias_forces, chain, q=q, qd=qd))
    _close(*_both(ex.gravity_forces, chain, q=q))
    _close(*_both(ex.mass_matrix, chain, q=q))


@pytest.mark.parametrize("name", ["article", "attachments", "16 links"])
def test_inputs_that_need_conversion(name):
    chain = CHAINS[name]
    q, qd, qdd = _states(chain, (6,), seed=3)
    cases = [
        dict(q=q, qd=qd[0], qdd=qdd[:1]),  # broadcast
        dict(q=q.tolist(), qd=qd.tolist(), qdd=qdd.tolist()),  # lists
        dict(q=q.astype(np.float32), qd=qd, qdd=qdd),  # another dtype
        dict(q=np.asfortranarray(q), qd=qd[::-1], qdd=qdd),  # other layouts
        dict(q=q[:, None], qd=qd[:, None], qdd=qdd[:, None]),  # more leading axes
    ]
    for kw in cases:
        _close(*_both(ex.inverse_dynamics, chain, **kw))
        _close(*_both(ex.mass_matrix, chain, q=kw["q"]))
    if name == "16 links":  # regular: forward dynamics on the same conversions
        Q = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd)
        plain, first = compiled.forward_dynamics(chain, q, qd, Q, 1e-12)
        assert first == -1
        frozen = np.broadcast_to(Q, Q.shape)  # read-only
        for args in [(q.tolist(), qd, frozen), (np.asfortranarray(q), qd, Q),
                     (q[:, None], qd[:, None], frozen[:, None])]:
            got, first = compiled.forward_dynamics(chain, *args, 1e-12)
            assert first == -1
            _close(got.reshape(plain.shape), plain)
        got, first = compiled.forward_dynamics(chain, q[2], qd[2], Q[2], 1e-12)
        assert first == -1  # the per-sample kernel: to within M's conditioning
        _close(got, plain[2], rtol=1e-14 * np.linalg.cond(ex.mass_matrix(chain, q=q[2])))


def test_angles_far_from_zero_and_on_the_quadrant_edges():
    chain = CHAINS["attachments"]
    q, qd, qdd = _states(chain, (40,), seed=5)
    angles = [k for k, c in enumerate(chain.coordinates) if not c.startswith("xi_")]
    edges = np.arange(-20, 20) * np.pi / 4
    q[:, angles] = edges[:, None] + np.linspace(-1e-9, 1e-9, len(angles))
    _close(*_both(ex.inverse_dynamics, chain, q=q, qd=qd, qdd=qdd))
    q[:, angles] = np.random.default_rng(6).uniform(-3e6, 3e6, (40, len(angles)))
    _close(*_both(ex.inverse_dynamics, chain, q=q, qd=qd, qdd=qdd))
    _close(*_both(ex.mass_matrix, chain, q=q))



def _kernel_mass_matrix(chain, q):
    """`compiled.crba_kernel` called directly on ``q`` (N, dof): M, shape (N, dof, dof)."""
    P = compiled.packed(chain.structure)
    out = np.full(q.size * chain.dof, np.nan)
    compiled.crba_kernel(P, np.ascontiguousarray(q).reshape(-1), out)
    return out.reshape(q.shape + (chain.dof,))


@pytest.mark.parametrize("name", ["article", "attachments", "fixed_xi", "sagittal", "8 links"])
def test_mass_matrix_lane_blocks(name):
    """Samples run in blocks of `LANES` lanes: every count around a block edge, each
    sample as in a batch of its own, the reference, an exactly symmetric C-ordered M."""
    from exolink.compiled.crba import LANES

    assert CHAINS[name].dof < compiled.LANES_BELOW_DOF
    chain = CHAINS[name]
    q, _, _ = _states(chain, (2 * LANES + 3,), seed=21)
    alone = np.stack([_kernel_mass_matrix(chain, q[k:k + 1])[0] for k in range(len(q))])
    _close(alone, ex.mass_matrix(chain, q=q, jit=False))
    for n in (1, 2, LANES - 1, LANES, LANES + 1, 2 * LANES + 3):
        M = ex.mass_matrix(chain, q=q[:n], jit=True)
        assert M.shape == (n, chain.dof, chain.dof) and M.flags.c_contiguous
        assert np.array_equal(M, M.transpose(0, 2, 1))
        _close(M, alone[:n], rtol=1e-15)


def test_mass_matrix_on_both_sides_of_the_lane_limit():
    """Below `LANES_BELOW_DOF` coordinates the lane kernel, from there on the serial one;
    either kernel is right for any chain."""
    for links in (16, 17):  # 46 and 50 coordinates
        chain = _long(links, 0.001)
        assert (chain.dof < compiled.LANES_BELOW_DOF) == (links == 16)
        q, _, _ = _states(chain, (35,), seed=links)
        jit, ref = _both(ex.mass_matrix, chain, q=q)
        _close(jit, ref)
        _close(_kernel_mass_matrix(chain, q), ref)
        serial = np.empty(q.size * chain.dof)
        compiled.crba_serial_kernel(compiled.packed(chain.structure), q.reshape(-1), serial)
        _close(serial.reshape(ref.shape), ref)


def test_mass_matrix_names_a_bad_entry_in_a_partial_block():
    chain = CHAINS["attachments"]
    q, _, _ = _states(chain, (37,), seed=4)
    q[35, 2] = np.inf  # in the last, partial block of lanes
    with pytest.raises(ValueError, match=r"q is not finite at index \(35, 2\)"):
        ex.mass_matrix(chain, q=q, jit=True)

def test_sincos_is_libm_to_rounding():
    rng = np.random.default_rng(7)
    x = np.concatenate([rng.uniform(-10, 10, 5000), rng.uniform(-1e5, 1e5, 5000),
                        np.arange(-400, 400) * np.pi / 2, [0.0, -0.0, 5e-324, 1e5, -2e8, 1e300]])
    cos, sin = np.empty_like(x), np.empty_like(x)
    compiled.sincos_into(x, cos, sin, x.size)
    assert np.abs(cos - np.cos(x)).max() <= 4.5e-16
    assert np.abs(sin - np.sin(x)).max() <= 4.5e-16
    x = np.array([np.nan, np.inf, -np.inf])
    compiled.sincos_into(x, cos, sin, 3)
    assert np.isnan(cos[:3]).all() and np.isnan(sin[:3]).all()


def test_a_batch_takes_the_lean_call_only_when_it_may_and_gives_the_same_numbers(monkeypatch):
    chain = CHAINS["attachments"]
    q, qd, qdd = _states(chain, (5, 13), seed=4)
    taken = []
    lean = compiled._batch

    def spy(*args):
        out = lean(*args)
        taken.append(out is not None)
        return out

    monkeypatch.setattr(compiled, "_batch", spy)
    frozen = q.copy()
    frozen.flags.writeable = False
    expected = ex.inverse_dynamics(chain, q=frozen, qd=qd, qdd=qdd)  # the general path
    assert taken == [False]
    for kw, lean_call in [(dict(q=q, qd=qd, qdd=qdd), True),
                          (dict(q=np.asfortranarray(q), qd=qd, qdd=qdd), False),
                          (dict(q=q, qd=np.repeat(qd, 2, -1)[..., ::2], qdd=qdd), False),
                          (dict(q=q, qd=qd.astype(np.float32).astype(np.float64), qdd=qdd), True),
                          (dict(q=q, qd=qd[0], qdd=qdd), False),  # broadcast
                          (dict(q=q, qd=qd.tolist(), qdd=qdd), False),
                          (dict(q=q.astype(np.float32), qd=qd, qdd=qdd), False),
                          (dict(q=q[:1, :1], qd=qd[:1, :1], qdd=qdd[:1, :1]), False)]:  # one
        taken.clear()
        got = ex.inverse_dynamics(chain, **kw)
        assert taken == [lean_call]
        if got.shape == expected.shape and kw["q"].dtype == np.float64:
            assert np.array_equal(got, ex.inverse_dynamics(chain, **{**kw, "q": frozen}))
    _close(ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd),
           ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, jit=False))
    bad = qdd.copy()
    bad[3, 12, 1] = np.inf
    taken.clear()
    with pytest.raises(ValueError, match=r"qdd is not finite at index \(3, 12, 1\)"):
        ex.inverse_dynamics(chain, q=q, qd=qd, qdd=bad)
    assert taken == [False]  # the kernel's status: the general path names the entry


def test_prefetch_emits_the_instructions_and_ignores_the_array_bounds():
    from numba import njit

    from exolink.compiled.common import prefetch

    @njit(fastmath=False)
    def touch(a, i):
        prefetch(a, i, False)  # a read into the second-level cache
        prefetch(a, i + 10**6, True)  # a write, far outside the array
        return a[0]

    a = np.full(4, 2.5)
    assert touch(a, -10**9) == 2.5  # an address outside the array: no fault
    asm = touch.inspect_asm(touch.signatures[0])
    ops = [line.split()[0] for line in asm.splitlines() if "prefetch" in line]
    assert "prefetcht1" in ops  # locality 2: the second-level cache
    assert "prefetchw" in ops or ops.count("prefetcht1") == 2  # prefetchw where supported


@pytest.mark.parametrize("name", ["article J", "attachments", "fixed_xi", "16 links"])
def test_forward_dynamics_undoes_the_reference_inverse_dynamics(name):
    chain = CHAINS[name]
    if name == "fixed_xi":  # thin sections: give the links axial inertia
        chain = chain.with_axial_inertia(0.004)
    q, qd, qdd = _states(chain, (25,), seed=11)
    Q = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, jit=False)
    M = ex.mass_matrix(chain, q=q, jit=False)
    h = ex.bias_forces(chain, q=q, qd=qd, jit=False)
    got, first = compiled.forward_dynamics(chain, q, qd, Q, 1e-12)
    assert first == -1
    # A backward-stable solve: a small residual, and qdd to within the conditioning of M.
    residual = np.einsum("...ij,...j->...i", M, got) - (Q - h)
    assert np.abs(residual).max() <= 1e-12 * np.abs(M).max() * np.abs(got).max()
    _close(got, qdd, rtol=max(1e-12, 1e-14 * np.linalg.cond(M).max()))
    one, first = compiled.forward_dynamics(chain, q[3], qd[3], Q[3], 1e-12)
    assert first == -1  # the per-sample kernel, the batch in lanes: to M's conditioning
    _close(one, got[3], rtol=max(1e-12, 1e-14 * np.linalg.cond(M).max()))


def test_forward_dynamics_flags_singular_samples():
    thin = article_chain()  # no axial inertia: M is singular (docs/conventions.md)
    q, qd, qdd = _states(thin, (4, 2), seed=2)
    Q = ex.inverse_dynamics(thin, q=q, qd=qd, qdd=qdd, jit=False)
    qdd_out, first = compiled.forward_dynamics(thin, q, qd, Q, 1e-12)
    assert first == 0 and qdd_out.shape == (4, 2, thin.dof) and np.isnan(qdd_out).all()
    mixed = article_chain(0.003)
    q2 = np.stack([q[0, 0], q[1, 0]])
    Q2 = ex.inverse_dynamics(mixed, q=q2, qd=qd[:2, 0], qdd=qdd[:2, 0])
    ok, first = compiled.forward_dynamics(mixed, q2, qd[:2, 0], Q2, 1e-12)
    assert first == -1 and np.isfinite(ok).all()
    # A threshold above every pivot ratio fails every sample.
    _, first = compiled.forward_dynamics(mixed, q2, qd[:2, 0], Q2, 1.0)
    assert first == 0


@pytest.mark.parametrize("jit", [True, False])
def test_bad_input_names_the_argument(jit):
    chain = CHAINS["article"]
    q, qd, qdd = _states(chain, (3,), seed=1)
    bad = qdd.copy()
    bad[1, 4] = np.nan
    with pytest.raises(ValueError, match=r"qdd is not finite at index \(1, 4\)"):
        ex.inverse_dynamics(chain, q=q, qd=qd, qdd=bad, jit=jit)
    with pytest.raises(ValueError, match=r"qd is not finite at index \(4,\)"):
        ex.bias_forces(chain, q=q[0], qd=np.where(np.arange(7) == 4, np.inf, qd[0]), jit=jit)
    with pytest.raises(ValueError, match=r"^q is not finite"):
        ex.mass_matrix(chain, q=np.full(7, np.nan), jit=jit)
    with pytest.raises(ValueError, match=r"q has shape \(3, 6\)"):
        ex.gravity_forces(chain, q=q[:, :6], jit=jit)
    if jit:
        Q = np.zeros_like(q)
        Q[2, 0] = -np.inf
        with pytest.raises(ValueError, match=r"Q is not finite at index \(2, 0\)"):
            compiled.forward_dynamics(chain, q, qd, Q, 1e-12)


def test_backend_follows_the_environment_on_each_call(monkeypatch):
    monkeypatch.setenv("EXOLINK_NO_JIT", "1")
    assert backend() is reference
    assert backend(True) is compiled
    monkeypatch.setenv("EXOLINK_NO_JIT", "0")
    assert backend() is compiled
    assert backend(False) is reference
    monkeypatch.delenv("EXOLINK_NO_JIT")
    assert backend() is compiled


def test_without_numba_jit_true_is_an_error():
    code = """
import sys
sys.modules["numba"] = None  # numba does not import
import numpy as np
import exolink as ex
from exolink import reference
from exolink.article import article_chain
from exolink.backend import backend
assert backend() is reference
try:
    backend(True)
except ImportError as e:
    assert "numba" in str(e)
else:
    raise AssertionError("no ImportError")
chain = article_chain()
q, qd, qdd = np.random.default_rng(0).normal(size=(3, 2, chain.dof))
st = chain.structure  # all coordinates free
assert np.array_equal(ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd),
                      reference.rnea(st, q, qd, qdd, chain.g))
"""
    env = {k: v for k, v in os.environ.items() if k != "EXOLINK_NO_JIT"}
    subprocess.run([sys.executable, "-c", code], check=True, env=env)


def _kernel_pair(chain, q, qd, Q, rtol=1e-12):
    P, _, g = compiled._args(chain)
    flat = [np.ascontiguousarray(a).reshape(-1) for a in (q, qd, Q)]
    outs = []
    for kernel in (compiled.forward_kernel, compiled.aba_kernel):
        out = np.empty(flat[0].size)
        outs.append((out.reshape(q.shape), kernel(P, *flat, g, rtol, out)))
    return outs


@pytest.mark.parametrize("name", ["article J", "attachments", "fixed_xi", "sagittal",
                                  "one link", "8 links", "16 links"])
def test_articulated_body_kernel_matches_mass_matrix_and_cholesky(name):
    chain = CHAINS[name]
    if name in ("fixed_xi", "sagittal", "one link", "8 links"):
        chain = chain.with_axial_inertia(0.004)
    q, qd, qdd = _states(chain, (9,), seed=17)
    Q = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, jit=False)
    (crba, first_crba), (aba, first_aba) = _kernel_pair(chain, q, qd, Q)
    assert first_crba == first_aba == -1
    M = ex.mass_matrix(chain, q=q, jit=False)
    h = ex.bias_forces(chain, q=q, qd=qd, jit=False)
    residual = np.einsum("...ij,...j->...i", M, aba) - (Q - h)
    assert np.abs(residual).max() <= 1e-11 * np.abs(M).max() * np.abs(aba).max()
    _close(aba, crba, rtol=max(1e-12, 1e-14 * np.linalg.cond(M).max()))


def test_articulated_body_kernel_flags_thin_links():
    thin = _long(12)  # spherical hinges and no axial inertia: singular everywhere
    q, qd, qdd = _states(thin, (3,), seed=4)
    Q = np.zeros_like(q)
    (crba, first_crba), (aba, first_aba) = _kernel_pair(thin, q, qd, Q)
    assert first_crba == first_aba == 0
    assert np.isnan(aba).all() and np.isnan(crba).all()
    regular = thin.with_axial_inertia(0.004)
    (_, first), (_, first_aba) = _kernel_pair(regular, q, qd, Q)
    assert first == first_aba == -1
    assert regular.dof >= compiled.ABA_FROM_DOF  # the per-sample choice for such a chain
    qdd_out, first = compiled.forward_dynamics(thin, q, qd, Q, 1e-12)
    assert first == 0 and np.isnan(qdd_out).all()
