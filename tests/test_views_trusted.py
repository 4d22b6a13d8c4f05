"""Views an engineer trusts (issue 23): each test reads the data a figure draws and
checks it against the result document's own arrays, computed here independently of
the plotting code, and names the planted one-line bug it catches."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402

from colift import load_scenario, plan  # noqa: E402
from colift.output.plot import (  # noqa: E402
    compare_figures,
    fig_mvc,
    fig_phase,
    fig_torques,
    fig_velocities,
    figures_for,
)
from colift.planning.analysis import compare_row  # noqa: E402
from colift.results.document import result_to_dict  # noqa: E402

GRID = 41


@pytest.fixture(scope="module")
def plans():
    """Small grids of the scenarios the issue names: ur5-pair (velocity-bound), trio
    (η frozen curves under the profile), panda-pair (locked joint 7), paper."""
    out = {}
    for name, strategies in (
        ("ur5-pair", ("none", "optimal")),
        ("trio", ("optimal",)),
        ("panda-pair", ("optimal",)),
        ("paper", ("none", "optimal")),
    ):
        sc = load_scenario(name).with_grid(GRID)
        for st in strategies:
            res = plan(sc, st)
            assert res.ok, (name, st, res.message)
            out[name, st] = (res, result_to_dict(res))
    return out


def _close(fig):
    plt.close(fig)


def _at_limit(values: np.ndarray, limit: float) -> np.ndarray:
    return np.abs(values) >= 0.999 * limit


# ---------------------------------------------------------------- item 2


def test_phase_plane_of_optimal_draws_no_frozen_robot_curve(plans):
    """Catches: the η-frozen robot curves drawn on optimal's phase plane (on trio the
    right robot's lies at ṡ = 0 under the profile and reads as a broken limit)."""
    _, doc = plans["trio", "optimal"]
    fig = fig_phase(doc)
    drawn = [np.asarray(ln.get_ydata(), dtype=float) for ln in fig.axes[0].get_lines()]
    for name, curve in doc["mvc"]["robots"].items():
        curve = np.asarray(curve, dtype=float)
        assert not any(d.shape == curve.shape and np.allclose(d, curve) for d in drawn), name
    _close(fig)


def test_mvc_figure_puts_frozen_curves_on_a_grey_panel_of_their_own(plans):
    """Catches: the frozen curves back on the main MVC axes, or drawn in robot colours
    (which read as the robots' limits)."""
    _, doc = plans["trio", "optimal"]
    fig = fig_mvc(doc)
    main, diag = fig.axes[0], fig.axes[1]
    for name, curve in doc["mvc"]["robots"].items():
        curve = np.asarray(curve, dtype=float)

        def same(ln, c=curve):
            y = np.asarray(ln.get_ydata(), dtype=float)
            return y.shape == c.shape and np.allclose(y, c)

        assert not any(same(ln) for ln in main.get_lines()), name
        hits = [ln for ln in diag.get_lines() if same(ln)]
        assert len(hits) == 1 and hits[0].get_color() == "#777777", name
        assert "no bound" in hits[0].get_label()
    assert "not a limit" in diag.get_title()
    _close(fig)


# ---------------------------------------------------------------- item 3


def test_velocity_figure_draws_qd_with_its_limits_and_peak(plans):
    """Catches: the velocity panels drawing torques (or another joint's column), the
    limit lines at the torque limit, a peak use over the wrong limit."""
    res, doc = plans["ur5-pair", "optimal"]
    fig = fig_velocities(doc, "right")
    V = np.asarray(doc["velocity_limits"]["right"], dtype=float)
    qd = np.asarray(doc["qd"]["right"], dtype=float)
    panels = [ax for ax in fig.axes if ax.get_visible() and ax.get_lines()]
    assert len(panels) == qd.shape[1]
    for j, ax in enumerate(panels):
        curve = [ln for ln in ax.get_lines() if len(ln.get_ydata()) == qd.shape[0]]
        np.testing.assert_array_equal(curve[0].get_ydata(), qd[:, j])
        levels = sorted(
            {float(ln.get_ydata()[0]) for ln in ax.get_lines() if len(ln.get_ydata()) == 2}
        )
        assert levels == [-V[j], V[j]]
        assert f"{100 * np.abs(qd[:, j]).max() / V[j]:.1f} % of {V[j]:g} rad/s" in ax.get_title()
    _close(fig)
    assert "velocities" in figures_for(doc)
    plt.close("all")


def test_compare_row_has_the_peak_velocity_use(plans):
    """Catches: a velocity-use column from the torque use, or one invented (not None)
    for a scenario without velocity limits."""
    res, doc = plans["ur5-pair", "optimal"]
    row = compare_row(res, None, 0.0)
    expect = max(
        100 * np.max(np.abs(np.asarray(doc["qd"][n])) / np.asarray(doc["velocity_limits"][n]))
        for n in doc["qd"]
    )
    assert row.peak_velocity_use == pytest.approx(expect, rel=1e-12)
    assert expect > 99.9  # ur5-pair is velocity-bound
    res_p, _ = plans["paper", "optimal"]
    assert compare_row(res_p, None, 0.0).peak_velocity_use is None


# ---------------------------------------------------------------- item 4


def test_binding_map_fills_where_the_velocity_row_is_at_its_limit(plans):
    """Catches: a binding map that fills a row where it is not within 0.1 % of its limit
    (a wrong tolerance, a shifted column), or omits a binding row."""
    _, doc = plans["ur5-pair", "optimal"]
    fig = fig_phase(doc)
    bmap = fig.axes[1]
    labels = [t.get_text() for t in bmap.get_yticklabels()]
    s = np.asarray(doc["s"])
    edges = np.concatenate([[s[0]], 0.5 * (s[1:] + s[:-1]), [s[-1]]])
    bars = [c for c in bmap.collections if isinstance(c, PolyCollection)]
    assert len(bars) == len(labels)
    for robot in ("left", "right"):
        V = np.asarray(doc["velocity_limits"][robot])
        qd = np.asarray(doc["qd"][robot])
        for j, jn in enumerate(
            ("shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3")
        ):
            at = _at_limit(qd[:, j], V[j])
            row = [
                k for k, lab in enumerate(labels) if lab.startswith(f"{robot}.{jn}_joint velocity")
            ]
            assert bool(row) == bool(at.any()), (robot, jn)
            if row:
                filled = sum(float(np.ptp(p.vertices[:, 0])) for p in bars[row[0]].get_paths())
                expect = float(np.sum((edges[1:] - edges[:-1])[at]))
                assert filled == pytest.approx(expect, abs=1e-12), (robot, jn)
    _close(fig)


def test_common_mvc_is_labelled_by_the_velocity_row_that_makes_it(plans):
    """Catches: no labels on the MVC, or a label naming a row that is not at its limit
    where the plan runs on the MVC (e.g. the row of the smallest use)."""
    _, doc = plans["ur5-pair", "optimal"]
    fig = fig_phase(doc)
    notes = [t.get_text() for t in fig.axes[0].texts]
    _close(fig)
    named = [n for n in notes if " velocity" in n]
    assert named, notes
    s = np.asarray(doc["s"])
    sdot, mvc = np.asarray(doc["sdot"]), np.asarray(doc["mvc"]["common"])
    for note in named:
        row, span = note.split("\n")
        robot, rest = row.split(".", 1)
        joint = rest.split(" ")[0]
        a, b = (float(v) for v in span[2:].split("–"))
        j = [
            lab.split(".", 1)[1]
            for lab in load_scenario("ur5-pair").index.labels
            if lab.startswith(robot + ".")
        ].index(joint)
        inside = (s > a) & (s < b)
        assert np.all(sdot[inside] >= 0.999 * mvc[inside])  # on the MVC there
        V = doc["velocity_limits"][robot][j]
        assert np.all(_at_limit(np.asarray(doc["qd"][robot])[inside, j], V)), note


def test_torque_titles_state_the_share_at_the_limit(plans):
    """Catches: every joint that touches its limit once titled bold 'binding' (the old
    figure), or a share computed over grid points instead of time."""
    _, doc = plans["trio", "optimal"]
    fig = fig_torques(doc, "middle")
    t = np.asarray(doc["t"])
    tau = np.asarray(doc["torques"]["middle"])
    U = np.asarray(doc["torque_limits"]["middle"])
    T = t[-1] - t[0]
    panels = [ax for ax in fig.axes if ax.get_visible() and ax.get_lines()]
    for j, ax in enumerate(panels):
        at = _at_limit(tau[:, j], U[j]).astype(float)
        share = float(np.sum(np.diff(t) * 0.5 * (at[1:] + at[:-1]))) / T
        title = ax.get_title()
        if at.any():
            assert f"at the limit {100 * share:.0f} % of T ({share * T:.3f} s)" in title
        else:
            assert "never at the limit" in title
        assert (ax.title.get_fontweight() == "bold") == (share >= 0.1), title
    _close(fig)


# ---------------------------------------------------------------- item 8


def test_panda_torque_figure_says_the_locked_joint_is_not_checked(plans):
    """Catches: the locked joint 7 silently left out of the torque figure."""
    _, doc = plans["panda-pair", "optimal"]
    fig = fig_torques(doc, "left")
    title = fig.get_suptitle()
    assert "panda_joint7" in title and "NOT checked" in title
    _close(fig)
    _, ur5 = plans["ur5-pair", "optimal"]
    fig = fig_torques(ur5, "left")
    assert "Locked" not in fig.get_suptitle()
    _close(fig)


# ---------------------------------------------------------------- item 11


def test_change_bands_are_coloured_by_direction_and_empty_ones_unlisted(plans):
    """Catches: one colour for a raised and a lowered MVC, or a legend entry for a band
    with nothing in it."""
    _, doc = plans["paper", "optimal"]
    none = np.asarray(plans["paper", "none"][1]["mvc"]["common"])
    common = np.asarray(doc["mvc"]["common"])
    fig = fig_mvc(doc)
    labels = [c.get_label() for c in fig.axes[0].collections]
    up, down = bool(np.any(common > none * (1 + 1e-6))), bool(np.any(common < none * (1 - 1e-6)))
    assert ("common MVC raised against none" in labels) == up
    assert ("common MVC lowered against none" in labels) == down
    assert up  # optimal raises the paper's common MVC
    _close(fig)


# ---------------------------------------------------------------- item 1


def test_fuzzy_figure_says_when_e_after_equals_e_before():
    """Catches: no word on the figure when ζ leaves e unchanged (ur5-pair: the MVCs are
    velocity-bound), or the word shown where the iteration did change e (paper)."""
    from colift.output.plot import fig_fuzzy

    for name, same in (("ur5-pair", True), ("paper", False)):
        doc = result_to_dict(plan(load_scenario(name).with_grid(GRID), "fuzzy"))
        data = doc["strategy_data"]
        before, after = np.asarray(data["e_before"]), np.asarray(data["e_after"])
        assert bool(np.array_equal(before, after)) == same, name
        fig = fig_fuzzy(doc)
        title = fig.axes[0].get_title()
        assert ("e after = e before at every s" in title) == same, (name, title)
        assert ("e after = e before" in title) == same, (name, title)  # no note for 1 point
        if same:
            assert np.abs(np.asarray(data["zeta"])).max() > 1.0  # ζ moved, e did not
            assert "joint velocities" in title
        _close(fig)


# ---------------------------------------------------------------- item 5


def _tp(limit, T, used):
    from colift.planning.analysis import TradeoffPoint

    return TradeoffPoint(limit, "ok", T, used, 8.0)


def test_tradeoff_draws_the_scenarios_limit_its_plan_and_greys_the_rest():
    """Catches: the scenario's own limit and plan missing, points above the limit drawn
    as allowed, no speed-up against none, a y axis spanning only the 1 % of the data,
    spatial axes naming only fx and fy."""
    import math

    from colift.output.plot_compare import scenario_tradeoff

    sc = load_scenario("ur5-pair")
    assert sc.limits.internal_force == 40.0
    pts = [_tp(0.0, 0.3317, 0.0), _tp(25.0, 0.3295, 25.0), _tp(40.0, 0.3294, 40.0)]
    pts += [_tp(100.0, 0.3291, 100.0), _tp(math.inf, 0.3286, 228.0)]
    t_none = 0.3349
    fig = scenario_tradeoff(sc, pts, {"none": t_none})
    ax = fig.axes[0]
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    allowed = lines["optimal, internal_force limit"]
    assert list(allowed.get_xdata()) == [0.0, 25.0, 40.0]
    grey = [ln for lab, ln in lines.items() if "not allowed" in lab and "no limit" not in lab]
    assert list(grey[0].get_xdata()) == [40.0, 100.0] and grey[0].get_color() == "#aaaaaa"
    own = [ln for lab, ln in lines.items() if lab.startswith("the scenario's own plan")]
    assert list(own[0].get_xdata()) == [40.0] and list(own[0].get_ydata()) == [0.3294]
    assert f"({t_none / 0.3294:.3f}× none)" in own[0].get_label()
    assert any(ln.get_xdata()[0] == 40.0 and ln.get_linestyle() == ":" for ln in ax.get_lines())
    lo, hi = ax.get_ylim()
    assert hi - lo >= 0.1 * t_none
    assert "|fz|" in ax.get_xlabel()
    _close(fig)
    paper = scenario_tradeoff(load_scenario("paper"), pts, {"none": t_none})
    assert "|fz|" not in paper.axes[0].get_xlabel()
    assert not any("own plan" in ln.get_label() for ln in paper.axes[0].get_lines())
    _close(paper)


def test_cli_tradeoff_writes_the_figure(tmp_path):
    """Catches: `colift tradeoff` writing the table but not the figure."""
    from colift.cli import main

    base = tmp_path / "t"
    args = ["tradeoff", "paper", "--grid", "21", "--internal-force", "0,inf", "-o", str(base)]
    assert main(args) == 0
    assert (tmp_path / "t.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert b"<svg" in (tmp_path / "t.svg").read_bytes()[:400]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.csv", "t.json", "t.png", "t.svg"]


# ---------------------------------------------------------------- item 6


def test_compare_mvc_overlays_each_profile_with_its_peak_use(plans):
    """Catches: the MVC comparison without the profiles (inviting the MVC area as the
    reason for a speed-up), or a peak ṡ/MVC in the legend not from the data drawn."""
    docs = {st: doc for (name, st), (_, doc) in plans.items() if name == "paper"}
    fig = compare_figures(docs)["compare_mvc"]
    lines = {
        ln.get_label(): np.asarray(ln.get_ydata(), dtype=float) for ln in fig.axes[0].get_lines()
    }
    for st, doc in docs.items():
        sdot, mvc = np.asarray(doc["sdot"]), np.asarray(doc["mvc"]["common"])
        peak = 100 * np.max(sdot[mvc > 0] / mvc[mvc > 0])
        label = f"{st} ṡ(s): peak ṡ/MVC {peak:.0f} %"
        assert label in lines, (label, list(lines))
        np.testing.assert_array_equal(lines[label], sdot)
    plt.close("all")


# ---------------------------------------------------------------- item 7


def _row(strategy, T, t_none):
    from colift.planning.analysis import CompareRow

    return CompareRow(strategy, "ok", T, t_none / T, 1.0, 0.1, 50.0, 0.0, 0.0, 90.0, 0.01, "ok")


def test_report_notes_use_a_tolerance_and_say_why_fuzzy_is_missing():
    """Catches: 'fuzzy is slower (0.3348 s against 0.3348 s)' for a 1e-6 s difference,
    a slower note that rounds both times alike, trio's missing fuzzy left unexplained."""
    from colift.output.report import _strategies

    sc = load_scenario("paper")
    t_none = 0.33477378
    rows = [_row("none", t_none, t_none), _row("fuzzy", t_none + 1.2e-6, t_none)]
    rows.append(_row("optimal", 0.33480, t_none))  # 0.0078 % slower: equal too
    text = "".join(_strategies(rows, {r.strategy: ("PASS", "") for r in rows}, False, sc))
    assert "slower" not in text
    assert text.count("equal within 0.01 %") == 2
    rows[2] = _row("optimal", 0.33484, t_none)  # 0.0197 % slower
    text = "".join(_strategies(rows, {r.strategy: ("PASS", "") for r in rows}, False, sc))
    assert "<b>optimal</b> is slower" in text and "0.33484 s against 0.334774 s" in text
    trio = load_scenario("trio")
    text = "".join(_strategies(rows[:1], {"none": ("PASS", "")}, False, trio))
    assert "<b>fuzzy</b> is not run" in text and "3 robots" in text
    assert "<b>optimal</b> is not run" in text  # not in the rows given


def test_definitions_fit_the_scenario_and_limits_have_units():
    """Catches: definitions that assume two planar robots (ṡ₁max − ṡ₂max, |fx|, |fy|
    and |n| only) on trio and ur5-pair, limits without units."""
    from colift.output.report import _scenario_table, definitions

    trio = dict(definitions(load_scenario("trio")))
    assert "ṡ₁max − ṡ₂max" not in trio["mean |e|"] and "3 robots" in trio["mean |e|"]
    ur5 = load_scenario("ur5-pair")
    spatial = dict(definitions(ur5))
    assert "|fz|" in spatial["peak internal force / moment"]
    assert "|nz|" in spatial["peak internal force / moment"]
    assert "ṡ₁max − ṡ₂max" in spatial["mean |e|"]
    assert "internal_force 40 N, internal_moment 8 N·m" in _scenario_table(ur5)


def test_finding_line_names_what_binds_for_how_long(plans):
    """Catches: a findings line that does not name the velocity rows that bound ur5-pair,
    quotes a share over grid points rather than time, or omits the check's maximum."""
    from colift.output.findings import finding

    res, doc = plans["ur5-pair", "optimal"]
    line = finding(doc, 1.017)
    t = np.asarray(doc["t"])
    qd = np.asarray(doc["qd"]["right"])[:, 3]
    at = _at_limit(qd, doc["velocity_limits"]["right"][3]).astype(float)
    share = float(np.sum(np.diff(t) * 0.5 * (at[1:] + at[:-1]))) / (t[-1] - t[0])
    assert f"right.wrist_1_joint velocity {100 * share:.0f} %" in line
    cc = doc["continuous_check"]
    assert f"{100 * cc['max_ratio']:.2f} % of a limit" in line
    assert "speed-up 1.017× none" in line
    sdot, mvc = np.asarray(doc["sdot"]), np.asarray(doc["mvc"]["common"])
    on = (sdot >= 0.999 * mvc).astype(float)
    on_share = float(np.sum(np.diff(t) * 0.5 * (on[1:] + on[:-1]))) / (t[-1] - t[0])
    assert line.startswith(f"On the MVC {100 * on_share:.0f} % of T")


def test_mujoco_note_quotes_the_maximum_saturation_and_deviation(plans):
    """Catches: the MuJoCo note quoting only the final error (0.236 mm where the replay
    reaches 1.04 mm), or dropping the saturated steps and the internal-force deviation;
    a tracking figure not drawing the replay's error."""
    from colift.output.report_strategy import fig_tracking, replay
    from colift.output.simulate import simulate

    _, doc = plans["paper", "none"]
    sim = simulate(doc)
    rep = replay(doc)
    c = sim.checks
    assert f"position error max {c['panel_position_error_mm']['value']:.3f} mm" in rep.detail
    assert f"final {sim.final_state['position_error_mm']:.3f} mm" in rep.detail
    assert f"{c['requested_torque_use']['saturated_steps']} saturated steps" in rep.detail
    assert f"up to {c['internal_force_deviation_N']['value']:.1f} N" in rep.detail
    fig = fig_tracking(rep.sim, "none")
    np.testing.assert_allclose(
        fig.axes[0].get_lines()[0].get_ydata(), sim.series["position_error_mm"]
    )
    _close(fig)


def test_wrench_figure_names_its_frame(plans):
    """Catches: wrench figures that do not say in which frame and about which point the
    components are (docs/conventions.md: at the grasp point, world axes)."""
    from colift.output.plot import fig_wrenches

    fig = fig_wrenches(plans["ur5-pair", "optimal"][1])
    assert "at each grasp point in world axes" in fig.get_suptitle()
    _close(fig)


def test_edge_labels_split_rows_in_turn_and_keep_a_dominant_row_whole():
    """Catches: a curve made by two rows in turn (ur5-pair's wrists) labelled as one,
    or a run cut into pieces by a second row at its limit at one point."""
    from colift.results.binding import RowUse, edge_labels

    s = np.linspace(0.0, 1.0, 11)
    ratio = np.zeros((11, 2))
    ratio[:5, 0] = ratio[5:, 1] = 1.0  # A on the first half, B on the second
    use = RowUse(s, s, ratio, ("A velocity", "B velocity"))
    every = np.ones(11, bool)
    assert edge_labels(use, every) == [(0.0, 0.45, "A velocity"), (0.45, 1.0, "B velocity")]
    ratio = np.zeros((11, 2))
    ratio[:, 0] = 1.0
    ratio[3, 0], ratio[3, 1] = 0.5, 1.0  # B takes over at one point only
    use = RowUse(s, s, ratio, ("A torque", "B torque"))
    assert edge_labels(use, every) == [(0.0, 1.0, "A torque +1")]
    assert edge_labels(use, np.zeros(11, bool)) == []
