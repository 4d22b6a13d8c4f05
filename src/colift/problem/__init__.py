"""A scenario as arrays on a grid of ``s``: what does not depend on the load distribution.

- :class:`Geometry` (:mod:`.geometry`): the payload-free part, from the robots' kind;
- :class:`Problem` (:mod:`.problem`): with the panel wrench applied, the rows of eq. (21);
- :class:`Points` (:mod:`.points`): what the motion needs between grid points;
- the torque, rate and ``[limits]`` rows (:mod:`.boxes`), the MVCs (:mod:`.mvc`), the
  torques along a profile (:mod:`.torques`).
"""

from .geometry import Geometry, build_geometry
from .points import Points, build_points, points_of
from .problem import Problem, assemble, build_problem

__all__ = [
    "Geometry",
    "Points",
    "Problem",
    "assemble",
    "build_geometry",
    "build_points",
    "build_problem",
    "points_of",
]
