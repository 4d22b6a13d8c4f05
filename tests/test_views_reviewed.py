"""The closing review of issue 23: every figure of `paper`, `trio`, `ur5-pair` and
`panda-pair` looked at; what was still wrong is fixed and tested here on the data and
the geometry the figure draws, each test naming the one-line bug it catches."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from colift import load_scenario, plan  # noqa: E402
from colift.output.plot import fig_admissible, fig_torques, fig_velocities  # noqa: E402
from colift.results.document import result_to_dict  # noqa: E402

GRID = 41


@pytest.fixture(scope="module")
def docs():
    """Small grids: `paper` none (a long braking run on the s̈ band's lower edge) and
    `trio` (three robots; its braking run reaches s = 1), `ur5-pair` none (pairs from
    13.6 mm to 0.62 m apart)."""
    out = {}
    cases = (("paper", "none"), ("trio", "optimal"), ("trio", "none"), ("ur5-pair", "none"))
    for name, strategy in cases:
        res = plan(load_scenario(name).with_grid(GRID), strategy)
        assert res.ok, (name, strategy, res.message)
        out[name, strategy] = result_to_dict(res)
    return out


@pytest.mark.parametrize("figure", [fig_torques, fig_velocities])
def test_the_top_s_axis_sits_over_the_time_of_each_s(docs, figure):
    """Catches: the path-parameter axis on top of the joint panels drawn through s(t)
    while the time axis keeps matplotlib's 5 % margins (the secondary axis then spans
    [0, T] over the margins: s = 1 stood 14 px right of t = T, s = 0.5 5 px off)."""
    doc = docs["paper", "none"]
    s, t = np.asarray(doc["s"]), np.asarray(doc["t"])
    fig = figure(doc)
    fig.canvas.draw()
    panels = [ax for ax in fig.axes if ax.get_visible() and ax.child_axes]
    assert len(panels) == 6
    for ax in panels:
        sec = ax.child_axes[0]
        for sv in (0.0, 0.25, 0.5, 0.855, 1.0):
            t_of_s = float(np.interp(sv, s, t))  # the plan's own t(s), s increasing
            x_top = sec.transData.transform((sv, 0.0))[0]
            x_bottom = ax.transData.transform((t_of_s, 0.0))[0]
            assert x_top == pytest.approx(x_bottom, abs=0.5), (ax.get_title(), sv)
    plt.close(fig)


def _boxes_inside(fig, ax) -> list[str]:
    """The texts of ``ax`` whose drawn box leaves the axes (by more than 1 px)."""
    fig.canvas.draw()
    box = ax.get_window_extent()
    out = []
    for txt in ax.texts:
        bb = txt.get_window_extent()
        if bb.x0 < box.x0 - 1 or bb.x1 > box.x1 + 1 or bb.y0 < box.y0 - 1 or bb.y1 > box.y1 + 1:
            out.append(txt.get_text().replace("\n", " "))
    return out


@pytest.mark.parametrize("key", [("trio", "optimal"), ("trio", "none"), ("ur5-pair", "none")])
def test_band_edge_labels_stay_inside_the_axes(docs, key):
    """Catches: the label of the s̈ band's lower edge written under the axes' bottom
    spine (over the tick labels), or centred on a run that ends at s = 1 so that half
    of it hangs out of the right edge (`trio` none: `right.joint2 torque s 0.94–1.00`),
    or out of the left edge over the tick labels (`ur5-pair`'s run from s = 0)."""
    doc = docs[key]
    fig = fig_admissible(doc)
    ax = fig.axes[1]
    assert ax.texts, "no edge label on the s̈ band"
    assert _boxes_inside(fig, ax) == []
    plt.close(fig)


def test_clearance_keeps_the_nearest_pair_apart_from_the_required_line(docs):
    """Catches: a linear distance axis on `ur5-pair`, where the arm-arm pair's 0.62 m
    flattens the 13.6 mm arm-self pair onto the 10 mm clearance line (0.5 % of the axes
    apart), the nearest pair's name written past the right edge of the axes, and the
    legend inside the axes (on `panda-pair` it covered the required-clearance line)."""
    from colift.output.plot_clearance import clearance_profile, fig_clearance

    doc = docs["ur5-pair", "none"]
    _, curves = clearance_profile(doc)
    nearest = min(float(d.min()) for d in curves.values())
    assert nearest == pytest.approx(doc["clearance"]["min"], abs=1e-9)
    fig = fig_clearance(doc)
    ax = fig.axes[0]
    fig.canvas.draw()
    y_near = ax.transData.transform((0.5, nearest))[1]
    y_req = ax.transData.transform((0.5, doc["clearance"]["required"]))[1]
    assert (y_near - y_req) / ax.get_window_extent().height >= 0.04
    assert _boxes_inside(fig, ax) == []
    # the legend beside the axes, over no curve and not over the required line
    legend, box = ax.get_legend().get_window_extent(), ax.get_window_extent()
    assert legend.x0 >= box.x1 - 1, (legend, box)
    plt.close(fig)


def _early_peak(T: float) -> dict:
    """A profile shaped like `panda-pair`'s: on its MVC from s = 0.02, braking at the
    end; ``t`` from ``dt = 2 ds / (ṡ_k + ṡ_k+1)``."""
    s = np.linspace(0.0, 1.0, 201)
    sdot = (
        3.6
        * np.sqrt(np.clip(s / 0.02, 0, 1))
        * (1 - 0.4 * s)
        * np.sqrt(np.clip((1 - s) / 0.01, 0, 1))
    )
    dt = 2 * np.diff(s) / np.maximum(sdot[1:] + sdot[:-1], 1e-9)
    t = np.concatenate([[0.0], np.cumsum(dt)]) * T / np.sum(dt)
    return {"s": s.tolist(), "sdot": sdot.tolist(), "t": t.tolist(), "traversal_time": T}


def test_compare_profile_legends_cover_no_curve():
    """Catches: the ṡ(s) and ṡ(t) legends put in the upper left corner of the axes, where
    a profile that reaches its MVC at once (`panda-pair`, `ur5-pair`) has its peak."""
    from colift.output.plot_compare import _sdot_s, _sdot_t

    ok = {"none": _early_peak(0.3717), "optimal": _early_peak(0.3628)}
    for fig in (_sdot_s(ok, "early"), _sdot_t(ok)):
        fig.canvas.draw()
        legends = [*fig.legends, *(ax.get_legend() for ax in fig.axes)]
        boxes = [lg.get_window_extent() for lg in legends if lg is not None]
        assert boxes, "no legend"
        curves = [ln for ax in fig.axes for ln in ax.get_lines() if len(ln.get_xdata()) > 2]
        assert len(curves) == 2
        for ln in curves:
            pts = ln.get_transform().transform(np.asarray(ln.get_xydata()))
            for bb in boxes:
                inside = (
                    (pts[:, 0] > bb.x0)
                    & (pts[:, 0] < bb.x1)
                    & (pts[:, 1] > bb.y0)
                    & (pts[:, 1] < bb.y1)
                )
                assert not inside.any(), (ln.get_label(), pts[inside][:3])
        plt.close(fig)


@pytest.mark.parametrize("s_at", [0.0, 1.0])
def test_planar_cell_legend_hides_no_arm_and_no_base(docs, s_at):
    """Catches: the animation's and the report's cell picture legend drawn in the lower
    right corner of the axes, over `trio`'s right robot base at (3.8, 0)."""
    from colift.output.plot import robot_color

    doc = docs["trio", "optimal"]
    sc = load_scenario("trio").with_grid(GRID)
    s = np.asarray(doc["s"], dtype=float)
    q = [np.asarray(doc["q"][r.name], dtype=float) for r in sc.robots]
    stage = sc.kind.stage(sc, s, q, [robot_color(i) for i in range(len(q))])
    fig = plt.figure(figsize=(6.4, 5.4), layout="constrained")
    ax = stage.setup(fig, "trio")
    k = int(np.argmin(np.abs(s - s_at)))
    stage.pose(float(s[k]), [qi[k] for qi in q], "clock")
    fig.canvas.draw()
    boxes = [lg.get_window_extent() for lg in [*fig.legends, ax.get_legend()] if lg]
    assert boxes
    drawn = [ln for ln in ax.get_lines() if len(ln.get_xdata())]
    bases = [ln for ln in drawn if ln.get_marker() == "s"]
    assert len(bases) == len(sc.robots)  # one square per base
    for ln in drawn:
        pts = ax.transData.transform(np.asarray(ln.get_xydata(), dtype=float))
        for bb in boxes:
            inside = (
                (pts[:, 0] > bb.x0)
                & (pts[:, 0] < bb.x1)
                & (pts[:, 1] > bb.y0)
                & (pts[:, 1] < bb.y1)
            )
            assert not inside.any(), (ln.get_label(), ln.get_xydata()[inside][:2])
    plt.close(fig)


def _rects_in_chromium(html_path, width: int) -> tuple[dict, dict]:
    import os
    import shutil

    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        if os.environ.get("COLIFT_REQUIRE_BROWSER"):
            pytest.fail("chromium is required (COLIFT_REQUIRE_BROWSER) but not installed")
        pytest.skip("chromium not installed")
    from playwright.sync_api import sync_playwright

    box = (
        "(e) => { const r = e.getBoundingClientRect();"
        " return {l: r.left, r: r.right, t: r.top, b: r.bottom}; }"
    )
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=exe, args=["--no-sandbox", "--disable-gpu"])
        try:
            page = browser.new_page(viewport={"width": width, "height": 500})
            page.goto(html_path.as_uri())
            page.wait_for_function("() => window.colift !== undefined")
            title = page.eval_on_selector("#colift-title", box)
            controls = page.eval_on_selector(".dg.main .close-button", box)
        finally:
            browser.close()
    return title, controls


@pytest.mark.parametrize("width", [358, 1000])
def test_3d_view_title_clear_of_the_viewer_controls(docs, tmp_path, width):
    """Catches: the 3-D view's title (scenario, strategy, T, the robots' colours) under
    meshcat's "Open Controls" bar in the report's iframe on a phone (358 px wide)."""
    from colift.output.view3d import view_html

    page = tmp_path / "view.html"
    page.write_text(view_html(docs["paper", "none"]))
    title, controls = _rects_in_chromium(page, width)
    assert controls["r"] - controls["l"] > 100 and controls["b"] - controls["t"] > 10  # the bar
    apart = (
        title["r"] <= controls["l"]
        or controls["r"] <= title["l"]
        or title["b"] <= controls["t"]
        or controls["b"] <= title["t"]
    )
    assert apart, (title, controls)


def test_a_band_edge_run_without_a_binding_row_names_the_nearest_one(docs):
    """Catches: `paper` none's braking run on the s̈ band's lower edge left unlabelled
    (at 41 points no row is within 0.1 % of its limit there: left.joint2 peaks at
    99.5 %), or named by a row other than the one nearest its limit, or with its use
    wrong. The run and the use are recomputed here from the document's s̈, band and
    torques."""
    doc = docs["paper", "none"]
    s = np.asarray(doc["s"], dtype=float)
    u = np.append(np.asarray(doc["sddot"], dtype=float), doc["sddot_end"])
    lo = np.asarray(doc["sddot_range"]["min"], dtype=float)
    hi = np.asarray(doc["sddot_range"]["max"], dtype=float)
    on_low = np.abs(u - lo) <= 1e-3 * (np.abs(hi - lo) + np.abs(u)) + 1e-12
    k = np.flatnonzero(on_low)
    assert k.size >= 3 and s[k[0]] > 0.8 and s[k[-1]] == 1.0  # the braking run
    use = {
        f"{r}.joint{j + 1} torque": np.abs(np.asarray(doc["torques"][r])[k, j])
        / doc["torque_limits"][r][j]
        for r in doc["torques"]
        for j in range(3)
    }
    row = max(use, key=lambda n: use[n].max())
    assert 0.99 < use[row].max() < 0.999  # near its limit, yet not within 0.1 %
    fig = fig_admissible(doc)
    notes = [t.get_text() for t in fig.axes[1].texts]
    plt.close(fig)
    start = 0.5 * (s[k[0] - 1] + s[k[0]])  # the run begins half-way to the previous point
    assert f"{row} at {100 * use[row].max():.1f} %\ns {start:.2f}–1.00" in notes, notes
