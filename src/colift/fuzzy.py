"""A vectorised Mamdani fuzzy engine (max–min inference, centre of gravity).

Five terms ``NB NS ZE PS PB`` evenly spaced on the normalised universe ``[−1, 1]``:
triangles of half-width 0.5 centred at −1, −0.5, 0, 0.5, 1, with shoulders (the
outer terms stay at 1 beyond their centre). Inputs outside ``[−1, 1]`` saturate.
AND is min, implication is min (clipping), aggregation is max, and the crisp output
is the centroid of the aggregated set. By default that centroid is integrated
exactly: on each half-unit cell only two output terms overlap, so the clipped and
aggregated set is linear between at most seven known breakpoints. A sampled output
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

    ``strength`` is (N, 5). On cell ``j`` (``z = c_j + 0.5 t``, ``t ∈ [0, 1]``) only
    terms ``j`` (falling, ``1 − t``) and ``j + 1`` (rising, ``t``) are non-zero; the set
    ``max(min(s_j, 1 − t), min(s_{j+1}, t))`` is linear between the breakpoints
    ``{0, 1, ½, s_j, 1 − s_j, s_{j+1}, 1 − s_{j+1}}``.
    """
    N = strength.shape[0]
    a = strength[:, :4, None]  # (N, 4, 1): the falling term of each cell
    b = strength[:, 1:, None]  # the rising term
    fixed = np.broadcast_to(np.array([0.0, 1.0, 0.5]), (N, 4, 3))
    tb = np.sort(
        np.clip(np.concatenate([fixed, a, 1 - a, b, 1 - b], axis=2), 0.0, 1.0), axis=2
    )  # (N, 4, 7)
    y = np.maximum(np.minimum(a, 1 - tb), np.minimum(b, tb))
    z = CENTRES[None, :4, None] + HALF_WIDTH * tb
    dz = np.diff(z, axis=2)
    y0, y1 = y[..., :-1], y[..., 1:]
    area = np.sum(0.5 * (y0 + y1) * dz, axis=(1, 2))
    moment = (
        np.sum(dz * (z[..., :-1] * (2 * y0 + y1) + z[..., 1:] * (y0 + 2 * y1)), axis=(1, 2)) / 6.0
    )
    return np.where(area > 0, moment / np.where(area > 0, area, 1.0), 0.0)


def _fire(row_value: np.ndarray, col_value: np.ndarray) -> np.ndarray:
    """Firing strength of all 25 rules (AND = min), (N, 1, 25)."""
    mu_r = memberships(row_value)  # (N, 5)
    mu_c = memberships(col_value)
    return np.minimum(mu_r[:, :, None], mu_c[:, None, :]).reshape(-1, 1, 25)


def _onehot(rules: RuleTable) -> np.ndarray:
    """Which of the 25 rules concludes each output term, (5, 25)."""
    return rules.indices().reshape(1, 25) == np.arange(5)[:, None]


def rule_strengths(rules: RuleTable, row_value: np.ndarray, col_value: np.ndarray) -> np.ndarray:
    """Activation of each output term, (N, 5): max over its rules of min of inputs."""
    return np.max(np.where(_onehot(rules), _fire(row_value, col_value), 0.0), axis=2)


def infer_all(
    tables: Sequence[RuleTable], row_value: np.ndarray, col_value: np.ndarray
) -> np.ndarray:
    """:func:`infer` of several tables that share their inputs, (len(tables), N).

    The memberships and rule firings are computed once, the centroids in one call.
    """
    fire = _fire(np.atleast_1d(row_value), np.atleast_1d(col_value))  # (N, 1, 25)
    onehot = np.stack([_onehot(t) for t in tables])[:, None]  # (T, 1, 5, 25)
    strength = np.max(np.where(onehot, fire[None], 0.0), axis=3)  # (T, N, 5)
    T, N, _ = strength.shape
    return _exact_centroid(strength.reshape(T * N, 5)).reshape(T, N)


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
