"""colift.topp: time-optimal path parameterisation (TOPP-RA) on linear stage rows.

- :mod:`~colift.topp.rows`: the rows in ``(s̈, ṡ²)`` (``Rows``, ``BoxRows``) and their checks;
- :mod:`~colift.topp.eliminate`: ``η`` projected out of a box exactly;
- :mod:`~colift.topp.interval`: the admissible ``ṡ²`` per point (the MVC), pruning;
- :mod:`~colift.topp.profile`: the resulting ``Profile``, its times and switching points;
- :mod:`~colift.topp.driver`: the one TOPP-RA driver, over any stage solver's ``Passes``;
- :mod:`~colift.topp.passes`, :mod:`~colift.topp.reachability`: the passes on rows
  (compiled or Python) and TOPP-RA on rows;
- :mod:`~colift.topp.lp_certify`, :mod:`~colift.topp.lp`, :mod:`~colift.topp.stage_lp`:
  the stage LPs with ``η`` as variables, their certificates, and TOPP-RA on them;
- :mod:`~colift.topp.stages`: the stage-solver interface the planner uses.
"""
