"""``colift layout`` (issue 22 §3): a 1-D layout search on ``paper`` finds the optimum of
a dense serial sweep to within its grid step, and writes a scenario that plans to the
time it reports."""

from __future__ import annotations

import pytest

import colift
from colift.cli import main
from colift.scenario import load_scenario
from colift.study.layout import search_layout
from colift.study.run import prepare, sweep_rows
from colift.study.specs import parse_vary

GRID = 61
FIELD = "robots.left.grasp.0"
LO, HI, STEP = -1.0, -0.2, 0.05


@pytest.fixture(scope="module")
def paper():
    return load_scenario("paper").with_grid(GRID)


@pytest.fixture(scope="module")
def dense(paper):
    """The dense serial sweep: T of ``none`` every STEP over the range."""
    n = round((HI - LO) / STEP) + 1
    rows = sweep_rows(prepare(paper, [parse_vary(f"{FIELD}={LO}:{HI}:{n}")], ["none"]))
    ok = [r for r in rows if r["status"] == "ok"]
    assert len(ok) == n  # the whole range plans: its optimum is a fair target
    best = min(ok, key=lambda r: r["traversal_time"])
    assert LO < best[FIELD] < HI  # an inner optimum, not a bound
    return best[FIELD], best["traversal_time"]


@pytest.mark.parametrize("method", ["powell", "nelder-mead"])
def test_a_1d_layout_finds_the_dense_sweeps_optimum(paper, dense, method) -> None:
    x_dense, t_dense = dense
    res = search_layout(paper, [parse_vary(f"{FIELD}={LO}:{HI}")], "none", method=method, starts=2)
    [x] = res.values
    assert abs(x - x_dense) <= STEP
    assert res.traversal_time <= t_dense  # at least as fast as the best grid point
    # the reported T is that of its own scenario, planned afresh
    again = colift.plan(res.scenario, "none")
    assert again.status == "ok" and again.traversal_time == res.traversal_time
    assert res.scenario.robots[0].grasp[0] == x
    given = colift.plan(paper, "none").traversal_time
    assert res.given_time == given and res.improvement == pytest.approx(
        1 - res.traversal_time / given
    )


def test_cli_layout_writes_the_best_scenario(paper, tmp_path, capsys) -> None:
    out = tmp_path / "best.toml"
    argv = ["layout", "paper", "--grid", str(GRID), "--free", f"{FIELD}={LO}:{HI}"]
    code = main([*argv, "--strategy", "none", "--starts", "1", "--workers", "0", "--out", str(out)])
    assert code == 0
    text = capsys.readouterr().out
    best = colift.load_scenario(out)
    T = colift.plan(best, "none").traversal_time
    assert f"best layout: T = {T:.6g} s" in text
    assert f"{FIELD} = {best.robots[0].grasp[0]:.6g}  (given -0.5)" in text


def test_no_ok_sample_is_an_error_not_a_layout(paper, tmp_path, capsys) -> None:
    out = tmp_path / "never.toml"
    argv = ["layout", "paper", "--grid", str(GRID), "--free", "robots.right.base.0=9:10"]
    assert main([*argv, "--workers", "0", "--samples", "4", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "no sampled layout gives an ok plan (4 unreachable" in err and err.count("\n") == 1
    assert not out.exists()


def test_a_free_field_needs_a_range(paper, capsys, tmp_path) -> None:
    out = str(tmp_path / "x.toml")
    assert main(["layout", "paper", "--free", "object.mass=1,2", "--out", out]) == 2
    assert "object.mass: a free field takes a range lo:hi" in capsys.readouterr().err
