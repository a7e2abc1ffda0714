"""Tests of the flight-log readers (companion/logs/): other people's logs to trajectories."""
