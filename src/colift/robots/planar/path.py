"""The panel path ``X_o(s) = (x, y, θ)`` and its first two s-derivatives (eq. 1)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from .spec import PanelPath

__all__ = [
    "PathSamples",
    "sample_path",
]


@dataclass(frozen=True)
class PathSamples:
    """``X_o`` and its derivatives on the grid. Each array has shape (N, 3): (x, y, θ)."""

    s: np.ndarray
    X: np.ndarray
    dX: np.ndarray
    ddX: np.ndarray


def sample_path(path: PanelPath, s: np.ndarray) -> PathSamples:
    """Evaluate the panel path at every ``s`` at once.

    ``line``: ``X(s) = start + s (end − start)``.
    ``spline``: natural cubic spline through the waypoints, knots ``k / (K − 1)``.
    """
    s = np.asarray(s, dtype=float)
    wp = np.asarray(path.waypoints, dtype=float)
    if path.kind == "line":
        d = wp[1] - wp[0]
        X = wp[0] + s[:, None] * d
        dX = np.broadcast_to(d, X.shape).copy()
        ddX = np.zeros_like(X)
    else:
        knots = np.linspace(0.0, 1.0, len(wp))
        cs = CubicSpline(knots, wp, axis=0, bc_type="natural")
        X, dX, ddX = cs(s), cs(s, 1), cs(s, 2)
    return PathSamples(s=s, X=X, dX=dX, ddX=ddX)
