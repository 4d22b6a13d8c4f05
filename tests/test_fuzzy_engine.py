"""The Mamdani engine against scikit-fuzzy, and the Fig. 8 transcription cell by cell."""

from __future__ import annotations

import numpy as np
import pytest

from colift.strategies.fuzzy_engine import TERMS, infer, memberships, output_universe
from colift.strategies.fuzzy_rules import FIG8, TABLES, VERTICAL

# The transcription of Fig. 8, compared cell by cell with colift's data.
EXPECTED = {
    "zeta1_static": """NB NS NS NB NB / NS NS NS NS NS / ZE ZE ZE ZE ZE / PS PS NS PS PB /
                       PB PB NS PB PB""",
    "zeta1_velocity": """NB NS NS NB ZE / NS NS NS ZE NS / ZE ZE ZE ZE ZE / PS ZE NS PS PS /
                         ZE PB NS PB PB""",
    "zeta7_static": """PS PS NS PS PB / PB PB NS PB PS / ZE ZE ZE ZE ZE / NB NS NS NB NS /
                       NS NS NS NS NB""",
    "zeta7_velocity": """NB NS NS NB ZE / NS NS NS ZE NS / ZE ZE ZE ZE ZE / PS ZE NS PS PB /
                         ZE PB NS PB PB""",
}


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_fig8_tables_cell_by_cell(name):
    rows = [r.split() for r in EXPECTED[name].split("/")]
    table = FIG8[name].table
    assert len(table) == 5
    for r in range(5):
        for c in range(5):
            assert table[r][c] == rows[r][c], (name, TERMS[r], TERMS[c])


def test_vertical_variant_tables_are_what_the_readme_states():
    """colift's ζ2/ζ8 tables: static follows e alone, velocity is the clipped diagonal
    PD table, both negated (ζ2 < 0 for e > 0); ζ8 is ζ2 with every term negated."""
    idx = {t: k - 2 for k, t in enumerate(TERMS)}
    s2, v2 = VERTICAL["zeta2_static"].table, VERTICAL["zeta2_velocity"].table
    s8, v8 = VERTICAL["zeta8_static"].table, VERTICAL["zeta8_velocity"].table
    for r in range(5):
        for c in range(5):
            assert idx[s2[r][c]] == -(r - 2)
            assert idx[v2[r][c]] == -int(np.clip((r - 2) + (c - 2), -2, 2))
            assert idx[s8[r][c]] == -idx[s2[r][c]] and idx[v8[r][c]] == -idx[v2[r][c]]
    assert set(TABLES) == {1, 2, 7, 8}
    assert TABLES[1][0] is FIG8["zeta1_static"] and TABLES[7][1] is FIG8["zeta7_velocity"]


def test_memberships_partition_and_saturate():
    v = np.linspace(-1.5, 1.5, 301)
    mu = memberships(v)
    assert np.allclose(mu.sum(axis=1), 1.0)
    assert np.all(mu[v <= -1, 0] == 1.0) and np.all(mu[v >= 1, 4] == 1.0)
    assert np.allclose(memberships(np.array([-0.5, 0.0, 0.5])), np.eye(5)[[1, 2, 3]])


def test_exact_centroid_matches_a_fine_sampled_universe():
    rng = np.random.default_rng(8)
    r_in, c_in = rng.uniform(-1.2, 1.2, (2, 200))
    for table in FIG8.values():
        exact = infer(table, r_in, c_in)
        sampled = infer(table, r_in, c_in, output_universe(40001))
        assert np.allclose(exact, sampled, rtol=0, atol=1e-8)


def _skfuzzy_system(table, z):
    import skfuzzy as fuzz
    from skfuzzy import control as ctrl

    uni = np.linspace(-1, 1, 401)
    a = ctrl.Antecedent(uni, "row")
    b = ctrl.Antecedent(uni, "col")
    out = ctrl.Consequent(z, "out", defuzzify_method="centroid")
    for var, u in ((a, uni), (b, uni), (out, z)):
        var["NB"] = fuzz.trapmf(u, [-2, -2, -1, -0.5])
        var["NS"] = fuzz.trimf(u, [-1, -0.5, 0])
        var["ZE"] = fuzz.trimf(u, [-0.5, 0, 0.5])
        var["PS"] = fuzz.trimf(u, [0, 0.5, 1])
        var["PB"] = fuzz.trapmf(u, [0.5, 1, 2, 2])
    rules = []
    for r, rt in enumerate(TERMS):
        for c, ct in enumerate(TERMS):
            rules.append(
                ctrl.Rule(a[rt] & b[ct], out[table[r][c]], and_func=np.fmin, or_func=np.fmax)
            )
    return ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules))


ENGINE_TABLES = {**FIG8, **{k: VERTICAL[k] for k in ("zeta2_static", "zeta2_velocity")}}


@pytest.mark.parametrize("name", sorted(ENGINE_TABLES))
def test_engine_matches_scikit_fuzzy(name):
    # scikit-fuzzy integrates samples (adding the clip points); a 20001-point universe
    # makes its remaining discretisation error ~1e-9, below the 1e-6 tolerance
    sim = _skfuzzy_system(ENGINE_TABLES[name].table, output_universe(20001))
    rng = np.random.default_rng(7)
    r_in = rng.uniform(-1.3, 1.3, 40)
    c_in = rng.uniform(-1.3, 1.3, 40)
    ours = infer(ENGINE_TABLES[name], r_in, c_in)
    for i in range(40):
        sim.input["row"] = float(np.clip(r_in[i], -1, 1))  # saturation, as colift does
        sim.input["col"] = float(np.clip(c_in[i], -1, 1))
        sim.compute()
        assert ours[i] == pytest.approx(sim.output["out"], abs=1e-6)
