"""Hostile inputs to the compiled kernels of the robust plans (colift._passes: ``zoom``,
``cut_rows``, ``conditions``, ``bounds_at``) and to their Python wrappers.

Each case was found failing (a crash of the interpreter, a ValueError where numpy answers,
another decision than numpy's) and fixed; the numpy twin is the reference throughout.
"""

from __future__ import annotations

import subprocess
import sys
import threading
import tomllib
from importlib import resources

import numpy as np
import pytest

from colift import build_problem, native, scenario_from_dict
from colift.planning.continuous import _zoom_of_parts
from colift.problem.boxes import torque_box
from colift.topp.envelope import choice_rows, exact_conditions
from colift.topp.rows import sddot_bounds_at
from colift.topp.shared_rows import SharedRows, shared_rows

needs_c = pytest.mark.skipif(not native.PASSES, reason="colift._passes was not built")

#: sizes whose products wrap around in 64 bits to a few doubles (the buffers then pass
#: the length check while the loops run over the unwrapped sizes)
WRAP = {
    # R (S + 2) = 2^62 · 4 = 2^64 → 0, and K R · 8 = 2^65 → 0: empty buffers passed
    "zoom": "_passes.zoom(1, 2, 2**62, e, e, e, 1e-3, 0.01, 0.1, np.zeros(1, np.int64), e)",
    # F g = (2^61 + 1) 8 = 2^64 + 8 → 8: a facet index 2^40 < F read 2^46 bytes away
    "cut_rows": (
        "_passes.cut_rows(1, 8, 2, 2**61 + 1, 1, np.zeros(48), np.zeros(48), np.zeros(16),"
        " np.zeros(16), np.array([1]), np.array([2**40]), np.zeros(8, np.int64),"
        " np.zeros(8, np.int64), np.zeros(3))"
    ),
    # 2 F g = 2^60 · 16 = 2^64 → 0: accepted with no points (and nothing to read)
    "conditions": (
        "_passes.conditions(1, 16, 1, 2**59, 0, np.zeros(48), np.zeros(48), e, i, e, e, e, e,"
        " i, i)"
    ),
}


@needs_c
@pytest.mark.parametrize("kernel", list(WRAP))
def test_sizes_whose_products_wrap_are_refused(kernel):
    """Each call is refused with the one-line size error, in a child interpreter (before
    the fix zoom and cut_rows crashed it with a segmentation fault, conditions accepted
    its sizes). Catches: a product of two arguments formed before it is checked."""
    code = (
        "import numpy as np\nfrom colift import _passes\n"
        "e, i = np.zeros(0), np.zeros(0, np.int64)\n"
        f"try:\n    {WRAP[kernel]}\n"
        "except ValueError as exc:\n    print('refused:', exc)\n"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr[-500:]
    assert run.stdout.startswith("refused: _passes: bad sizes"), run.stdout


def _zoom_samples(seed: int):
    """Random samples [first, inner, last] of a few intervals and rows, some infinite,
    NaN or huge (their arithmetic overflows to inf and NaN), around the zoom's thresholds."""
    r = np.random.default_rng(seed)
    K, S, R = (int(v) for v in (r.integers(1, 5), r.integers(0, 5), r.integers(1, 5)))
    special = [0.0, 0.6, 1.0, 1.2, np.nan, np.inf, 1e308]
    vals = r.choice(special, size=(K, S + 2, R))
    vals = np.where(r.random(vals.shape) < 0.5, r.uniform(0.0, 1.5, vals.shape), vals)
    return np.ascontiguousarray(vals[:, 0]), vals[:, 1:-1], np.ascontiguousarray(vals[:, -1])


@needs_c
def test_the_compiled_zoom_decides_as_numpy_on_infinite_and_nan_samples():
    """Bitwise the same flags and tops on 600 adversarial cases (numpy's ``np.maximum``
    propagates a NaN estimate or step; the compiled one skipped it before the fix and
    zoomed where numpy did not, 34 of 3000 such cases). Catches: a maximum that drops
    NaN, or a flag formed from the wrong samples."""
    flagged = 0
    for seed in range(600):
        parts = _zoom_samples(seed)
        with np.errstate(all="ignore"):
            c = _zoom_of_parts(*parts, 1e-3, "c")
            py = _zoom_of_parts(*parts, 1e-3, "python")
        assert np.array_equal(c[0], py[0]), seed
        assert np.array_equal(c[1], py[1], equal_nan=True), seed
        flagged += int(py[0].sum())
    assert flagged > 100  # (the cases do reach the decisions)


def _paper_shared(grid: int = 21) -> SharedRows:
    d = tomllib.loads(resources.files("colift.scenarios").joinpath("paper.toml").read_text())
    d["grid"] = {"points": grid}
    d["object"]["uncertainty"] = {"mass": [17.0, 26.0], "com": [[-0.06, 0.06], [0.0, 0.0]]}
    sh = shared_rows(torque_box(build_problem(scenario_from_dict(d))))
    assert sh is not None
    return sh


@pytest.fixture(scope="module")
def paper_shared() -> SharedRows:
    return _paper_shared()


@needs_c
def test_float32_shared_rows_are_taken_by_the_compiled_kernels(paper_shared):
    """A :class:`SharedRows` built by hand in float32: the compiled exact conditions and
    cut rows are numpy's on the same data (before the fix both raised 'lo must be ...
    contiguous float64 values' while numpy answered). Catches: the wrappers handing the
    members' coefficients to C in their own dtype."""
    sh = paper_shared
    sh32 = SharedRows(lo=sh.lo.astype(np.float32), hi=sh.hi.astype(np.float32), nu=sh.nu)
    rng = np.random.default_rng(3)
    n = rng.integers(0, sh.N, 30)
    u, x = rng.uniform(-30.0, 30.0, n.size), rng.uniform(0.0, 50.0, n.size)
    vc, sc_, _ = exact_conditions(sh32, n, u, x, "c")
    vp, sp, _ = exact_conditions(sh32, n, u, x, "python")
    F = sh.nu_both.shape[1]
    assert np.array_equal(vc[:, F:], vp[:, F:]) and np.array_equal(sc_, sp)
    np.testing.assert_allclose(vc[:, :F], vp[:, :F], rtol=0, atol=1e-12 * sp.max())
    g, P = sh.lo.shape[2], sh.lo.shape[3]
    choice = (n, rng.integers(0, F + g, n.size), rng.integers(0, P, (n.size, g)),
              rng.integers(0, P, (n.size, g)))  # fmt: skip
    assert np.array_equal(choice_rows(sh32, choice, "c"), choice_rows(sh32, choice, "python"))


@needs_c
def test_the_sddot_bounds_of_no_points_are_empty_either_way():
    """Rows of no grid point: numpy's empty (0, 2) bounds, compiled too (it raised
    'bad sizes N = 0' before the fix). Catches: the wrapper calling C with N = 0."""
    z = np.zeros((0, 3))
    for backend in ("c", "python"):
        (got,) = sddot_bounds_at(z, z, z, [np.zeros(0)], backend)
        assert got.shape == (0, 2)


@needs_c
def test_the_robust_kernels_in_threads_give_the_serial_answers(paper_shared):
    """The exact conditions and the zoom run in 4 threads at once (they release the
    GIL): each thread's answers bitwise the serial ones. Catches: scratch memory shared
    between calls (a ``static`` buffer in C)."""
    sh = paper_shared
    rng = np.random.default_rng(9)
    cases = []
    for _ in range(4):
        n = rng.integers(0, sh.N, 4000)
        cases.append((n, rng.uniform(-30.0, 30.0, n.size), rng.uniform(0.0, 50.0, n.size)))
    zooms = [_zoom_samples(s) for s in range(4)]
    big = [tuple(np.tile(p, (400,) + (1,) * (p.ndim - 1)) for p in z) for z in zooms]
    serial = [exact_conditions(sh, *c, "c")[:2] for c in cases]
    serial_zoom = [_zoom_of_parts(*z, 1e-3, "c") for z in big]
    got: dict[int, object] = {}

    def work(k: int) -> None:
        for _ in range(5):
            got[k] = (exact_conditions(sh, *cases[k], "c")[:2], _zoom_of_parts(*big[k], 1e-3, "c"))

    threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    with np.errstate(all="ignore"):
        for t in threads:
            t.start()
        for t in threads:
            t.join()
    for k in range(4):
        (v, s), (flags, top) = got[k]  # type: ignore[misc]
        assert np.array_equal(v, serial[k][0]) and np.array_equal(s, serial[k][1])
        assert np.array_equal(flags, serial_zoom[k][0])
        assert np.array_equal(top, serial_zoom[k][1], equal_nan=True)


def test_a_check_denser_than_the_compiled_zoom_takes_goes_to_numpy(monkeypatch):
    """``dense_check`` at 65 and 100 samples per interval (the compiled zoom holds 64):
    the same answer as with no compiled kernel at all (it raised 'bad sizes K = 40,
    S = 65' before the fix); and the zoom of 70 samples per interval asked of the
    compiled kernels is answered, as numpy's. Catches: the compiled zoom called beyond
    its scratch column."""
    from colift import load_scenario, plan
    from colift.planning.continuous import dense_check

    res = plan(load_scenario("paper").with_grid(41), "none")
    got = [dense_check(res, k) for k in (65, 100)]
    monkeypatch.setattr(native, "PASSES", False)
    assert got == [dense_check(res, k) for k in (65, 100)]
    monkeypatch.setattr(native, "PASSES", True)
    parts = _zoom_samples(1)
    r = np.random.default_rng(2)
    inner = r.uniform(0.0, 1.2, (parts[0].shape[0], 70, parts[0].shape[1]))
    with np.errstate(all="ignore"):  # (the samples' huge values overflow in numpy's)
        c = _zoom_of_parts(parts[0], inner, parts[2], 1e-3, "c")  # (answered by numpy)
        py = _zoom_of_parts(parts[0], inner, parts[2], 1e-3, "python")
    assert np.array_equal(c[0], py[0]) and np.array_equal(c[1], py[1])


@needs_c
def test_more_groups_than_the_compiled_conditions_take_go_to_numpy():
    """300 groups (the compiled exact conditions hold 256): the compiled backend
    answers, as numpy does (it raised 'bad sizes P = 2, g = 300'). Catches: the
    compiled conditions called beyond their scratch row."""
    rng = np.random.default_rng(6)
    N, g, P, F = 3, 300, 2, 4
    lo = rng.normal(size=(3, N, g, P))
    sh = SharedRows(lo=lo, hi=lo + 1.0, nu=rng.normal(size=(N, F, g)))
    n = np.array([0, 2, 1])
    u, x = rng.normal(size=3), rng.uniform(0.0, 1.0, 3)
    c = exact_conditions(sh, n, u, x, "c")
    py = exact_conditions(sh, n, u, x, "python")
    assert np.array_equal(c[0], py[0]) and np.array_equal(c[1], py[1])


def _random_shared(seed: int) -> tuple[SharedRows, np.ndarray, np.ndarray, np.ndarray]:
    """Random payload rows of every small shape (one stage, one member, one group, no
    facet), rounded on some seeds so that members tie, and points of random stages."""
    r = np.random.default_rng(seed)
    N, g, P, F = (int(v) for v in (r.integers(1, 6), r.integers(1, 7), r.integers(1, 5),
                                   r.integers(0, 9)))  # fmt: skip
    lo = r.normal(size=(3, N, g, P))
    lo = np.round(lo, 1) if seed % 4 == 0 else lo
    nu = r.normal(size=(N, F, g)) * (r.random((N, F, g)) < 0.6)
    sh = SharedRows(lo=lo, hi=lo + r.uniform(0.0, 2.0, lo.shape), nu=nu)
    t = int(r.integers(1, 12))
    n = r.integers(0, N, t)
    return sh, n, np.round(r.normal(size=t), 1), np.round(r.uniform(0.0, 3.0, t), 1)


@needs_c
def test_the_compiled_conditions_and_cut_rows_are_numpys_on_every_small_shape():
    """400 random payload sets of every small shape, no facet included (as many groups
    as η has coordinates): the compiled exact conditions' spreads, scales and members
    to the bit, facets to round-off, and the rows of every condition with its members
    to the bit; where there is no facet a group's row is ``lo_j − hi_j`` of its
    members. Before the fix numpy's rows of a set with no facet raised IndexError (the
    compiled ones answered). Catches: a twin that differs on a shape (a tie, one
    member, no facet)."""
    no_facet = 0
    for seed in range(400):
        sh, n, u, x = _random_shared(seed)
        vc, sc_, chc = exact_conditions(sh, n, u, x, "c")
        vp, sp, chp = exact_conditions(sh, n, u, x, "python")
        F = sh.nu_both.shape[1]
        assert np.array_equal(vc[:, F:], vp[:, F:]) and np.array_equal(sc_, sp), seed
        np.testing.assert_allclose(vc[:, :F], vp[:, :F], rtol=0, atol=1e-12 * (1 + sp.max()))
        i, c = np.nonzero(np.ones(vp.shape, dtype=bool))
        for a, b in zip(chc(i, c), chp(i, c), strict=True):
            assert np.array_equal(a, b), seed
        choice = chp(i, c)
        rows = choice_rows(sh, choice, "python")
        assert np.array_equal(choice_rows(sh, choice, "c"), rows), seed
        if F == 0:
            no_facet += 1
            st, cc, pl, ph = choice
            j = cc - F
            k = np.arange(st.size)
            want = sh.lo[:, st, j, pl[k, j]] - sh.hi[:, st, j, ph[k, j]]
            assert np.array_equal(rows, want.T), seed
    assert no_facet > 20
