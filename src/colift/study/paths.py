"""Dotted FIELD paths into a scenario, as its TOML file spells them.

A scenario's *document* is the table its resolved TOML text parses to
(:func:`~colift.scenario.scenario_to_toml`: every default filled in), so every field a
file may hold has a place in it. A path names one number in it: tables by key, a
``[[robots]]`` entry by its robot's name (or its index), a list element by its index:
``object.mass``, ``robots.right.base.0``, ``robots.left.grasp.xyz.1``,
``limits.internal_force``, ``grid.points``. A changed document is read back through
:func:`~colift.scenario.scenario_from_dict`, so a point is checked exactly as a file.
"""

from __future__ import annotations

import copy
import math
import tomllib
from collections.abc import Mapping
from typing import Any, Literal

from ..errors import ScenarioError
from ..scenario import Scenario, scenario_from_dict, scenario_to_toml

__all__ = [
    "FieldKind",
    "check_field",
    "document_of",
    "field_kind",
    "field_value",
    "scenario_of",
    "scenario_with",
    "with_values",
]

#: what a field changes: ``payload`` the panel's mass or inertia only (the geometry is
#: reused, :meth:`~colift.problem.problem.Problem.with_payload`), ``settings`` a table
#: the planner reads (the whole problem is reused), ``geometry`` anything else
FieldKind = Literal["payload", "settings", "geometry"]

_PAYLOAD = ("object.mass", "object.inertia")
_SETTINGS = ("limits", "planner", "fuzzy")


def document_of(sc: Scenario) -> dict[str, Any]:
    """The scenario's resolved TOML document (every default filled in)."""
    return tomllib.loads(scenario_to_toml(sc))


def scenario_of(doc: Mapping[str, Any]) -> Scenario:
    """The scenario of a document, checked as a file is."""
    return scenario_from_dict(dict(doc), default_name=str(doc.get("name", "scenario")))


def _step(node: Any, part: str, where: str, field: str) -> tuple[Any, Any]:
    """The child of ``node`` that ``part`` names, and its key in ``node``."""
    if isinstance(node, dict):
        if part not in node:
            keys = ", ".join(sorted(node)) or "nothing"
            raise ScenarioError(field, f"no field {part!r} in {where or 'the scenario'} ({keys})")
        return node[part], part
    if isinstance(node, list):
        if part.isdigit() or (part.startswith("-") and part[1:].isdigit()):
            i = int(part)
            if not 0 <= i < len(node):
                raise ScenarioError(
                    field, f"index {i} is out of range: {where} has {len(node)} elements"
                )
            return node[i], i
        names = [t.get("name") for t in node if isinstance(t, dict)]
        if part in names:
            i = names.index(part)
            return node[i], i
        shown = ", ".join(str(n) for n in names if n is not None)
        what = f"no robot named {part!r} (robots: {shown})" if shown else f"{part!r} is no index"
        raise ScenarioError(field, f"{what} in {where}")
    raise ScenarioError(field, f"{where} is the value {node!r}, not a table or a list")


def _locate(doc: Mapping[str, Any], field: str) -> tuple[Any, Any]:
    """The container of the number ``field`` names and its key there."""
    parts = field.split(".")
    if not field or any(not p for p in parts):
        raise ScenarioError(field or "--vary", "expected a dotted field path, e.g. object.mass")
    node: Any = doc
    parent: Any = None
    key: Any = None
    where = ""
    for part in parts:
        parent = node
        node, key = _step(node, part, where, field)
        where = f"{where}.{part}" if where else part
    return parent, key


def field_value(doc: Mapping[str, Any], field: str) -> float | int:
    """The number at ``field`` (a bool, string, table or list is refused)."""
    parent, key = _locate(doc, field)
    v = parent[key]
    if isinstance(v, bool) or not isinstance(v, int | float):
        kind = type(v).__name__
        hint = (
            " (name one element: add .0, .1, …)"
            if isinstance(v, list)
            else f" (name one of its fields: {', '.join(sorted(v))})"
            if isinstance(v, dict)
            else ""
        )
        raise ScenarioError(field, f"is {kind} {v!r}, not a number a sweep can vary{hint}")
    return v


def check_field(doc: Mapping[str, Any], field: str) -> bool:
    """Refuse a path that names no number of ``doc``; ``True`` if it holds an integer."""
    return isinstance(field_value(doc, field), int)


def with_values(doc: Mapping[str, Any], values: Mapping[str, float | int]) -> dict[str, Any]:
    """A copy of ``doc`` with each field set to its value (integers where ``doc`` holds
    one; a non-integral value there is refused naming the field)."""
    out = copy.deepcopy(dict(doc))
    for field, v in values.items():
        parent, key = _locate(out, field)
        if isinstance(parent[key], int) and not isinstance(parent[key], bool):
            f = float(v)
            if not (math.isfinite(f) and f == round(f)):
                raise ScenarioError(field, f"expected an integer, got {v!r}")
            v = int(round(f))
        else:
            v = float(v)
        parent[key] = v
    return out


def scenario_with(sc: Scenario, values: Mapping[str, float | int]) -> Scenario:
    """``sc`` with each field set to its value, checked as a file is."""
    return scenario_of(with_values(document_of(sc), values))


def field_kind(field: str) -> FieldKind:
    """What a field changes (:data:`FieldKind`)."""
    if any(field == p or field.startswith(p + ".") for p in _PAYLOAD):
        return "payload"
    if field.split(".")[0] in _SETTINGS:
        return "settings"
    return "geometry"
