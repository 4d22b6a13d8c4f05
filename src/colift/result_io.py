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
    for key in ("scenario_toml", "strategy", "status", "s", "sdot", "t", "torques"):
        if key not in doc:
            raise ResultFileError(f"result.{key}: missing in {str(path)!r}")
    return doc


def scenario_of(doc: dict[str, Any]) -> Scenario:
    """The scenario embedded in a result document."""
    import tomllib

    try:
        data = tomllib.loads(doc["scenario_toml"])
    except (tomllib.TOMLDecodeError, TypeError) as exc:
        raise ResultFileError(f"result.scenario_toml: not valid TOML: {exc}") from None
    return scenario_from_dict(data)
