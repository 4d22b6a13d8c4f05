"""Benchmark: LP solvers on the stage LPs of strategy ``optimal`` (η free).

Run:  .venv/bin/python benchmarks/bench_lp.py [--grid 1001] [--stages 200]

Each stage LP of the backward pass is: maximise ``x`` over ``(u, x, η)`` subject to
the joint-torque rows at the stage and ``x + 2Δu ∈ K_{i+1}``. The script solves the
same LPs with HiGHS through one reused ``highspy`` object, with daqp (an LP through
its proximal mode), with ``scipy.optimize.linprog`` (HiGHS), and reports colift's own
method: η eliminated exactly once for the whole grid, then each stage is an
intersection of half-lines (its cost is the whole backward pass divided by N). It
checks that all give the same optimum.
"""

from __future__ import annotations

import argparse
import time

import daqp
import highspy
import numpy as np
from scipy.optimize import linprog

from colift import load_scenario
from colift.problem.boxes import torque_box
from colift.problem.problem import build_problem
from colift.topp.eliminate import eliminate_eta
from colift.topp.interval import x_interval
from colift.topp.reachability import reachability


def stage_lps(box, K_lo, K_hi, delta, idx):
    """(c, A, lo, hi, col bounds) of each stage LP in variables (u, x, η)."""
    k = box.D.shape[2]
    zero = np.zeros(box.A.shape[0])
    lo, hi = box.bounds(zero)
    for i in idx:
        M = np.hstack([box.A[i][:, None], box.Bx[i][:, None], box.D[i]])
        strip = np.zeros((1, 2 + k))
        strip[0, 0], strip[0, 1] = 2 * delta[i], 1.0
        A = np.vstack([M, strip])
        rlo = np.concatenate([lo[i] - box.C[i], [K_lo[i + 1]]])
        rhi = np.concatenate([hi[i] - box.C[i], [K_hi[i + 1]]])
        yield i, A, rlo, rhi


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grid", type=int, default=1001)
    ap.add_argument("--stages", type=int, default=200)
    args = ap.parse_args()
    sc = load_scenario("paper").with_grid(args.grid)
    pb = build_problem(sc)
    box = torque_box(pb)
    k = box.D.shape[2]
    nvar = 2 + k

    t0 = time.perf_counter()
    rows = eliminate_eta(box)
    iv = x_interval(rows, 1e4)
    prof = reachability(rows, pb.s, x_cap=1e4, interval=iv)
    t_colift = time.perf_counter() - t0
    idx = np.linspace(0, pb.N - 2, args.stages).astype(int)
    lps = list(stage_lps(box, prof.K_lo, prof.K_hi, pb.delta, idx))
    c = np.zeros(nvar)
    c[1] = -1.0  # maximise x
    big = 1e4
    col_lo = np.array([-np.inf, 0.0] + [-np.inf] * k)
    col_hi = np.array([np.inf, big] + [np.inf] * k)

    # HiGHS, one reused object
    h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    res_h = []
    t0 = time.perf_counter()
    for _, A, rlo, rhi in lps:
        lp = highspy.HighsLp()
        lp.num_col_, lp.num_row_ = nvar, A.shape[0]
        lp.col_cost_ = c
        lp.col_lower_, lp.col_upper_ = col_lo, col_hi
        lp.row_lower_, lp.row_upper_ = rlo, rhi
        lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
        Acsc = A.T.copy()
        lp.a_matrix_.start_ = np.arange(0, A.size + 1, A.shape[0], dtype=np.int32)
        lp.a_matrix_.index_ = np.tile(np.arange(A.shape[0], dtype=np.int32), nvar)
        lp.a_matrix_.value_ = Acsc.ravel()
        h.passModel(lp)
        h.run()
        res_h.append(h.getSolution().col_value[1])
    t_highs = (time.perf_counter() - t0) / len(lps)

    # daqp: LP via proximal regularisation; simple bounds first
    res_d = []
    t0 = time.perf_counter()
    H = np.zeros((nvar, nvar))
    for _, A, rlo, rhi in lps:
        bu = np.concatenate([col_hi, rhi])
        bl = np.concatenate([col_lo, rlo])
        bu = np.where(np.isfinite(bu), bu, 1e30)
        bl = np.where(np.isfinite(bl), bl, -1e30)
        x, _, flag, _ = daqp.solve(
            H, c, np.ascontiguousarray(A), bu, bl, np.zeros(bu.size, dtype=np.int32), eps_prox=1e-6
        )
        res_d.append(x[1] if flag >= 1 else np.nan)
    t_daqp = (time.perf_counter() - t0) / len(lps)

    # scipy linprog (HiGHS, new model per call)
    res_s = []
    t0 = time.perf_counter()
    for _, A, rlo, rhi in lps:
        r = linprog(
            c,
            A_ub=np.vstack([A, -A]),
            b_ub=np.concatenate([rhi, -rlo]),
            bounds=list(zip(col_lo, col_hi, strict=True)),
            method="highs",
        )
        res_s.append(r.x[1] if r.status == 0 else np.nan)
    t_scipy = (time.perf_counter() - t0) / len(lps)

    ref = np.array([prof.K_hi[i] for i, *_ in lps])
    print(
        f"stage LPs of strategy 'optimal', paper scenario, N = {args.grid}, "
        f"{len(lps)} stages sampled, {nvar} variables, {lps[0][1].shape[0]} rows"
    )
    print(f"{'solver':<34} {'ms per LP':>10} {'max rel. diff vs colift':>24}")
    for name, t, r in [
        ("HiGHS (reused highspy object)", t_highs, res_h),
        ("daqp (LP, eps_prox=1e-6)", t_daqp, res_d),
        ("scipy linprog (HiGHS)", t_scipy, res_s),
    ]:
        r = np.asarray(r)
        diff = np.nanmax(np.abs(r - ref) / np.maximum(1.0, np.abs(ref)))
        print(f"{name:<34} {t * 1e3:>10.4f} {diff:>24.2e}")
    print(
        f"{'colift: eliminate η + half-lines':<34} {t_colift / pb.N * 1e3:>10.4f} "
        f"{'(reference)':>24}"
    )


if __name__ == "__main__":
    main()
