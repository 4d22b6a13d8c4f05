"""Strategy `fuzzy`: the §4.4 algorithm, holdability, honesty properties."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import random_plans
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from colift import plan
from colift.cli import main
from colift.problem.boxes import torque_box
from colift.problem.problem import build_problem
from colift.strategies.fuzzy import FuzzyParams, FuzzyStrategy, holdable_scale
from colift.topp.rows import fix_eta


@pytest.fixture(scope="module")
def fuzzy_plan(paper, paper_problem):
    return plan(paper, "fuzzy", problem=paper_problem)


def test_fuzzy_plan_records_everything(fuzzy_plan, paper_problem):
    r = fuzzy_plan
    assert r.status == "ok"
    x = r.extras
    N = paper_problem.N
    zeta = np.asarray(x["zeta"])
    assert zeta.shape == (N, 6)
    # only ζ1 (f1x) and ζ7 (f2x) are driven
    assert np.all(zeta[:, [1, 2, 4, 5]] == 0.0) and np.any(zeta[:, [0, 3]] != 0.0)
    assert len(x["e_before"]) == N and len(x["e_after"]) == N
    assert set(x["stopped_by"]) <= {"tolerance", "iteration_cap"}
    assert np.all(np.asarray(x["iterations"]) <= x["params"]["max_iter"])
    # e before is the ζ = 0 MVC difference, after the one under the plan's ζ
    e_before = x["mvc_before"]["robots"]["left"] - x["mvc_before"]["robots"]["right"]
    assert np.allclose(x["e_before"], e_before)
    assert np.allclose(x["e_after"], r.mvc_robots["left"] - r.mvc_robots["right"])
    # the internal wrench is the projection (I − W⁺W) ζ of eq. (17)
    Fint = np.einsum("nij,nj->ni", paper_problem.grasp.P, zeta)
    assert np.allclose(r.internal.transpose(1, 0, 2).reshape(N, -1), Fint, rtol=0, atol=1e-9)
    assert r.torque_use().max() <= 1 + 1e-6


def test_fuzzy_is_holdable_at_rest_with_margin(fuzzy_plan, paper_problem):
    """design.md §5: at every s the panel can be held at rest under the fuzzy ζ."""
    box = torque_box(paper_problem)
    rows = fix_eta(box, fuzzy_plan.eta)
    assert np.all(rows.g0 <= 1e-9)  # (s̈, ṡ²) = (0, 0) satisfies every row
    tau_rest = box.C + np.einsum("nmk,nk->nm", box.D, fuzzy_plan.eta)
    assert np.all(np.abs(tau_rest) <= box.rad0 * (1 + 1e-12))


def test_holdability_limits_an_oversized_zeta(paper):
    """A ζ far too large for rest is scaled back, and the plan stays feasible."""
    sc = paper.with_grid(201)
    pb = build_problem(sc)
    big = FuzzyStrategy(FuzzyParams(zeta_scale=5000.0))
    res = plan(sc, big, problem=pb)
    lam = np.asarray(res.extras["hold_scale"])
    assert lam.min() < 1.0  # the limiter acted
    assert res.status == "ok"
    box = torque_box(pb)
    tau_rest = box.C + np.einsum("nmk,nk->nm", box.D, res.eta)
    assert np.all(np.abs(tau_rest) <= box.rad0 * (1 + 1e-9))


def test_holdable_scale_is_the_largest_feasible_factor(paper_problem):
    box = torque_box(paper_problem)
    rng = np.random.default_rng(2)
    eta = rng.normal(scale=2000.0, size=(paper_problem.N, 3))
    lam = holdable_scale(box, eta, 0.1)
    tau = box.C + lam[:, None] * np.einsum("nmk,nk->nm", box.D, eta)
    assert np.all(np.abs(tau) <= 0.9 * box.rad0 + 1e-9)
    tau_more = box.C + (lam[:, None] + 1e-6) * np.einsum("nmk,nk->nm", box.D, eta)
    tight = lam < 1.0
    assert np.all(np.any(np.abs(tau_more[tight]) > 0.9 * box.rad0[tight], axis=1))


def test_fuzzy_vs_none_is_reported_honestly(fuzzy_plan, capsys):
    T0 = fuzzy_plan.extras["traversal_time_none"]
    assert T0 == pytest.approx(0.7330, rel=5e-3)
    assert main(["plan", "paper", "--strategy", "fuzzy", "--grid", "1001"]) == 0
    out = capsys.readouterr().out
    word = "SLOWER than" if fuzzy_plan.traversal_time > T0 else "faster than"
    assert word in out


def test_json_carries_fuzzy_data(tmp_path):
    out = tmp_path / "f.json"
    assert main(["plan", "paper", "--strategy", "fuzzy", "--grid", "201", "-o", str(out)]) == 0
    doc = json.loads(out.read_text())
    sd = doc["strategy_data"]
    for key in (
        "zeta",
        "e_before",
        "e_after",
        "iterations",
        "stopped_by",
        "mvc_before",
        "params",
        "traversal_time_none",
    ):
        assert key in sd
    for key in (
        "position_scale",
        "e_scale",
        "de_scale",
        "zeta_scale",
        "accumulate",
        "tol",
        "max_iter",
        "elements",
        "hold_margin",
    ):
        assert key in sd["params"]
    assert doc["traversal_time"] > 0


@given(seed=st.integers(0, 10_000))
@settings(max_examples=8)
def test_fuzzy_never_faster_than_optimal(seed):
    out = random_plans(seed, ("optimal", "fuzzy"))
    assume(out is not None and out[2]["fuzzy"].status == "ok")
    r = out[2]
    assert r["optimal"].status == "ok"
    assert r["optimal"].traversal_time <= r["fuzzy"].traversal_time * (1 + 1e-9)


def test_vertical_variant_is_labelled_and_holdable(paper):
    """The ζ2/ζ8 variant drives only f1y/f2y, says it is colift's, stays holdable,
    and (like the faithful method) is never faster than the optimum."""
    import dataclasses

    import matplotlib.pyplot as plt

    from colift.output.plot import figures_for
    from colift.results.document import result_to_dict

    sc = paper.with_grid(201)
    pb = build_problem(sc)
    res = plan(sc, FuzzyStrategy(dataclasses.replace(sc.fuzzy, elements=(2, 8))), problem=pb)
    assert res.status == "ok"
    x = res.extras
    assert x["variant"].startswith("vertical") and "not the paper's" in x["variant"]
    zeta = np.asarray(x["zeta"])
    assert np.all(zeta[:, [0, 2, 3, 5]] == 0) and np.abs(zeta[:, [1, 4]]).max() > 0
    assert x["mean_abs_e_after"] < x["mean_abs_e_before"]  # it does lower |e| on paper
    box = torque_box(pb)
    rest = np.abs(box.value(np.zeros(pb.N), np.zeros(pb.N), res.eta)) / box.rad0
    assert rest.max() <= 1.0 + 1e-9
    assert plan(sc, "optimal", problem=pb).traversal_time <= res.traversal_time
    figs = figures_for(result_to_dict(res))
    assert "fuzzy_rules_vertical" in figs
    rules = figs["fuzzy_rules_vertical"]
    assert "not the paper's" in rules.get_suptitle()
    assert all(ax.get_xlabel() and ax.get_ylabel() for ax in rules.axes)
    for fig in figs.values():
        plt.close(fig)


def test_fuzzy_projects_where_not_even_zeta_zero_holds_the_panel():
    """A random cell where the pseudo-inverse split cannot hold the panel at rest over
    most of the path: `none` is infeasible, `fuzzy` projects ζ onto the holdable set and
    completes the motion, and the optimum is still faster."""
    from conftest import rng_scenario_dict

    from colift import scenario_from_dict

    sc = scenario_from_dict(rng_scenario_dict(17, points=101))
    pb = build_problem(sc)
    box = torque_box(pb)
    assert not np.all(np.abs(box.C) <= box.rad0)  # ζ = 0 does not hold it somewhere
    assert plan(sc, "none", problem=pb).status == "infeasible"
    # the collocation plan: between grid points this fuzzy plan exceeds left.joint2 by
    # 7-9 % at any grid tried (101-401 points; ζ jumps between neighbouring points, so no
    # grid is fine enough) and the checked plan says limits_exceeded (docs/results.md)
    res = plan(sc, "fuzzy", problem=pb, check=False)
    assert res.status == "ok" and np.any(res.extras["hold_projected"])
    tau_rest = box.C + np.einsum("nmk,nk->nm", box.D, res.eta)
    assert np.all(np.abs(tau_rest) <= box.rad0 * (1 + 1e-9))
    assert plan(sc, "optimal", problem=pb).traversal_time <= res.traversal_time
    from colift.cli import summary

    n = int(np.sum(res.extras["hold_projected"]))
    assert f"projected onto the holdable set at {n}" in summary(res)


@pytest.mark.parametrize(
    "C, d, margin, want",
    [
        (5.0, 2.0, 0.0, 0.0),  # |5 + 2λ| ≤ 1 for λ ∈ [−3, −2] only: none in [0, 1] holds
        (-3.0, 8.0, 0.0, 0.5),  # |−3 + 8λ| ≤ 1: λ ∈ [0.25, 0.5]
        (-3.0, 8.0, 0.5, 0.4375),  # with the margin, |−3 + 8λ| ≤ 0.5: λ ∈ [0.3125, 0.4375]
        (0.5, 0.0, 0.0, 1.0),  # λ does not matter and the panel is held: the whole segment
    ],
)
def test_holdable_scale_of_one_joint_by_hand(C, d, margin, want):
    """One joint at rest, ``τ = C + λ d`` against the limit 1, solved by hand."""
    from types import SimpleNamespace

    box = SimpleNamespace(C=np.array([[C]]), D=np.array([[[d]]]), rad0=np.array([[1.0]]))
    assert holdable_scale(box, np.ones((1, 1)), margin)[0] == pytest.approx(want, abs=1e-15)


def test_holding_at_rest_allows_round_off_only():
    """0.5 % over a limit is not held; a last-bit excess is (the plan's own round-off)."""
    from types import SimpleNamespace

    from colift.strategies.fuzzy import _holds

    box = SimpleNamespace(C=np.array([[1.005], [1.0 + 1e-15]]), D=np.zeros((2, 1, 1)),
                          rad0=np.ones((2, 1)))
    assert _holds(box, np.zeros((2, 1))).tolist() == [False, True]
