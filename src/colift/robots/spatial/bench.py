"""Benchmark of the spatial blocks: ``python -m colift.spatial.bench [scenario.toml]``.

Prints a table: IK (with ``q′``, ``q″``) and RNEA dynamics per robot, in µs per grid
point (best of ``--repeat``), and the whole assembly for 1, 2 and 4 copies of the
scenario's robots to show the cost is linear in their number.
"""

from __future__ import annotations

import argparse
import dataclasses
import time

import numpy as np

from .assemble import build_spatial
from .dynamics import path_dynamics_spatial
from .ik import joint_path_spatial
from .path import attached, sample_spatial_path
from .robot import load_arm
from .scenario import SpatialScenario, load_spatial_scenario

__all__ = ["main"]


def _best(fn, repeat: int) -> float:  # noqa: ANN001
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return float(best)


def _copies(sc: SpatialScenario, k: int) -> SpatialScenario:
    robots = tuple(dataclasses.replace(r, name=f"{r.name}{c}") for c in range(k) for r in sc.robots)
    return dataclasses.replace(sc, robots=robots)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m colift.spatial.bench")
    ap.add_argument("scenario", nargs="?", default="/work/shared/scenarios/ur5-demo.toml")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--points", type=int, default=None)
    args = ap.parse_args(argv)
    sc = load_spatial_scenario(args.scenario)
    N = args.points or sc.grid_points
    s = np.linspace(0.0, 1.0, N)
    ps = sample_spatial_path(sc.path, s)
    print(f"{sc.name}: {N} grid points, best of {args.repeat}")
    print(
        f"{'robot':<10} {'IK µs/pt':>10} {'IK loop µs/pt':>14} {'RNEA µs/pt':>11} {'iters/pt':>9}"
    )
    for spec in sc.robots:
        arm = load_arm(spec, sc.gravity)
        tool = attached(ps, spec.grasp.translation, spec.grasp.rotation)
        jp = joint_path_spatial(arm, tool)
        t_ik = _best(lambda: joint_path_spatial(arm, tool), args.repeat)  # noqa: B023
        loop = min(joint_path_spatial(arm, tool).seconds for _ in range(args.repeat))
        t_dy = _best(lambda: path_dynamics_spatial(arm, jp), args.repeat)  # noqa: B023
        print(
            f"{spec.name:<10} {t_ik / N * 1e6:>10.1f} {loop / N * 1e6:>14.1f} "
            f"{t_dy / N * 1e6:>11.2f} {jp.iterations[1:].mean():>9.2f}"
        )
    head = ("robots", "build ms", "ms/robot", "IK ms", "RNEA ms", "grasp ms")
    print("\n" + " ".join(f"{h:>9}" for h in head))
    for k in (1, 2, 4):
        big = _copies(sc, k)
        n = len(big.robots)
        best, keep = np.inf, None
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            pb = build_spatial(big, s)
            dt = time.perf_counter() - t0
            if dt < best:
                best, keep = dt, pb.timings
        assert keep is not None
        ik = sum(v for key, v in keep.items() if key.startswith("ik."))
        dy = sum(v for key, v in keep.items() if key.startswith("dynamics."))
        print(
            f"{n:>9} {best * 1e3:>9.2f} {best * 1e3 / n:>9.2f} {ik * 1e3:>9.2f} "
            f"{dy * 1e3:>9.2f} {keep['grasp'] * 1e3:>9.2f}"
        )
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
