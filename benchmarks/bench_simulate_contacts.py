"""The cost of MuJoCo's contact report in ``colift simulate`` (issue 21), and what it
measures against the plan's clearance check.

    PYTHONPATH=src python benchmarks/bench_simulate_contacts.py [--scenario paper ur5-pair]
        [--repeat 5]

Each scenario is planned once (strategy ``none``, its own grid, the check on); then
each round replays it twice in turn, with the contact report
(``SimSettings(contacts=True)``, the default: the detection geoms in the scene, their
poses recorded, ``mj_geomDistance`` over every checked pair at every recorded step) and
without (``contacts=False``, the replay as before). Columns, best of ``--repeat``
rounds (wall and CPU; CPU is steadier on a loaded machine; ``median round`` is the
median of the rounds' CPU ratios):

- ``off``, ``on``: the whole ``simulate`` call without and with the report;
- ``on / off``: the cost of the report relative to the replay;
- ``pairs × steps``: what is measured; ``exact``: the distances MuJoCo computed (the
  rest bounded away by the geoms' bounding spheres).

A second table puts MuJoCo's smallest distance of each pair class (over the recorded
steps of the replay, which strays from the plan by its tracking error) beside the plan's
(the clearance check, at the grid points and the check's samples).
"""

from __future__ import annotations

import argparse
import statistics
import time

from colift.output.simulate import SimSettings, simulate
from colift.planning.plan import plan
from colift.results.document import result_to_dict
from colift.scenario import load_scenario


def timed(fn):  # noqa: ANN001, ANN201
    """``(wall time, CPU time, result)`` of one call."""
    t0, c0 = time.perf_counter(), time.process_time()
    out = fn()
    return time.perf_counter() - t0, time.process_time() - c0, out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", nargs="+", default=["paper", "ur5-pair"])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    print(
        "| scenario | grid | off: wall / CPU [s] | on: wall / CPU [s] | on / off (CPU, best; "
        "median round) | pairs × steps | exact |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- |")
    found = []
    for name in args.scenario:
        sc = load_scenario(name)
        doc = result_to_dict(plan(sc, "none"))
        off_runs, on_runs = [], []
        for _ in range(args.repeat):
            off_runs.append(timed(lambda d=doc: simulate(d, SimSettings(contacts=False))))
            on_runs.append(timed(lambda d=doc: simulate(d, SimSettings(contacts=True))))
        on = on_runs[-1][2]
        c = on.contacts
        w0, c0 = min(r[0] for r in off_runs), min(r[1] for r in off_runs)
        w1, c1 = min(r[0] for r in on_runs), min(r[1] for r in on_runs)
        med = statistics.median(b[1] / a[1] for a, b in zip(off_runs, on_runs, strict=True))
        print(
            f"| `{name}` | {sc.grid_points} | {w0:.3f} / {c0:.3f} | {w1:.3f} / {c1:.3f} | "
            f"{c1 / c0:.3f}; {med:.3f} | {c.pairs} × {c.steps} = {c.pairs * c.steps} | {c.exact} |"
        )
        found.append((name, doc["clearance"], c))
    print()
    print("| scenario | class | MuJoCo: smallest [m] | pair | t [s] | plan: smallest [m] | pair |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for name, clr, c in found:
        for cls, e in c.per_class.items():
            p = clr["per_class"][cls]
            print(
                f"| `{name}` | {cls} | {e['min']:.5f} | {' – '.join(e['pair'])} | "
                f"{e['t']:.3f} | {p['min']:.5f} | {' – '.join(p['pair'])} |"
            )


if __name__ == "__main__":
    main()
