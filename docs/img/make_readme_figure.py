"""The README's figure: phase plane of `paper`, strategy `none` against `optimal`.

Run from the repository root: .venv/bin/python docs/img/make_readme_figure.py
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from colift import load_scenario, plan  # noqa: E402

OUT = Path(__file__).with_name("paper-phase.png")


def main() -> None:
    sc = load_scenario("paper")  # 1001 grid points
    none, opt = plan(sc, "none"), plan(sc, "optimal")
    fig, ax = plt.subplots(figsize=(7.0, 3.6))
    ax.plot(none.s, none.mvc_common, color="0.55", lw=1.2, ls="--", label="common MVC, none")
    ax.plot(opt.s, opt.mvc_common, color="tab:green", lw=1.2, ls="--", label="common MVC, η free")
    for res, color in ((none, "0.2"), (opt, "tab:green")):
        label = f"ṡ(s), {res.strategy}: T = {res.traversal_time:.4f} s"
        ax.plot(res.s, res.sdot, color=color, lw=2, label=label)
    ax.set_xlabel("path parameter s [–]")
    ax.set_ylabel("ṡ [1/s]")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1.05 * max(opt.mvc_common.max(), none.mvc_common.max()))
    ax.set_title("paper: rest-to-rest profiles under the common MVC", fontsize=10)
    ax.legend(fontsize=8, loc="center", bbox_to_anchor=(0.5, 0.56), ncol=2, frameon=False)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(OUT, dpi=80)
    print(OUT)


if __name__ == "__main__":
    main()
