"""colift.planning."""
