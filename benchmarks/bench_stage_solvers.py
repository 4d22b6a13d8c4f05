"""Benchmark: the two stage solvers of strategy ``optimal`` (issue 10 §3).

Run:  .venv/bin/python benchmarks/bench_stage_solvers.py [--repeat 5] [--grid 1001]

Prints three tables (best of ``--repeat`` wall times, one process):

1. per-LP time of the MVC LP ``max x`` over ``(u, x, η)`` on the paper scenario with
   all four ``[limits]``: daqp alone, daqp as colift uses it (certified vertex), HiGHS
   through one reused ``highspy`` object, scipy's ``linprog``;
2. the crossover of ``optimal_method = "auto"``: on synthetic boxes of ``m`` rows and
   ``k`` internal-wrench coordinates, the whole stage work of a plan (MVC, TOPP-RA,
   admissible s̈) by elimination and by LPs, against the elimination's row count
   ``2·C(m', k + 1)``; ``auto`` eliminates while that count is at most
   ``colift.stages.AUTO_MAX_ROWS`` (k ≤ 3) or ``AUTO_MAX_ROWS_BIG_K``;
3. whole plans of the paper scenario with each method, with and without the
   continuous-time check and ``[limits]``, against toppra's TOPP alone on the same
   ``none`` rows (the issue's targets: ≤ 1.5× without the check, ≤ 2.0× with it,
   ≤ 0.25 s with all four limits).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import daqp
import highspy
import numpy as np
from scipy.optimize import linprog

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from oracles import toppra_time  # noqa: E402
from test_stage_lp import synthetic_box  # noqa: E402

from colift import load_scenario, plan  # noqa: E402
from colift.problem.boxes import limit_boxes, torque_box  # noqa: E402
from colift.problem.problem import build_problem  # noqa: E402
from colift.topp.eliminate import eliminate_eta  # noqa: E402
from colift.topp.lp import DAQP_SETTINGS  # noqa: E402
from colift.topp.rows import BoxRows, fix_eta  # noqa: E402
from colift.topp.stage_lp import LpStages  # noqa: E402
from colift.topp.stages import RowsStages, choose_method, eliminated_rows  # noqa: E402

ALL_LIMITS = dict(
    internal_force=100.0, internal_moment=100.0, grasp_force=400.0, grasp_moment=200.0
)


def best_of(fn, repeat: int) -> tuple[float, object]:
    best, out = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        res = fn()
        el = time.perf_counter() - t0
        if el < best:
            best, out = el, res
    return best, out


def per_lp(repeat: int, grid: int) -> None:
    pb = build_problem(load_scenario("paper").with_grid(grid).with_limits(**ALL_LIMITS))
    box = BoxRows.stack(torque_box(pb), limit_boxes(pb))
    st = LpStages(box)
    N, d = st.N, st.d
    bounds = [st._bounds(i, 1e4) for i in range(N)]
    c = st._c["max_x"]

    def raw() -> np.ndarray:
        return np.array(
            [
                daqp.solve(st._H, c, st._A[i], hi, lo, st._sense, **DAQP_SETTINGS)[0][1]
                for i, (lo, hi) in enumerate(bounds)
            ]
        )

    def certified() -> np.ndarray:
        return np.array([st._solve(i, "max_x", lo, hi) for i, (lo, hi) in enumerate(bounds)])

    h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    r = st._A.shape[1]
    inf = highspy.kHighsInf

    def highs() -> np.ndarray:
        out = np.empty(N)
        for i, (lo, hi) in enumerate(bounds):
            lp = highspy.HighsLp()
            lp.num_col_, lp.num_row_ = d, r
            lp.col_cost_ = c
            lp.col_lower_ = np.where(lo[:d] <= -1e29, -inf, lo[:d])
            lp.col_upper_ = np.where(hi[:d] >= 1e29, inf, hi[:d])
            lp.row_lower_ = np.where(lo[d:] <= -1e29, -inf, lo[d:])
            lp.row_upper_ = np.where(hi[d:] >= 1e29, inf, hi[d:])
            lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
            lp.a_matrix_.start_ = np.arange(0, r * d + 1, r, dtype=np.int32)
            lp.a_matrix_.index_ = np.tile(np.arange(r, dtype=np.int32), d)
            lp.a_matrix_.value_ = st._A[i].T.ravel().copy()
            h.passModel(lp)
            h.run()
            out[i] = h.getSolution().col_value[1]
        return out

    def scipy_lp() -> np.ndarray:
        out = np.empty(N)
        for i, (lo, hi) in enumerate(bounds):
            A = st._A[i][:-1]
            res = linprog(
                c,
                A_ub=np.vstack([A, -A]),
                b_ub=np.concatenate([hi[d:-1], -lo[d:-1]]),
                bounds=[(None, None), (0.0, hi[1])] + [(None, None)] * (d - 2),
                method="highs",
            )
            out[i] = res.x[1]
        return out

    ref = RowsStages(eliminate_eta(box)).interval(1e4)[1]
    print(
        f"\n1. MVC LP per point, paper + all four [limits], N = {N}: {d} variables, "
        f"{r - 1} two-sided rows (elimination: {eliminated_rows(box)} rows)"
    )
    print(f"{'solver':<36} {'µs per LP':>10} {'max rel. err vs elimination':>28}")
    for name, fn, rep in [
        ("daqp alone (proximal LP)", raw, repeat),
        ("daqp + certificate (colift 'lp')", certified, repeat),
        ("HiGHS, reused highspy object", highs, max(1, repeat // 2)),
        ("scipy linprog (HiGHS)", scipy_lp, 1),
    ]:
        t, x = best_of(fn, rep)
        err = np.max(np.abs(np.asarray(x) - ref) / np.maximum(1.0, ref))
        print(f"{name:<36} {t / N * 1e6:>10.1f} {err:>28.1e}")


def stage_work(solver, s: np.ndarray) -> float:
    iv = solver.interval(1e4)
    prof = solver.reachability(s, x_cap=1e4, interval=iv)
    solver.u_range(prof.x)
    return float(np.sum(2 * np.diff(s) / (np.sqrt(prof.x[:-1]) + np.sqrt(prof.x[1:]))))


def crossover(repeat: int, grid: int) -> None:
    s = np.linspace(0.0, 1.0, grid)
    print(f"\n2. stage work per plan (MVC + TOPP-RA + admissible s̈), synthetic boxes, N = {grid}")
    print(
        f"{'m':>3} {'k':>3} {'elim rows':>9} {'eliminate ms':>12} {'lp ms':>8} "
        f"{'faster':>9} {'auto':>9} {'|ΔT|/T':>9}"
    )
    cases = [(6, 3), (8, 3), (9, 3), (10, 3), (12, 3), (15, 3), (8, 6), (9, 6), (10, 6),
             (11, 6), (12, 6), (14, 12), (15, 12), (16, 12)]  # fmt: skip
    for m, k in cases:
        box = synthetic_box(grid, m, k, seed=m * 100 + k)
        R = eliminated_rows(box)
        rep = repeat if R <= 2000 else 1
        t_el, T_el = best_of(lambda box=box: stage_work(RowsStages(eliminate_eta(box)), s), rep)
        t_lp, T_lp = best_of(lambda box=box: stage_work(LpStages(box), s), repeat)
        auto = choose_method(box)
        faster = "eliminate" if t_el < t_lp else "lp"
        print(
            f"{m:>3} {k:>3} {R:>9} {t_el * 1e3:>12.1f} {t_lp * 1e3:>8.1f} {faster:>9} "
            f"{auto:>9} {abs(T_el - T_lp) / T_lp:>9.1e}"
        )


def plans(repeat: int, grid: int) -> None:
    base = load_scenario("paper").with_grid(grid)
    pb = build_problem(base)
    rows = fix_eta(torque_box(pb), None)
    t_ref, _ = best_of(lambda: toppra_time(rows, pb.s), repeat)
    print(f"\n3. whole plans, paper, N = {grid}; toppra TOPP alone on the `none` rows: "
          f"{t_ref * 1e3:.1f} ms")  # fmt: skip
    print(
        f"{'[limits]':<9} {'method':<10} {'check':>5} {'plan ms':>8} {'/ toppra':>8} "
        f"{'T [s]':>10} {'solver':>9}"
    )
    for lim in (False, True):
        sc = base.with_limits(**ALL_LIMITS) if lim else base
        for method in ("eliminate", "lp", "auto"):
            for check in (False, True):
                run = sc.with_planner(optimal_method=method)
                rep = 1 if (lim and method == "eliminate") else repeat
                t, res = best_of(
                    lambda run=run, check=check: plan(run, "optimal", check=check), rep
                )
                print(
                    f"{'all four' if lim else 'none':<9} {method:<10} {str(check):>5} "
                    f"{t * 1e3:>8.1f} {t / t_ref:>8.2f} {res.traversal_time:>10.7f} "
                    f"{res.extras['optimal_method']:>9}"
                )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--grid", type=int, default=1001)
    ap.add_argument("--part", default="123", help="which tables, e.g. 13")
    args = ap.parse_args()
    print(f"best of {args.repeat}; one process")
    if "1" in args.part:
        per_lp(args.repeat, args.grid)
    if "2" in args.part:
        crossover(args.repeat, args.grid)
    if "3" in args.part:
        plans(args.repeat, args.grid)


if __name__ == "__main__":
    main()
