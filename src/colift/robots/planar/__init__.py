"""colift.robots.planar."""
