"""Figures that cannot mislead (issue 12 §2): one test per defect a program can see.

Each test names the planted bug it catches in its docstring.
"""

from __future__ import annotations

import json
import math

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.collections import Collection  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from colift import load_scenario, plan  # noqa: E402
from colift.cli import build_parser, main, summary  # noqa: E402
from colift.output.plot import (
    STEP_COLOR,
    compare_figures,
    fig_fuzzy_sets,
    fig_tradeoff,
    figures_for,
)
from colift.planning.diagnostics import STEP_FRACTION, find_steps  # noqa: E402
from colift.results.document import read_result, result_to_dict, validate_result  # noqa: E402
from colift.topp.rows import sddot_bounds  # noqa: E402

GRID = 201


@pytest.fixture(scope="module")
def results():
    sc = load_scenario("paper").with_grid(GRID)
    return {name: plan(sc, name) for name in ("none", "optimal", "fuzzy")}


@pytest.fixture(scope="module")
def docs(results):
    return {name: result_to_dict(r) for name, r in results.items()}


# ---------------------------------------------------------------- helpers


def _display_points(artist) -> np.ndarray:
    """The artist's data in display coordinates, (k, 2)."""
    if isinstance(artist, Line2D):
        xy = np.asarray(artist.get_xydata(), dtype=float)
        return artist.get_transform().transform(xy) if xy.size else np.zeros((0, 2))
    if isinstance(artist, Collection):
        tr = artist.get_transform()
        pts = [tr.transform(p.vertices) for p in artist.get_paths() if len(p.vertices)]
        return np.concatenate(pts) if pts else np.zeros((0, 2))
    if isinstance(artist, Patch):
        return artist.get_transform().transform(artist.get_path().vertices)
    raise TypeError(type(artist))


def _labelled(fig):
    """(axes, artist, label) of every artist a legend can list."""
    for ax in fig.axes:
        for a in [*ax.get_lines(), *ax.collections, *ax.patches]:
            lab = a.get_label()
            if lab and not lab.startswith("_"):
                yield ax, a, lab
        for c in ax.containers:  # bar charts: the label sits on the container
            lab = c.get_label()
            if lab and not lab.startswith("_"):
                for a in c:
                    yield ax, a, lab


def _legend_labels(fig) -> list[str]:
    legends = [ax.get_legend() for ax in fig.axes if ax.get_legend()] + list(fig.legends)
    return [t.get_text() for lg in legends for t in lg.get_texts()]


def _inside(ax, pts: np.ndarray) -> bool:
    bb = ax.bbox
    ok = np.isfinite(pts).all(axis=1)
    pts = pts[ok]
    tol = 1.0  # px
    return bool(
        np.any(
            (pts[:, 0] >= bb.x0 - tol)
            & (pts[:, 0] <= bb.x1 + tol)
            & (pts[:, 1] >= bb.y0 - tol)
            & (pts[:, 1] <= bb.y1 + tol)
        )
    )


def assert_legends_visible(fig, where: str) -> None:
    fig.canvas.draw()
    arts = list(_labelled(fig))
    for label in _legend_labels(fig):
        cands = [(ax, a) for ax, a, lab in arts if lab == label]
        assert cands, f"{where}: legend entry {label!r} has no artist"
        assert any(_inside(ax, _display_points(a)) for ax, a in cands), (
            f"{where}: legend lists {label!r} but none of its data lies inside the axes"
        )


def _all_figures(docs):
    for name, doc in docs.items():
        for stem, fig in figures_for(doc).items():
            yield f"{name}/{stem}", fig
    for stem, fig in compare_figures(docs).items():
        yield stem, fig


# ---------------------------------------------------------------- legends


def test_every_legend_entry_has_data_inside_the_axes(docs):
    """Catches: the phase plot's y-axis stopping at 1.15 × the common MVC (the left
    robot's MVC at 8–10 cut off while listed), or any curve drawn off-axes."""
    n = 0
    for where, fig in _all_figures(docs):
        assert_legends_visible(fig, where)
        n += len(_legend_labels(fig))
        plt.close(fig)
    assert n > 40  # the test looked at legends at all


def test_the_legend_check_catches_a_clipped_curve(docs):
    """The check above fails on the original defect (ylim too low in the phase plot)."""
    fig = figures_for(docs["none"])["phase"]
    fig.axes[0].set_ylim(0, 1.15 * max(docs["none"]["mvc"]["common"]))
    with pytest.raises(AssertionError, match="left robot MVC"):
        assert_legends_visible(fig, "planted")
    plt.close(fig)


def test_fuzzy_sets_legend_covers_no_peak():
    """Catches: the legend placed inside the axes over the peaks (``loc="upper center"``)."""
    fig = fig_fuzzy_sets()
    fig.canvas.draw()
    legends = [ax.get_legend() for ax in fig.axes if ax.get_legend()] + list(fig.legends)
    assert legends
    for lg in legends:
        box = lg.get_window_extent()
        for line in fig.axes[0].get_lines():
            pts = _display_points(line)
            inside = (
                (pts[:, 0] > box.x0)
                & (pts[:, 0] < box.x1)
                & (pts[:, 1] > box.y0)
                & (pts[:, 1] < box.y1)
            )
            assert not inside.any(), f"legend covers {line.get_label()}"
    plt.close(fig)


# ---------------------------------------------------------------- hidden curves


def _distinguishable(a: Line2D, b: Line2D) -> bool:
    wa, wb = a.get_linewidth(), b.get_linewidth()
    return a.get_linestyle() != b.get_linestyle() or max(wa, wb) >= 1.5 * min(wa, wb)


def _coincide(a: Line2D, b: Line2D, span: float) -> bool:
    xa, ya = (np.asarray(v, dtype=float) for v in a.get_data())
    xb, yb = (np.asarray(v, dtype=float) for v in b.get_data())
    if xa.shape != xb.shape or xa.size < 10 or not np.allclose(xa, xb):
        return False
    return bool(np.mean(np.abs(ya - yb) <= 0.01 * span) >= 0.5)


@pytest.mark.parametrize("stem", ["mvc", "phase", "wrenches"])
def test_coincident_curves_stay_visible(docs, stem):
    """Catches: left and right drawn in one style (they hide each other in ``wrenches``),
    the right robot's MVC drawn like the common MVC on top of it."""
    checked = 0
    for name, doc in docs.items():
        fig = figures_for(doc)[stem]
        for ax in fig.axes:
            lo, hi = ax.get_ylim()
            lines = [ln for ln in ax.get_lines() if np.size(ln.get_xdata()) >= 10]
            for i, a in enumerate(lines):
                for b in lines[i + 1 :]:
                    if _coincide(a, b, hi - lo):
                        checked += 1
                        assert _distinguishable(a, b), (
                            f"{name}/{stem}: {a.get_label()!r} hides {b.get_label()!r}"
                        )
        plt.close("all")
    assert checked > 0  # paper has coincident curves in each of these figures


def test_a_panel_of_zeros_says_so(docs):
    """Catches: the none strategy's internal-wrench row shown as a flat line on a
    ±0.055 axis of rounding noise, with nothing saying it is identically zero."""
    fig = figures_for(docs["none"])["wrenches"]
    plt.close("all")
    zero_axes = [
        ax
        for ax in fig.axes
        if ax.get_lines()
        and all(np.all(np.asarray(ln.get_ydata(), dtype=float) == 0) for ln in ax.get_lines())
    ]
    assert len(zero_axes) == 3
    for ax in zero_axes:
        assert any("≡ 0" in t.get_text() for t in ax.texts), ax.get_title()
        lo, hi = ax.get_ylim()
        assert hi - lo >= 1.0
    plt.close(fig)


# ---------------------------------------------------------------- what "common" means


def test_optimal_robot_curves_are_not_called_bounds(docs, results):
    """Catches: for optimal, robot curves (η frozen to the plan's) below the common MVC
    labelled as plain 'robot MVC', and a summary that reads like an envelope."""
    doc = docs["optimal"]
    common = np.asarray(doc["mvc"]["common"])
    fig = figures_for(doc)["mvc"]
    for name in ("left", "right"):
        robot = np.asarray(doc["mvc"]["robots"][name])
        assert np.any(robot < common - 1e-6)  # the situation that misleads
        labels = [lab for _, _, lab in _labelled(fig) if lab.startswith(f"{name} robot alone")]
        assert labels and "no bound" in labels[0] and "frozen" in labels[0]
    plt.close(fig)
    text = summary(results["optimal"])
    assert "η chosen at every ṡ" in text and "not bounds of the common MVC" in text
    assert "≤ both at every s" in summary(results["none"])


# ---------------------------------------------------------------- admissible s̈


def test_admissible_sddot_figure_and_data(docs, results):
    """Catches: no figure of the admissible s̈ / controllable sets; s̈ bounds computed
    with swapped sides; the result JSON losing them."""
    for name, res in results.items():
        lo, hi = res.sddot_range.T
        u = np.append(res.sddot, res.sddot_end)
        scale = 1e-6 * (1 + np.abs(u))
        assert np.all(u >= lo - scale) and np.all(u <= hi + scale), name
        assert np.all(lo < hi), name
        # time-optimal: s̈ sits on an edge of the band (accelerate or brake)
        edge = np.minimum(np.abs(u - lo), np.abs(u - hi)) <= 1e-6 * (1 + np.abs(u))
        assert edge.mean() > 0.9, name
        K_lo, K_hi = res.controllable
        assert np.all(np.sqrt(np.maximum(K_hi, 0)) <= res.mvc_common + 1e-6)
        assert np.all(res.sdot**2 <= K_hi + 1e-6 * (1 + K_hi))
        fig = figures_for(docs[name])["admissible"]
        labels = _legend_labels(fig)
        assert "controllable set K(s)" in labels and "admissible s̈ at the planned ṡ" in labels
        assert "[1/s²]" in fig.axes[1].get_ylabel()
        plt.close("all")


def test_sddot_bounds_of_two_rows():
    """A hand-checked case: 2 s̈ + x − 4 ≤ 0 and −s̈ − 3 ≤ 0 at x = 2 → s̈ ∈ [−3, 1]."""
    gu = np.array([[2.0, -1.0]])
    gx = np.array([[1.0, 0.0]])
    g0 = np.array([[-4.0, -3.0]])
    assert sddot_bounds(gu, gx, g0, np.array([2.0])).tolist() == [[-3.0, 1.0]]


def test_old_result_files_without_the_new_keys_still_load(tmp_path, docs):
    doc = dict(docs["none"])
    doc.pop("controllable_sets")
    doc.pop("sddot_range")
    validate_result(doc)
    assert "admissible" not in figures_for(doc)
    plt.close("all")
    p = tmp_path / "new.json"
    p.write_text(json.dumps(docs["none"]))
    assert "controllable_sets" in read_result(p)
    bad = dict(docs["none"], controllable_sets={"lo": [1.0], "hi": [1.0]})
    with pytest.raises(Exception, match="controllable_sets.lo"):
        validate_result(bad)


# ---------------------------------------------------------------- steps


def test_steps_are_warned_and_marked(docs, results):
    """Catches: optimal's internal force flipping by ~740 N in one grid step and the
    torque jump at the accel→brake switch going unreported in warnings and figures."""
    w = results["optimal"].warnings
    assert any(x.startswith("internal force steps") for x in w), w
    assert any(x.startswith("joint torque steps") and "accel→brake" in x for x in w), w
    fig = figures_for(docs["optimal"])["wrenches"]
    marks = [ln for ax in fig.axes for ln in ax.get_lines() if ln.get_color() == STEP_COLOR]
    assert marks and any(abs(ln.get_xdata()[0] - 0.055) < 0.01 for ln in marks)
    plt.close(fig)
    fig = figures_for(docs["optimal"])["torques"]
    assert any(ln.get_color() == STEP_COLOR for ax in fig.axes for ln in ax.get_lines())
    plt.close("all")


def test_find_steps_threshold():
    """A step just above STEP_FRACTION of the limit is found, one just below is not."""
    s = np.linspace(0, 1, 5)
    tau = np.zeros((1, 5, 3))
    tau[0, 3:, 0] = (STEP_FRACTION + 0.01) * 100.0
    tau[0, 2:, 1] = (STEP_FRACTION - 0.01) * 100.0
    steps = find_steps(
        s,
        ["a"],
        tau,
        np.array([[100.0, 100.0, 100.0]]),
        np.zeros((1, 5, 3)),
        (10.0, "f"),
        (10.0, "m"),
    )
    assert [(st.where, st.i) for st in steps] == [("a.joint1", 2)]


# ---------------------------------------------------------------- one axes for all


def test_compare_overlays_every_strategy(docs, tmp_path):
    """Catches: no figure comparing strategies on one axes; a strategy left out."""
    figs = compare_figures(docs)
    assert set(figs) == {"compare_sdot_s", "compare_sdot_t", "compare_mvc", "compare_torque_use"}
    for stem in ("compare_sdot_s", "compare_sdot_t", "compare_mvc"):
        labels = _legend_labels(figs[stem])
        assert all(any(lab.startswith(f"{n} ") for lab in labels) for n in docs), (stem, labels)
    bars = figs["compare_torque_use"].axes[0].patches
    assert len(bars) == 6 * len(docs)
    use = docs["none"]["peak_torque_use"]["left"][1]
    assert any(abs(b.get_height() - 100 * use) < 1e-6 for b in bars)
    for f in figs.values():
        plt.close(f)
    out = tmp_path / "cmp"
    assert main(["compare", "paper", "--grid", "51", "--plots", str(out)]) in (0, 1)
    assert (out / "compare_sdot_t.png").stat().st_size > 1000


def test_tradeoff_reaches_the_unlimited_optimum_with_references():
    """Catches: the curve stopping at 200 N while the unlimited optimum uses 379 N, no
    none/fuzzy reference lines, no word on the free internal moments."""
    from colift.output.report import tradeoff_limits
    from colift.planning.analysis import TradeoffPoint

    assert tradeoff_limits(379.0)[-2:] == (400.0, math.inf)
    pts = [
        TradeoffPoint(0.0, "ok", 0.53, 0.0, 150.0),
        TradeoffPoint(200.0, "ok", 0.48, 200.0, 150.0),
        TradeoffPoint(400.0, "ok", 0.477, 379.0, 150.0),
        TradeoffPoint(math.inf, "ok", 0.477, 379.0, 150.0),
    ]
    fig = fig_tradeoff(pts, {"none": 0.733, "fuzzy": 0.757})
    labels = _legend_labels(fig)
    assert any(lab.startswith("none:") for lab in labels)
    assert any(lab.startswith("fuzzy:") for lab in labels)
    assert any("379 N" in lab for lab in labels)
    assert fig.axes[0].get_xlim()[1] >= 379.0
    assert "internal moments stay free" in fig.axes[0].get_title()
    assert_legends_visible(fig, "tradeoff")
    plt.close(fig)


# ---------------------------------------------------------------- animation


def test_one_default_fps_and_slow_motion(tmp_path, docs):
    """Catches: animate and report defaulting to different frame rates; a missing
    slow-motion factor."""
    import io

    from PIL import Image

    from colift.output.animate import DEFAULT_FPS, animation_gif

    p = build_parser()
    assert p.parse_args(["animate", "x.json"]).fps == DEFAULT_FPS
    assert p.parse_args(["report", "paper"]).fps == DEFAULT_FPS
    T = docs["none"]["traversal_time"]
    im = Image.open(io.BytesIO(animation_gif(docs["none"], fps=20, hold=0.2, slow=2)))
    total = 0
    for k in range(im.n_frames):
        im.seek(k)
        total += im.info["duration"]
    d = 0.05
    assert total == pytest.approx(1000 * d * len(np.arange(0, 2 * T + 0.2 + 1e-12, d)), abs=1)
