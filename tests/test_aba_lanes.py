"""The lane articulated-body kernel against the per-sample kernels and the numpy reference.

`aba_lanes_kernel` runs blocks of `LANES` samples, a last partial block on its samples'
lanes rounded up to 4; these tests cross the block edges (batch sizes 1, lanes - 1,
lanes, lanes + 1, last blocks of 3, 4 and 5 samples) on every chain variant,
check the singularity test sample by sample against `aba_kernel` in a batch that mixes
singular and regular samples, and hold a sample alone in the kernel to its row of a
batch bit for bit (a lane's numbers do not depend on the lane count).
"""

from __future__ import annotations

import numpy as np
import pytest

import exolink as ex
from exolink import Chain, Link, examples

pytest.importorskip("numba")
compiled = pytest.importorskip("exolink.compiled")
from exolink.compiled.crba import LANES  # noqa: E402

CHAINS = {
    "article J": examples.article(0.003),
    "sagittal": examples.sagittal().with_axial_inertia(0.004),
    "fixed_xi": examples.fixed_length(g=3.7).with_axial_inertia(0.004),
    "attachments": examples.attachments(),
    "one link": Chain((Link(examples.shin(), examples.thigh()),)).with_axial_inertia(0.004),
    "3 links mixed": examples.long(3, 0.003),
    "8 links": examples.long(8, 0.003, mixed=False),
}
SIZES = [1, 2, LANES - 1, LANES, LANES + 1, LANES + 5, 2 * LANES + 3, 2 * LANES + 4]


def _states(chain, n, seed):
    rng = np.random.default_rng(seed)
    q = rng.uniform(-3.0, 3.0, (n, chain.dof))
    for k, name in enumerate(chain.coordinates):
        if name.startswith("xi_"):
            q[:, k] = rng.uniform(0.0, 0.2, n)
    return q, rng.normal(size=q.shape) * 2.0, rng.normal(size=q.shape) * 5.0


def _run(kernel, chain, q, qd, Q, rtol=1e-12):
    P, _, g = compiled._args(chain)
    out = np.full(q.size, -7.0)
    first = kernel(P, *(np.ascontiguousarray(a).reshape(-1) for a in (q, qd, Q)), g, rtol,
                   out)
    return out.reshape(q.shape), first


@pytest.mark.parametrize("name", CHAINS)
@pytest.mark.parametrize("n", SIZES)
def test_lanes_match_the_reference_across_block_edges(name, n):
    chain = CHAINS[name]
    q, qd, qdd = _states(chain, n, seed=n + len(name))
    Q = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, jit=False)
    got, first = _run(compiled.aba_lanes_kernel, chain, q, qd, Q)
    assert first == -1
    ref = ex.forward_dynamics(chain, q=q, qd=qd, Q=Q, jit=False)
    M = ex.mass_matrix(chain, q=q, jit=False)
    rtol = max(1e-12, 1e-14 * np.linalg.cond(M).max())  # through M's conditioning
    assert np.abs(got - ref).max() <= rtol * np.abs(ref).max()
    assert np.abs(got - qdd).max() <= rtol * np.abs(qdd).max()
    per_sample, _ = _run(compiled.aba_kernel, chain, q, qd, Q)
    assert np.abs(got - per_sample).max() <= rtol * np.abs(per_sample).max()
    # each sample alone gives its row of the batch, bit for bit (lanes are independent)
    for i in sorted({0, n // 2, n - 1}):
        alone, _ = _run(compiled.aba_lanes_kernel, chain, q[i:i + 1], qd[i:i + 1], Q[i:i + 1])
        assert np.array_equal(alone[0], got[i])
        one, first = compiled.forward_dynamics(chain, q[i], qd[i], Q[i], 1e-12)
        assert first == -1  # a single state: the per-sample kernels
        assert np.abs(one - got[i]).max() <= rtol * np.abs(got[i]).max()


def test_singular_lanes_are_those_of_the_per_sample_kernel():
    chain = examples.long(4, 1e-4, mixed=False)
    q, qd, qdd = _states(chain, 2 * LANES + 5, seed=9)
    q[::7, 4] = 0.0  # spherical hinges at gimbal lock: nearly singular samples
    Q = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, jit=False)
    checked = 0
    for rtol in (1e-9, 1e-7, 1e-5, 1e-3):
        alone = [_run(compiled.aba_kernel, chain, q[i:i + 1], qd[i:i + 1], Q[i:i + 1], rtol)
                 for i in range(len(q))]
        singular = np.array([f == 0 for _, f in alone])
        got, first = _run(compiled.aba_lanes_kernel, chain, q, qd, Q, rtol)
        assert np.array_equal(np.isnan(got).all(axis=1), singular)
        assert not np.isnan(got[~singular]).any()
        assert first == (int(np.argmax(singular)) if singular.any() else -1)
        checked += 0 < singular.sum() < len(q)
    assert checked  # some threshold gave a batch of both kinds


def test_lanes_report_bad_input_and_sizes():
    chain = CHAINS["article J"]
    q, qd, qdd = _states(chain, LANES + 3, seed=2)
    Q = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd)
    for k, name in enumerate(("q", "qd", "Q")):
        bad = [a.copy() for a in (q, qd, Q)]
        bad[k][LANES + 1, 3] = np.nan  # in the second, partial block
        _, first = _run(compiled.aba_lanes_kernel, chain, *bad)
        assert first == -1 - compiled.packing.NOT_FINITE
        with pytest.raises(ex.ArgumentError, match=rf"{name} is not finite at index "
                                                   rf"\({LANES + 1}, 3\)"):
            ex.forward_dynamics(chain, q=bad[0], qd=bad[1], Q=bad[2])
    P, _, g = compiled._args(chain)
    out = np.empty(q.size)
    assert compiled.aba_lanes_kernel(P, q.reshape(-1)[:-1], qd.reshape(-1), Q.reshape(-1), g,
                                     1e-12, out) == -1 - compiled.packing.SIZES
