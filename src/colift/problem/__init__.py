"""colift.problem."""
