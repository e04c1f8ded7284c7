"""exolink's kernels against Pinocchio and MuJoCo, in one process.

Run from the repository root (or anywhere, with exolink importable)::

    python benchmarks/run.py [--quick] [--out benchmarks/results.json]

Every figure is the minimum over repeats of a wall-clock time per sample [us], and a
ratio exolink / baseline (below 1: exolink is faster). Baselines that are not
installed are skipped with the reason.

How the engines take turns (`race`): in each round every function runs ``number``
calls, one function after the other, the same for exolink and the baselines. With one
call a turn (the figures without a label) each call follows the other engine's, which
has evicted its caches and, for Pinocchio's batch calls, given memory back to the
system, so that exolink's new output array is faulted in again; the batched inverse
dynamics are also timed warm (``warm``: `WARM_CALLS` calls a turn, each timed alone,
the minimum over them all: a call that finds the caches and the heap as the same
engine's previous call left them), both ways printed and in the JSON. The equivalent models
are built from ``chain.structure`` (``equivalent.py``) and checked against exolink on the
same states before they are timed. The results go to a JSON file (git-ignored).
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import platform
import sys
import time
import timeit
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "src"))

import bench_loads  # noqa: E402
import bench_simulate  # noqa: E402
import bench_threads  # noqa: E402
from equivalent import mujoco_model, pinocchio_model, state_map  # noqa: E402

import exolink as ex  # noqa: E402
from exolink import examples, reference  # noqa: E402
from exolink.article import article_chain, walking_law  # noqa: E402
from exolink.backend import backend  # noqa: E402
from exolink.io.atomic import atomic_write_text  # noqa: E402

LINKS = (1, 2, 4, 8, 16, 32, 64)
WARM_CALLS = 5  # calls of each engine a turn for the warm figures (`rnea_figures`)
RTOL = 1e-12  # the singularity threshold of the forward kernel


def race(fns: dict, number: int, repeat: int, per: int = 1, timer=time.perf_counter,
         each: bool = False) -> dict:
    """Minimum over ``repeat`` rounds of the time of one call of each function [us],
    divided by ``per`` (samples per call). The functions take turns within each round,
    ``number`` calls each (their mean; with ``each``, every call timed alone, so that
    the minimum is that of a call after the same function's call), so that load from
    other processes hits every one alike; ``timer`` the clock (wall time, or
    ``time.thread_time`` for the calling thread's CPU time)."""
    timers = {k: timeit.Timer(f, timer=timer) for k, f in fns.items()}
    times = {k: [] for k in fns}
    for _ in range(repeat):
        for k, t in timers.items():
            if each:
                times[k].extend(t.repeat(number, 1))
            else:
                times[k].append(t.timeit(number) / number)
    return {k: 1e6 * min(v) / per for k, v in times.items()}


def optional(name: str):
    try:
        return __import__(name), None
    except ImportError as exc:
        return None, f"{name} is not installed ({exc})"


def states(chain, n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Seeded random states, shape (n, dof) each [rad, m, /s, /s^2]."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(0.3, 2.5, (n, chain.dof))
    return q, rng.normal(size=(n, chain.dof)), rng.normal(size=(n, chain.dof))


def check(name: str, ours: np.ndarray, theirs: np.ndarray) -> float:
    err = float(np.abs(ours - theirs).max() / max(np.abs(theirs).max(), 1e-300))
    if not err < 1e-9:
        raise SystemExit(f"{name}: exolink and the baseline disagree (relative {err:.1e})")
    return err


class Pin:
    """Pinocchio on exolink states (columns for its batch calls, lists for loops)."""

    def __init__(self, pin, chain, q, qd, qdd):
        self.pin, self.model = pin, pinocchio_model(chain)
        self.data = self.model.createData()
        off, self.sign = state_map(chain)
        self.x, self.v, self.a = off + self.sign * q, self.sign * qd, self.sign * qdd
        self.rows = [tuple(np.ascontiguousarray(r) for r in t)
                     for t in zip(self.x, self.v, self.a, strict=True)]

    def rnea_loop(self):
        pin, m, d = self.pin, self.model, self.data
        for x, v, a in self.rows:
            pin.rnea(m, d, x, v, a)

    def rnea_all(self) -> np.ndarray:
        return np.array([self.pin.rnea(self.model, self.data, *r) for r in self.rows]) * self.sign

    def parallel(self):
        pool = self.pin.ModelPool(self.model, 1)
        X, V, A = (np.asfortranarray(t.T) for t in (self.x, self.v, self.a))
        tau = np.asfortranarray(np.zeros_like(X))
        return lambda: self.pin.rneaInParallel(1, pool, X, V, A, tau), tau


def rnea_figures(pin, chain, n_samples: int, repeat: int, loop: bool, motion=None,
                 warm: int = WARM_CALLS) -> dict:
    """Inverse dynamics of ``n_samples`` states, exolink beside Pinocchio; the states are
    seeded random ones, or samples of ``motion`` (a Trajectory) over its interval. Timed
    with one call of each engine a turn, and under ``"warm"`` with ``warm`` calls a turn
    (the module's docstring)."""
    if motion is None:
        q, qd, qdd = states(chain, n_samples)
    else:
        q, qd, qdd = motion.evaluate(motion.times(n_samples))
    ours = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd)
    out = {"dof": chain.dof, "samples": n_samples}
    fns = {"exolink_us": lambda: ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd)}
    if pin is not None:
        p = Pin(pin, chain, q, qd, qdd)
        run, tau = p.parallel()
        run()
        out["check_rneaInParallel"] = check("rneaInParallel", ours, tau.T * p.sign)
        fns["rneaInParallel_us"] = run
        if loop:
            out["check_rnea"] = check("rnea", ours, p.rnea_all())
            fns["rnea_loop_us"] = p.rnea_loop
    out.update(race(fns, 1, repeat, n_samples))
    out["warm"] = race(fns, warm, repeat, n_samples, each=True)
    out["warm_calls"] = warm
    return out


def forward_function(fast):
    """``(make, name)``: ``make(chain, q, qd, Q)`` is a call of exolink's forward dynamics
    returning ``qdd`` (the public function if there is one, else the compiled one)."""
    public = getattr(ex, "forward_dynamics", None)
    if public is not None:
        import inspect

        params = inspect.signature(public).parameters
        force = [k for k in params if k not in ("chain", "q", "qd")][0]
        return (lambda chain, q, qd, Q: functools.partial(public, chain, q=q, qd=qd,
                                                          **{force: Q}),
                "exolink.forward_dynamics")
    if fast is not None:
        return (lambda chain, q, qd, Q: lambda: fast.forward_dynamics(chain, q, qd, Q, RTOL)[0],
                "exolink.compiled.forward_dynamics")
    return None, None


def ratio(a: float, b: float | None) -> str:
    return "-" if b is None else f"{a / b:.3f}"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer samples and repeats")
    parser.add_argument("--out", default=str(HERE / "results.json"), help="JSON file")
    args = parser.parse_args(argv)
    repeat = 3 if args.quick else 7
    big = 2000 if args.quick else 10_000
    fast = None if backend() is reference else backend()
    pin, pin_reason = optional("pinocchio")
    mujoco, mj_reason = optional("mujoco")
    skipped = {k: r for k, r in (("pinocchio", pin_reason), ("mujoco", mj_reason)) if r}
    if fast is None:
        skipped["compiled"] = "numba is not installed or EXOLINK_NO_JIT is set: numpy kernels"
    results: dict = {
        "machine": {"python": platform.python_version(), "processor": platform.processor(),
                    "cpus": os.cpu_count(), "numpy": np.__version__,
                    "numba": getattr(sys.modules.get("numba"), "__version__", None),
                    "pinocchio": getattr(pin, "__version__", None),
                    "mujoco": getattr(mujoco, "__version__", None)},
        "kernels": "compiled" if fast else "numpy", "skipped": skipped,
    }
    for what, reason in skipped.items():
        print(f"skipped {what}: {reason}")
    print(f"exolink kernels: {results['kernels']}; times are us per sample, min of {repeat}")

    # 1. The article chain, one batched call.
    chain = article_chain()
    # Warm up (compile or load the cached kernels) outside the timings.
    ex.inverse_dynamics(chain, q=np.ones(7), qd=np.ones(7), qdd=np.ones(7))
    warm = 2 if args.quick else WARM_CALLS
    r = rnea_figures(pin, chain, big, repeat, loop=True, motion=walking_law(), warm=warm)
    results["article_inverse_dynamics"] = r
    w = r["warm"]
    print(f"\ninverse dynamics, article chain ({r['dof']} DOF), {big} samples of its walking"
          f" law in one call; one call a turn, and warm ({warm} calls a turn)")
    print(f"  exolink                    {r['exolink_us']:8.3f}"
          f"                 warm {w['exolink_us']:8.3f}")
    if pin:
        print(f"  pin.rneaInParallel(1 thr.) {r['rneaInParallel_us']:8.3f}"
              f"   ratio {ratio(r['exolink_us'], r['rneaInParallel_us'])}"
              f"   warm {w['rneaInParallel_us']:8.3f}"
              f"   ratio {ratio(w['exolink_us'], w['rneaInParallel_us'])}")
        print(f"  pin.rnea, Python loop      {r['rnea_loop_us']:8.3f}"
              f"   ratio {ratio(r['exolink_us'], r['rnea_loop_us'])}"
              f"   warm {w['rnea_loop_us']:8.3f}"
              f"   ratio {ratio(w['exolink_us'], w['rnea_loop_us'])}")

    # 2. Links n = 1 .. 64.
    print("\ninverse dynamics per sample against the number of links n")
    print("     n   dof   exolink  rneaInPar.  ratio   pin.rnea loop  ratio"
          "   | warm: exolink  rneaInPar.  ratio")
    scaling = []
    for n in LINKS:
        ch = examples.long(n, 0.0, mixed=False)
        samples = max(200, (big * 7) // ch.dof)
        f = rnea_figures(pin, ch, samples, repeat, loop=True, warm=warm)
        f["links"] = n
        scaling.append(f)
        w = f["warm"]
        line = f"  {n:4d} {f['dof']:5d} {f['exolink_us']:9.3f}"
        if pin:
            line += (f" {f['rneaInParallel_us']:10.3f}"
                     f" {ratio(f['exolink_us'], f['rneaInParallel_us']):>6}"
                     f" {f['rnea_loop_us']:14.3f} {ratio(f['exolink_us'], f['rnea_loop_us']):>6}"
                     f"   | {w['exolink_us']:13.3f} {w['rneaInParallel_us']:11.3f}"
                     f" {ratio(w['exolink_us'], w['rneaInParallel_us']):>6}")
        print(line)

    def slope(key, first=0):
        x = np.log([f["links"] for f in scaling[first:]])
        return float(np.polyfit(x, np.log([f[key] for f in scaling[first:]]), 1)[0])

    slopes = {"exolink_all_n": slope("exolink_us"), "exolink_n_ge_8": slope("exolink_us", 3)}
    if pin:
        slopes["rneaInParallel_all_n"] = slope("rneaInParallel_us")
    results["links_inverse_dynamics"] = {"per_n": scaling, "loglog_slope": slopes}
    print("  log-log slope of time against n: "
          + ", ".join(f"{k} {v:.3f}" for k, v in slopes.items()))

    # 3. Mass matrix and forward dynamics, article chain.
    chain_j = article_chain(axial_inertia=0.003)  # thin links make M singular: aba needs J > 0
    n_loop = big
    q, qd, qdd = states(chain_j, n_loop)
    M = ex.mass_matrix(chain_j, q=q)
    Q = ex.inverse_dynamics(chain_j, q=q, qd=qd, qdd=qdd)
    mm = {"samples": n_loop}
    mm_fns = {"exolink_us": lambda: ex.mass_matrix(chain_j, q=q)}
    forward_for, fd_name = forward_function(fast)
    forward = forward_for(chain_j, q, qd, Q) if forward_for else None
    fd = {"samples": n_loop, "function": fd_name}
    fd_fns = {}
    if forward is not None:
        fd["check_inverse"] = float(np.abs(forward() - qdd).max() / np.abs(qdd).max())
        fd_fns["exolink_us"] = forward
        if fast is not None and fd_name == "exolink.forward_dynamics":
            fd_fns["compiled_kernel_us"] = lambda: fast.forward_dynamics(chain_j, q, qd, Q, RTOL)
    else:
        skipped["forward"] = "no forward dynamics in this exolink without numba"
    if pin:
        p = Pin(pin, chain_j, q, qd, qdd)
        m, d, x_rows = p.model, p.data, [r[0] for r in p.rows]

        def crba_loop():
            for x in x_rows:
                pin.crba(m, d, x)

        Mp = np.array([np.triu(pin.crba(m, d, x)) for x in x_rows])
        Mp = Mp + np.triu(Mp, 1).transpose(0, 2, 1)
        mm["check_crba"] = check("crba", M, Mp * p.sign[:, None] * p.sign[None, :])
        mm_fns["crba_loop_us"] = crba_loop
        taus = [np.ascontiguousarray(t) for t in Q * p.sign]
        aba_rows = [(r[0], r[1], t) for r, t in zip(p.rows, taus, strict=True)]

        def aba_loop():
            for x, v, t in aba_rows:
                pin.aba(m, d, x, v, t)

        qdd_pin = np.array([pin.aba(m, d, *r) for r in aba_rows]) * p.sign
        fd["check_aba"] = check("aba", qdd, qdd_pin)
        fd_fns["aba_loop_us"] = aba_loop
        pool = pin.ModelPool(m, 1)
        X, V, T = (np.asfortranarray(a.T) for a in (p.x, p.v, Q * p.sign))
        A = np.asfortranarray(np.zeros_like(X))
        fd_fns["abaInParallel_us"] = lambda: pin.abaInParallel(1, pool, X, V, T, A)
    mm.update(race(mm_fns, 1, repeat, n_loop))
    fd.update(race(fd_fns, 1, repeat, n_loop))
    results["article_mass_matrix"], results["article_forward_dynamics"] = mm, fd
    print(f"\nmass matrix, article chain, {n_loop} samples")
    print(f"  exolink                    {mm['exolink_us']:8.3f}")
    if pin:
        print(f"  pin.crba, Python loop      {mm['crba_loop_us']:8.3f}"
              f"   ratio {ratio(mm['exolink_us'], mm['crba_loop_us'])}")
    if forward is not None:
        print(f"forward dynamics ({fd_name}), article chain with axial inertia 0.003 kg*m^2")
        print(f"  exolink                    {fd['exolink_us']:8.3f}")
        if "compiled_kernel_us" in fd:
            print(f"  (exolink.compiled.forward_dynamics {fd['compiled_kernel_us']:.3f})")
        if pin:
            print(f"  pin.aba, Python loop       {fd['aba_loop_us']:8.3f}"
                  f"   ratio {ratio(fd['exolink_us'], fd['aba_loop_us'])}")
            print(f"  pin.abaInParallel(1 thr.)  {fd['abaInParallel_us']:8.3f}"
                  f"   ratio {ratio(fd['exolink_us'], fd['abaInParallel_us'])}")

    # 3b. Forward dynamics against the number of links (articulated body in lanes: O(n)).
    if forward is not None:
        fd_n = []
        for n in LINKS:
            ch = examples.long(n, 0.003, mixed=False)
            samples = 200
            q, qd, qdd = states(ch, samples)
            Q = ex.inverse_dynamics(ch, q=q, qd=qd, qdd=qdd)
            fns = {"exolink_us": (forward_for(ch, q, qd, Q) if fast is None else
                                  lambda ch=ch, q=q, qd=qd, Q=Q:
                                  fast.forward_dynamics(ch, q, qd, Q, RTOL))}
            if pin:
                p = Pin(pin, ch, q, qd, qdd)
                rows = [(r[0], r[1], np.ascontiguousarray(t))
                        for r, t in zip(p.rows, Q * p.sign, strict=True)]

                def aba_rows(rows=rows, m=p.model, d=p.data):
                    for x, v, t in rows:
                        pin.aba(m, d, x, v, t)

                fns["aba_loop_us"] = aba_rows
            fd_n.append({"links": n, "dof": ch.dof, "samples": samples,
                         **race(fns, 1, repeat, samples)})
        results["links_forward_dynamics"] = fd_n
        kind = "exolink.compiled.forward_dynamics" if fast is not None else fd_name
        print(f"\nforward dynamics per sample against n ({kind}; compiled: articulated"
              " body, samples in SIMD lanes)")
        for f in fd_n:
            line = f"  n={f['links']:3d} ({f['dof']:3d} DOF): exolink {f['exolink_us']:9.3f}"
            if pin:
                line += (f"  pin.aba loop {f['aba_loop_us']:8.3f}"
                         f"   ratio {ratio(f['exolink_us'], f['aba_loop_us'])}")
            print(line)

    # 4. One state per call (a controller): wall time and the thread's CPU time (less
    # disturbed by other processes on a shared machine), the callers taking turns.
    q1, qd1, qdd1 = (a[0].copy() for a in states(chain, 1))
    number = 2000 if args.quick else 20000
    prepared = ex.inverse_dynamics_function(chain)
    if not np.array_equal(prepared(q1, qd1, qdd1),
                          ex.inverse_dynamics(chain, q=q1[None], qd=qd1[None], qdd=qdd1[None])[0]):
        raise SystemExit("one state: exolink's lean path and its batched path disagree")
    regular = article_chain(3e-3)  # forward dynamics needs a regular mass matrix
    fns = {"exolink_us": lambda: ex.inverse_dynamics(chain, q=q1, qd=qd1, qdd=qdd1),
           "prepared_us": lambda: prepared(q1, qd1, qdd1),
           "mass_matrix_us": lambda: ex.mass_matrix(chain, q=q1),
           "forward_dynamics_us": lambda: ex.forward_dynamics(regular, q=q1, qd=qd1, Q=qdd1)}
    if pin:
        p = Pin(pin, chain, q1[None], qd1[None], qdd1[None])
        m, d, (x, v, a) = p.model, p.data, p.rows[0]
        pr = Pin(pin, regular, q1[None], qd1[None], qdd1[None])
        mr, dr, (xr, vr, _) = pr.model, pr.data, pr.rows[0]
        tr = np.ascontiguousarray(qdd1 * pr.sign)
        upper = np.triu(pin.crba(m, d, x))  # Pinocchio fills the upper triangle
        check("one state, crba", ex.mass_matrix(chain, q=q1),
              (upper + np.triu(upper, 1).T) * np.outer(p.sign, p.sign))
        check("one state, aba", ex.forward_dynamics(regular, q=q1, qd=qd1, Q=qdd1),
              pin.aba(mr, dr, xr, vr, tr) * pr.sign)
        fns.update({"rnea_us": lambda: pin.rnea(m, d, x, v, a),
                    "crba_us": lambda: pin.crba(m, d, x),
                    "aba_us": lambda: pin.aba(mr, dr, xr, vr, tr)})
    single = race(fns, number, 3 * repeat)
    single_cpu = race(fns, number, 3 * repeat, timer=time.thread_time)
    results["single_state_inverse_dynamics"] = single
    results["single_state_cpu"] = single_cpu
    print("\none state per call, article chain [us per call: wall, CPU]; ratio to Pinocchio's")
    rows = (("exolink.inverse_dynamics", "exolink_us", "rnea_us"),
            ("inverse_dynamics_function", "prepared_us", "rnea_us"),
            ("exolink.mass_matrix", "mass_matrix_us", "crba_us"),
            ("exolink.forward_dynamics", "forward_dynamics_us", "aba_us"))
    for label, ours, theirs in rows:
        line = f"  {label:27s}{single[ours]:8.3f} {single_cpu[ours]:8.3f}"
        if pin:
            line += (f"   ratio {ratio(single[ours], single[theirs])}, CPU "
                     f"{ratio(single_cpu[ours], single_cpu[theirs])}")
        print(line)
    if pin:
        for label, key in (("pin.rnea", "rnea_us"), ("pin.crba", "crba_us"), ("pin.aba", "aba_us")):
            print(f"  {label:27s}{single[key]:8.3f} {single_cpu[key]:8.3f}")

    # 4b. Threads: the same batch on 1 and 2 worker threads (identical numbers), with the
    # CPU use and the balance of the chunks (bench_threads.py).
    threads = bench_threads.measure(20_000 if args.quick else 100_000, repeat)
    results["threads"] = threads
    results["threads_inverse_dynamics"] = threads["inverse_dynamics"]
    print()
    bench_threads.report(threads)

    # 5. MuJoCo mj_inverse, a Python loop over the samples.
    if mujoco:
        mj = []
        for n in (2, 8, 32):
            # MuJoCo needs positive definite body inertias
            ch = examples.long(n, 0.003, mixed=False)
            samples = max(200, big // (4 * n))
            q, qd, qdd = states(ch, samples)
            ours = ex.inverse_dynamics(ch, q=q, qd=qd, qdd=qdd)
            model = mujoco_model(ch)
            data = mujoco.MjData(model)
            off, sign = state_map(ch)
            rows = list(zip(off + sign * q, sign * qd, sign * qdd, strict=True))

            def mj_loop(rows=rows, model=model, data=data):
                for x, v, a in rows:
                    data.qpos[:], data.qvel[:], data.qacc[:] = x, v, a
                    mujoco.mj_inverse(model, data)

            got = []
            for x, v, a in rows[:50]:
                data.qpos[:], data.qvel[:], data.qacc[:] = x, v, a
                mujoco.mj_inverse(model, data)
                got.append(data.qfrc_inverse * sign)
            err = check("mj_inverse", ours[:50], np.array(got))
            fns = {"exolink_us": functools.partial(ex.inverse_dynamics, ch, q=q, qd=qd, qdd=qdd),
                   "mj_inverse_loop_us": mj_loop}
            mj.append({"links": n, "dof": ch.dof, "samples": samples, "check": err,
                       **race(fns, 1, repeat, samples)})
        results["mujoco_inverse_dynamics"] = mj
        print("\nMuJoCo mj_inverse in a Python loop (sections with axial inertia 0.003 kg*m^2)")
        for f in mj:
            print(f"  n={f['links']:3d} ({f['dof']:3d} DOF): exolink {f['exolink_us']:8.3f}"
                  f"  mj_inverse {f['mj_inverse_loop_us']:8.3f}"
                  f"   ratio {ratio(f['exolink_us'], f['mj_inverse_loop_us'])}")

    # 5b. Two loads and a moving base (bench_loads.py), beside plain inverse dynamics and
    # Pinocchio's rnea with fext and a free flyer: bench_loads.py's rounds, so that the
    # two report the same figures.
    results["loads_inverse_dynamics"] = loads = bench_loads.measure(
        big, repeat if args.quick else bench_loads.REPEAT, race=race)
    print()
    bench_loads.report(loads)

    # 6. Forward dynamics and simulation (bench_simulate.py).
    sim = bench_simulate.measure(big)
    results["simulation"] = sim
    print("\nforward dynamics and simulation, article chain with axial inertia 5e-3 kg*m^2")
    print(f"  forward_dynamics {sim['forward_dynamics_us_per_sample']:8.3f} us per sample")
    if "pinocchio_aba_us_per_call" in sim:
        fd, aba = sim["forward_dynamics_us_per_sample"], sim["pinocchio_aba_us_per_call"]
        print(f"  pin.aba loop     {aba:8.3f}   ratio {ratio(fd, aba)}")
    print(f"  1 s ballistic, DOP853 rtol 1e-9: {sim['simulate_1s_wall_s']:.4f} s")
    if "mujoco_rk4_1s_wall_s" in sim:
        print(f"  MuJoCo mj_step RK4 dt 1e-4:      {sim['mujoco_rk4_1s_wall_s']:.4f} s"
              f"   ratio {ratio(sim['simulate_1s_wall_s'], sim['mujoco_rk4_1s_wall_s'])}")

    atomic_write_text(args.out, json.dumps(results, indent=2) + "\n")
    print(f"\nresults written to {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
