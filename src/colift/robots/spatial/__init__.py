"""Spatial (URDF) arms as a robot kind (design.md §8).

The kind itself is :mod:`.kind` (:data:`~.kind.SPATIAL`, registered in
:mod:`colift.robots.registry`); the scenario's robot spec is :mod:`.spec`. Its building
blocks: SE(3) paths (:mod:`.path`, :mod:`.pose`), URDF arms (:mod:`.robot`), numeric IK
(:mod:`.ik`), RNEA path dynamics (:mod:`.dynamics`), the panel wrench (:mod:`.panel`),
the grasp map (:mod:`.grasp`) and the MuJoCo scene (:mod:`.mjcf`). Scenarios reach them
through :func:`colift.load_scenario` and :func:`colift.build_problem`; import the
submodules directly. Named robot models come from example-robot-data, a dependency of
colift.
"""
