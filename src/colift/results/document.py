"""The result JSON: writing it atomically and reading it back."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ResultFileError
from ..files import atomic_write_text
from ..planning.result import PlanResult
from ..scenario import Scenario, scenario_from_dict, scenario_to_toml
from ..strategies import strategy_names

__all__ = [
    "write_json",
    "read_result",
    "result_to_dict",
    "scenario_of",
    "validate_result",
]

#: 2: ``continuous_check``, ``internal_wrenches_end``, status ``limits_exceeded``, and
#: ``s`` may be a non-uniform grid (refinement); everything of version 1 is unchanged.
#: 3: any number (≥ 2) of robots (every per-robot map has one entry per robot, ``eta``
#: has ``3(N − 1)`` columns); ``qd`` and ``qdd`` per robot beside ``q``; nothing of
#: version 2 is renamed or removed
SCHEMA_VERSION = 3


def _clean(v: Any) -> Any:
    """JSON-safe copy: arrays to lists, non-finite floats to ``null``."""
    if isinstance(v, dict):
        return {str(k): _clean(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [_clean(x) for x in v]
    if isinstance(v, np.ndarray):
        return _clean(v.tolist())
    if isinstance(v, np.generic):
        return _clean(v.item())
    if isinstance(v, float):
        return v if math.isfinite(v) else None
    return v


def _or_zeros(a: np.ndarray | None, like: np.ndarray) -> np.ndarray:
    return np.zeros_like(like) if a is None else a


def _smooth_keys(res: PlanResult, names: list[str]) -> dict[str, Any]:
    """Issue 20: the jerk and torque-rate limits; a smooth plan's ``s̈`` at the nodes,
    joint jerk ``qddd`` and torque rate ``tau_dot`` (``null`` for a time-optimal plan)."""
    robots = res.scenario.robots
    per = lambda a: None if a is None else {n: a[i] for i, n in enumerate(names)}  # noqa: E731
    return {
        "jerk_limits": {r.name: _listed(getattr(r, "jerk_limits", None)) for r in robots},
        "torque_rate_limits": {
            r.name: _listed(getattr(r, "torque_rate_limits", None)) for r in robots
        },
        "sddot_nodes": res.sddot_nodes,
        "qddd": per(res.qddd),
        "tau_dot": per(res.tau_dot),
    }


def _listed(v: Any) -> list[float] | None:
    return None if v is None else list(v)


def result_to_dict(res: PlanResult) -> dict[str, Any]:
    """The result JSON document (schema in the README)."""
    from ..version import __version__

    names = [r.name for r in res.scenario.robots]
    moving = res.traversal_time is not None  # ok or limits_exceeded: a full motion
    use = res.torque_use().max(axis=1) if moving else np.zeros(res.torques.shape[::2])
    if moving:
        vuse, ause = (u.max(axis=1) for u in res.rate_use())
    else:
        vuse = ause = np.zeros_like(np.asarray(use, dtype=float))
    doc: dict[str, Any] = {
        "colift_version": __version__,
        "schema_version": SCHEMA_VERSION,
        "scenario": res.scenario.name,
        "scenario_toml": scenario_to_toml(res.scenario),
        "strategy": res.strategy,
        "status": res.status,
        "message": res.message,
        "warnings": list(res.warnings),
        "s_fail": res.s_fail,
        "grid": int(res.s.shape[0]),
        "traversal_time": res.traversal_time,
        "s": res.s,
        "sdot": res.sdot,
        "sddot": res.sddot,
        "sddot_end": res.sddot_end,
        "t": res.t,
        "mvc": {
            "common": res.mvc_common,
            "robots": {k: v for k, v in res.mvc_robots.items()},
            "capped": res.mvc_capped.astype(bool).tolist(),
            "cap": res.scenario.planner.mvc_cap,
        },
        "q": {n: res.q[i] for i, n in enumerate(names)},
        "qd": {n: _or_zeros(res.qd, res.q)[i] for i, n in enumerate(names)},
        "qdd": {n: _or_zeros(res.qdd, res.q)[i] for i, n in enumerate(names)},
        "torques": {n: res.torques[i] for i, n in enumerate(names)},
        "torque_limits": {r.name: list(r.torque_limits) for r in res.scenario.robots},
        "peak_torque_use": {n: use[i] for i, n in enumerate(names)},
        "velocity_limits": {
            r.name: None if r.velocity_limits is None else list(r.velocity_limits)
            for r in res.scenario.robots
        },
        "acceleration_limits": {
            r.name: None if r.acceleration_limits is None else list(r.acceleration_limits)
            for r in res.scenario.robots
        },
        **_smooth_keys(res, names),
        "peak_velocity_use": {n: vuse[i] for i, n in enumerate(names)},
        "peak_acceleration_use": {n: ause[i] for i, n in enumerate(names)},
        "binding_joints": res.binding_joints(),
        "wrenches": {n: res.wrenches[i] for i, n in enumerate(names)},
        "internal_wrenches": {n: res.internal[i] for i, n in enumerate(names)},
        "internal_wrenches_end": {n: res.internal_end[i] for i, n in enumerate(names)},
        "continuous_check": (
            res.continuous_check.as_dict() if res.continuous_check is not None else None
        ),
        "clearance": res.clearance.as_dict() if res.clearance is not None else None,
        "eta": res.eta,
        "switching_points": [{"s": p.s, "kind": p.kind} for p in res.switching],
        "limits": res.limit_checks,
        "timings": res.timings,
    }
    if res.controllable is not None:  # ṡ² bounds; null where controllability was lost
        doc["controllable_sets"] = {"lo": res.controllable[0], "hi": res.controllable[1]}
    if res.sddot_range is not None:  # null: no row bounds that side
        doc["sddot_range"] = {"min": res.sddot_range[:, 0], "max": res.sddot_range[:, 1]}
    if res.extras:
        doc["strategy_data"] = res.extras
    if res.payloads:  # issue 19: every payload the plan holds, the nominal first
        doc["payloads"] = [p.as_dict() for p in res.payloads]
        doc["robust"] = {"count": len(res.payloads), "T_nominal": res.t_nominal}
    return _clean(doc)


def read_result(path: str | Path) -> dict[str, Any]:
    """Read a result JSON written by ``colift plan``.

    Raises
    ------
    ResultFileError
        If the file is unreadable, not JSON, or lacks a required key.
    """
    try:
        doc = json.loads(Path(path).read_text(encoding="utf-8"))
    except OSError as exc:
        raise ResultFileError(f"result: cannot read {str(path)!r}: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise ResultFileError(f"result: {str(path)!r} is not a text (UTF-8) file") from None
    except json.JSONDecodeError as exc:
        raise ResultFileError(f"result: {str(path)!r} is not valid JSON: {exc}") from None
    except RecursionError:
        raise ResultFileError(f"result: {str(path)!r} is nested too deeply for a result") from None
    if not isinstance(doc, dict):
        raise ResultFileError(f"result: {str(path)!r} is not a colift result object")
    try:
        validate_result(doc, str(path))
    except RecursionError:
        raise ResultFileError(f"result: {str(path)!r} is nested too deeply for a result") from None
    return doc


#: every plan status; ``limits_exceeded`` plans carry a full motion that breaks a limit
#: between grid points by more than the tolerance, ``collision`` plans one whose bodies
#: come nearer than ``[planner] clearance`` (issue 21)
STATUSES = ("ok", "infeasible", "limits_exceeded", "unchecked", "collision")

#: keys every command that reads a result needs
REQUIRED = (
    "scenario_toml",
    "strategy",
    "status",
    "grid",
    "s",
    "sdot",
    "sddot",
    "t",
    "mvc",
    "q",
    "torques",
    "torque_limits",
    "wrenches",
    "internal_wrenches",
    "switching_points",
)


_FROM_DOC = object()


def _numbers_only(raw: Any) -> bool:
    """Every leaf of nested lists is an int, a float or null (JSON's numbers)."""
    stack = [raw]
    while stack:
        v = stack.pop()
        if isinstance(v, list | tuple):
            stack.extend(v)
        elif v is not None and type(v) not in (int, float) and not isinstance(v, np.ndarray):
            return False
    return True


def _num_array(
    doc: dict[str, Any], key: str, shape: tuple[int, ...], *, value: Any = _FROM_DOC
) -> np.ndarray:
    """``doc[key]`` (or ``value``) as a finite float array of exactly ``shape``."""
    raw = doc[key] if value is _FROM_DOC else value
    try:
        a = np.asarray(raw, dtype=float)
    except (TypeError, ValueError):
        raise ResultFileError(f"result.{key}: must be an array of numbers") from None
    if not _numbers_only(raw):  # numpy reads true and "1.0" as numbers; JSON does not
        raise ResultFileError(f"result.{key}: must be an array of numbers (found a non-number)")
    if a.shape != shape:
        raise ResultFileError(f"result.{key}: expected shape {shape}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ResultFileError(f"result.{key}: must be finite numbers (found null/NaN/inf)")
    return a


def _optional_pair(doc: dict[str, Any], key: str, parts: tuple[str, str], N: int) -> None:
    v = doc[key]
    if not isinstance(v, dict) or not all(p in v for p in parts):
        raise ResultFileError(f"result.{key}: must hold {' and '.join(repr(p) for p in parts)}")
    for p in parts:
        raw = v[p]
        if not isinstance(raw, list) or len(raw) != N:
            raise ResultFileError(f"result.{key}.{p}: must be a list of {N} numbers or null")
        if not all(
            x is None
            or (isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x))
            for x in raw
        ):
            raise ResultFileError(f"result.{key}.{p}: must hold numbers or null")


def _per_robot(doc: dict[str, Any], key: str, names: list[str], shape: Any) -> None:
    """``doc[key]`` maps every robot to an array of ``shape(name)``."""
    per = doc[key]
    if not isinstance(per, dict) or set(per) != set(names):
        raise ResultFileError(
            f"result.{key}: must map each robot ({', '.join(names)}) to its array"
        )
    for name in names:
        _num_array(doc, f"{key}.{name}", shape(name), value=per[name])


def _version_tuple(v: str) -> tuple[int, ...]:
    return tuple(int(p) for p in re.findall(r"\d+", v)[:3])


def _check_versions(doc: dict[str, Any]) -> None:
    """A file of a schema or a colift newer than this one is refused: its fields may
    mean what this version cannot know (issue 24 §1)."""
    from ..version import __version__

    sv = doc.get("schema_version", SCHEMA_VERSION)
    if isinstance(sv, bool) or not isinstance(sv, int) or not 1 <= sv <= SCHEMA_VERSION:
        raise ResultFileError(
            f"result.schema_version: this colift reads schemas 1 to {SCHEMA_VERSION}, got {sv!r}"
        )
    cv = doc.get("colift_version", __version__)
    if not isinstance(cv, str) or not re.fullmatch(r"\d+(\.\d+)*([.+-]\w+)*", cv):
        raise ResultFileError(f"result.colift_version: expected a version string, got {cv!r}")
    if _version_tuple(cv) > _version_tuple(__version__):
        raise ResultFileError(
            f"result.colift_version: written by colift {cv}, newer than this {__version__}"
        )


def _check_header(doc: dict[str, Any], where: str) -> int:
    """The required keys, the status, the strategy and the grid; returns the grid size."""
    for key in REQUIRED:
        if key not in doc:
            raise ResultFileError(f"result.{key}: missing in {where}")
    if doc["status"] not in STATUSES:
        raise ResultFileError(
            f"result.status: must be one of {', '.join(STATUSES)}, got {doc['status']!r}"
        )
    if doc["strategy"] not in strategy_names():
        raise ResultFileError(
            f"result.strategy: must be one of {', '.join(strategy_names())}, "
            f"got {doc['strategy']!r}"
        )
    _check_versions(doc)
    cc = doc.get("continuous_check")
    if doc["status"] == "limits_exceeded" and isinstance(cc, dict) and cc.get("passed") is True:
        raise ResultFileError(
            "result.status: 'limits_exceeded' but continuous_check.passed is true (an edited file?)"
        )
    grid = doc["grid"]
    if not isinstance(grid, int) or isinstance(grid, bool) or grid < 3:
        raise ResultFileError(f"result.grid: must be an integer >= 3, got {grid!r}")
    return grid


def _check_profile(doc: dict[str, Any], N: int, moving: bool) -> None:
    s = _num_array(doc, "s", (N,))
    if not np.all(np.diff(s) > 0):
        raise ResultFileError("result.s: must be increasing")
    _num_array(doc, "sdot", (N,))
    _num_array(doc, "sddot", (N - 1,))
    t = _num_array(doc, "t", (N,))
    if moving and not np.all(np.diff(t) > 0):
        raise ResultFileError("result.t: must be increasing for a feasible plan")


def _check_robot_arrays(doc: dict[str, Any], sc: Scenario, N: int) -> None:
    """Every per-robot array: joints (N, nj), wrenches (N, w), limits (nj,)."""
    names = [r.name for r in sc.robots]
    ix = sc.index
    nj = dict(zip(names, ix.dofs, strict=True))  # joints per robot
    w = ix.w  # wrench components per robot
    shapes = {
        "q": lambda n: (N, nj[n]),
        "torques": lambda n: (N, nj[n]),
        "wrenches": lambda n: (N, w),
        "internal_wrenches": lambda n: (N, w),
        "torque_limits": lambda n: (nj[n],),
    }
    for key, shape in shapes.items():
        _per_robot(doc, key, names, shape)
    for key in ("qd", "qdd"):  # schema 3; absent in older files
        if key in doc:
            _per_robot(doc, key, names, lambda n: (N, nj[n]))
    for key in ("qddd", "tau_dot"):  # issue 20: a smooth plan's
        if doc.get(key) is not None:
            _per_robot(doc, key, names, lambda n: (N, nj[n]))
    if doc.get("sddot_nodes") is not None:
        _num_array(doc, "sddot_nodes", (N,))
    if doc.get("internal_wrenches_end") is not None:  # schema 2; absent in version-1 files
        _per_robot(doc, "internal_wrenches_end", names, lambda n: (N - 1, w))


def _check_mvc(doc: dict[str, Any], names: list[str], N: int) -> None:
    mvc = doc["mvc"]
    if not isinstance(mvc, dict) or "common" not in mvc or not isinstance(mvc.get("robots"), dict):
        raise ResultFileError("result.mvc: must hold 'common' and 'robots'")
    _num_array(doc, "mvc.common", (N,), value=mvc["common"])
    for name in names:
        if name not in mvc["robots"]:
            raise ResultFileError(f"result.mvc.robots: missing robot {name!r}")
        _num_array(doc, f"mvc.robots.{name}", (N,), value=mvc["robots"][name])


def _check_events(doc: dict[str, Any], N: int, moving: bool) -> None:
    """Switching points, the traversal time and the optional per-point ranges."""
    sw = doc["switching_points"]
    if not isinstance(sw, list) or not all(
        isinstance(p, dict)
        and isinstance(p.get("kind"), str)
        and isinstance(p.get("s"), int | float)
        for p in sw
    ):
        raise ResultFileError("result.switching_points: must be a list of {s, kind}")
    T = doc.get("traversal_time")
    if moving and not (isinstance(T, int | float) and math.isfinite(T)):
        raise ResultFileError(
            f"result.traversal_time: must be a number for a feasible plan, got {T!r}"
        )
    for key, parts in (("controllable_sets", ("lo", "hi")), ("sddot_range", ("min", "max"))):
        if key in doc:  # optional (newer files): arrays of numbers or null
            _optional_pair(doc, key, parts, N)


def _check_fuzzy_data(
    doc: dict[str, Any], data: Any, names: list[str], N: int, w: int, where: str
) -> None:
    """The fuzzy strategy's own output (``strategy_data``)."""
    if not isinstance(data, dict):
        raise ResultFileError("result.strategy_data: must be an object")
    for key in ("zeta", "e_before", "e_after", "zeta_elements_driven", "params", "mvc_before"):
        if key not in data:
            raise ResultFileError(f"result.strategy_data.{key}: missing in {where}")
    _num_array(doc, "strategy_data.zeta", (N, w * len(names)), value=data["zeta"])
    for key in ("e_before", "e_after"):
        _num_array(doc, f"strategy_data.{key}", (N,), value=data[key])
    els = data["zeta_elements_driven"]
    if not isinstance(els, list) or not set(els) <= {1, 2, 7, 8}:
        raise ResultFileError(
            f"result.strategy_data.zeta_elements_driven: must be drawn "
            f"from [1, 2, 7, 8], got {els!r}"
        )
    params = data["params"]
    for key in ("tol", "e_scale_used"):
        if not isinstance(params, dict) or not isinstance(params.get(key), int | float):
            raise ResultFileError(f"result.strategy_data.params.{key}: must be a number")
    mb = data["mvc_before"]
    if not (
        isinstance(mb, dict)
        and "common" in mb
        and isinstance(mb.get("robots"), dict)
        and set(mb["robots"]) == set(names)
    ):
        raise ResultFileError("result.strategy_data.mvc_before: must hold 'common' and 'robots'")
    _num_array(doc, "strategy_data.mvc_before.common", (N,), value=mb["common"])
    for name in names:
        _num_array(doc, f"strategy_data.mvc_before.robots.{name}", (N,), value=mb["robots"][name])


def validate_result(doc: dict[str, Any], where: str = "the document") -> None:
    """Check a result document's keys, shapes and values before anything uses it.

    Raises
    ------
    ResultFileError, ScenarioError
        Naming the first key that is missing or malformed.
    """
    N = _check_header(doc, where)
    sc = scenario_of(doc)
    names = [r.name for r in sc.robots]
    moving = doc["status"] in ("ok", "limits_exceeded", "unchecked", "collision")
    _check_profile(doc, N, moving)
    _check_clearance(doc, sc)
    _check_robot_arrays(doc, sc, N)
    _check_mvc(doc, names, N)
    _check_events(doc, N, moving)
    data = doc.get("strategy_data")
    if doc["strategy"] == "fuzzy" and data is not None:
        _check_fuzzy_data(doc, data, names, N, sc.index.w, where)


def _check_clearance(doc: dict[str, Any], sc: Scenario) -> None:
    """``clearance`` (issue 21; absent in older files): its fields, and a status that
    agrees with it (``collision`` exactly where ``min`` is below ``required``)."""
    c = doc.get("clearance")
    if c is None:
        if doc["status"] == "collision":
            raise ResultFileError("result.clearance: null, but the status is 'collision'")
        return
    if not isinstance(c, dict):
        raise ResultFileError(f"result.clearance: expected an object or null, got {c!r:.40}")
    for key in ("min", "s", "required"):
        v = c.get(key)
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise ResultFileError(f"result.clearance.{key}: expected a number, got {v!r:.40}")
    if not 0.0 <= c["s"] <= 1.0:
        raise ResultFileError(f"result.clearance.s: must be in [0, 1], got {c['s']!r}")
    pair = c.get("pair")
    if not (isinstance(pair, list) and len(pair) == 2 and all(isinstance(n, str) for n in pair)):
        raise ResultFileError(f"result.clearance.pair: expected two names, got {pair!r:.60}")
    per = c.get("per_class")
    if not isinstance(per, dict) or not all(
        isinstance(v, dict) and isinstance(v.get("min"), int | float) for v in per.values()
    ):
        raise ResultFileError(
            f"result.clearance.per_class: expected objects with a min, got {per!r:.60}"
        )
    if per and min(v["min"] for v in per.values()) != c["min"]:
        raise ResultFileError(
            "result.clearance.min: not the smallest of per_class (an edited file?)"
        )
    if c["required"] != sc.planner.clearance:
        raise ResultFileError(
            f"result.clearance.required: {c['required']!r}, but the scenario's planner.clearance "
            f"is {sc.planner.clearance!r}"
        )
    short = c["min"] < c["required"]
    if short and doc["status"] in ("ok", "unchecked"):
        raise ResultFileError(
            f"result.status: {doc['status']!r} but clearance.min {c['min']!r} is below "
            f"{c['required']!r} (an edited file?)"
        )
    if doc["status"] == "collision" and not short:
        raise ResultFileError(
            f"result.status: 'collision' but clearance.min {c['min']!r} is not below "
            f"{c['required']!r} (an edited file?)"
        )
    _check_nearest(c, "result.clearance")
    for name, v in per.items():
        _check_nearest(v, f"result.clearance.per_class.{name}")


def _check_nearest(c: dict[str, Any], where: str) -> None:
    """``nearest`` (absent in older files): two points ``[x, y, z]`` [m] no farther
    apart than ``|min|`` (apart by it, unless the bodies overlap)."""
    w = c.get("nearest")
    if w is None:
        return
    try:
        P = np.asarray(w, dtype=float)
    except (TypeError, ValueError):
        P = np.zeros(0)
    if P.shape != (2, 3) or not np.all(np.isfinite(P)):
        raise ResultFileError(f"{where}.nearest: expected two points [x, y, z], got {w!r:.60}")
    gap = float(np.linalg.norm(P[1] - P[0]))
    if gap > abs(c["min"]) + 1e-6:
        raise ResultFileError(
            f"{where}.nearest: the points are {gap:.6g} m apart, farther than the distance "
            f"{c['min']!r} (an edited file?)"
        )


def scenario_of(doc: dict[str, Any]) -> Scenario:
    """The scenario embedded in a result document."""
    import tomllib

    text = doc.get("scenario_toml")
    if not isinstance(text, str):
        raise ResultFileError(f"result.scenario_toml: must be a TOML string, got {text!r:.40}")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ResultFileError(f"result.scenario_toml: not valid TOML: {exc}") from None
    except RecursionError:
        raise ResultFileError("result.scenario_toml: nested too deeply for a scenario") from None
    return scenario_from_dict(data)


def write_json(path: str | Path, doc: dict[str, Any], field: str = "output") -> None:
    atomic_write_text(path, json.dumps(_clean(doc), indent=1) + "\n", field)
