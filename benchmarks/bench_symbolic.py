"""Speed of exolink's symbolic derivation beside sympy.physics.mechanics, as ratios.

For n = 1..4 links with symbolic parameters, in one process: ``exolink.symbolic.derive``
(no simplification, no cache) against ``KanesMethod.kanes_equations`` and
``LagrangesMethod.form_lagranges_equations`` on the same chain (docs/conventions.md: the same
frames, bodies and gravity), equations of motion only, nothing simplified.
LagrangesMethod is run for n <= 2 only: it takes minutes from n = 3 on (about 11 min
for n = 3 and more than 20 min for n = 4 measured with SymPy 1.14). Also: exolink's
derivation for n = 6, and the operation count (``sympy.count_ops``) of the cse'd
two-link inverse dynamics, exolink's generated code beside Kane's. The two-link
equations of all three are compared numerically at a random state, so that the
timings are of the same equations.

    python benchmarks/bench_symbolic.py [--out FILE] [--max-links N] [--big N]
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time
from pathlib import Path

import numpy as np
import sympy as sp
import sympy.physics.mechanics as me

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from exolink import __version__  # noqa: E402
from exolink.io.atomic import atomic_write_text  # noqa: E402
from exolink.names import all_coordinates  # noqa: E402
from exolink.symbolic import derive  # noqa: E402
from exolink.symbolic.codegen import count_operations  # noqa: E402
from exolink.symbolic.symbols import parameter  # noqa: E402


def mechanics_model(n: int):
    """The n-link chain in sympy.physics.mechanics: coordinates, speeds, bodies, loads."""
    names = all_coordinates(n)
    q = list(me.dynamicsymbols(" ".join(names)))
    u = list(me.dynamicsymbols(" ".join(f"u_{c}" for c in names)))
    qs = dict(zip(names, q, strict=True))
    g = sp.Symbol("g")
    world = me.ReferenceFrame("N")
    origin = me.Point("O")
    origin.set_vel(world, 0)
    parent, base, bodies, loads = world, origin, [], []
    for i in range(1, n + 1):
        p = {(k, j): parameter(k, i, j) for k in "lmIJc" for j in (1, 2)}
        frame = parent
        if i > 1:
            turned = me.ReferenceFrame(f"G{i}")
            turned.orient_axis(parent, parent.z, qs[f"gamma_{i - 1}"])
            frame = turned
        tilted = me.ReferenceFrame(f"X{i}")
        tilted.orient_axis(frame, frame.x, qs[f"alpha_{i}"] - sp.pi / 2)
        link = me.ReferenceFrame(f"F{i}")
        link.orient_axis(tilted, tilted.y, sp.pi / 2 - qs[f"beta_{i}"])
        xi = qs[f"xi_{i}"]
        g1 = base.locatenew(f"G{i}1", p["c", 1] * link.z)
        g1.v2pt_theory(base, world, link)
        drive = base.locatenew(f"C{i}", (p["l", 1] + xi) * link.z)
        drive.set_vel(link, xi.diff() * link.z)
        drive.v1pt_theory(base, world, link)
        g2 = drive.locatenew(f"G{i}2", p["c", 2] * link.z)
        g2.v2pt_theory(drive, world, link)
        tip = drive.locatenew(f"A{i}", p["l", 2] * link.z)
        tip.v2pt_theory(drive, world, link)
        for j, point in ((1, g1), (2, g2)):
            m, c = p["m", j], p["c", j]
            central = me.inertia(link, p["I", j] - m * c**2, p["I", j] - m * c**2, p["J", j])
            body = me.RigidBody(f"S{i}{j}", point, link, m, (central, point))
            body.potential_energy = m * g * point.pos_from(origin).dot(world.z)
            bodies.append(body)
            loads.append((point, -m * g * world.z))
        parent, base = link, tip
    return q, u, bodies, loads, world


def kane(n: int):
    q, u, bodies, loads, world = mechanics_model(n)
    kd = [qi.diff() - ui for qi, ui in zip(q, u, strict=True)]
    km = me.KanesMethod(world, q_ind=q, u_ind=u, kd_eqs=kd)
    fr, frstar = km.kanes_equations(bodies, loads)
    return q, u, -(fr + frstar)  # = Q, the generalized forces of the drives


def lagrange(n: int):
    q, _, bodies, _, world = mechanics_model(n)
    lm = me.LagrangesMethod(me.Lagrangian(world, *bodies), q)
    return q, lm.form_lagranges_equations()


def timed(f, *args):
    start = time.perf_counter()
    out = f(*args)
    return time.perf_counter() - start, out


def plain(expr, q, qd, pairs):
    """Dynamic symbols -> the plain symbols of exolink (``alpha_1``, ``alphadot_1``, ...);
    ``qd`` are the speeds (Kane's ``u``, or ``q'``)."""
    t = me.dynamicsymbols._t
    subs = {}
    for a, b, (s, sd, sdd) in zip(q, qd, pairs, strict=True):
        subs[a.diff(t, 2)] = sdd
        subs[b.diff(t)] = sdd
        subs[a.diff(t)] = sd
        subs[b] = sd
        subs[a] = s
    return [me.msubs(e, subs) for e in expr]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(Path(__file__).with_name("bench_symbolic.json")))
    parser.add_argument("--max-links", type=int, default=4)
    parser.add_argument("--big", type=int, default=6, help="also time exolink alone at N links")
    args = parser.parse_args()

    rows = []
    two = {}
    for n in range(1, args.max_links + 1):
        t_ex, eqs = timed(lambda k: derive(k, simplify=False, cache=False, progress=False), n)
        t_kane, (q, u, kane_q) = timed(kane, n)
        row = {"links": n, "dof": eqs.dof, "exolink_s": t_ex, "kane_s": t_kane,
               "kane_over_exolink": t_kane / t_ex}
        if n <= 2:
            t_lag, (ql, lag_q) = timed(lagrange, n)
            row |= {"lagrange_s": t_lag, "lagrange_over_exolink": t_lag / t_ex}
        else:
            row["lagrange_s"] = None
            row["lagrange_skipped"] = "minutes from n = 3 on (SymPy 1.14: ~11 min for n = 3)"
        rows.append(row)
        print(json.dumps(row), flush=True)
        if n == 2:
            two = {"eqs": eqs, "kane": (q, u, kane_q), "lagrange": (ql, lag_q)}

    result = {"exolink": __version__, "sympy": sp.__version__, "python": platform.python_version(),
              "machine": platform.machine(), "rows": rows}
    if args.big:
        t_big, big = timed(lambda k: derive(k, simplify=False, cache=False, progress=False),
                           args.big)
        result["big"] = {"links": args.big, "dof": big.dof, "exolink_s": t_big}
        print(json.dumps(result["big"]), flush=True)

    if two:
        eqs = two["eqs"]
        pairs = list(zip(eqs.q, eqs.qd, eqs.qdd, strict=True))
        q, u, kane_q = two["kane"]
        qd_dyn = [qi.diff() for qi in q]
        kane_plain = plain(list(kane_q), q, u, pairs)
        ql, lag_q = two["lagrange"]
        lag_plain = plain(list(lag_q), ql, qd_dyn, pairs)
        rng = np.random.default_rng(1)
        point = dict(zip((*eqs.q, *eqs.qd, *eqs.qdd, *eqs.parameters),
                         rng.uniform(0.1, 1.0, 3 * eqs.dof + len(eqs.parameters)), strict=True))
        values = {name: np.array([float(e.xreplace(point)) for e in exprs])
                  for name, exprs in (("exolink", list(eqs.lagrange_lhs)),
                                      ("kane", kane_plain), ("lagrange", lag_plain))}
        scale = np.abs(values["exolink"]).max()
        result["two_link_agreement"] = {
            "kane_max_rel_diff": float(np.abs(values["kane"] - values["exolink"]).max() / scale),
            "lagrange_max_rel_diff": float(np.abs(values["lagrange"] - values["exolink"]).max()
                                           / scale),
        }
        result["two_link_cse_ops"] = {
            "exolink_generated": count_operations(list(eqs.lagrange_lhs)),
            "exolink_christoffel_form": count_operations(list(eqs.lhs)),
            "kane": count_operations(kane_plain),
        }
        print(json.dumps(result["two_link_agreement"]), json.dumps(result["two_link_cse_ops"]))
    atomic_write_text(args.out, json.dumps(result, indent=1) + "\n")
    print(f"-> {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
