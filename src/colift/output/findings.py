"""What a plan's figures show, in words: what bounds the motion, which rows bind and
for how long, the largest use between grid points (:func:`finding`), and the
sentences the report's captions open with (:func:`caption_finding`).

Every number is computed here from the result document; nothing is assumed.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..results.binding import BIND_TOL, row_use, time_share

__all__ = ["bound_shares", "caption_finding", "finding", "top_rows"]


def bound_shares(doc: dict[str, Any]) -> tuple[float, float]:
    """The shares of the motion's time on the common MVC and on an edge of the s̈ band
    (off the MVC), each within :data:`BIND_TOL`."""
    t = np.asarray(doc["t"], dtype=float)
    sdot = np.asarray(doc["sdot"], dtype=float)
    mvc = np.asarray(doc["mvc"]["common"], dtype=float)
    on_mvc = (mvc > 0) & (sdot >= (1 - BIND_TOL) * mvc)
    edge = np.zeros_like(on_mvc)
    if "sddot_range" in doc:
        u = np.append(np.asarray(doc["sddot"], dtype=float), doc.get("sddot_end") or np.nan)
        lo = np.array([np.nan if v is None else v for v in doc["sddot_range"]["min"]], float)
        hi = np.array([np.nan if v is None else v for v in doc["sddot_range"]["max"]], float)
        tol = BIND_TOL * (np.abs(hi - lo) + np.abs(u)) + 1e-12
        with np.errstate(invalid="ignore"):
            edge = (np.abs(u - hi) <= tol) | (np.abs(u - lo) <= tol)
    return time_share(on_mvc, t), time_share(edge & ~on_mvc, t)


def top_rows(doc: dict[str, Any], kind: str | None = None, k: int = 4) -> list[tuple[str, float]]:
    """The rows (of ``kind``: ``torque``, ``velocity`` …, or all) at their limit for the
    largest shares of the motion's time, ``(label, share)``, at most ``k``."""
    use = row_use(doc)
    binds = use.binds
    rows = [
        (lab, time_share(binds[:, r], use.t))
        for r, lab in enumerate(use.labels)
        if binds[:, r].any() and (kind is None or lab.endswith(f" {kind}"))
    ]
    return sorted(rows, key=lambda x: -x[1])[:k]


def _rows_text(rows: list[tuple[str, float]]) -> str:
    return ", ".join(f"{lab} {100 * sh:.0f} %" for lab, sh in rows)


def finding(doc: dict[str, Any], speedup: float | None) -> str:
    """One line: what bounds the plan, which rows and for how long, the largest use
    between grid points, the speed-up against ``none``."""
    if doc["status"] != "ok":
        return f"{doc['status']}: {doc.get('message', '')}"
    on_mvc, edge = bound_shares(doc)
    parts = [
        f"On the MVC {100 * on_mvc:.0f} % of T, on an edge of the s̈ band {100 * edge:.0f} %, "
        f"held inside it by what lies ahead (the controllable set) "
        f"{100 * max(1 - on_mvc - edge, 0):.0f} %",
    ]
    rows = top_rows(doc)
    parts.append("at their limit: " + (_rows_text(rows) if rows else "no row"))
    cc = doc.get("continuous_check") or {}
    if cc.get("max_ratio") is not None:
        parts.append(
            f"largest use between grid points {100 * cc['max_ratio']:.2f} % of a limit "
            f"({cc.get('joint')} at s = {cc.get('where_s', float('nan')):.3f}; the check "
            f"{'passed' if cc.get('passed') else 'FAILED'} with tolerance "
            f"{100 * float(cc.get('tolerance') or 0):g} %)"
        )
    if speedup:
        parts.append(f"speed-up {speedup:.3f}× none")
    return "; ".join(parts) + "."


def caption_finding(stem: str, doc: dict[str, Any]) -> str:
    """The finding a figure shows, as the first sentence of its caption ('' if none)."""
    if doc["status"] != "ok":
        return ""
    if stem in ("phase", "mvc"):
        on_mvc, edge = bound_shares(doc)
        who = top_rows(doc, k=2)
        return (
            f"The profile runs on the common MVC {100 * on_mvc:.0f} % of the time and on an "
            f"edge of the s̈ band {100 * edge:.0f} %"
            + (f"; longest at the limit: {_rows_text(who)} of T." if who else ".")
        )
    if stem == "admissible":
        _, edge = bound_shares(doc)
        return f"Off the MVC the plan runs on an edge of the s̈ band {100 * edge:.0f} % of T."
    kinds = {"torques": "torque", "velocities": "velocity", "accelerations": "acceleration"}
    if stem in kinds:
        rows = top_rows(doc, kinds[stem])
        return (
            f"At the {kinds[stem]} limit longest: {_rows_text(rows)} of T."
            if rows
            else f"No joint reaches its {kinds[stem]} limit."
        )
    return ""
