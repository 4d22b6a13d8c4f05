"""The cutting-plane stage solver of a payload set (issue 19's performance target).

``CutStages`` keeps only the binding rows of the exact projection of every payload's rows
with one shared ``η``. Its oracle is the stage-LP solver (``LpStages``: ``η`` as
variables of every stage LP over all the payloads' rows, certified, HiGHS fallback),
which never forms those rows: the MVC, the controllable sets, the profile and the ``s̈``
ranges must agree. Planted one-line bugs (:data:`MUTATIONS`, each a line of
``colift/topp/envelope.py`` changed) must fail these tests.
"""

from __future__ import annotations

import dataclasses
import functools
import tomllib
import types
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from colift import build_problem, load_scenario, native, plan, scenario_from_dict
from colift.problem.boxes import limit_boxes, torque_box
from colift.topp import cut_store, envelope, groups
from colift.topp import shared_rows as shared_rows_module
from colift.topp.envelope import CutStages, row_groups, shared_rows
from colift.topp.profile import traversal_times
from colift.topp.rows import BoxRows, Rows
from colift.topp.stage_lp import LpStages

UNC = {
    "uncertainty": {"mass": [17.0, 26.0], "com": [[-0.06, 0.06], [0.0, 0.0]]},
    "cases": [{"mass": 24.0, "com": [0.03, 0.01], "inertia": 5.0}],
}
LIMITS = {"internal_force": 150.0, "grasp_force": 400.0}
CAP = 1e4
#: the kernels the exact conditions are tested with (compiled where it was built)
BACKENDS = ["python"] + (["c"] if native.PASSES else [])


def _scenario(grid: int, limits: bool = False):
    d = tomllib.loads(resources.files("colift.scenarios").joinpath("paper.toml").read_text())
    d["grid"] = {"points": grid}
    d["object"].update(UNC)
    if limits:
        d["limits"] = dict(LIMITS)
    return scenario_from_dict(d)


def _box(sc) -> tuple[BoxRows, np.ndarray]:
    pb = build_problem(sc)
    lim = limit_boxes(pb)
    box = torque_box(pb)
    return (box if lim is None else BoxRows.stack(box, lim)), pb.s


def _negated(box_s: tuple[BoxRows, np.ndarray]) -> tuple[BoxRows, np.ndarray]:
    """The rows with the last payload's written with the opposite sign: the same set."""
    box, s = box_s
    neg = np.zeros(box.A.shape[1], dtype=bool)
    neg[-6:] = True
    flip = {
        f: np.where(neg, -getattr(box, f), getattr(box, f))
        for f in ("A", "Bx", "C", "mid0", "mid1")
    }
    D = np.where(neg[None, :, None], -box.D, box.D)
    return dataclasses.replace(box, D=D, **flip), s


@pytest.fixture(scope="module", params=["torques", "limits", "negated"])
def solved(request):
    """Both solvers on one payload set (61 points): its torque rows; with ``[limits]``
    rows (groups whose members have bounds of their own); with one payload's rows
    negated."""
    box, s = _box(_scenario(61, request.param == "limits"))
    if request.param == "negated":
        box, s = _negated((box, s))
    return box, s, _solve(box, s), _solve_lp(box, s)


def _solve(box: BoxRows, s: np.ndarray, stages=CutStages, shared=shared_rows):
    return _answers(stages(shared(box)), s)


def _solve_lp(box: BoxRows, s: np.ndarray):
    return _answers(LpStages(box), s)


def _answers(st, s: np.ndarray):
    """MVC, profile, the s̈ ranges along the profile and at half the MVC², the solver."""
    iv = st.interval(CAP)
    prof = st.reachability(s, x_cap=CAP, interval=iv)
    ur = np.concatenate([st.u_range(prof.x), st.u_range(0.5 * iv[1])])
    return iv, prof, ur, st


def _assert_same(cut, lp, s) -> None:
    (xmin, xmax), prof, ur, _ = cut
    (xmin_l, xmax_l), prof_l, ur_l, _ = lp
    np.testing.assert_allclose(xmax, xmax_l, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(xmin, xmin_l, rtol=1e-9, atol=1e-9)
    assert prof.status == prof_l.status == "ok", (prof.message, prof_l.message)
    for a, b in ((prof.K_lo, prof_l.K_lo), (prof.K_hi, prof_l.K_hi), (prof.x, prof_l.x)):
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(ur, ur_l, rtol=1e-8, atol=1e-8)
    T, T_l = traversal_times(s, prof.x)[-1], traversal_times(s, prof_l.x)[-1]
    assert T == pytest.approx(T_l, rel=1e-12)


def _solve_warm(box: BoxRows, s: np.ndarray, stages=CutStages, shared=shared_rows):
    """The cut solver of ``box`` started from the cuts of a solver of the same rows with
    every limit at 80 % (as the refinement by tightening replans, but with the limits of
    the warm start tighter, not looser: its own rows would not hold here)."""
    tight = dataclasses.replace(box, rad0=0.8 * box.rad0, rad1=0.8 * box.rad1)
    first = _answers(stages(shared(tight)), s)[3]
    st = stages(shared(box))
    assert st.warm(first) > 0
    return _answers(st, s)


def test_a_warm_start_gives_the_stage_lps_optimum() -> None:
    """Started from another solver's cuts (the same payloads per stage and condition,
    as rows of its own data) the cut solver still gets the stage LPs' answers, and
    needs no more cutting rounds than from scratch."""
    box, s = _box(_scenario(61))
    warm, cold = _solve_warm(box, s), _solve(box, s)
    _assert_same(warm, _solve_lp(box, s), s)
    assert warm[3].rounds <= cold[3].rounds
    # rows of another shape are not taken
    other, _ = _box(_scenario(31))
    assert CutStages(shared_rows(other)).warm(cold[3]) == 0


def test_a_warm_start_keeps_what_it_knows_only_where_the_data_are_the_same() -> None:
    """Warmed from a solver whose limits are 25 % looser at stages 20–40 only, the cut
    solver takes over the points found exact at the other stages (they are not
    evaluated again) but not at those: there the looser plan's forward points violate
    its own conditions, and asking them adds cuts. Its answers are the stage LPs'."""
    _warm_knowledge(envelope)


def _warm_knowledge(env: types.ModuleType) -> None:
    """The test above on the module ``env`` (colift.topp.envelope or a mutant)."""
    box, s = _box(_scenario(61))
    looser = np.ones(s.size)
    looser[20:41] = 1.25
    loose = dataclasses.replace(box, rad0=box.rad0 * looser[:, None])
    first = _answers(env.CutStages(env.shared_rows(loose)), s)[3]
    st = env.CutStages(env.shared_rows(box))
    assert st.warm(first) > 0
    ku, kx = st._known["forward"]
    assert np.isfinite(ku[:20]).all() and np.isnan(ku[20:41]).all()
    u, x = first._known["forward"]
    n = np.arange(20, 41)
    value, scale, _ = env.exact_conditions(st.shared, n, u[n], x[n])
    assert (value > 1e-9 * (scale + 1.0)).any()  # the looser plan breaks the true rows
    U, X = np.full((1, s.size), np.nan), np.full((1, s.size), np.nan)
    U[0, n], X[0, n] = u[n], x[n]
    assert st._cut(U, X, ("forward",))
    _assert_same(_answers(st, s), _solve_lp(box, s), s)


def test_the_groups_are_each_joints_rows_over_the_payloads() -> None:
    """Torque rows: one group per joint, one member per payload, all of the same sign."""
    sc = _scenario(21)
    box, _ = _box(sc)
    groups = row_groups(box)
    nq, P = 6, len(sc.payloads)
    assert len(groups) == nq and all(len(g) == P for g in groups)
    rows = [[j + nq * p for p in range(P)] for j in range(nq)]
    assert [[r for r, _ in g] for g in groups] == rows
    assert all(sign == 1 for g in groups for _, sign in g)


def test_negated_rows_join_their_groups_with_a_sign() -> None:
    """A row written with the opposite sign (−hi ≤ −y − Dη ≤ −lo) joins its group
    negated; ``[limits]`` rows join the groups of their robot's wrench components."""
    box, _ = _negated(_box(_scenario(21)))
    assert {s for g in row_groups(box) for _, s in g} == {1, -1}
    lim, _ = _box(_scenario(21, limits=True))
    assert len(row_groups(lim)) == 6 + 4  # 6 joints; fx, fy of 2 robots


def _groups_by_hand(D: np.ndarray) -> list[list[tuple[int, int]]]:
    """Row by row: the first group whose first row it equals at every point (as numbers,
    NaN never), else the one whose first row it negates, else a new group."""
    groups: list[list[tuple[int, int]]] = []
    for r in range(D.shape[1]):
        for sign in (1, -1):
            hit = [g for g in groups if np.array_equal(D[:, r], sign * D[:, g[0][0]])]
            if hit:
                hit[0].append((r, sign))
                break
        else:
            groups.append([(r, 1)])
    return groups


def _group_boxes() -> list[BoxRows]:
    """Payload sets' rows, planar (torques, [limits], a payload negated) and spatial,
    and rows built to trip a shortcut: equal to another's at all but one point (the
    middle one, between the points a quick look would probe), negated but for one
    point, zero, ``−0.0``, NaN."""
    box, _ = _box(_scenario(21))
    lim, _ = _box(_scenario(21, limits=True))
    neg, _ = _negated((box, None))
    spatial = _ur5_box(21)
    D = box.D.copy()
    D[:, 8] = D[:, 2]
    D[10, 8, 1] = np.nextafter(D[10, 8, 1], np.inf)  # joins no group: one bit off
    D[:, 9] = -D[:, 3]
    D[7, 9, 0] += 1.0  # nor this
    D[:, 12], D[:, 13] = 0.0, -0.0  # one group
    D[:, 14] = -D[:, 14]  # joins its joint's group negated
    odd = dataclasses.replace(box, D=D)
    D = D.copy()
    D[:, 20] = np.nan
    return [box, lim, neg, spatial, odd, dataclasses.replace(box, D=D)]


def test_the_groups_are_those_found_row_by_row() -> None:
    """``row_groups`` (a few points first, every point where they agree) gives the
    groups of comparing every row with every group's first row at every point."""
    for box in _group_boxes():
        want = _groups_by_hand(box.D)
        got = row_groups(box)
        assert got == want
        got[0].append((999, 1))  # the caller's lists: what is remembered does not change
        assert row_groups(box) == want  # (remembered by the array's identity)


#: one-line mutations of row_groups, each caught by the test above
GROUP_MUTATIONS = {
    "rows equal at the probed points taken as equal": (
        "same = np.all(D[:, cand, :] == sign * D[:, r : r + 1, :], axis=(0, 2))",
        "same = np.ones(cand.size, dtype=bool)",
    ),
    "negated rows not looked for": ("for sign in (1, -1):", "for sign in (1,):"),
    "a negated member's sign lost": (
        "members += [(int(c), sign) for c in cand[same]]",
        "members += [(int(c), 1) for c in cand[same]]",
    ),
    "placed rows placed again": ("free[cand[same]] = False", "pass"),
    "the caller given what is remembered": (
        "return [list(g) for g in got[1]]",
        "return got[1]  # type: ignore",
    ),
}


@pytest.mark.parametrize("bug", list(GROUP_MUTATIONS))
def test_a_planted_bug_in_the_groups_is_caught(bug) -> None:
    mod = _mutant(*GROUP_MUTATIONS[bug], of=groups)
    bad = False
    for b in _group_boxes():
        got = mod.row_groups(b)
        bad |= got != _groups_by_hand(b.D)
        if isinstance(got[0], list):
            got[0].append((999, 1))
        bad |= mod.row_groups(b) != _groups_by_hand(b.D)
    assert bad


def test_the_cuts_give_the_stage_lps_optimum(solved) -> None:
    """MVC, controllable sets, profile and s̈ range equal the stage LPs' (1e-9)."""
    box, s, cut, lp = solved
    _assert_same(cut, lp, s)
    # a small part of the exact projection's rows (a row per facet and choice of a
    # payload for each of its k + 1 = 4 groups) is formed
    P = max(len(g) for g in row_groups(box))
    assert cut[3].rows < cut[3].shared.nu.shape[1] * P


def test_the_profile_holds_every_payloads_rows(solved) -> None:
    """Along the cut solver's profile some η satisfies every row of every payload at
    every stage (the min-norm QP over all the box's rows, not the merged ones)."""
    from colift.strategies.optimal import min_norm_eta

    box, s, cut, _ = solved
    prof = cut[1]
    sub = BoxRows(
        **{f: getattr(box, f)[:-1] for f in ("A", "Bx", "C", "D", "mid0", "mid1", "rad0", "rad1")},
        labels=box.labels,
    )
    _, viol, _ = min_norm_eta(sub, prof.u, prof.x[:-1])
    assert viol <= 1e-9


def _spread_box(s_points: int = 61) -> tuple[BoxRows, np.ndarray]:
    """One panel's torque rows and a copy whose wrist joint reads ``τ + 40 s̈``: the two
    members' spread ``40|s̈|`` must stay within ``2U = 160`` N·m, a condition
    (``L ≤ H``) that no facet implies."""
    sc = _scenario(s_points)
    pb = build_problem(dataclasses.replace(sc, uncertainty=None, cases=()))
    box = torque_box(pb)
    A = box.A.copy()
    A[:, 2] += 40.0
    return BoxRows.stack(box, dataclasses.replace(box, A=A)), pb.s


def test_the_spread_of_a_group_binds_where_it_must() -> None:
    """The ``L ≤ H`` rows: with a member whose wrist torque moves 40 N·m per unit s̈ the
    cut solver still gives the stage LPs' profile, and that profile is slower than
    without the copy."""
    box, s = _spread_box()
    cut, lp = _solve(box, s), _solve_lp(box, s)
    _assert_same(cut, lp, s)
    alone = _solve_lp(box.select(np.arange(6)), s)
    assert traversal_times(s, cut[1].x)[-1] > 1.01 * traversal_times(s, alone[1].x)[-1]


def _conditions_by_hand(sh, n, u, x):
    """Every member's bounds point by point, each group's envelope, the facets and
    ``L − H``, and the members maximal (minimal) there."""
    lv = sh.lo[0][n] * u[:, None, None] + sh.lo[1][n] * x[:, None, None] + sh.lo[2][n]
    hv = sh.hi[0][n] * u[:, None, None] + sh.hi[1][n] * x[:, None, None] + sh.hi[2][n]
    L, H = lv.max(axis=2), hv.min(axis=2)  # (t, g)
    facets = np.einsum("tfg,tg->tf", sh.nu_both[n], np.concatenate([L, H], 1))
    return facets, L - H, lv.argmax(axis=2), hv.argmin(axis=2)


def _ur5_box(grid: int) -> BoxRows:
    """Two UR5s' torque rows for a panel of uncertain mass and COM (spatial)."""
    doc = tomllib.loads(resources.files("colift.scenarios").joinpath("ur5-pair.toml").read_text())
    doc["grid"] = {"points": grid}
    doc["object"]["uncertainty"] = {"mass": [3.0, 5.0], "com": [[-0.02, 0.02], [0, 0], [0, 0]]}
    return torque_box(build_problem(scenario_from_dict(doc)))


def _asked_points(env=envelope, kind: str = "planar"):
    """Points of a payload set's stages (``paper``'s or two UR5s'), several at some
    stages, with the conditions each violates (several per point)."""
    box = _box(_scenario(21))[0] if kind == "planar" else _ur5_box(21)
    sh = env.shared_rows(box)
    rng = np.random.default_rng(3)
    n = np.concatenate([np.arange(21), rng.integers(0, 21, 30)])
    big = 1.0 if kind == "planar" else 5.0  # (both: some points violate, some not)
    u = rng.uniform(-50.0, 50.0, n.size) * big
    x = rng.uniform(0.0, 100.0, n.size) * big
    return sh, n, u, x


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("kind", ["planar", "spatial"])
def test_the_exact_conditions_are_every_members_by_hand(kind, backend) -> None:
    """The exact conditions at points of the stages (several at one stage, in any
    order) are the facets of each group's envelope over its members and ``L − H``,
    formed point by point; the members the cut takes are the maximal (minimal) ones
    of the point of each violated condition (compiled and in numpy)."""
    _members_by_hand(envelope, kind, backend)


def _members_by_hand(env: types.ModuleType, kind: str = "planar", backend="python") -> None:
    sh, n, u, x = _asked_points(env, kind)
    _conditions_match(env, sh, n, u, x, backend)  # every stage asked
    some = n % 7 != 3
    _conditions_match(env, sh, n[some], u[some], x[some], backend)  # some stages not


def _conditions_match(env: types.ModuleType, sh, n, u, x, backend) -> None:
    value, scale, choice = env.exact_conditions(sh, n, u, x, backend)
    facets, spread, pl, ph = _conditions_by_hand(sh, n, u, x)
    F = facets.shape[1]
    np.testing.assert_allclose(value[:, :F], facets, rtol=0, atol=1e-12 * scale.max())
    np.testing.assert_array_equal(value[:, F:], spread)
    i, c = np.nonzero(value > 0)
    assert np.unique(i).size < i.size and np.unique(i).size > 10  # repeats, many points
    st, cc, got_l, got_h = choice(i, c)
    np.testing.assert_array_equal(st, n[i])
    np.testing.assert_array_equal(cc, c)
    np.testing.assert_array_equal(got_l, pl[i])
    np.testing.assert_array_equal(got_h, ph[i])


CONDITION_MUTATIONS = {
    "every stage's normals where some are asked": (
        "nu = sh.nu_both if stages.size == sh.N else sh.nu_both[stages]  # (all: no copy)",
        "nu = sh.nu_both if stages.size > 0 else sh.nu_both[stages]",
    ),
    "each condition's members taken from the first point asked": (
        "return n[i], c, pl_all[:, i].T, ph_all[:, i].T",
        "return n[i], c, pl_all[:, i * 0].T, ph_all[:, i * 0].T",
    ),
    "the maximal member never recorded": (
        "which[new] = p",
        "which[new] = 0",
    ),
    "the maximal member recorded where it does not beat the others": (
        "which[new] = p",
        "which[~new] = p",
    ),
    "a point's slot from its stage's first": (
        "LH[at, :, slot] = np.concatenate([L, H], 1)",
        "LH[at, :, 0 * slot] = np.concatenate([L, H], 1)",
    ),
}


@pytest.mark.parametrize("bug", list(CONDITION_MUTATIONS))
def test_a_planted_bug_in_the_conditions_is_caught(bug) -> None:
    mod = _mutant(*CONDITION_MUTATIONS[bug])  # (outside: a line not found must fail)
    with pytest.raises((AssertionError, IndexError, ValueError)):
        _members_by_hand(mod)


def test_the_cuts_handed_out_never_change() -> None:
    """The store keeps its rows in buffers that grow: each addition lands at its stage
    (the rest padded with ``−1 ≤ 0``), through a growth of the buffers too; the rows
    the solver hands out are its own arrays, which later cuts do not change."""
    _cuts_stay(envelope)


def _cuts_stay(env: types.ModuleType) -> None:
    cuts = env.CutStore(4)
    cuts.seed(np.arange(24.0).reshape(4, 2, 3))
    for st in (np.array([1, 1, 3]), np.array([0]), np.array([2, 2, 2])):  # grows twice
        rows = np.arange(3.0 * st.size).reshape(-1, 3) + 100.0
        assert cuts.add(st, rows) == st.size
    r = cuts.rows()
    assert r.gu.shape == (4, 5)
    np.testing.assert_array_equal(r.gu[1, 2:], [100.0, 103.0, 0.0])  # stage 1: two rows
    np.testing.assert_array_equal(r.g0[3], [20.0, 23.0, 108.0, -1.0, -1.0])  # one, padding
    np.testing.assert_array_equal(r.gx[0], [1.0, 4.0, 101.0, 0.0, 0.0])  # the later one
    np.testing.assert_array_equal(r.g0[2, 2:], [102.0, 105.0, 108.0])  # three, past 4
    np.testing.assert_array_equal(r.gu[:, :2], np.arange(0.0, 24.0, 3).reshape(4, 2))
    box, s = _box(_three(21))
    st = env.CutStages(env.shared_rows(box), grid=s)
    st.interval(CAP)
    handed = [st._all(), st._stage()]
    kept = [(h.gu.copy(), h.gx.copy(), h.g0.copy()) for h in handed]
    st.reachability(s, x_cap=CAP)
    assert st._all().m > handed[0].m  # more cuts since
    for h, k in zip(handed, kept, strict=True):
        for a, b in zip((h.gu, h.gx, h.g0), k, strict=True):
            np.testing.assert_array_equal(a, b)


CUTS_MUTATIONS = {
    "the rows handed out the store's own": (
        "return Rows(gu=cuts.gu.copy(), gx=cuts.gx.copy(), g0=cuts.g0.copy())",
        "return cuts",
    ),
    "the padding of the constant term 0": (
        "return np.zeros((N, cap)), np.zeros((N, cap)), np.full((N, cap), -1.0)",
        "return np.zeros((N, cap)), np.zeros((N, cap)), np.zeros((N, cap))",
    ),
    "grown buffers without their rows": (
        "new[:, :width] = old[:, :width]",
        "new[:, :width] = 0.0",
    ),
}


@pytest.mark.parametrize("bug", list(CUTS_MUTATIONS))
def test_a_planted_bug_in_the_cuts_store_is_caught(bug) -> None:
    mod = _mutant(*CUTS_MUTATIONS[bug])  # (outside: a line not found must fail)
    with pytest.raises(AssertionError):
        _cuts_stay(mod)


#: one-line mutations of colift/topp/envelope.py, each with the rows it shows on
MUTATIONS = {
    "upper envelope from the largest bound": (
        "H, ph_all = _envelope(hi, n, u, x, np.less, backend)",
        "H, ph_all = _envelope(hi, n, u, x, np.greater, backend)",
        "torques",
    ),
    "the cut's upper members those of the lower bound": (
        "return n[i], c, pl_all[:, i].T, ph_all[:, i].T",
        "return n[i], c, pl_all[:, i].T, pl_all[:, i].T",
        "torques",
    ),
    "the envelope of the last member only": (
        "np.copyto(out, v, where=new)",
        "np.copyto(out, v)",
        "torques",
    ),
    "a member's bound with u for x": (
        "v += a[1] * x",
        "v += a[1] * u",
        "torques",
    ),
    "no L ≤ H rows": (
        "value = np.concatenate([facets, L - H], 1)",
        "value = np.concatenate([facets, 0.0 * (L - H) - 1.0], 1)",
        "spread",
    ),
    "a negated row's bounds not swapped": (
        "lo, hi = np.where(flip, -hi, lo), np.where(flip, -lo, hi)",
        "lo, hi = np.where(flip, -lo, lo), np.where(flip, -hi, hi)",
        "negated",
    ),
    "the backward pass's optima not verified": (
        "for x, b in zip(xs, bs, strict=False):",
        "for x, b in zip(xs, bs[:0], strict=False):",
        "torques",
    ),
    "the forward pass not verified": (
        "if feasible:",
        "if False:",
        "torques",
    ),
    "the s̈ range not verified": (
        'if not self._cut(U, np.stack([x, x]), ("s̈ min", "s̈ max")):',
        "if True:",
        "torques",
    ),
    "the MVC's top not verified": (
        "X = np.stack([xmax, xmin] if lower else [xmax])",
        "X = np.stack([xmin])",
        "torques",
    ),
    "a warm start that keeps the other solver's rows where its data changed": (
        "redo = ~same[choice[0]]",
        "redo = np.zeros_like(same[choice[0]])",
        "warm",
    ),
    "a warm start's knowledge taken at changed stages": (
        "same &= np.all(a.nu == b.nu, axis=(1, 2))",
        "same |= True",
        "known",
    ),
    "the rows formed once, never again after new cuts": (
        "if got is None or got[0] != self._cuts.added:",
        "if got is None:",
        "torques",
    ),
    "the cut taken at the wrong payload": (
        "at = (p * 3 * g + np.arange(g)[None, :]) * N + st[:, None]  # coefficient 0's",
        "at = (0 * p * 3 * g + np.arange(g)[None, :]) * N + st[:, None]",
        "torques",
    ),
    "the cut's rows of one coefficient only": (
        "got[..., k] = flat.take(at + k * g * N)",
        "got[..., k] = flat.take(at)",
        "torques",
    ),
    "the cut's rows of the next group's members": (
        "at = (p * 3 * g + np.arange(g)[None, :]) * N + st[:, None]  # coefficient 0's",
        "at = (p * 3 * g + (np.arange(g)[None, :] + 1) % g) * N + st[:, None]",
        "torques",
    ),
}


def _exec(of: types.ModuleType, src: str) -> types.ModuleType:
    mod = types.ModuleType(f"{of.__name__}_mutant")
    mod.__package__ = "colift.topp"
    exec(compile(src, of.__file__, "exec"), mod.__dict__)
    return mod


#: the modules of the cut solver: a mutation of the store or of the shared rows is
#: seen by a copy of the solver's module that uses the mutant's names
SOLVER_PARTS = (envelope, cut_store, shared_rows_module)


def _mutant(old: str, new: str, of: types.ModuleType | None = None) -> types.ModuleType:
    """colift.topp.envelope with the line ``old`` replaced by ``new`` in it or in the
    module of the solver's parts that holds it (or in ``of``, returned itself)."""
    where = [m for m in SOLVER_PARTS if of is None and old in Path(m.__file__).read_text()]
    part = of if of is not None else (where[0] if len(where) == 1 else envelope)
    src = Path(part.__file__).read_text()
    assert src.count(old) == 1, old
    mod = _exec(part, src.replace(old, new))
    if of is not None or part is envelope:
        return mod
    solver = _exec(envelope, Path(envelope.__file__).read_text())
    for name in ("CutStore", "slots", "SharedRows", "shared_rows"):
        if name in mod.__dict__:
            solver.__dict__[name] = mod.__dict__[name]
    return solver


@pytest.mark.parametrize("bug", list(MUTATIONS))
def test_a_planted_bug_is_caught(bug) -> None:
    """Each plausible one-line bug makes the cut solver disagree with the stage LPs."""
    old, new, rows = MUTATIONS[bug]
    if rows == "spread":
        box, s = _spread_box()
    elif rows == "negated":
        box, s = _negated(_box(_scenario(61)))
    else:
        box, s = _box(_scenario(61))
    lp = _solve_lp(box, s)
    mod = _mutant(old, new)
    if rows == "known":
        with pytest.raises(AssertionError):
            _warm_knowledge(mod)
        return
    solve = _solve_warm if rows == "warm" else _solve
    # (a mutant that never settles raises: it has no fallback here; the numpy kernels,
    # where the mutations are)
    stages = functools.partial(mod.CutStages, backend="python")
    with pytest.raises((AssertionError, RuntimeError)):
        _assert_same(solve(box, s, stages, mod.shared_rows), lp, s)


def test_plan_uses_the_cuts_and_matches_the_stage_lps() -> None:
    """``plan`` picks the cut solver for a payload set under ``auto``; with collocation
    (the stage LPs' only scheme) it gets the stage LPs' time, the refinement round
    included."""
    sc = _scenario(61).with_planner(discretization="collocation")
    cut = plan(sc, "optimal")
    lp = plan(sc.with_planner(optimal_method="lp"), "optimal")
    assert cut.extras["optimal_method"] == "cuts" and lp.extras["optimal_method"] == "lp"
    assert cut.extras["discretization"] == lp.extras["discretization"] == "collocation"
    assert cut.status == lp.status == "ok"
    assert cut.traversal_time == pytest.approx(lp.traversal_time, rel=1e-9)


# ------------------------------------------------------------------ interpolation

#: three payloads (the mass interval's ends and the nominal): few enough that the
#: elimination lists the exact projection's rows (6 120 per point), the oracle
MASS_ONLY = {"uncertainty": {"mass": [17.0, 26.0]}}


def _three(grid: int):
    d = tomllib.loads(resources.files("colift.scenarios").joinpath("paper.toml").read_text())
    d["grid"] = {"points": grid}
    d["object"].update(MASS_ONLY)
    return scenario_from_dict(d)


def _interpolated(box: BoxRows, s: np.ndarray, stages=CutStages, shared=shared_rows, fixed=None):
    return _answers(stages(shared(box), fixed, grid=s), s)


def _eliminated_interpolation(box: BoxRows, s: np.ndarray, fixed: Rows | None = None):
    """Every row of the exact projection (the zonotope facets of all the payloads'
    rows, :func:`~colift.topp.eliminate.eliminate_eta`) with the next point's rows at
    each stage (the eliminated solver's interpolation): the oracle of the cuts with a
    grid."""
    from colift.topp.eliminate import eliminate_eta
    from colift.topp.stages import RowsStages

    rows = eliminate_eta(box)
    return _answers(RowsStages(rows if fixed is None else Rows.stack(fixed, rows), grid=s), s)


def _assert_same_interpolation(cut, oracle, s) -> None:
    (xmin, xmax), prof, ur, _ = cut
    (xmin_o, xmax_o), prof_o, ur_o, _ = oracle
    np.testing.assert_allclose(xmax, xmax_o, rtol=1e-9, atol=1e-9)
    assert prof.status == prof_o.status == "ok", (prof.message, prof_o.message)
    for a, b in ((prof.K_lo, prof_o.K_lo), (prof.K_hi, prof_o.K_hi), (prof.x, prof_o.x)):
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9)
    # (the oracle's u_range is of its points' own rows, as the cuts' is)
    np.testing.assert_allclose(ur, ur_o, rtol=1e-8, atol=1e-8)


def _fixed(box: BoxRows, s: np.ndarray) -> Rows:
    """η-free rows of the kinds the plan adds (the friction cap, joint accelerations):
    a cap ``ṡ² ≤ 4`` and ``s̈ + 3(1 + s) ṡ² ≤ 12``, which binds on ``paper``'s set and,
    unlike the cap, is not implied at the next point by that point's own rows."""
    N = box.D.shape[0]
    z, one = np.zeros((N, 1)), np.ones((N, 1))
    acc = Rows(gu=one, gx=3.0 * (1.0 + s[:, None]), g0=-12.0 * one)
    return Rows.stack(Rows(gu=z, gx=one, g0=-4.0 * one), acc)


@pytest.fixture(scope="module")
def interpolated_plain():
    box, s = _box(_three(41))
    return box, s, None, None, _eliminated_interpolation(box, s)


@pytest.fixture(scope="module", params=["cuts only", "with fixed rows"])
def interpolated(request):
    box, s = _box(_three(41))
    fixed = _fixed(box, s) if request.param == "with fixed rows" else None
    return (
        box,
        s,
        fixed,
        _interpolated(box, s, fixed=fixed),
        _eliminated_interpolation(box, s, fixed),
    )


def test_the_cuts_with_a_grid_are_the_eliminated_rows_interpolation(interpolated) -> None:
    """With the plan's grid the cut solver holds each stage's rows at both of its ends
    (interpolation): MVC, controllable sets, profile and s̈ ranges equal those of every
    row of the exact projection with the rows ahead (1e-9), and differ from the cuts'
    own collocation profile (so the comparison can tell the schemes apart)."""
    box, s, fixed, cut, oracle = interpolated
    _assert_same_interpolation(cut, oracle, s)
    colloc = _answers(CutStages(shared_rows(box), fixed), s)[1]
    T_i, T_c = traversal_times(s, cut[1].x)[-1], traversal_times(s, colloc.x)[-1]
    assert T_i > T_c * (1 + 1e-3)


def test_a_plan_of_a_payload_set_interpolates_and_needs_no_refinement() -> None:
    """Under ``auto`` the cut solver interpolates, as the elimination does: the plan of
    three payloads equals the eliminated one's (every row listed); for a set of six the
    end of every interval has an η for all payloads (no soft QP at the interval ends,
    which collocation needs at 201 points), and ``paper-uncertain`` (nine, 1001 points)
    passes the check with no refinement (collocation: one round)."""
    sc = _three(61)
    cut = plan(sc, "optimal")
    elim = plan(sc.with_planner(optimal_method="eliminate"), "optimal")
    assert cut.extras["optimal_method"] == "cuts" and elim.extras["optimal_method"] == "eliminate"
    assert cut.extras["discretization"] == elim.extras["discretization"] == "interpolation"
    assert cut.traversal_time == pytest.approx(elim.traversal_time, rel=1e-9)
    np.testing.assert_allclose(cut.sdot, elim.sdot, rtol=1e-8, atol=1e-10)
    six = plan(_scenario(201), "optimal", check=False)
    assert six.status == "ok" and six.extras["eta_end_lp_fallbacks"] == 0
    assert six.extras["eta_end_max_relative_violation"] <= 1e-9
    six_c = plan(_scenario(201).with_planner(discretization="collocation"), "optimal", check=False)
    assert six_c.extras["eta_end_lp_fallbacks"] > 0
    nine = load_scenario("paper-uncertain")
    assert len(nine.payloads) == 9 and nine.grid_points == 1001
    for disc, rounds in (("auto", 0), ("collocation", 1)):
        res = plan(nine.with_planner(discretization=disc), "optimal")
        assert res.status == "ok" and res.continuous_check.refinements == rounds


#: one-line mutations of the interpolation in colift/topp/envelope.py
AHEAD_MUTATIONS = {
    "no rows ahead in the stages": (
        "return Rows.stack(cuts, ahead)",
        "return cuts",
    ),
    "no fixed rows ahead in the stages": (
        "return Rows.stack(self.fixed, cuts, self._fixed_ahead, ahead)",
        "return Rows.stack(self.fixed, cuts, ahead)",
    ),
    "the cuts ahead at their own stage": (
        "self._a[c][prev, slot[st >= 1]] = shifted[:, c]",
        "self._a[c][prev + 1, slot[st >= 1]] = shifted[:, c]",
    ),
    "the cuts ahead without the shift 2Δ ẋ": (
        "out[:, 0] = r[:, 0] + self.d2[prev] * r[:, 1]",
        "out[:, 0] = r[:, 0]",
    ),
    "the seed's rows not ahead": (
        "self._a[0][:-1, :F] = gu[1:] + d2 * gx[1:]",
        "self._a[0][:-1, :F] = gu[1:]",
    ),
    "the passes' ends ahead not asked": (
        "return self._with_ahead(U[:3], X[:3], OPTIMA[:3])",
        "return U[:3], X[:3], OPTIMA[:3]",
    ),
    "the MVC's ends ahead not asked": (
        "if not self._cut(*self._with_ahead(np.where(ok, U, np.nan), X, tags)):",
        "if not self._cut(np.where(ok, U, np.nan), X, tags):",
    ),
    "an end ahead asked at the stage's own ṡ²": (
        "xa[:, 1:] = x[:, :-1] + self._d2 * u[:, :-1]",
        "xa[:, 1:] = x[:, :-1]",
    ),
    "the s̈ range of the stage rows, not the point's": (
        "b = _u_at(self._all(), x, self.backend)",
        "b = _u_at(self._stage(), x, self.backend)",
    ),
}


@pytest.fixture(scope="module")
def interpolated_fixed():
    box, s = _box(_three(41))
    fixed = _fixed(box, s)
    return box, s, fixed, None, _eliminated_interpolation(box, s, fixed)


@pytest.mark.parametrize("bug", list(AHEAD_MUTATIONS))
def test_a_planted_bug_in_the_interpolation_is_caught(bug, request) -> None:
    """Each mutation fails against the oracle (with fixed rows where the mutated line
    needs them, else without) or the store's own check."""
    with_fixed = "fixed rows" in bug
    interpolated = request.getfixturevalue(
        "interpolated_fixed" if with_fixed else "interpolated_plain"
    )
    box, s, fixed, _, oracle = interpolated
    mod = _mutant(*AHEAD_MUTATIONS[bug])
    with pytest.raises((AssertionError, RuntimeError)):
        got = _interpolated(box, s, mod.CutStages, mod.shared_rows, fixed)
        _assert_same_interpolation(got, oracle, s)
        _ahead_store_matches(mod)


def _ahead_store_matches(env: types.ModuleType = envelope) -> None:
    """The store's rows ahead, seeded and after additions at every kind of stage (the
    first, the last, several at one), are :func:`with_rows_ahead` of its rows, to the
    bit (through a growth of the buffers too)."""
    from colift.topp.rows import with_rows_ahead

    rng = np.random.default_rng(5)
    N = 7
    s = np.cumsum(rng.uniform(0.5, 1.5, N))
    d2 = 2.0 * np.diff(s)
    cuts = env.CutStore(N, d2)
    cuts.seed(rng.normal(size=(N, 2, 3)))
    for st in (np.array([0, 3, 3, N - 1]), np.array([1, N - 1]), np.array([2, 2, 2, 2])):
        cuts.add(st, rng.normal(size=(st.size, 3)))
        want = with_rows_ahead(cuts.rows(), d2 / 2.0)
        got = cuts.ahead()
        m = cuts.rows().m
        for a, b in zip((got.gu, got.gx, got.g0), (want.gu, want.gx, want.g0), strict=True):
            np.testing.assert_array_equal(a, b[:, m:])


def test_the_store_keeps_its_rows_ahead() -> None:
    _ahead_store_matches()


@pytest.mark.skipif(not native.PASSES, reason="colift._passes was not built")
@pytest.mark.parametrize("ahead", [False, True])
@pytest.mark.parametrize("kind", ["planar", "spatial"])
def test_the_compiled_and_numpy_kernels_give_the_same_cuts(kind, ahead) -> None:
    """The cut solver with the compiled kernels (the envelope, the s̈ bounds, the MVC,
    the passes) and with numpy's: the same MVC, profile, s̈ ranges and cuts, to the
    bit, with collocation and with interpolation."""
    box, s = _box(_scenario(41)) if kind == "planar" else (_ur5_box(41), None)
    s = np.linspace(0.0, 1.0, box.D.shape[0]) if s is None else s
    grid = s if ahead else None
    fixed = _fixed(box, s)
    c = _answers(CutStages(shared_rows(box), fixed, grid=grid, backend="c"), s)
    py = _answers(CutStages(shared_rows(box), fixed, grid=grid, backend="python"), s)
    for a, b in zip(
        c[0] + (c[1].x, c[1].K_lo, c[1].K_hi, c[2]),
        py[0] + (py[1].x, py[1].K_lo, py[1].K_hi, py[2]),
        strict=True,
    ):
        assert np.array_equal(a, b, equal_nan=True)
    assert c[3].rounds == py[3].rounds and c[3].rows == py[3].rows


def test_a_question_that_does_not_settle_goes_to_the_stage_lps(monkeypatch) -> None:
    """With one round allowed, the cut solver hands its questions to its fallback (the
    stage LPs) and says so, and the answers are the LPs'; without a fallback it raises
    rather than answer from rows it could not verify."""
    box, s = _box(_scenario(61))
    lp = _solve_lp(box, s)
    monkeypatch.setattr(envelope, "MAX_ROUNDS", 1)
    st = CutStages(shared_rows(box), fallback=lambda: LpStages(box))
    _assert_same(_answers(st, s), lp, s)
    assert st.fallbacks > 0
    with pytest.raises(RuntimeError, match="did not settle"):
        _solve(box, s)
