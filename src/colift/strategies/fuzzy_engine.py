"""A vectorised Mamdani fuzzy engine (max–min inference, centre of gravity).

Five terms ``NB NS ZE PS PB`` evenly spaced on the normalised universe ``[−1, 1]``:
triangles of half-width 0.5 centred at −1, −0.5, 0, 0.5, 1, with shoulders (the
outer terms stay at 1 beyond their centre). Inputs outside ``[−1, 1]`` saturate.
AND is min, implication is min (clipping), aggregation is max, and the crisp output
is the centroid of the aggregated set. By default that centroid is integrated
exactly: on each half-unit cell only two output terms overlap, and the area and moment
of their clipped maximum have closed forms. A sampled output
universe can be given instead (trapezoid integration of the samples).

One call evaluates every grid point at once: inputs of shape (N,) give (N,).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

__all__ = [
    "RuleTable",
    "TERMS",
    "centroid",
    "infer",
    "infer_all",
    "memberships",
    "output_universe",
    "rule_strengths",
]

TERMS = ("NB", "NS", "ZE", "PS", "PB")
CENTRES = np.linspace(-1.0, 1.0, 5)
HALF_WIDTH = 0.5


@dataclass(frozen=True)
class RuleTable:
    """``table[r][c]`` is the output term for row term ``r`` AND column term ``c``.

    Rows are the first input, columns the second, both in the order ``TERMS``.
    """

    name: str
    row_input: str
    col_input: str
    output: str
    table: tuple[tuple[str, ...], ...]

    def indices(self) -> np.ndarray:
        """The table as term indices, (5, 5)."""
        return np.array([[TERMS.index(t) for t in row] for row in self.table])


def memberships(v: np.ndarray) -> np.ndarray:
    """Membership of each value in the five terms, shape (..., 5). Saturates at ±1."""
    v = np.clip(np.asarray(v, dtype=float), -1.0, 1.0)
    mu = np.clip(1.0 - np.abs(v[..., None] - CENTRES) / HALF_WIDTH, 0.0, 1.0)
    mu[..., 0] = np.where(v <= CENTRES[0], 1.0, mu[..., 0])
    mu[..., -1] = np.where(v >= CENTRES[-1], 1.0, mu[..., -1])
    return mu


def output_universe(points: int = 2001) -> np.ndarray:
    """The sampled output universe ``[−1, 1]``."""
    return np.linspace(-1.0, 1.0, points)


def centroid(z: np.ndarray, mu: np.ndarray) -> np.ndarray:
    """Centre of gravity of the piecewise-linear set ``mu(z)``, (N, Z) → (N,).

    Each segment is a trapezoid; its area and first moment are integrated exactly.
    A set of zero area (no rule fired) defuzzifies to 0.
    """
    dz = np.diff(z)
    y0, y1 = mu[:, :-1], mu[:, 1:]
    area = 0.5 * (y0 + y1) * dz
    # ∫ z·y over [z0, z1] for linear y: dz·(z0(2y0 + y1) + z1(y0 + 2y1))/6
    moment = dz * (z[:-1] * (2 * y0 + y1) + z[1:] * (y0 + 2 * y1)) / 6.0
    A = area.sum(axis=1)
    Mo = moment.sum(axis=1)
    return np.where(A > 0, Mo / np.where(A > 0, A, 1.0), 0.0)


def _exact_centroid(strength: np.ndarray) -> np.ndarray:
    """Exact centre of gravity of ``max_o min(strength_o, T_o(z))`` on ``[−1, 1]``.

    ``strength`` is (N, 5). On cell ``j`` (``z = c_j + t/2``, ``t ∈ [0, 1]``) only terms
    ``j`` (falling, ``1 − t``) and ``j + 1`` (rising, ``t``) are non-zero, and the set is
    ``y = max(f, g)`` with ``f = min(a, 1 − t)``, ``g = min(b, t)``. Since
    ``max(f, g) = f + g − min(f, g)`` and ``min(f, g) = min(m, t, 1 − t)`` with
    ``m = min(a, b, ½)``, its area and first moment have closed forms:
    ``∫f = a − a²/2``, ``∫g = b − b²/2``, ``∫min = m − m²`` (symmetric about ½), and
    ``∫t f = a(1−a)²/2 + 1/6 − (1−a)²/2 + (1−a)³/3``, ``∫t g = b³/3 + b(1 − b²)/2``.
    """
    a = strength[:, :4]  # (N, 4): the falling term of each cell
    b = strength[:, 1:]  # the rising term
    m = np.minimum(np.minimum(a, b), 0.5)
    r = 1.0 - a
    area_t = (a - a * a / 2) + (b - b * b / 2) - (m - m * m)
    moment_t = (
        (a * r * r / 2 + 1.0 / 6.0 - r * r / 2 + r**3 / 3)
        + (b**3 / 3 + b * (1 - b * b) / 2)
        - 0.5 * (m - m * m)
    )
    # back to z: dz = dt/2, z = c_j + t/2
    area = 0.5 * area_t.sum(axis=1)
    moment = (0.5 * CENTRES[:4] * area_t + 0.25 * moment_t).sum(axis=1)
    return np.where(area > 0, moment / np.where(area > 0, area, 1.0), 0.0)


def _fire(row_value: np.ndarray, col_value: np.ndarray) -> np.ndarray:
    """Firing strength of all 25 rules (AND = min), (N, 25)."""
    mu_r = memberships(row_value)  # (N, 5)
    mu_c = memberships(col_value)
    return np.minimum(mu_r[:, :, None], mu_c[:, None, :]).reshape(-1, 25)


def _term_strengths(rules: RuleTable, fire: np.ndarray) -> np.ndarray:
    """OR (max) over the rules of each output term, (N, 5): rules grouped by term."""
    idx = rules.indices().ravel()
    order = np.argsort(idx, kind="stable")
    terms, starts = np.unique(idx[order], return_index=True)
    out = np.zeros((fire.shape[0], 5))
    out[:, terms] = np.maximum.reduceat(fire[:, order], starts, axis=1)
    return out


def rule_strengths(rules: RuleTable, row_value: np.ndarray, col_value: np.ndarray) -> np.ndarray:
    """Activation of each output term, (N, 5): max over its rules of min of inputs."""
    return _term_strengths(rules, _fire(row_value, col_value))


def infer_all(
    tables: Sequence[RuleTable], row_value: np.ndarray, col_value: np.ndarray
) -> np.ndarray:
    """:func:`infer` of several tables that share their inputs, (len(tables), N).

    The memberships and rule firings are computed once, the centroids in one call.
    """
    fire = _fire(np.atleast_1d(row_value), np.atleast_1d(col_value))  # (N, 25)
    strength = np.concatenate([_term_strengths(t, fire) for t in tables])  # (T·N, 5)
    return _exact_centroid(strength).reshape(len(tables), fire.shape[0])


def infer(
    rules: RuleTable, row_value: np.ndarray, col_value: np.ndarray, z: np.ndarray | None = None
) -> np.ndarray:
    """Mamdani inference of one rule table at every point.

    Parameters
    ----------
    rules
        The rule table.
    row_value, col_value
        Normalised inputs (rows, columns of the table), shape (N,).
    z
        A sampled output universe; ``None`` (default) integrates the centroid exactly.

    Returns
    -------
    np.ndarray
        The crisp, normalised output in ``[−1, 1]``, shape (N,).
    """
    if z is None:
        return infer_all([rules], row_value, col_value)[0]
    strength = rule_strengths(rules, np.atleast_1d(row_value), np.atleast_1d(col_value))
    mu_out = memberships(z)  # (Z, 5)
    agg = np.max(np.minimum(strength[:, None, :], mu_out[None, :, :]), axis=2)  # (N, Z)
    return centroid(z, agg)
