"""The fuzzy figure draws the ζ elements it names, for every wrench layout.

The paper numbers ζ over two robots' full wrenches ``(f1, n1, f2, n2)``; a stacked
wrench of ``w = 3`` components per robot has ``f2x`` in column 3, one of ``w = 6`` in
column 6. A figure that hard-codes column 3 draws ``n1x`` (zero throughout for the
two UR5s) and calls it ζ7 = f2x.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from colift import load_scenario, plan
from colift.output.plot import fig_fuzzy
from colift.results.document import result_to_dict


def _zeta_lines(doc):
    import matplotlib.pyplot as plt

    fig = fig_fuzzy(doc)
    try:
        return {ln.get_label(): np.asarray(ln.get_ydata()) for ln in fig.axes[1].get_lines()}
    finally:
        plt.close(fig)


@pytest.mark.parametrize(("name", "grid", "column"), [("ur5-pair", 21, 6), ("paper", 41, 3)])
def test_zeta7_line_is_the_f2x_column_of_zeta(name, grid, column):
    """Catches: ζ7 taken from a fixed column instead of the wrench layout (for the
    UR5s the old figure drew column 3, n1x, a flat zero)."""
    sc = load_scenario(name).with_grid(grid)
    res = plan(sc, "fuzzy")
    assert res.ok, res.message
    doc = json.loads(json.dumps(result_to_dict(res)))
    zeta = np.asarray(doc["strategy_data"]["zeta"])
    ix = sc.index
    f2x = ix.wrench(1).start + ix.components.index("fx")
    assert f2x == column and zeta.shape[1] == ix.nw
    assert np.abs(zeta[:, f2x]).max() > 1.0  # the fuzzy rules drive it: not a flat line
    lines = _zeta_lines(doc)
    assert set(lines) == {"ζ1 = f1x", "ζ7 = f2x"}
    np.testing.assert_array_equal(lines["ζ7 = f2x"], zeta[:, f2x])
    np.testing.assert_array_equal(lines["ζ1 = f1x"], zeta[:, ix.components.index("fx")])
