"""colift.robots."""
