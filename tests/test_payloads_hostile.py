"""Hostile plans of payload sets under interpolation (issue 19): what the cut solver
reports when its questions go to the stage LPs, and plans the reference cases do not
cover. Each expectation is the plan's own guarantee, checked independently (the
continuous-time check, the elimination listing every row) or by the definition of
what is reported.
"""

from __future__ import annotations

import dataclasses
import tomllib
from importlib import resources

import numpy as np
import pytest

from colift import plan, scenario_from_dict
from colift.planning import continuous, robust
from colift.topp import envelope


def _three(name: str = "paper", grid: int = 41, **planner):
    """``name`` with the mass interval's ends and the nominal: three payloads."""
    d = tomllib.loads(resources.files("colift.scenarios").joinpath(f"{name}.toml").read_text())
    d["grid"] = {"points": grid}
    m = d["object"]["mass"]
    d["object"]["uncertainty"] = {"mass": [0.85 * m, 1.3 * m]}
    d.setdefault("planner", {}).update(planner)
    return scenario_from_dict(d)


@pytest.fixture(scope="module")
def settled():
    return plan(_three(), "optimal")


def test_a_plan_whose_cuts_settle_reports_interpolation_and_no_fallback(settled):
    assert settled.extras["optimal_method"] == "cuts"
    assert settled.extras["discretization"] == "interpolation"
    assert settled.extras["cut_fallbacks"] == 0
    assert not any("cutting planes" in w for w in settled.warnings)


def test_a_plan_whose_cuts_fall_back_does_not_claim_interpolation(monkeypatch, settled):
    """One round allowed: the stage LPs answer (collocation: they have one η per stage),
    so the plan must not report interpolation, nor "every row enforced at both ends of
    every interval" (it did before the fix); it counts the questions, warns, and is
    still checked between grid points. Catches: the requested scheme reported whatever
    answered, or the count dropped."""
    monkeypatch.setattr(envelope, "MAX_ROUNDS", 1)
    res = plan(_three(), "optimal")
    assert res.extras["optimal_method"] == "cuts"
    assert res.extras["cut_fallbacks"] > 0
    assert res.extras["discretization"] == "collocation"
    assert any("stage LPs answered" in w for w in res.warnings)
    assert res.continuous_check is not None and res.status == "ok"
    # the LPs' collocation is not the cuts' interpolation: another profile
    assert res.traversal_time != pytest.approx(settled.traversal_time, rel=1e-6)


def _with_com(name: str, grid: int, **planner):
    """``name`` with five payloads (the mass and an x-offset of the COM)."""
    d = tomllib.loads(resources.files("colift.scenarios").joinpath(f"{name}.toml").read_text())
    d["grid"] = {"points": grid}
    m = d["object"]["mass"]
    d["object"]["uncertainty"] = {"mass": [0.85 * m, 1.3 * m], "com": [[-0.05, 0.05], [0, 0]]}
    d.setdefault("planner", {}).update(planner)
    return scenario_from_dict(d)


def _spy_prepare(monkeypatch) -> list[int]:
    """Record each call of a check's ``prepare`` (the superset of the zoomed points):
    the number of intervals it makes points for."""
    calls: list[int] = []
    original = continuous._sampled

    def sampled(*args, **kwargs):
        got = original(*args, **kwargs)
        if got.prepare is not None:
            inner = got.prepare

            def prepare(ks, m):
                calls.append(int(ks.size))
                return inner(ks, m)

            got.prepare = prepare
        return got

    monkeypatch.setattr(continuous, "_sampled", sampled)
    return calls


def test_the_superset_points_give_the_plan_of_points_made_alone(monkeypatch):
    """A payload set refined by insertion (the grid changes between rounds, the check's
    cache lives on): the plan with the zoomed points taken from one superset is, to
    the bit, the plan with every payload's points made for it alone (the superset
    refused). Catches: a per-point array of the points not cut, or cut at another
    point's place, in ``points_subset`` / ``_from_superset``."""
    sc = _with_com("paper", 121, refine_method="insert")
    calls = _spy_prepare(monkeypatch)
    a = plan(sc, "optimal")
    assert calls and a.status == "ok" and a.continuous_check.refinements >= 1
    monkeypatch.setattr(continuous, "_from_superset", lambda *args: None)
    b = plan(sc, "optimal")
    assert a.traversal_time == b.traversal_time
    assert np.array_equal(a.sdot, b.sdot) and np.array_equal(a.s, b.s)
    assert a.continuous_check.line() == b.continuous_check.line()


def test_a_kind_whose_points_are_not_pointwise_makes_no_superset(monkeypatch):
    """ur5-pair (numeric IK seeded from nearby points: points made together are not
    those made alone) with payloads that zoom into different intervals in one check:
    the check never makes a superset; the planar paper does. Catches: the kind's
    ``pointwise`` not asked."""
    calls = _spy_prepare(monkeypatch)
    differ: list[bool] = []
    original = robust.check_rows_many

    def check_rows_many(*args, **kwargs):
        masks: list[np.ndarray] = []
        zoomed = continuous._Sampled.zoomed

        def zoom(self, mask, top):
            masks.append(mask.copy())
            return zoomed(self, mask, top)

        with monkeypatch.context() as m:
            m.setattr(continuous._Sampled, "zoomed", zoom)
            got = original(*args, **kwargs)
        differ.append(any((k != masks[0]).any() for k in masks))
        return got

    monkeypatch.setattr(robust, "check_rows_many", check_rows_many)
    d = tomllib.loads(resources.files("colift.scenarios").joinpath("ur5-pair.toml").read_text())
    d["grid"] = {"points": 81}
    m0 = d["object"]["mass"]
    com = [[-0.15, 0.15], [0, 0], [0, 0]]
    d["object"]["uncertainty"] = {"mass": [0.7 * m0, 1.3 * m0], "com": com}
    res = plan(scenario_from_dict(d), "optimal")
    assert res.status == "ok" and any(differ)  # the payloads zoom differently
    assert calls == []
    plan(_with_com("paper", 61), "optimal")
    assert calls


def _trio(grid: int, masses: list[float]):
    d = tomllib.loads(resources.files("colift.scenarios").joinpath("trio.toml").read_text())
    d["grid"] = {"points": grid}
    d["object"]["uncertainty"] = {"mass": masses}
    return scenario_from_dict(d)


def test_a_large_payload_set_is_found_holdable_without_the_elimination(monkeypatch):
    """trio with three payloads (27 torque rows, η of 6): the check at rest by one LP
    per point, not by listing the rows' projection (it took 88 s of a 0.16 s plan at 31
    points); a set with a panel too heavy for the cell is still refused, as the heavy
    panel alone is (its 9 rows eliminated). Catches: the elimination taken whatever
    the rows' count, or the LPs' verdict dropped."""
    from colift import InfeasibleProblemError
    from colift.planning import holdable

    heavy = _trio(11, [45.0, 450.0])
    alone = dataclasses.replace(heavy, mass=450.0, uncertainty=None, cases=())
    with pytest.raises(InfeasibleProblemError, match="cannot hold the panel at rest"):
        plan(alone, "optimal", check=False)

    def boom(box):
        raise AssertionError(f"eliminate_eta of {box.D.shape[1]} rows")

    monkeypatch.setattr(holdable, "eliminate_eta", boom)
    res = plan(_trio(11, [38.25, 58.5]), "optimal", check=False)
    assert res.status == "ok" and len(res.payloads) == 3
    with pytest.raises(InfeasibleProblemError, match="cannot hold the panel at rest"):
        plan(heavy, "optimal", check=False)


ORACLE_CASES = {
    "force limits": dict(limits={"internal_force": 150.0, "grasp_force": 400.0}),
    "limits, joint rates, moving ends": dict(
        limits={"internal_force": 150.0, "grasp_force": 400.0},
        rates={"velocity_limits": [1.5, 1.5, 2.0]},
        planner={"start_speed": 0.8, "end_speed": 0.5},
    ),
    "five payloads, joint accelerations": dict(
        rates={"acceleration_limits": [6.0, 6.0, 10.0]},
        uncertainty={"mass": [17.0, 26.0], "com": [[-0.06, 0.06], [0, 0]]},
    ),
}


@pytest.mark.parametrize("case", list(ORACLE_CASES))
def test_the_cuts_interpolate_with_limits_rates_and_moving_ends(case):
    """Payload sets the reference cases do not cover, planned by the cuts with
    interpolation (``check=False``: the stage solver's own optimum): T equals cvxpy's
    with every payload's rows built for it alone, the ``[limits]`` and joint-rate rows,
    the boundary speeds, and each point's rows held at both ends of its intervals with
    an η of their own (measured: within 4.1e-5; asserted 2e-4). Catches: a fixed row
    (joint rates, limits) or a boundary speed lost in the interpolated stages."""
    from oracles import verscheure_time
    from test_payloads import _oracle_box

    from colift import build_problem

    kw = ORACLE_CASES[case]
    d = tomllib.loads(resources.files("colift.scenarios").joinpath("paper.toml").read_text())
    d["grid"] = {"points": 41}
    d["object"]["uncertainty"] = kw.get("uncertainty", {"mass": [17.0, 26.0]})
    if "limits" in kw:
        d["limits"] = kw["limits"]
    for r in d["robots"]:
        r.update(kw.get("rates", {}))
    d.setdefault("planner", {}).update(kw.get("planner", {}))
    sc = scenario_from_dict(d)
    res = plan(sc, "optimal", check=False)
    assert res.status == "ok" and res.extras["optimal_method"] == "cuts"
    assert res.extras["discretization"] == "interpolation"
    pb = build_problem(sc)
    T = verscheure_time(
        _oracle_box(sc, pb.s, True),
        pb.s,
        x_start=sc.planner.start_speed**2,
        x_end=sc.planner.end_speed**2,
        interpolation=True,
    )
    assert T is not None
    assert res.traversal_time == pytest.approx(T, rel=2e-4)


def test_a_tightening_replan_warmed_by_the_cuts_plans_as_a_cold_one(monkeypatch):
    """The refinement by tightening replans with the cuts of the first plan
    (``CutStages.warm``) under interpolation: the same plan as a replan from no cuts
    (1e-9), and the warm start did add rows. Catches: a cut taken over at another
    stage than its own (not implied there: a slower plan). Not caught, and harmless
    here: a cut taken over unchanged where the tightened data changed (the tightening
    makes it a weaker, still valid, cut), or the points known exact kept there (the
    replan does not ask them again)."""
    sc = _three(grid=61)
    added: list[int] = []
    warm = envelope.CutStages.warm

    def spy(self, other):
        added.append(warm(self, other))
        return added[-1]

    monkeypatch.setattr(envelope.CutStages, "warm", spy)
    hot = plan(sc, "optimal")
    assert hot.continuous_check.refinements >= 1 and added and max(added) > 0
    assert hot.extras["discretization"] == "interpolation"
    monkeypatch.setattr(envelope.CutStages, "warm", lambda self, other: 0)
    cold = plan(sc, "optimal")
    assert cold.status == hot.status == "ok"
    assert hot.traversal_time == pytest.approx(cold.traversal_time, rel=1e-9)
    np.testing.assert_allclose(hot.sdot, cold.sdot, rtol=1e-8, atol=1e-10)


def test_interpolation_asked_of_a_payload_set_beyond_the_cuts_says_why():
    """A payload set under force and moment ``[limits]`` (more facets than the cutting
    planes take: the stage LPs) with ``discretization = "interpolation"``: refused in
    one line that says why and what to set (it told the user of this payload set to
    use ``auto``, which they did). Catches: the reason or the remedy dropped."""
    from colift import StrategyError

    d = tomllib.loads(resources.files("colift.scenarios").joinpath("paper.toml").read_text())
    d["grid"] = {"points": 21}
    d["object"]["uncertainty"] = {"mass": [17.0, 26.0]}
    d["limits"] = {"internal_force": 60.0, "internal_moment": 15.0}
    d.setdefault("planner", {})["discretization"] = "interpolation"
    with pytest.raises(StrategyError) as err:
        plan(scenario_from_dict(d), "optimal")
    msg = str(err.value)
    assert msg.startswith("planner.discretization: 'interpolation'") and "\n" not in msg
    assert "beyond the cutting planes (more than 500 facets" in msg
    assert msg.endswith("use discretization = 'collocation'")
    sc = scenario_from_dict(d).with_planner(discretization="collocation")
    assert plan(sc, "optimal", check=False).extras["optimal_method"] == "lp"


def test_a_smooth_plan_of_a_payload_set_is_refused_naming_the_tables_that_exist():
    """ur5-pair-smooth with a mass interval: one line naming ``object.uncertainty``,
    the tables to remove, and why (it named a ``[[payloads]]`` table no scenario has).
    Catches: the message naming a field the schema does not know."""
    from colift import ScenarioError

    d = tomllib.loads(
        resources.files("colift.scenarios").joinpath("ur5-pair-smooth.toml").read_text()
    )
    d["grid"] = {"points": 21}
    d["object"]["uncertainty"] = {"mass": [3.0, 5.0]}
    with pytest.raises(ScenarioError) as err:
        plan(scenario_from_dict(d), "optimal")
    msg = str(err.value)
    assert msg.startswith("object.uncertainty: a smooth plan") and "\n" not in msg
    assert "[[payloads]]" not in msg and "remove [object.uncertainty]" in msg
