"""The set of panels a plan must hold (issue 19, docs/methods.md "Uncertain panels").

``[object.uncertainty]`` gives intervals ``[lo, hi]`` of the mass, of each COM
coordinate (panel frame) and of a factor on the inertia about the COM;
``[[object.cases]]`` lists explicit payloads (a missing key takes the nominal value).
The set is the nominal panel, the cases, and every combination of the intervals' ends
(a degenerate interval counts once), without repeats, at most :data:`MAX_PAYLOADS`.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..core.payload import Payload
from ..errors import ScenarioError
from ..fields import check_keys, number, shown, table

__all__ = ["MAX_PAYLOADS", "Uncertainty", "parse_cases", "parse_uncertainty", "payload_set"]

#: the most payloads one plan may hold for: each adds its own torque rows to every stage
#: and its own inverse dynamics to the continuous-time check
MAX_PAYLOADS = 64


def _interval(value: Any, name: str, positive: bool = False) -> tuple[float, float]:
    if not isinstance(value, list | tuple) or len(value) != 2:
        raise ScenarioError(name, f"expected an interval [lo, hi], got {shown(value)!r}")
    lo = number(value[0], f"{name}[0]", positive=positive)
    hi = number(value[1], f"{name}[1]", positive=positive)
    if lo > hi:
        raise ScenarioError(name, f"lo must not exceed hi, got [{lo:g}, {hi:g}]")
    return lo, hi


@dataclass(frozen=True)
class Uncertainty:
    """Intervals of the panel's properties (``None``: the nominal value only).

    ``mass`` [kg]; ``com`` one ``(lo, hi)`` per COM axis in the panel frame [m];
    ``inertia_scale`` a factor on the nominal inertia about the COM.
    """

    mass: tuple[float, float] | None = None
    com: tuple[tuple[float, float], ...] | None = None
    inertia_scale: tuple[float, float] | None = None

    def check(self, com_axes: int) -> Uncertainty:
        """The same intervals checked (``lo ≤ hi``, finite, mass and scale positive,
        one COM interval per axis), canonical."""
        name = "object.uncertainty"
        mass = None if self.mass is None else _interval(self.mass, f"{name}.mass", True)
        scale = self.inertia_scale
        if scale is not None:
            scale = _interval(scale, f"{name}.inertia_scale", True)
        com = self.com
        if com is not None:
            if not isinstance(com, list | tuple) or len(com) != com_axes:
                raise ScenarioError(
                    f"{name}.com",
                    f"expected one interval per COM axis ({com_axes}), got {shown(com)!r}",
                )
            com = tuple(_interval(c, f"{name}.com[{i}]") for i, c in enumerate(com))
        return Uncertainty(mass=mass, com=com, inertia_scale=scale)


def parse_uncertainty(raw: Any) -> Uncertainty:
    """The ``[object.uncertainty]`` table (checked later against the robots' kind)."""
    t = table(raw, "object.uncertainty")
    check_keys(t, "object.uncertainty", {"mass", "com", "inertia_scale"}, set())
    return Uncertainty(**t)


def parse_cases(raw: Any) -> tuple[dict[str, Any], ...]:
    """The ``[[object.cases]]`` tables as they are (each checked by the robots' kind)."""
    if not isinstance(raw, list):
        raise ScenarioError("object.cases", f"expected an array of tables, got {raw!r}")
    out = []
    for i, t in enumerate(raw):
        t = table(t, f"object.cases[{i}]")
        check_keys(t, f"object.cases[{i}]", {"mass", "com", "inertia"}, set())
        out.append(t)
    return tuple(out)


def _ends(iv: tuple[float, float] | None, nominal: float) -> tuple[float, ...]:
    if iv is None:
        return (nominal,)
    return (iv[0],) if iv[0] == iv[1] else iv


def _scaled(inertia: Any, factor: float) -> Any:
    if factor == 1.0:
        return inertia
    a = np.asarray(inertia, dtype=float) * factor
    return float(a) if a.ndim == 0 else tuple(tuple(float(v) for v in r) for r in a)


def payload_set(
    nominal: Payload, cases: tuple[Payload, ...], unc: Uncertainty | None
) -> tuple[Payload, ...]:
    """The nominal payload, the cases, then every combination of the intervals' ends,
    without repeats. :class:`ScenarioError` beyond :data:`MAX_PAYLOADS`."""
    out = [nominal, *cases]
    if unc is not None:
        masses = _ends(unc.mass, nominal.mass)
        coms = [
            _ends(None if unc.com is None else unc.com[i], c) for i, c in enumerate(nominal.com)
        ]
        scales = _ends(unc.inertia_scale, 1.0)
        count = len(masses) * len(scales) * int(np.prod([len(c) for c in coms]))
        if count + len(out) > MAX_PAYLOADS:
            raise ScenarioError(
                "object.uncertainty",
                f"{count + len(out)} payloads (the nominal, {len(cases)} case(s) and "
                f"{count} combinations of the intervals' ends): at most {MAX_PAYLOADS}",
            )
        for m, f, *c in itertools.product(masses, scales, *coms):
            out.append(Payload(m, tuple(c), _scaled(nominal.inertia, f)))
    unique: list[Payload] = []
    for p in out:
        if p not in unique:
            unique.append(p)
    if len(unique) > MAX_PAYLOADS:
        raise ScenarioError("object.cases", f"{len(unique)} payloads: at most {MAX_PAYLOADS}")
    return tuple(unique)
