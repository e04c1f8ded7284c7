"""Inverse dynamics with two loads and a moving base, beside plain inverse dynamics and
beside Pinocchio's ``rnea`` with ``fext`` and a free-flyer root in a Python loop.

Run from the repository root::

    python benchmarks/bench_loads.py [--samples 10000] [--repeat 31]

The article chain over its walking law; a ground reaction at a centre of pressure
moving along the world's x axis on the shin's proximal section (a world point), a
pull on the thigh's distal section (a link point), and a base that turns and moves
(random, smooth in the sample index). Times are the minimum over `REPEAT` rounds [us
per sample], the calls taking turns; the ratios are taken in the same process.
``run.py``'s loads section is this `measure`, with the same inputs and rounds, so the
two give the same figures but for what ran before in the process. Pinocchio's external forces are
built per sample *before* the timing (its loop is timed on ``rnea`` alone), which
favours it: exolink's time includes bringing the world point into the link frames.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "src"))

from equivalent import pinocchio_model, state_map  # noqa: E402

import exolink as ex  # noqa: E402
from exolink.article import article_chain, walking_law  # noqa: E402
from exolink.kinematics import frame_poses  # noqa: E402
from exolink.loads import prepare, section_joint  # noqa: E402

#: Rounds of `measure`, here and in ``run.py`` (a minimum of 7 varied by 5-10 %).
REPEAT = 31


def _rz_ry(a, b):
    ca, sa, cb, sb = np.cos(a), np.sin(a), np.cos(b), np.sin(b)
    z, o = np.zeros_like(a), np.ones_like(a)
    Rz = np.stack([np.stack([ca, -sa, z], -1), np.stack([sa, ca, z], -1),
                   np.stack([z, z, o], -1)], -2)
    Ry = np.stack([np.stack([cb, z, sb], -1), np.stack([z, o, z], -1),
                   np.stack([-sb, z, cb], -1)], -2)
    return Rz @ Ry


def case(n: int):
    """The chain, states, loads and base of the benchmark, ``n`` samples."""
    chain = article_chain()
    law = walking_law()
    q, qd, qdd = law.evaluate(law.times(n))
    t = np.linspace(0.0, 1.0, n)
    base = ex.BaseMotion(position=np.stack([0.5 * t, 0 * t, 0.9 + 0.02 * np.sin(6 * t)], -1),
                         rotation=_rz_ry(0.3 * np.sin(4 * t), 0.1 * np.cos(5 * t)),
                         velocity=np.stack([0.5 + 0 * t, 0 * t, 0.12 * np.cos(6 * t)], -1),
                         angular_velocity=np.stack([0.1 * t, -0.5 * np.sin(5 * t),
                                                    1.2 * np.cos(4 * t)], -1),
                         acceleration=np.stack([0 * t, 0 * t, -0.7 * np.sin(6 * t)], -1),
                         angular_acceleration=np.stack([0.1 + 0 * t, -2.5 * np.cos(5 * t),
                                                        -4.8 * np.sin(4 * t)], -1))
    cop = np.stack([0.1 * t - 0.05, 0.01 + 0 * t, 0.9 + 0 * t], -1)
    grf = np.stack([20 * np.sin(3 * t), 5 + 0 * t, 600 * np.sin(np.pi * t)], -1)
    loads = [ex.Load(1, 1, world_point=cop, force=grf),
             ex.Load(2, 2, point=(0.02, 0.0, 0.1), force=(10.0, -5.0, 30.0),
                     moment=(0.0, 1.0, 0.0))]
    return chain, q, qd, qdd, loads, base


def pinocchio_rows(pin, chain, q, qd, qdd, loads, base):
    """Per sample ``(q, v, a, fext)`` for Pinocchio's free-flyer model, and the map."""
    model = pinocchio_model(chain, free_flyer=True)
    off, sign = state_map(chain)
    n = q.shape[0]
    W, r = frame_poses(chain, q=q)  # frame 0 <- joint frames, for the loads
    R = np.broadcast_to(base.rotation, (n, 3, 3))
    rows = []
    for k in range(n):
        Rk = R[k]
        p = np.broadcast_to(base.position, (n, 3))[k]
        v = Rk.T @ np.broadcast_to(base.velocity, (n, 3))[k]
        w = Rk.T @ np.broadcast_to(base.angular_velocity, (n, 3))[k]
        a = Rk.T @ np.broadcast_to(base.acceleration, (n, 3))[k] - np.cross(w, v)
        dw = Rk.T @ np.broadcast_to(base.angular_acceleration, (n, 3))[k]
        x = np.concatenate([p, pin.Quaternion(Rk).coeffs(), off + sign * q[k]])
        fext = pin.StdVec_Force()
        for _ in range(model.njoints):
            fext.append(pin.Force.Zero())
        for load in loads:
            j = section_joint(chain.structure, load.link, load.section)
            Wj, rj = Rk @ W[k, j], p + Rk @ r[k, j]  # world <- joint frame
            f = np.broadcast_to(load.force, (n, 3))[k]
            m = np.broadcast_to(load.moment, (n, 3))[k]
            xw = (np.broadcast_to(load.world_point, (n, 3))[k] if load.world_point is not None
                  else rj + Wj @ np.broadcast_to(load.point, (n, 3))[k])
            old = fext[j + 2]  # joint ids: 0 universe, 1 the free flyer
            fext[j + 2] = pin.Force(old.linear + Wj.T @ f,
                                    old.angular + Wj.T @ (np.cross(xw - rj, f) + m))
        rows.append((x, np.concatenate([v, w, sign * qd[k]]),
                     np.concatenate([a, dw, sign * qdd[k]]), fext))
    return model, rows, sign


def measure(samples: int = 10_000, repeat: int = REPEAT, race=None) -> dict:
    """The figures [us per sample] and Pinocchio's agreement; ``race`` as in ``run.py``
    (imported from there by default)."""
    from run import optional
    if race is None:
        from run import race

    chain, q, qd, qdd, loads, base = case(samples)
    ex.inverse_dynamics(chain, q=q[:2], qd=qd[:2], qdd=qdd[:2],  # compile outside
                        loads=[ex.Load(1, 1, point=(0, 0, 0), force=(0, 0, 1))],
                        base=ex.BaseMotion())
    Q = ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, loads=loads, base=base)
    out = {"samples": samples, "dof": chain.dof}
    fns = {
        "plain_us": lambda: ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd),
        "loads_base_us": lambda: ex.inverse_dynamics(chain, q=q, qd=qd, qdd=qdd, loads=loads,
                                                     base=base),
        "base_reaction_us": lambda: ex.base_reaction(chain, q=q, qd=qd, qdd=qdd, loads=loads,
                                                     base=base),
        "prepare_us": lambda: prepare(chain, (samples,), loads, base),  # checks, staging
    }
    pin, reason = optional("pinocchio")
    if pin is None:
        out["skipped"] = reason
    else:
        model, rows, sign = pinocchio_rows(pin, chain, q, qd, qdd, loads, base)
        data = model.createData()
        tau = np.array([pin.rnea(model, data, *r) for r in rows])
        out["check_pinocchio"] = float(np.abs(tau[:, 6:] * sign - Q).max() / np.abs(Q).max())
        if not out["check_pinocchio"] < 1e-9:
            raise SystemExit(f"pinocchio disagrees: {out['check_pinocchio']:.1e}")

        def loop():
            for x, v, a, f in rows:
                pin.rnea(model, data, x, v, a, f)

        fns["pin_rnea_fext_loop_us"] = loop
    out.update(race(fns, 1, repeat, samples))
    return out


def report(r: dict) -> None:
    """Print the figures of `measure`."""
    print(f"inverse dynamics with loads and a moving base, article chain ({r['dof']} DOF), "
          f"{r['samples']} samples [us per sample]")
    print(f"  plain                          {r['plain_us']:8.3f}")
    print(f"  two loads + moving base        {r['loads_base_us']:8.3f}"
          f"   ratio to plain {r['loads_base_us'] / r['plain_us']:.3f}")
    print(f"  base_reaction (same inputs)    {r['base_reaction_us']:8.3f}")
    print(f"  of which loads.prepare         {r['prepare_us']:8.3f}   (checks and staging)")
    if "pin_rnea_fext_loop_us" in r:
        print(f"  pin.rnea(fext), free flyer, loop {r['pin_rnea_fext_loop_us']:6.3f}"
              f"   pinocchio / exolink {r['pin_rnea_fext_loop_us'] / r['loads_base_us']:.2f}"
              f"   (agreement {r['check_pinocchio']:.1e})")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=10_000)
    parser.add_argument("--repeat", type=int, default=REPEAT)
    args = parser.parse_args(argv)
    report(measure(args.samples, args.repeat))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
