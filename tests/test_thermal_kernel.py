"""The compiled walk of the two-node thermal model (`ThermalModel.cycle_rise`).

Held to the numpy recursion it replaced (kept here as the reference) at 1e-12, and to
two independent results: the steady rise ``(R_wh + R_ha) P`` of constant losses after a
long walk, and the first cycle from ambient by the matrix exponential of the 2x2 system.
"""

import numpy as np
import pytest
from scipy.linalg import expm

from exolink.actuators.thermal import ThermalModel

# three motors: maxon EC 45 flat, FAULHABER 3274 G 048 BP4, a small one [K/W, K/W, s, s]
MOTORS = np.array([[8.28, 1.57, 28.8, 78.3], [1.1, 7.9, 22.0, 1100.0], [4.0, 12.0, 6.5, 400.0]])


def _model():
    return ThermalModel(*MOTORS.T.copy())


def _numpy_cycle_rise(model, t, power, period, cycles):
    """The recursion of `cycle_rise` before it was compiled, verbatim: samples first."""
    m = np.broadcast_shapes(np.shape(model.r_wh))
    lead = power.shape[:-2] if power.ndim > 2 else ()
    P = np.moveaxis(np.broadcast_to(power, lead + t.shape + m), -2, 0)
    lam, v, beta = model._modes()
    h = np.diff(t)[:, None, None]
    decay = np.exp(lam[None] * h)
    gain = beta[None] * np.expm1(lam[None] * h) / lam[None]
    u = 0.5 * (P[1:] + P[:-1])[..., None]
    z = np.zeros(P.shape + (2,))
    for i in range(t.size - 1):
        z[i + 1] = decay[i] * z[i] + gain[i] * u[i]
    end = np.exp(lam * (period - t[-1] + t[0])) * z[-1]
    ratio = np.exp(lam * period)
    start = end * (1 - ratio ** (cycles - 1)) / (1 - ratio)
    since = (t - t[0]).reshape(t.shape + (1,) * (len(lead) + 2))
    free = np.exp(lam * since) * start[None]
    return np.moveaxis(np.sum(v * (z + free), axis=-1), 0, -2)


@pytest.mark.parametrize("cycles", [1, 2, 7, 5000])
@pytest.mark.parametrize("lead", [(), (5,), (2, 3)])
def test_the_compiled_walk_equals_the_numpy_recursion(cycles, lead):
    rng = np.random.default_rng(cycles + len(lead))
    t = np.cumsum(np.r_[0.0, rng.uniform(0.001, 0.004, 360)])         # uneven samples [s]
    power = rng.uniform(0.0, 30.0, lead + (t.size, 3)) ** 2             # [W]
    period = t[-1] + 0.3                                                 # an idle rest
    got = _model().cycle_rise(t, power, period, cycles)
    want = _numpy_cycle_rise(_model(), t, power, period, cycles)
    assert got.shape == want.shape == lead + (t.size, 3)
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12 * np.abs(want).max())


def test_losses_broadcast_over_the_motors_as_before():
    """Losses of shape (..., S, 1) serve every motor, as the numpy recursion took them."""
    t = np.linspace(0.0, 0.72, 73)
    power = (1 + np.sin(2 * np.pi * t / 0.72))[None, :, None] * np.array([3.0, 5.0])[:, None, None]
    got = _model().cycle_rise(t, power, 0.9, 40)
    np.testing.assert_allclose(got, _numpy_cycle_rise(_model(), t, power, 0.9, 40),
                               rtol=1e-12, atol=1e-12 * np.abs(got).max())
    assert got.shape == (2, 73, 3)


def test_a_long_walk_at_constant_losses_reaches_the_steady_rise_at_every_sample():
    """Constant losses with no idle rest: after 10^6 s (1000x the slowest time constant)
    the winding sits at ``(R_wh + R_ha) P`` throughout the cycle."""
    t = np.linspace(0.0, 1.0, 101)
    P = np.array([[2.0, 10.0, 0.5], [7.0, 1.0, 3.0]])                 # (designs, motors) [W]
    power = np.broadcast_to(P[:, None, :], (2, t.size, 3))
    rise = _model().cycle_rise(t, power, period=1.0, cycles=1_000_000)
    steady = (MOTORS[:, 0] + MOTORS[:, 1]) * P                          # [K]
    np.testing.assert_allclose(rise, np.broadcast_to(steady[:, None, :], rise.shape), rtol=1e-9)


def test_the_first_cycle_of_a_loss_step_matches_the_matrix_exponential():
    """From ambient, losses P held from t = 0: ``x(t) = A^-1 (e^(A t) - I) b P`` with
    ``A`` the 2x2 system of each motor (scipy's expm, not the modes)."""
    t = np.linspace(0.0, 120.0, 241)
    P = np.array([4.0, 9.0, 1.5])
    rise = _model().cycle_rise(t, np.broadcast_to(P, (t.size, 3)), period=t[-1], cycles=1)
    for k, (r_wh, r_ha, tau_w, tau_m) in enumerate(MOTORS):
        c_w, c_h = tau_w / r_wh, tau_m / r_ha
        A = np.array([[-1 / (r_wh * c_w), 1 / (r_wh * c_w)],
                      [1 / (r_wh * c_h), -1 / (r_wh * c_h) - 1 / (r_ha * c_h)]])
        b = np.array([1 / c_w, 0.0]) * P[k]
        want = [np.linalg.solve(A, (expm(A * s) - np.eye(2)) @ b)[0] for s in t]
        np.testing.assert_allclose(rise[:, k], want, rtol=1e-10, atol=1e-12)
