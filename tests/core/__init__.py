"""Tests of the pure core (companion/core/): grid, search, tracks, planner, guidance, safety and the node."""
