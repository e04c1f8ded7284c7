"""The closed-loop check of a sizing: the chosen motors drive the leg along the gait.

Each sized coordinate is driven by its chosen motor (`read_sizing`) through its
transmission (``k = c N`` motor radians per unit of the coordinate, efficiencies
``eta``, ``eta_b``). The plant, with the rotor inertia ``J_m`` as armature::

    diag(e) (M(q) qdd + h(q, qd)) + diag(J_m k^2) qdd = diag(k) tau

is the sizing's ``tau = Q e / k + J_m k qdd`` times ``k``, with the load
``Q = M qdd + h``: ``e = 1 / eta`` while the drive delivers power to the leg
(``Q * qd >= 0``), ``e = eta_b`` while the leg back-drives it. The rotor's reflected
inertia ``J_m k^2`` is the same either way: a self-locking thread has ``eta_b <= 0``
(the load's power does not reach the motor, which drives in both directions; at the
limit ``eta_b = 0`` no load torque reaches it), and dividing by ``e`` would turn it
negative or infinite. As ``Q`` depends on ``qdd``, the direction is found by a
fixed-point iteration (a first guess from ``tau * qd``, at most four rounds). The motor
torque ``tau`` is what the motor can give: the command clipped to the torque-speed
envelope, ``|tau| <= tau_peak`` (the current limit ``tau_peak / k_t``) and, with
electrical data, the voltage line
``|tau + (k_t^2 / R) w| <= k_t U / R`` at the motor speed ``w = k qd``.

The controller is digital (sampled every ``dt``, held in between): computed torque
from its model of the leg plus PD feedback, on measured states::

    qdd* = qdd_ref + kd (qd_ref - qd_m) + kp (q_ref - q_m)
    Q*   = (1 + mismatch) (M(q_m) qdd* + h(q_m, qd_m))
    tau* = Q* e / k + J_m k qdd*

``mismatch`` scales every mass and inertia of the controller's model (inverse dynamics
is linear in them, so the model's forces scale exactly by ``1 + mismatch``); the leg
itself keeps the nominal ones. The measured states are the true ones plus Gaussian
noise: ``sigma`` [rad or m] on positions, ``sigma * sqrt(kp)`` on velocities. A
coordinate without a chosen drive is driven ideally by its command (reported). The
transmission's inertia adds to the rotor's, its Coulomb friction ``F_c sign(qd)`` to
the load. Integration: classical Runge-Kutta, step ``dt``.

A hold drive (adjusted rarely, held otherwise) is *held* while its reference stands
still (``|qd_ref| <= HOLD_SPEED`` at the controller's sample): its brake or
self-locking screw locks the coordinate (``qd = qdd = 0``; the motor is off) and bears
the holding load ``Q_H = (M(q) qdd + h(q, qd))_H`` the rest of the leg puts on it. When
the lock engages on a coordinate still moving, the velocities jump as in a plastic
impact (``qd+ = qd - W E (E^T W E)^-1 E^T qd``, ``W`` the inverse of the mass matrix
with the rotors' armature, ``E`` the locked coordinates' columns). While its
reference moves (an adjustment), the motor drives it like any other drive, within its
torque-speed limits. The lock itself is rigid; what it bears is checked: a brake of
holding torque ``T_b`` holds when ``SF |Q_H| / k <= T_b`` at every held sample (``SF``
the drive's safety factor; no help from the transmission's friction assumed), a
self-locking screw when its ``tan(phi) / tan(lam) >= SF``.

The sizing is verified when, over the run, every coordinate tracks within its tolerance
(``tolerance`` [rad for angles, m for lengths]), no motor exceeds its maximum speed and
no winding exceeds its temperature limit (the run's copper losses repeated for the
walk, `exolink.actuators.thermal`) or, for a motor without thermal data, its RMS torque
over the run stays within its continuous torque.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..dynamics import bias_forces, mass_matrix
from ..errors import ArgumentError
from ..io.tables import Tabular
from ..names import force_name, is_length, unit_of
from .chosen import SizedDrives
from .thermal import ThermalModel, Walk

if TYPE_CHECKING:
    from ..model import Chain
    from ..motion.base import Trajectory

__all__ = ["ANGLE_TOLERANCE", "HOLD_SPEED", "LENGTH_TOLERANCE", "ClosedLoopCheck", "LimitHit",
           "check_closed_loop"]

ANGLE_TOLERANCE = math.radians(2.0)
"""Default tracking tolerance of an angle [rad] (2 degrees)."""
LENGTH_TOLERANCE = 0.005
"""Default tracking tolerance of a length [m] (5 mm)."""
HOLD_SPEED = 1e-6
"""A hold drive is held while its reference moves no faster than this [rad/s or m/s]."""


class LimitHit:
    """Codes of the motor limit active at a sample (``ClosedLoopCheck.limit``)."""

    NONE = 0
    """The command was delivered."""
    PEAK = 1
    """Clipped at the peak torque (the current limit)."""
    VOLTAGE = 2
    """Clipped at the voltage line of the torque-speed curve."""
    HELD = 3
    """A hold drive held by its brake or self-locking screw (the motor is off)."""
    NAMES = {PEAK: "peak-torque (current)", VOLTAGE: "voltage (torque-speed curve)"}
    """The limits a motor can hit (not `HELD`), as the failures name them."""


@dataclass(frozen=True, eq=False)
class ClosedLoopCheck(Tabular):
    """The outcome of `check_closed_loop`; time is the leading axis, ``d`` coordinates.

    As a table (`to_csv`): ``t`` [s] and per coordinate ``<c>_ref``, ``<c>``,
    ``<c>_error`` [rad, m], ``<c>_motor_torque_Nm``, ``<c>_motor_speed_rad_s``,
    ``<c>_limit`` (the `LimitHit` code) and ``<c>_held_load`` (what the lock of a held
    hold drive bears [N*m or N], 0 when not held).

    Parameters
    ----------
    coordinates : tuple of str
        The chain's coordinates (``docs/conventions.md`` names).
    t : ndarray, shape (S,)
        Sample times [s].
    q, q_ref : ndarray, shape (S, d)
        The leg's and the reference coordinates [rad, m].
    tau : ndarray, shape (S, d)
        The motor torques delivered [N*m] (NaN for coordinates driven ideally).
    speed : ndarray, shape (S, d)
        The motor speeds [rad/s] (NaN where driven ideally).
    limit : ndarray, shape (S, d) of int
        The `LimitHit` code of each motor at each sample.
    winding_temperature : ndarray, shape (d,)
        Peak winding temperature over the walk [degree Celsius]; NaN without data.
    held_load : ndarray, shape (S, d)
        The load the lock of a held hold drive bears [N*m or N]; NaN where not held.
    tolerance : ndarray, shape (d,)
        The tracking tolerance per coordinate [rad, m].
    ideal : tuple of str
        Coordinates without a chosen drive, driven ideally (not checked).
    holding : tuple of (str, str, bool)
        Per hold drive held during the run: its coordinate, how it held (the largest
        load against the brake or the screw's self-locking, in words) and whether it
        held with its safety factor.
    failures : tuple of str
        Why the sizing is not verified, one sentence per failure; empty if verified.
    settings : str
        The controller, mismatch, noise and step, in words (for the report).
    """

    coordinates: tuple[str, ...]
    t: np.ndarray
    q: np.ndarray
    q_ref: np.ndarray
    tau: np.ndarray
    speed: np.ndarray
    limit: np.ndarray
    winding_temperature: np.ndarray
    held_load: np.ndarray
    tolerance: np.ndarray
    ideal: tuple[str, ...]
    holding: tuple[tuple[str, str, bool], ...]
    failures: tuple[str, ...]
    settings: str

    @property
    def verified(self) -> bool:
        """True when every coordinate tracked within tolerance and no limit was broken."""
        return not self.failures

    @property
    def error(self) -> np.ndarray:
        """Tracking error ``q - q_ref`` [rad, m], shape (S, d)."""
        return self.q - self.q_ref

    @property
    def max_error(self) -> np.ndarray:
        """Largest absolute tracking error per coordinate [rad, m], shape (d,)."""
        return np.abs(self.error).max(axis=0)

    @property
    def rms_error(self) -> np.ndarray:
        """RMS tracking error per coordinate over the samples [rad, m], shape (d,)."""
        return np.sqrt(np.mean(self.error ** 2, axis=0))

    def time_at_limit(self, code: int) -> np.ndarray:
        """Fraction of the run each motor spent at the limit ``code`` (`LimitHit`), (d,)."""
        return np.mean(self.limit == code, axis=0)

    @property
    def columns(self) -> tuple[str, ...]:
        """The table's header (see the class)."""
        return ("t", *(f"{c}{suffix}" for c in self.coordinates for suffix in (
            "_ref", "", "_error", "_motor_torque_Nm", "_motor_speed_rad_s", "_limit",
            "_held_load")))

    def table(self) -> np.ndarray:
        """The samples, shape (S, 1 + 7 d), in `columns` order."""
        parts = [self.t[:, None]]
        for k in range(len(self.coordinates)):
            parts.append(np.column_stack([self.q_ref[:, k], self.q[:, k], self.error[:, k],
                                          self.tau[:, k], self.speed[:, k],
                                          self.limit[:, k], self.held_load[:, k]]))
        return np.nan_to_num(np.hstack(parts), nan=0.0)

    def markdown(self) -> str:
        """The check as a Markdown report: verdict, settings, per coordinate figures."""
        verdict = ("**Verified**: every sized coordinate tracked the gait within its "
                   "tolerance, no motor exceeded its maximum speed or winding temperature, "
                   "every hold drive held its load."
                   if self.verified else "**Not verified**:\n\n" + "\n".join(
                       f"- {f}" for f in self.failures))
        lines = ["# Closed-loop check of the sizing", "", verdict, "",
                 f"- Run: {self.t[0]:.6g} to {self.t[-1]:.6g} s; {self.settings}.",
                 f"- Driven ideally (no chosen drive, not checked): "
                 f"{', '.join(self.ideal) or 'none'}.",
                 *(f"- Hold drive {c} {'held' if ok else '**did not hold**'}: {text}."
                   for c, text, ok in self.holding), "",
                 "| coordinate | max error | RMS error | tolerance | at peak-torque limit "
                 "| at voltage limit | held | largest held load | peak motor speed [rad/s] "
                 "| winding [°C] |",
                 "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
        peak_time = self.time_at_limit(LimitHit.PEAK)
        volt_time = self.time_at_limit(LimitHit.VOLTAGE)
        held_time = self.time_at_limit(LimitHit.HELD)
        for k, c in enumerate(self.coordinates):
            scale, unit = (1e3, "mm") if is_length(c) else (180 / math.pi, "°")
            speed = np.abs(self.speed[:, k])
            top = f"{np.max(speed):.4g}" if np.all(np.isfinite(speed)) else "–"
            temp = self.winding_temperature[k]
            held = self.held_load[:, k]
            load = (f"{np.nanmax(np.abs(held)):.4g} {unit_of(force_name(c))}"
                    if held_time[k] > 0 else "–")
            lines.append(f"| {c} | {self.max_error[k] * scale:.3g} {unit} | "
                         f"{self.rms_error[k] * scale:.3g} {unit} | "
                         f"{self.tolerance[k] * scale:.3g} {unit} | {peak_time[k]:.1%} | "
                         f"{volt_time[k]:.1%} | {held_time[k]:.1%} | {load} | {top} | "
                         f"{'–' if math.isnan(temp) else f'{temp:.4g}'} |")
        lines += ["", "Model and controller: `docs/sizing.md` (closed-loop check).", ""]
        return "\n".join(lines)


class _Motors:
    """The chosen drives as arrays over the chain's coordinates (NaN/1 where ideal)."""

    def __init__(self, chain: Chain, sizing: SizedDrives):
        cs = chain.coordinates
        drives = [sizing.drives.get(c) for c in cs]
        self.driven = np.array([d is not None for d in drives])
        self.hold = np.array([d is not None and d.hold for d in drives])

        def col(attr: str, default: float) -> np.ndarray:
            return np.array([default if d is None else float(getattr(d, attr)) for d in drives])

        self.k = col("reduction", 1.0)
        self.eta, self.eta_b = col("efficiency", 1.0), col("back_efficiency", 1.0)
        self.J = col("rotor_inertia", 0.0) + col("transmission_inertia", 0.0)
        self.coulomb = col("coulomb", 0.0)
        self.peak = np.where(self.driven, col("peak_torque", np.inf), np.inf)
        self.max_speed = np.where(self.driven, col("max_speed", np.inf), np.inf)
        kt, R, U = col("torque_constant", np.nan), col("resistance", np.nan), col("voltage", np.nan)
        electric = self.driven & ~np.isnan(U)
        self.stall = np.where(electric, kt * U / np.where(electric, R, 1.0), np.inf)
        self.slope = np.where(electric, kt ** 2 / np.where(electric, R, 1.0), 0.0)
        self.loss = np.where(electric, R / np.where(electric, kt, 1.0) ** 2, np.nan)
        self.thermal = ThermalModel(*(col(a, np.nan) for a in (
            "thermal_resistance_winding_housing", "thermal_resistance_housing_ambient",
            "thermal_time_constant_winding", "thermal_time_constant_motor")))
        self.max_temperature = col("max_winding_temperature", np.nan)
        self.continuous = col("continuous_torque", np.nan)
        self.brake = col("brake_torque", np.nan)
        self.safety_factor = col("safety_factor", np.nan)
        self.locking_reserve = col("locking_reserve", np.nan)

    def e(self, tau: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """``1 / eta`` where the motor delivers power (``tau qd >= 0``), else ``eta_b``."""
        return np.where(tau * qd >= 0, 1 / self.eta, self.eta_b)

    def deliver(self, command: np.ndarray, qd: np.ndarray, held: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray]:
        """The torque the motors give for ``command`` at speed ``k qd``, and the limit hit.

        The motors of the ``held`` coordinates are off (torque 0, `LimitHit.HELD`).
        """
        w = self.k * qd
        upper = np.minimum(self.peak, self.stall - self.slope * w)
        lower = np.maximum(-self.peak, -self.stall - self.slope * w)
        tau = np.clip(command, lower, upper)
        code = np.where(tau == command, LimitHit.NONE, np.where(
            np.abs(tau) >= self.peak * (1 - 1e-12), LimitHit.PEAK, LimitHit.VOLTAGE))
        return (np.where(held, 0.0, tau),
                np.where(held, LimitHit.HELD, np.where(self.driven, code, LimitHit.NONE)))


def check_closed_loop(chain: Chain, trajectory: Trajectory, sizing: SizedDrives, *,
                      t_span: tuple[float, float] | None = None, kp: float = 400.0,
                      kd: float = 40.0, mismatch: float = 0.0, noise: float = 0.0,
                      dt: float = 5e-4, tolerance: tuple[float, float] = (ANGLE_TOLERANCE,
                                                                          LENGTH_TOLERANCE),
                      walk: Walk | None = None, seed: int = 0) -> ClosedLoopCheck:
    """Drive ``chain`` along ``trajectory`` with the motors of ``sizing`` under feedback.

    Parameters
    ----------
    chain : Chain
        The leg (its nominal masses are the plant's).
    trajectory : Trajectory
        The gait to track; it prescribes the chain's coordinates.
    sizing : SizedDrives
        The chosen drives (`read_sizing`, checked against ``chain``).
    t_span : (float, float), optional
        Start and end [s]; default the trajectory's interval.
    kp, kd : float
        PD gains [1/s^2], [1/s] (critically damped for ``kd = 2 sqrt(kp)``).
    mismatch : float
        Relative error of the controller's masses and inertias (0.1: 10 % too heavy), > -1.
    noise : float
        Standard deviation of the position sensors [rad for angles, m for lengths], >= 0;
        velocities get ``noise * sqrt(kp)`` [rad/s, m/s].
    dt : float
        Controller period and integration step [s], > 0.
    tolerance : (float, float)
        Largest tracking error allowed: angles [rad], lengths [m].
    walk : Walk, optional
        How long the run is repeated for the winding temperature (default `Walk()`).
    seed : int
        Seed of the noise generator.

    Returns
    -------
    ClosedLoopCheck

    Raises
    ------
    ArgumentError
        A setting out of range, or a trajectory for other coordinates.
    """
    for name, value, ok in (("kp", kp, kp >= 0), ("kd", kd, kd >= 0), ("dt", dt, dt > 0),
                            ("mismatch", mismatch, mismatch > -1), ("noise", noise, noise >= 0)):
        if not (math.isfinite(value) and ok):
            raise ArgumentError(f"closed-loop check: {name} = {value!r} is out of range")
    if tuple(trajectory.coordinates) != chain.coordinates:
        raise ArgumentError(f"closed-loop check: the trajectory's coordinates "
                            f"({', '.join(trajectory.coordinates)}) are not the chain's "
                            f"({', '.join(chain.coordinates)})")
    walk = walk or Walk()
    t0, t1 = t_span if t_span is not None else (trajectory.t_start, trajectory.t_end)
    motors = _Motors(chain, sizing)
    cs = chain.coordinates
    lengths = np.array([is_length(c) for c in cs])
    tol = np.where(lengths, tolerance[1], tolerance[0])
    n = max(1, int(math.ceil((t1 - t0) / dt - 1e-9)))
    t = t0 + (t1 - t0) * np.arange(n + 1) / n
    h = (t1 - t0) / n
    rng = np.random.default_rng(seed)
    sigma = noise * np.array([1.0, math.sqrt(kp)])
    ref_q, ref_qd, ref_qdd = trajectory.evaluate(t)
    q, qd = ref_q[0].copy(), ref_qd[0].copy()
    model = 1.0 + mismatch

    def accel(q_, qd_, tau_, ideal_force, held):
        """``qdd`` at a state, and the loads the locks of the ``held`` coordinates bear.

        A driven coordinate's row is its motor's ``k tau = e Q + J k^2 qdd`` with the
        load ``Q = (M qdd + h)_i + F_c sign(qd_i)``: the rotor's inertia ``J k^2`` is not
        divided by ``e``, which is <= 0 for a self-locking thread back-driven (0 at the
        self-locking limit: no load torque reaches the motor).
        """
        M0, h = mass_matrix(chain, q=q_), bias_forces(chain, q=q_, qd=qd_)
        driven = motors.driven & ~held
        friction = motors.coulomb * np.sign(qd_)
        e = motors.e(tau_, qd_)  # a first guess of the power flow's direction ...
        for _ in range(4):  # ... made consistent with the load force Q it gives
            scale = np.where(driven, e, 1.0)[:, None]
            M = scale * M0 + np.diag(np.where(driven, motors.J * motors.k ** 2, 0.0))
            rhs = np.where(driven, motors.k * tau_ - e * (friction + h), ideal_force - h)
            M[held] = 0.0  # a locked coordinate: qdd = 0
            M[held, held] = 1.0
            rhs[held] = 0.0
            qdd_ = np.linalg.solve(M, rhs)
            load = M0 @ qdd_ + h + friction
            new = motors.e(load, qd_)
            if np.array_equal(new, e):
                break
            e = new
        return qdd_, np.where(held, M0 @ qdd_ + h, np.nan)

    def lock(q_, qd_, held):
        """The velocities after the locks of ``held`` engage (a plastic impact)."""
        M = mass_matrix(chain, q=q_) + np.diag(np.where(motors.driven & ~held,
                                                        motors.J * motors.k ** 2, 0.0))
        W = np.linalg.inv(M)
        out = qd_ - W[:, held] @ np.linalg.solve(W[np.ix_(held, held)], qd_[held])
        out[held] = 0.0
        return out

    out_q, out_qd = np.empty((n + 1, len(cs))), np.empty((n + 1, len(cs)))
    out_tau = np.full((n + 1, len(cs)), np.nan)
    out_limit = np.zeros((n + 1, len(cs)), dtype=int)
    out_held = np.full((n + 1, len(cs)), np.nan)
    for i in range(n + 1):
        held = motors.hold & (np.abs(ref_qd[i]) <= HOLD_SPEED)
        if np.any(held & (qd != 0)):
            qd = lock(q, qd, held)
        out_q[i], out_qd[i] = q, qd
        q_m = q + sigma[0] * rng.standard_normal(len(cs))
        qd_m = qd + sigma[1] * rng.standard_normal(len(cs))
        qdd_star = ref_qdd[i] + kd * (ref_qd[i] - qd_m) + kp * (ref_q[i] - q_m)
        Q_star = model * (mass_matrix(chain, q=q_m) @ qdd_star + bias_forces(chain, q=q_m,
                                                                             qd=qd_m))
        Q_drive = Q_star + motors.coulomb * np.sign(qd_m)  # the load and the friction
        command = Q_drive * motors.e(Q_drive, qd_m) / motors.k + motors.J * motors.k * qdd_star
        tau, out_limit[i] = motors.deliver(command, qd, held)
        out_tau[i] = np.where(motors.driven, tau, np.nan)
        # the command is held over the step (zero-order hold); the envelope clips at
        # each stage
        k1v, out_held[i] = accel(q, qd, tau, Q_star, held)
        if i == n:
            break
        q2, qd2 = q + h / 2 * qd, qd + h / 2 * k1v
        k2v = accel(q2, qd2, motors.deliver(command, qd2, held)[0], Q_star, held)[0]
        q3, qd3 = q + h / 2 * qd2, qd + h / 2 * k2v
        k3v = accel(q3, qd3, motors.deliver(command, qd3, held)[0], Q_star, held)[0]
        q4, qd4 = q + h * qd3, qd + h * k3v
        k4v = accel(q4, qd4, motors.deliver(command, qd4, held)[0], Q_star, held)[0]
        q, qd = (q + h / 6 * (qd + 2 * qd2 + 2 * qd3 + qd4),
                 qd + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v))
        if not np.all(np.isfinite(q) & np.isfinite(qd)):
            break
    m = i + 1  # the samples recorded (fewer when the motion diverged)
    diverged = m < n + 1
    t, ref_q, out_q, out_qd = t[:m], ref_q[:m], out_q[:m], out_qd[:m]
    out_tau, out_limit, out_held = out_tau[:m], out_limit[:m], out_held[:m]
    speed = np.where(motors.driven, motors.k * out_qd, np.nan)
    temperature = np.full(len(cs), np.nan)
    hot = ~np.isnan(motors.max_temperature) & motors.driven
    if np.any(hot):
        loss = np.nan_to_num(motors.loss * out_tau ** 2)
        rise = motors.thermal.cycle_rise(t - t0, loss, t1 - t0, walk.cycles(t1 - t0))
        temperature = np.where(hot, walk.ambient + rise.max(axis=0), np.nan)
    check = ClosedLoopCheck(
        coordinates=cs, t=t, q=out_q, q_ref=ref_q, tau=out_tau, speed=speed,
        limit=out_limit, winding_temperature=temperature, held_load=out_held, tolerance=tol,
        ideal=tuple(c for c, d in zip(cs, motors.driven, strict=True) if not d),
        failures=(), holding=_holding(cs, out_held, motors),
        settings=(f"computed torque + PD (kp = {kp:g} 1/s², kd = {kd:g} 1/s), sampled every "
                  f"{dt:g} s; controller masses {mismatch:+.0%}; position noise σ = "
                  f"{noise:g} rad or m; walk {walk.duration:g} s at {walk.ambient:g} °C"))
    failures = ((f"the motion diverged after t = {t[-1]:.4g} s",) if diverged else ()
                ) + _failures(check, motors)
    return ClosedLoopCheck(**{**check.__dict__, "failures": failures})


def _holding(coordinates: tuple[str, ...], held_load: np.ndarray, motors: _Motors
             ) -> tuple[tuple[str, str, bool], ...]:
    """Per hold drive held during the run: its coordinate, how it held, and whether."""
    out = []
    for k, c in enumerate(coordinates):
        held = held_load[:, k][~np.isnan(held_load[:, k])]
        if not motors.hold[k] or held.size == 0:
            continue
        unit, sf = unit_of(force_name(c)), float(motors.safety_factor[k])
        load = float(np.abs(held).max())
        if not np.isnan(motors.brake[k]):
            shaft = load / motors.k[k]
            need = sf * shaft
            ok = need <= motors.brake[k]
            text = (f"largest held load {load:.4g} {unit} puts {shaft:.4g} N·m on the motor "
                    f"shaft; with safety factor {sf:g} the brake needs {need:.4g} N·m, its "
                    f"holding torque is {motors.brake[k]:.4g} N·m")
        else:
            reserve = float(motors.locking_reserve[k])
            ok = reserve >= sf
            text = (f"largest held load {load:.4g} {unit} on the self-locking screw, "
                    f"tan(phi)/tan(lam) = {reserve:.3g} against safety factor {sf:g}")
        out.append((c, text, bool(ok)))
    return tuple(out)


def _failures(check: ClosedLoopCheck, motors: _Motors) -> tuple[str, ...]:
    """One sentence per failure: holding, tracking, speed, winding temperature."""
    out = [f"{c}: the hold drive does not hold ({text})" for c, text, ok in check.holding
           if not ok]
    err = check.max_error
    for k, c in enumerate(check.coordinates):
        if not motors.driven[k]:
            continue
        unit = unit_of(c)
        scale, shown = (1e3, "mm") if unit == "m" else (180 / math.pi, "°")
        hits = {code: float(check.time_at_limit(code)[k]) for code in LimitHit.NAMES}
        worst = max(hits, key=hits.__getitem__)
        at = (f"; at its {LimitHit.NAMES[worst]} limit {hits[worst]:.0%} of the time"
              if hits[worst] > 0 else "")
        if not err[k] <= check.tolerance[k]:
            out.append(f"{c}: tracking error {err[k] * scale:.3g} {shown} > tolerance "
                       f"{check.tolerance[k] * scale:.3g} {shown}{at}")
        top = float(np.nanmax(np.abs(check.speed[:, k])))
        if top > motors.max_speed[k] * (1 + 1e-9):
            out.append(f"{c}: motor speed {top:.4g} rad/s > maximum "
                       f"{motors.max_speed[k]:.4g} rad/s")
        if np.isnan(motors.max_temperature[k]):  # no thermal data: the RMS rule
            rms = float(np.sqrt(np.mean(check.tau[:, k] ** 2)))
            if rms > motors.continuous[k]:
                out.append(f"{c}: RMS motor torque {rms:.4g} N·m > continuous "
                           f"{motors.continuous[k]:.4g} N·m (no thermal data: the RMS rule)")
        elif check.winding_temperature[k] > motors.max_temperature[k]:
            out.append(f"{c}: winding temperature {check.winding_temperature[k]:.4g} °C > "
                       f"{motors.max_temperature[k]:.4g} °C")
    return tuple(out)
