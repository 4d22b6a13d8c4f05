"""The result of TOPP-RA: the profile ``ṡ²(s)``, its times and its switching points."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

__all__ = ["Profile", "Status", "SwitchingPoint", "switching_points", "traversal_times"]

Status = Literal["ok", "infeasible"]


@dataclass(frozen=True)
class SwitchingPoint:
    s: float
    kind: str  # "accel_to_brake" | "brake_to_accel" | "mvc_touch"


@dataclass(frozen=True)
class Profile:
    """A time-optimal profile (or the reason there is none).

    Attributes
    ----------
    x
        ``ṡ²`` at the grid points, (N,) [1/s²]; zeros when infeasible.
    u
        ``s̈`` on each interval, (N − 1,) [1/s²].
    K_lo, K_hi
        Controllable sets, (N,); NaN below the point where controllability was lost.
    xmin, xmax
        Admissible ``ṡ²`` at each point (the MVC squared is ``xmax``), capped.
    capped
        Points where nothing but the cap bounds ``ṡ``, (N,) bool.
    """

    status: Status
    message: str
    s_fail: float | None
    x: np.ndarray
    u: np.ndarray
    K_lo: np.ndarray
    K_hi: np.ndarray
    xmin: np.ndarray
    xmax: np.ndarray
    capped: np.ndarray

    @classmethod
    def infeasible(
        cls,
        message: str,
        s_fail: float,
        xmin: np.ndarray,
        xmax: np.ndarray,
        capped: np.ndarray,
        K_lo: np.ndarray | None = None,
        K_hi: np.ndarray | None = None,
    ) -> Profile:
        """No profile, failed at ``s_fail`` for ``message``: ``x`` and ``u`` are zeros,
        the controllable sets NaN where not given (the backward pass never ran)."""
        N = xmin.shape[0]
        return cls(
            "infeasible",
            message,
            s_fail,
            np.zeros(N),
            np.zeros(N - 1),
            np.full(N, np.nan) if K_lo is None else K_lo,
            np.full(N, np.nan) if K_hi is None else K_hi,
            xmin,
            xmax,
            capped,
        )


def traversal_times(s: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``t(s)`` from ``ṡ² = x`` with the trapezoid-in-ṡ rule ``Δt = 2Δs/(ṡ_i + ṡ_{i+1})``."""
    sd = np.sqrt(np.maximum(x, 0.0))
    ds = np.diff(s)
    den = sd[:-1] + sd[1:]
    with np.errstate(divide="ignore"):
        dt = np.where(den > 0, 2.0 * ds / np.where(den > 0, den, 1.0), np.inf)
    return np.concatenate([[0.0], np.cumsum(dt)])


def switching_points(s: np.ndarray, prof: Profile, rel: float = 1e-6) -> list[SwitchingPoint]:
    """Where ``s̈`` changes sign and where ``ṡ²`` touches the MVC (one entry per contact)."""
    out: list[SwitchingPoint] = []
    if prof.status != "ok":
        return out
    u = prof.u
    thr = rel * max(1.0, float(np.max(np.abs(u))))
    sign = np.where(u > thr, 1, np.where(u < -thr, -1, 0))
    nz = np.flatnonzero(sign)
    for a, b in zip(nz[:-1], nz[1:], strict=True):
        if sign[a] != sign[b]:
            kind = "accel_to_brake" if sign[a] > 0 else "brake_to_accel"
            out.append(SwitchingPoint(float(s[b]), kind))
    touch = (prof.x >= (1.0 - rel) * prof.xmax) & (prof.xmax > 0) & ~prof.capped
    idx = np.flatnonzero(touch)
    if idx.size:
        starts = idx[np.concatenate([[True], np.diff(idx) > 1])]
        out.extend(SwitchingPoint(float(s[i]), "mvc_touch") for i in starts)
    return sorted(out, key=lambda p: p.s)
