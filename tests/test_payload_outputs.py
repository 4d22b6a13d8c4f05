"""What a plan of a payload set shows (issue 19, items 3 and 4): MuJoCo replays of each
payload, the nominal and robust times side by side in ``colift compare``, the figure of
each joint's torque use over the payloads.

The oracles are independent of colift's robust rows: each payload's torques come from a
problem built for that payload alone (``_alone``), as in ``tests/test_payloads.py``.
"""

from __future__ import annotations

import json
from dataclasses import replace

import mujoco
import numpy as np
import pytest

from colift import ColiftError, build_problem, load_scenario, plan
from colift.cli import main
from colift.core.payload import Payload
from colift.output.export import sample_at
from colift.output.simulate import SimSettings, simulate, simulate_payloads
from colift.results.document import result_to_dict
from colift.scenario.payloads import Uncertainty


def _alone(sc, p):
    """The scenario with payload ``p`` as its only panel."""
    return replace(sc, mass=p.mass, com=p.com, inertia=p.inertia, uncertainty=None, cases=())


def _own_torques(sc, p, res):
    """Payload ``p``'s torques along ``res`` from its own problem: ``a u + b x + c + d η``
    with ``η = B_pᵀ F_int`` (the plan's internal wrench), (N, nq)."""
    pb = build_problem(_alone(sc, p), res.s)
    u = np.append(res.sddot, res.sddot_end)
    eta = np.einsum("nik,ni->nk", pb.grasp.B, np.concatenate(list(res.internal), axis=1))
    tau = pb.a * u[:, None] + pb.b * (res.sdot**2)[:, None] + pb.c
    return tau + np.einsum("njk,nk->nj", pb.d, eta), pb.limits


@pytest.fixture(scope="module")
def uncertain():
    return load_scenario("paper-uncertain")


@pytest.fixture(scope="module")
def robust_doc(uncertain):
    res = plan(uncertain, "optimal")
    assert res.status == "ok" and len(res.payloads) == 9
    return result_to_dict(res)


# ------------------------------------------------------------------ the scene and the commands


def test_a_planar_panel_with_a_com_offset_replays_along_the_frames_path() -> None:
    """The panel body's inertial frame is the COM in the panel frame; its joints (the
    pose MuJoCo reports) are the panel frame's, the path's. Measured without the COM in
    the scene: 341 mm and 40° off the path."""
    sc = replace(load_scenario("paper").with_grid(301), com=(0.15, 0.05))
    doc = result_to_dict(plan(sc, "optimal"))
    sim = simulate(doc)
    assert sim.passed, sim.checks
    assert sim.checks["panel_position_error_mm"]["value"] < 2.0
    rp = sc.kind.replay(sc, [np.zeros(3)] * 2, sim.settings)
    body = rp.model.body("panel")
    assert np.allclose(body.ipos, [0.15, 0.05, 0.0]) and body.mass[0] == pytest.approx(20.0)


def test_a_spatial_payloads_scene_has_its_com_and_full_inertia() -> None:
    """A URDF cell's panel body carries the payload's COM and its full 3×3 inertia (off
    the diagonal too), and the replay of that payload passes."""
    I = ((0.5, 0.02, 0.0), (0.02, 0.15, 0.01), (0.0, 0.01, 0.6))  # noqa: E741
    case = Payload(5.5, (0.03, -0.01, 0.02), I)
    sc = replace(load_scenario("ur5-pair").with_grid(101), cases=(case,))
    assert sc.payloads[1] == case
    carried = sc.carrying(case)
    rp = sc.kind.replay(carried, [np.zeros(6)] * 2, SimSettings())
    m = rp.model
    b = m.body("panel").id
    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, m.body_iquat[b])
    R = R.reshape(3, 3)
    assert np.allclose(m.body_ipos[b], case.com)
    assert np.allclose(R @ np.diag(m.body_inertia[b]) @ R.T, np.array(I), rtol=0, atol=1e-12)
    assert m.body_mass[b] == pytest.approx(5.5)
    doc = result_to_dict(plan(sc, "optimal"))
    sim = simulate(doc, payload=1)
    assert sim.passed and sim.index == 1 and sim.payload == case, sim.checks


def test_the_commands_are_the_payloads_own_torques(uncertain, robust_doc) -> None:
    """At the grid points the replay's feed-forward (the plan's motion with payload K)
    equals payload K's torques from its own problem with the plan's internal wrench
    (and differs from the nominal's)."""
    res = plan(uncertain.with_grid(101), "optimal")  # (only checked plans are replayed)
    assert res.status == "ok"
    doc = result_to_dict(res)
    for k in (0, 8):
        p = uncertain.payloads[k]
        own, U = _own_torques(uncertain, p, res)
        # a grid point's sample opens its interval (the last one, at T, ends the last)
        tr = sample_at(doc, res.t[:-1], p)
        tau = np.concatenate(list(tr.tau), axis=1)
        assert np.abs(tau - own[:-1]).max() / U.max() < 1e-6, k
    nominal = np.concatenate(list(sample_at(doc, res.t[:-1]).tau), axis=1)
    assert np.abs(tau - nominal).max() > 10.0


def test_an_index_outside_the_plan_is_refused(robust_doc) -> None:
    with pytest.raises(ColiftError, match=r"^simulate.payload: 9 is out of range"):
        simulate(robust_doc, payload=9)
    with pytest.raises(ColiftError, match=r"^simulate.payload: expected a payload index"):
        simulate(robust_doc, payload="2")  # type: ignore[arg-type]


# ------------------------------------------------------------------ the negative control


def test_the_nominal_plan_fails_the_heaviest_payload_the_robust_plan_holds_all(
    uncertain, robust_doc
) -> None:
    """The nominal panel's plan replayed with the 26 kg corner asks for torques well
    beyond the limits and leaves the path; the robust plan replayed with each of the
    nine payloads stays within the limits and on the path."""
    nominal = plan(_alone(uncertain, uncertain.payloads[0]), "optimal")
    heavy = [p for p in uncertain.payloads if p.mass == 26.0]
    sims = [simulate(result_to_dict(nominal), payload=p) for p in heavy]
    worst = max(sims, key=lambda s: s.checks["requested_torque_use"]["value"])
    req = worst.checks["requested_torque_use"]
    assert not worst.passed and worst.index is None
    assert req["value"] > 1.5 and req["saturated_steps"] > 100
    assert all(not s.passed for s in sims)
    robust = simulate_payloads(robust_doc)
    assert len(robust) == 9 and [s.index for s in robust] == list(range(9))
    for s in robust:
        assert s.passed, (s.index, s.checks)
        assert s.checks["requested_torque_use"]["value"] <= 1.0 + 1e-3 + 1e-6
        assert s.checks["panel_position_error_mm"]["value"] < 2.0


# ------------------------------------------------------------------ colift simulate --payload


@pytest.fixture(scope="module")
def robust_file(tmp_path_factory, robust_doc):
    from colift.results.document import write_json

    path = tmp_path_factory.mktemp("robust") / "robust.json"
    write_json(path, robust_doc)
    return path


def test_cli_simulate_every_payload(robust_file, tmp_path, capsys) -> None:
    out = tmp_path / "sim.json"
    assert main(["simulate", str(robust_file), "--payload", "all", "-o", str(out)]) == 0
    text = capsys.readouterr().out
    rows = [ln for ln in text.splitlines() if ln.strip()[:1].isdigit()]
    assert len(rows) == 9 and all(ln.rstrip().endswith("PASS") for ln in rows)
    assert "verdict: PASS (9 of 9 payloads pass)" in text
    doc = json.loads(out.read_text())
    assert doc["passed"] and [r["payload"]["index"] for r in doc["payloads"]] == list(range(9))
    assert doc["payloads"][8]["payload"]["mass"] == 26.0
    assert "requested_torque_use" in doc["payloads"][3]["checks"]


def test_cli_simulate_one_payload(robust_file, tmp_path, capsys) -> None:
    out = tmp_path / "sim.json"
    assert main(["simulate", str(robust_file), "--payload", "6", "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert text.startswith("payload 6 of the plan's 9: 26 kg, COM (0.06, 0) m")
    doc = json.loads(out.read_text())
    assert doc["payload"]["index"] == 6 and doc["payload"]["com"] == [0.06, 0.0]
    assert list(doc)[1:4] == ["passed", "checks", "final_state"]


@pytest.mark.parametrize(
    ("value", "says"),
    [
        ("9", "--payload: 9 is out of range: the plan holds payloads 0 to 8"),
        ("x", "argument --payload: payload must be 'all' or a payload index"),
        ("-1", "argument --payload: payload must be 'all' or a payload index"),
        ("1.5", "argument --payload: payload must be 'all' or a payload index"),
        ("", "argument --payload: payload must be 'all' or a payload index"),
    ],
)
def test_cli_simulate_bad_payload(robust_file, tmp_path, capsys, value, says) -> None:
    out = tmp_path / "sim.json"
    assert main(["simulate", str(robust_file), f"--payload={value}", "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert says in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert not out.exists()


def test_cli_simulate_a_plan_of_one_payload(tmp_path, capsys) -> None:
    """No payload set: ``--payload 0`` and ``all`` replay the one panel as before, with
    the same output; any other index is refused."""
    plan_file, out = tmp_path / "plan.json", tmp_path / "sim.json"
    assert main(["plan", "paper", "--grid", "201", "-o", str(plan_file)]) == 0
    capsys.readouterr()
    assert main(["simulate", str(plan_file), "-o", str(out)]) == 0
    plain = capsys.readouterr().out
    assert plain.startswith("colift simulate:") and "payload" not in plain
    assert "payload" not in json.loads(out.read_text())
    assert main(["simulate", str(plan_file), "--payload", "0"]) == 0
    assert capsys.readouterr().out == plain.replace(f"  wrote {out}\n", "")
    assert main(["simulate", str(plan_file), "--payload", "all"]) == 0
    assert "verdict: PASS (1 of 1 payloads pass)" in capsys.readouterr().out
    assert main(["simulate", str(plan_file), "--payload", "1", "-o", str(out)]) == 2
    assert "--payload: 1 is out of range: the plan holds only payload 0" in capsys.readouterr().err


def test_a_scenario_carrying_one_payload_is_checked() -> None:
    sc = load_scenario("paper")
    with pytest.raises(ColiftError, match="object.mass"):
        sc.carrying(Payload(-1.0, (0.0, 0.0), 1.0))
    assert sc.carrying(sc.payloads[0]) == sc
    unc = replace(sc, uncertainty=Uncertainty(mass=(18.0, 22.0)))
    heavy = unc.carrying(unc.payloads[2])
    assert heavy.mass == 22.0 and heavy.payloads == (unc.payloads[2],)


# ------------------------------------------------------------------ colift compare


#: the table's header for a scenario of one payload, as it was before payload sets
PLAIN_HEAD = (
    "strategy  status        T [s] speed-up  MVC area mean |e| ṡ/MVC %  int F [N] "
    "int n [N·m] torque %  vel % time [ms]"
)


def test_compare_shows_the_nominal_and_robust_times(uncertain, tmp_path, capsys) -> None:
    out = tmp_path / "table.json"
    assert main(["compare", "paper-uncertain", "--grid", "101", "-o", str(out)]) == 0
    lines = capsys.readouterr().out.splitlines()
    head = lines[1]
    assert head.split()[:8] == ["strategy", "status", "T", "[s]", "T", "nom", "[s]", "cost"]
    doc = json.loads(out.read_text())
    sc = uncertain.with_grid(101)
    for row in doc["rows"]:
        T, Tn = row["traversal_time"], row["t_nominal"]
        # independently: the same strategy for the nominal panel alone
        assert Tn == plan(_alone(sc, sc.payloads[0]), row["strategy"]).traversal_time
        assert T > Tn and row["robust_cost"] == pytest.approx(100 * (T / Tn - 1), rel=1e-12)
        line = next(ln for ln in lines[3:] if ln.startswith(row["strategy"]))
        assert line.split()[2:5] == [f"{T:.4f}", f"{Tn:.4f}", f"{row['robust_cost']:+.1f}"]
    assert any(ln.startswith("note: T holds all 9 payloads") for ln in lines)
    # the report's table: the same two columns after T
    from colift.output.report import _strategies
    from colift.planning.analysis import CompareRow

    rows = [CompareRow(**{**r, "warnings": tuple(r["warnings"])}) for r in doc["rows"]]
    table = "".join(_strategies(rows, {r.strategy: ("PASS", "") for r in rows}, True))
    assert "<th>T [s]</th><th>T nominal [s]</th><th>robust cost [%]</th>" in table
    r0 = rows[1]
    assert f"<td>{r0.traversal_time:.4f}</td><td>{r0.t_nominal:.4f}</td>" in table
    assert "<dt>robust cost</dt>" in table


def test_compare_of_one_payload_is_unchanged(tmp_path, capsys) -> None:
    out = tmp_path / "table.json"
    assert main(["compare", "paper", "--grid", "31", "-o", str(out)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[1] == PLAIN_HEAD and not any("payloads" in ln for ln in lines)
    rows = json.loads(out.read_text())["rows"]
    assert all("t_nominal" not in r and "robust_cost" not in r for r in rows)
    from colift.output.report import _strategies

    table = "".join(_strategies([], {}))
    assert "T nominal" not in table and "robust cost" not in table


# ------------------------------------------------------------------ the figure


def test_the_payload_torque_figure_draws_the_envelope_over_payloads(uncertain) -> None:
    """Each joint's drawn envelope is ``max_p |τ_p(s)|/U`` and its nominal curve the
    nominal payload's, both recomputed from each payload's problem built alone."""
    import matplotlib.pyplot as plt

    from colift.output.plot import figures_for

    sc = uncertain.with_grid(101)
    res = plan(sc, "optimal", check=False)
    assert res.status == "ok"
    doc = result_to_dict(res)
    figs = figures_for(doc)
    fig = figs["payload_torques"]
    own = []
    for p in sc.payloads:
        tau, U = _own_torques(sc, p, res)
        own.append(np.abs(tau) / U)
    own = np.array(own)
    env = own.max(axis=0)
    axes = [ax for ax in fig.axes if ax.get_visible()]
    assert len(axes) == 6
    for c, ax in enumerate(axes):  # robot-major, joint by joint
        lines = {ln.get_label(): ln for ln in ax.get_lines()}
        top = lines["max over the 9 payloads"]
        assert np.allclose(top.get_xdata(), res.s, rtol=0, atol=0)
        assert np.allclose(top.get_ydata(), env[:, c], rtol=1e-9, atol=1e-9), c
        assert np.allclose(lines["nominal payload"].get_ydata(), own[0, :, c], rtol=0, atol=1e-9)
    # the robust plan is bound by some payload other than the nominal one
    assert env.max() == pytest.approx(1.0, abs=1e-6) and own[0].max() < 0.99
    for f in figs.values():
        plt.close(f)
    plain = figures_for(result_to_dict(plan(load_scenario("paper").with_grid(51), "none")))
    assert "payload_torques" not in plain
    for f in plain.values():
        plt.close(f)


@pytest.mark.parametrize(
    ("edit", "verb", "says"),
    [
        (lambda d: d.pop("eta"), "plot", "result.eta: expected"),
        (lambda d: d.__setitem__("eta", [[1.0, 2.0]]), "plot", "result.eta: expected"),
        (lambda d: d.__setitem__("eta", "x"), "simulate", "result.eta: must be an array"),
    ],
)
def test_a_malformed_file_is_one_line_and_writes_nothing(
    robust_doc, tmp_path, capsys, edit, verb, says
) -> None:
    doc = json.loads(json.dumps(robust_doc))
    edit(doc)
    path, out = tmp_path / "edited.json", tmp_path / "out"
    path.write_text(json.dumps(doc))
    args = ["--out", str(out)] if verb == "plot" else ["--payload", "all", "-o", str(out)]
    assert main([verb, str(path), *args]) == 2
    err = capsys.readouterr().err
    assert says in err and len(err.strip().splitlines()) == 1
    assert not out.exists() or not any(out.iterdir())
