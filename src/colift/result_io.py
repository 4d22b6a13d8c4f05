"""The result JSON: writing it atomically and reading it back."""

from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from .errors import ResultFileError
from .plan import PlanResult
from .scenario import Scenario, scenario_from_dict, scenario_to_toml

__all__ = [
    "atomic_write_bytes",
    "atomic_write_text",
    "check_writable",
    "read_result",
    "result_to_dict",
    "scenario_of",
    "validate_result",
    "write_json",
]

SCHEMA_VERSION = 1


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


def result_to_dict(res: PlanResult) -> dict[str, Any]:
    """The result JSON document (schema in the README)."""
    from . import __version__

    names = [r.name for r in res.scenario.robots]
    use = res.torque_use().max(axis=1) if res.ok else np.zeros((len(names), 3))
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
        "torques": {n: res.torques[i] for i, n in enumerate(names)},
        "torque_limits": {r.name: list(r.torque_limits) for r in res.scenario.robots},
        "peak_torque_use": {n: use[i] for i, n in enumerate(names)},
        "binding_joints": res.binding_joints(),
        "wrenches": {n: res.wrenches[i] for i, n in enumerate(names)},
        "internal_wrenches": {n: res.internal[i] for i, n in enumerate(names)},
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
    return _clean(doc)


def _umask_mode() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def atomic_write_text(path: str | Path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` via a temporary file and a rename."""
    atomic_write_bytes(path, text.encode("utf-8"))


def check_writable(path: str | Path, field: str = "output") -> None:
    """Fail early, before any long computation, if ``path`` cannot be written.

    The parent directory must exist and be writable, and ``path`` must not be a
    directory. The final write is still atomic (:func:`atomic_write_bytes`).
    """
    path = Path(path)
    parent = path.parent
    if path.is_dir():
        raise ResultFileError(f"{field}: {str(path)!r} is a directory")
    if not parent.is_dir():
        raise ResultFileError(
            f"{field}: cannot write {str(path)!r}: directory {str(parent)!r} does not exist"
        )
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ResultFileError(
            f"{field}: cannot write {str(path)!r}: directory {str(parent)!r} is not writable"
        )


def atomic_write_bytes(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path`` via a temporary file and a rename: never half a file."""
    path = Path(path)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent or ".")
    except OSError as exc:
        raise ResultFileError(f"output: cannot write {str(path)!r}: {exc.strerror}") from None
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.chmod(tmp, _umask_mode())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_json(path: str | Path, doc: dict[str, Any]) -> None:
    atomic_write_text(path, json.dumps(_clean(doc), indent=1) + "\n")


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
        raise ResultFileError(f"result: cannot read {str(path)!r}: {exc.strerror}") from None
    except json.JSONDecodeError as exc:
        raise ResultFileError(f"result: {str(path)!r} is not valid JSON: {exc}") from None
    if not isinstance(doc, dict):
        raise ResultFileError(f"result: {str(path)!r} is not a colift result object")
    validate_result(doc, str(path))
    return doc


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


def _num_array(
    doc: dict[str, Any], key: str, shape: tuple[int, ...], *, value: Any = _FROM_DOC
) -> np.ndarray:
    """``doc[key]`` (or ``value``) as a finite float array of exactly ``shape``."""
    raw = doc[key] if value is _FROM_DOC else value
    try:
        a = np.asarray(raw, dtype=float)
    except (TypeError, ValueError):
        raise ResultFileError(f"result.{key}: must be an array of numbers") from None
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


def validate_result(doc: dict[str, Any], where: str = "the document") -> None:
    """Check a result document's keys, shapes and values before anything uses it.

    Raises
    ------
    ResultFileError, ScenarioError
        Naming the first key that is missing or malformed.
    """
    for key in REQUIRED:
        if key not in doc:
            raise ResultFileError(f"result.{key}: missing in {where}")
    if doc["status"] not in ("ok", "infeasible"):
        raise ResultFileError(f"result.status: must be 'ok' or 'infeasible', got {doc['status']!r}")
    if not isinstance(doc["strategy"], str):
        raise ResultFileError(f"result.strategy: must be a string, got {doc['strategy']!r}")
    grid = doc["grid"]
    if not isinstance(grid, int) or isinstance(grid, bool) or grid < 3:
        raise ResultFileError(f"result.grid: must be an integer >= 3, got {grid!r}")
    names = [r.name for r in scenario_of(doc).robots]
    N = grid
    s = _num_array(doc, "s", (N,))
    if not np.all(np.diff(s) > 0):
        raise ResultFileError("result.s: must be increasing")
    _num_array(doc, "sdot", (N,))
    _num_array(doc, "sddot", (N - 1,))
    t = _num_array(doc, "t", (N,))
    if doc["status"] == "ok" and not np.all(np.diff(t) > 0):
        raise ResultFileError("result.t: must be increasing for a feasible plan")
    for key in ("q", "torques", "wrenches", "internal_wrenches", "torque_limits"):
        per = doc[key]
        if not isinstance(per, dict) or set(per) != set(names):
            raise ResultFileError(
                f"result.{key}: must map each robot ({', '.join(names)}) to its array"
            )
        for name in names:
            shape = (3,) if key == "torque_limits" else (N, 3)
            _num_array(doc, f"{key}.{name}", shape, value=per[name])
    mvc = doc["mvc"]
    if not isinstance(mvc, dict) or "common" not in mvc or not isinstance(mvc.get("robots"), dict):
        raise ResultFileError("result.mvc: must hold 'common' and 'robots'")
    _num_array(doc, "mvc.common", (N,), value=mvc["common"])
    for name in names:
        if name not in mvc["robots"]:
            raise ResultFileError(f"result.mvc.robots: missing robot {name!r}")
        _num_array(doc, f"mvc.robots.{name}", (N,), value=mvc["robots"][name])
    sw = doc["switching_points"]
    if not isinstance(sw, list) or not all(
        isinstance(p, dict)
        and isinstance(p.get("kind"), str)
        and isinstance(p.get("s"), int | float)
        for p in sw
    ):
        raise ResultFileError("result.switching_points: must be a list of {s, kind}")
    T = doc.get("traversal_time")
    if doc["status"] == "ok" and not (isinstance(T, int | float) and math.isfinite(T)):
        raise ResultFileError(
            f"result.traversal_time: must be a number for a feasible plan, got {T!r}"
        )
    for key, parts in (("controllable_sets", ("lo", "hi")), ("sddot_range", ("min", "max"))):
        if key in doc:  # optional (newer files): arrays of numbers or null
            _optional_pair(doc, key, parts, N)
    data = doc.get("strategy_data")
    if doc["strategy"] == "fuzzy" and data is not None:
        if not isinstance(data, dict):
            raise ResultFileError("result.strategy_data: must be an object")
        for key in ("zeta", "e_before", "e_after", "zeta_elements_driven", "params", "mvc_before"):
            if key not in data:
                raise ResultFileError(f"result.strategy_data.{key}: missing in {where}")
        _num_array(doc, "strategy_data.zeta", (N, 3 * len(names)), value=data["zeta"])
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
            raise ResultFileError(
                "result.strategy_data.mvc_before: must hold 'common' and 'robots'"
            )
        _num_array(doc, "strategy_data.mvc_before.common", (N,), value=mb["common"])
        for name in names:
            _num_array(
                doc, f"strategy_data.mvc_before.robots.{name}", (N,), value=mb["robots"][name]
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
    return scenario_from_dict(data)
