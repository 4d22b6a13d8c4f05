"""Rows in groups that share their η-coefficients (a payload set's): :class:`SharedRows`.

A set of payloads (issue 19) gives every joint one torque row per payload, and all of
them carry the same ``d_j η`` (``d_j = J_jᵀ B`` does not depend on the panel): group
``j`` holds its rows' coefficients of ``(u, x, 1)`` in ``lo − y`` and ``hi − y`` per
member, and the zonotope facets ``ν`` of the groups' ``D``
(:func:`~colift.topp.eliminate.facet_normals`, both signs), which the exact conditions
of :mod:`colift.topp.envelope` combine.
"""

from __future__ import annotations

import hashlib
import math
import threading
from dataclasses import dataclass

import numpy as np

from .eliminate import facet_normals
from .groups import row_groups
from .rows import BoxRows

__all__ = ["NORMALS_MAX_BYTES", "SharedRows", "shared_rows"]


@dataclass(frozen=True)
class SharedRows:
    """Rows in ``g`` groups of one η-coefficient each, ``P`` members at most (fewer are
    padded by repeating the first).

    ``lo``, ``hi`` (3, N, g, P): the coefficients of ``u``, ``x`` and ``1`` of each
    member's ``lo − y`` and ``hi − y``; ``nu`` (N, F, g): the facet normals, both signs.
    """

    lo: np.ndarray
    hi: np.ndarray
    nu: np.ndarray

    @property
    def nu_pos(self) -> np.ndarray:
        return self._parts()[0]

    @property
    def nu_neg(self) -> np.ndarray:
        return self._parts()[1]

    @property
    def nu_both(self) -> np.ndarray:
        """``[max(ν, 0), min(ν, 0)]`` side by side, (N, F, 2g)."""
        return self._parts()[2]

    def _parts(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        got = self.__dict__.get("_nu_parts")
        if got is None:
            got = _signed_parts(self.nu)
            object.__setattr__(self, "_nu_parts", got)
        return got  # type: ignore[no-any-return]

    @property
    def by_stage(self) -> tuple[np.ndarray, np.ndarray]:
        """``lo`` and ``hi`` by stage, then member: (N, P, 3, g) each (contiguous: a
        stage's coefficients side by side, for the compiled exact conditions; float64, as
        the compiled kernels take them)."""
        return self._laid_out("_by_stage", (1, 3, 0, 2))

    @property
    def by_member(self) -> tuple[np.ndarray, np.ndarray]:
        """``lo`` and ``hi`` by member, the stages last: (P, 3, g, N) each (contiguous
        float64)."""
        return self._laid_out("_by_member", (3, 0, 2, 1))

    def _laid_out(self, key: str, axes: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray]:
        """``lo`` and ``hi`` with their axes in the order ``axes``, contiguous float64,
        formed once and remembered under ``key``."""
        got = self.__dict__.get(key)
        if got is None:
            pair = (self.lo, self.hi)
            got = tuple(np.ascontiguousarray(a.transpose(axes), dtype=np.float64) for a in pair)
            object.__setattr__(self, key, got)
        return got  # type: ignore[no-any-return]

    @property
    def N(self) -> int:
        return int(self.lo.shape[1])


def shared_rows(box: BoxRows, max_facets: int | None = None) -> SharedRows | None:
    """``box`` as :class:`SharedRows`, or ``None`` where no two rows share their
    η-coefficients, a group's are zero, a bound is not finite, or the groups would have
    more than ``max_facets`` facets (both signs, ``2·C(g, k + 1)``).

    Raises
    ------
    EliminationError
        Where the groups' η-coefficients have rank below ``k`` (the stage LPs apply).
    """
    groups = row_groups(box)
    N, m, k = box.D.shape
    if len(groups) == m:
        return None
    if max_facets is not None and 2 * math.comb(len(groups), k + 1) > max_facets:
        return None
    first = np.array([g[0][0] for g in groups])
    if not np.all(np.any(box.D[:, first, :] != 0, axis=(0, 2))):
        return None
    P = max(len(g) for g in groups)
    rows = np.array([[r for r, _ in g] + [g[0][0]] * (P - len(g)) for g in groups])
    sign = np.array([[s for _, s in g] + [1] * (P - len(g)) for g in groups])
    # lo − y and hi − y of every row, per coefficient of (u, x, 1): (3, N, m) each
    low = np.stack([-box.A, box.mid1 - box.rad1 - box.Bx, box.mid0 - box.rad0 - box.C])
    high = np.stack([-box.A, box.mid1 + box.rad1 - box.Bx, box.mid0 + box.rad0 - box.C])
    if not (np.isfinite(low).all() and np.isfinite(high).all()):
        return None
    lo, hi = low[:, :, rows], high[:, :, rows]  # (3, N, g, P)
    if (sign < 0).any():  # a row of the opposite sign reads −hi ≤ −y + Dη ≤ −lo
        flip = sign < 0
        lo, hi = np.where(flip, -hi, lo), np.where(flip, -lo, hi)
    nu, parts = _normals(np.ascontiguousarray(box.D[:, first, :]))
    sh = SharedRows(lo=lo, hi=hi, nu=nu)
    object.__setattr__(sh, "_nu_parts", parts)
    return sh


def _signed_parts(nu: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``max(ν, 0)``, ``min(ν, 0)`` and the two side by side (:attr:`SharedRows.nu_both`)."""
    mp, mm = np.maximum(nu, 0.0), np.minimum(nu, 0.0)
    return mp, mm, np.ascontiguousarray(np.concatenate([mp, mm], axis=2))


#: the facet normals (both signs, and their parts: :func:`_signed_parts`) of the last
#: two η-coefficient arrays, by their bytes (the replan of a refinement by tightening
#: has the same ``D``); none whose arrays take more than :data:`NORMALS_MAX_BYTES`
_NORMALS: dict[bytes, tuple[np.ndarray, tuple[np.ndarray, ...]]] = {}
_NORMALS_LOCK = threading.Lock()
NORMALS_MAX_BYTES = 32_000_000


def _normals(D: np.ndarray) -> tuple[np.ndarray, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """:func:`~colift.topp.eliminate.facet_normals` ``ν`` of ``D`` with ``−ν`` after
    them, and their :func:`_signed_parts`; remembered (read-only)."""
    key = hashlib.blake2b(D.tobytes(), digest_size=16).digest() + repr(D.shape).encode()
    with _NORMALS_LOCK:
        got = _NORMALS.get(key)
    if got is not None:
        return got  # type: ignore[return-value]
    nu = facet_normals(D)
    nu = np.concatenate([nu, -nu], 1)
    parts = _signed_parts(nu)
    for a in (nu, *parts):
        a.setflags(write=False)
    if sum(a.nbytes for a in (nu, *parts)) <= NORMALS_MAX_BYTES:
        with _NORMALS_LOCK:
            while len(_NORMALS) >= 2:
                _NORMALS.pop(next(iter(_NORMALS)))
            _NORMALS[key] = (nu, parts)
    return nu, parts
