"""The panel: its mass properties and the wrench that moves it (design.md §8).

``F₀ = (m(a_c − g_vec), I_c ω̇ + ω × I_c ω)`` about the COM, world axes, force first,
``I_c = R I Rᵀ``, ``g_vec = (0, 0, −g)``. With ``a_c = p_c′ s̈ + p_c″ ṡ²``,
``ω = ω′ ṡ`` and ``ω̇ = ω′ s̈ + ω″ ṡ²`` it is affine in ``(s̈, ṡ²)``:
``F₀ = A₀ s̈ + B₀ ṡ² + C₀`` with

- ``A₀ = (m p_c′, I_c ω′)``,
- ``B₀ = (m p_c″, I_c ω″ + ω′ × I_c ω′)``,
- ``C₀ = (0, 0, m g, 0, 0, 0)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...core.path import PoseSamples, attached
from ...core.pose import check_vector, cross_rows
from ...core.wrench import PanelWrench
from ...errors import ScenarioError
from ...fields import given

__all__ = ["PanelSpec", "PanelWrench", "panel_wrench_spatial", "shifted"]


@dataclass(frozen=True)
class PanelSpec:
    """Mass properties of the panel, validated on construction.

    Attributes
    ----------
    mass
        [kg], positive.
    com
        COM in the panel frame, (3,) [m].
    inertia
        Inertia about the COM in panel-frame axes [kg·m²]: the diagonal (3,) or the
        full symmetric positive-definite matrix (3, 3), stored as (3, 3).
    size
        Box edge lengths for the simulation's geometry, (3,) [m]; default: the box
        with the same principal moments.
    """

    mass: float
    com: tuple[float, ...]
    inertia: np.ndarray
    size: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        m = float(self.mass)
        if not (np.isfinite(m) and m > 0):
            raise ScenarioError("object.mass", f"must be a positive number, got {given(self.mass)}")
        object.__setattr__(self, "mass", m)
        com = check_vector(self.com, 3, "object.com")
        object.__setattr__(self, "com", tuple(float(v) for v in com))
        raw = np.asarray(self.inertia, dtype=float)
        if raw.shape == (3,):
            inertia = np.diag(check_vector(raw, 3, "object.inertia"))
        elif raw.shape == (3, 3):
            if not np.all(np.isfinite(raw)):
                raise ScenarioError(
                    "object.inertia", f"must be finite numbers, got {given(self.inertia)}"
                )
            inertia = raw.copy()
        else:
            raise ScenarioError(
                "object.inertia",
                f"expected 3 diagonal values or a 3×3 matrix, got {given(self.inertia)}",
            )
        if not np.allclose(
            inertia, inertia.T, rtol=0, atol=1e-12 * max(1.0, np.abs(inertia).max())
        ):
            raise ScenarioError("object.inertia", f"must be symmetric, got {inertia.tolist()!r}")
        ev = np.linalg.eigvalsh(inertia)
        if not ev[0] > 0 or ev[2] > ev[0] + ev[1] + 1e-12 * ev[2]:
            raise ScenarioError(
                "object.inertia",
                f"principal moments {ev.tolist()!r} must be positive and satisfy the triangle "
                "inequality",
            )
        inertia.setflags(write=False)
        object.__setattr__(self, "inertia", inertia)
        if self.size is not None:
            sz = check_vector(self.size, 3, "object.size")
            if not np.all(sz > 0):
                raise ScenarioError("object.size", f"must be positive, got {given(self.size)}")
            object.__setattr__(self, "size", tuple(float(v) for v in sz))

    def box_size(self) -> np.ndarray:
        """Edge lengths (3,) [m]: ``size``, or the box with the principal moments of
        ``inertia`` (exact for a diagonal inertia of a box)."""
        if self.size is not None:
            return np.asarray(self.size)
        d = (
            np.diag(self.inertia)
            if np.allclose(self.inertia, np.diag(np.diag(self.inertia)))
            else np.linalg.eigvalsh(self.inertia)
        )
        ix, iy, iz = d
        sq = 6.0 / self.mass * np.array([iy + iz - ix, ix + iz - iy, ix + iy - iz])
        return np.sqrt(np.maximum(sq, 1e-12))


def panel_wrench_spatial(panel: PanelSpec, ps: PoseSamples, gravity: float = 9.81) -> PanelWrench:
    """``A₀, B₀, C₀`` of ``F₀`` on the grid, each (N, 6) [N, N·m], world, about the COM.

    ``ps`` is the panel-frame path; the COM kinematics follow from ``panel.com``.
    """
    c = attached(ps, np.asarray(panel.com))

    def Ic_times(w: np.ndarray) -> np.ndarray:
        """``I_c w = R I Rᵀ w`` (N, 3), without forming ``I_c``."""
        body = np.einsum("nji,nj->ni", ps.R, w) @ panel.inertia  # I symmetric: (I b)ᵀ = bᵀ I
        return np.einsum("nij,nj->ni", ps.R, body)

    Iw1, Iw2 = Ic_times(ps.w1), Ic_times(ps.w2)
    m = panel.mass
    A0 = np.concatenate([m * c.dp, Iw1], axis=1)
    B0 = np.concatenate([m * c.ddp, Iw2 + cross_rows(ps.w1, Iw1)], axis=1)
    C0 = np.zeros_like(A0)
    C0[:, 2] = m * gravity
    return PanelWrench(A0=A0, B0=B0, C0=C0)


def shifted(fw: PanelWrench, ps: PoseSamples, d: np.ndarray) -> PanelWrench:
    """``fw`` with its moments taken about a point ``d`` (panel frame (3,) [m]) from the
    point they were about: ``n′ = n + (R d) × f`` for each of ``A₀, B₀, C₀``."""
    dw = np.einsum("nij,j->ni", ps.R, d)  # world (N, 3)
    out = []
    for M in (fw.A0, fw.B0, fw.C0):
        M = M.copy()
        M[:, 3:] += np.cross(dw, M[:, :3])
        out.append(M)
    return PanelWrench(A0=out[0], B0=out[1], C0=out[2])
