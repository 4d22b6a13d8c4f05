"""Spatial planning cost: two UR5s (``ur5-pair``) at N = 1001, colift against toppra.

    PYTHONPATH=src python benchmarks/bench_spatial.py [--points 1001] [--repeat 5]

Columns (best of ``--repeat``, wall time):

- ``IK``: the joint paths (numeric IK continued along the path, ``q′``, ``q″``), also
  per grid point and robot;
- ``dynamics``: RNEA path dynamics, grasp map, panel wrench, torque coefficients;
- ``plan none`` / ``plan optimal``: everything after the problem is built (rows, MVC,
  TOPP-RA reachability, η, torques, per-robot MVCs), no continuous check;
- ``+check``: the same plans with the continuous-time check (and any refinement);
- ``toppra``: toppra 0.6.10's seidel TOPP alone on the same ``none`` rows (colift's
  torque rows with η = 0, toppra's own joint-velocity constraint), handed the joint path.

The ratios are "after the joint path" (dynamics + plan) over toppra, without and with
the check (whose points between the nodes are seeded from the grid's joint path:
:func:`colift.problem.build_points`).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from colift.planning.plan import plan  # noqa: E402
from colift.problem.boxes import rate_limits, torque_box  # noqa: E402
from colift.problem.geometry import build_geometry  # noqa: E402
from colift.problem.problem import assemble  # noqa: E402
from colift.scenario import load_scenario  # noqa: E402
from colift.topp.rows import fix_eta  # noqa: E402


def best(fn, repeat):  # noqa: ANN001, ANN201
    out, t = None, np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        t = min(t, time.perf_counter() - t0)
    return t, out


def toppra_solver(pb):  # noqa: ANN001, ANN201
    import toppra as ta
    import toppra.constraint as tc

    rows = fix_eta(torque_box(pb), None)
    vel, _ = rate_limits(pb)
    s = pb.s
    dq = np.concatenate([jp.dq for jp in pb.joints], axis=1)
    ddq = np.concatenate([jp.ddq for jp in pb.joints], axis=1)

    class RowsConstraint(tc.LinearConstraint):
        def __init__(self) -> None:
            super().__init__()
            self.identical = True
            self.discretization_type = tc.DiscretizationType.Collocation
            self._format_string = "colift rows"

        def compute_constraint_params(self, path, gridpoints, *args, **kwargs):  # noqa: ANN001, ANN002, ANN003, ANN201
            m = rows.m
            return rows.gu, rows.gx, rows.g0, np.eye(m), np.zeros(m), None, None

    class GridPath(ta.interpolator.AbstractGeometricPath):
        def __call__(self, ss, order=0):  # noqa: ANN001, ANN204
            idx = np.searchsorted(s, np.atleast_1d(ss))
            out = (np.zeros_like(dq), dq, ddq)[order][idx]
            return out if np.ndim(ss) else out[0]

        @property
        def dof(self):  # noqa: ANN201
            return dq.shape[1]

        @property
        def path_interval(self):  # noqa: ANN201
            return np.array([s[0], s[-1]])

    v = np.where(np.isfinite(vel), vel, 1e9)
    cons = [RowsConstraint(), tc.JointVelocityConstraint(np.column_stack([-v, v]))]

    def run() -> float:
        algo = ta.algorithm.TOPPRA(cons, GridPath(), gridpoints=s, solver_wrapper="seidel")
        _, sd, _ = algo.compute_parameterization(0.0, 0.0)
        return float(np.sum(2 * np.diff(s) / (sd[:-1] + sd[1:])))

    return run


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--scenario", default="ur5-pair")
    ap.add_argument("--points", type=int, default=1001)
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args()
    sc = load_scenario(a.scenario).with_grid(a.points)
    R = a.repeat
    # the geometry's own timings of its two phases, best of R each (the difference of two
    # best-of wall times would add the noise of both); one geometry alive at a time, as
    # in the other columns' repeats
    ik = dyn_geom = np.inf
    for _ in range(R):
        geom = build_geometry(sc)
        ik = min(ik, geom.timings["kinematics"])
        dyn_geom = min(dyn_geom, geom.timings["dynamics"])
    t_asm, pb = best(lambda: assemble(sc, geom), R)
    dyn = dyn_geom + t_asm
    n_rob = len(pb.joints)
    t = {}
    res = {}
    for st in ("none", "optimal"):
        t[st], res[st] = best(lambda st=st: plan(sc, st, problem=pb, check=False), R)
        t[st + "+check"], res[st + "+check"] = best(lambda st=st: plan(sc, st, problem=pb), R)
    run = toppra_solver(pb)
    t_tp, T_tp = best(run, R)
    print(f"{sc.name}: {a.points} grid points, best of {R} (wall time; machine shared)")
    print(
        f"  T: none {res['none'].traversal_time:.6f} s, toppra {T_tp:.6f} s, "
        f"optimal {res['optimal'].traversal_time:.6f} s"
    )
    per = ik / (a.points * n_rob) * 1e6
    print(f"  IK {ik * 1e3:.1f} ms = {per:.1f} us per grid point and robot")
    head = ["dynamics", "toppra", "none", "none+check", "optimal", "optimal+check"]
    print("  " + " ".join(f"{h:>13}" for h in head) + "   [ms]")
    vals = [dyn, t_tp] + [t[h] for h in head[2:]]
    print("  " + " ".join(f"{v * 1e3:>13.1f}" for v in vals))
    print("  after the joint path (dynamics + plan) / toppra:")
    for st in ("none", "optimal"):
        line = (
            f"    {st:>8}: {(dyn + t[st]) / t_tp:6.2f}x without the check, "
            f"{(dyn + t[st + '+check']) / t_tp:6.2f}x with it"
        )
        cc = res[st + "+check"].continuous_check
        if cc is not None:
            line += f" (check max ratio {cc.max_ratio:.6f}, {cc.refinements} refinement(s))"
        print(line)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
