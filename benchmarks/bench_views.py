"""Benchmark: what the trusted views (issue 23) cost: the figures of one plan, and the
report's figures as 2× PNG against 1×.

Run:  .venv/bin/python benchmarks/bench_views.py [--grid 201]

For each scenario and strategy it plans once, then times :func:`figures_for` (every
figure of ``colift plot``, the binding map included), the binding analysis alone
(:func:`colift.results.binding.row_use`) and the PNG encoding of every figure at 110
and at 220 dpi, with the bytes each writes, and as the report embeds them (220 dpi,
quantised to a 256-colour palette). Best of ``--repeat`` runs. A quick script
(about a minute on a quiet two-core machine with the default of one run).
"""

from __future__ import annotations

import argparse
import time

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402

from colift import load_scenario, plan  # noqa: E402
from colift.output.plot import figures_for  # noqa: E402
from colift.results.binding import row_use  # noqa: E402
from colift.results.document import result_to_dict  # noqa: E402

CASES = (("paper", "optimal"), ("trio", "optimal"), ("ur5-pair", "optimal"), ("panda-pair", "none"))


def _best(fn, repeat: int) -> tuple[float, object]:
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def _png_bytes(figs: dict, dpi: int) -> int:
    import io

    total = 0
    for fig in figs.values():
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=dpi)
        total += buf.tell()
    return total


def _report_bytes(figs: dict) -> int:
    """The bytes of the figures as the report embeds them (2×, 256-colour palette)."""
    from colift.output.report_html import _png2x

    return sum(len(_png2x(fig)[0]) for fig in figs.values())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grid", type=int, default=201)
    ap.add_argument("--repeat", type=int, default=1)
    args = ap.parse_args()
    head = (
        f"{'scenario':<11} {'strategy':<8} {'figures':>7} {'draw [s]':>9} {'binding [ms]':>12} "
        f"{'PNG 1x [s]':>10} {'1x [kB]':>8} {'PNG 2x [s]':>10} {'2x [kB]':>8} "
        f"{'report [s]':>10} {'report [kB]':>11}"
    )
    print(f"grid {args.grid}, best of {args.repeat}")
    print(head)
    print("-" * len(head))
    for name, strategy in CASES:
        doc = result_to_dict(plan(load_scenario(name).with_grid(args.grid), strategy))

        def draw(doc=doc):
            figs = figures_for(doc)
            plt.close("all")
            return len(figs)

        t_draw, n = _best(draw, args.repeat)
        t_bind, _ = _best(lambda doc=doc: row_use(doc), args.repeat)
        figs = figures_for(doc)
        t1, b1 = _best(lambda figs=figs: _png_bytes(figs, 110), args.repeat)
        t2, b2 = _best(lambda figs=figs: _png_bytes(figs, 220), args.repeat)
        t3, b3 = _best(lambda figs=figs: _report_bytes(figs), 1)  # closes the figures
        plt.close("all")
        print(
            f"{name:<11} {strategy:<8} {n:>7} {t_draw:>9.2f} {1e3 * t_bind:>12.1f} "
            f"{t1:>10.2f} {b1 / 1e3:>8.0f} {t2:>10.2f} {b2 / 1e3:>8.0f} "
            f"{t3:>10.2f} {b3 / 1e3:>11.0f}"
        )


if __name__ == "__main__":
    main()
