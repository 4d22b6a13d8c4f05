"""The robot kinds colift knows: the one place that names them all.

Adding a kind is one package under ``colift.robots`` and one line in :data:`KINDS`
(docs/architecture.md).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ..errors import ScenarioError
from .base import RobotKind
from .planar.kind import PLANAR
from .spatial.kind import SPATIAL

__all__ = ["KINDS", "kind_for_table", "kind_of"]

#: every kind by its name, in the order a ``[[robots]]`` table is offered to them
KINDS: dict[str, RobotKind] = {k.name: k for k in (PLANAR, SPATIAL)}


def kind_of(robot: Any) -> RobotKind:
    """The kind of a robot spec (``TypeError`` for an object of no kind)."""
    for k in KINDS.values():
        if isinstance(robot, k.spec_type):
            return k
    raise TypeError(f"no robot kind has specs of type {type(robot).__name__}")


def kind_for_table(table: Mapping[str, Any], where: str) -> RobotKind:
    """The kind of a ``[[robots]]`` table; :class:`ScenarioError` naming ``where``."""
    for k in KINDS.values():
        if k.owns(table):
            return k
    raise ScenarioError(where, "no robot kind owns this table")
