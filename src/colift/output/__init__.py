"""colift.output."""
