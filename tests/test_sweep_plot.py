"""``colift sweep-plot`` and what its figures compute (issue 22 §4)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from colift.cli import main
from colift.output.plot_sweep import fig_sweep_heatmap, fig_sweep_line, sweep_figures
from colift.scenario import load_scenario
from colift.study.aggregate import best_over, failures, pareto_front
from colift.study.run import prepare, run_sweep
from colift.study.specs import parse_vary


def _row(a, b, strategy, T, status="ok", force=0.0):
    return {
        "a": a,
        "b": b,
        "strategy": strategy,
        "traversal_time": T,
        "status": status,
        "max_internal_force": force,
    }


ROWS = [
    _row(1, 10, "none", 2.0),
    _row(1, 20, "none", 1.5),
    _row(2, 10, "none", None, "infeasible"),
    _row(2, 20, "none", None, "infeasible"),
    _row(3, 10, "none", None, "limits_exceeded"),
    _row(3, 20, "none", 3.0),
    _row(1, 10, "optimal", 1.0, force=5.0),
]


def test_best_over_takes_the_fastest_ok_plan_over_the_other_fields() -> None:
    assert best_over(ROWS, ["a"], "none") == {(1,): 1.5, (3,): 3.0}
    assert best_over(ROWS, ["a", "b"], "optimal") == {(1, 10): 1.0}
    # a value with an ok plan is never marked failed; 2 fails at every b
    assert failures(ROWS, ["a"], "none") == {"infeasible": [(2,)]}
    assert failures(ROWS, ["a", "b"], "none") == {
        "infeasible": [(2, 10), (2, 20)],
        "limits_exceeded": [(3, 10)],
    }


@pytest.mark.parametrize("seed", range(5))
def test_the_pareto_front_is_every_undominated_point(seed) -> None:
    rng = np.random.default_rng(seed)
    x = rng.integers(0, 6, 40).astype(float)  # ties in x and in y
    y = rng.integers(0, 6, 40).astype(float)
    front = pareto_front(x, y)
    # brute force: i is on the front unless some j is <= in both and < in one
    # (of equal points, the front keeps one)
    dominated = {
        i
        for i, j in itertools.permutations(range(40), 2)
        if x[j] <= x[i] and y[j] <= y[i] and (x[j] < x[i] or y[j] < y[i])
    }
    undominated = {(x[i], y[i]) for i in range(40) if i not in dominated}
    assert {(x[i], y[i]) for i in front} == undominated
    assert len(front) == len(undominated)
    assert np.all(np.diff(x[front]) > 0) and np.all(np.diff(y[front]) < 0)


def test_the_line_marks_failures_by_status_never_as_times() -> None:
    fig = fig_sweep_line(ROWS, ["a", "b"], "a")
    ax = fig.axes[0]
    labels = [ln.get_label() for ln in ax.get_lines()]
    assert labels == ["none", "optimal", "none: infeasible (1)"]
    none = ax.get_lines()[0]
    assert none.get_xdata().tolist() == [1, 3] and none.get_ydata().tolist() == [1.5, 3.0]
    assert "best over b" in ax.get_ylabel()


def test_the_heat_map_has_a_panel_per_strategy() -> None:
    fig = fig_sweep_heatmap(ROWS, ["a", "b"], ["a", "b"])
    titles = [ax.get_title() for ax in fig.axes if ax.get_title()]
    assert titles == ["none", "optimal"]
    marks = {ln.get_label() for ln in fig.axes[0].get_lines()}
    assert marks == {"infeasible (2)", "limits_exceeded (1)"}


def test_the_figures_of_one_field_have_no_heat_map() -> None:
    assert set(sweep_figures(ROWS, ["a"])) == {"T_vs_a", "pareto_T_internal_force"}


def test_cli_sweep_plot(tmp_path, capsys) -> None:
    out = tmp_path / "rows.parquet"
    sc = load_scenario("paper").with_grid(41)
    axes = [parse_vary("object.mass=15,40"), parse_vary("robots.right.base.0=2.3,2.5")]
    run_sweep(prepare(sc, axes, ["none"]), out)
    assert main(["sweep-plot", str(out), "--out", str(tmp_path / "figs")]) == 0
    stems = sorted(p.name for p in (tmp_path / "figs").iterdir())
    assert stems == sorted(
        f"{s}.{e}"
        for s in (
            "T_vs_object.mass",
            "T_vs_robots.right.base.0",
            "T_over_object.mass_robots.right.base.0",
            "pareto_T_internal_force",
        )
        for e in ("png", "svg")
    )
    assert "wrote 8 files" in capsys.readouterr().out


def test_cli_sweep_plot_of_a_file_that_is_no_sweep(tmp_path, capsys) -> None:
    bad = tmp_path / "x.parquet"
    bad.write_text("not parquet")
    assert main(["sweep-plot", str(bad), "--out", str(tmp_path / "f")]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"colift: error: result: cannot read '{bad}'") and err.count("\n") == 1
    assert not (tmp_path / "f").exists()
