"""Tests of replay (companion/replay/): the core re-run over recorded flights, and exposure to animals."""
