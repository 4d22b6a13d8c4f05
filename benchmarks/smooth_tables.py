"""The smooth-plan tables of docs/results.md "Smooth plans" (issue 20 §5, §6), measured.

    PYTHONPATH=src python benchmarks/smooth_tables.py        (about a minute)

1. Jerk limits at 1 % of each joint's peak jerk in the time-optimal ``none`` plan
   (``|Δq̈/Δt|`` between its grid points, at the grid shown), ``smooth_ends``, no
   torque-rate limit, on ``paper`` (501 points) and ``trio`` (201); ``ur5-pair-smooth``
   (201) as embedded. Each strategy's time-optimal and smooth plan by
   :func:`colift.output.smooth_compare.smooth_compare` (``colift compare --smooth``): T,
   the largest torque change in one 1 ms period as a percentage of the joint's limit,
   the largest ``|Δq̈/Δt|`` over one period.
2. MuJoCo with PD feedback (the same settings for both plans, ``none``): the largest
   panel position and angle error along the replay and the panel speed at the end, of
   the time-optimal and the smooth plan.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from colift import load_scenario, plan
from colift.output.simulate import SimSettings, simulate
from colift.output.smooth_compare import smooth_compare, time_optimal_of
from colift.results.document import result_to_dict

CASES = (("paper", 501), ("trio", 201), ("ur5-pair-smooth", 201))


def one_percent_jerk(name: str, points: int):  # noqa: ANN201
    """The scenario with jerk limits at 1 % of the time-optimal ``none`` plan's peak
    ``|Δq̈/Δt|`` per joint and ``smooth_ends``."""
    sc = load_scenario(name).with_grid(points)
    res = plan(sc, "none")
    dt = np.diff(res.t)[None, :, None]
    peak = np.abs(np.diff(res.qdd, axis=1) / dt).max(axis=1)  # qdd (robots, N, joints)
    rob = [
        dataclasses.replace(r, jerk_limits=tuple(float(v) for v in 0.01 * peak[i]))
        for i, r in enumerate(sc.robots)
    ]
    return dataclasses.replace(sc, robots=tuple(rob)).with_planner(smooth_ends=True)


def scenario(name: str, points: int):  # noqa: ANN201
    if name == "ur5-pair-smooth":
        return load_scenario(name).with_grid(points)
    return one_percent_jerk(name, points)


def fmt(v: float | None, spec: str) -> str:
    return "—" if v is None else format(v, spec)


def compare_table() -> dict:
    print("| scenario (grid) | strategy | T time-optimal [s] | T smooth [s] | torque step "
          "before → after | peak jerk before → after [rad/s³] |")
    print("|---|---|---|---|---|---|")
    plans = {}
    for name, points in CASES:
        sc = scenario(name, points)
        rows, got = smooth_compare(sc)
        plans[name] = (sc, got)
        for r in rows:
            ta, tb = r.traversal_time
            sa, sb = r.torque_step
            ja, jb = r.peak_jerk
            print(f"| `{name}` ({points}) | {r.strategy} | {fmt(ta, '.4f')} | {fmt(tb, '.4f')} "
                  f"| {fmt(sa, '.1f')} % → {fmt(sb, '.1f')} % | {fmt(ja, ',.0f')} → "
                  f"{fmt(jb, ',.0f')} |")
    return plans


def tracking_table(plans: dict) -> None:
    print("\n| scenario (grid) | position error [mm] | angle error [°] | panel speed at the end "
          "[mm/s] |")
    print("|---|---|---|---|")
    st = SimSettings(feedback="pd")
    for name, points in (("paper", 501), ("ur5-pair-smooth", 201)):
        sc, got = plans[name]
        a = plan(time_optimal_of(sc), "none")
        b = got["none"][1]
        out = []
        for res in (a, b):
            sim = simulate(result_to_dict(res), st)
            out.append((
                sim.checks["panel_position_error_mm"]["value"],
                sim.checks["panel_angle_error_deg"]["value"],
                sim.final_state["panel_speed_mm_s"],
                sim.passed,
            ))
        (pa, aa, va, oka), (pb, ab, vb, okb) = out
        print(f"| `{name}` ({points}) | {pa:.3f} → {pb:.3f} | {aa:.4f} → {ab:.4f} | "
              f"{va:.2f} → {vb:.2f} | (passed: {oka} → {okb})")


if __name__ == "__main__":
    tracking_table(compare_table())
