"""design.md §5: a ζ(s) chosen for the MVC alone breaks the motion at low speed.

Take, at each ``s``, the internal wrench that maximises the common MVC (an
independent LP per point, scipy HiGHS). Fixed along the path, it makes the
rest-to-rest problem infeasible; scaled back only until the panel is holdable at
rest, the plan crawls. colift reports both truthfully, and ``optimal``, which picks
η jointly with the profile, reaches the same MVC without either problem.
"""

from __future__ import annotations

import numpy as np
import pytest
from oracles import mvc_lp

from colift import plan
from colift.cli import summary
from colift.problem.boxes import torque_box
from colift.problem.problem import build_problem
from colift.strategies.base import FixedEta as FixedDistribution
from colift.strategies.base import Strategy
from colift.strategies.fuzzy import holdable_scale


class FixedEta(Strategy):
    """η(s) given in advance (test-only)."""

    name = "fixed-eta"

    def __init__(self, eta: np.ndarray) -> None:
        self.eta = eta

    # issue 10: a strategy is one pure call returning a frozen decision
    def distribute(self, pb, ref=None):
        return FixedDistribution(strategy=self.name, values=self.eta)


@pytest.fixture(scope="module")
def greedy(paper):
    pb = build_problem(paper.with_grid(101))
    box = torque_box(pb)
    x, eta = zip(*(mvc_lp(box, i) for i in range(pb.N)), strict=True)
    return pb, box, np.array(x), np.array(eta)


def test_mvc_maximising_zeta_is_infeasible_at_rest(greedy):
    pb, box, x, eta = greedy
    res = plan(pb.scenario, FixedEta(eta), problem=pb)
    assert res.status == "infeasible" and res.s_fail is not None
    # where and why, from the LP alone: the MVC-maximising η pins s̈ and ṡ² to one LP
    # vertex, so at s = 1 the only admissible speed is ṡ = √x_LP > 0, and rest-to-rest
    # fails right there, at the end speed, before any backward step
    assert res.s_fail == 1.0
    assert res.message.startswith("end speed ṡ=0 is not admissible at s=1")
    at_end = f"{np.sqrt(x[-1]):.6g}"
    assert f"(admissible ṡ there is [{at_end}, {at_end}])" in res.message
    assert res.traversal_time is None and np.all(np.isfinite(res.t))
    # yet that η(s) does reach the largest MVC, which `optimal` also reaches
    # (collocation: the MVC of the points themselves, as the LP's)
    colloc = pb.scenario.with_planner(discretization="collocation")
    opt = plan(colloc, "optimal", problem=pb, check=False)
    assert np.sqrt(x) == pytest.approx(opt.mvc_common, rel=1e-6)
    none = plan(pb.scenario, "none", problem=pb, check=False)
    assert opt.traversal_time < none.traversal_time


def test_holdable_but_nothing_more_crawls(greedy):
    pb, box, x, eta = greedy
    T_none = plan(pb.scenario, "none", problem=pb).traversal_time
    bare = eta * holdable_scale(box, eta, 0.0)[:, None]  # holdable at rest, no margin
    res = plan(pb.scenario, FixedEta(bare), problem=pb)
    assert res.status == "ok" and res.traversal_time > 100 * T_none
    assert any("nearly stops" in w for w in res.warnings)  # said plainly, not only as T
    assert "WARNING         the profile nearly stops" in summary(res)
    roomy = eta * holdable_scale(box, eta, 0.1)[:, None]  # the fuzzy strategy's margin
    res = plan(pb.scenario, FixedEta(roomy), problem=pb)
    assert res.status == "ok" and T_none < res.traversal_time < 10 * T_none
    assert not any("nearly stops" in w for w in res.warnings)  # step warnings may remain
