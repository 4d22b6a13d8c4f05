"""The CLI in-process: summaries, JSON, and one-line errors with no output file."""

from __future__ import annotations

import json

import pytest
from conftest import variant

from colift.cli import main
from colift.scenario import scenario_to_toml


def _write_toml(path, d):
    from colift import scenario_from_dict

    path.write_text(scenario_to_toml(scenario_from_dict(d)))
    return str(path)


def test_plan_paper_summary_and_json(tmp_path, capsys):
    out = tmp_path / "result.json"
    assert main(["plan", "paper", "--grid", "301", "--output", str(out)]) == 0
    text = capsys.readouterr().out
    for needle in ("traversal time", "mean MVC", "binding joints", "compute time", "common"):
        assert needle in text
    doc = json.loads(out.read_text())
    for key in (
        "colift_version",
        "scenario",
        "strategy",
        "status",
        "message",
        "grid",
        "traversal_time",
        "s",
        "sdot",
        "sddot",
        "t",
        "mvc",
        "torques",
        "wrenches",
        "internal_wrenches",
        "switching_points",
        "timings",
    ):
        assert key in doc
    assert doc["status"] == "ok" and doc["grid"] == 301
    assert len(doc["sddot"]) == 300 and len(doc["s"]) == 301
    assert set(doc["mvc"]["robots"]) == {"left", "right"}
    assert len(doc["torques"]["left"][0]) == 3
    assert doc["traversal_time"] == pytest.approx(doc["t"][-1])


def test_scenario_show_fills_defaults(capsys):
    assert main(["scenario", "show", "paper"]) == 0
    text = capsys.readouterr().out
    assert "link_inertia" in text and "mvc_cap = 100.0" in text


def test_unknown_strategy_lists_choices(capsys):
    assert main(["plan", "paper", "--strategy", "magic"]) == 2
    err = capsys.readouterr().err
    assert "magic" in err and "none" in err
    assert len(err.strip().splitlines()) == 1


def _bad(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


@pytest.mark.parametrize(
    "make, needle",
    [
        (lambda tp: _bad(tp, "broken.toml", "[object\n"), "not valid TOML"),
        (lambda tp: str(tp / "missing.toml"), "cannot read"),
        (
            lambda tp: _bad(tp, "nan.toml", scenario_to_toml_variant(**{"object.mass": "nan"})),
            "object.mass",
        ),
        (
            lambda tp: _bad(
                tp, "len.toml", scenario_to_toml_variant(**{"robots[0].link_lengths": "[1.6, 1.4]"})
            ),
            "robots[0].link_lengths",
        ),
        (
            lambda tp: _bad(
                tp,
                "neg.toml",
                scenario_to_toml_variant(**{"robots[0].link_masses": "[7.0, -5.0, 3.0]"}),
            ),
            "robots[0].link_masses[1]",
        ),
        (
            lambda tp: _bad(tp, "unknown.toml", scenario_to_toml_variant(**{"object.color": "1"})),
            "object.color",
        ),
        (lambda tp: _bad(tp, "one.toml", one_robot()), "at least 2 robots are needed"),
        (
            lambda tp: _write_toml(tp / "far.toml", variant(**{"path.end": [1.2, 4.0, 0.0]})),
            "robot 'left' at s=",
        ),
        (
            lambda tp: _write_toml(tp / "heavy.toml", variant(**{"object.mass": 400.0})),
            "cannot hold the panel at rest",
        ),
        (
            lambda tp: _write_toml(
                tp / "stretched.toml", variant(**{"robots[0].base": [1.2 - 0.5 - 0.25 - 3.0, 1.2]})
            ),
            "singular pose",
        ),
    ],
)
def test_bad_input_one_line_nonzero_no_output(tmp_path, capsys, make, needle):
    src = make(tmp_path)
    out = tmp_path / "out.json"
    code = main(["plan", src, "--grid", "51", "--output", str(out)])
    err = capsys.readouterr().err
    assert code == 2
    assert needle in err
    assert len(err.strip().splitlines()) == 1
    assert "Traceback" not in err
    assert not out.exists()
    assert not list(tmp_path.glob(".out.json.*"))


def scenario_to_toml_variant(**raw: str) -> str:
    """Paper TOML with some values replaced by raw TOML text (to express NaN etc.)."""
    lines = scenario_to_toml(__import__("colift").load_scenario("paper")).splitlines()
    out, robot, section = [], -1, ""
    for line in lines:
        if line.startswith("[[robots]]"):
            robot += 1
            section = f"robots[{robot}]"
        elif line.startswith("["):
            section = line.strip("[]")
        key = line.split(" = ")[0] if " = " in line else None
        full = f"{section}.{key}" if key else None
        out.append(f"{key} = {raw.pop(full)}" if full in raw else line)
    for full, value in raw.items():  # fields the file does not have: add to their table
        table, key = full.split(".")
        out.insert(out.index(f"[{table}]") + 1, f"{key} = {value}")
    return "\n".join(out) + "\n"


def one_robot() -> str:
    text = scenario_to_toml(__import__("colift").load_scenario("paper"))
    return text[: text.rindex("[[robots]]")]


def test_infeasible_plan_writes_status_and_exits_1(tmp_path, capsys):
    d = variant(**{"planner.start_speed": 50.0})
    src = _write_toml(tmp_path / "fast.toml", d)
    out = tmp_path / "r.json"
    assert main(["plan", src, "--grid", "51", "--output", str(out)]) == 1
    doc = json.loads(out.read_text())
    assert doc["status"] == "infeasible" and doc["s_fail"] == 0.0
    assert doc["traversal_time"] is None
    assert "infeasible" in capsys.readouterr().out


def test_compare_table_and_json(tmp_path, capsys):
    import numpy as np

    from colift import load_scenario, plan
    from colift.planning.analysis import mvc_area

    out = tmp_path / "table.json"
    assert main(["compare", "paper", "--grid", "201", "--output", str(out)]) == 0
    text = capsys.readouterr().out
    rows = {r["strategy"]: r for r in json.loads(out.read_text())["rows"]}
    assert list(rows) == ["none", "optimal", "fuzzy"]
    sc = load_scenario("paper").with_grid(201)
    for name, row in rows.items():
        res = plan(sc, name)
        assert row["traversal_time"] == pytest.approx(res.traversal_time, rel=1e-12)
        assert row["speedup"] == pytest.approx(rows["none"]["traversal_time"] / res.traversal_time)
        assert row["mvc_area"] == pytest.approx(mvc_area(res.s, res.mvc_common))
        left, right = res.mvc_robots.values()
        assert row["mean_abs_e"] == pytest.approx(np.mean(np.abs(left - right)))
        assert row["peak_internal_force"] == pytest.approx(
            np.abs(res.internal[:, :, :2]).max(), abs=1e-9
        )
        assert row["peak_torque_use"] == pytest.approx(100 * res.torque_use().max())
        assert row["peak_mvc_use"] == pytest.approx(100 * np.max(res.sdot / res.mvc_common))
        touches = any(p.kind == "mvc_touch" for p in res.switching)
        assert (row["peak_mvc_use"] > 99.99) == touches
        if name == "fuzzy":  # no friction on paper: the same |e| the fuzzy loop reports
            assert row["mean_abs_e"] == pytest.approx(res.extras["mean_abs_e_after"])
    assert rows["none"]["peak_internal_force"] == 0.0
    slower = [n for n, r in rows.items() if r["speedup"] < 1]
    for n in rows:
        assert (f"note: {n!r} is SLOWER than 'none'" in text) == (n in slower)


def test_tradeoff_writes_csv_and_json(tmp_path, capsys):
    base = tmp_path / "t"
    assert (
        main(
            [
                "tradeoff",
                "paper",
                "--grid",
                "101",
                "--internal-force",
                "0,50,inf",
                "--output",
                str(base),
            ]
        )
        == 0
    )
    lines = (tmp_path / "t.csv").read_text().strip().splitlines()
    doc = json.loads((tmp_path / "t.json").read_text())
    assert len(lines) == 4 and len(doc["points"]) == 3
    times = [p["traversal_time"] for p in doc["points"]]
    assert times[0] >= times[1] >= times[2]
    assert times[0] > times[2]  # a squeeze limit of 0 N costs time on paper
    text = capsys.readouterr().out
    assert all(f"{T:.4f}" in text for T in times)
    csv_times = [float(line.split(",")[2]) for line in lines[1:]]
    assert csv_times == times
