"""Random bad input never escapes as a traceback: exit 0, 1 or 2, one line on error."""

from __future__ import annotations

import copy
import json
import math

import pytest
from conftest import paper_dict
from hypothesis import given, settings
from hypothesis import strategies as st

from colift.cli import main
from colift.scenario import scenario_from_dict, scenario_to_toml

BAD_VALUES = st.one_of(
    st.none(),
    st.booleans(),
    st.text(max_size=5),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-5, 5),
    st.lists(st.floats(allow_nan=True, allow_infinity=True, width=32), max_size=4),
    st.dictionaries(st.text(max_size=3), st.integers(), max_size=2),
)


def _paths(d, prefix=()):
    if isinstance(d, dict):
        for k, v in d.items():
            yield prefix + (k,)
            yield from _paths(v, prefix + (k,))
    elif isinstance(d, list):
        for i, v in enumerate(d):
            yield prefix + (i,)
            yield from _paths(v, prefix + (i,))


PATHS = list(_paths(paper_dict()))


def _set(d, path, value):
    node = d
    for p in path[:-1]:
        node = node[p]
    node[path[-1]] = value


@given(path=st.sampled_from(PATHS), value=BAD_VALUES)
@settings(max_examples=150)
def test_mutated_scenarios_fail_cleanly(path, value):
    from colift import ColiftError

    d = copy.deepcopy(paper_dict())
    original = _get(d, path)
    _set(d, path, value)
    try:
        scenario_from_dict(d)
    except ColiftError as exc:
        msg = str(exc)
        assert "\n" not in msg and msg
    else:
        # accepted: then it must not be a change that no schema could accept
        assert not _must_reject(original, value), (path, original, value)


def _get(d, path):
    node = d
    for p in path:
        node = node[p]
    return node


def _is_number(v):
    return isinstance(v, int | float) and not isinstance(v, bool)


def _must_reject(original, value) -> bool:
    """A mutation every scenario field refuses, whatever the field: a number replaced by
    a non-number or by NaN, a string by a non-string, an array by a non-array, a table
    by a non-table. (Other changes, e.g. 5 -> -5, depend on the field.)"""
    if _is_number(original):
        return not _is_number(value) or (isinstance(value, float) and math.isnan(value))
    if isinstance(original, str):
        return not isinstance(value, str)
    if isinstance(original, list):
        return not isinstance(value, list)
    if isinstance(original, dict):
        return not isinstance(value, dict)
    return False


@pytest.mark.parametrize(
    "text",
    ["", "[[robots]]\n", "name = 1\n", "\x00\x01", "[object]\nmass = 'heavy'\n", "grid = 5\n"],
)
def test_garbage_files_exit_2(tmp_path, capsys, text):
    p = tmp_path / "g.toml"
    p.write_text(text)
    out = tmp_path / "o.json"
    assert main(["plan", str(p), "--output", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("colift: error:") and len(err.strip().splitlines()) == 1
    assert not out.exists()


@given(mass=st.floats(1.0, 300.0), lim=st.floats(20.0, 900.0), dy=st.floats(-1.5, 2.5))
@settings(max_examples=25)
def test_physical_extremes_give_an_exit_code_not_a_crash(tmp_path_factory, mass, lim, dy):
    d = paper_dict()
    d["grid"] = {"points": 31}
    d["object"]["mass"] = mass
    d["robots"][1]["torque_limits"][1] = lim
    d["path"]["end"][1] = 1.2 + dy
    try:
        text = scenario_to_toml(scenario_from_dict(d))
    except Exception:  # noqa: BLE001 - scenario_from_dict must accept these physical values
        pytest.fail("valid numbers rejected")
    p = tmp_path_factory.mktemp("x") / "s.toml"
    p.write_text(text)
    out = p.with_suffix(".json")
    code = main(["plan", str(p), "--strategy", "optimal", "--output", str(out)])
    assert code in (0, 1, 2)
    if code in (0, 1):
        doc = json.loads(out.read_text())
        assert (doc["status"] == "ok") == (code == 0)
        assert doc["status"] in ("ok", "infeasible", "limits_exceeded")
        if code == 0:
            assert math.isfinite(doc["traversal_time"])
    else:
        assert not out.exists()


@pytest.fixture(scope="module")
def small_result():
    from colift import load_scenario, plan
    from colift.results.document import result_to_dict

    return json.loads(
        json.dumps(result_to_dict(plan(load_scenario("paper").with_grid(21), "fuzzy")))
    )


def _result_paths(d, prefix=()):
    if isinstance(d, dict):
        for k, v in d.items():
            yield prefix + (k,)
            yield from _result_paths(v, prefix + (k,))
    elif isinstance(d, list) and d and not isinstance(d[0], int | float):
        for i, v in enumerate(d[:2]):
            yield prefix + (i,)
            yield from _result_paths(v, prefix + (i,))


@given(data=st.data(), value=BAD_VALUES)
@settings(max_examples=200, deadline=None)
def test_mutated_result_documents_fail_cleanly(small_result, data, value):
    from colift import ColiftError
    from colift.results.document import validate_result

    d = copy.deepcopy(small_result)
    path = data.draw(st.sampled_from(sorted(_result_paths(d), key=str)))
    original = _get(d, path)
    _set(d, path, value)
    try:
        validate_result(d)
    except ColiftError as exc:
        assert "\n" not in str(exc) and str(exc)
    else:
        # an array of numbers that every reader uses may not hold anything else
        if path[0] in NUMERIC_ARRAYS and isinstance(original, list):
            assert isinstance(value, list) and all(
                _is_number(v) and math.isfinite(v) for v in value
            ), (path, value)


#: top-level result keys whose values are arrays of finite numbers (per robot or not)
NUMERIC_ARRAYS = {"s", "sdot", "sddot", "t", "q", "torques", "wrenches", "internal_wrenches"}


@pytest.mark.parametrize(
    "mutate, needle",
    [
        (lambda d: d["torques"].__setitem__("left", d["torques"]["left"][:5]), "torques.left"),
        (lambda d: d["t"].__setitem__(3, None), "result.t"),
        (lambda d: d.pop("q"), "result.q"),
        (lambda d: d.__setitem__("sdot", "fast"), "result.sdot"),
        (lambda d: d.__setitem__("grid", 22), "result.s"),
        (lambda d: d["strategy_data"].__setitem__("zeta", [[0.0] * 6]), "strategy_data.zeta"),
    ],
)
def test_malformed_result_files_exit_2_for_every_reader(
    tmp_path, capsys, small_result, mutate, needle
):
    d = copy.deepcopy(small_result)
    mutate(d)
    src = tmp_path / "bad.json"
    src.write_text(json.dumps(d))
    for cmd in (
        ["simulate", str(src)],
        ["plot", str(src), "--out", str(tmp_path / "f")],
        ["animate", str(src), "--out", str(tmp_path / "m.gif")],
    ):
        assert main(cmd) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and needle in err[0], (cmd[0], err)
    assert not (tmp_path / "m.gif").exists() and not list((tmp_path / "f").glob("*"))
