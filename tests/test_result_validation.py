"""Result files and scenarios: bad input must be *rejected*, by name, in every dimension.

``test_fuzz_input.py`` checks that a failure is one clean line, and so passes when a
bad value is silently accepted. The tests here choose only values that are wrong by
the schema (README, "Result JSON": every array is finite numbers of a fixed shape) and
require the error. The atomic write is checked to leave no temporary file behind.
"""

from __future__ import annotations

import copy
import json
import math
import os

import pytest
from conftest import paper_dict
from hypothesis import given, settings
from hypothesis import strategies as st

from colift import ColiftError, load_scenario, plan, scenario_from_dict
from colift.errors import ResultFileError
from colift.files import atomic_write_bytes
from colift.results.document import result_to_dict, validate_result, write_json


@pytest.fixture(scope="module")
def doc():
    res = plan(load_scenario("paper").with_grid(21), "fuzzy")
    return json.loads(json.dumps(result_to_dict(res)))


#: every array a reader relies on, by its path in the document; N = 21, n = 2 robots
ARRAYS = {
    ("s",): (21,),
    ("sdot",): (21,),
    ("sddot",): (20,),
    ("t",): (21,),
    ("q", "left"): (21, 3),
    ("q", "right"): (21, 3),
    ("torques", "left"): (21, 3),
    ("torques", "right"): (21, 3),
    ("wrenches", "left"): (21, 3),
    ("internal_wrenches", "right"): (21, 3),
    ("torque_limits", "left"): (3,),
    ("mvc", "common"): (21,),
    ("mvc", "robots", "right"): (21,),
    ("strategy_data", "zeta"): (21, 6),
    ("strategy_data", "e_before"): (21,),
    ("strategy_data", "e_after"): (21,),
    ("strategy_data", "mvc_before", "common"): (21,),
    ("strategy_data", "mvc_before", "robots", "left"): (21,),
}


def _get(d, path):
    for k in path:
        d = d[k]
    return d


def _name(path):
    return ".".join(path)


def test_the_fixture_has_the_shapes_listed(doc):
    import numpy as np

    for path, shape in ARRAYS.items():
        assert np.asarray(_get(doc, path), dtype=float).shape == shape, path
    validate_result(doc)  # and is valid as written


def _reshapes(shape):
    """Wrong shapes that keep the first dimension (and so the grid length) right."""
    if len(shape) == 2:
        yield "one column fewer", lambda a: [r[:-1] for r in a]
        yield "one column more", lambda a: [r + [0.0] for r in a]
        yield "a third dimension", lambda a: [[[v] for v in r] for r in a]
        yield "flattened", lambda a: [v for r in a for v in r]
        yield "one short row", lambda a: [a[0][:-1]] + a[1:]
    else:
        yield "a second dimension", lambda a: [[v] for v in a]
        yield "one element more", lambda a: a + [a[-1] + 1.0]
        yield "a scalar", lambda a: a[0]
    yield "one row fewer", lambda a: a[:-1]


CASES = [(path, label, f) for path, shape in ARRAYS.items() for label, f in _reshapes(shape)]


@pytest.mark.parametrize(
    "path, label, reshape", CASES, ids=[f"{_name(p)}-{lab}" for p, lab, _ in CASES]
)
def test_every_dimension_of_every_array_is_checked(doc, path, label, reshape):
    d = copy.deepcopy(doc)
    parent = _get(d, path[:-1])
    parent[path[-1]] = reshape(parent[path[-1]])
    with pytest.raises(ResultFileError) as ei:
        validate_result(d)
    assert f"result.{_name(path)}" in str(ei.value), (label, str(ei.value))


BAD_NUMBERS = st.sampled_from(
    [None, "fast", float("nan"), float("inf"), -float("inf"), [], {}, [1.0, 2.0]]
)


@given(data=st.data(), bad=BAD_NUMBERS)
@settings(max_examples=120)
def test_a_bad_element_anywhere_is_rejected_by_name(doc, data, bad):
    path = data.draw(st.sampled_from(sorted(ARRAYS)))
    shape = ARRAYS[path]
    d = copy.deepcopy(doc)
    arr = _get(d, path)
    i = data.draw(st.integers(0, shape[0] - 1))
    if len(shape) == 2:
        arr[i][data.draw(st.integers(0, shape[1] - 1))] = bad
    else:
        arr[i] = bad
    with pytest.raises(ResultFileError) as ei:
        validate_result(d)
    assert f"result.{_name(path)}" in str(ei.value)


@pytest.mark.parametrize("bad", [True, "1.0"], ids=["true", "numeric-string"])
def test_a_boolean_or_string_inside_a_number_array_is_rejected(doc, bad):
    d = copy.deepcopy(doc)
    d["torques"]["left"][3][1] = bad
    with pytest.raises(ResultFileError, match="torques.left"):
        validate_result(d)


def _numeric_leaves(d, prefix=()):
    if isinstance(d, dict):
        for k, v in d.items():
            yield from _numeric_leaves(v, prefix + (k,))
    elif isinstance(d, list):
        for i, v in enumerate(d):
            yield from _numeric_leaves(v, prefix + (i,))
    elif isinstance(d, int | float) and not isinstance(d, bool):
        yield prefix


NUMERIC = list(_numeric_leaves(paper_dict()))


def _field(path):
    """``("robots", 0, "link_masses", 1)`` → ``robots[0].link_masses[1]``."""
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else p)
    return out


@given(path=st.sampled_from(NUMERIC), bad=BAD_NUMBERS | st.sampled_from([True, "1.0"]))
@settings(max_examples=150)
def test_a_bad_number_in_a_scenario_is_rejected_by_name(path, bad):
    d = copy.deepcopy(paper_dict())
    node = d
    for p in path[:-1]:
        node = node[p]
    node[path[-1]] = bad
    with pytest.raises(ColiftError) as ei:
        scenario_from_dict(d)
    msg = str(ei.value)
    assert "\n" not in msg
    # the field is named (an element of a list may be named by its list)
    named = _field(path)
    assert named in msg or _field(path[:-1]) in msg, (named, msg)


def test_numeric_leaves_cover_the_scenario():
    assert len(NUMERIC) >= 35 and ("robots", 1, "grasp_angle") in NUMERIC
    assert _field(("robots", 0, "link_masses", 1)) == "robots[0].link_masses[1]"


# ------------------------------------------------------------------ atomic writes


def _leftovers(tmp_path, name):
    return sorted(p.name for p in tmp_path.iterdir() if p.name.startswith(f".{name}."))


@pytest.mark.parametrize(
    "where, exc",
    [("replace", OSError("disk gone")), ("chmod", KeyboardInterrupt())],
    ids=["rename fails", "interrupted"],
)
def test_failed_atomic_write_removes_its_temporary_file(tmp_path, monkeypatch, where, exc):
    target = tmp_path / "result.json"
    target.write_text("old contents\n")
    seen = []
    real = getattr(os, where)

    def boom(*args, **kwargs):
        seen.append(args[0])  # the temporary file, which exists at this point
        assert os.path.exists(args[0])
        raise exc

    monkeypatch.setattr(os, where, boom)
    # an OSError becomes colift's one-line ResultFileError; an interrupt stays itself
    with pytest.raises(ResultFileError if isinstance(exc, OSError) else type(exc)):
        atomic_write_bytes(target, b"new contents\n")
    monkeypatch.setattr(os, where, real)
    assert seen and os.path.basename(seen[0]).startswith(".result.json.")
    assert _leftovers(tmp_path, "result.json") == []
    assert target.read_text() == "old contents\n"  # never half a file, never the new one


def test_failed_write_of_the_data_removes_the_temporary_file(tmp_path, monkeypatch):
    """The data itself cannot be written (here: a full disk on write)."""
    target = tmp_path / "out.json"
    real_fdopen = os.fdopen

    class Full:
        def __init__(self, fh):
            self.fh = fh

        def __enter__(self):
            return self

        def __exit__(self, *a):
            self.fh.close()

        def write(self, data):
            raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "fdopen", lambda fd, mode: Full(real_fdopen(fd, mode)))
    with pytest.raises(ResultFileError, match="No space left"):
        write_json(target, {"a": 1.0})
    monkeypatch.setattr(os, "fdopen", real_fdopen)
    assert not target.exists()
    assert _leftovers(tmp_path, "out.json") == []
    # and a write that works leaves exactly the file
    write_json(target, {"a": math.pi})
    assert json.loads(target.read_text()) == {"a": math.pi}
    assert _leftovers(tmp_path, "out.json") == []


@pytest.mark.parametrize(
    "text",
    [
        "[" * 200_000,
        '{"a": ' * 100_000 + "1" + "}" * 100_000,
        '{"s": ' + "[" * 5000 + "]" * 5000 + "}",
    ],
)
def test_deeply_nested_json_is_one_line_error(tmp_path, text):
    """Issue 24 §4: a deeply nested file is refused in one line (no RecursionError)."""
    from colift.results.document import read_result

    p = tmp_path / "deep.json"
    p.write_text(text)
    with pytest.raises(ResultFileError) as e:
        read_result(p)
    assert "\n" not in str(e.value)


@pytest.fixture(scope="module")
def checked_doc():
    res = plan(load_scenario("paper").with_grid(51), "none")
    assert res.status == "ok" and res.continuous_check is not None
    return result_to_dict(res)


@pytest.mark.parametrize(
    ("edit", "field"),
    [
        (lambda d: d.update(continuous_check=None), "result.continuous_check"),
        (lambda d: d.update(traversal_time=2 * d["traversal_time"]), "result.traversal_time"),
        (lambda d: d.update(strategy="bogus"), "result.strategy"),
        (lambda d: d.update(schema_version=99), "result.schema_version"),
        (lambda d: d.update(colift_version="9.9.9"), "result.colift_version"),
        (lambda d: d["continuous_check"].update(passed=False), "result.status"),
        (
            lambda d: (
                d.update(status="limits_exceeded") or d["continuous_check"].update(passed=True)
            ),
            "result.status",
        ),
    ],
)
def test_an_edited_result_is_not_exported(tmp_path, capsys, checked_doc, edit, field):
    """Issue 24 §1: an ok status means the check ran and passed; a file whose status and
    check disagree, whose T does not end its own t, of an unknown strategy, or from a
    newer schema or colift is refused before anything is written."""
    from colift.cli import main

    d = copy.deepcopy(checked_doc)
    edit(d)
    src = tmp_path / "r.json"
    src.write_text(json.dumps(d))
    out = tmp_path / "t.csv"
    assert main(["export", str(src), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and field in err, err
    assert not out.exists()
