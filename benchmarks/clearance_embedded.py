"""The smallest clearance of every embedded scenario, per pair class (docs/results.md,
"Clearance").

    PYTHONPATH=src python benchmarks/clearance_embedded.py

Plans each embedded scenario with strategy ``none`` on its own grid (the clearance is
checked at the grid points and the continuous-time check's samples); a scenario whose
file turns the check off is planned with it on, and says so. Prints a Markdown table.
"""

from __future__ import annotations

from colift.planning.clearance import CLASSES
from colift.planning.plan import plan
from colift.scenario import embedded_names, load_scenario


def main() -> None:
    head = ["scenario", "points", "smallest [m]", "pair", "s", *CLASSES, "status"]
    print("| " + " | ".join(head) + " |")
    print("|" + " --- |" * len(head))
    for name in embedded_names():
        sc = load_scenario(name)
        tag = ""
        if not sc.planner.collision_check:
            sc, tag = sc.with_planner(collision_check=True), " (check off in the file)"
        res = plan(sc)
        c = res.clearance
        per = [f"{c.per_class[k]['min']:.4f}" if k in c.per_class else "–" for k in CLASSES]
        row = [f"`{name}`{tag}", str(c.points), f"{c.min:.4f}", " – ".join(c.pair)]
        print("| " + " | ".join([*row, f"{c.s:.3f}", *per, res.status]) + " |")


if __name__ == "__main__":
    main()
