"""Spatial building blocks: SE(3) paths, URDF arms, numeric IK, RNEA path dynamics,
the spatial panel wrench and grasp map, and a MuJoCo model (design.md §8).

Standalone: the N-robot core plugs these in; nothing here changes the planar modules.
"""

from __future__ import annotations

__all__: list[str] = []
