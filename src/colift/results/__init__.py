"""colift.results."""
