"""The robot kinds colift knows: the one place that names them all.

Adding a kind is one package under ``colift.robots`` and one line in :data:`KINDS`
(docs/architecture.md).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from ..errors import ScenarioError
from .base import RobotKind
from .planar.kind import PLANAR
from .spatial.kind import SPATIAL

__all__ = ["DEFAULT_KIND", "KINDS", "kind_for_table", "kind_of", "kind_of_robots", "kind_of_tables"]

#: every kind by its name
KINDS: dict[str, RobotKind] = {k.name: k for k in (PLANAR, SPATIAL)}
#: the kind of a ``[[robots]]`` table (or spec) no other kind claims: its parser then
#: names what the table lacks
DEFAULT_KIND: RobotKind = KINDS[PLANAR.name]


def kind_of(robot: Any) -> RobotKind:
    """The kind of a robot spec (``TypeError`` for an object of no kind)."""
    for k in KINDS.values():
        if isinstance(robot, k.spec_type):
            return k
    raise TypeError(f"no robot kind has specs of type {type(robot).__name__}")


def kind_for_table(table: Any) -> RobotKind:
    """The kind of a ``[[robots]]`` table: the other kind that owns it, else
    :data:`DEFAULT_KIND`."""
    if isinstance(table, Mapping):
        for k in KINDS.values():
            if k is not DEFAULT_KIND and k.owns(table):
                return k
    return DEFAULT_KIND


def _spec_kind(robot: Any) -> RobotKind:
    try:
        return kind_of(robot)
    except TypeError:
        return DEFAULT_KIND  # whose check names what the object is not


def _mixed(kinds: Sequence[RobotKind]) -> tuple[RobotKind, int | None, str]:
    """The scenario's kind, the first robot's, the first robot of another kind
    (``None``: none) and the message if there is one."""
    first = kinds[0] if kinds else DEFAULT_KIND
    bad = next((i for i, k in enumerate(kinds) if k is not first), None)
    if bad is None:
        return first, None, ""
    other, d = kinds[bad], DEFAULT_KIND
    kinds_in = {k.name: k for k in (d, first, other)}  # the default first
    named = " and ".join(f"{k.name} ({'/'.join(k.table_keys)})" for k in kinds_in.values())
    text = (
        f"a {other.name} robot, but robots[0] is {first.name}: mixing {named} robots in one "
        "scenario is not supported"
    )
    return first, bad, text


def kind_of_tables(tables: Sequence[Any]) -> RobotKind:
    """The one kind of a scenario's ``[[robots]]`` tables, the first table's;
    :class:`ScenarioError` naming the first table of another kind where kinds mix."""
    kind, bad, text = _mixed([kind_for_table(t) for t in tables])
    if bad is not None:
        raise ScenarioError(f"robots[{bad}]", text)
    return kind


def kind_of_robots(robots: Sequence[Any]) -> RobotKind:
    """The one kind of a scenario's robot specs (objects of no kind count as
    :data:`DEFAULT_KIND`'s, whose check refuses them); :class:`ScenarioError` where
    kinds mix."""
    kind, bad, text = _mixed([_spec_kind(r) for r in robots])
    if bad is not None:
        raise ScenarioError(f"robots[{bad}]", text)
    return kind
