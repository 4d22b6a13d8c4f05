"""The fields of a scenario file, both ways: the checkers every parser uses (the
scenario's and each robot kind's) and the writer of TOML values.

Each checker returns the canonical value or raises :class:`~colift.errors.ScenarioError`
naming the field (dotted, ``robots[0].link_lengths[1]``) and the value as given. A
spec built in Python is checked on its values as a file gives them
(:func:`shown`: tuples as lists), so that its messages are those of the file.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any, Literal

import numpy as np

from .errors import ScenarioError

__all__ = [
    "MAX_RATE_LIMIT",
    "MAX_TORQUE_LIMIT",
    "ROBOT_NAME",
    "MAX_SHOWN",
    "check_keys",
    "given",
    "integer",
    "limit_vector",
    "number",
    "path_waypoints",
    "prefixed",
    "robot_name",
    "shown",
    "table",
    "toml_key",
    "toml_value",
    "vector",
]

#: the largest torque limit accepted [N·m]: far above any arm, and small enough that
#: the planner's normalised rows (τ/U) stay well inside floating-point range
MAX_TORQUE_LIMIT = 1e9
#: the largest finite joint velocity [rad/s] or acceleration [rad/s²] limit accepted
#: (beyond it, squares in the rows leave floating-point range; use inf for no limit)
MAX_RATE_LIMIT = 1e6

#: robot names become joint labels, CSV columns, MuJoCo element names and TOML keys:
#: letters, digits, ``_`` and ``-`` only, starting with a letter
ROBOT_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_-]{0,63}")


def shown(value: Any) -> Any:
    """``value`` as a message shows it: tuples (nested too) as the TOML lists they are."""
    return [shown(v) for v in value] if isinstance(value, tuple) else value


#: the most characters of a value a message quotes (a 100,000-element list is cut)
MAX_SHOWN = 200


def _plain(value: Any) -> Any:
    """``value`` with numpy scalars and arrays as plain Python numbers and lists, and
    tuples as lists (what a TOML file would hold)."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    return value


def given(value: Any, limit: int = MAX_SHOWN) -> str:
    """``value`` as a message quotes it: its repr with plain numbers (``0.0``, never
    ``np.float64(0.0)``), cut after ``limit`` characters with how long it was."""
    text = repr(_plain(value))
    if len(text) <= limit:
        return text
    size = f"{len(value)} values, " if isinstance(value, list | tuple | np.ndarray) else ""
    return f"{text[:limit]}… ({size}{len(text)} characters)"


# ---------------------------------------------------------------- tables


def table(value: Any, name: str) -> dict[str, Any]:
    """``value`` if it is a TOML table (a dict)."""
    if not isinstance(value, dict):
        raise ScenarioError(name, f"expected a table, got {given(value)}")
    return value


def check_keys(t: dict[str, Any], name: str, allowed: set[str], required: set[str]) -> None:
    """Refuse the first key of ``t`` not ``allowed``, then the first ``required`` one
    missing (``name`` is the table's field, ``""`` for the document)."""
    prefix = f"{name}." if name else ""
    for key in t:
        if key not in allowed:
            raise ScenarioError(
                f"{prefix}{key}", f"unknown field (allowed: {', '.join(sorted(allowed))})"
            )
    for key in sorted(required):
        if key not in t:
            raise ScenarioError(f"{prefix}{key}", "missing required field")


@contextmanager
def prefixed(where: str) -> Iterator[None]:
    """Re-raise a :class:`ScenarioError` of the block with its field inside ``where``
    (``link_lengths[1]`` → ``robots[0].link_lengths[1]``), same class, same message."""
    try:
        yield
    except ScenarioError as exc:
        message = str(exc)[len(exc.field) + 2 :]
        raise type(exc)(f"{where}.{exc.field}", message) from None


# ---------------------------------------------------------------- values


def number(
    value: Any, name: str, *, positive: bool = False, nonneg: bool = False, allow_inf: bool = False
) -> float:
    """A real number as a float: finite unless ``allow_inf``, ``> 0`` if ``positive``,
    ``≥ 0`` if ``nonneg`` (NaN and booleans never)."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ScenarioError(name, f"expected a number, got {given(value)}")
    v = float(value)
    if math.isnan(v) or (math.isinf(v) and not allow_inf):
        raise ScenarioError(name, f"must be finite, got {given(value)}")
    if positive and not v > 0:
        raise ScenarioError(name, f"must be positive, got {given(value)}")
    if nonneg and v < 0:
        raise ScenarioError(name, f"must not be negative, got {given(value)}")
    return v


def integer(value: Any, name: str, *, minimum: int, maximum: int | None = None) -> int:
    """An integer in ``[minimum, maximum]`` (booleans never)."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise ScenarioError(name, f"expected an integer, got {given(value)}")
    if value < minimum:
        raise ScenarioError(name, f"must be at least {minimum}, got {given(value)}")
    if maximum is not None and value > maximum:
        raise ScenarioError(name, f"must be at most {maximum}, got {given(value)}")
    return value


def vector(value: Any, name: str, length: int, **kw: bool) -> tuple[float, ...]:
    """A list (or tuple) of ``length`` numbers, each checked by :func:`number` with
    ``kw`` and named ``name[i]``."""
    if not isinstance(value, list | tuple):
        raise ScenarioError(name, f"expected a list of {length} numbers, got {given(value)}")
    if len(value) != length:
        raise ScenarioError(name, f"expected {length} values, got {len(value)}: {given(value)}")
    return tuple(number(v, f"{name}[{i}]", **kw) for i, v in enumerate(value))


def robot_name(value: Any, name: str) -> str:
    """A robot's name (:data:`ROBOT_NAME`)."""
    if not isinstance(value, str) or not ROBOT_NAME.fullmatch(value):
        raise ScenarioError(
            name,
            "expected a name of letters, digits, '_' and '-' that starts with a letter "
            f"(at most 64 characters), got {given(value)}",
        )
    return value


def limit_vector(
    value: Any,
    name: str,
    length: int,
    *,
    limit: Literal["torque", "rate"],
    whole: bool = False,
) -> tuple[float, ...]:
    """Per-joint limits of every robot kind, ``(length,)``: torques [N·m] or joint
    velocities [rad/s] or accelerations [rad/s²].

    Each limit is positive and at most :data:`MAX_TORQUE_LIMIT` (torque) or
    :data:`MAX_RATE_LIMIT` (rate); a rate limit may be ``inf`` (that joint unlimited).

    Parameters
    ----------
    whole
        Name the vector and show its whole value where it is malformed, not finite or
        not positive (``robots['left'].velocity_limits: must be positive, got [...]``);
        else name each joint's entry (``robots[0].velocity_limits[1]: ...``). The cap
        names the joint either way.
    """
    inf_ok = limit == "rate"
    if whole:
        try:
            arr = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            arr = None
        if arr is None or arr.shape != (length,):
            raise ScenarioError(name, f"expected {length} numbers, got {given(value)}")
        if np.isnan(arr).any() or not (inf_ok or np.isfinite(arr).all()):
            raise ScenarioError(name, f"must be finite numbers, got {given(value)}")
        if not (arr > 0).all():
            raise ScenarioError(name, f"must be positive, got {given(value)}")
        lims = tuple(float(v) for v in arr)
    else:
        lims = vector(value, name, length, positive=True, allow_inf=inf_ok)
    cap, what = (MAX_RATE_LIMIT, " (or inf for no limit)") if inf_ok else (MAX_TORQUE_LIMIT, " N·m")
    for i, v in enumerate(lims):
        if math.isfinite(v) and v > cap:
            entry = value[i] if isinstance(value, list | tuple) else v
            raise ScenarioError(
                f"{name}[{i}]", f"must be at most {cap:g}{what}, got {given(entry)}"
            )
    return lims


def path_waypoints(raw: Any) -> tuple[Literal["line", "spline"], list[Any]]:
    """The ``[path]`` table of every kind: its ``kind`` and its waypoints as given (a
    line's ``start`` and ``end``), each still to be checked by the kind."""
    t = table(raw, "path")
    kind = t.get("kind")
    if kind == "line":
        check_keys(t, "path", {"kind", "start", "end"}, {"kind", "start", "end"})
        return "line", [t["start"], t["end"]]
    if kind == "spline":
        check_keys(t, "path", {"kind", "waypoints"}, {"kind", "waypoints"})
        wps = t["waypoints"]
        if not isinstance(wps, list) or len(wps) < 2:
            raise ScenarioError(
                "path.waypoints", f"expected at least 2 waypoints, got {given(wps)}"
            )
        return "spline", wps
    raise ScenarioError("path.kind", f"must be 'line' or 'spline', got {given(kind)}")


# ---------------------------------------------------------------- TOML output


def toml_value(v: Any) -> str:
    """``v`` (a string, bool, number or a list of them) as a TOML value."""
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, list | tuple):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {v!r} as TOML")


def toml_key(k: str) -> str:
    """``k`` as a TOML key: bare where it can be, else quoted."""
    return k if k and all(c.isalnum() or c in "_-" for c in k) else toml_value(k)
