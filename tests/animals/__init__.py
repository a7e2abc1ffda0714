"""Tests of the animal world model (companion/animals/): specs, motion and the field."""
