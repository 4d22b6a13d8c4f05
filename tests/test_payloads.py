"""Plans that hold for the panel actually carried (issue 19): a set of payloads, one motion
and one internal wrench for all of them.

The oracles are independent of colift's robust rows: each payload's rows come from a
problem built for that payload alone (its own COM as the grasp map's reference point, so
the moment shift of the robust rows is not used), stacked by the test and solved by
cvxpy with one shared internal wrench per point (Verscheure et al.).
"""

from __future__ import annotations

import copy
import tomllib
from dataclasses import replace
from importlib import resources

import numpy as np
import pytest
from oracles import mvc_lp, verscheure_time

from colift import ScenarioError, build_problem, plan, scenario_from_dict
from colift.problem.boxes import limit_boxes, rate_box, torque_box
from colift.scenario import MAX_PAYLOADS
from colift.topp.rows import BoxRows


def _doc(name: str) -> dict:
    return tomllib.loads(resources.files("colift.scenarios").joinpath(f"{name}.toml").read_text())


def _uncertain(name: str, grid: int, **obj) -> object:
    d = _doc(name)
    d["grid"] = {"points": grid}
    d["object"].update(obj)
    return scenario_from_dict(d)


PAPER_UNC = {
    "uncertainty": {"mass": [17.0, 26.0], "com": [[-0.06, 0.06], [0.0, 0.0]]},
    "cases": [{"mass": 24.0, "com": [0.03, 0.01], "inertia": 5.0}],
}
UR5_UNC = {"uncertainty": {"mass": [3.0, 5.0], "com": [[-0.02, 0.02], [0, 0], [0, 0]]}}


def _alone(sc, p):
    """The scenario with payload ``p`` as its only panel."""
    return replace(sc, mass=p.mass, com=p.com, inertia=p.inertia, uncertainty=None, cases=())


def _oracle_box(sc, s, limits: bool):
    """Every payload's torque rows (and, with ``limits``, its ``[limits]`` rows), each
    from a problem built for that payload alone, and the joint-rate rows."""
    parts = []
    B0 = None
    for p in sc.payloads:
        pb = build_problem(_alone(sc, p), s)
        # each payload's problem has a null basis of its own (its grasp map takes moments
        # about its own COM): its η is B_pᵀ F_int; rewrite its rows in the first basis,
        # F_int = B₀ η, so that one η per point is one internal wrench for all payloads
        B0 = pb.grasp.B if B0 is None else B0
        Q = np.swapaxes(pb.grasp.B, 1, 2) @ B0
        boxes = [torque_box(pb)] + ([b] if limits and (b := limit_boxes(pb)) else [])
        parts += [replace(b, D=b.D @ Q) for b in boxes]
    rates = rate_box(pb)
    return BoxRows.stack(*parts, *([rates] if rates is not None else []))


# ------------------------------------------------------------------ the set


def test_the_set_is_the_nominal_the_cases_and_the_corners() -> None:
    sc = _uncertain("paper", 31, **PAPER_UNC)
    ps = sc.payloads
    assert ps[0].mass == sc.mass and ps[0].com == (0.0, 0.0)
    assert ps[1].mass == 24.0 and ps[1].com == (0.03, 0.01) and ps[1].inertia == 5.0
    corners = {(p.mass, p.com) for p in ps[2:]}
    # the degenerate y interval counts once: 2 masses × 2 x-offsets
    assert corners == {(m, (x, 0.0)) for m in (17.0, 26.0) for x in (-0.06, 0.06)}
    assert len(ps) == 6


@pytest.mark.parametrize(
    ("obj", "field"),
    [
        ({"uncertainty": {"mass": [30.0, 20.0]}}, "object.uncertainty.mass"),
        ({"uncertainty": {"mass": [-1.0, 2.0]}}, "object.uncertainty.mass[0]"),
        ({"uncertainty": {"inertia_scale": [0.0, 1.0]}}, "object.uncertainty.inertia_scale[0]"),
        ({"uncertainty": {"com": [[0.0, 0.1]]}}, "object.uncertainty.com"),
        ({"uncertainty": {"mass": [1.0, float("nan")]}}, "object.uncertainty.mass[1]"),
        ({"uncertainty": {"size": [1, 2]}}, "object.uncertainty.size"),
        ({"cases": [{"mass": -2.0}]}, "object.cases[0].mass"),
        ({"cases": [{"com": [0.1]}]}, "object.cases[0].com"),
        ({"cases": [{"inertia": "heavy"}]}, "object.cases[0].inertia"),
        ({"cases": {"mass": 1.0}}, "object.cases"),
    ],
)
def test_bad_payloads_are_one_line_naming_the_field(obj, field) -> None:
    with pytest.raises(ScenarioError) as e:
        _uncertain("paper", 31, **obj)
    assert str(e.value).startswith(f"{field}:") and "\n" not in str(e.value)


def test_more_than_the_cap_is_refused_naming_the_count() -> None:
    cases = [{"mass": float(m)} for m in range(30, 30 + MAX_PAYLOADS)]  # none nominal
    with pytest.raises(ScenarioError, match=rf"{MAX_PAYLOADS + 1} payloads"):
        _uncertain("paper", 31, cases=cases)


def test_the_set_survives_the_toml_round_trip() -> None:
    from colift.scenario import scenario_to_toml

    sc = _uncertain("paper", 31, **PAPER_UNC)
    back = scenario_from_dict(tomllib.loads(scenario_to_toml(sc)))
    assert back == sc and back.payloads == sc.payloads


def test_a_nominal_scenario_plans_the_same_doubles() -> None:
    """No uncertainty: the same plan as before the payload set existed (the rows of the
    nominal payload are untouched), and no payload report."""
    sc = _uncertain("paper", 101)
    plain = plan(scenario_from_dict(dict(_doc("paper"), grid={"points": 101})), "optimal")
    res = plan(sc, "optimal")
    assert res.traversal_time == plain.traversal_time and res.payloads == ()


# ------------------------------------------------------------------ the plan holds for all


@pytest.mark.parametrize(
    ("name", "obj", "grid"), [("paper", PAPER_UNC, 61), ("ur5-pair", UR5_UNC, 41)]
)
@pytest.mark.parametrize("strategy", ["none", "optimal"])
def test_robust_time_against_a_convex_oracle(name, obj, grid, strategy) -> None:
    """T of the robust plan equals cvxpy's with every payload's rows (built for each
    payload alone) and one internal wrench per point shared by all (0.5 %)."""
    sc = _uncertain(name, grid, **obj)
    res = plan(sc, strategy, check=False)
    assert res.status == "ok", res.message
    pb = build_problem(sc)
    interp = res.extras.get("discretization") == "interpolation"
    T = verscheure_time(
        _oracle_box(sc, pb.s, strategy == "optimal"),
        pb.s,
        eta_free=strategy == "optimal",
        interpolation=interp,
    )
    assert T is not None
    assert res.traversal_time == pytest.approx(T, rel=5e-3)


@pytest.mark.parametrize("check", [False, True])
@pytest.mark.parametrize(
    ("name", "obj", "grid"), [("paper", PAPER_UNC, 61), ("ur5-pair", UR5_UNC, 41)]
)
def test_every_payloads_torques_along_the_final_plan_are_within_limits(
    name, obj, grid, check
) -> None:
    """Along the robust optimal plan, each payload's torques, recomputed from a problem
    of that payload alone with the plan's s̈, ṡ² and internal wrench, stay within the
    limits at every grid point, and the result's per-payload peaks say the same (with
    the check, read from its rows at the grid points; without, formed)."""
    sc = _uncertain(name, grid, **obj)
    res = plan(sc, "optimal", check=check)
    assert (res.continuous_check is not None) == check
    u = np.append(res.sddot, res.sddot_end)
    x = res.sdot**2
    assert len(res.payloads) == len(sc.payloads)
    nominal_peak = None
    for k, p in enumerate(sc.payloads):
        pb = build_problem(_alone(sc, p), res.s)
        # the plan's internal wrench F_int (world, robot by robot) in this problem's basis
        F_int = np.concatenate(list(res.internal), axis=1)
        eta = np.einsum("nik,ni->nk", pb.grasp.B, F_int)
        tau = pb.a * u[:, None] + pb.b * x[:, None] + pb.c + np.einsum("njk,nk->nj", pb.d, eta)
        use = np.abs(tau) / pb.limits[None, :]
        assert use.max() <= 1.0 + 1e-6, (k, use.max())
        assert res.payloads[k].grid == pytest.approx(use.max(), rel=1e-9, abs=1e-9)
        if k == 0:
            nominal_peak = use.max()
    # the robust plan is bound by some other payload: the nominal one has room left
    assert max(pk.grid for pk in res.payloads) == pytest.approx(1.0, abs=1e-3)
    assert nominal_peak is not None


def test_the_nominal_plan_breaks_a_heavier_payload_and_the_robust_one_does_not() -> None:
    """The negative control: the nominal plan carried with the 26 kg corner exceeds a
    torque limit; the robust plan of the set holds it."""
    sc = _uncertain("paper", 101, **PAPER_UNC)
    heavy = next(p for p in sc.payloads if p.mass == 26.0)
    nominal = plan(_alone(sc, sc.payloads[0]), "optimal", check=False)
    robust = plan(sc, "optimal", check=False)
    pb = build_problem(_alone(sc, heavy), nominal.s)
    u = np.append(nominal.sddot, nominal.sddot_end)
    tau = pb.a * u[:, None] + pb.b * nominal.sdot[:, None] ** 2 + pb.c
    eta = np.einsum("nik,ni->nk", pb.grasp.B, np.concatenate(list(nominal.internal), axis=1))
    tau += np.einsum("njk,nk->nj", pb.d, eta)
    assert (np.abs(tau) / pb.limits).max() > 1.05
    assert robust.traversal_time > nominal.traversal_time
    assert max(pk.grid for pk in robust.payloads) <= 1.0 + 1e-6


def test_the_continuous_check_covers_every_payload() -> None:
    """With the check on, the robust plan is ok and no payload exceeds the tolerance
    between grid points either."""
    sc = _uncertain("paper", 101, **PAPER_UNC)
    res = plan(sc, "none")
    assert res.status == "ok", res.message
    tol = sc.planner.tolerance
    assert all(pk.check is not None and pk.check <= 1.0 + tol for pk in res.payloads)


def test_fuzzy_plans_hold_every_payload() -> None:
    sc = _uncertain("paper", 61, **copy.deepcopy(PAPER_UNC))
    res = plan(sc, "fuzzy", check=False)
    assert res.status == "ok"
    assert max(pk.grid for pk in res.payloads) <= 1.0 + 1e-6


def test_degenerate_stage_optima_of_many_payloads_are_exact(monkeypatch) -> None:
    """Many payloads' rows meet along edges of the stage LPs: optima that are whole
    faces, which daqp's working set leaves uncertified. The tilted-objective certificate
    settles them without HiGHS (it is used here) and gives the same profile as HiGHS
    solving every such LP (its fallback, the oracle), and the MVC of scipy's HiGHS at
    every point."""
    from colift.topp.lp_certify import Certificates
    from colift.topp.stage_lp import LpStages

    sc = _uncertain("paper", 1001, **PAPER_UNC)  # (at 201 points no stage needs it)
    pb = build_problem(sc)
    box, s = torque_box(pb), pb.s
    lp = LpStages(box)
    xmax = lp.interval(1e4)[1]
    some = np.arange(0, pb.N, 25)
    exact = np.array([mvc_lp(box, int(i))[0] for i in some])
    np.testing.assert_allclose(xmax[some], exact, rtol=1e-7, atol=1e-9)
    prof = lp.reachability(s, x_cap=1e4)
    assert prof.status == "ok" and lp.tie_broken > 0
    monkeypatch.setattr(Certificates, "_tie_broken", lambda *a, **k: None)
    ref = LpStages(box)
    prof_ref = ref.reachability(s, x_cap=1e4)
    assert ref.fallbacks > lp.fallbacks
    np.testing.assert_allclose(prof.x, prof_ref.x, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize(
    ("name", "obj", "grid", "zooms"),
    [("paper", PAPER_UNC, 61, "differ"), ("ur5-pair", UR5_UNC, 41, "agree")],
)
def test_the_check_of_all_payloads_at_once_is_each_payloads_own(name, obj, grid, zooms) -> None:
    """``check_payloads`` searches the samples of every payload for peaks at once
    (``check_rows_many``); the oracle checks each payload on its own (``check_rows``, no
    cache or memo shared): the same ratios at the same points, to the bit, and the same
    worst per interval. On ``paper`` the payloads zoom into different intervals, so a
    payload given another's zoom shows there (on ``ur5-pair`` they zoom alike: measured
    with 1–4 samples and tolerances 1e-2 to 1e-6)."""
    from colift.planning.continuous import check_rows
    from colift.planning.robust import _along, check_payloads

    sc = _uncertain(name, grid, **obj)
    res = plan(sc, "optimal", check=False)
    pb = build_problem(sc, res.s)
    n = pb.N
    aux = {
        "x": res.sdot**2,
        "F_int": res.internal.transpose(1, 0, 2).reshape(n, -1),
        "F_int_end": res.internal_end.transpose(1, 0, 2).reshape(n - 1, -1),
        "limits": True,
    }
    samples, tol = 3, 1e-4
    import colift.planning.continuous as continuous

    built = []
    real = continuous.build_points
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(continuous, "build_points", lambda p, s: built.append(s.size) or real(p, s))
        worst, _, every = check_payloads(pb, res, aux, samples, tol, {})
    # the samples' points made once, and the zoomed intervals' of every payload once
    assert len(built) == 2
    own_worst, sizes = np.zeros(n - 1), set()  # (the points each payload checked)
    for k, p in enumerate(pb.payload_problems()):
        w, rr = check_rows(
            p, res.sddot, aux["x"], *_along(p, res), aux["F_int"], aux["F_int_end"], samples, tol
        )
        assert np.isfinite(rr.ratio).all() and rr.ratio.max() > 0.5
        np.testing.assert_array_equal(every[k].ratio, rr.ratio)
        np.testing.assert_array_equal(every[k].s, rr.s)
        own_worst = np.maximum(own_worst, w)
        sizes.add(rr.s.tobytes())
    np.testing.assert_array_equal(worst, own_worst)
    assert (len(sizes) > 1) == (zooms == "differ")


def test_every_payloads_grasp_force_limit_holds_along_the_plan() -> None:
    """``[limits] grasp_force = 200 N`` with the paper's uncertain panel: each payload's
    grasp forces, recomputed from a problem of that payload alone (its min-norm
    wrenches ``W⁺ F₀`` plus the plan's one internal wrench), stay within 200 N; the
    limit binds for a payload other than the nominal one (measured: the nominal panel
    uses 153.5 N, two heavy corners 200 N)."""
    d = _doc("paper")
    d["grid"] = {"points": 61}
    d["object"].update(PAPER_UNC)
    d["limits"] = {"grasp_force": 200.0}
    sc = scenario_from_dict(d)
    res = plan(sc, "optimal", check=False)
    assert res.status == "ok", res.message
    u, x = np.append(res.sddot, res.sddot_end), res.sdot**2
    F_int = np.concatenate(list(res.internal), axis=1)
    peaks = []
    for p in sc.payloads:
        pb = build_problem(_alone(sc, p), res.s)
        F = np.einsum("nij,nj->ni", pb.grasp.Wpinv, pb.wrench.at(u, x)) + F_int
        peaks.append(np.abs(F.reshape(pb.N, 2, 3)[:, :, :2]).max())
    assert max(peaks) <= 200.0 * (1 + 1e-6)
    assert max(peaks) == pytest.approx(200.0, rel=1e-6)
    assert peaks[0] < 0.9 * 200.0


@pytest.mark.parametrize(("name", "grid"), [("paper", 31), ("ur5-pair", 21)])
def test_points_taken_from_more_points_are_those_made_for_them(name, grid) -> None:
    """``points_subset`` of the points of many path samples is, to the bit, the points
    made for the subset alone (kinematics, grasp action, wrench, path samples), where
    the kind samples point by point (planar: what the check takes the zoomed intervals
    of each payload from); the spatial kind's numeric IK says it does not, and its
    points differ in their last digits."""
    from colift.problem.points import build_points, points_subset

    sc = _uncertain(name, grid, **(PAPER_UNC if name == "paper" else UR5_UNC))
    pb = build_problem(sc)
    s_all = np.sort(np.random.default_rng(2).uniform(0.0, 1.0, 40))
    idx = np.array([3, 4, 5, 17, 30, 39])
    got = points_subset(build_points(pb, s_all), idx)
    want = build_points(pb, s_all[idx])
    leaves_got, leaves_want = _leaves(got), _leaves(want)
    assert len(leaves_got) == len(leaves_want) > 5
    same = all(
        a.shape == b.shape and np.array_equal(a, b)
        for (_, a), (_, b) in zip(leaves_got, leaves_want, strict=True)
    )
    assert same == sc.kind.pointwise == (name == "paper")
    for (path, a), (_, b) in zip(leaves_got, leaves_want, strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9, err_msg=path)


def _leaves(obj, path="") -> list:
    """Every array inside a dataclass of dataclasses and tuples, with its path."""
    import dataclasses

    if isinstance(obj, np.ndarray):
        return [(path, obj)]
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        out = []
        for f in dataclasses.fields(obj):
            if f.name not in ("index", "arms", "payload"):
                out += _leaves(getattr(obj, f.name), f"{path}.{f.name}")
        return out
    if isinstance(obj, tuple):
        return [leaf for i, o in enumerate(obj) for leaf in _leaves(o, f"{path}[{i}]")]
    return []


def test_a_superset_of_another_grid_is_not_taken() -> None:
    """The check keeps the zoomed intervals' points of every payload under one key of
    its cache; the cache lives across refinements, and an inserted grid numbers its
    intervals anew: points of the same interval numbers on another grid are refused
    (and the very points are taken)."""
    from colift.planning.continuous import _from_superset
    from colift.problem.points import build_points

    sc = _uncertain("paper", 31, **PAPER_UNC)
    pb = build_problem(sc)
    m, ks = 4, np.array([2, 5, 9])
    f = np.tile(np.arange(1, m + 1) / (m + 1.0), ks.size)

    def at(s):
        kq = np.repeat(ks, m)
        return s[kq] + f * (s[kq + 1] - s[kq])

    cache = {("superset", m): (ks, build_points(pb, at(pb.s)))}
    other = np.union1d(pb.s, [0.011, 0.52])  # two points inserted
    assert _from_superset(cache, ks[1:], m, at(other)[m:]) is None
    got = _from_superset(cache, ks[1:], m, at(pb.s)[m:])
    assert got is not None and np.array_equal(got.s, at(pb.s)[m:])
