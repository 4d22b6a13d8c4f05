"""colift.topp."""
