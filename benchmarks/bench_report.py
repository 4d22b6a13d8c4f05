"""Benchmark: what `colift report` costs, and what its figure encoding saved (issue 23).

Run:  .venv/bin/python benchmarks/bench_report.py [--scenario paper] [--grid 101] [--fps 5]

Builds the report of one scenario twice in this process (after a first warm-up build
that loads every module), as the code does now and as it did before: each figure saved
through ``savefig`` (a constrained-layout pass, a full-colour PNG decoded again before
the 256-colour palette) and the all-robots joint figures built and thrown away before
the per-robot ones. Prints the wall time of each build and its share spent encoding
figures, the page size, and whether the two pages embed the same images byte for
byte (they must: only the route to the pixels changed). About a minute on a quiet
two-core machine with the defaults.
"""

from __future__ import annotations

import argparse
import io
import re
import time
from contextlib import contextmanager

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402

from colift import load_scenario  # noqa: E402
from colift.output import report_html, report_strategy  # noqa: E402
from colift.output.plot import figures_for  # noqa: E402
from colift.output.report import build_report  # noqa: E402


def _png2x_savefig(fig):
    """The encoding before: ``savefig`` at the report's dpi, decoded, quantised."""
    from PIL import Image

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=report_html.DPI)
    w, h = fig.get_size_inches()
    plt.close(fig)
    rgb = Image.open(io.BytesIO(buf.getvalue())).convert("RGB")
    out = io.BytesIO()
    rgb.quantize(colors=256, method=Image.Quantize.FASTOCTREE, dither=Image.Dither.NONE).save(
        out, format="PNG"
    )
    css = report_html.CSS_DPI
    return out.getvalue(), (float(w) * css, float(h) * css)


def _eager_makers(doc):
    """The figures before: every one built, the all-robots joint figures included."""
    return {stem: (lambda f=fig: f) for stem, fig in figures_for(doc).items()}


@contextmanager
def _before():
    saved = report_html._png2x, report_strategy.figure_makers
    report_html._png2x, report_strategy.figure_makers = _png2x_savefig, _eager_makers
    try:
        yield
    finally:
        report_html._png2x, report_strategy.figure_makers = saved
        plt.close("all")


@contextmanager
def _timed_encoding(box: list[float]):
    inner = report_html._png2x

    def timed(fig):
        t0 = time.perf_counter()
        try:
            return inner(fig)
        finally:
            box.append(time.perf_counter() - t0)

    report_html._png2x = timed
    try:
        yield
    finally:
        report_html._png2x = inner


def _build(sc, fps: float) -> tuple[float, float, str]:
    enc: list[float] = []
    with _timed_encoding(enc):
        t0 = time.perf_counter()
        text = build_report(sc, fps=fps)
        wall = time.perf_counter() - t0
    return wall, sum(enc), text


def _images(text: str) -> list[str]:
    return re.findall(r'src="data:image/png;base64,([^"]+)"', text)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="paper")
    ap.add_argument("--grid", type=int, default=101)
    ap.add_argument("--fps", type=float, default=5)
    args = ap.parse_args()
    sc = load_scenario(args.scenario).with_grid(args.grid)
    _build(sc, args.fps)  # warm-up: imports, URDF meshes, caches
    with _before():
        t_old, e_old, old = _build(sc, args.fps)
    t_new, e_new, new = _build(sc, args.fps)
    same = _images(old) == _images(new)
    print(f"colift report {args.scenario} --grid {args.grid} --fps {args.fps:g}")
    print(f"{'build':<34} {'wall [s]':>9} {'figures [s]':>12} {'page [MB]':>10}")
    print("-" * 68)
    for label, t, e, text in (
        ("before: savefig, eager joint figs", t_old, e_old, old),
        ("now: one draw, per-robot figs only", t_new, e_new, new),
    ):
        print(f"{label:<34} {t:>9.1f} {e:>12.1f} {len(text.encode()) / 1e6:>10.2f}")
    print(f"speed-up of the build {t_old / t_new:.2f}x; same PNG bytes: {'yes' if same else 'NO'}")
    print(f"({len(_images(new))} PNG figures per page)")


if __name__ == "__main__":
    main()
