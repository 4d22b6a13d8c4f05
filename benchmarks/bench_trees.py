"""Benchmark: this tree against an older commit, side by side in one run.

Run:  .venv/bin/python benchmarks/bench_trees.py --baseline a92ec50 [--rounds 3] [--repeat 5]

Checks the baseline out into a temporary git worktree, builds its compiled modules in
place, then runs each tree's OWN ``benchmarks/bench_plan.py --grids 1001`` and
``benchmarks/bench_spatial.py`` in alternating subprocesses (``--rounds`` times, so a
drifting machine hits both alike), and prints one table: the best time of each plan
over all rounds in both trees and their ratio, beside each tree's toppra time in the
same runs (toppra's code is the same in both: its ratio shows the machine's noise).
Leaves nothing behind (the worktree is removed).
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]


def _worktree(ref: str, into: Path) -> Path:
    tree = into / "baseline"
    subprocess.run(
        ["git", "-C", str(HERE), "worktree", "add", "--detach", "-q", str(tree), ref], check=True
    )
    return tree


def _build(tree: Path) -> None:
    """The baseline's compiled modules, in place (needs setuptools ≥ 77 in this venv)."""
    subprocess.run(
        [sys.executable, "setup.py", "-q", "build_ext", "--inplace"],
        cwd=tree,
        check=True,
        capture_output=True,
    )


def _run(tree: Path, script: str, args: list[str]) -> str:
    env = dict(os.environ, PYTHONPATH=str(tree / "src"), MPLBACKEND="Agg")
    out = subprocess.run(
        [sys.executable, str(tree / "benchmarks" / script), *args],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    return out.stdout


def _plan_rows(text: str) -> dict[str, float]:
    """``bench_plan.py``'s rows: ``{strategy plan|no-check|toppra: ms}``."""
    out: dict[str, float] = {}
    for line in text.splitlines():
        f = line.split()
        if len(f) >= 17 and f[0].isdigit() and f[1] in ("none", "optimal", "fuzzy"):
            out[f"paper {f[1]} check"] = float(f[10])
            out[f"paper {f[1]} no-check"] = float(f[11])
            out["paper toppra"] = float(f[12])
    return out


def _spatial_rows(text: str) -> dict[str, float]:
    """``bench_spatial.py``'s ms row and IK line."""
    out: dict[str, float] = {}
    lines = text.splitlines()
    for i, line in enumerate(lines):
        if line.strip().endswith("[ms]"):
            heads = line.split()[:-1]
            for h, v in zip(heads, lines[i + 1].split(), strict=True):
                out[f"ur5-pair {h}"] = float(v)
        m = re.search(r"IK ([\d.]+) ms", line)
        if m:
            out["ur5-pair IK"] = float(m.group(1))
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", required=True, help="a git ref of this repository")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args()
    best: dict[str, dict[str, float]] = {"baseline": {}, "this": {}}
    with tempfile.TemporaryDirectory() as tmp:
        base = _worktree(a.baseline, Path(tmp))
        try:
            _build(base)
            trees = {"baseline": base, "this": HERE}
            for _ in range(a.rounds):
                for name, tree in trees.items():
                    rows = _plan_rows(
                        _run(tree, "bench_plan.py", ["--grids", "1001", "--repeat", str(a.repeat)])
                    )
                    rows |= _spatial_rows(
                        _run(tree, "bench_spatial.py", ["--repeat", str(a.repeat)])
                    )
                    for k, v in rows.items():
                        best[name][k] = min(v, best[name].get(k, v))
        finally:
            subprocess.run(
                ["git", "-C", str(HERE), "worktree", "remove", "--force", str(base)], check=False
            )
    print(f"best of {a.rounds} rounds x {a.repeat} repeats, N = 1001; baseline {a.baseline}")
    print(f"{'plan':<26} {'baseline ms':>12} {'this ms':>10} {'this/baseline':>14}")
    for k in best["baseline"]:
        if k in best["this"]:
            b, t = best["baseline"][k], best["this"][k]
            print(f"{k:<26} {b:>12.2f} {t:>10.2f} {t / b:>14.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
