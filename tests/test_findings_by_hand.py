"""The report's finding lines on result documents built by hand: the shares of the
motion's time on the MVC and on an edge of the s̈ band, and the check's verdict."""

from __future__ import annotations

import pytest

from colift.output.findings import bound_shares, finding


def _doc(**over):
    """Five points 0.1 s apart (each inner point stands for 0.1 s, each end for 0.05 s,
    of 0.4 s): on the MVC at points 1 and 2 (point 2 only 0.05 % below it), 0.5 % below
    at point 3; ``s̈`` on the band's upper edge at points 2 and 3, inside it elsewhere."""
    doc = {
        "status": "ok",
        "t": [0.0, 0.1, 0.2, 0.3, 0.4],
        "sdot": [0.0, 2.0, 1.999, 1.99, 0.0],
        "mvc": {"common": [3.0, 2.0, 2.0, 2.0, 3.0]},
        "sddot": [5.0, 0.0, 2.0, -4.0],
        "sddot_end": -4.0,
        "sddot_range": {"min": [-9.0, -9.0, -9.0, -9.0, -9.0], "max": [9.0, 1.0, 2.0, -4.0, 9.0]},
        "continuous_check": None,
        "s": [0.0, 0.25, 0.5, 0.75, 1.0],
        "torques": {"left": [[1.0], [2.0], [3.0], [2.0], [1.0]]},
        "torque_limits": {"left": [10.0]},
    }
    doc.update(over)
    return doc


def test_shares_on_the_mvc_and_on_the_band_edge_by_hand():
    """On the MVC (within 0.1 %): points 1, 2 → 0.2 s of 0.4; on the band edge but off the
    MVC: point 3 only (point 2 is on both and counts for the MVC) → 0.1 s of 0.4."""
    on_mvc, edge = bound_shares(_doc())
    assert on_mvc == pytest.approx(0.5, abs=1e-12)
    assert edge == pytest.approx(0.25, abs=1e-12)


@pytest.mark.parametrize("passed, word", [(True, "passed"), (False, "FAILED")])
def test_the_finding_states_the_checks_verdict(passed, word):
    cc = {
        "max_ratio": 1.02 if not passed else 0.99,
        "passed": passed,
        "joint": "left.joint1",
        "where_s": 0.5,
        "tolerance": 0.001,
    }
    line = finding(_doc(continuous_check=cc), None)
    assert f"the check {word}" in line
