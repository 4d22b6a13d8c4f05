"""colift.core."""
