"""colift.scenario."""
