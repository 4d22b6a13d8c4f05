"""The values a sweep gives its fields: ``FIELD=SPEC`` and the points they make.

A SPEC is a grid ``lo:hi:n`` (``n`` values, both ends included), a list ``a,b,c``, or,
with ``samples``, a range ``lo:hi`` that quasi-random samples fill
(:mod:`scipy.stats.qmc`: ``sobol`` or ``lhs``). Several axes make their product
(grids and lists) or share the samples (ranges).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Literal

import numpy as np

from ..errors import ScenarioError

__all__ = ["MAX_POINTS", "METHODS", "Axis", "parse_vary", "sweep_points"]

#: the most points a sweep may have (its rows are kept in memory and rewritten)
MAX_POINTS = 1_000_000
#: quasi-random sampling methods for ranges
METHODS = ("sobol", "lhs")


@dataclass(frozen=True)
class Axis:
    """One varied field: its values (a grid or a list), or a range ``(lo, hi)``."""

    field: str
    values: tuple[float, ...] = ()
    bounds: tuple[float, float] | None = None

    @property
    def is_range(self) -> bool:
        return self.bounds is not None


def _number(text: str, field: str, what: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise ScenarioError(field, f"{what} must be a number, got {text!r}") from None
    if math.isnan(v):
        raise ScenarioError(field, f"{what} must be a number, got {text!r}")
    return v


def parse_vary(text: str, option: str = "--vary") -> Axis:
    """``FIELD=SPEC`` as an :class:`Axis` (the field's path is checked later, against
    the scenario: :func:`colift.study.paths.check_field`)."""
    field, eq, spec = text.partition("=")
    field, spec = field.strip(), spec.strip()
    if not eq or not field or not spec:
        raise ScenarioError(option, f"expected FIELD=SPEC (lo:hi:n, lo:hi or a,b,c), got {text!r}")
    if ":" in spec:
        parts = spec.split(":")
        if len(parts) not in (2, 3):
            raise ScenarioError(field, f"expected lo:hi:n or lo:hi, got {spec!r}")
        lo, hi = (_number(p, field, w) for p, w in zip(parts, ("lo", "hi"), strict=False))
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise ScenarioError(field, f"lo and hi must be finite, got {spec!r}")
        if len(parts) == 2:
            if not lo < hi:
                raise ScenarioError(field, f"a range lo:hi needs lo < hi, got {spec!r}")
            return Axis(field, bounds=(lo, hi))
        try:
            n = int(parts[2])
        except ValueError:
            raise ScenarioError(field, f"n must be an integer, got {parts[2]!r}") from None
        if n < 1 or (n == 1 and lo != hi):
            raise ScenarioError(field, f"n must be at least 1 (2 for lo != hi), got {n}")
        if n > MAX_POINTS:
            raise ScenarioError(field, f"n must be at most {MAX_POINTS}, got {n}")
        return Axis(field, values=tuple(float(v) for v in np.linspace(lo, hi, n)))
    values = tuple(_number(p.strip(), field, "each value") for p in spec.split(","))
    if len(set(values)) != len(values):
        raise ScenarioError(field, f"a list must not repeat a value, got {spec!r}")
    return Axis(field, values=values)


def _check_axes(axes: list[Axis], samples: int | None) -> None:
    fields = [a.field for a in axes]
    if not axes:
        raise ScenarioError("--vary", "at least one FIELD=SPEC is needed")
    dup = sorted({f for f in fields if fields.count(f) > 1})
    if dup:
        raise ScenarioError(dup[0], "is varied twice")
    ranges = [a.field for a in axes if a.is_range]
    if samples is None and ranges:
        raise ScenarioError(ranges[0], "a range lo:hi needs --samples N (or give lo:hi:n)")
    if samples is not None and len(ranges) != len(axes):
        other = next(a.field for a in axes if not a.is_range)
        raise ScenarioError(other, "with --samples every --vary is a range lo:hi")


def sweep_points(
    axes: list[Axis],
    samples: int | None = None,
    method: Literal["sobol", "lhs"] = "sobol",
    seed: int = 0,
) -> np.ndarray:
    """The sweep's points, (P, len(axes)): the product of the axes' values (the last
    axis fastest), or ``samples`` quasi-random points over their ranges (scrambled with
    ``seed``, so the same call gives the same points).

    Raises
    ------
    ScenarioError
        A range without ``samples``, a field varied twice, more than :data:`MAX_POINTS`.
    """
    _check_axes(axes, samples)
    if samples is not None:
        if method not in METHODS:
            raise ScenarioError("--method", f"expected one of {', '.join(METHODS)}, got {method!r}")
        if not 1 <= samples <= MAX_POINTS:
            raise ScenarioError("--samples", f"expected 1 to {MAX_POINTS}, got {samples}")
        from scipy.stats import qmc

        d = len(axes)
        engine = qmc.Sobol(d, seed=seed) if method == "sobol" else qmc.LatinHypercube(d, seed=seed)
        with warnings.catch_warnings():  # Sobol's balance wants a power of 2: not required
            warnings.simplefilter("ignore", UserWarning)
            unit = engine.random(samples)
        lo = np.array([a.bounds[0] for a in axes if a.bounds is not None])
        hi = np.array([a.bounds[1] for a in axes if a.bounds is not None])
        return np.asarray(qmc.scale(unit, lo, hi), dtype=float)
    total = math.prod(len(a.values) for a in axes)
    if total > MAX_POINTS:
        sizes = " x ".join(str(len(a.values)) for a in axes)
        raise ScenarioError(
            "--vary", f"{sizes} = {total} points, more than the {MAX_POINTS} a sweep may have"
        )
    grids = np.meshgrid(*[np.array(a.values) for a in axes], indexing="ij")
    return np.stack([g.ravel() for g in grids], axis=1)
