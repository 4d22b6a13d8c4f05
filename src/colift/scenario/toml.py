"""The resolved scenario as TOML text (``colift scenario show``): every default filled
in, so that the text reads back to an equal :class:`~colift.scenario.model.Scenario`."""

from __future__ import annotations

from ..fields import shown, toml_value
from .model import Scenario
from .obstacles import obstacles_to_toml
from .settings import FUZZY_KEYS, PLANNER_KEYS

__all__ = ["scenario_to_toml"]


def scenario_to_toml(sc: Scenario) -> str:
    """The resolved scenario, every default filled in, as TOML text.

    The robots' kind writes their tables, the path and the panel's own fields; robots
    read from files are written so that the text reads back the same from any
    directory (absolute file names).
    """
    kind = sc.kind
    lines = [f"name = {toml_value(sc.name)}", f"gravity = {toml_value(sc.gravity)}", ""]
    lines += ["[grid]", f"points = {sc.grid_points}", ""]
    lines += ["[object]", f"mass = {toml_value(sc.mass)}", *kind.panel_to_toml(sc)]
    lines += _payloads_toml(sc)
    lines += ["", "[path]", f"kind = {toml_value(sc.path.kind)}", *kind.path_to_toml(sc.path)]
    lines += ["", "[planner]"]
    lines += [f"{k} = {toml_value(getattr(sc.planner, k))}" for k in PLANNER_KEYS]
    lines += ["", "[limits]"]
    lines += [f"{k} = {toml_value(v)}" for k, v in sc.limits.as_dict().items()]
    lines += ["", "[fuzzy]  # unset scales are derived from the scenario (README)"]
    for k in FUZZY_KEYS:
        v = getattr(sc.fuzzy, k)
        if v is not None:
            lines.append(f"{k} = {toml_value(list(v) if isinstance(v, tuple) else v)}")
    for r in sc.robots:
        lines += ["", "[[robots]]", *kind.robot_to_toml(r)]
    lines += obstacles_to_toml(sc.obstacles, sc.floor, kind)
    return "\n".join(lines) + "\n"


def _payloads_toml(sc: Scenario) -> list[str]:
    """``[object.uncertainty]`` and ``[[object.cases]]``, where the scenario has them."""
    lines: list[str] = []
    unc = sc.uncertainty
    if unc is not None:
        lines += ["", "[object.uncertainty]"]
        for key in ("mass", "com", "inertia_scale"):
            v = getattr(unc, key)
            if v is not None:
                lines.append(f"{key} = {toml_value(shown(v))}")
    for case in sc.cases:
        d = case.as_dict()
        lines += ["", "[[object.cases]]"] + [f"{k} = {toml_value(v)}" for k, v in d.items()]
    return lines
