"""Array helpers every layer shares: the uniform grid, slicing along it, 3×3 inverses."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

__all__ = [
    "grid",
    "inv3",
]


def inv3(A: np.ndarray) -> np.ndarray:
    """Inverses of 3×3 matrices (N, 3, 3) by the adjugate, elementwise over the grid.

    For the tool Jacobian of a 3R arm (well conditioned wherever the IK accepts a pose,
    ``|sin q2| ≥ SINGULAR_TOL``) and the 3×3 ``WWᵀ`` of w = 3 robots (positive definite); one LAPACK
    call per matrix costs ~20x more here.
    """
    a, b, c = A[:, 0, 0], A[:, 0, 1], A[:, 0, 2]
    d, e, f = A[:, 1, 0], A[:, 1, 1], A[:, 1, 2]
    g, h, i = A[:, 2, 0], A[:, 2, 1], A[:, 2, 2]
    co = np.empty_like(A)  # transposed cofactors
    co[:, 0, 0] = e * i - f * h
    co[:, 0, 1] = c * h - b * i
    co[:, 0, 2] = b * f - c * e
    co[:, 1, 0] = f * g - d * i
    co[:, 1, 1] = a * i - c * g
    co[:, 1, 2] = c * d - a * f
    co[:, 2, 0] = d * h - e * g
    co[:, 2, 1] = b * g - a * h
    co[:, 2, 2] = a * e - b * d
    det = a * co[:, 0, 0] + b * co[:, 1, 0] + c * co[:, 2, 0]
    return co / det[:, None, None]


def grid(points: int) -> np.ndarray:
    """The uniform grid ``s_k = k / (N − 1)``, shape (N,)."""
    return np.linspace(0.0, 1.0, points)


def _cut(obj: Any, idx: np.ndarray, N: int) -> Any:
    """``obj`` with every array whose first axis is the grid (length ``N``) sliced."""
    if isinstance(obj, np.ndarray):
        return obj[idx] if obj.ndim and obj.shape[0] == N else obj
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return dataclasses.replace(
            obj, **{f.name: _cut(getattr(obj, f.name), idx, N) for f in dataclasses.fields(obj)}
        )
    if isinstance(obj, tuple):
        return tuple(_cut(o, idx, N) for o in obj)
    return obj
