"""The two-node thermal model's walk, compiled: the recursion over a cycle's samples.

`exolink.actuators.thermal.ThermalModel.cycle_rise` prepares the modal decays and
gains of the samples and calls `walk_rise_kernel` for every row (design, part) and
motor at once; the kernel holds two modal states per row and motor, no (S, ..., 2)
temporaries. Kept apart from `exolink.actuators.thermal` so that the command line's
parser, which reads that module's defaults, does not load numba.
"""

from __future__ import annotations

from ..jit import jit

__all__ = ["walk_rise_kernel"]


@jit
def walk_rise_kernel(P, decay, gain, v, rest, sum_top, sum_bottom, free, out):
    """The winding's rise over the ambient in the last cycle of a walk, into ``out``.

    Per row ``l`` and motor ``m``: the modal states ``z`` (2,) from zero (ambient)
    through one cycle, ``z_{i+1} = decay_i z_i + gain_i u_i`` with the mean losses
    ``u_i = (P_i + P_{i+1}) / 2`` of each sample interval; the state at the start of the
    last cycle, ``start = rest z_end sum_top / sum_bottom`` (the geometric sum of the
    earlier cycles' ends, each decayed through the idle rest); then the rise
    ``sum(v (z_i + free_i start))`` at every sample.

    Parameters
    ----------
    P : ndarray, shape (L, S, M)
        Copper losses at the samples [W]; C-contiguous, as every array here.
    decay, gain : ndarray, shape (S-1, M, 2)
        One sample interval's modal decay ``exp(lam h)`` [-] and the modal response to
        unit losses held over it ``beta expm1(lam h) / lam`` [K/W].
    v : ndarray, shape (M, 2)
        The winding's row of the modal matrix [-].
    rest : ndarray, shape (M, 2)
        The modal decay through the idle rest after the last sample [-].
    sum_top, sum_bottom : ndarray, shape (M, 2)
        ``1 - r^(n-1)`` and ``1 - r`` with ``r`` the decay over a period, ``n`` the
        cycle returned [-].
    free : ndarray, shape (S, M, 2)
        The modal decay from the cycle's start to each sample [-].
    out : ndarray, shape (L, S, M)
        The rises [K].
    """
    L, S, M = P.shape
    for row in range(L):
        for m in range(M):
            z0 = z1 = 0.0
            for i in range(S - 1):
                u = 0.5 * (P[row, i + 1, m] + P[row, i, m])
                z0 = decay[i, m, 0] * z0 + gain[i, m, 0] * u
                z1 = decay[i, m, 1] * z1 + gain[i, m, 1] * u
            start0 = rest[m, 0] * z0 * sum_top[m, 0] / sum_bottom[m, 0]
            start1 = rest[m, 1] * z1 * sum_top[m, 1] / sum_bottom[m, 1]
            z0 = z1 = 0.0
            out[row, 0, m] = (v[m, 0] * (0.0 + free[0, m, 0] * start0)
                              + v[m, 1] * (0.0 + free[0, m, 1] * start1))
            for i in range(S - 1):
                u = 0.5 * (P[row, i + 1, m] + P[row, i, m])
                z0 = decay[i, m, 0] * z0 + gain[i, m, 0] * u
                z1 = decay[i, m, 1] * z1 + gain[i, m, 1] * u
                out[row, i + 1, m] = (v[m, 0] * (z0 + free[i + 1, m, 0] * start0)
                                      + v[m, 1] * (z1 + free[i + 1, m, 1] * start1))
